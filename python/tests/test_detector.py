"""The Python API against the command line on the public sessions: the events must equal
`tauwatch observe --json`'s field for field (exact equality: the same code on the same f64
samples), through a file, through numpy arrays and through live steps."""

import gzip
import json
import pickle
import subprocess

import numpy as np
import pytest

import tauwatch
from conftest import SESSIONS, SESSION_NAMES, session_logs


def program_events(program, config, log):
    out = subprocess.run(
        [str(program), "observe", "--config", str(config), str(log), "--json"],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout)["events"]


def load_csv(path):
    """t (n,), q, qd, tau (n, 6) of a session log, parsed by numpy."""
    with gzip.open(path, "rt") as f:
        header = f.readline().strip().split(",")
        data = np.loadtxt(f, delimiter=",")
    assert header[0] == "t" and len(header) == 19
    return data[:, 0], data[:, 1:7], data[:, 7:13], data[:, 13:19]


@pytest.mark.parametrize("session", SESSION_NAMES)
def test_observe_file_equals_the_program(session, detectors, program):
    det = tauwatch.Detector.from_toml(detectors[session])
    found = 0
    for log in session_logs(session):
        expected = program_events(program, detectors[session], log)
        got = tauwatch.observe_file(log, det)
        assert got.to_dicts() == expected, log.name
        found += len(expected)
        # The dataclasses carry the same values.
        eps = got.episodes
        assert [e.kind for e in eps] == [d["kind"] for d in expected]
        assert [e.link for e in eps] == [d.get("link") for d in expected]
        assert all(e.log == log.name.split(".")[0] for e in eps)
    # Each public session's test logs hold 4 labelled events (tests/sessions.rs scores them).
    assert found >= 4, f"{session}: {found} events"


@pytest.mark.parametrize("session", SESSION_NAMES)
def test_observe_arrays_equals_the_program(session, detectors, program):
    det = tauwatch.Detector.from_toml(detectors[session])
    for log in session_logs(session):
        name = log.name.split(".")[0]
        expected = program_events(program, detectors[session], log)
        t, q, qd, tau = load_csv(log)
        res = det.observe(t, q, qd, tau, name=name)
        assert res.to_dicts() == expected, log.name
        n = len(t)
        for a in (res.lpob, res.bpob, res.band, res.n1):
            assert a.shape == (n, 6) and a.dtype == np.float64
            assert np.isfinite(a).all()
        assert res.t.shape == (n,) and len(res) == n
        assert res.rejected is None and res.repairs is None


def test_steps_give_the_replays_episodes(detectors):
    """Live stepping is the replay one sample at a time, on the log's own clock: the closed
    episodes are the replay's, field for field (the replay also closes one still open at the
    end of the log; this log ends quiet), and the residuals bit for bit."""
    det = tauwatch.Detector.from_toml(detectors["clean"])
    log = session_logs("clean")[1]
    t, q, qd, tau = load_csv(log)
    replay = det.observe(t, q, qd, tau)
    expected = replay.to_dicts()
    assert expected, "test_01 of the clean session has a contact"
    closed = []
    lpob = np.empty((len(t), 6))
    for k in range(len(t)):
        (o,) = det.step(t[k], q[k], qd[k], tau[k])
        assert o.t == pytest.approx(t[k], abs=1e-9)
        lpob[k] = o.lpob
        if o.closed is not None:
            closed.append(o.closed)
    assert len(closed) == len(expected)
    for c, e in zip(closed, expected):
        assert c["kind"] == e["kind"] and c["link"] == e["link"]
        assert c["direction"] == e["direction"]
        assert c["peak_lpob"] == e["peak_lpob"]
        assert abs(c["t_detect"] - e["t_detect"]) < 1e-9
    # Bit for bit the same residuals (step_block is step, batched).
    assert np.array_equal(lpob, replay.lpob)
    assert det.live_repairs["duplicates"] == 0 and det.live_repairs["gap_count"] == 0


