//! ROS 2 bags (MCAP, `sensor_msgs/msg/JointState` in CDR) through the program, against the
//! same logs as CSV. The bags in `tests/fixtures/bags/` were written from the public sessions'
//! CSV logs by the independent Python `mcap-ros2-support` writer (`make_bags.py` there says
//! how): header stamps are the CSV times exactly, the joints come in scrambled orders, and a
//! second topic of another type is interleaved.
//!
//! Properties: on the test logs of all three public sessions, each calibrated as the README
//! shows, the same events as the CSV, field for field (exact: the same f64 samples);
//! `--time log` moves every time by the recorder's 0.4 ms and nothing else; currents with the
//! motor model give the same episodes (peaks within 1e-9 relative: τ/(n·K)·(n·K) is not τ to
//! the last bit); calibrating on bags writes the same thresholds as on the CSVs; a bag without
//! an arm joint, a topic of another type and an unknown topic are one-line errors.

mod common;

use std::path::{Path, PathBuf};

use common::cli::{episodes, fails_with, run, s, session};

fn bag(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/bags")
        .join(name)
}

fn calibrate(out: &Path, logs: [PathBuf; 3]) {
    let [free, push, labels] = logs;
    let (code, _, err) = run(&[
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
        s(out),
    ]);
    assert_eq!(code, 0, "{err}");
}

fn csv_calibrated(dir: &Path) -> PathBuf {
    session_calibrated(dir, "clean")
}

/// A session's detector from its CSV calibration logs, as the README shows (the friction
/// session with the friction identified from its sweeps).
fn session_calibrated(dir: &Path, name: &str) -> PathBuf {
    let logs = session(name);
    let out = dir.join(format!("{name}.toml"));
    let mut args = vec![
        "calibrate".to_string(),
        "--robot".into(),
        "ur5".into(),
        "--free".into(),
        s(&logs.join("calib_free.csv.gz")).into(),
        "--push".into(),
        s(&logs.join("calib_push.csv.gz")).into(),
        "--labels".into(),
        s(&logs.join("calib_push.labels.csv")).into(),
        "-o".into(),
        s(&out).into(),
    ];
    if logs.join("sweep_j1.csv.gz").exists() {
        let friction = dir.join(format!("{name}.friction.toml"));
        let mut sweep = vec![
            "identify-friction".to_string(),
            "--robot".into(),
            "ur5".into(),
        ];
        sweep.extend((1..=6).map(|j| s(&logs.join(format!("sweep_j{j}.csv.gz"))).to_string()));
        sweep.extend(["-o".into(), s(&friction).into()]);
        let a: Vec<&str> = sweep.iter().map(String::as_str).collect();
        let (code, _, err) = run(&a);
        assert_eq!(code, 0, "{err}");
        args.extend(["--friction".into(), s(&friction).into()]);
    }
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, _, err) = run(&a);
    assert_eq!(code, 0, "{err}");
    out
}

/// `observe --json` of one log, its log names removed (a bag and a CSV are named apart).
fn observed(config: &Path, log: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["observe", "--config", s(config), "--json", s(log)];
    args.extend_from_slice(extra);
    let (code, out, err) = run(&args);
    assert_eq!(code, 0, "{err}");
    let mut doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    for e in doc["events"].as_array_mut().unwrap() {
        e.as_object_mut().unwrap().remove("log");
    }
    doc
}

#[test]
fn a_bag_gives_the_csvs_events_field_for_field() {
    let tmp = tempfile::tempdir().unwrap();
    for name in ["clean", "noise_mismatch", "friction"] {
        let config = session_calibrated(tmp.path(), name);
        let mut events = 0;
        for k in 0..4 {
            let csv = observed(
                &config,
                &session(name).join(format!("test_0{k}.csv.gz")),
                &[],
            );
            let from_bag = observed(&config, &bag(&format!("{name}_test_0{k}.mcap")), &[]);
            assert_eq!(from_bag, csv, "{name} test_0{k}");
            events += csv["events"].as_array().unwrap().len();
        }
        // Each public session's test logs hold 4 labelled events, all detected.
        assert!(events >= 4, "{name}: {events} events");
    }
}

#[test]
fn the_log_clock_moves_every_time_by_the_recorders_delay_only() {
    let tmp = tempfile::tempdir().unwrap();
    let config = csv_calibrated(tmp.path());
    let log = bag("clean_test_03.mcap");
    let (code, header, _) = run(&["observe", "--config", s(&config), "--json", s(&log)]);
    assert_eq!(code, 0);
    let (code, logged, err) = run(&[
        "observe",
        "--config",
        s(&config),
        "--json",
        s(&log),
        "--time",
        "log",
    ]);
    assert_eq!(code, 0, "{err}");
    let (a, b) = (episodes(&header), episodes(&logged));
    assert_eq!(a.len(), 2);
    assert_eq!(a.len(), b.len());
    for ((_, x), (_, y)) in a.iter().zip(&b) {
        assert_eq!((x.kind, x.link, x.direction), (y.kind, y.link, y.direction));
        assert_eq!(x.peak_lpob, y.peak_lpob);
        for (tx, ty) in [
            (x.t_start, y.t_start),
            (x.t_detect, y.t_detect),
            (x.t_end.unwrap(), y.t_end.unwrap()),
        ] {
            let shift = ty - tx;
            assert!(shift.is_finite() && (shift - 4e-4).abs() < 1e-9, "{shift}");
        }
    }
}

