//! Friction identified from a calibration in which a joint moved one way only (issue 16,
//! item 1: identification from ordinary motion). Coulomb friction is odd in q̇ and the offset
//! even; seen in one direction they enter every row as their sum, and the fit cannot tell them
//! apart. The reallike `gaps` arm's shoulder moved up only in its `calib_free`, the fit split
//! the sum into F_c = 1.11 N·m and an offset of −1.15 N·m, and every test motion down met a
//! compensation 2.3 N·m wrong (13 false alarms). A joint seen one way only now keeps its
//! offset at 0 (the friction taken as symmetric), and `calibrate` says so.
//!
//! The plant is the mismatched UR5 of `common::mismatched` with heavy friction; the observer
//! starts without any (`no_friction`) and identifies it. Expected values: a log without any
//! force has no episode, so every episode on it is a false alarm.

mod common;

use common::arm::{motion, DT};
use common::mismatched::{joint_friction, plant_model, simulate_with};
use observer_core::CalibrationOptions;
use robots::model::builtin;
use robots::simulation::PointToPoint;
use tauwatch::log::Sample;
use tauwatch::workflow::{
    fit_detector, no_friction, replay, CalibrationSetup, FRICTION_SIGN_SCALE,
};

const COULOMB: [f64; 6] = [5.0, 4.0, 3.0, 1.0, 1.0, 1.0];
const VISCOUS: [f64; 6] = [6.0, 6.0, 4.0, 1.5, 1.5, 1.5];

/// Calibration poses: joint 2 (the shoulder) goes up from each to the next, every other joint
/// goes both ways over the three moves.
const POSES: [[f64; 6]; 4] = [
    [0.0, -1.2, 1.4, -0.5, 1.2, 0.0],
    [0.6, -1.0, 1.0, -1.0, 1.5, 0.4],
    [-0.4, -0.8, 1.6, -0.7, 0.9, -0.3],
    [0.5, -0.6, 1.1, -0.4, 1.4, 0.3],
];

fn simulate(trajectory: PointToPoint<6>, seconds: f64, seed: u64) -> Vec<Sample<6>> {
    let mut friction = joint_friction(COULOMB, VISCOUS);
    friction.epsilon = nalgebra::SVector::repeat(FRICTION_SIGN_SCALE);
    simulate_with(plant_model(), friction, trajectory, &[], seconds, seed).0
}

/// Property: calibrated on three moves in which the shoulder (joint 2) only rises, the fit
/// marks joint 2 one-way and no other, and leaves joint 2's offset at exactly 0; the arm
/// moving back down from the last pose to the first, which no calibration row saw for joint 2,
/// raises no false alarm.
#[test]
fn a_joint_seen_moving_one_way_keeps_a_symmetric_friction() {
    let there: Vec<Vec<Sample<6>>> = (0..3)
        .map(|k| simulate(motion(POSES[k], POSES[k + 1], 0.5, 2.5), 4.0, k as u64 + 1))
        .collect();
    let setup = CalibrationSetup::new(builtin::UR5, no_friction(), DT).identifying_friction();
    let logs: Vec<(&[Sample<6>], &[tauwatch::log::Label])> =
        there.iter().map(|l| (l.as_slice(), &[][..])).collect();
    let cal = fit_detector(&setup, &logs, CalibrationOptions::default()).unwrap();
    let delta = cal
        .inertial
        .as_ref()
        .and_then(|g| g.friction_delta)
        .expect("friction identified");
    for (j, d) in delta.iter().enumerate() {
        println!(
            "joint {}: one way {}, Coulomb {:.3}, viscous {:.3}, offset {:.3}",
            j + 1,
            d.one_way,
            d.coulomb,
            d.viscous,
            d.offset
        );
        assert_eq!(d.one_way, j == 1, "joint {}", j + 1);
    }
    assert_eq!(delta[1].offset, 0.0);
    let back = simulate(motion(POSES[3], POSES[0], 0.5, 2.5), 4.0, 9);
    let s = setup.with_model(cal.model).with_friction(cal.friction);
    let mut m = s.monitor(cal.calibration.supervisor_options()).unwrap();
    let r = replay(&mut m, &back).unwrap();
    for e in &r.episodes {
        println!("{e}");
    }
    assert!(r.faults.is_empty());
    assert_eq!(r.episodes.len(), 0, "false alarms on the motion back");
}

/// Property: `calibrate` names the joints that moved one way only. The vendored `friction`
/// session's `calib_free` moves joint 1 one way only (no row with q̇₁ > 0.005 rad/s) and every
/// other joint both ways; calibrated from it alone (no sweeps, so friction from the motion),
/// the report names joint 1 and no other, and the file it writes has joint 1's offset at 0.
#[test]
fn calibrate_names_a_joint_seen_moving_one_way() {
    use common::cli::{run, s, session};
    let dir = session("friction");
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("detector.toml");
    let (code, text, err) = run(&[
        "calibrate",
        "--robot",
        "ur5",
        "--free",
        s(&dir.join("calib_free.csv.gz")),
        "-o",
        s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    let line = text
        .lines()
        .find(|l| l.contains("moved one way only"))
        .unwrap_or_else(|| panic!("no one-way sentence in:\n{text}"));
    println!("{line}");
    assert!(
        line.trim_start().starts_with("joint 1 moved one way only"),
        "{line}"
    );
    let d = tauwatch::settings::DetectorFile::read(&out).unwrap();
    let joint1 = d.friction.joints[0];
    assert_eq!(joint1.offset, 0.0);
}
