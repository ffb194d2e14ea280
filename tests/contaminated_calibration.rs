//! A log given to the calibration as free of forces that holds one, or pushes nobody labelled
//! in a push log (issue 37, finding 4): the calibration names each event it finds there, with
//! its time and size, and leaves it out of the fits, the thresholds and the checks; on the
//! README's own calibration logs it finds none.
//!
//! What is measured here (the vendored friction session, its friction identified from its
//! sweeps as the README does):
//! - `test_02`, which holds a push on link 2 (2.647–4.217 s, 6.0 N·m at most on joint 1) and a
//!   100 N·m collision at 5.064 s, given as `--free`: both are named (2.829–4.067 s, joint 1
//!   −6.10 N·m; 5.065–5.141 s, joint 2 −100.3 N·m), and `check` no longer blames a joint's
//!   torque constant for them (at 7798144 it named joint 1's, 1.20 × the model's).
//! - The README's push log with 1 of its 3 labels: the two others are named (13.989–15.421 s
//!   and 17.311–18.142 s; labelled 13.725–15.474 and 17.092–18.181) and joint 2's N1 is that of
//!   the fully labelled calibration (moving 0.805 against 0.805, at rest 4.11 against 3.75
//!   N·m); at 7798144 they were fitted as free motion, the model's residual RMS 0.05 → 0.72
//!   N·m, and joint 2's moving N1 was 27.4 N·m (34×).

mod common;

use common::cli::{calibrate_friction_session, run, s, session};
use std::path::Path;

/// The lines of a calibration's report that name an unlabelled force.
fn named(stdout: &str) -> Vec<&str> {
    stdout
        .lines()
        .filter(|l| l.contains("where none is labelled"))
        .collect()
}

/// The thresholds a calibration wrote: N1 at rest and moving.
fn n1(detector: &Path) -> ([f64; 6], [f64; 6]) {
    let text = std::fs::read_to_string(detector).unwrap();
    let file = tauwatch::settings::DetectorFile::from_toml_str(&text, detector).unwrap();
    let t = file.supervisor.lpob_thresholds;
    (t.rest.into(), t.moving.into())
}

#[test]
fn a_push_and_a_collision_in_a_free_log_are_named_and_left_out() {
    let tmp = tempfile::tempdir().unwrap();
    calibrate_friction_session(tmp.path());
    let friction = tmp.path().join("friction.toml");
    let out = tmp.path().join("detector.toml");
    let log = session("friction").join("test_02.csv.gz");
    for command in [vec!["calibrate", "-o", s(&out)], vec!["check"]] {
        let mut args = command.clone();
        args.extend([
            "--robot",
            "ur5",
            "--free",
            s(&log),
            "--friction",
            s(&friction),
        ]);
        let (code, stdout, err) = run(&args);
        assert_eq!(code, 0, "{err}");
        let said = named(&stdout);
        assert_eq!(said.len(), 2, "{command:?}: {said:?}");
        // The push (true 2.647–4.217 s), then the collision (true 5.064–5.086 s).
        assert!(
            said[0].contains("a force from 2.8") && said[0].contains("joint 1: -6"),
            "{said:?}"
        );
        assert!(
            said[1].contains("a force from 5.06") && said[1].contains("joint 2: -100."),
            "{said:?}"
        );
        assert!(said[0].contains("excluded from the fits and the thresholds"));
        // The checks run without them: no constant is blamed for their torque.
        assert!(
            !stdout.contains("constant, or the model's inertia"),
            "{stdout}"
        );
    }
    // Excluded, neither sets N1: every moving N1 stays under 1.5 N·m (measured at most 1.06,
    // joint 1), a fortieth of the collision's 62 N·m. Taken as free motion, as at 14eb690,
    // the collision set joint 3's to 124.7 N·m.
    let (_, moving) = n1(&out);
    assert!(moving.iter().all(|v| *v < 1.5), "moving N1 {moving:?}");
}

#[test]
fn unlabelled_pushes_in_a_push_log_are_named_and_left_out() {
    let tmp = tempfile::tempdir().unwrap();
    let all = calibrate_friction_session(tmp.path());
    let friction = tmp.path().join("friction.toml");
    let dir = session("friction");
    let labels = std::fs::read_to_string(dir.join("calib_push.labels.csv")).unwrap();
    // The header and the first push only (link 5, 10.090–11.642 s).
    let one = tmp.path().join("one.labels.csv");
    std::fs::write(
        &one,
        labels.lines().take(2).collect::<Vec<_>>().join("\n") + "\n",
    )
    .unwrap();
    let out = tmp.path().join("one.toml");
    let (code, stdout, err) = run(&[
        "calibrate",
        "--robot",
        "ur5",
        "--free",
        s(&dir.join("calib_free.csv.gz")),
        "--push",
        s(&dir.join("calib_push.csv.gz")),
        "--labels",
        s(&one),
        "--friction",
        s(&friction),
        "-o",
        s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    let said = named(&stdout);
    assert_eq!(said.len(), 2, "{said:?}");
    // Labelled in the full file: 13.725–15.474 s and 17.092–18.181 s.
    assert!(
        said[0].contains("calib_push") && said[0].contains("a force from 13.9"),
        "{said:?}"
    );
    assert!(said[1].contains("a force from 17.3"), "{said:?}");
    // Joint 2's N1 as the fully labelled calibration's: moving within 5 % (measured equal to
    // 3 digits), at rest within 25 % (measured +10 %: the pushes' first tenths of a second,
    // under the noise, stay in).
    let (rest, moving) = n1(&out);
    let (rest_all, moving_all) = n1(&all);
    assert!(
        (moving[1] / moving_all[1] - 1.0).abs() < 0.05,
        "{moving:?} vs {moving_all:?}"
    );
    assert!(
        (rest[1] / rest_all[1] - 1.0).abs() < 0.25,
        "{rest:?} vs {rest_all:?}"
    );
}

#[test]
fn the_readmes_calibration_logs_hold_no_unlabelled_force() {
    let tmp = tempfile::tempdir().unwrap();
    // `calibrate_friction_session` runs the README's commands and checks they succeed; run
    // its calibrate again to read what it says.
    let detector = calibrate_friction_session(tmp.path());
    let dir = session("friction");
    let (free, push, labels) = (
        dir.join("calib_free.csv.gz"),
        dir.join("calib_push.csv.gz"),
        dir.join("calib_push.labels.csv"),
    );
    let friction = tmp.path().join("friction.toml");
    let (code, stdout, err) = run(&[
        "check",
        "--robot",
        "ur5",
        "--free",
        s(&free),
        "--push",
        s(&push),
        "--labels",
        s(&labels),
        "--friction",
        s(&friction),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(!stdout.contains("where none is labelled"), "{stdout}");
    assert!(detector.exists());
}
