//! The workspace of the algorithms (Pinocchio's `Data`): every buffer a call needs, built once.

use nalgebra::{Matrix3, SMatrix, Vector3};
use observer_core::Scalar;

/// Preallocated per-joint buffers, all in the base (world) frame. Created once per model with
/// [`ChainData::new`]; the algorithms overwrite them and never allocate.
#[derive(Clone, Copy, Debug)]
pub struct ChainData<T: Scalar, const N: usize> {
    /// Rotation of link i's frame.
    pub rotation: [Matrix3<T>; N],
    /// Origin of link i's frame (on joint i's axis).
    pub position: [Vector3<T>; N],
    /// Angular part of joint i's motion subspace Sᵢ (the world axis for a revolute joint).
    pub s_angular: [Vector3<T>; N],
    /// Linear part of Sᵢ at the world origin (pᵢ × aᵢ for a revolute joint, aᵢ for a prismatic one).
    pub s_linear: [Vector3<T>; N],
    /// Centre of mass of body i.
    pub com: [Vector3<T>; N],
    /// Angular velocity of body i.
    pub omega: [Vector3<T>; N],
    /// Velocity of the body-fixed point at the world origin, body i.
    pub velocity: [Vector3<T>; N],
    /// Spatial force / momentum accumulators (moment about the world origin, force).
    pub(crate) acc_n: [Vector3<T>; N],
    pub(crate) acc_f: [Vector3<T>; N],
    /// Joint-space inertia written by [`crate::dynamics::crba`].
    pub mass_matrix: SMatrix<T, N, N>,
}

impl<T: Scalar, const N: usize> ChainData<T, N> {
    /// A zeroed workspace for a chain of `N` joints.
    pub fn new() -> Self {
        let z = Vector3::zeros();
        Self {
            rotation: [Matrix3::identity(); N],
            position: [z; N],
            s_angular: [z; N],
            s_linear: [z; N],
            com: [z; N],
            omega: [z; N],
            velocity: [z; N],
            acc_n: [z; N],
            acc_f: [z; N],
            mass_matrix: SMatrix::zeros(),
        }
    }
}

impl<T: Scalar, const N: usize> Default for ChainData<T, N> {
    fn default() -> Self {
        Self::new()
    }
}
