"""A fleet of logs through one detector on Dask distributed: one table of episodes.

    python examples/fleet.py --config detector.toml LOGS_OR_FOLDERS... -o episodes.parquet
    python examples/fleet.py --config detector.toml logs/ --scheduler tcp://host:8786 -o ep.csv

Without --scheduler a local cluster of --workers processes (one thread each) is started on
this machine. With --scheduler the same script runs on a real cluster: the detector is
pickled once (its TOML and URDF text, a few kB) and broadcast to every worker, each task
replays a batch of log files on the worker with `tauwatch.observe_file` (about four batches
per worker, of about equal size; each log is read there, so every worker must see the paths: a shared file system
or object store mount), and only the episodes come back. Nothing here schedules work; Dask does.

Why Dask and not Ray: the work is a flat map of independent file replays with a small
result each, which Dask's futures API does with `pip install "dask[distributed]"` alone,
and a Dask cluster is what Python data teams already run next to their dataframes.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
from typing import Dict, Iterable, List, Sequence

import tauwatch

LOG_SUFFIXES = (".csv", ".csv.gz", ".txt", ".txt.gz")

#: The table's columns, in order. Per-joint vectors are one column per joint (1..6), so the
#: same table is a Parquet file or a CSV.
COLUMNS = (
    ["path", "log", "kind", "t_start", "t_detect", "t_end", "link"]
    + [f"direction_{j}" for j in range(1, 7)]
    + [f"peak_lpob_{j}" for j in range(1, 7)]
    + [f"peak_bpob_{j}" for j in range(1, 7)]
    + ["actions", "log_samples", "log_rejected"]
)


def log_paths(items: Iterable[str]) -> List[str]:
    """The logs named, a folder standing for the logs in it (sorted, not recursive)."""
    out: List[str] = []
    for item in items:
        p = pathlib.Path(item)
        if p.is_dir():
            out += sorted(str(c) for c in p.iterdir() if c.name.endswith(LOG_SUFFIXES))
        else:
            out.append(str(p))
    return out


def episode_rows(path: str, detector: tauwatch.Detector) -> List[Dict]:
    """One log's episodes as table rows (what a worker runs)."""
    # One core per worker: no second thread parsing ahead.
    res = tauwatch.observe_file(path, detector, traces=False, read_ahead=False)
    rejected = res.rejected
    n_rejected = rejected["count"] if rejected else 0
    rows = []
    for e in res.to_dicts():
        row = {
            "path": path,
            "log": e["log"],
            "kind": e["kind"],
            "t_start": e["t_start"],
            "t_detect": e["t_detect"],
            "t_end": e.get("t_end"),
            "link": e.get("link"),
            "actions": json.dumps(e.get("actions", [])),
            "log_samples": res.samples,
            "log_rejected": n_rejected,
        }
        for j in range(6):
            row[f"direction_{j + 1}"] = e["direction"][j]
            row[f"peak_lpob_{j + 1}"] = e["peak_lpob"][j]
            row[f"peak_bpob_{j + 1}"] = e["peak_bpob"][j]
        rows.append(row)
    return rows


def episode_rows_of(paths: Sequence[str], detector: tauwatch.Detector) -> List[List[Dict]]:
    """Several logs' rows, one list per log (one task replays a batch of logs)."""
    return [episode_rows(p, detector) for p in paths]


def batches(paths: Sequence[str], workers: int, per_worker: int = 4) -> List[List[int]]:
    """The logs' indices in about `per_worker` batches per worker, of about equal work: few
    enough tasks that Dask's cost per task (a few ms) stays small against short logs'
    replays, and of equal size so that no worker is left with a long batch at the end while
    the other idles. A log's work is taken as its file's size, each log going to the lightest
    batch so far, largest first; where the client cannot see a file (a path only the workers
    mount), every log counts the same. Each batch keeps its logs in the order given."""
    n = max(1, min(len(paths), workers * per_worker))
    sizes = []
    for p in paths:
        try:
            sizes.append(os.path.getsize(p))
        except OSError:
            sizes = [1] * len(paths)
            break
    load = [0] * n
    out: List[List[int]] = [[] for _ in range(n)]
    for k in sorted(range(len(paths)), key=lambda k: -sizes[k]):
        b = min(range(n), key=lambda b: load[b])
        out[b].append(k)
        load[b] += sizes[k]
    return [sorted(b) for b in out if b]


def run_fleet(paths: Sequence[str], detector: tauwatch.Detector, client) -> List[Dict]:
    """Every log's episode rows, replayed on the cluster behind `client`, in the order of
    `paths` (episodes in time order within a log)."""
    # hash=False: a key of its own for each run. Scattering the same detector twice under its
    # content's hash would let the first run's release delete the second run's copy.
    shipped = client.scatter(detector, broadcast=True, hash=False)
    workers = max(1, len(client.scheduler_info()["workers"]))
    groups = batches(paths, workers)
    futures = client.map(
        episode_rows_of, [[paths[k] for k in g] for g in groups], detector=shipped, pure=False
    )
    per_log: List[List[Dict]] = [[] for _ in paths]
    for g, batch in zip(groups, client.gather(futures)):
        for k, part in zip(g, batch):
            per_log[k] = part
    return [row for part in per_log for row in part]


def write_table(rows: List[Dict], out: str) -> None:
    """Parquet (pyarrow) for `.parquet`, else CSV; written to a temporary file in the
    target folder and renamed into place, so a failed run leaves no half-written table."""
    import pyarrow as pa

    if rows:
        table = pa.Table.from_pylist(rows).select(COLUMNS)
    else:
        table = pa.table({c: [] for c in COLUMNS})
    target = pathlib.Path(out)
    tmp = target.with_name(f".{target.name}.{os.getpid()}.partial")
    try:
        if target.suffix == ".parquet":
            import pyarrow.parquet as pq

            pq.write_table(table, tmp)
        else:
            import pyarrow.csv as pcsv

            pcsv.write_csv(table, tmp)
        os.replace(tmp, target)
    finally:
        if tmp.exists():
            tmp.unlink()


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", required=True, help="detector.toml from tauwatch calibrate")
    ap.add_argument("--scheduler", help="a running Dask scheduler's address (tcp://host:8786)")
    ap.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    ap.add_argument("-o", "--output", required=True, help="episodes table: .parquet or .csv")
    ap.add_argument("logs", nargs="+", help="log files or folders of logs")
    args = ap.parse_args(argv)

    from dask.distributed import Client, LocalCluster

    try:
        detector = tauwatch.Detector.from_toml(args.config)
    except tauwatch.TauwatchError as e:
        print(f"fleet: {e}", file=sys.stderr)
        return 2
    paths = log_paths(args.logs)
    if not paths:
        print("fleet: no logs found", file=sys.stderr)
        return 2
    if args.scheduler:
        client = Client(args.scheduler)
        cluster = None
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    try:
        rows = run_fleet(paths, detector, client)
    except tauwatch.TauwatchError as e:
        print(f"fleet: {e}", file=sys.stderr)
        return 2
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    write_table(rows, args.output)
    print(f"fleet: {len(paths)} log(s), {len(rows)} episode(s) -> {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
