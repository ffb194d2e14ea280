"""Throughput of examples/fleet.py with 1 and 2 Dask workers on this machine.

    python python/benchmarks/fleet_throughput.py [--copies 4] [--minutes 4 --logs 16] [--repeat 3]

Two fleets, each replayed by a local cluster of 1 and one of 2 worker processes (one thread
each), in --repeat alternating sittings; each cluster is started before the clock, the
detector's broadcast is inside it, and the best sitting of each is kept (this machine is
shared: single runs vary by ±20 %):
  * short logs: the public sessions' 24 logs (5-20 s each), each listed --copies times;
  * long logs: --logs logs of --minutes each (long_log.py), as an arm's shift is recorded.
The goal (issue 19): 2 workers on 2 cores ≥ 1.8× 1 worker.
"""

import argparse
import importlib.util
import pathlib
import tempfile
import time

from dask.distributed import Client, LocalCluster

import tauwatch
from long_log import REPO, long_log

SESSIONS = REPO / "tests" / "fixtures" / "sessions"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--copies", type=int, default=4)
    ap.add_argument("--minutes", type=float, default=4.0)
    ap.add_argument("--logs", type=int, default=16)
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    args = ap.parse_args()
    spec = importlib.util.spec_from_file_location("fleet", REPO / "examples" / "fleet.py")
    fleet = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(fleet)
    s = SESSIONS / "clean"
    det = tauwatch.calibrate(
        free=[s / "calib_free.csv.gz"], push=[s / "calib_push.csv.gz"],
        labels=[s / "calib_push.labels.csv"], robot="ur5",
    )
    short = sorted(str(p) for p in SESSIONS.glob("*/*.csv.gz")) * args.copies
    with tempfile.TemporaryDirectory() as tmp:
        one = pathlib.Path(tmp) / "long.csv"
        long_log(one, args.minutes)
        long = [str(one)] * args.logs
        for name, logs in (("short logs", short), ("long logs", long)):
            measure(fleet, det, name, logs, args.repeat)


def measure(fleet, det, name, logs, repeat):
    samples = sum(tauwatch.observe_file(p, det, traces=False).samples for p in logs)
    best = {1: float("inf"), 2: float("inf")}
    episodes = {}
    # The sittings alternate 1 and 2 workers, so a slower spell of this shared machine falls on
    # both alike instead of on whichever ran last; the best of each is kept.
    for _ in range(repeat):
        for workers in (1, 2):
            with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                              dashboard_address=None) as cluster, Client(cluster) as client:
                fleet.run_fleet(logs[:2], det, client)  # warm the workers' imports
                t0 = time.perf_counter()
                rows = fleet.run_fleet(logs, det, client)
                best[workers] = min(best[workers], time.perf_counter() - t0)
                episodes[workers] = len(rows)
    rates = {w: samples / best[w] for w in best}
    for w in (1, 2):
        print(f"{name}, {w} worker(s): {len(logs)} logs, {samples} samples, "
              f"{episodes[w]} episodes in {best[w]:.2f} s = {rates[w] / 1e6:.3f} M samples/s")
    print(f"{name}: 2 workers / 1 worker = {rates[2] / rates[1]:.2f}x")


if __name__ == "__main__":
    main()
