//! The detector's arm, the memory bound, non-finite cells and values beyond the arm's limits,
//! and the layout file: each a one-line error or a reported fault, exit code 2 where it is an
//! error, no panic, no output file left behind (continued from `cli_errors.rs`).

mod common;

use common::cli::{calibrate_ur5, edited_log, fails_with, run, s, session, with_cells};

/// Settings calibrated on one arm are never run on another (issue 17): calibrate records the
/// arm's name and the fingerprint of its parameters in `[robot.identity]`; observe with
/// another arm's flags is a one-line error naming both, with the same arm it runs the file's
/// model correction (the same episodes as without the flags), a file without the record is
/// checked against its own `[robot]`, and a malformed fingerprint is refused where it is read.
#[test]
fn a_detector_runs_only_on_its_arm() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let detector = d.join("detector.toml");
    let text = calibrate_ur5("noise_mismatch", &detector);
    let ur5 = robots::model::builtin::UR5.fingerprint();
    let ur10 = robots::model::builtin::UR10.fingerprint();
    assert!(
        text.contains("[robot.identity]") && text.contains(&ur5),
        "{text}"
    );
    assert!(
        text.contains("[model]"),
        "the calibration corrects the model: {text}"
    );
    let log = session("noise_mismatch").join("test_00.csv.gz");
    let c = s(&detector);
    fails_with(
        &["observe", "--config", c, "--robot", "ur10", s(&log)],
        &["detector.toml", "`ur5`", &ur5, "`ur10`", &ur10],
    );
    let urdf10 =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/urdf/ur10_robot.urdf");
    fails_with(
        &["observe", "--config", c, "--urdf", s(&urdf10), s(&log)],
        &["`ur5`", &ur10],
    );
    // The same arm, from the flag or from its URDF: the file's correction applies.
    let (code, plain, err) = run(&["observe", "--config", c, "--json", s(&log)]);
    assert_eq!(code, 0, "{err}");
    let urdf5 = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/urdf/ur5_robot.urdf");
    for flags in [vec!["--robot", "ur5"], vec!["--urdf", s(&urdf5)]] {
        let mut a = vec!["observe", "--config", c, "--json"];
        a.extend(flags);
        a.push(s(&log));
        let (code, out, err) = run(&a);
        assert_eq!(code, 0, "{err}");
        assert_eq!(
            common::cli::episodes(&out),
            common::cli::episodes(&plain),
            "{a:?}"
        );
    }
    // An older file without the record: checked against its own [robot].
    let old = d.join("old.toml");
    let without: String = text
        .lines()
        .filter(|l| {
            !l.starts_with("name =") && !l.starts_with("fingerprint =") && *l != "[robot.identity]"
        })
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&old, &without).unwrap();
    let (code, _, err) = run(&["observe", "--config", s(&old), s(&log)]);
    assert_eq!(code, 0, "{err}");
    fails_with(
        &["observe", "--config", s(&old), "--robot", "ur10", s(&log)],
        &["old.toml", "`ur5`", "`ur10`"],
    );
    let bad = d.join("bad.toml");
    std::fs::write(&bad, text.replacen(&ur5, "not-hex", 1)).unwrap();
    fails_with(
        &["observe", "--config", s(&bad), s(&log)],
        &["bad.toml", "robot.identity.fingerprint", "16 hex digits"],
    );
}

/// Inputs whose size would fill the memory are bounded (issue 17): a URDF that is a device
/// (`/dev/zero` never ends) is an error after 64 MiB, not a read that never stops; calibrate
/// holds at most `--max-samples` samples (default 4,000,000, about 610 MB) and says which log
/// went past it. The bound is shown here with a small --max-samples on the 20,000-sample
/// clean calib_free log.
#[test]
fn memory_is_bounded() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let free = session("clean").join("calib_free.csv.gz");
    fails_with(
        &[
            "calibrate",
            "--urdf",
            "/dev/zero",
            "--free",
            s(&free),
            "-o",
            s(&d.join("x.toml")),
        ],
        &["/dev/zero", "MiB", "not a URDF"],
    );
    fails_with(
        &[
            "calibrate",
            "--robot",
            "ur5",
            "--max-samples",
            "15000",
            "--free",
            s(&free),
            "-o",
            s(&d.join("x.toml")),
        ],
        &["calib_free.csv.gz", "15000 samples", "--max-samples"],
    );
    assert!(
        !d.join("x.toml").exists(),
        "a failed calibrate writes nothing"
    );
    // Two logs share the budget: each fits alone, not both.
    let (code, _, err) = run(&[
        "calibrate",
        "--robot",
        "ur5",
        "--max-samples",
        "30000",
        "--free",
        s(&free),
        "-o",
        s(&d.join("x.toml")),
    ]);
    assert_eq!(code, 0, "{err}");
    fails_with(
        &[
            "calibrate",
            "--robot",
            "ur5",
            "--max-samples",
            "30000",
            "--free",
            s(&free),
            s(&free),
            "-o",
            s(&d.join("y.toml")),
        ],
        &["30000 samples"],
    );
}

