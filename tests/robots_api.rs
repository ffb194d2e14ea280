//! The robots crate as a user of it alone meets it (the simulate issue, item 5): the dynamics
//! traits are re-exported, and `ChainDynamics` has methods for RNEA, the nonlinear effects,
//! the Coriolis matrix, C·q̇ and forward dynamics, consistent with each other to 1e-10.

use nalgebra::SVector;
use robots::{model::builtin, ChainDynamics, Gravity, Inertia, ObserverDynamics};

#[test]
fn chain_dynamics_methods_agree() {
    let mut d = ChainDynamics::new(builtin::UR5);
    let q = SVector::<f64, 6>::from([0.3, -1.1, 1.4, -0.7, 0.9, 0.2]);
    let qd = SVector::<f64, 6>::from([0.5, -0.4, 0.8, 1.0, -0.6, 0.3]);
    let qdd = SVector::<f64, 6>::from([1.0, 2.0, -1.5, 0.5, 0.2, -0.8]);
    let m = d.mass_matrix(&q);
    let g = d.gravity(&q);
    let nle = d.nonlinear_effects(&q, &qd);
    let cqd = d.coriolis_times_velocity(&q, &qd);
    let c = d.coriolis_matrix(&q, &qd);
    let tau = d.rnea(&q, &qd, &qdd);
    let close = |a: &SVector<f64, 6>, b: &SVector<f64, 6>| {
        a.iter().chain(b.iter()).all(|v| v.is_finite())
            && (a - b).norm() <= 1e-10 * b.norm().max(1.0)
    };
    assert!(close(&(m * qdd + nle), &tau), "RNEA = M q̈ + C q̇ + G");
    assert!(close(&(cqd + g), &nle), "nonlinear effects = C q̇ + G");
    assert!(close(&(c * qd), &cqd), "Coriolis matrix times q̇");
    let back = d.forward_dynamics(&q, &qd, &tau).unwrap();
    assert!(close(&back, &qdd), "forward dynamics inverts RNEA");
    let terms = d.observer_terms(&q, &qd);
    assert!(close(&terms.momentum, &(m * qd)), "P = M q̇");
}
