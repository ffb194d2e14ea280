"""The cost of replaying through Python against the command line, on a 10-minute log.

    python python/benchmarks/overhead.py [--minutes 10] [--repeat 3]

Times, best of --repeat rounds in this one run (a ratio, so the machine's speed cancels; each
round times all three in turn, so a slower spell falls on all of them alike):
  * `tauwatch observe --config detector.toml LOG --json` (the release program);
  * `tauwatch.observe_file(LOG, det)` (the same file, parsed by the extension);
  * `det.observe(t, q, qd, tau)` on arrays already in memory (numpy in, no per-sample call).
The goal (issue 19): Python costs at most 10 % over the command line.
"""

import argparse
import pathlib
import subprocess
import tempfile
import time

import numpy as np

import tauwatch
from long_log import REPO, long_log


def best(fs, repeat):
    times = [float("inf")] * len(fs)
    for _ in range(repeat):
        for i, f in enumerate(fs):
            t0 = time.perf_counter()
            f()
            times[i] = min(times[i], time.perf_counter() - t0)
    return times


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    subprocess.run(["cargo", "build", "--release", "--bin", "tauwatch"], cwd=REPO, check=True)
    program = REPO / "target" / "release" / "tauwatch"
    s = REPO / "tests" / "fixtures" / "sessions" / "clean"
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        det = tauwatch.calibrate(
            free=[s / "calib_free.csv.gz"], push=[s / "calib_push.csv.gz"],
            labels=[s / "calib_push.labels.csv"], robot="ur5",
        )
        config = tmp / "detector.toml"
        config.write_text(det.to_toml())
        log = tmp / "long.csv"
        n = long_log(log, args.minutes)
        data = np.loadtxt(log, delimiter=",", skiprows=1)
        t, q, qd, tau = data[:, 0], data[:, 1:7], data[:, 7:13], data[:, 13:19]

        cli, pyfile, pyarr = best([
            lambda: subprocess.run(
                [str(program), "observe", "--config", str(config), str(log), "--json"],
                check=True, capture_output=True),
            lambda: tauwatch.observe_file(log, det),
            lambda: det.observe(t, q, qd, tau),
        ], args.repeat)
        events = [
            len(tauwatch.observe_file(log, det).to_dicts()),
            len(det.observe(t, q, qd, tau).to_dicts()),
        ]
    print(f"{n} samples ({args.minutes} min at 1 kHz), best of {args.repeat}; events {events}")
    print(f"  command line observe --json : {cli:7.3f} s  ({n / cli / 1e6:.2f} M samples/s)")
    print(f"  observe_file (Python)       : {pyfile:7.3f} s  ratio {pyfile / cli:.3f}")
    print(f"  observe arrays (Python)     : {pyarr:7.3f} s  ratio {pyarr / cli:.3f}")


if __name__ == "__main__":
    main()
