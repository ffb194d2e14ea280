//! Chains from Denavit–Hartenberg tables (standard convention, as in Corke's Robotics Toolbox).
//!
//! Link i's frame follows from the previous one by Rz(θᵢ)·Tz(dᵢ)·Tx(aᵢ)·Rx(αᵢ), with θᵢ = qᵢ +
//! offset for a revolute joint and dᵢ = qᵢ + offset for a prismatic one. Joint i turns about the
//! z axis of frame i−1, so the chain's joint i has that frame as its joint frame, and the fixed
//! part Tz(d)·Tx(a)·Rx(α) is folded into the placement of the next joint.

use crate::model::chain::JointKind;
use crate::model::chain::SerialChain;
use crate::model::urdf::{check_inertia, BodySpec, ChainSpec, JointSpec, Mat3, UrdfError};

/// The variable of a DH row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DhJoint {
    /// θ = q + offset.
    Revolute {
        /// Constant added to q, rad.
        theta_offset: f64,
    },
    /// d = q + offset (the row's `d` is then ignored).
    Prismatic {
        /// θ of the row, rad.
        theta: f64,
        /// Constant added to q, m.
        d_offset: f64,
    },
}

/// One row of a DH table with the inertial parameters of the link it moves (in DH frame i).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DhLink {
    /// The joint variable.
    pub joint: DhJoint,
    /// Offset along the previous z, m (revolute rows).
    pub d: f64,
    /// Length along the new x, m.
    pub a: f64,
    /// Twist about the new x, rad.
    pub alpha: f64,
    /// Link mass, kg (≥ 0).
    pub mass: f64,
    /// Centre of mass in frame i, m.
    pub com: [f64; 3],
    /// Inertia about the centre of mass, frame-i axes, kg·m².
    pub inertia: Mat3,
}

fn rot_z(t: f64) -> Mat3 {
    let (s, c) = t.sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

fn rot_x(t: f64) -> Mat3 {
    let (s, c) = t.sin_cos();
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

fn mul_v(a: &Mat3, v: &[f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

/// Checks applied to a DH table's inertial parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DhOptions {
    /// Reject principal moments that violate the triangle inequality (no rigid body has them).
    /// Positive definiteness is always required.
    pub require_triangle_inequality: bool,
}

impl Default for DhOptions {
    fn default() -> Self {
        Self {
            require_triangle_inequality: true,
        }
    }
}

/// Builds a chain from a DH table with the default (strict) checks; see [`from_dh_with`].
///
/// # Errors
/// As [`from_dh_with`].
pub fn from_dh<const N: usize>(table: &[DhLink]) -> Result<SerialChain<f64, N>, UrdfError> {
    from_dh_with(table, DhOptions::default())
}

/// Builds a chain from a DH table.
///
/// In the chain's convention body i's frame is the joint frame turned by qᵢ, i.e. DH frame
/// i−1 rotated by θᵢ about z; the DH link frame i is that frame followed by Tz(d)·Tx(a)·Rx(α),
/// so the link's centre of mass and inertia are mapped through that fixed transform.
///
/// # Errors
/// [`UrdfError::DofMismatch`] if the table does not have `N` rows,
/// [`UrdfError::MissingInertial`] for a mass ≤ 0, [`UrdfError::NonPhysicalInertia`],
/// [`UrdfError::NotFinite`].
pub fn from_dh_with<const N: usize>(
    table: &[DhLink],
    options: DhOptions,
) -> Result<SerialChain<f64, N>, UrdfError> {
    let mut joints = Vec::with_capacity(table.len());
    // The fixed transform from the previous body frame to the next joint frame.
    let mut prev_fixed: (Mat3, [f64; 3]) = (
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [0.0; 3],
    );
    for (i, l) in table.iter().enumerate() {
        let name = format!("dh_joint_{}", i + 1);
        let values = [l.d, l.a, l.alpha, l.mass, l.com[0], l.com[1], l.com[2]];
        if !values
            .iter()
            .chain(l.inertia.iter().flatten())
            .all(|v| v.is_finite())
        {
            return Err(UrdfError::NotFinite {
                element: "link",
                name,
                field: "DH row",
            });
        }
        if !(l.mass > 0.0) {
            return Err(UrdfError::MissingInertial {
                link: name.clone(),
                joint: name,
                mass: l.mass,
            });
        }
        match check_inertia(&name, &l.inertia) {
            Err(UrdfError::NonPhysicalInertia { reason, .. })
                if !options.require_triangle_inequality && reason.contains("triangle") => {}
            other => other?,
        }
        // Body frame = DH frame i−1 · Rz(θ) [· Tz(q) for prismatic]; link frame i = body · F with
        // F = [Rz(offset)]·Tz(d)·Tx(a)·Rx(α).
        let (kind, pre_rot, d) = match l.joint {
            DhJoint::Revolute { theta_offset } => (JointKind::Revolute, rot_z(theta_offset), l.d),
            DhJoint::Prismatic { theta, d_offset } => {
                (JointKind::Prismatic, rot_z(theta), d_offset)
            }
        };
        // Joint frame: previous fixed transform; for a revolute joint with an offset the
        // constant rotation Rz(offset) commutes with Rz(q) and is folded into the joint frame.
        let joint_rot = mul(&prev_fixed.0, &pre_rot);
        let f_rot = rot_x(l.alpha);
        let f_trans = [l.a, 0.0, d];
        // In the body frame: Tz(d)·Tx(a) translation = (a, 0, d), rotation Rx(α).
        let com = {
            let c = mul_v(&f_rot, &l.com);
            [c[0] + f_trans[0], c[1] + f_trans[1], c[2] + f_trans[2]]
        };
        let rt = [0, 1, 2].map(|r| [0, 1, 2].map(|c| f_rot[c][r]));
        let inertia = mul(&mul(&f_rot, &l.inertia), &rt);
        joints.push(JointSpec {
            name: name.clone(),
            kind,
            rotation: joint_rot,
            translation: prev_fixed.1,
            axis: [0.0, 0.0, 1.0],
            body: BodySpec {
                link: name,
                mass: l.mass,
                com,
                inertia,
            },
            velocity_limit: None,
            effort_limit: None,
        });
        prev_fixed = (f_rot, f_trans);
    }
    SerialChain::from_spec(&ChainSpec {
        name: "dh".into(),
        joints,
    })
}
