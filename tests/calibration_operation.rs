//! The calibration is one library operation, `workflow::calibrate`: logs in (read from files or
//! built in memory), a detector file and a typed report out. The command prints only the
//! report's sentences, so what it prints is the report; each finding says whether the file
//! applies it; a bad input is a typed error, never a panic.
//!
//! Expected values: the vendored `clean` session (tests/fixtures/sessions, simulated UR5 at
//! 1 kHz, see its README) and a torque channel delayed here by a known 40 ms.

mod common;

use std::path::PathBuf;

use common::cli::{run, s, session};
use tauwatch::log::{Repairs, Sample};
use tauwatch::settings::{Arm, BuiltinArm, IdentificationOptions, InputSection, RobotSection};
use tauwatch::workflow::{
    calibrate, CalibrateError, CalibrationInputs, CalibrationLog, Finding, MAX_CALIBRATION_SAMPLES,
};

/// The clean session's collision-free log, push log and labels.
fn clean_files() -> (PathBuf, PathBuf, PathBuf) {
    let dir = session("clean");
    (
        dir.join("calib_free.csv.gz"),
        dir.join("calib_push.csv.gz"),
        dir.join("calib_push.labels.csv"),
    )
}

/// The clean session's calibration logs, read as the command reads them.
fn clean_inputs() -> CalibrationInputs {
    let (free, push, labels) = clean_files();
    CalibrationInputs::read(
        Arm::builtin(BuiltinArm::Ur5),
        RobotSection {
            builtin: Some(BuiltinArm::Ur5),
            urdf: None,
            identity: Some(Arm::builtin(BuiltinArm::Ur5).identity()),
        },
        InputSection::csv(),
        &[free],
        &[push],
        &[labels],
        None,
        MAX_CALIBRATION_SAMPLES,
    )
    .expect("the vendored session reads")
}

/// The torque of `log` logged `k` samples late (the first sample's held before the log).
fn late(log: &[Sample<6>], k: usize) -> Vec<Sample<6>> {
    (0..log.len())
        .map(|i| Sample {
            tau: log[i.saturating_sub(k)].tau,
            ..log[i]
        })
        .collect()
}

#[test]
fn the_command_prints_the_operations_report_and_writes_its_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("detector.toml");
    let (free, push, labels) = clean_files();
    let (code, stdout, stderr) = run(&[
        "calibrate",
        "--robot",
        "ur5",
        "--free",
        s(&free),
        "--push",
        s(&push),
        "--labels",
        s(&labels),
        "-o",
        s(&out),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let mut inputs = clean_inputs();
    inputs.destination = out.clone();
    let outcome = calibrate(&inputs, &IdentificationOptions::default()).unwrap();
    // Byte for byte: the program adds only the line naming the file it wrote.
    assert_eq!(
        stdout,
        format!("{}wrote {}\n", outcome.report, out.display())
    );
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        outcome.file.to_toml().unwrap()
    );
    // `check` prints the same report and writes nothing.
    let (code, checked, _) = run(&[
        "check",
        "--robot",
        "ur5",
        "--free",
        s(&free),
        "--push",
        s(&push),
        "--labels",
        s(&labels),
    ]);
    assert_eq!(code, 0);
    assert_eq!(checked, outcome.report.to_string());
    // Every finding prints at least one line of its own, and the report is in order.
    let kinds: Vec<&str> = outcome.report.findings.iter().map(Finding::kind).collect();
    assert_eq!(kinds.first(), Some(&"logs"));
    assert_eq!(kinds.last(), Some(&"stuck_channels"));
    for f in &outcome.report.findings {
        assert!(
            !f.to_string().trim().is_empty(),
            "{} prints nothing",
            f.kind()
        );
    }
    // The thresholds the report gives are the file's.
    let Some(Finding::Thresholds(t)) = outcome.report.of_kind("thresholds").next() else {
        panic!("a thresholds finding");
    };
    let n1 = outcome.file.supervisor.lpob_thresholds.rest;
    assert_eq!(t.lpob_rest, n1.iter().copied().collect::<Vec<_>>());
    // The options chosen are recorded.
    let recorded = outcome.file.calibration.as_ref().unwrap().options.clone();
    assert_eq!(recorded, Some(IdentificationOptions::default()));
}

