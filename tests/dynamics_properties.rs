//! Issue 3 properties of the rigid-body algorithms, on the UR5, the PUMA 560 and random DH
//! chains mixing revolute and prismatic joints. References are identities of Lagrangian
//! mechanics checked with central finite differences (step h, error O(h²)); tolerances are
//! stated per property.

use nalgebra::{SMatrix, SVector, Vector3};
use proptest::prelude::*;
use robots::dynamics::kinematics::{forward_kinematics, point_jacobian, point_position};
use robots::model::dh::{from_dh, DhJoint, DhLink};
use robots::{
    dynamics::crba::crba, dynamics::observer_terms, dynamics::rnea::rnea, forward_dynamics,
    model::builtin, ChainData, SerialChain,
};

type V6 = SVector<f64, 6>;

fn arm(which: usize, seed: &[f64; 40]) -> SerialChain<f64, 6> {
    match which {
        0 => builtin::UR5,
        1 => builtin::puma560(),
        2 => random_chain(seed),
        _ => with_armature(skewed_axes(random_chain(seed), seed), seed),
    }
}

/// Rotor inertias of 0.01–0.5 kg·m² (kg on the prismatic joints) on every joint: M(q) gains
/// them on its diagonal, and every property below must hold with them.
fn with_armature(mut m: SerialChain<f64, 6>, u: &[f64; 40]) -> SerialChain<f64, 6> {
    for (i, j) in m.joints.iter_mut().enumerate() {
        j.armature = 0.01 + 0.49 * u[(7 * i + 3) % 40];
    }
    m
}

/// The random chain with general unit axes (not coordinate axes) on joints 1, 3, 6 and a
/// negative coordinate axis on joint 4, so that every branch of the kinematics is exercised.
fn skewed_axes(mut m: SerialChain<f64, 6>, u: &[f64; 40]) -> SerialChain<f64, 6> {
    for (k, &i) in [0usize, 2, 5].iter().enumerate() {
        let a = Vector3::new(u[36 + k] - 0.5, 0.3 + u[37 - k], u[38 - k] - 0.2);
        m.joints[i].axis = a.normalize();
    }
    m.joints[3].axis = Vector3::new(0.0, -1.0, 0.0);
    m
}

/// A DH chain from 40 numbers in [0, 1): joints 2 and 5 prismatic, physical inertias
/// diag(a+b, b+c, c+a) (the triangle inequality holds by construction).
fn random_chain(u: &[f64; 40]) -> SerialChain<f64, 6> {
    let rows: Vec<DhLink> = (0..6)
        .map(|i| {
            let r = &u[i * 6..i * 6 + 6];
            let (a, b, c) = (0.01 + 0.1 * r[3], 0.01 + 0.1 * r[4], 0.01 + 0.1 * r[5]);
            DhLink {
                joint: if i == 1 || i == 4 {
                    DhJoint::Prismatic {
                        theta: r[0] * 3.0,
                        d_offset: 0.1,
                    }
                } else {
                    DhJoint::Revolute { theta_offset: r[0] }
                },
                d: 0.3 * r[1] - 0.1,
                a: 0.4 * r[2],
                alpha: (r[0] - 0.5) * 3.0,
                mass: 0.5 + 5.0 * r[1],
                com: [0.1 * r[3] - 0.05, 0.1 * r[4] - 0.05, 0.1 * r[5] - 0.05],
                inertia: [[a + b, 0.0, 0.0], [0.0, b + c, 0.0], [0.0, 0.0, c + a]],
            }
        })
        .collect();
    from_dh(&rows).unwrap()
}

fn kinetic_energy(
    model: &SerialChain<f64, 6>,
    data: &mut ChainData<f64, 6>,
    q: &V6,
    qd: &V6,
) -> f64 {
    0.5 * qd.dot(&observer_terms::momentum(model, data, q, qd))
}

fn state() -> impl Strategy<Value = (V6, V6)> {
    (
        proptest::array::uniform6(-3.0f64..3.0),
        proptest::array::uniform6(-2.0f64..2.0),
    )
        .prop_map(|(q, qd)| (V6::from(q), V6::from(qd)))
}

