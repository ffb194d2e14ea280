//! Validation of every setting at construction: a monitor that accepted a NaN threshold, a
//! negative timing or an unstable filter would fail silently in the loop, so the constructors
//! reject them with an error naming the field and the value.

use crate::discretize::DiscretizeError;
use crate::scalar::Scalar;

/// Why a filter, observer, supervisor or monitor could not be built.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The filter has a pole with a non-negative real part: its residual would drift or
    /// diverge (`k/(s − k)`, `k/s`, a gain K ≤ 0).
    #[error("the {which} filter is not strictly stable (a pole with real part ≥ 0); check its parameters")]
    UnstableFilter {
        /// Which filter ("lpob", "bpob", …).
        which: &'static str,
    },
    /// The filter could not be discretized at the sample period.
    #[error(transparent)]
    Discretize(#[from] DiscretizeError),
    /// A per-joint threshold is not finite and positive.
    #[error("{field}[{joint}] = {value}: a threshold must be finite and > 0 (N·m)")]
    Threshold {
        /// The option's name.
        field: &'static str,
        /// The joint, 1-based.
        joint: usize,
        /// The value given.
        value: f64,
    },
    /// A per-joint setting is outside its range.
    #[error("{field}[{joint}] = {value}: expected {expected}")]
    JointOutOfRange {
        /// The option's name.
        field: &'static str,
        /// The joint, 1-based.
        joint: usize,
        /// The value given.
        value: f64,
        /// What was expected, in words.
        expected: &'static str,
    },
    /// A scalar setting is outside its range.
    #[error("{field} = {value}: expected {expected}")]
    OutOfRange {
        /// The option's name.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What was expected, in words.
        expected: &'static str,
    },
}

/// Checks that every entry of `v` is finite and > 0.
pub(crate) fn positive_vector<T: Scalar, const N: usize>(
    field: &'static str,
    v: &nalgebra::SVector<T, N>,
) -> Result<(), ConfigError> {
    for (i, x) in v.iter().enumerate() {
        if !(*x > T::zero()) || !x.is_finite() {
            return Err(ConfigError::Threshold {
                field,
                joint: i + 1,
                value: x.as_f64(),
            });
        }
    }
    Ok(())
}

/// Checks that every entry of `v` is finite and ≥ 0.
pub(crate) fn non_negative_vector<T: Scalar, const N: usize>(
    field: &'static str,
    v: &nalgebra::SVector<T, N>,
) -> Result<(), ConfigError> {
    for x in v.iter() {
        non_negative(field, *x)?;
    }
    Ok(())
}

/// Checks a finite value ≥ 0 (timings, s).
pub(crate) fn non_negative<T: Scalar>(field: &'static str, x: T) -> Result<(), ConfigError> {
    if !(x >= T::zero()) || !x.is_finite() {
        return Err(ConfigError::OutOfRange {
            field,
            value: x.as_f64(),
            expected: "a finite value ≥ 0",
        });
    }
    Ok(())
}

/// Checks a finite value > 0.
pub(crate) fn positive<T: Scalar>(field: &'static str, x: T) -> Result<(), ConfigError> {
    if !(x > T::zero()) || !x.is_finite() {
        return Err(ConfigError::OutOfRange {
            field,
            value: x.as_f64(),
            expected: "a finite value > 0",
        });
    }
    Ok(())
}

/// Checks a finite value in [lo, hi].
pub(crate) fn in_range<T: Scalar>(
    field: &'static str,
    x: T,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<(), ConfigError> {
    let v = x.as_f64();
    if !(v >= lo && v <= hi) {
        return Err(ConfigError::OutOfRange {
            field,
            value: v,
            expected,
        });
    }
    Ok(())
}
