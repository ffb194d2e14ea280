//! Flags that cannot apply are refused, never ignored (issue 37, finding 5): `check -o`
//! (check writes no file), `--topic` and `--time` on a log that is not a ROS 2 bag, and a
//! bag message that names one of the arm's joints twice. Each was accepted with exit 0.

mod common;

use common::cli::{fails_with, s, session};

#[test]
fn check_refuses_an_output_file_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("detector.toml");
    let free = session("clean").join("calib_free.csv.gz");
    fails_with(
        &["check", "--robot", "ur5", "--free", s(&free), "-o", s(&out)],
        &["check writes no file", "-o applies to calibrate"],
    );
    assert!(!out.exists());
}

#[test]
fn a_bags_topic_or_time_on_a_csv_log_is_refused() {
    let log = session("clean").join("test_00.csv.gz");
    for extra in [["--topic", "/arm/joint_states"], ["--time", "log"]] {
        let mut args = vec![
            "observe",
            "--robot",
            "ur5",
            "--lpob-threshold",
            "5",
            "--impact-threshold",
            "5",
        ];
        args.extend(extra);
        args.push(s(&log));
        fails_with(
            &args,
            &["test_00.csv.gz", "not a ROS 2 bag", "apply to bags only"],
        );
    }
}

#[test]
fn a_bag_message_naming_a_joint_twice_is_refused() {
    let bag = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/bags/duplicate_joint.mcap");
    fails_with(
        &[
            "observe",
            "--robot",
            "ur5",
            "--lpob-threshold",
            "5",
            "--impact-threshold",
            "5",
            s(&bag),
        ],
        &["duplicate_joint.mcap", "names joint `elbow_joint` twice"],
    );
}
