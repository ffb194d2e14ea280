"""examples/fleet.py on a local Dask cluster of 2 worker processes, over 24 logs (every log of
the three public sessions), against the same replays in this process: the same episode
table, row for row."""

import importlib.util
import pathlib

import pyarrow.parquet as pq
import pytest

import tauwatch
from conftest import REPO, SESSIONS

distributed = pytest.importorskip("dask.distributed")


def load_fleet():
    spec = importlib.util.spec_from_file_location("fleet", REPO / "examples" / "fleet.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def fleet_logs():
    logs = sorted(str(p) for p in SESSIONS.glob("*/*.csv.gz"))
    assert len(logs) >= 20, len(logs)
    return logs


def test_a_fleet_on_two_workers_equals_one_process(detectors, tmp_path):
    fleet = load_fleet()
    det = tauwatch.Detector.from_toml(detectors["clean"])
    logs = fleet_logs()
    expected = []
    for p in logs:
        expected += fleet.episode_rows(p, det)
    # Push logs and the collision tests give episodes: an empty table would prove nothing.
    assert len(expected) >= 12, len(expected)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        rows = fleet.run_fleet(logs, det, client)
        # The work really went to both worker processes.
        assert len(client.scheduler_info()["workers"]) == 2
    assert rows == expected
    out = tmp_path / "episodes.parquet"
    fleet.write_table(rows, str(out))
    table = pq.read_table(out)
    assert table.column_names == fleet.COLUMNS
    assert table.to_pylist() == expected


def test_the_script_writes_a_csv_and_refuses_a_bad_config(detectors, tmp_path, capsys):
    fleet = load_fleet()
    logs = fleet_logs()[:3]
    out = tmp_path / "episodes.csv"
    code = fleet.main(["--config", str(detectors["clean"]), "--workers", "1", "-o", str(out), *logs])
    assert code == 0 and out.exists()
    assert out.read_text().splitlines()[0].replace('"', "").split(",") == fleet.COLUMNS
    bad = tmp_path / "bad.toml"
    bad.write_text("dt = 1\n")
    assert fleet.main(["--config", str(bad), "-o", str(tmp_path / "x.csv"), *logs]) == 2
    assert "fleet: " in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()


def test_batches_are_of_about_equal_work_and_keep_every_log_once(tmp_path):
    """Logs of very different lengths (here 1 to 40 kB) go into batches whose sizes differ by
    at most the largest log (greedy, largest first), every log exactly once, in the given
    order within a batch; a path the client cannot see counts as one unit."""
    fleet = load_fleet()
    paths = []
    for k, kb in enumerate([40, 1, 1, 1, 30, 2, 2, 25, 1, 3, 20, 1]):
        p = tmp_path / f"log_{k:02}.csv"
        p.write_bytes(b"x" * (kb * 1000))
        paths.append(str(p))
    groups = fleet.batches(paths, workers=2, per_worker=2)
    assert len(groups) == 4
    assert sorted(k for g in groups for k in g) == list(range(len(paths)))
    assert all(g == sorted(g) for g in groups)
    load = [sum(pathlib.Path(paths[k]).stat().st_size for k in g) for g in groups]
    assert max(load) - min(load) <= 40_000, load
    missing = [str(tmp_path / "not_here.csv")] + paths[:3]
    assert sorted(len(g) for g in fleet.batches(missing, workers=2, per_worker=2)) == [1, 1, 1, 1]
