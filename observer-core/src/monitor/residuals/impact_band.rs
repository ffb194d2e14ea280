//! The impact band: the BPOB through one more high-pass section, which a push passes as its
//! curvature and an impact as itself (the collision test of [`crate::supervisor`]).

use nalgebra::{Matrix1, SMatrix, SVector};

use crate::discretize::{nyquist_hz, Discretization};
use crate::filter_bank::FilterBank;
use crate::scalar::Scalar;
use crate::state_space::ContinuousStateSpace;
use crate::validate::{positive, ConfigError};

/// The impact band's high-pass section s/(s + ω_h), bilinear (it filters a sampled sequence).
pub(super) fn impact_band<T: Scalar, const N: usize>(
    hz: T,
    dt: T,
) -> Result<FilterBank<T, 1, N>, ConfigError> {
    positive("impact_band_hz", hz)?;
    if !(hz < nyquist_hz(dt)) {
        return Err(ConfigError::OutOfRange {
            field: "impact_band_hz",
            value: hz.as_f64(),
            expected: "a frequency below Nyquist",
        });
    }
    let w = T::two_pi() * hz;
    let ct = ContinuousStateSpace {
        a: Matrix1::new(-w),
        b: SVector::<T, 1>::new(T::one()),
        c: SMatrix::<T, 1, 1>::new(-w),
        d: T::one(),
    };
    Ok(FilterBank::new(ct.discretize(
        dt,
        Discretization::Tustin { prewarp_hz: None },
    )?))
}
