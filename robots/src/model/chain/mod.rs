//! The immutable model of a serial arm: `N` moving joints, each with its placement, axis and the
//! inertial parameters of the body it moves. Sizes are types: `SerialChain<T, 6>`.

use nalgebra::{Matrix3, Vector3};
use observer_core::Scalar;

mod fingerprint;

pub use super::joint_kind::JointKind;

/// One moving joint and its body, in the conventions of
/// [`ChainSpec`](crate::model::urdf::ChainSpec).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Joint<T: Scalar> {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Rotation of the joint frame in the previous body's frame (the base frame for joint 1).
    pub rotation: Matrix3<T>,
    /// Origin of the joint frame in the previous body's frame, m.
    pub translation: Vector3<T>,
    /// Unit axis in the joint frame.
    pub axis: Vector3<T>,
    /// Mass of the moved body, kg.
    pub mass: T,
    /// Its centre of mass in its own frame, m.
    pub com: Vector3<T>,
    /// Its rotational inertia about the centre of mass, own-frame axes, kg·m².
    pub inertia: Matrix3<T>,
    /// The rotor inertia the joint's drive adds, as seen at the joint (gear ratio² × the
    /// motor's rotor inertia, Pinocchio's `armature`), kg·m² (a prismatic joint: kg); it adds
    /// to M(q)'s diagonal only. A URDF has none (0); a calibration identifies it.
    pub armature: T,
}

/// A serial chain of `N` moving joints: the immutable model (Pinocchio's `Model`).
///
/// Built from a URDF at run time (`SerialChain::from_urdf_str`, [`crate::model::from_urdf`]),
/// from a DH table ([`crate::model::dh`]), or embedded at compile time
/// ([`crate::model::builtin`]). All algorithms write into a separate workspace (`ChainData`,
/// of the dynamics).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SerialChain<T: Scalar, const N: usize> {
    /// The joints from base to tip; link i (1-based, as in the paper) is moved by `joints[i-1]`.
    pub joints: [Joint<T>; N],
    /// Gravity acceleration in the base frame, m/s² (default (0, 0, −9.81)).
    pub gravity: Vector3<T>,
}

impl<T: Scalar, const N: usize> SerialChain<T, N> {
    /// The same model in another scalar type (e.g. an `f64` constant run in `f32`).
    pub fn cast<U: Scalar>(&self) -> SerialChain<U, N> {
        let f = |v: T| U::of_f64(v.as_f64());
        SerialChain {
            joints: self.joints.map(|j| Joint {
                kind: j.kind,
                rotation: j.rotation.map(f),
                translation: j.translation.map(f),
                axis: j.axis.map(f),
                mass: f(j.mass),
                com: j.com.map(f),
                inertia: j.inertia.map(f),
                armature: f(j.armature),
            }),
            gravity: self.gravity.map(f),
        }
    }

    /// The same arm with another gravity vector (e.g. zero, or a tilted base).
    pub fn with_gravity(mut self, g: Vector3<T>) -> Self {
        self.gravity = g;
        self
    }
}