#[test]
fn a_delay_found_but_not_asked_for_is_reported_as_not_applied_and_applied_when_asked() {
    // In memory: the clean session's collision-free log with its torque 40 samples (40 ms) late.
    let mut inputs = clean_inputs();
    inputs.logs.truncate(1);
    inputs.logs[0].samples = late(&inputs.logs[0].samples, 40);
    inputs.logs[0].path = PathBuf::from("late.csv");
    let found = calibrate(&inputs, &IdentificationOptions::default()).unwrap();
    let Some(Finding::TorqueChannel(t)) = found.report.of_kind("torque_channel").next() else {
        panic!("a torque channel finding");
    };
    let d = t.delay.expect("the delay is found");
    assert!(
        (d - 0.040).abs() <= 0.002,
        "delay {d} s, expected 0.040 ± 0.002"
    );
    assert_eq!(
        found
            .report
            .of_kind("torque_channel")
            .next()
            .unwrap()
            .applied(),
        Some(false)
    );
    assert!(found
        .file
        .input
        .as_ref()
        .and_then(|i| i.torque_delay)
        .is_none());
    assert_eq!(found.report.of_kind("realigned_by_delay").count(), 0);

    let asked = IdentificationOptions {
        identify_torque_delay: true,
        ..Default::default()
    };
    let applied = calibrate(&inputs, &asked).unwrap();
    assert_eq!(
        applied
            .report
            .of_kind("torque_channel")
            .next()
            .unwrap()
            .applied(),
        Some(true)
    );
    let written = applied.file.input.as_ref().and_then(|i| i.torque_delay);
    assert!(
        written.is_some_and(|w| (w - d).abs() < 1e-12),
        "written {written:?}, found {d}"
    );
    assert_eq!(applied.report.of_kind("realigned_by_delay").count(), 1);
}

#[test]
fn bad_inputs_are_typed_errors_naming_what_is_wrong() {
    let mut inputs = clean_inputs();
    // A log of one sample has no period: an error naming it, not a panic.
    inputs.logs[0].samples.truncate(1);
    inputs.logs[0].path = PathBuf::from("one_row.csv");
    let e = calibrate(&inputs, &IdentificationOptions::default()).unwrap_err();
    assert!(
        matches!(e, CalibrateError::TooShort { samples: 1, .. }),
        "{e}"
    );
    assert!(
        e.to_string().starts_with("one_row.csv: 1 valid sample(s)"),
        "{e}"
    );

    // No log at all.
    let mut none = clean_inputs();
    none.logs.clear();
    let e = calibrate(&none, &IdentificationOptions::default()).unwrap_err();
    assert!(matches!(e, CalibrateError::NoLogs), "{e}");

    // Gear ratios that are not one per joint.
    let gears = IdentificationOptions {
        ripple_gear_ratio: Some(vec![1.0, 2.0]),
        ..Default::default()
    };
    let e = calibrate(&clean_inputs(), &gears).unwrap_err();
    assert_eq!(
        e.to_string(),
        "--ripple-gear-ratio: expected 6 non-zero numbers separated by commas, got [1.0, 2.0]"
    );

    // A label over a window where nothing pushed: named by file and line.
    let mut quiet = clean_inputs();
    let free = quiet.logs[0].samples.clone();
    let labels = quiet.logs[1].labels.clone().unwrap();
    quiet.logs[1] = CalibrationLog {
        path: PathBuf::from("quiet.csv"),
        samples: free,
        labels: Some(labels),
        repairs: Repairs::default(),
    };
    let e = calibrate(&quiet, &IdentificationOptions::default()).unwrap_err();
    let CalibrateError::NoPush { line, .. } = &e else {
        panic!("expected NoPush, got {e}");
    };
    assert_eq!(*line, 2, "{e}");
    assert!(e.to_string().contains("shows no push in quiet.csv"), "{e}");
}