def test_live_steps_see_repeats_and_gaps_as_a_file_does(detectors, tmp_path):
    """A live stream with a repeated sample, a short gap (4 samples lost) and a long one (60)
    is held to what the log reader holds the same rows written to a file: the repeat dropped,
    the short gap filled, the long one restarting the observers. The live outputs are the
    file replay's residuals bit for bit and its episodes, and the repairs are counted."""
    det = tauwatch.Detector.from_toml(detectors["clean"])
    t, q, qd, tau = load_csv(session_logs("clean")[1])
    keep = np.ones(len(t), dtype=bool)
    keep[1200:1204] = False
    keep[2500:2560] = False
    rows = np.flatnonzero(keep)
    rows = np.insert(rows, 500, rows[500])
    path = tmp_path / "stream.csv"
    header = "t," + ",".join(f"{c}{j}" for c in ("q", "qd", "tau") for j in range(1, 7))
    table = np.hstack([t[rows, None], q[rows], qd[rows], tau[rows]])
    path.write_text(header + "\n" + "\n".join(",".join(repr(float(x)) for x in r) for r in table) + "\n")
    from_file = tauwatch.observe_file(path, det)
    live = [o for k in rows for o in det.step(t[k], q[k], qd[k], tau[k])]
    assert len(live) == len(rows) - 1 + 4 == len(from_file)
    assert np.array_equal(np.array([o.lpob for o in live]), from_file.lpob)
    closed = [o.closed for o in live if o.closed is not None]
    assert [(c["kind"], c["link"]) for c in closed] == [(e["kind"], e["link"]) for e in from_file.to_dicts()]
    r = det.live_repairs
    assert (r["duplicates"], r["gap_count"], r["filled"]) == (1, 2, 4)
    assert [g["missing"] for g in r["gaps"]] == [4, 60]


def test_a_detector_pickles_through_its_toml(detectors):
    det = tauwatch.Detector.from_toml(detectors["noise_mismatch"])
    back = pickle.loads(pickle.dumps(det))
    assert back.to_toml() == det.to_toml()
    log = session_logs("noise_mismatch")[2]
    assert tauwatch.observe_file(log, back).to_dicts() == tauwatch.observe_file(log, det).to_dicts()


def test_a_detector_round_trips_through_to_toml(detectors, tmp_path):
    det = tauwatch.Detector.from_toml(detectors["friction"])
    p = tmp_path / "again.toml"
    p.write_text(det.to_toml())
    assert tauwatch.Detector.from_toml(p).to_toml() == det.to_toml()


def one_line_error(program, args):
    out = subprocess.run([str(program), *args], capture_output=True, text=True)
    assert out.returncode == 2
    line = out.stderr.strip()
    assert line.startswith("tauwatch: ") and "\n" not in line
    return line[len("tauwatch: "):]


