//! The paper's observers as ready types: the LPOB (LowPass1 at 19.5 Hz) and the BPOB
//! (BandPass2 over 4.6–19.5 Hz), alone or together with the supervisor (Sect. 4.3, 5.3); and
//! the same pair with a four-pole Butterworth BPOB over the same band
//! ([`butterworth_bpob`], [`butterworth_monitor`]), compared with the paper's in
//! `tests/observer.rs` (`butterworth_bpob_against_the_papers`).

use observer_core::{
    CollisionMonitor, ConfigError, ConvolutionObserver, JointFriction, ObserverDynamics,
    ObserverOptions, ResidualMonitor, Scalar, SupervisorOptions,
};

use crate::cutoff::CutoffError;
use crate::designs::{BandPass2, ButterworthBandPass4, LowPass1};

/// LPOB cut-off, Hz (Sect. 5.2).
pub const LPOB_CUTOFF_HZ: f64 = 19.5;
/// BPOB lower edge, Hz: human contact forces lie in 0–4.6 Hz (Sect. 5.3).
pub const BPOB_LOW_HZ: f64 = 4.6;
/// BPOB upper edge, Hz.
pub const BPOB_HIGH_HZ: f64 = 19.5;

/// The low-pass observer.
pub type Lpob<T, D, Fr, const N: usize> = ConvolutionObserver<T, D, Fr, LowPass1<T>, 1, N>;
/// The band-pass observer.
pub type Bpob<T, D, Fr, const N: usize> = ConvolutionObserver<T, D, Fr, BandPass2<T>, 2, N>;
/// LPOB + BPOB on one dynamics evaluation, with the input checks and the impact band, without
/// a supervisor (a calibration replays logs through it).
pub type PaperResiduals<T, D, Fr, const N: usize> =
    ResidualMonitor<T, D, Fr, LowPass1<T>, BandPass2<T>, 1, 2, N>;
/// LPOB + BPOB + supervisor on one dynamics evaluation.
pub type PaperMonitor<T, D, Fr, const N: usize> =
    CollisionMonitor<T, D, Fr, LowPass1<T>, BandPass2<T>, 1, 2, N>;

/// The band-pass observer on a four-pole Butterworth band-pass over the paper's band.
pub type ButterworthBpob<T, D, Fr, const N: usize> =
    ConvolutionObserver<T, D, Fr, ButterworthBandPass4<T>, 4, N>;
/// LPOB + Butterworth BPOB + supervisor.
pub type ButterworthMonitor<T, D, Fr, const N: usize> =
    CollisionMonitor<T, D, Fr, LowPass1<T>, ButterworthBandPass4<T>, 1, 4, N>;

/// Why an observer could not be built.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ObserverError {
    /// A cut-off frequency is invalid for the sample period.
    #[error(transparent)]
    Cutoff(#[from] CutoffError),
    /// The filter or a setting is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
}

/// The LPOB with the paper's 19.5 Hz cut-off.
///
/// # Errors
/// [`ObserverError`] if `options.dt` puts 19.5 Hz at or above Nyquist, or is invalid.
pub fn lpob<T: Scalar, D: ObserverDynamics<T, N>, Fr: JointFriction<T, N>, const N: usize>(
    dynamics: D,
    friction: Fr,
    options: ObserverOptions<T, N>,
) -> Result<Lpob<T, D, Fr, N>, ObserverError> {
    let f = LowPass1::from_cutoff_hz(LPOB_CUTOFF_HZ, options.dt.as_f64())?;
    Ok(ConvolutionObserver::new(dynamics, friction, f, options)?)
}

/// The BPOB with the paper's 4.6–19.5 Hz band.
///
/// # Errors
/// As [`lpob`].
pub fn bpob<T: Scalar, D: ObserverDynamics<T, N>, Fr: JointFriction<T, N>, const N: usize>(
    dynamics: D,
    friction: Fr,
    options: ObserverOptions<T, N>,
) -> Result<Bpob<T, D, Fr, N>, ObserverError> {
    let f = BandPass2::from_band_hz(BPOB_LOW_HZ, BPOB_HIGH_HZ, options.dt.as_f64())?;
    Ok(ConvolutionObserver::new(dynamics, friction, f, options)?)
}

