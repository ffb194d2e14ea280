//! The rigid-body dynamics an observer needs, one concern per trait (paper Eq. 1, 2, 5, 13, 30).
//!
//! For M(q)q̈ + C(q,q̇)q̇ + G(q) + F(q̇) = τ (Eq. 1) with the Christoffel-consistent C, so that
//! Ṁ = C + Cᵀ (Eq. 2). The methods take `&mut self` because an implementation owns its
//! preallocated workspace (the Model/Data split): evaluating never allocates.

use nalgebra::{SMatrix, SVector};

use crate::scalar::Scalar;

/// The joint-space inertia matrix M(q) and the generalized momentum P = M(q)q̇ (Eq. 5).
pub trait Inertia<T: Scalar, const N: usize> {
    /// M(q), symmetric positive definite.
    fn mass_matrix(&mut self, q: &SVector<T, N>) -> SMatrix<T, N, N>;

    /// P = M(q)q̇; implementations compute it in O(N) without forming M.
    fn momentum(&mut self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SVector<T, N> {
        self.mass_matrix(q) * qd
    }
}

/// The Coriolis-transpose term Cᵀ(q,q̇)q̇ = ∂T/∂q with T = ½q̇ᵀM(q)q̇ — the term of the momentum
/// dynamics Ṗ = τ + Cᵀq̇ − G − F that the observer integrates (Eq. 8 with Eq. 2).
pub trait CoriolisTranspose<T: Scalar, const N: usize> {
    /// Cᵀ(q,q̇)q̇.
    fn coriolis_transpose_times_velocity(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> SVector<T, N>;
}

/// The gravity torque G(q).
pub trait Gravity<T: Scalar, const N: usize> {
    /// G(q): the joint torques that hold the arm still against gravity.
    fn gravity(&mut self, q: &SVector<T, N>) -> SVector<T, N>;
}

/// Joint friction F(q̇) (Eq. 35, 36), independent of the arm's rigid-body model.
pub trait JointFriction<T: Scalar, const N: usize> {
    /// F(q̇): the torque friction opposes to the motion, with the sign of the velocity.
    fn friction(&self, qd: &SVector<T, N>) -> SVector<T, N>;
}

/// No friction model: F = 0 (friction compensation switched off, paper Sect. 4.2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoFriction;

impl<T: Scalar, const N: usize> JointFriction<T, N> for NoFriction {
    fn friction(&self, _qd: &SVector<T, N>) -> SVector<T, N> {
        SVector::zeros()
    }
}

/// Everything the convolution-filtering observer needs from the rigid-body model per sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObserverTerms<T: Scalar, const N: usize> {
    /// P = M(q)q̇.
    pub momentum: SVector<T, N>,
    /// Cᵀ(q,q̇)q̇.
    pub coriolis_transpose: SVector<T, N>,
    /// G(q).
    pub gravity: SVector<T, N>,
}

/// Samples per call of [`ObserverDynamics::observer_terms_batch`]: four f64 lanes fill a
/// 256-bit vector register.
pub const TERMS_BATCH: usize = 4;

/// The three observer terms in one call. The provided method calls the three traits in turn; a
/// model that can share work (one kinematics pass for all three) overrides it.
pub trait ObserverDynamics<T: Scalar, const N: usize>:
    Inertia<T, N> + CoriolisTranspose<T, N> + Gravity<T, N>
{
    /// P, Cᵀq̇ and G at (q, q̇).
    fn observer_terms(&mut self, q: &SVector<T, N>, qd: &SVector<T, N>) -> ObserverTerms<T, N> {
        ObserverTerms {
            momentum: self.momentum(q, qd),
            coriolis_transpose: self.coriolis_transpose_times_velocity(q, qd),
            gravity: self.gravity(q),
        }
    }

    /// The terms of [`TERMS_BATCH`] samples: entry k equals
    /// [`observer_terms`](Self::observer_terms)`(q[k], qd[k])` exactly. The terms depend on
    /// each sample alone, so a log replay evaluates a block of samples at once; a model that can
    /// run them side by side in SIMD lanes overrides this (the provided method goes one by one).
    fn observer_terms_batch(
        &mut self,
        q: &[SVector<T, N>; TERMS_BATCH],
        qd: &[SVector<T, N>; TERMS_BATCH],
    ) -> [ObserverTerms<T, N>; TERMS_BATCH] {
        core::array::from_fn(|k| self.observer_terms(&q[k], &qd[k]))
    }

    /// The standard deviation of the model's torque at rest at q, G(q) + the friction
    /// offsets, per joint, N·m: what the calibration left unknown of it (small at the poses
    /// its logs visited, the prior's width elsewhere), which the thresholds' envelope grows
    /// with ([`crate::envelope`]). The provided method knows nothing: zero.
    fn rest_torque_spread(&mut self, _q: &SVector<T, N>) -> SVector<T, N> {
        SVector::zeros()
    }
}
