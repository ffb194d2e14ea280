//! Built-in arms: UR5 and UR10 embedded from their URDFs at compile time (`build.rs`), the
//! PUMA 560 from its Denavit–Hartenberg table, and a planar 2-link arm for the paper's joint 2–3
//! experiments.

use nalgebra::{ArrayStorage, Matrix3, Vector3};

use crate::model::chain::Joint;
use crate::model::chain::JointKind;
use crate::model::chain::SerialChain;
use crate::model::dh::{DhJoint, DhLink};

const fn m3(rows: [[f64; 3]; 3]) -> Matrix3<f64> {
    // ArrayStorage is column-major.
    Matrix3::from_array_storage(ArrayStorage([
        [rows[0][0], rows[1][0], rows[2][0]],
        [rows[0][1], rows[1][1], rows[2][1]],
        [rows[0][2], rows[1][2], rows[2][2]],
    ]))
}

const fn v3(v: [f64; 3]) -> Vector3<f64> {
    Vector3::from_array_storage(ArrayStorage([v]))
}

include!(concat!(env!("OUT_DIR"), "/builtin_arms.rs"));

/// The PUMA 560 in standard DH convention with the inertial parameters of Armstrong, Khatib and
/// Burdick, "The explicit dynamic model and inertial parameters of the PUMA 560 arm", ICRA 1986,
/// as tabulated in P. Corke's Robotics Toolbox (`mdl_puma560`), motor inertias excluded.
///
/// Link 1's mass is not given in the source (it does not affect the dynamics: link 1 only turns
/// about the fixed base axis); it is set to 1e-3 kg here so that every body has a positive mass.
/// Its tabulated inertia (0, 0.35, 0) has only the moment about the joint axis (link-frame y);
/// the two transverse moments, which never enter the joint-space dynamics of a body rotating
/// about a fixed axis, are set to 0.175 so that the tensor is positive definite.
///
/// The published link-3 moments (0.066, 0.086, 0.0125 kg·m²) violate the triangle inequality
/// (0.066 + 0.0125 < 0.086): they are kept as published, so this table is built with
/// [`DhOptions::require_triangle_inequality`](crate::model::dh::DhOptions) off.
pub fn puma560() -> SerialChain<f64, 6> {
    use core::f64::consts::FRAC_PI_2;
    let link =
        |theta_offset: f64, d: f64, a: f64, alpha: f64, m: f64, r: [f64; 3], i: [f64; 3]| DhLink {
            joint: DhJoint::Revolute { theta_offset },
            d,
            a,
            alpha,
            mass: m,
            com: r,
            inertia: [[i[0], 0.0, 0.0], [0.0, i[1], 0.0], [0.0, 0.0, i[2]]],
        };
    let table = [
        link(
            0.0,
            0.0,
            0.0,
            FRAC_PI_2,
            1e-3,
            [0.0, 0.0, 0.0],
            [0.175, 0.35, 0.175],
        ),
        link(
            0.0,
            0.0,
            0.4318,
            0.0,
            17.4,
            [-0.3638, 0.006, 0.2275],
            [0.13, 0.524, 0.539],
        ),
        link(
            0.0,
            0.15005,
            0.0203,
            -FRAC_PI_2,
            4.8,
            [-0.0203, -0.0141, 0.070],
            [0.066, 0.086, 0.0125],
        ),
        link(
            0.0,
            0.4318,
            0.0,
            FRAC_PI_2,
            0.82,
            [0.0, 0.019, 0.0],
            [1.8e-3, 1.3e-3, 1.8e-3],
        ),
        link(
            0.0,
            0.0,
            0.0,
            -FRAC_PI_2,
            0.34,
            [0.0, 0.0, 0.0],
            [0.3e-3, 0.4e-3, 0.3e-3],
        ),
        link(
            0.0,
            0.0,
            0.0,
            0.0,
            0.09,
            [0.0, 0.0, 0.032],
            [0.15e-3, 0.15e-3, 0.04e-3],
        ),
    ];
    crate::model::dh::from_dh_with(
        &table,
        crate::model::dh::DhOptions {
            require_triangle_inequality: false,
        },
    )
    .expect("the PUMA 560 table has positive masses and positive definite inertias")
}

/// Parameters of a planar two-link arm (uniform rods).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarTwoLink {
    /// Link lengths, m.
    pub lengths: [f64; 2],
    /// Link masses, kg.
    pub masses: [f64; 2],
}

impl Default for PlanarTwoLink {
    /// Proportions of the upper arm and forearm of a medium industrial arm (the paper's joints
    /// 2–3): 0.425 m / 8.4 kg and 0.392 m / 2.3 kg, the UR5's link lengths and masses.
    fn default() -> Self {
        Self {
            lengths: [0.425, 0.392],
            masses: [8.393, 2.275],
        }
    }
}

/// A two-link arm moving in the vertical x–z plane: both joints turn about y, link i is a
/// uniform rod of length lᵢ along its frame's x axis (q = 0: both links horizontal).
pub fn planar_two_link(p: PlanarTwoLink) -> SerialChain<f64, 2> {
    let rod = |m: f64, l: f64| {
        let i = m * l * l / 12.0;
        // A thin rod along x: no moment about its axis; a small one keeps the tensor physical.
        let ix = 1e-6 * m;
        m3([[ix, 0.0, 0.0], [0.0, i + ix, 0.0], [0.0, 0.0, i + ix]])
    };
    let joint = |offset: f64, m: f64, l: f64| Joint {
        kind: JointKind::Revolute,
        rotation: Matrix3::identity(),
        translation: v3([offset, 0.0, 0.0]),
        axis: v3([0.0, 1.0, 0.0]),
        mass: m,
        com: v3([l / 2.0, 0.0, 0.0]),
        inertia: rod(m, l),
        armature: 0.0,
    };
    SerialChain {
        joints: [
            joint(0.0, p.masses[0], p.lengths[0]),
            joint(p.lengths[0], p.masses[1], p.lengths[1]),
        ],
        gravity: v3([0.0, 0.0, -9.81]),
    }
}
