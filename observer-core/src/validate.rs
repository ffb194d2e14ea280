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
    #[error("{field}[{joint}] = {}: a threshold must be finite and > 0 (N·m)", Shown(*.value))]
    Threshold {
        /// The option's name.
        field: &'static str,
        /// The joint, 1-based.
        joint: usize,
        /// The value given.
        value: f64,
    },
    /// A per-joint setting is outside its range.
    #[error("{field}[{joint}] = {}: expected {expected}", Shown(*.value))]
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
    #[error("{field} = {}: expected {expected}", Shown(*.value))]
    OutOfRange {
        /// The option's name.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What was expected, in words.
        expected: &'static str,
    },
}

/// A number as an error shows it: plain where that is short, in exponent form where plain
/// would print hundreds of digits (`1e300`, not a 301-digit integer) or many zeros (`1e-320`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shown(pub f64);

impl core::fmt::Display for Shown {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v.is_finite() && v != 0.0 && !(1e-4..1e15).contains(&a) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;
    use std::string::ToString;

    /// An error quotes a huge or tiny value in a few characters, the value itself being
    /// recoverable from the text (it parses back to the same f64).
    #[test]
    fn huge_and_tiny_values_are_short() {
        for v in [1e300, -1e300, 1e-320, 3.5e-7, f64::MAX] {
            let text = Shown(v).to_string();
            assert!(text.len() <= 24, "{v}: {text}");
            assert_eq!(text.parse::<f64>().unwrap(), v, "{text}");
        }
        for (v, plain) in [(0.5, "0.5"), (120.0, "120"), (0.0, "0"), (-2.25, "-2.25")] {
            assert_eq!(Shown(v).to_string(), plain);
        }
        assert_eq!(Shown(f64::NAN).to_string(), "NaN");
        let e = ConfigError::OutOfRange {
            field: "hold",
            value: 1e300,
            expected: "a finite value ≥ 0",
        };
        assert_eq!(e.to_string(), "hold = 1e300: expected a finite value ≥ 0");
    }
}
