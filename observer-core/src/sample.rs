//! One sample of an arm: the one type that logs, the simulator and the monitor share.

use nalgebra::SVector;

use crate::scalar::Scalar;

/// The arm's state and effort at time `t`: what a controller logs, what the simulator
/// measures, and what [`CollisionMonitor::step_block`](crate::CollisionMonitor::step_block)
/// steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<T: Scalar, const N: usize> {
    /// Time, s.
    pub t: T,
    /// Joint positions q, rad (m for a prismatic joint).
    pub q: SVector<T, N>,
    /// Joint velocities q̇, rad/s.
    pub qd: SVector<T, N>,
    /// Joint (motor side) torques τ, N·m: measured, or the motor model's n_har·K_dri·i_m.
    pub tau: SVector<T, N>,
}

impl<T: Scalar, const N: usize> Sample<T, N> {
    /// The sample at `t` with these values.
    pub fn new(t: T, q: SVector<T, N>, qd: SVector<T, N>, tau: SVector<T, N>) -> Self {
        Self { t, q, qd, tau }
    }
}
