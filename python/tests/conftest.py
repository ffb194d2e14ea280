"""Shared fixtures: the public sessions vendored with the Rust tests (tests/fixtures/sessions,
simulated UR5 logs; origin and licence in their README), calibrated once per session with the
Python API, and the `tauwatch` program to compare against.

The program is `$TAUWATCH_BIN`, else the workspace's target/debug or target/release build
(CI's `cargo test --workspace` leaves target/debug/tauwatch), else it is built here.
"""

import os
import pathlib
import subprocess

import pytest

import tauwatch

REPO = pathlib.Path(__file__).resolve().parents[2]
SESSIONS = REPO / "tests" / "fixtures" / "sessions"
SESSION_NAMES = ["clean", "noise_mismatch", "friction"]


def _program() -> pathlib.Path:
    given = os.environ.get("TAUWATCH_BIN")
    if given:
        return pathlib.Path(given)
    for profile in ("debug", "release"):
        p = REPO / "target" / profile / "tauwatch"
        if p.exists():
            return p
    subprocess.run(["cargo", "build", "--bin", "tauwatch"], cwd=REPO, check=True)
    return REPO / "target" / "debug" / "tauwatch"


@pytest.fixture(scope="session")
def program() -> pathlib.Path:
    return _program()


def calibrated(session: str, out_dir: pathlib.Path, program: pathlib.Path) -> pathlib.Path:
    """detector.toml for a public session, calibrated through the Python API (the friction
    session with the friction the program identifies from its sweeps, as the README shows)."""
    s = SESSIONS / session
    friction = None
    if session == "friction":
        friction = out_dir / "friction.toml"
        sweeps = sorted(str(p) for p in s.glob("sweep_j*.csv.gz"))
        subprocess.run(
            [str(program), "identify-friction", "--robot", "ur5", *sweeps, "-o", str(friction)],
            check=True,
            capture_output=True,
        )
    det = tauwatch.calibrate(
        free=[s / "calib_free.csv.gz"],
        push=[s / "calib_push.csv.gz"],
        labels=[s / "calib_push.labels.csv"],
        robot="ur5",
        friction=friction,
    )
    path = out_dir / f"{session}.toml"
    path.write_text(det.to_toml())
    return path


@pytest.fixture(scope="session")
def detectors(tmp_path_factory, program):
    """{session: path of its detector.toml}."""
    out = tmp_path_factory.mktemp("detectors")
    return {name: calibrated(name, out, program) for name in SESSION_NAMES}


def session_logs(session: str):
    return sorted((SESSIONS / session).glob("test_*.csv.gz"))
