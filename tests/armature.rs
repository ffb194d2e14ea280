//! Issue 16, item 1: the rotor inertia (armature) of real drives, which a URDF lacks: gear
//! ratio² × the motor's rotor inertia adds to M(q)'s diagonal, and the observer, without it,
//! reports I_a·q̈ as an external torque. A simulated UR5 whose drives carry it is calibrated on
//! slow collision-free motions, identifying it jointly with the inertial correction; the truth
//! is the simulated plant's armature.

mod common;

use common::free_motion::{episodes, tour, twice_as_fast};
use common::session_run::DT;
use robots::model::builtin;
use tauwatch::scenarios::Noise;
use tauwatch::workflow::{fit_detector, no_friction, CalibrationSetup};

/// The simulated drives' rotor inertia at the joint, kg·m² (UR5-sized harmonic drives:
/// 101² × 4e-5 and 1e-5 kg·m² rotors).
const ARMATURE: [f64; 6] = [0.4, 0.4, 0.2, 0.1, 0.1, 0.1];

/// Seven slow motions (2.5 s each) calibrate the arm. With `identifying_armature` each joint's
/// rotor inertia comes back within 20 %: a rotor's inertia differs from the links' inertia
/// about the same axis only in how the latter varies with the pose, and the links' is held by
/// the 10 % prior (for joint 2, about 0.2 kg·m² of an arm's 2–3: measured 0.327 for 0.4; the
/// others within 7 %). Two test motions twice as fast raise no episode with it. Without it the
/// thresholds cover the rotors' I_a·q̈ instead (the envelope grows with the motion, so those
/// fast motions raise none either): the moving N1 of joints 3–6 is at least a quarter lower
/// with it (measured 0.43, 0.25, 0.24, 0.18 N·m for 0.68, 0.43, 0.40, 0.50), and no joint's
/// is higher.
#[test]
fn the_drives_rotor_inertia_is_identified_from_ordinary_motion() {
    let mut plant = builtin::UR5;
    for (j, a) in plant.joints.iter_mut().zip(ARMATURE) {
        j.armature = a;
    }
    let mut rng = Noise::new(5);
    let calib = tour(&plant, 2.5, &mut rng);
    let logs: Vec<_> = calib.iter().map(|l| (l.as_slice(), &[][..])).collect();
    let options = observer_core::CalibrationOptions::default();
    let plain = CalibrationSetup::new(builtin::UR5, no_friction(), DT);
    let with = fit_detector(&plain.identifying_armature(), &logs, options).unwrap();
    let without = fit_detector(&plain, &logs, options).unwrap();
    let found = with.inertial.as_ref().and_then(|i| i.armature).unwrap();
    println!("armature found {found:.3?} for {ARMATURE:?}");
    println!(
        "N1 moving with {:.3?}\n           without {:.3?}",
        with.calibration.lpob.moving.as_slice(),
        without.calibration.lpob.moving.as_slice()
    );
    for j in 0..6 {
        assert!(
            (found[j] - ARMATURE[j]).abs() <= 0.2 * ARMATURE[j],
            "joint {}: {} kg·m² for {}",
            j + 1,
            found[j],
            ARMATURE[j]
        );
        assert_eq!(with.model.joints[j].armature, found[j]);
    }
    let mut counts = [0, 0];
    for test in twice_as_fast(&plant, &mut rng) {
        for (k, cal) in [&with, &without].iter().enumerate() {
            counts[k] += episodes(&plain, cal, &test).len();
        }
    }
    println!(
        "episodes at twice the speed: {} identified, {} not",
        counts[0], counts[1]
    );
    assert_eq!(counts[0], 0, "no false alarm with the armature identified");
    for j in 0..6 {
        let (a, b) = (
            with.calibration.lpob.moving[j],
            without.calibration.lpob.moving[j],
        );
        // Joints 1–2 carry little armature against their links' inertia; on 3–6 it is a
        // large share of M_jj, and the thresholds without it cover its I_a·q̈.
        let most = if j < 2 { 1.05 } else { 0.75 };
        assert!(
            a.is_finite() && a <= b * most,
            "joint {}: N1 {a} with, {b} without",
            j + 1
        );
    }
}