/// A logger's bad samples, written as `nan` or `inf` in a data cell (one row, or 50 rows in a
/// run), are faults the monitor rejects, bridges and reports (issue 17): the log is replayed to
/// its end, the summary counts them, and they open no episode (the edited log is the clean
/// session's test_02, which has no event). Text in a number cell stays an error.
#[test]
fn nonfinite_cells_are_bridged_faults() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let mut cells = vec![(60, 14, "nan"), (110, 14, "inf")];
    cells.extend((160..210).map(|line| (line, 2, "nan")));
    let log = edited_log(d, "bad_samples.csv", |t| with_cells(&t, &cells));
    let (code, out, err) = run(&[
        "observe",
        "--robot",
        "ur5",
        "--lpob-threshold",
        "1",
        "--impact-threshold",
        "1",
        s(&log),
    ]);
    assert_eq!(code, 0, "{err}");
    let said = format!("{out}{err}");
    assert!(said.contains("52 rejected sample(s)"), "{said}");
    assert!(said.contains("0 contact(s), 0 collision(s)"), "{said}");
    // `--json` says which samples, when and why: the count, the bridged ones (5 in a row at
    // most, then the observers stop and restart: 1 + 1 + 5 bridged), and the first 20.
    let doc = observe_json(&["--robot", "ur5"], &log);
    assert!(doc.events.is_empty());
    let r = &doc.rejected[0];
    assert_eq!((r.count, r.bridged, r.first.len()), (52, 7, 20), "{r:?}");
    let first = &r.first[0];
    assert_eq!(first.fault.signal, observer_core::Signal::Torque);
    assert_eq!(first.fault.joint, 2);
    assert!(first.fault.value.is_nan() && first.fault.bridged);
    // The edited log's row 60 is at 0.059 s (rows 1 ms apart from 0).
    assert!((first.t - 0.059).abs() < 1e-9, "{}", first.t);
}

/// `observe ARM --lpob-threshold 1 --impact-threshold 1 LOG --json` (thresholds that see every
/// sample), which must succeed: its events document.
fn observe_json(arm: &[&str], log: &std::path::Path) -> tauwatch::report::events::EventsDocument {
    let mut args = vec!["observe"];
    args.extend_from_slice(arm);
    args.extend([
        "--lpob-threshold",
        "1",
        "--impact-threshold",
        "1",
        s(log),
        "--json",
    ]);
    let (code, out, err) = run(&args);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

/// A spike inside the absolute limits but beyond what the arm can do (issue 17: `tau2 = 1e4`
/// was a collision with a stop): the UR5's URDF rates joint 2 at 150 N·m and 3.15 rad/s, so
/// |τ2| > 450 N·m or |q̇2| > 9.45 rad/s is a fault, bridged and reported, and opens no episode
/// (the edited log is test_02, which has no event). Measured with the thresholds of 1 N·m
/// that see every sample: the clean log opens none either.
#[test]
fn values_beyond_the_arms_limits_are_faults() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let mut cells = vec![(60, 14, "1e4"), (200, 8, "40")];
    cells.extend((120..126).map(|line| (line, 15, "-5000")));
    let log = edited_log(d, "spikes.csv", |t| with_cells(&t, &cells));
    let urdf5 = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/urdf/ur5_robot.urdf");
    for arm in [["--robot", "ur5"], ["--urdf", s(&urdf5)]] {
        let doc = observe_json(&arm, &log);
        assert!(doc.events.is_empty(), "{arm:?}: {:?}", doc.events);
        let r = &doc.rejected[0];
        assert_eq!((r.count, r.bridged), (8, 7), "{arm:?}: {r:?}");
        let seen: Vec<(observer_core::Signal, usize, f64)> = r
            .first
            .iter()
            .map(|f| (f.fault.signal, f.fault.joint, f.fault.value))
            .collect();
        use observer_core::Signal::{Torque, Velocity};
        assert_eq!(seen[0], (Torque, 2, 1e4), "{arm:?}");
        assert_eq!(seen[1], (Torque, 3, -5000.0), "{arm:?}");
        assert_eq!(seen[7], (Velocity, 2, 40.0), "{arm:?}");
    }
}

/// `calibrate --input` and `check --input` (a controller's own layout): a missing file, a file
/// with another table beside `[input]` (a detector.toml given by mistake), and a layout the
/// reader cannot follow are each one line naming the file and what is wrong, exit 2, and no
/// detector.toml is written.
#[test]
fn a_bad_input_layout_file_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let free = session("clean").join("calib_free.csv.gz");
    let out = tmp.path().join("detector.toml");
    let missing = tmp.path().join("missing.toml");
    let other = tmp.path().join("other.toml");
    std::fs::write(
        &other,
        "[input]\nformat = \"csv\"\n[robot]\nbuiltin = \"ur5\"\n",
    )
    .unwrap();
    let unreadable = tmp.path().join("layout.toml");
    std::fs::write(
        &unreadable,
        "[input]\nformat = \"custom\"\ntime = \"t\"\nq = \"q{j}\"\n",
    )
    .unwrap();
    for (file, needle) in [
        (&missing, "missing.toml"),
        (&other, "robot"),
        (&unreadable, "tau"),
    ] {
        // `check` writes no file, so takes no -o (issue 37).
        for args in [vec!["calibrate", "-o", s(&out)], vec!["check"]] {
            let mut args = args;
            args.extend(["--robot", "ur5", "--input", s(file), "--free", s(&free)]);
            fails_with(&args, &[s(file), needle]);
        }
    }
    assert!(!out.exists(), "nothing written");
}

/// `observe --truth` needs each log's `<name>.json` beside it: a log without one, or with one
/// that is not a truth file, is a one-line error naming the file, exit code 2.
#[test]
fn a_missing_or_bad_truth_file_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let log = tmp.path().join("test_00.csv.gz");
    std::fs::copy(session("clean").join("test_00.csv.gz"), &log).unwrap();
    let arm = [
        "observe",
        "--robot",
        "ur5",
        "--lpob-threshold",
        "5",
        "--impact-threshold",
        "2",
        "--truth",
    ];
    let mut args = arm.to_vec();
    args.push(s(&log));
    let truth = tmp.path().join("test_00.json");
    fails_with(&args, &[s(&truth)]);
    std::fs::write(&truth, "{\"events\": [{\"kind\": \"bump\"}]}").unwrap();
    fails_with(&args, &[s(&truth), "bump"]);
}
