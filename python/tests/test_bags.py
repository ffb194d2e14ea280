"""ROS 2 bags through Python: `observe_file` on the bags of tests/fixtures/bags (written by
the independent mcap-ros2-support writer from the public sessions' CSV logs) gives the
program's events field for field, and the CSV's apart from the log's name."""

import json
import subprocess

import pytest

import tauwatch
from conftest import REPO, SESSION_NAMES, SESSIONS

BAGS = REPO / "tests" / "fixtures" / "bags"


def program_events(program, config, log, *extra):
    out = subprocess.run(
        [str(program), "observe", "--config", str(config), str(log), "--json", *extra],
        check=True, capture_output=True, text=True,
    )
    return json.loads(out.stdout)["events"]


@pytest.mark.parametrize("session", SESSION_NAMES)
@pytest.mark.parametrize("k", range(4))
def test_a_bag_through_python_equals_the_program_and_the_csv(session, k, detectors, program):
    det = tauwatch.Detector.from_toml(detectors[session])
    bag = BAGS / f"{session}_test_0{k}.mcap"
    got = tauwatch.observe_file(bag, det).to_dicts()
    assert got == program_events(program, detectors[session], bag)
    csv = tauwatch.observe_file(SESSIONS / session / f"test_0{k}.csv.gz", det).to_dicts()
    strip = lambda events: [{k: v for k, v in e.items() if k != "log"} for e in events]
    assert strip(got) == strip(csv)
    assert all(e["log"] == f"{session}_test_0{k}" for e in got)


def test_a_bag_without_an_arm_joint_raises_the_programs_message(detectors, program):
    det = tauwatch.Detector.from_toml(detectors["clean"])
    bag = BAGS / "missing_joint.mcap"
    out = subprocess.run(
        [str(program), "observe", "--config", str(detectors["clean"]), str(bag)],
        capture_output=True, text=True,
    )
    assert out.returncode == 2
    with pytest.raises(tauwatch.TauwatchError) as e:
        tauwatch.observe_file(bag, det)
    assert "tauwatch: " + str(e.value) == out.stderr.strip()
    assert "has no joint `wrist_3_joint`" in str(e.value)


def test_topic_and_clock_are_chosen_per_call(detectors, program):
    """`topic=` and `time=` are the program's --topic and --time."""
    det = tauwatch.Detector.from_toml(detectors["clean"])
    bag = BAGS / "clean_test_03.mcap"
    logged = tauwatch.observe_file(bag, det, time="log").to_dicts()
    assert logged == program_events(program, detectors["clean"], bag, "--time", "log")
    header = tauwatch.observe_file(bag, det).to_dicts()
    assert len(logged) == len(header) == 2
    for a, b in zip(header, logged):
        assert abs((b["t_detect"] - a["t_detect"]) - 4e-4) < 1e-9
    with pytest.raises(tauwatch.TauwatchError, match="no message on topic `/arm/joint_states`"):
        tauwatch.observe_file(bag, det, topic="/arm/joint_states")
    with pytest.raises(tauwatch.TauwatchError, match="expected header or log"):
        tauwatch.observe_file(bag, det, time="wall")
