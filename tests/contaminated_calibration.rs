//! A log given to the calibration as free of forces that holds one (issue 37, finding 4): the
//! calibration names each event it finds there, with its time and size, and leaves it out of
//! the fits and the thresholds; on the README's own calibration logs it finds none.
//!
//! What is measured here (the vendored friction session): `test_02`, which holds a push on
//! link 2 (6 N·m at most on joint 1) and a 100 N·m collision at 5.066 s, given as `--free`:
//! the collision is named, 5.066–5.112 s, its peak on joint 3 −62 N·m. The push is not: the
//! first fit absorbs part of it, and what is left stays under twice the level the log's own
//! residual sets (that part of the finding stays open).

mod common;

use common::cli::{calibrate_friction_session, run, s, session};

#[test]
fn a_collision_in_a_free_log_is_named_and_left_out() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("detector.toml");
    let log = session("friction").join("test_02.csv.gz");
    for command in [vec!["calibrate", "-o", s(&out)], vec!["check"]] {
        let mut args = command.clone();
        args.extend(["--robot", "ur5", "--free", s(&log)]);
        let (code, stdout, err) = run(&args);
        assert_eq!(code, 0, "{err}");
        let said: Vec<&str> = stdout
            .lines()
            .filter(|l| l.contains("where none is labelled"))
            .collect();
        assert_eq!(said.len(), 1, "{command:?}: {said:?}");
        assert!(
            said[0].contains("a force from 5.06") && said[0].contains("joint 3: -6"),
            "{said:?}"
        );
        assert!(said[0].contains("excluded from the fits and the thresholds"));
    }
    // Excluded, the collision no longer sets N1: joint 3's moving N1 stays under a fifth of
    // the collision's 62 N·m there (measured 7.35 N·m, joint 2's 17.05: the unlabelled push
    // and the friction this run does not compensate set them). Taken as free motion, as at
    // 14eb690, the collision set them to 124.7 and 198.9 N·m.
    let text = std::fs::read_to_string(&out).unwrap();
    let file = tauwatch::settings::DetectorFile::from_toml_str(&text, &out).unwrap();
    let n1 = file.supervisor.lpob_thresholds.moving;
    assert!(n1[2] < 0.2 * 62.0, "joint 3's moving N1 {n1:?}");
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
