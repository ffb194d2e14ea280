//! Constructors from cut-off frequencies in Hz, validated against the sample period.

use core::f64::consts::PI;

use observer_core::Scalar;

use crate::designs::{
    BandPass2, ButterworthBandPass4, ButterworthLowPass2, ButterworthLowPass3, ButterworthLowPass4,
    HighPass1, LowPass1,
};

/// A cut-off frequency that would give a useless or silently unstable filter.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CutoffError {
    /// Not a positive finite number.
    #[error("cut-off `{name}` = {hz} Hz must be positive and finite")]
    NotPositive {
        /// Which cut-off.
        name: &'static str,
        /// The value given.
        hz: f64,
    },
    /// At or above the Nyquist frequency 1/(2 dt) of the sample period.
    #[error("cut-off `{name}` = {hz} Hz is not below the Nyquist frequency {nyquist_hz} Hz of dt = {dt} s")]
    AboveNyquist {
        /// Which cut-off.
        name: &'static str,
        /// The value given.
        hz: f64,
        /// 1/(2 dt).
        nyquist_hz: f64,
        /// The sample period.
        dt: f64,
    },
    /// The sample period is not positive and finite.
    #[error("sample period dt = {dt} s must be positive and finite")]
    InvalidPeriod {
        /// The value given.
        dt: f64,
    },
    /// A band's lower edge is not below its upper edge.
    #[error("band edges must satisfy low < high, got low = {low_hz} Hz, high = {high_hz} Hz")]
    EmptyBand {
        /// Lower edge.
        low_hz: f64,
        /// Upper edge.
        high_hz: f64,
    },
}

fn check(name: &'static str, hz: f64, dt: f64) -> Result<f64, CutoffError> {
    if !(dt > 0.0) || !dt.is_finite() {
        return Err(CutoffError::InvalidPeriod { dt });
    }
    if !(hz > 0.0) || !hz.is_finite() {
        return Err(CutoffError::NotPositive { name, hz });
    }
    let nyquist_hz = observer_core::discretize::nyquist_hz(dt);
    if hz >= nyquist_hz {
        return Err(CutoffError::AboveNyquist {
            name,
            hz,
            nyquist_hz,
            dt,
        });
    }
    Ok(2.0 * PI * hz)
}

fn band(low_hz: f64, high_hz: f64, dt: f64) -> Result<(f64, f64), CutoffError> {
    let w1 = check("low", low_hz, dt)?;
    let w2 = check("high", high_hz, dt)?;
    if !(low_hz < high_hz) {
        return Err(CutoffError::EmptyBand { low_hz, high_hz });
    }
    Ok((w1, w2))
}

impl<T: Scalar> LowPass1<T> {
    /// K = 2π·`hz` (the paper's LPOB uses 19.5 Hz).
    ///
    /// # Errors
    /// [`CutoffError`] unless 0 < `hz` < 1/(2 `dt`).
    pub fn from_cutoff_hz(hz: f64, dt: f64) -> Result<Self, CutoffError> {
        Ok(Self::new(T::of_f64(check("cutoff", hz, dt)?)))
    }
}

impl<T: Scalar> HighPass1<T> {
    /// K = 2π·`hz`.
    ///
    /// # Errors
    /// [`CutoffError`] unless 0 < `hz` < 1/(2 `dt`).
    pub fn from_cutoff_hz(hz: f64, dt: f64) -> Result<Self, CutoffError> {
        Ok(Self::new(T::of_f64(check("cutoff", hz, dt)?)))
    }
}

impl<T: Scalar> BandPass2<T> {
    /// K2 = 2π·`low_hz` (high-pass edge), K1 = 2π·`high_hz` (low-pass edge); the paper's BPOB
    /// uses 4.6–19.5 Hz.
    ///
    /// # Errors
    /// [`CutoffError`] unless 0 < `low_hz` < `high_hz` < 1/(2 `dt`).
    pub fn from_band_hz(low_hz: f64, high_hz: f64, dt: f64) -> Result<Self, CutoffError> {
        let (w_low, w_high) = band(low_hz, high_hz, dt)?;
        Ok(Self::new(T::of_f64(w_high), T::of_f64(w_low)))
    }
}

impl<T: Scalar> ButterworthLowPass2<T> {
    /// ω = 2π·`hz`.
    ///
    /// # Errors
    /// [`CutoffError`] unless 0 < `hz` < 1/(2 `dt`).
    pub fn from_cutoff_hz(hz: f64, dt: f64) -> Result<Self, CutoffError> {
        Ok(Self::new(T::of_f64(check("cutoff", hz, dt)?)))
    }
}

impl<T: Scalar> ButterworthLowPass3<T> {
    /// ω = 2π·`hz`.
    ///
    /// # Errors
    /// [`CutoffError`] unless 0 < `hz` < 1/(2 `dt`).
    pub fn from_cutoff_hz(hz: f64, dt: f64) -> Result<Self, CutoffError> {
        Ok(Self::new(T::of_f64(check("cutoff", hz, dt)?)))
    }
}

impl<T: Scalar> ButterworthLowPass4<T> {
    /// ω = 2π·`hz`.
    ///
    /// # Errors
    /// [`CutoffError`] unless 0 < `hz` < 1/(2 `dt`).
    pub fn from_cutoff_hz(hz: f64, dt: f64) -> Result<Self, CutoffError> {
        Ok(Self::new(T::of_f64(check("cutoff", hz, dt)?)))
    }
}

impl<T: Scalar> ButterworthBandPass4<T> {
    /// ω1 = 2π·`low_hz`, ω2 = 2π·`high_hz`.
    ///
    /// # Errors
    /// [`CutoffError`] unless 0 < `low_hz` < `high_hz` < 1/(2 `dt`).
    pub fn from_band_hz(low_hz: f64, high_hz: f64, dt: f64) -> Result<Self, CutoffError> {
        let (w1, w2) = band(low_hz, high_hz, dt)?;
        Ok(Self::new(T::of_f64(w1), T::of_f64(w2)))
    }
}
