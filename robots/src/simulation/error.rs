//! Why a simulation could not be set up or run, and the check of one setting.

use crate::dynamics::forward_dynamics::SingularMassMatrix;

/// Why a simulation could not be set up or run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The sample period is not finite and positive.
    #[error("sample period dt = {0} s: expected a finite value > 0")]
    Period(f64),
    /// No substep.
    #[error("substeps = 0: expected at least one RK4 step per sample")]
    Substeps,
    /// A force on a link the arm does not have.
    #[error("a force on link {link}: the arm's links are 1..={links}")]
    Link {
        /// The link given.
        link: usize,
        /// The arm's links.
        links: usize,
    },
    /// A force or trajectory value out of range.
    #[error("{field} = {}: expected {expected}", observer_core::validate::Shown(*.value))]
    Invalid {
        /// The field.
        field: &'static str,
        /// The value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// The state became non-physical (it diverged).
    #[error(transparent)]
    Singular(#[from] SingularMassMatrix),
}

pub(super) fn check(
    field: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), SimError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(SimError::Invalid {
            field,
            value,
            expected,
        })
    }
}
