//! Forward dynamics q̈ = M(q)⁻¹(τ − C(q,q̇)q̇ − G(q)), for the simulator.

use nalgebra::SVector;
use observer_core::Scalar;

use crate::dynamics::data::ChainData;
use crate::dynamics::{crba::crba, rnea::nonlinear_effects};
use crate::model::chain::SerialChain;

/// M(q) was not positive definite (a non-physical model or non-finite input).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the mass matrix is not positive definite at this configuration")]
pub struct SingularMassMatrix;

/// q̈ for joint torques τ: CRBA and a Cholesky solve (O(N³), trivial for N = 6), on the stack.
///
/// # Errors
/// [`SingularMassMatrix`] if the Cholesky factorization fails.
pub fn forward_dynamics<T: Scalar, const N: usize>(
    model: &SerialChain<T, N>,
    data: &mut ChainData<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
    tau: &SVector<T, N>,
) -> Result<SVector<T, N>, SingularMassMatrix> {
    let nle = nonlinear_effects(model, data, q, qd);
    let m = crba(model, data, q);
    let chol = m.cholesky().ok_or(SingularMassMatrix)?;
    Ok(chol.solve(&(tau - nle)))
}
