//! How motor currents become joint torques: τ = n_har · K_dri · i_m per joint (paper Sect. 2).
//! The one motor model of the workspace: the observer's current input, the simulated current
//! sensor and the log layouts of current loggers all use it.

use nalgebra::SVector;

use crate::scalar::Scalar;
use crate::validate::ConfigError;

/// The drive of each joint: its transmission ratio and its current-to-torque coefficient.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: serde::Serialize",
        deserialize = "T: serde::Deserialize<'de>"
    ))
)]
pub struct MotorModel<T: Scalar, const N: usize> {
    /// Transmission ratio n_har of each joint (motor to link).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub gear_ratio: SVector<T, N>,
    /// Current-to-torque coefficient K_dri of each joint's motor and driver, N·m/A.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub torque_constant: SVector<T, N>,
}

impl<T: Scalar, const N: usize> MotorModel<T, N> {
    /// A model with these gears and constants.
    pub fn new(gear_ratio: SVector<T, N>, torque_constant: SVector<T, N>) -> Self {
        Self {
            gear_ratio,
            torque_constant,
        }
    }

    /// N·m at the joint per A at the motor, n_har · K_dri.
    #[inline]
    pub fn torque_per_amp(&self) -> SVector<T, N> {
        self.gear_ratio.component_mul(&self.torque_constant)
    }

    /// τ = n_har · K_dri · i_m.
    #[inline]
    pub fn torque(&self, current: &SVector<T, N>) -> SVector<T, N> {
        self.torque_per_amp().component_mul(current)
    }

    /// Checks every gear and constant is finite and non-zero (a negative one flips a joint's
    /// sign, as some controllers' published constants do).
    ///
    /// # Errors
    /// [`ConfigError::JointOutOfRange`] naming the field and the joint.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (field, v) in [
            ("motor.gear_ratio", &self.gear_ratio),
            ("motor.torque_constant", &self.torque_constant),
        ] {
            for (i, x) in v.iter().enumerate() {
                if !(x.is_finite() && *x != T::zero()) {
                    return Err(ConfigError::JointOutOfRange {
                        field,
                        joint: i + 1,
                        value: x.as_f64(),
                        expected: "a finite, non-zero value",
                    });
                }
            }
        }
        Ok(())
    }
}

impl<T: Scalar, const N: usize> Default for MotorModel<T, N> {
    /// Unit gains: currents are already joint torques.
    fn default() -> Self {
        Self {
            gear_ratio: SVector::repeat(T::one()),
            torque_constant: SVector::repeat(T::one()),
        }
    }
}
