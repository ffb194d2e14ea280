//! Issue 16, item 2, on an arm of large friction: the torque channel's gain and sign per joint
//! when friction, not the model's torque, is most of what a joint's current carries (a real
//! arm's wrist: 3–4 N·m of Coulomb friction and 5 N·m·s/rad of viscous beside 1–2 N·m of
//! gravity). The plant is a simulated UR5 unlike its model (`common::mismatched`) with the
//! friction of the reallike `heavy_friction_100hz` session, calibrated on the seven moves of
//! the tour; its logged torque is the applied torque × [1, 1.3, 1, −1, 1.6, 1] (joint 2's
//! constant 30 % high, joint 4's of the wrong sign, joint 5's 60 % high). The truth is that
//! factor.

mod common;

use common::arm::{motion, DT};
use common::free_motion::TOUR;
use common::mismatched::{joint_friction, plant_model, simulate_with, Noise};
use observer_core::CalibrationOptions;
use robots::model::builtin;
use robots::model::friction::SmoothStribeck;
use tauwatch::log::Sample;
use tauwatch::workflow::{diagnose, fit_detector, no_friction, CalibrationSetup};

/// The logged torque over the applied one, per joint.
const LOGGED_OVER_TRUE: [f64; 6] = [1.0, 1.3, 1.0, -1.0, 1.6, 1.0];

/// The reallike `heavy_friction_100hz` session's joint friction (its `session.json`).
fn heavy_friction() -> SmoothStribeck<f64, 6> {
    joint_friction(
        [6.55, 5.69, 4.42, 3.51, 3.29, 3.61],
        [27.7, 28.6, 16.1, 4.62, 4.65, 5.51],
    )
}

/// The tour's moves with the channel's wrong constants, and `extra` N·m of further torque
/// noise on every joint (a 100 Hz current channel: 0.7–1.4 N·m).
fn logs(extra: f64) -> Vec<Vec<Sample<6>>> {
    let mut noise = Noise(99);
    TOUR.windows(2)
        .enumerate()
        .map(|(k, w)| {
            let m = motion(w[0], w[1], 0.5, 2.5);
            let (log, _) =
                simulate_with(plant_model(), heavy_friction(), m, &[], 3.5, 40 + k as u64);
            log.into_iter()
                .map(|mut s| {
                    s.tau += noise.vector(extra);
                    for j in 0..6 {
                        s.tau[j] *= LOGGED_OVER_TRUE[j];
                    }
                    s
                })
                .collect()
        })
        .collect()
}

/// The correction κ (τ = κ·τ_log) that `calibrate --identify-torque-gain` finds, and the
/// sentences `check` says of the channel.
fn identified(logs: &[Vec<Sample<6>>]) -> ([f64; 6], Vec<String>) {
    let refs: Vec<_> = logs.iter().map(|l| (l.as_slice(), &[][..])).collect();
    let setup = CalibrationSetup::new(builtin::UR5, no_friction(), DT).identifying_friction();
    let d = diagnose(&setup, &refs, CalibrationOptions::default().joint_states).unwrap();
    for (g, j) in d.gains.iter().zip(&d.joints) {
        println!(
            "{g:?}\n  plain: slope {:.3}, correlation {:.3}",
            j.slope, j.correlation
        );
    }
    let sentences = d.torque_sentences();
    let cal = fit_detector(
        &setup.identifying_torque_gain(),
        &refs,
        CalibrationOptions::default(),
    )
    .unwrap();
    let kappa = cal.torque_gain.expect("gains identified");
    println!("κ {kappa:?}\n{}", sentences.join("\n"));
    (kappa.into(), sentences)
}

/// The identified corrections against the truth: joint 2's constant from the model's torque
/// beyond its friction, within 5 %; joint 4's sign from its friction, κ₄ = −1 exactly (the sign
/// alone); every other joint positive, within 12 % of its truth or left at 1 (not identified:
/// on joint 5 the model's inertial errors, ±5 % masses and 1–2 cm centres of mass, leave a
/// partial correlation near 0.5, too little to trust its slope). `check` says joint 4's sign
/// is flipped from the friction, and names no other flipped joint.
fn assert_identified(kappa: &[f64; 6], sentences: &[String]) {
    assert!((kappa[3] + 1.0).abs() < 1e-9, "κ₄ {}", kappa[3]);
    let want2 = 1.0 / LOGGED_OVER_TRUE[1];
    assert!((kappa[1] - want2).abs() <= 0.05 * want2, "κ₂ {}", kappa[1]);
    for (j, (k, g)) in kappa.iter().zip(LOGGED_OVER_TRUE).enumerate() {
        if j == 3 {
            continue;
        }
        let want = 1.0 / g;
        assert!(
            k.is_finite() && (*k == 1.0 || (k - want).abs() <= 0.12 * want.abs()),
            "joint {}: κ {k}, want {want} or 1",
            j + 1
        );
    }
    assert!(sentences
        .iter()
        .any(|s| s.starts_with("joint 4:") && s.contains("friction") && s.contains("flipped")));
    assert!(!sentences
        .iter()
        .any(|s| !s.starts_with("joint 4:") && s.contains("flipped")));
}

/// With the simulator's 0.1 N·m of torque noise. Joint 4's plain correlation with the model's
/// torque is −0.25 (friction is most of its torque), below the 0.9 the plain fit needs, so
/// before the friction columns its flipped sign stayed in the detector's torque.
#[test]
fn a_flipped_sign_beside_large_friction_shows_in_the_friction() {
    let (kappa, sentences) = identified(&logs(0.0));
    assert_identified(&kappa, &sentences);
}

/// With 1.5 N·m more torque noise on every joint (a 100 Hz current channel's): the same.
#[test]
fn a_flipped_sign_shows_in_the_friction_through_current_noise() {
    let (kappa, sentences) = identified(&logs(1.5));
    assert_identified(&kappa, &sentences);
}
