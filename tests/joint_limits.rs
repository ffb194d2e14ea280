//! Issue 16: an arm's description can carry limits that are not the arm's. The M0609's ROS 1
//! URDF rates every joint 30 N·m and 1.571 rad/s; its shoulder carries 85 N·m in free motion,
//! and a 260 N impact on its wrist (joint 5 at 9.9 rad/s for one 100 Hz row, the shoulder at
//! 110 N·m) was rejected sample by sample as faults, the observers stopped, and the impact was
//! missed. Here: `check` and `calibrate` name such limits and `calibrate` writes the ones the
//! logs need as `[limits]`; and one sample rejected for its speed no longer makes the rows after
//! it look like position glitches.

mod common;

use nalgebra::SVector;
use observer_core::{
    FaultReason, NoFriction, ObserverOptions, SampleLimits, Signal, SupervisorOptions,
};

fn ur5_urdf() -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(root.join("robots/urdf/ur5_robot.urdf")).unwrap()
}

fn calib_free() -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    root.join("tests/fixtures/sessions/clean/calib_free.csv.gz")
        .display()
        .to_string()
}

/// Every joint rated 30 N·m and 1.571 rad/s, on the vendored `clean` session's UR5 (its
/// shoulder carries more than 30 N·m): `calibrate` says the limits are placeholders and
/// writes the defaults (50 rad/s, 1e4 N·m) as `[limits]`, which reads back (a negative one
/// is refused by its key). Only
/// the shoulder's effort set to 20 N·m, the other joints as the UR5's URDF: that joint alone
/// is raised, to 3 × the logs' peak. The UR5's own URDF: nothing said, no `[limits]`.
#[test]
fn limits_the_logs_exceed_are_named_and_written() {
    let text = ur5_urdf();
    let limit = regex_lite(&text);
    let dir = tempfile::tempdir().unwrap();
    let placeholder = dir.path().join("placeholder.urdf");
    let mut alike = text.clone();
    for l in &limit {
        alike = alike.replace(
            l,
            r#"<limit effort="30" lower="-6.28" upper="6.28" velocity="1.571"/>"#,
        );
    }
    std::fs::write(&placeholder, alike).unwrap();
    let one_low = dir.path().join("one_low.urdf");
    std::fs::write(
        &one_low,
        text.replacen(r#"effort="150.0""#, r#"effort="20.0""#, 2)
            .replacen(r#"effort="20.0""#, r#"effort="150.0""#, 1),
    )
    .unwrap();
    let own = dir.path().join("ur5.urdf");
    std::fs::write(&own, &text).unwrap();
    for (urdf, expect) in [
        (&placeholder, "placeholders"),
        (&one_low, "joint 2: the logs reach a torque of"),
        (&own, ""),
    ] {
        let out_toml = dir.path().join(format!(
            "{}.toml",
            urdf.file_stem().unwrap().to_string_lossy()
        ));
        let (code, out, err) = common::cli::run(&[
            "calibrate",
            "--urdf",
            &urdf.display().to_string(),
            "--free",
            &calib_free(),
            "-o",
            &out_toml.display().to_string(),
        ]);
        assert_eq!(code, 0, "{err}");
        let said: Vec<&str> = out
            .lines()
            .filter(|l| l.contains("<limit") || l.contains("placeholders"))
            .collect();
        let file = std::fs::read_to_string(&out_toml).unwrap();
        let cfg = tauwatch::settings::DetectorFile::read(&out_toml).unwrap();
        if expect.is_empty() {
            assert!(said.is_empty(), "{said:?}");
            assert!(cfg.limits.is_none(), "{file}");
            continue;
        }
        assert_eq!(said.len(), 1, "{}: {out}", urdf.display());
        assert!(said[0].contains(expect), "{}", said[0]);
        let l = cfg.limits.expect("[limits] written");
        if expect == "placeholders" {
            assert!(l.max_velocity.iter().all(|v| *v == 50.0), "{l:?}");
            assert!(l.max_torque.iter().all(|v| *v == 1e4), "{l:?}");
            // A limit that is no limit is refused with its key.
            let bad = file.replacen("max_torque = [10000.0,", "max_torque = [-5.0,", 1);
            assert_ne!(bad, file);
            let e = tauwatch::settings::DetectorFile::from_toml_str(&bad, &out_toml)
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("limits") && e.contains("max_torque") && e.contains("-5"),
                "{e}"
            );
        } else {
            // Joint 2: 3 × a peak above 20 N·m (and below the UR5's 150); the rest the URDF's.
            assert!(l.max_torque[1] > 60.0 && l.max_torque[1] < 450.0, "{l:?}");
            assert_eq!(l.max_torque[0], 450.0, "{l:?}");
            assert_eq!(l.max_torque[3], 84.0, "{l:?}");
            assert!((l.max_velocity[0] - 9.45).abs() < 1e-9, "{l:?}");
        }
    }
}

/// The `<limit …/>` elements of a URDF's text.
fn regex_lite(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(a) = rest.find("<limit ") {
        let b = a + rest[a..].find("/>").unwrap() + 2;
        out.push(rest[a..b].to_string());
        rest = &rest[b..];
    }
    assert_eq!(out.len(), 6);
    out
}

/// 100 Hz, joint 5 moving at 0.5 rad/s, and for one row at 5 rad/s (an impact's spike past a
/// 4.7 rad/s limit): the positions integrate those speeds, so the rows after the spike are
/// 0.045 rad further on than the last valid row's speed accounts for. Exactly one sample is
/// rejected (the spike, for its speed); none for a position step, and the observers never
/// stop (every fault bridged). Before, each row after it failed the step check against the
/// last valid row until the observers stopped.
#[test]
fn a_sample_rejected_for_its_speed_leaves_the_rows_after_it_alone() {
    let dt = 0.01;
    let limits = SampleLimits::<f64, 6>::from_joint_limits([Some(1.571); 6], [Some(1e3); 6]);
    let mut monitor = filters::paper::paper_monitor(
        robots::ChainDynamics::new(robots::model::builtin::UR5),
        NoFriction,
        ObserverOptions::new(dt),
        SupervisorOptions::new(SVector::repeat(1e3), SVector::repeat(1e3)),
    )
    .unwrap()
    .with_sample_limits(limits)
    .unwrap();
    let (mut q5, mut last_qd) = (0.3, 0.5);
    let mut faults = Vec::new();
    for k in 0..200 {
        let qd5 = if k == 100 { 5.0 } else { 0.5 };
        if k > 0 {
            q5 += 0.5 * dt * (qd5 + last_qd);
        }
        last_qd = qd5;
        let mut q = SVector::<f64, 6>::from([0.0, -1.2, 1.0, -1.0, 0.0, 0.0]);
        q[4] = q5;
        let mut qd = SVector::<f64, 6>::zeros();
        qd[4] = qd5;
        let o = monitor.step(&q, &qd, &SVector::zeros());
        if let Some(f) = o.fault {
            faults.push((k, f));
        }
    }
    assert_eq!(faults.len(), 1, "{faults:?}");
    let (k, f) = faults[0];
    assert_eq!(
        (k, f.signal, f.reason, f.joint, f.bridged),
        (100, Signal::Velocity, FaultReason::Limit, 5, true)
    );
}
