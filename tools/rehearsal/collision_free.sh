#!/usr/bin/env bash
# Calibrates each reallike session as the real arm of issue 16 is calibrated: from
# collision-free logs only, no labels. The pushes of `calib_push` are cut out (from 50 ms
# before each labelled push to 0.3 s after it, leaving gaps that end segments), and `calibrate`
# gets `calib_free` and that log as two --free logs, with the flag `check` points to; then
# `observe --json --truth` on the test logs (the score against each one's `test_*.json`).
#   tools/rehearsal/collision_free.sh REALLIKE_DIR OUT_DIR      (from the repository's root)
set -euo pipefail
reallike=$1
out=$2
cargo build --release --quiet
tw=$PWD/target/release/tauwatch
here=$(dirname "$0")
declare -A flags=(
  [heavy_friction_100hz]=""
  [current_gains]="--identify-torque-gain"
  [payload_fast]="--identify-payload"
  [sensor_delay]="--identify-torque-delay"
  [gaps]=""
)
for name in heavy_friction_100hz current_gains payload_fast sensor_delay gaps; do
  src=$reallike/$name
  d=$out/$name
  mkdir -p "$d"
  python3 - "$src" "$d/calib_push_cut.csv.gz" <<'PY'
import csv, gzip, sys
src, dst = sys.argv[1], sys.argv[2]
pushes = [(float(r["t_start"]), float(r["t_end"]))
          for r in csv.DictReader(open(src + "/calib_push.labels.csv"))]
rows = list(csv.reader(gzip.open(src + "/calib_push.csv.gz", "rt")))
kept = [rows[0]] + [r for r in rows[1:]
                    if not any(a - 0.05 <= float(r[0]) <= b + 0.3 for a, b in pushes)]
with gzip.open(dst, "wt") as f:
    csv.writer(f, lineterminator="\n").writerows(kept)
PY
  tests=$(ls "$src"/test_0*.csv.gz | grep -v truth)
  # shellcheck disable=SC2086
  "$tw" calibrate --urdf "$src/robot.urdf" --free "$src/calib_free.csv.gz" "$d/calib_push_cut.csv.gz" \
    ${flags[$name]} -o "$d/detector.toml" > "$d/calibrate.txt"
  # shellcheck disable=SC2086
  "$tw" observe --config "$d/detector.toml" --json --truth $tests > "$d/events.json" 2> "$d/observe.txt"
  echo "== $name (${flags[$name]})"
  sed -n '/^score against the truth/,$p' "$d/observe.txt"
done
