//! Issue 16, item 1: a URDF far from the arm. A simulated UR5 whose upper arm, forearm and
//! first wrist are 50–70 % heavier than its URDF is calibrated on seven slow collision-free
//! moves with the URDF as the model. The fit's prior (10 % of each parameter's scale, weighted
//! by the noise the logs leave) holds only where the logs say little: where they see the error,
//! they outweigh it.
//!
//! A prior weight chosen from the data by its evidence (MacKay's marginal likelihood over
//! widenings of 1, 2, 5 and 10) was tried: it widened the prior 10 × here, but it also widened
//! it (by how much was not recorded) on the paper scenarios' single-motion calibrations, whose
//! model errors are correlated in time. There the paper's four scenarios found 4 of their 5
//! events (a collision missed) and named the right link in 1 of 4 (5 of 5 before). It is not
//! used.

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
        "moving RMS {:.3} -> {:.3} N·m; masses {masses:.2?}; N1 moving {:.3?}",
        fit.rms_before,
        fit.rms_after,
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
}
