//! Detection on data unlike its own model: a simulated UR5 whose plant differs from the
//! observer's model (masses ±5 %, centres of mass shifted by 1–2 cm, Coulomb + viscous joint
//! friction the observer knows only to 10 %, measurement noise on τ, q and q̇), calibrated with
//! the library's rule on a collision-free run and a labelled push run of other motions, then a
//! test run with a push and an impact.

mod common;

use common::arm::{motion, DT};
use common::mismatched::{
    assert_push_and_impact_found, push_and_impact, simulate, COULOMB, VISCOUS,
};
use common::mismatched::{friction_known_to_10_percent, labelled_pushes};
use observer_core::CalibrationOptions;
use robots::model::builtin;
use tauwatch::workflow::{fit_detector, replay, CalibrationSetup};

/// The plant differs from the model in masses, centres of mass, friction and noise. The
/// library's calibration (inertial correction, then the threshold rule) on a collision-free run
/// and a labeled push run of two other motions gives a detector that, on a third motion with a
/// 40 N push on link 3 and a 200 N, 15 ms impact on link 2, reports exactly one contact and one
/// collision, with acceptable links, no false alarm, and the collision within 10 ms.
#[test]
fn calibrated_detector_holds_on_a_plant_unlike_its_model() {
    let a = [0.0, -1.2, 1.4, -0.5, 1.2, 0.0];
    let b = [0.6, -0.8, 1.0, -1.0, 1.5, 0.4];
    let c = [-0.4, -1.0, 1.6, -0.7, 0.9, -0.3];
    let (free, _) = simulate(motion(a, b, 0.5, 2.5), &[], 3.5, 1);
    let (push_forces, labels) = labelled_pushes(30.0);
    let (push_log, _) = simulate(motion(b, c, 0.5, 3.0), &push_forces, 5.0, 2);
    // The observer knows the friction only to ±10 % (an identification's error).
    let friction = friction_known_to_10_percent(COULOMB, VISCOUS);
    let setup = CalibrationSetup::new(builtin::UR5, friction, DT);
    let cal = fit_detector(
        &setup,
        &[(&free, &[]), (&push_log, &labels)],
        CalibrationOptions::default(),
    )
    .unwrap();
    let c2 = &cal.calibration;
    println!(
        "N1 rest {:.2?}\nN1 moving {:.2?}\nN2 rest {:.2?}\nN2 moving {:.2?}",
        c2.lpob.rest, c2.lpob.moving, c2.impact.rest, c2.impact.moving
    );
    let i = cal.inertial.as_ref().expect("a correction");
    println!(
        "inertial fit: rms {:.3} -> {:.3} N·m",
        i.rms_before, i.rms_after
    );
    // What the logs excite (posterior ÷ prior σ): the shoulder link turns about the vertical
    // axis through its own origin, so its mass acts on no joint at all and stays at the prior
    // (ratio 1); the upper arm's first moment along its length carries joint 2's gravity and is
    // determined (ratio ≪ 1).
    let e = i.excitation.as_ref().expect("an excitation report");
    println!("{:?}", e);
    let ratios = e.bodies.iter().flat_map(|b| {
        std::iter::once(b.mass)
            .chain(b.first_moment)
            .chain(b.inertia)
    });
    assert!(ratios.clone().all(|r| (0.0..=1.0).contains(&r)));
    assert!(e.bodies[0].mass > 0.99, "{:?}", e.bodies[0]);
    assert!(e.bodies[1].first_moment[0] < 0.1, "{:?}", e.bodies[1]);
    assert!(e.determined.0 > 0 && e.determined.0 < e.determined.1);
    let (test_log, test_truth) = simulate(motion(c, a, 0.5, 3.0), &push_and_impact(), 4.5, 3);
    let mut monitor = setup
        .with_model(cal.model)
        .monitor(c2.supervisor_options())
        .unwrap();
    let r = replay(&mut monitor, &test_log).unwrap();
    assert!(r.faults.is_empty());
    assert_push_and_impact_found("simulated", &test_truth, &r.episodes);
}
