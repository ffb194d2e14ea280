//! The model of a URDF: a [`SerialChain`] built from the chain the reader extracts
//! ([`crate::model::urdf`]). Apart from both, so that the model knows nothing of the file
//! format and the reader (which the build script runs too) nothing of the model's types.

use nalgebra::{Matrix3, Vector3};
use observer_core::Scalar;

use crate::model::chain::{Joint, SerialChain};
use crate::model::urdf::{ChainSpec, UrdfError};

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
        Self::from_spec(&crate::model::urdf::chain_from_urdf_str(text)?)
    }

    /// Reads and parses a URDF file.
    ///
    /// # Errors
    /// [`UrdfError::Io`] if the file cannot be read, otherwise as [`Self::from_urdf_str`].
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>) -> Result<Self, UrdfError> {
        Self::from_spec(&crate::model::urdf::read_urdf_file(path.as_ref())?)
    }
}