def test_errors_are_the_programs_one_line_messages(detectors, program, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(detectors["clean"].read_text().replace("dt = ", "dt = -", 1))
    expected = one_line_error(program, ["observe", "--config", str(bad), str(session_logs("clean")[0])])
    with pytest.raises(tauwatch.TauwatchError) as e:
        tauwatch.Detector.from_toml(bad)
    assert str(e.value) == expected
    assert isinstance(e.value, ValueError)

    missing = tmp_path / "missing.csv"
    expected = one_line_error(program, ["observe", "--config", str(detectors["clean"]), str(missing)])
    det = tauwatch.Detector.from_toml(detectors["clean"])
    with pytest.raises(tauwatch.TauwatchError) as e:
        tauwatch.observe_file(missing, det)
    assert str(e.value) == expected

    s = SESSIONS / "clean"
    args = ["calibrate", "--robot", "ur5", "--free", str(s / "calib_free.csv.gz"),
            "--push", str(s / "calib_push.csv.gz"), "--labels", str(missing),
            "-o", str(tmp_path / "never.toml")]
    expected = one_line_error(program, args)
    with pytest.raises(tauwatch.TauwatchError) as e:
        tauwatch.calibrate(free=[s / "calib_free.csv.gz"], push=[s / "calib_push.csv.gz"],
                           labels=[missing], robot="ur5")
    assert str(e.value) == expected


def test_bad_arrays_are_errors_naming_the_problem(detectors):
    det = tauwatch.Detector.from_toml(detectors["clean"])
    t = np.arange(100) * 1e-3
    z = np.zeros((100, 6))
    with pytest.raises(tauwatch.TauwatchError, match=r"qd: expected shape \(100, 6\)"):
        det.observe(t, z, np.zeros((100, 5)), z)
    back = t.copy()
    back[50] = back[48]
    with pytest.raises(tauwatch.TauwatchError, match=r"t\[50\]"):
        det.observe(back, z, z, z)
    with pytest.raises(tauwatch.TauwatchError, match="sample period 0.002 s"):
        det.observe(2 * t, z, z, z)
    with pytest.raises(tauwatch.TauwatchError, match="q: expected 6 values"):
        det.step(0.0, [0.0] * 5, [0.0] * 6, [0.0] * 6)


def test_a_nan_sample_is_a_reported_bridged_fault(detectors):
    """As in a file: a NaN is bridged and reported, never an episode."""
    det = tauwatch.Detector.from_toml(detectors["clean"])
    t, q, qd, tau = load_csv(session_logs("clean")[0])
    tau = tau.copy()
    tau[5000, 2] = np.nan
    res = det.observe(t, q, qd, tau)
    rejected = res.rejected
    assert rejected["count"] == 1 and rejected["bridged"] == 1
    first = rejected["first"][0]
    # Joints are 1-based in the events JSON: column 2 is joint 3.
    assert first["joint"] == 3 and first["signal"] == "torque" and first["value"] == "nan"
    assert abs(first["t"] - t[5000]) < 1e-9
    clean = det.observe(*load_csv(session_logs("clean")[0]))
    assert [d["kind"] for d in res.to_dicts()] == [d["kind"] for d in clean.to_dicts()]


def test_millirad_positions_raise_as_the_program_refuses_them(detectors):
    """Issue 37, finding 2: integer positions and velocities in millirad (a logger's units, not
    the settings') put almost every sample beyond the velocity limit. `observe` exits with 2
    for more than 1 % of a log's samples (and more than 50) beyond the limits; the arrays raise
    the same message, instead of returning a replay that watched nothing."""
    det = tauwatch.Detector.from_toml(detectors["clean"])
    t, q, qd, tau = load_csv(session_logs("clean")[0])
    milli = lambda a: np.rint(1000 * a).astype(np.int64)
    with pytest.raises(tauwatch.TauwatchError, match=r"samples beyond the joint limits"):
        det.observe(t, milli(q), milli(qd), tau, name="milli")
    # In rad, the same log is watched whole.
    assert det.observe(t, q, qd, tau).watched == len(t)


def test_a_log_watched_for_less_than_half_warns(detectors):
    """Rows 1000–4999 NaN (4000 of the log's samples): the replay says how much it watched, and
    warns as the program exits with code 3."""
    det = tauwatch.Detector.from_toml(detectors["clean"])
    t, q, qd, tau = load_csv(session_logs("clean")[0])
    tau = tau.copy()
    tau[1000:5000] = np.nan
    with pytest.warns(RuntimeWarning, match=r"less than half"):
        res = det.observe(t, q, qd, tau, traces=False)
    assert res.watched == len(t) - res.rejected["count"]
    assert 2 * res.watched < len(t)


def test_calibrate_writes_what_the_program_writes(program, tmp_path):
    """`tauwatch.calibrate` is the program's calibration: the same settings, key for key."""
    s = SESSIONS / "noise_mismatch"
    out = tmp_path / "program.toml"
    subprocess.run(
        [str(program), "calibrate", "--robot", "ur5", "--free", str(s / "calib_free.csv.gz"),
         "--push", str(s / "calib_push.csv.gz"), "--labels", str(s / "calib_push.labels.csv"),
         "-o", str(out)],
        check=True, capture_output=True,
    )
    det = tauwatch.calibrate(free=[s / "calib_free.csv.gz"], push=[s / "calib_push.csv.gz"],
                             labels=[s / "calib_push.labels.csv"], robot="ur5")
    assert det.to_toml() == tauwatch.Detector.from_toml(out).to_toml()
    assert "[supervisor" in det.to_toml()


def test_calibrate_returns_the_report_the_program_prints(program, tmp_path):
    """The report is the operation's own: the program prints its findings' sentences (then
    "wrote …"), and Python gets the same findings as objects, with their numbers; the
    options chosen are recorded in the file and marked on the findings they apply."""
    s = SESSIONS / "friction"
    out = tmp_path / "program.toml"
    printed = subprocess.run(
        [str(program), "calibrate", "--robot", "ur5", "--free", str(s / "calib_free.csv.gz"),
         "--push", str(s / "calib_push.csv.gz"), "--labels", str(s / "calib_push.labels.csv"),
         "--identify-torque-gain", "-o", str(out)],
        check=True, capture_output=True, text=True,
    ).stdout
    det = tauwatch.calibrate(free=[s / "calib_free.csv.gz"], push=[s / "calib_push.csv.gz"],
                             labels=[s / "calib_push.labels.csv"], robot="ur5",
                             identify_torque_gain=True)
    report = det.report
    assert printed == str(report) + f"wrote {out}\n"
    assert "".join(f.text + "\n" for f in report.findings) == str(report)
    kinds = [f.kind for f in report.findings]
    assert kinds[0] == "logs" and "thresholds" in kinds and kinds[-1] == "stuck_channels"
    # The thresholds' numbers are the written detector's N1, to the last digit.
    thresholds = next(f for f in report.findings if f.kind == "thresholds")
    assert thresholds.applied is True
    written = tauwatch.Detector.from_toml(out).to_toml()
    n1 = thresholds.values["lpob_rest"]
    assert len(n1) == 6 and all(x > 0 for x in n1)
    assert all(repr(x) in written for x in n1)
    channel = next(f for f in report.findings if f.kind == "torque_channel")
    assert channel.values["gain_applied"] is True
    assert "identify_torque_gain = true" in det.to_toml()
    # A detector read from a file has no report: the file keeps results, not the report.
    assert tauwatch.Detector.from_toml(out).report is None


def test_a_urdf_detector_pickles_with_its_urdf_so_a_worker_needs_no_file(tmp_path):
    """The pickle carries the URDF's text: unpickled where the file is gone, the detector is
    the same (and the arm check still holds it to the calibrated arm)."""
    from conftest import REPO

    urdf = tmp_path / "arm.urdf"
    urdf.write_text((REPO / "robots" / "urdf" / "ur5_robot.urdf").read_text())
    s = SESSIONS / "clean"
    det = tauwatch.calibrate(free=[s / "calib_free.csv.gz"], push=[s / "calib_push.csv.gz"],
                             labels=[s / "calib_push.labels.csv"], urdf=urdf)
    blob = pickle.dumps(det)
    urdf.unlink()
    back = pickle.loads(blob)
    log = session_logs("clean")[1]
    assert tauwatch.observe_file(log, back).to_dicts() == tauwatch.observe_file(log, det).to_dicts()
    with pytest.raises(tauwatch.TauwatchError, match="arm.urdf"):
        tauwatch.Detector.from_toml_str(det.to_toml())


def with_channels(text, delay, gain, sign):
    """A detector's TOML with [input] channel corrections (torque delay, gain, q sign)."""
    lines = [
        f"torque_delay = {delay!r}",
        f"torque_gain = {[float(x) for x in gain]!r}",
        f"q_sign = {[float(x) for x in sign]!r}",
    ]
    if "\n[input]\n" in text:
        return text.replace("\n[input]\n", "\n[input]\n" + "\n".join(lines) + "\n", 1)
    return text + '\n[input]\nformat = "csv"\n' + "\n".join(lines) + "\n"


def test_channel_corrections_apply_to_arrays_steps_and_files(detectors, tmp_path):
    """A detector's [input] corrections of the arm's channels (torque delay, gain, q sign)
    are the arm's, so they apply to numpy arrays and live steps as to a file's samples.
    The logged arrays are a clean log as an arm with those faults writes it: the torque 20
    samples late, divided by the gain, q and q̇ of joint 2 negated. Corrected, every state but
    the last 20 (whose torque came after the end) gets its own torque back exactly (gains -2
    and 0.5, sign -1: exact in binary), so the replay must equal the clean detector's on the
    clean log's first n - 20 samples, field for field; the file and the live steps give the
    same. Without the corrections, arrays gave other events than the file (the reallike
    sensor_delay session: two false contacts, the labelled one missed)."""
    clean = tauwatch.Detector.from_toml(detectors["clean"])
    t, q, qd, tau = load_csv(session_logs("clean")[1])
    gain = np.array([1.0, -2.0, 1.0, 0.5, 1.0, 1.0])
    sign = np.array([1.0, -1.0, 1.0, 1.0, 1.0, 1.0])
    k = 20
    det = tauwatch.Detector.from_toml_str(with_channels(clean.to_toml(), k * 1e-3, gain, sign))
    logged_tau = np.vstack([np.repeat(tau[:1], k, axis=0), tau[:-k]]) / gain
    logged_q, logged_qd = q * sign, qd * sign
    n = len(t) - k
    expected = clean.observe(t[:n], q[:n], qd[:n], tau[:n], name="logged").to_dicts()
    assert expected, "test_01 of the clean session has a contact"
    got = det.observe(t, logged_q, logged_qd, logged_tau, name="logged")
    assert got.to_dicts() == expected
    assert got.t.shape == (n,) and np.allclose(got.t, t[:n], rtol=0, atol=1e-9)
    # The same numbers as a file, read through the reader's corrections.
    path = tmp_path / "logged.csv"
    header = "t," + ",".join(f"{c}{j}" for c in ("q", "qd", "tau") for j in range(1, 7))
    rows = np.hstack([t[:, None], logged_q, logged_qd, logged_tau])
    path.write_text(header + "\n" + "\n".join(",".join(repr(float(x)) for x in r) for r in rows) + "\n")
    assert tauwatch.observe_file(path, det).to_dicts() == expected
    # Live: the first k steps wait for their torque, then each output is the state k back.
    outputs = [det.step(t[i], logged_q[i], logged_qd[i], logged_tau[i]) for i in range(len(t))]
    assert all(o == [] for o in outputs[:k]) and all(len(o) == 1 for o in outputs[k:])
    assert np.array_equal(np.array([o[0].lpob for o in outputs[k:]]), got.lpob)
    # Arrays no longer than the delay: no state has its torque, a clear error.
    with pytest.raises(tauwatch.TauwatchError, match="none with its torque: .*torque_delay = 0.02 s is 20 periods"):
        det.observe(t[:k], logged_q[:k], logged_qd[:k], logged_tau[:k])


def test_calibrate_refuses_bad_keywords_naming_them():
    """The keywords are the program's switches: a bad one is a TauwatchError naming it, before
    any log is read, never a panic or a silent default."""
    s = SESSIONS / "clean"
    logs = dict(free=[s / "calib_free.csv.gz"])
    cases = [
        (dict(robot="ur7"), "robot: `ur7`: expected ur5, ur10 or puma560"),
        (dict(robot="ur5", urdf="arm.urdf"), "give robot or urdf, not both"),
        (dict(), "calibrate needs --robot"),
        (dict(robot="ur5", spread_sigmas=-1), "-1: expected `auto` or a number"),
        (dict(robot="ur5", spread_sigmas="many"), "many: expected `auto` or a number"),
        (dict(robot="ur5", ripple_gear_ratio=[1.0, 2.0]),
         "--ripple-gear-ratio: expected 6 non-zero numbers"),
        (dict(robot="ur5", push=[s / "calib_push.csv.gz"]),
         "1 --push logs but 0 --labels files"),
    ]
    for kwargs, message in cases:
        with pytest.raises(tauwatch.TauwatchError) as e:
            tauwatch.calibrate(**logs, **kwargs)
        assert message in str(e.value), (kwargs, str(e.value))

