//! Finite but absurd settings (issue 37, finding 2) are refused where they are read, in one
//! line naming the file, the key, the value and the range: each was accepted with exit 0
//! before, and detected nothing, or everything. A log watched for less than half its samples
//! exits with code 3, and one with more than 1 % of its samples beyond the joint limits is
//! an error. The detector is the README's, calibrated on the vendored friction session.

mod common;

use std::path::{Path, PathBuf};

use common::cli::{calibrate_friction_session, csv_rows, run, s, session};

struct Fixture {
    _tmp: tempfile::TempDir,
    dir: PathBuf,
    detector: String,
    log: PathBuf,
}

fn fixture() -> Fixture {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
    let detector = std::fs::read_to_string(calibrate_friction_session(&dir)).unwrap();
    let log = session("friction").join("test_02.csv.gz");
    Fixture {
        _tmp: tmp,
        dir,
        detector,
        log,
    }
}

/// `observe` with the detector file edited by `edit`; returns the exit code and stderr.
fn observe_edited(f: &Fixture, name: &str, edit: impl Fn(&str) -> String) -> (i32, String) {
    let path = f.dir.join(format!("{name}.toml"));
    std::fs::write(&path, edit(&f.detector)).unwrap();
    let (code, _, err) = run(&["observe", "--config", s(&path), s(&f.log)]);
    (code, err)
}