fn seed() -> impl Strategy<Value = [f64; 40]> {
    proptest::collection::vec(0.0f64..1.0, 40).prop_map(|v| {
        let mut a = [0.0; 40];
        a.copy_from_slice(&v);
        a
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    /// M(q) is symmetric (exactly) and positive definite (Cholesky succeeds, smallest eigenvalue
    /// > 0); P = M q̇ to 1e-12 relative.
    #[test]
    fn mass_matrix_is_spd((q, qd) in state(), which in 0usize..4, u in seed()) {
        let model = arm(which, &u);
        let mut data = ChainData::new();
        let m = crba(&model, &mut data, &q);
        prop_assert_eq!(m, m.transpose());
        prop_assert!(m.cholesky().is_some());
        prop_assert!(m.symmetric_eigenvalues().min() > 0.0);
        let p = observer_terms::momentum(&model, &mut data, &q, &qd);
        prop_assert!((p - m * qd).norm() <= 1e-12 * (m * qd).norm().max(1e-12));
    }

    /// Ṁ(q, q̇) by central differences of M along q̇ (h = 1e-6) equals C + Cᵀ (Eq. 2) for the
    /// Christoffel C of `robots::dynamics::coriolis`, element-wise to 1e-6 of ‖Ṁ‖; C q̇ = RNEA(q, q̇, 0) − G
    /// and Cᵀq̇ = the O(N) observer term, relative 1e-10.
    #[test]
    fn mdot_equals_c_plus_ct((q, qd) in state(), which in 0usize..4, u in seed()) {
        let model = arm(which, &u);
        let mut data = ChainData::new();
        let h = 1e-6;
        let mdot = (crba(&model, &mut data, &(q + qd * h)) - crba(&model, &mut data, &(q - qd * h))) / (2.0 * h);
        let c = robots::dynamics::coriolis::coriolis_matrix(&model, &mut data, &q, &qd);
        let scale = mdot.norm().max(1.0);
        prop_assert!((mdot - (c + c.transpose())).abs().max() <= 1e-6 * scale, "Ṁ vs C + Cᵀ");
        let g = observer_terms::gravity(&model, &mut data, &q);
        let c_qd = rnea(&model, &mut data, &q, &qd, &V6::zeros()) - g;
        let ct_qd = observer_terms::coriolis_transpose(&model, &mut data, &q, &qd);
        prop_assert!((c * qd - c_qd).norm() <= 1e-10 * c_qd.norm().max(1.0));
        prop_assert!((c.transpose() * qd - ct_qd).norm() <= 1e-10 * ct_qd.norm().max(1.0));
    }

    /// Cᵀ(q,q̇)q̇ = ∂T/∂q with T = ½q̇ᵀM(q)q̇, central differences h = 1e-6; relative 1e-6.
    #[test]
    fn ct_qd_is_gradient_of_kinetic_energy((q, qd) in state(), which in 0usize..4, u in seed()) {
        let model = arm(which, &u);
        let mut data = ChainData::new();
        let h = 1e-6;
        let grad = V6::from_fn(|i, _| {
            let e = V6::from_fn(|k, _| if k == i { h } else { 0.0 });
            (kinetic_energy(&model, &mut data, &(q + e), &qd) - kinetic_energy(&model, &mut data, &(q - e), &qd)) / (2.0 * h)
        });
        let terms = observer_terms::observer_terms(&model, &mut data, &q, &qd);
        prop_assert!((grad - terms.coriolis_transpose).norm() <= 1e-6 * grad.norm().max(1.0));
    }

    /// RNEA(q, q̇, FD(q, q̇, τ)) = τ; relative 1e-9.
    #[test]
    fn inverse_of_forward_dynamics((q, qd) in state(), tau in proptest::array::uniform6(-50.0f64..50.0), which in 0usize..4, u in seed()) {
        let model = arm(which, &u);
        let mut data = ChainData::new();
        let tau = V6::from(tau);
        let qdd = forward_dynamics(&model, &mut data, &q, &qd, &tau).unwrap();
        let back = rnea(&model, &mut data, &q, &qd, &qdd);
        prop_assert!((back - tau).norm() <= 1e-9 * tau.norm().max(1.0));
    }

    /// The geometric Jacobian of a point on each link equals central differences (h = 1e-6) of
    /// the point's position and of the link's orientation (ω from R(q+h)R(q−h)ᵀ); abs 1e-6.
    #[test]
    fn jacobian_matches_finite_differences((q, _qd) in state(), which in 0usize..4, u in seed(), link in 1usize..=6, p in proptest::array::uniform3(-0.2f64..0.2)) {
        let model = arm(which, &u);
        let mut data = ChainData::new();
        let point = Vector3::from(p);
        forward_kinematics(&model, &mut data, &q);
        let jac: SMatrix<f64, 6, 6> = point_jacobian(&data, link, &point);
        let h = 1e-6;
        for j in 0..6 {
            let e = V6::from_fn(|k, _| if k == j { h } else { 0.0 });
            forward_kinematics(&model, &mut data, &(q + e));
            let (pp, rp) = (point_position(&data, link, &point), data.rotation[link - 1]);
            forward_kinematics(&model, &mut data, &(q - e));
            let (pm, rm) = (point_position(&data, link, &point), data.rotation[link - 1]);
            let lin = (pp - pm) / (2.0 * h);
            // The isometry agrees with the frame arrays (1e-12).
            forward_kinematics(&model, &mut data, &q);
            let pose = robots::dynamics::kinematics::link_pose(&data, link);
            prop_assert!(((pose * nalgebra::Point3::from(point)).coords - point_position(&data, link, &point)).norm() < 1e-12);
            let w_skew = (rp * rm.transpose() - (rp * rm.transpose()).transpose()) / (4.0 * h);
            let ang = Vector3::new(w_skew[(2, 1)], w_skew[(0, 2)], w_skew[(1, 0)]);
            for r in 0..3 {
                prop_assert!((jac[(r, j)] - lin[r]).abs() < 1e-6, "linear J[{},{}]", r, j);
                prop_assert!((jac[(r + 3, j)] - ang[r]).abs() < 1e-6, "angular J[{},{}]", r + 3, j);
            }
        }
    }
}

/// Energy conservation: the free arm (τ = 0, no gravity) integrated by RK4 at dt = 1e-4 s for
/// 0.5 s keeps T within 1e-7 relative (RK4's O(dt⁴) drift), for UR5, PUMA 560 and random chains.
#[test]
fn free_arm_conserves_energy() {
    let seed = [0.37; 40].map(|v: f64| (v * 7.3).fract());
    for which in 0..4 {
        let model = arm(which, &seed).with_gravity(Vector3::zeros());
        let mut data = ChainData::new();
        let mut q = V6::from([0.3, -1.0, 1.2, 0.4, -0.7, 0.2]);
        let mut qd = V6::from([1.0, -0.8, 1.5, 2.0, -1.2, 0.9]);
        let e0 = kinetic_energy(&model, &mut data, &q, &qd);
        let dt = 1e-4;
        let mut f =
            |q: &V6, qd: &V6| forward_dynamics(&model, &mut data, q, qd, &V6::zeros()).unwrap();
        for _ in 0..5000 {
            let (k1q, k1v) = (qd, f(&q, &qd));
            let (k2q, k2v) = (
                qd + k1v * (dt / 2.0),
                f(&(q + k1q * (dt / 2.0)), &(qd + k1v * (dt / 2.0))),
            );
            let (k3q, k3v) = (
                qd + k2v * (dt / 2.0),
                f(&(q + k2q * (dt / 2.0)), &(qd + k2v * (dt / 2.0))),
            );
            let (k4q, k4v) = (qd + k3v * dt, f(&(q + k3q * dt), &(qd + k3v * dt)));
            q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (dt / 6.0);
            qd += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (dt / 6.0);
        }
        let e1 = kinetic_energy(&model, &mut data, &q, &qd);
        println!(
            "arm {which}: T0 = {e0:.9}, T(0.5 s) = {e1:.9}, relative drift {:e}",
            ((e1 - e0) / e0).abs()
        );
        assert!(
            ((e1 - e0) / e0).abs() < 1e-7,
            "arm {which}: energy drift {e0} -> {e1}"
        );
    }
}

/// The 2-link planar arm against the textbook closed forms (uniform rods, lengths l₁, l₂, masses
/// m₁, m₂; q = 0 horizontal): M₁₁ = m₁l₁²/3 + m₂(l₁² + l₂²/3 + l₁l₂cos q₂), M₁₂ = m₂(l₂²/3 + l₁l₂cos q₂/2),
/// M₂₂ = m₂l₂²/3, plus the 1e-6·m moment each rod carries to stay physical, and the gravity
/// torques; relative 1e-12.
#[test]
fn planar_two_link_closed_forms() {
    let p = builtin::PlanarTwoLink::default();
    let model = builtin::planar_two_link(p);
    let mut data = ChainData::<f64, 2>::new();
    let ([l1, l2], [m1, m2]) = (p.lengths, p.masses);
    for &(a, b) in &[(0.0, 0.0), (0.4, -1.1), (-2.0, 2.5)] {
        let q = SVector::<f64, 2>::new(a, b);
        let m = crba(&model, &mut data, &q);
        let (e1, e2) = (1e-6 * m1, 1e-6 * m2);
        let m11 = m1 * l1 * l1 / 3.0 + m2 * (l1 * l1 + l2 * l2 / 3.0 + l1 * l2 * b.cos()) + e1 + e2;
        let m12 = m2 * (l2 * l2 / 3.0 + l1 * l2 * b.cos() / 2.0) + e2;
        let m22 = m2 * l2 * l2 / 3.0 + e2;
        for (got, want) in [(m[(0, 0)], m11), (m[(0, 1)], m12), (m[(1, 1)], m22)] {
            assert!(
                (got - want).abs() < 1e-12 * want.abs().max(1.0),
                "{got} vs {want}"
            );
        }
        // Rotation about +y tips +x toward −z, so gravity (−z) pulls the links toward +q with a
        // torque g·Σ m·x_com; G(q), the torque that holds them, is its opposite.
        let g = 9.81;
        let g1 = -g * ((m1 * l1 / 2.0 + m2 * l1) * a.cos() + m2 * l2 / 2.0 * (a + b).cos());
        let g2 = -g * m2 * l2 / 2.0 * (a + b).cos();
        let got = observer_terms::gravity(&model, &mut data, &q);
        assert!(
            (got[0] - g1).abs() < 1e-9 * g1.abs().max(1.0),
            "{} vs {g1}",
            got[0]
        );
        assert!(
            (got[1] - g2).abs() < 1e-9 * g2.abs().max(1.0),
            "{} vs {g2}",
            got[1]
        );
    }
}
