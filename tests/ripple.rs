//! Torque ripple (issue 16, item 7): a simulated UR5 unlike its model (`common::mismatched`)
//! whose torque channel carries a ripple at once and twice per motor revolution (gear ratio ×
//! q), as geared drives' do. The calibration identifies its sine and cosine terms from the
//! collision-free motion, jointly with the inertial correction, and compensates them; the
//! residual, the thresholds and detection are then those of an arm without ripple.

mod common;

use common::arm::{motion, DT, V6};
use common::mismatched::{
    assert_push_and_impact_found, push_and_impact, simulate, COULOMB, VISCOUS,
};
use common::mismatched::{friction_known_to_10_percent, labelled_pushes};
use observer_core::CalibrationOptions;
use robots::model::builtin;
use robots::model::ripple::TorqueRipple;
use robots::simulation::{ExternalForce, PointToPoint};
use tauwatch::log::Sample;
use tauwatch::workflow::{fit_detector, replay, Calibrated, CalibrationSetup};

const A: [f64; 6] = [0.0, -1.2, 1.4, -0.5, 1.2, 0.0];
const B: [f64; 6] = [0.6, -0.8, 1.0, -1.0, 1.5, 0.4];
const C: [f64; 6] = [-0.4, -1.0, 1.6, -0.7, 0.9, -0.3];

/// The drives' ripple: joint 1 at once per motor revolution (0.8 sin, −0.4 cos), joint 2 twice
/// (0.5 sin), joint 3 once (0.6 cos); joints 4–6 none. Gears as a UR-sized arm's.
fn true_ripple() -> TorqueRipple<6> {
    let mut r = TorqueRipple::zero(V6::from([100.0, 100.0, 80.0, 60.0, 60.0, 60.0]));
    r.sin1[0] = 0.8;
    r.cos1[0] = -0.4;
    r.sin2[1] = 0.5;
    r.cos1[2] = 0.6;
    r
}

/// A simulated log whose torque channel carries the ripple.
fn with_ripple(
    trajectory: PointToPoint<6>,
    forces: &[ExternalForce],
    seconds: f64,
    seed: u64,
) -> (Vec<Sample<6>>, Vec<robots::simulation::Simulated<6>>) {
    let (log, truth) = simulate(trajectory, forces, seconds, seed);
    let r = true_ripple();
    let log = log
        .into_iter()
        .map(|s| Sample {
            tau: s.tau + r.torque(&s.q),
            ..s
        })
        .collect();
    (log, truth)
}

fn setup() -> CalibrationSetup<6> {
    CalibrationSetup::new(
        builtin::UR5,
        friction_known_to_10_percent(COULOMB, VISCOUS),
        DT,
    )
}

fn calibrated(identify: bool) -> (CalibrationSetup<6>, Calibrated<6>) {
    let (free, _) = with_ripple(motion(A, B, 0.5, 2.5), &[], 3.5, 1);
    let (free2, _) = with_ripple(motion(C, B, 0.5, 2.0), &[], 3.0, 4);
    let (forces, labels) = labelled_pushes(30.0);
    let (push_log, _) = with_ripple(motion(B, C, 0.5, 3.0), &forces, 5.0, 2);
    let mut s = setup();
    if identify {
        s = s.identifying_ripple(true_ripple().gear_ratio);
    }
    let cal = fit_detector(
        &s,
        &[(&free, &[]), (&free2, &[]), (&push_log, &labels)],
        CalibrationOptions::default(),
    )
    .unwrap();
    let run = s
        .with_model(cal.model)
        .with_friction(cal.friction)
        .with_ripple(cal.ripple);
    (run, cal)
}

/// The identified coefficients are the simulated ripple's to 0.1 N·m (of 0.4–0.8 N·m), the
/// harmonics the drives do not have are left at zero or below 0.1 N·m, and with the ripple
/// compensated the moving thresholds of the rippling joints are lower than without.
#[test]
fn the_ripple_is_identified_and_compensated() {
    let (_, with) = calibrated(true);
    let (_, without) = calibrated(false);
    let found = with.ripple.expect("a ripple identified");
    let truth = true_ripple();
    for j in 0..6 {
        for (name, got, want) in [
            ("sin1", found.sin1[j], truth.sin1[j]),
            ("cos1", found.cos1[j], truth.cos1[j]),
            ("sin2", found.sin2[j], truth.sin2[j]),
            ("cos2", found.cos2[j], truth.cos2[j]),
        ] {
            println!("joint {} {name}: {got:.4} (true {want})", j + 1);
            assert!(
                got.is_finite() && (got - want).abs() < 0.1,
                "joint {} {name}",
                j + 1
            );
        }
    }
    let (n_with, n_without) = (
        with.calibration.lpob.moving,
        without.calibration.lpob.moving,
    );
    println!("N1 moving with the ripple compensated {n_with:.3?}, without {n_without:.3?}");
    for j in 0..3 {
        assert!(n_with[j] < n_without[j], "joint {}", j + 1);
    }
}

/// With the ripple compensated, a test motion with a push on link 3 and an impact on link 2
/// gives exactly the two events, right kind and link, no false alarm, the impact within 10 ms.
#[test]
fn detection_holds_with_the_ripple_compensated() {
    let (run, cal) = calibrated(true);
    let (log, sim) = with_ripple(motion(C, A, 0.5, 3.0), &push_and_impact(), 4.5, 3);
    let mut m = run.monitor(cal.calibration.supervisor_options()).unwrap();
    let r = replay(&mut m, &log).unwrap();
    assert_push_and_impact_found("ripple", &sim, &r.episodes);
}