/// Replaces the first line that starts with `key =` by `key = value`.
fn set(text: &str, key: &str, value: &str) -> String {
    let mut done = false;
    text.lines()
        .map(|l| {
            if !done && l.starts_with(&format!("{key} =")) {
                done = true;
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

fn refused(code: i32, err: &str, needles: &[&str]) {
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.len() <= 400, "{} characters: {err}", err.len());
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
}

#[test]
fn absurd_settings_are_refused_by_key_value_and_range() {
    let f = fixture();
    // The file as calibrate wrote it runs.
    let (code, err) = observe_edited(&f, "as_written", str::to_string);
    assert_eq!(code, 0, "{err}");
    let six = |v: &str| format!("[{v}, {v}, {v}, {v}, {v}, {v}]");
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "thresholds",
            set(&f.detector, "rest", &six("1e300")),
            vec![
                "supervisor.lpob_thresholds.rest[1] = 1e300",
                "below joint 1's rated torque, 150 N·m",
            ],
        ),
        (
            "epsilon",
            set(&f.detector, "epsilon", "1e300"),
            vec!["friction.epsilon[1] = 1e300", "below 1 rad/s"],
        ),
        (
            "viscous",
            set(&f.detector, "viscous", "1e12"),
            vec![
                "friction.joints[1].viscous = 1000000000000",
                "150 N·m per rad/s",
            ],
        ),
        (
            "payload",
            f.detector.replace(
                "\n[supervisor]\n",
                "\n[payload]\nmass = 1e6\ncom = [0.0, 0.0, 0.05]\n\n[supervisor]\n",
            ),
            vec![
                "payload.mass = 1000000",
                "3 × the ur5's rated payload, 15 kg",
            ],
        ),
        (
            "spread",
            set(&f.detector, "offset", &six("1000.0")),
            vec![
                "model_spread = ",
                "a spread of the rest torque below joint 1's rated torque",
            ],
        ),
        (
            "limits",
            f.detector.replace(
                "\n[calibration]\n",
                &format!(
                    "\n[limits]\nmax_velocity = {}\nmax_torque = {}\n\n[calibration]\n",
                    six("3.0"),
                    six("1.0")
                ),
            ),
            vec!["[limits] max_torque[1] = 1 over 3"],
        ),
    ];
    for (name, text, needles) in cases {
        assert_ne!(text, f.detector, "{name}: the edit did not apply");
        let (code, err) = observe_edited(&f, name, |_| text.clone());
        refused(code, &err, &needles);
        assert!(err.contains(&format!("{name}.toml")), "{err}");
    }
}

/// `[limits]` of 0.01 rad/s, below what the log's arm reaches on most samples: an error once
/// more than 1 % of the samples are beyond them (4132 of 6255 here), naming the first.
/// Half the log's rows NaN: reported, and exit code 3 with how much was watched.
#[test]
fn limits_the_log_exceeds_are_an_error_and_a_half_watched_log_exits_3() {
    let f = fixture();
    let slow = f.detector.replace(
        "\n[calibration]\n",
        "\n[limits]\nmax_velocity = [0.01, 0.01, 0.01, 0.01, 0.01, 0.01]\nmax_torque = [450.0, 450.0, 450.0, 84.0, 84.0, 84.0]\n\n[calibration]\n",
    );
    let (code, err) = observe_edited(&f, "slow", |_| slow.clone());
    refused(
        code,
        &err,
        &["samples beyond the joint limits", "over 1 %", "velocity"],
    );
    // Rows 1000–4999 NaN: 4000 of 6255 samples rejected.
    let rows = csv_rows(&tauwatch::log::read_log::<6>(&f.log).unwrap());
    let nan = vec!["nan"; 18].join(",");
    let text: Vec<String> = rows
        .iter()
        .enumerate()
        .map(|(k, r)| {
            if (1000..5000).contains(&k) {
                format!("{},{nan}", r.split(',').next().unwrap())
            } else {
                r.clone()
            }
        })
        .collect();
    let log = f.dir.join("half.csv");
    std::fs::write(
        &log,
        format!(
            "t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,tau1,tau2,tau3,tau4,tau5,tau6\n{}\n",
            text.join("\n")
        ),
    )
    .unwrap();
    let config = f.dir.join("detector.toml");
    let (code, out, err) = run(&["observe", "--config", s(&config), s(&log)]);
    assert_eq!(code, 3, "{out}\n{err}");
    assert!(err.contains("half watched 2255 of 6255 samples"), "{err}");
    assert!(
        out.contains("not watched from 1.005 s to 4.999 s (3995 sample(s)"),
        "{out}"
    );
}

/// A URDF link of 1e308 kg, and a cycle of joints beside the arm's tree, are refused where the
/// URDF is read (by `calibrate` here), naming the link.
#[test]
fn a_urdf_body_beyond_any_arm_and_a_cycle_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let ur5 = std::fs::read_to_string(root.join("robots/urdf/ur5_robot.urdf")).unwrap();
    let free = session("clean").join("calib_free.csv.gz");
    let calibrate = |name: &str, text: String, needles: &[&str]| {
        let urdf = tmp.path().join(format!("{name}.urdf"));
        std::fs::write(&urdf, text).unwrap();
        let out = tmp.path().join(format!("{name}.toml"));
        let (code, _, err) = run(&[
            "calibrate",
            "--urdf",
            s(&urdf),
            "--free",
            s(&free),
            "-o",
            s(&out),
        ]);
        refused(code, &err, needles);
        assert!(!out.exists());
    };
    let heavy = ur5.replacen("<mass value=\"3.7\"/>", "<mass value=\"1e308\"/>", 1);
    assert_ne!(heavy, ur5);
    calibrate("heavy", heavy, &["1e308", "expected at most 1e4 kg"]);
    let cycle = ur5.replace(
        "</robot>",
        "<link name=\"a\"/><link name=\"b\"/>\
         <joint name=\"ab\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\
         <joint name=\"ba\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint></robot>",
    );
    calibrate("cycle", cycle, &["a cycle of joints", "not a tree"]);
}

/// A filter edited by hand in a calibrated detector leaves thresholds set where another
/// filter's residual peaked: `observe` refuses it, naming the key and the filter calibrated
/// with. Without the calibration's record (thresholds of one's own) the filter is the user's.
#[test]
fn a_filter_edited_by_hand_is_refused_since_its_thresholds_no_longer_fit() {
    let f = fixture();
    let (code, err) = observe_edited(&f, "lpob_25", |d| {
        d.replacen("lpob_hz = 19.5", "lpob_hz = 25.0", 1)
    });
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("filters.lpob_hz")
            && err.contains("25 Hz")
            && err.contains("calibrated with 19.5 Hz"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    let (code, err) = observe_edited(&f, "own_thresholds", |d| {
        let mut doc: toml_edit::DocumentMut = d.parse().unwrap();
        doc.remove("calibration");
        doc.to_string()
            .replacen("lpob_hz = 19.5", "lpob_hz = 25.0", 1)
    });
    assert_eq!(code, 0, "{err}");
}
