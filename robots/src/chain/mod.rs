//! The immutable model of a serial arm: `N` moving joints, each with its placement, axis and the
//! inertial parameters of the body it moves. Sizes are types: `SerialChain<T, 6>`.

use nalgebra::{Matrix3, Vector3};
use observer_core::Scalar;

mod fingerprint;
mod joint_kind;

pub use joint_kind::JointKind;

use crate::urdf::{ChainSpec, UrdfError};

/// One moving joint and its body, in the conventions of [`ChainSpec`].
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
/// Built from a URDF at run time ([`SerialChain::from_urdf_str`]), from a DH table
/// ([`crate::dh`]), or embedded at compile time ([`crate::builtin`]). All algorithms write into
/// a separate [`ChainData`](crate::data::ChainData) workspace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SerialChain<T: Scalar, const N: usize> {
    /// The joints from base to tip; link i (1-based, as in the paper) is moved by `joints[i-1]`.
    pub joints: [Joint<T>; N],
    /// Gravity acceleration in the base frame, m/s² (default (0, 0, −9.81)).
    pub gravity: Vector3<T>,
}

impl<T: Scalar, const N: usize> SerialChain<T, N> {
    /// Builds the model from an extracted chain.
    ///
    /// # Errors
    /// [`UrdfError::DofMismatch`] when the chain does not have exactly `N` moving joints.
    pub fn from_spec(spec: &ChainSpec) -> Result<Self, UrdfError> {
        if spec.joints.len() != N {
            return Err(UrdfError::DofMismatch {
                expected: N,
                found: spec.joints.len(),
                joints: spec
                    .joints
                    .iter()
                    .map(|j| j.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        }
        let c = T::of_f64;
        let m3 = |m: &[[f64; 3]; 3]| Matrix3::from_fn(|i, j| c(m[i][j]));
        let v3 = |v: &[f64; 3]| Vector3::new(c(v[0]), c(v[1]), c(v[2]));
        let joints = core::array::from_fn(|i| {
            let j = &spec.joints[i];
            Joint {
                kind: j.kind,
                rotation: m3(&j.rotation),
                translation: v3(&j.translation),
                axis: v3(&j.axis),
                mass: c(j.body.mass),
                com: v3(&j.body.com),
                inertia: m3(&j.body.inertia),
                armature: T::zero(),
            }
        });
        Ok(Self {
            joints,
            gravity: Vector3::new(T::zero(), T::zero(), c(-9.81)),
        })
    }

    /// Parses URDF text into a chain of exactly `N` moving joints.
    ///
    /// # Errors
    /// Every [`UrdfError`]: malformed XML, no unique root, an ambiguous or broken chain, a moving
    /// body without positive mass, a non-physical inertia, a non-finite value, `N` mismatch.
    pub fn from_urdf_str(text: &str) -> Result<Self, UrdfError> {
        Self::from_spec(&crate::urdf::chain_from_urdf_str(text)?)
    }

    /// Reads and parses a URDF file.
    ///
    /// # Errors
    /// [`UrdfError::Io`] if the file cannot be read, otherwise as [`Self::from_urdf_str`].
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>) -> Result<Self, UrdfError> {
        Self::from_spec(&crate::urdf::read_urdf_file(path.as_ref())?)
    }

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