/// LPOB + BPOB + supervisor with the paper's filters.
///
/// # Errors
/// As [`lpob`].
pub fn paper_monitor<
    T: Scalar,
    D: ObserverDynamics<T, N>,
    Fr: JointFriction<T, N>,
    const N: usize,
>(
    dynamics: D,
    friction: Fr,
    options: ObserverOptions<T, N>,
    supervisor: SupervisorOptions<T, N>,
) -> Result<PaperMonitor<T, D, Fr, N>, ObserverError> {
    let b = BandPass2::from_band_hz(BPOB_LOW_HZ, BPOB_HIGH_HZ, options.dt.as_f64())?;
    monitor_with(dynamics, friction, options, supervisor, b)
}

/// LPOB + BPOB with the paper's filters, without a supervisor: the residuals a
/// [`paper_monitor`] with the same settings computes, and the model's dynamic torque a
/// calibration fits the thresholds' envelope with (`ResidualMonitor::with_dynamic_torque`).
///
/// # Errors
/// As [`lpob`].
pub fn paper_residuals<
    T: Scalar,
    D: ObserverDynamics<T, N>,
    Fr: JointFriction<T, N>,
    const N: usize,
>(
    dynamics: D,
    friction: Fr,
    options: ObserverOptions<T, N>,
) -> Result<PaperResiduals<T, D, Fr, N>, ObserverError> {
    let l = LowPass1::from_cutoff_hz(LPOB_CUTOFF_HZ, options.dt.as_f64())?;
    let b = BandPass2::from_band_hz(BPOB_LOW_HZ, BPOB_HIGH_HZ, options.dt.as_f64())?;
    Ok(ResidualMonitor::new(dynamics, friction, l, b, options)?.with_dynamic_torque())
}

/// The paper's LPOB, the band-pass `b` and the supervisor.
fn monitor_with<
    T: Scalar,
    D: ObserverDynamics<T, N>,
    Fr: JointFriction<T, N>,
    B: observer_core::ConvolutionFilter<T, O> + Copy,
    const O: usize,
    const N: usize,
>(
    dynamics: D,
    friction: Fr,
    options: ObserverOptions<T, N>,
    supervisor: SupervisorOptions<T, N>,
    b: B,
) -> Result<CollisionMonitor<T, D, Fr, LowPass1<T>, B, 1, O, N>, ObserverError> {
    let l = LowPass1::from_cutoff_hz(LPOB_CUTOFF_HZ, options.dt.as_f64())?;
    Ok(CollisionMonitor::new(
        dynamics, friction, l, b, options, supervisor,
    )?)
}

/// The BPOB on `butterworth_bandpass(2, 2π·4.6, 2π·19.5)`: the same band as the paper's, with
/// 40 dB/decade skirts on each side instead of 20. Measured on a simulated UR5
/// (`tests/observer.rs`, `tests/distinction.rs`): a 150 N impact stands 117× above a 60 N push
/// (16× with the paper's BPOB), but the 4-pole filter lags — at the same N2 the collision is
/// called 12 ms after the impact starts instead of 4 ms — so calibrate N2 to its push level.
///
/// # Errors
/// As [`lpob`].
pub fn butterworth_bpob<
    T: Scalar,
    D: ObserverDynamics<T, N>,
    Fr: JointFriction<T, N>,
    const N: usize,
>(
    dynamics: D,
    friction: Fr,
    options: ObserverOptions<T, N>,
) -> Result<ButterworthBpob<T, D, Fr, N>, ObserverError> {
    let f = ButterworthBandPass4::from_band_hz(BPOB_LOW_HZ, BPOB_HIGH_HZ, options.dt.as_f64())?;
    Ok(ConvolutionObserver::new(dynamics, friction, f, options)?)
}

/// LPOB + Butterworth BPOB + supervisor.
///
/// # Errors
/// As [`lpob`].
pub fn butterworth_monitor<
    T: Scalar,
    D: ObserverDynamics<T, N>,
    Fr: JointFriction<T, N>,
    const N: usize,
>(
    dynamics: D,
    friction: Fr,
    options: ObserverOptions<T, N>,
    supervisor: SupervisorOptions<T, N>,
) -> Result<ButterworthMonitor<T, D, Fr, N>, ObserverError> {
    let b = ButterworthBandPass4::from_band_hz(BPOB_LOW_HZ, BPOB_HIGH_HZ, options.dt.as_f64())?;
    monitor_with(dynamics, friction, options, supervisor, b)
}
