//! Discretization of a continuous state-space system at a sample period.
//!
//! The observers use [`Discretization::FirstOrderHold`] by default: they filter the momentum P,
//! the torques and the model terms, signals that are smooth between samples, not steps. The
//! triangle hold interpolates them linearly and is exact for piecewise-linear inputs (it
//! reproduces scipy's `lsim` to 1e-14), so its error is O(dt²) where the zero-order hold's is
//! O(dt): on a simulated UR5 run the collision-free residual is 3e-5 N·m with FOH and 7e-2 N·m
//! with ZOH. Tustin is second order as well (4e-6 N·m there: under the bilinear map the ḟ
//! identity becomes an exact trapezoidal derivative of P) and also a fine choice; it maps series
//! compositions exactly and, prewarped, matches the frequency response at one frequency. The
//! zero-order hold is the exact choice only for signals that really are held (a DAC, a step).

use nalgebra::{SMatrix, SVector};

use crate::matrix_exp;
use crate::scalar::Scalar;
use crate::state_space::ContinuousStateSpace;
use crate::state_space::DiscreteStateSpace;

/// How the continuous system is turned into a discrete one (scipy `cont2discrete` names).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Discretization<T> {
    /// Zero-order hold ('zoh'): the input is held constant over each period; exact for steps.
    ZeroOrderHold,
    /// The bilinear map ('bilinear' in scipy's `cont2discrete`): Tustin without prewarping.
    Bilinear,
    /// Tustin / bilinear ('bilinear'), optionally prewarped so that the discrete frequency
    /// response equals the continuous one exactly at `prewarp_hz` (scipy's
    /// `cont2discrete(…, method='bilinear')` is `prewarp_hz: None`, i.e. [`Self::Bilinear`]).
    Tustin {
        /// Frequency (Hz) at which the response is matched; `None` for the plain bilinear map.
        prewarp_hz: Option<T>,
    },
    /// First-order (triangle) hold ('foh'): the input is interpolated linearly between samples.
    #[default]
    FirstOrderHold,
}

/// The Nyquist frequency of sample period `dt`, Hz: 1/(2·dt). Every frequency a sampled filter
/// is designed for must stay below it.
#[inline]
pub fn nyquist_hz<T: Scalar>(dt: T) -> T {
    T::one() / (dt + dt)
}

/// Why a system could not be discretized.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DiscretizeError {
    /// The sample period is zero, negative or not finite.
    #[error("sample period dt = {dt} s must be positive and finite")]
    InvalidPeriod {
        /// The period given, in seconds.
        dt: f64,
    },
    /// The prewarp frequency is not in (0, Nyquist).
    #[error("prewarp frequency {hz} Hz must be positive and below the Nyquist frequency {nyquist_hz} Hz")]
    InvalidPrewarp {
        /// The prewarp frequency given.
        hz: f64,
        /// 1 / (2 dt).
        nyquist_hz: f64,
    },
    /// I − A·dt/2 is singular: the system has a pole at s = 2/dt, which the bilinear map sends to ∞.
    #[error("the bilinear map is singular for this system at dt = {dt} s (a pole at s = 2/dt)")]
    SingularBilinear {
        /// The period, in seconds.
        dt: f64,
    },
    /// The continuous system or the result contains a NaN or an infinity.
    #[error("the discretized system is not finite (check the filter parameters)")]
    NotFinite,
}

impl<T: Scalar, const N: usize> ContinuousStateSpace<T, N> {
    /// Discretizes at sample period `dt` seconds with `method`.
    ///
    /// # Errors
    /// [`DiscretizeError`] when `dt` is not positive and finite, the prewarp frequency is not
    /// below Nyquist, the bilinear map is singular, or anything is not finite.
    pub fn discretize(
        &self,
        dt: T,
        method: Discretization<T>,
    ) -> Result<DiscreteStateSpace<T, N>, DiscretizeError> {
        if !(dt > T::zero()) || !dt.is_finite() {
            return Err(DiscretizeError::InvalidPeriod { dt: dt.as_f64() });
        }
        let finite = |m: &[T]| m.iter().all(|v| v.is_finite());
        if !finite(self.a.as_slice())
            || !finite(self.b.as_slice())
            || !finite(self.c.as_slice())
            || !self.d.is_finite()
        {
            return Err(DiscretizeError::NotFinite);
        }
        let out = match method {
            Discretization::ZeroOrderHold => {
                let p = matrix_exp::phi(&(self.a * dt));
                DiscreteStateSpace {
                    a: p.exp,
                    b: p.phi1 * self.b * dt,
                    c: self.c,
                    d: self.d,
                    dt,
                    state_map: SMatrix::identity(),
                    input_map: SVector::zeros(),
                }
            }
            Discretization::FirstOrderHold => {
                // scipy's 'foh': blocks ms11 = e^{A dt}, ms12 = dt φ₁ B, ms13 = dt φ₂ B of the
                // exponential of the augmented matrix.
                let p = matrix_exp::phi(&(self.a * dt));
                let ms12 = p.phi1 * self.b * dt;
                let ms13 = p.phi2 * self.b * dt;
                DiscreteStateSpace {
                    a: p.exp,
                    b: ms12 - ms13 + p.exp * ms13,
                    c: self.c,
                    d: self.d + (self.c * ms13)[0],
                    dt,
                    state_map: SMatrix::identity(),
                    input_map: ms13,
                }
            }
            Discretization::Bilinear | Discretization::Tustin { .. } => {
                let prewarp_hz = match method {
                    Discretization::Tustin { prewarp_hz } => prewarp_hz,
                    _ => None,
                };
                // With prewarping the map s = ω/tan(ω dt/2)·(z−1)/(z+1) is the bilinear map of
                // an effective period dt' = 2 tan(ω dt/2)/ω.
                let two = T::of_f64(2.0);
                let period = match prewarp_hz {
                    None => dt,
                    Some(hz) => {
                        let nyquist = nyquist_hz(dt);
                        if !(hz > T::zero()) || !(hz < nyquist) {
                            return Err(DiscretizeError::InvalidPrewarp {
                                hz: hz.as_f64(),
                                nyquist_hz: nyquist.as_f64(),
                            });
                        }
                        let w = two * T::pi() * hz;
                        two * (w * dt / two).tan() / w
                    }
                };
                let half = period / two;
                let id = SMatrix::<T, N, N>::identity();
                let ima_inv = (id - self.a * half)
                    .try_inverse()
                    .ok_or(DiscretizeError::SingularBilinear { dt: dt.as_f64() })?;
                let bd = ima_inv * self.b * period;
                let ima = id - self.a * half;
                DiscreteStateSpace {
                    a: ima_inv * (id + self.a * half),
                    b: bd,
                    c: self.c * ima_inv,
                    d: self.d + (self.c * bd)[0] / two,
                    dt,
                    state_map: ima,
                    input_map: self.b * half,
                }
            }
        };
        let ok = finite(out.a.as_slice())
            && finite(out.b.as_slice())
            && finite(out.c.as_slice())
            && out.d.is_finite();
        if ok {
            Ok(out)
        } else {
            Err(DiscretizeError::NotFinite)
        }
    }
}
