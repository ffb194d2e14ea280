#!/usr/bin/env bash
# Rehearses a real arm's logs (issue 16) on rewritten reallike sessions: writes them, then per
# session `check`, `calibrate` with the flags `check` points to, and `observe --json --truth`
# (the score against each test log's `test_*.json`, by the rules of `src/scoring.rs`).
#   tools/rehearsal/run.sh REALLIKE_DIR OUT_DIR      (from the repository's root)
set -euo pipefail
reallike=$1
out=$2
cargo build --release --quiet
tw=$PWD/target/release/tauwatch
here=$(dirname "$0")
python3 "$here/make_sessions.py" "$reallike" "$out"
ripple=--ripple-gear-ratio=120,120,100,80,80,80
declare -A flags=(
  [current]="--identify-torque-gain $ripple"
  [sensor]="--identify-torque-delay"
  [payload]="--identify-payload"
  [payload_current]="--identify-torque-gain --identify-payload $ripple"
)
for name in current sensor payload payload_current; do
  d=$out/$name
  (cd "$d" &&
    "$tw" check --urdf robot.urdf --input input.toml --free calib_free.txt --push calib_push.txt \
      --labels calib_push.labels.csv > check.txt &&
    # shellcheck disable=SC2086
    "$tw" calibrate --urdf robot.urdf --input input.toml --free calib_free.txt --push calib_push.txt \
      --labels calib_push.labels.csv ${flags[$name]} -o detector.toml > calibrate.txt &&
    "$tw" observe --config detector.toml --json --truth test_0*.txt > events.json 2> observe.txt)
  echo "== $name (${flags[$name]})"
  grep -E "^  (joint [0-9]|joints|the torque lags|a fit with a payload)" "$d/check.txt" | cut -c1-160 || true
  sed -n '/^score against the truth/,$p' "$d/observe.txt"
done