#[test]
fn motor_currents_in_effort_give_the_same_episodes() {
    let tmp = tempfile::tempdir().unwrap();
    let config = csv_calibrated(tmp.path());
    let (code, torques, _) = run(&[
        "observe",
        "--config",
        s(&config),
        "--json",
        s(&bag("clean_test_03.mcap")),
    ]);
    assert_eq!(code, 0);
    let six = |v: &str| [v; 6].join(",");
    let (gear, kt) = (six("101"), six("0.125"));
    let (code, currents, err) = run(&[
        "observe",
        "--config",
        s(&config),
        "--json",
        s(&bag("clean_test_03_current.mcap")),
        "--effort",
        "current",
        "--gear-ratio",
        &gear,
        "--torque-constant",
        &kt,
    ]);
    assert_eq!(code, 0, "{err}");
    let (a, b) = (episodes(&torques), episodes(&currents));
    assert_eq!(a.len(), 2);
    assert_eq!(a.len(), b.len());
    for ((_, x), (_, y)) in a.iter().zip(&b) {
        assert_eq!((x.kind, x.link, x.direction), (y.kind, y.link, y.direction));
        assert_eq!(
            (x.t_start, x.t_detect, x.t_end),
            (y.t_start, y.t_detect, y.t_end)
        );
        for j in 0..6 {
            let (p, q) = (x.peak_lpob[j], y.peak_lpob[j]);
            assert!(
                (p - q).abs() <= 1e-9 * p.abs().max(1.0),
                "joint {}: {p} vs {q}",
                j + 1
            );
        }
    }
    // Without the flag the currents are taken as torques: the program cannot know, so the
    // flag is documented; here it is only checked that the replay still runs.
    let (code, _, _) = run(&[
        "observe",
        "--config",
        s(&config),
        "--json",
        s(&bag("clean_test_03_current.mcap")),
    ]);
    assert_eq!(code, 0);
}

/// A recording cut short (the recorder killed mid-write) ends inside a record: the messages
/// before the cut are replayed, and the repairs say the bag was cut. Every episode detected
/// before the cut is the full bag's (same kind, link and detection time).
#[test]
fn a_bag_cut_short_replays_what_was_recorded_and_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let config = csv_calibrated(tmp.path());
    let full = bag("clean_test_03.mcap");
    let bytes = std::fs::read(&full).unwrap();
    let cut = tmp.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 3 / 4]).unwrap();
    let (code, out, err) = run(&["observe", "--config", s(&config), "--json", s(&cut)]);
    assert_eq!(code, 0, "{err}");
    let doc: tauwatch::report::events::EventsDocument = serde_json::from_str(&out).unwrap();
    let why = doc.repairs[0].repairs.truncated.as_deref().unwrap();
    assert!(why.contains("a recording cut short"), "{why}");
    let (_, whole, _) = run(&["observe", "--config", s(&config), "--json", s(&full)]);
    let whole = episodes(&whole);
    let part = episodes(&out);
    assert!(!part.is_empty() && part.len() <= whole.len());
    for (_, e) in &part {
        assert!(
            whole
                .iter()
                .any(|(_, w)| (w.kind, w.link, w.t_detect) == (e.kind, e.link, e.t_detect)),
            "{e:?} is not one of the full bag's episodes"
        );
    }
    // The summary says it too.
    let (_, text, _) = run(&["observe", "--config", s(&config), s(&cut)]);
    assert!(text.contains("a recording cut short"), "{text}");
}

/// The settings without `[calibration] logs` (the file names differ).
fn settings_without_log_names(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let mut doc: toml::Value = toml::from_str(&text).unwrap();
    doc["calibration"].as_table_mut().unwrap().remove("logs");
    toml::to_string(&doc).unwrap()
}

#[test]
fn calibrating_on_bags_writes_the_csvs_settings() {
    let tmp = tempfile::tempdir().unwrap();
    let from_csv = csv_calibrated(tmp.path());
    let from_bags = tmp.path().join("bags.toml");
    calibrate(
        &from_bags,
        [
            bag("clean_calib_free.mcap"),
            bag("clean_calib_push.mcap"),
            session("clean").join("calib_push.labels.csv"),
        ],
    );
    assert_eq!(
        settings_without_log_names(&from_bags),
        settings_without_log_names(&from_csv)
    );
}

#[test]
fn a_bag_that_is_not_the_arms_joint_states_is_a_one_line_error() {
    let tmp = tempfile::tempdir().unwrap();
    let config = csv_calibrated(tmp.path());
    let observe = |log: &Path, extra: &[&str], needles: &[&str]| {
        let mut args = vec!["observe", "--config", s(&config), s(log)];
        args.extend_from_slice(extra);
        fails_with(&args, needles);
    };
    observe(
        &bag("missing_joint.mcap"),
        &[],
        &[
            "missing_joint.mcap",
            "message 1 on `/joint_states` has no joint `wrist_3_joint`",
        ],
    );
    observe(
        &bag("wrong_type.mcap"),
        &[],
        &[
            "topic `/joint_states` carries `std_msgs/msg/String`",
            "expected sensor_msgs/msg/JointState",
        ],
    );
    observe(
        &bag("clean_test_00.mcap"),
        &["--topic", "/arm/joint_states"],
        &[
            "no message on topic `/arm/joint_states`",
            "/joint_states (sensor_msgs/msg/JointState), /rosout_text (std_msgs/msg/String)",
        ],
    );
    // Currents without the motor model that converts them: an error, never taken as torques.
    observe(
        &bag("clean_test_03_current.mcap"),
        &["--effort", "current"],
        &["needs [input.motor] gear_ratio and torque_constant"],
    );
    // A bag cut before its first message is no log: an error naming the file.
    let cut = tmp.path().join("cut.mcap");
    let bytes = std::fs::read(bag("clean_test_01.mcap")).unwrap();
    std::fs::write(&cut, &bytes[..200]).unwrap();
    observe(&cut, &[], &["cut.mcap", "not a readable MCAP file"]);
}
