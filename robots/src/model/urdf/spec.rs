//! What the URDF reader produces: the chain of moving joints, in plain `f64` arrays.

use crate::model::joint_kind::JointKind;

/// A 3×3 matrix, row-major.
pub type Mat3 = [[f64; 3]; 3];

/// The inertial parameters of one rigid body, in its link frame.
#[derive(Clone, Debug, PartialEq)]
pub struct BodySpec {
    /// Name of the link the body is built from (after merging fixed children).
    pub link: String,
    /// Mass in kg.
    pub mass: f64,
    /// Centre of mass in the link frame, m.
    pub com: [f64; 3],
    /// Rotational inertia about the centre of mass, link-frame axes, kg·m².
    pub inertia: Mat3,
}

/// One moving joint and the body it moves.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    /// Joint name in the URDF.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Rotation of the joint frame in the previous body's link frame (world for the first joint).
    pub rotation: Mat3,
    /// Origin of the joint frame in the previous body's link frame, m.
    pub translation: [f64; 3],
    /// Unit joint axis in the joint frame.
    pub axis: [f64; 3],
    /// The body this joint moves.
    pub body: BodySpec,
    /// `<limit velocity>`, rad/s or m/s, when the URDF gives one (> 0).
    pub velocity_limit: Option<f64>,
    /// `<limit effort>`, N·m or N, when the URDF gives one (> 0).
    pub effort_limit: Option<f64>,
}

/// The base-to-tip chain of a URDF.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainSpec {
    /// The robot name.
    pub name: String,
    /// Moving joints from the base to the tip.
    pub joints: Vec<JointSpec>,
}
