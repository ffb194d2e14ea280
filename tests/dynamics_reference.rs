//! Issue 3: the UR5 dynamics against Pinocchio 4.1.0 (`tests/fixtures/ur5_dynamics.json`:
//! `pin.crba`, `computeCoriolisMatrix`, `computeGeneralizedGravity`, `nonLinearEffects` at 64
//! random states). Tolerance: normwise relative error ≤ 1e-9 for M, Cq̇, Cᵀq̇, g and nle.
//!
//! Cᵀq̇ is compared although only the product is computed here: for any C with Ṁ = C + Cᵀ
//! and the unique Cq̇, Cᵀq̇ = Ṁq̇ − Cq̇ is itself unique.

mod common;

use common::finite::nan_max;

use common::{fixture, mat_f64, rel_err, vec_f64};
use nalgebra::{SMatrix, SVector};
use robots::{
    dynamics::crba::crba, dynamics::observer_terms, dynamics::rnea, model::builtin, ChainData,
    SerialChain,
};

const URDF: &str = include_str!("../robots/urdf/ur5_robot.urdf");

fn vec6(v: &serde_json::Value) -> SVector<f64, 6> {
    SVector::from_column_slice(&vec_f64(v))
}

fn check_model(model: &SerialChain<f64, 6>, label: &str) -> [f64; 5] {
    let data_ref = fixture("ur5_dynamics.json");
    let mut data = ChainData::new();
    let mut worst = [0.0f64; 5];
    for (k, s) in data_ref["states"].as_array().unwrap().iter().enumerate() {
        let q = vec6(&s["q"]);
        let qd = vec6(&s["qd"]);
        let m = crba(model, &mut data, &q);
        let m_ref: Vec<f64> = mat_f64(&s["M"]).into_iter().flatten().collect();
        let m_row_major: Vec<f64> = (0..6)
            .flat_map(|i| (0..6).map(move |j| (i, j)))
            .map(|(i, j)| m[(i, j)])
            .collect();
        let terms = observer_terms::observer_terms(model, &mut data, &q, &qd);
        let nle = rnea::nonlinear_effects(model, &mut data, &q, &qd);
        let g = observer_terms::gravity(model, &mut data, &q);
        let c_qd = nle - g;
        let errs = [
            rel_err(&m_row_major, &m_ref, 0.0),
            rel_err(
                terms.coriolis_transpose.as_slice(),
                &vec_f64(&s["CT_qd"]),
                0.0,
            ),
            rel_err(c_qd.as_slice(), &vec_f64(&s["C_qd"]), 0.0),
            rel_err(terms.gravity.as_slice(), &vec_f64(&s["g"]), 0.0),
            rel_err(nle.as_slice(), &vec_f64(&s["nle"]), 0.0),
        ];
        // The momentum is checked through M: P = M q̇ (relative 1e-12 against our own CRBA).
        let p: SVector<f64, 6> = m * qd;
        assert!(
            rel_err(terms.momentum.as_slice(), p.as_slice(), 0.0) < 1e-12,
            "{label} state {k}: P"
        );
        for (w, e) in worst.iter_mut().zip(errs) {
            *w = nan_max(*w, e);
        }
        for (name, e) in ["M", "CT_qd", "C_qd", "g", "nle"].iter().zip(errs) {
            assert!(e <= 1e-9, "{label} state {k}: {name} relative error {e:e}");
        }
    }
    worst
}

#[test]
fn ur5_from_urdf_matches_pinocchio() {
    let model = SerialChain::<f64, 6>::from_urdf_str(URDF).unwrap();
    let worst = check_model(&model, "runtime URDF");
    println!("worst relative errors M, CT_qd, C_qd, g, nle: {worst:?}");
}

#[test]
fn builtin_ur5_matches_pinocchio_and_runtime_loader() {
    check_model(&builtin::UR5, "built-in constant");
    let runtime = SerialChain::<f64, 6>::from_urdf_str(URDF).unwrap();
    assert_eq!(
        runtime,
        builtin::UR5,
        "the compile-time and run-time paths build the same model"
    );
    assert_eq!(builtin::UR5_JOINT_NAMES[0], "shoulder_pan_joint");
}

/// The f32 model follows the f64 one: Pinocchio's M and g within 1e-5 relative.
#[test]
fn ur5_f32() {
    let model = builtin::UR5.cast::<f32>();
    let mut data = ChainData::<f32, 6>::new();
    let r = fixture("ur5_dynamics.json");
    for s in r["states"].as_array().unwrap() {
        let q = vec6(&s["q"]).map(|v| v as f32);
        let m: SMatrix<f32, 6, 6> = crba(&model, &mut data, &q);
        let m_ref: Vec<f64> = mat_f64(&s["M"]).into_iter().flatten().collect();
        let m64: Vec<f64> = (0..36).map(|k| f64::from(m[(k / 6, k % 6)])).collect();
        assert!(rel_err(&m64, &m_ref, 0.0) < 1e-5);
        let g = observer_terms::gravity(&model, &mut data, &q);
        let g64: Vec<f64> = g.iter().map(|v| f64::from(*v)).collect();
        assert!(rel_err(&g64, &vec_f64(&s["g"]), 0.0) < 1e-5);
    }
}

/// The UR10: the built-in constant equals the run-time load of the vendored URDF, its masses are
/// the README's (Pinocchio's reading), and M is symmetric positive definite at 64 states.
#[test]
fn ur10_builtin_and_runtime_agree() {
    let runtime =
        SerialChain::<f64, 6>::from_urdf_str(include_str!("../robots/urdf/ur10_robot.urdf"))
            .unwrap();
    assert_eq!(runtime, builtin::UR10);
    let masses: Vec<f64> = builtin::UR10.joints.iter().map(|j| j.mass).collect();
    assert_eq!(masses, [7.778, 12.93, 3.87, 1.96, 1.96, 0.202]);
    let mut data = ChainData::new();
    for s in fixture("ur5_dynamics.json")["states"].as_array().unwrap() {
        let m = crba(&builtin::UR10, &mut data, &vec6(&s["q"]));
        assert!(m.cholesky().is_some());
    }
}

/// The full Coriolis matrix against Pinocchio's `computeCoriolisMatrix` (both the Christoffel
/// factorization), relative 1e-9 over the 64 states.
#[test]
fn coriolis_matrix_matches_pinocchio() {
    let r = fixture("ur5_dynamics.json");
    let mut data = ChainData::new();
    let mut worst = 0.0f64;
    for s in r["states"].as_array().unwrap() {
        let c = robots::dynamics::coriolis::coriolis_matrix(
            &builtin::UR5,
            &mut data,
            &vec6(&s["q"]),
            &vec6(&s["qd"]),
        );
        let c_ref: Vec<f64> = mat_f64(&s["C"]).into_iter().flatten().collect();
        let got: Vec<f64> = (0..36).map(|k| c[(k / 6, k % 6)]).collect();
        worst = nan_max(worst, rel_err(&got, &c_ref, 0.0));
    }
    println!("C vs Pinocchio: worst relative error {worst:e}");
    assert!(worst <= 1e-9, "{worst}");
}
