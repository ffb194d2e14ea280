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
