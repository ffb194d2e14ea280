//! Issue 16, item 1: a URDF far from the arm, and a prior chosen from the data. A simulated UR5
//! whose upper arm, forearm and first wrist are 50–70 % heavier than its URDF is calibrated on
//! seven slow collision-free moves with the URDF as the model. The fit's prior on the inertial
//! parameters is chosen among 10, 20, 50 and 100 % of each parameter's scale by blocked
//! cross-validation (`robots::inertial_id::PRIOR_WIDENINGS`): each of five folds of 1 s blocks
//! is predicted by the fit on the others, with the bodies made physical as the model will carry
//! them, and the narrowest prior within one standard error of the best is kept.
//!
//! A prior chosen by its evidence (MacKay's marginal likelihood over the same widenings) was
//! tried before and rejected: on the paper scenarios' single-motion calibrations, whose model
//! errors are correlated in time, it widened the prior and the scenarios found 4 of their 5
//! events. So did this cross-validation while it predicted with the fit's raw solution: at
//! 100 % the wrist bodies' fits were not physical, the model kept their URDF values while the
//! other bodies had been fitted around the unphysical ones, and the test motions' residual rose
//! to 8 N·m. Predicting with the physical model (bodies held at the URDF's are refitted
//! without) keeps 10 % there, and the scenarios unchanged (`tests/cli_outputs.rs`).

mod common;

use common::free_motion::{episodes, tour, twice_as_fast};
use common::pipeline::DT;
use robots::builtin;
use tauwatch::scenarios::Noise;
use tauwatch::workflow::{calibrate, no_friction, CalibrationSetup};

/// The moving residual RMS falls from 7.3 N·m to at most 0.1 (measured 0.064; the torque noise
/// through the LPOB is about 0.06), the moving N1 stays at most 1.1 N·m on every joint
/// (measured 0.21–1.05), and two moves twice as fast as the calibration's raise no episode.
/// Individual masses are not all identifiable from gravity and motion (bodies 2–4 trade: the
/// fit gives 11.1, 5.2, 1.8 kg for 13.4, 3.4, 2.1), so the test is on what the detector sees.
#[test]
fn a_urdf_far_from_the_arm_is_corrected_where_the_logs_see_it() {
    let ur5 = builtin::UR5;
    let mut plant = ur5;
    for (i, k) in [(1usize, 1.6), (2, 1.5), (3, 1.7)] {
        plant.joints[i].mass *= k;
        plant.joints[i].inertia *= k;
    }
    let mut rng = Noise::new(3);
    let calib = tour(&plant, 2.5, &mut rng);
    let logs: Vec<_> = calib.iter().map(|l| (l.as_slice(), &[][..])).collect();
    let setup = CalibrationSetup::new(ur5, no_friction(), DT);
    let cal = calibrate(&setup, &logs, observer_core::CalibrationOptions::default()).unwrap();
    let fit = cal.inertial.as_ref().unwrap();
    let masses: Vec<f64> = cal.model.joints.iter().map(|j| j.mass).collect();
    let n1 = cal.calibration.lpob.moving;
    println!(
        "moving RMS {:.3} -> {:.3} N·m; prior widened {}; masses {masses:.2?}; N1 moving {:.3?}",
        fit.rms_before,
        fit.rms_after,
        fit.prior_widening,
        n1.as_slice()
    );
    assert!(
        fit.rms_before > 5.0,
        "the URDF is far off: {}",
        fit.rms_before
    );
    assert!(
        fit.rms_after.is_finite() && fit.rms_after <= 0.1,
        "{}",
        fit.rms_after
    );
    assert!(n1.iter().all(|v| v.is_finite() && *v <= 1.1), "{n1}");
    let count: usize = twice_as_fast(&plant, &mut rng)
        .iter()
        .map(|test| episodes(&setup, &cal, test).len())
        .sum();
    assert_eq!(count, 0, "no false alarm at twice the speed");
    assert!(fit.prior_widening >= 2.0, "{}", fit.prior_widening);
}

/// On an arm within 5 % of its URDF (masses ±5 %, centres of mass moved by 1–2 cm:
/// `common::mismatched`), the same moves keep the narrow prior: widening it predicts the
/// held-out blocks no better.
#[test]
fn a_urdf_close_to_the_arm_keeps_the_narrow_prior() {
    let mut rng = Noise::new(4);
    let calib = tour(&common::mismatched::plant_model(), 2.5, &mut rng);
    let logs: Vec<_> = calib.iter().map(|l| (l.as_slice(), &[][..])).collect();
    let setup = CalibrationSetup::new(builtin::UR5, no_friction(), DT);
    let cal = calibrate(&setup, &logs, observer_core::CalibrationOptions::default()).unwrap();
    let fit = cal.inertial.as_ref().unwrap();
    println!(
        "moving RMS {:.3} -> {:.3} N·m; prior widened {}",
        fit.rms_before, fit.rms_after, fit.prior_widening
    );
    assert_eq!(fit.prior_widening, 1.0);
}

/// A body far lighter than its URDF (the first wrist at 20 % of its mass): a fit that asks
/// for less than half the URDF's mass is not kept, the body stays at the URDF's and the others
/// are refitted without its columns. The calibration completes, says the body was kept and
/// that the logs did not excite it (every ratio 1), and its model is the URDF's.
#[test]
fn a_body_the_fit_cannot_make_physical_is_held_at_the_urdf() {
    let ur5 = builtin::UR5;
    let mut plant = ur5;
    plant.joints[3].mass *= 0.2;
    plant.joints[3].inertia *= 0.2;
    let mut rng = Noise::new(6);
    let calib = tour(&plant, 2.5, &mut rng);
    let logs: Vec<_> = calib.iter().map(|l| (l.as_slice(), &[][..])).collect();
    let setup = CalibrationSetup::new(ur5, no_friction(), DT);
    let cal = calibrate(&setup, &logs, observer_core::CalibrationOptions::default()).unwrap();
    let fit = cal.inertial.as_ref().unwrap();
    println!(
        "prior widened {}; kept {:?}; dm {:.3?}; RMS {:.3} -> {:.3} N·m",
        fit.prior_widening, fit.kept_urdf, fit.delta_mass, fit.rms_before, fit.rms_after
    );
    assert!(fit.kept_urdf[3]);
    assert_eq!(cal.model.joints[3], ur5.joints[3]);
    let e = fit.excitation.as_ref().expect("the excitation is reported");
    let b = &e.bodies[3];
    assert!(std::iter::once(b.mass)
        .chain(b.first_moment)
        .chain(b.inertia)
        .all(|r| r == 1.0));
}
