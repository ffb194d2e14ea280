//! # observer-core
//!
//! The traits and the mathematics of tauwatch: transfer functions and their state-space forms,
//! discretization, multi-channel filter banks, the rigid-body dynamics traits, and (built on
//! them) the convolution-filtering force observer of Li, Ye and Wu (2019).
//!
//! `no_std` without the default `std` feature; nothing in a `step` allocates.
//!
//! # Renames
//! For code written against earlier versions: `distinction` is [`supervisor`] (its options,
//! events, isolation and state machine), `detection` and `isolation` are
//! [`supervisor::isolation`]'s one Eq. 32–33 implementation, `config` is [`validate`]; the
//! `JointSample` trait and its tuple impl are the one [`Sample`] type; `step_block`'s sink is
//! `(sample, output)` and infallible, with [`CollisionMonitor::try_step_block`] for sinks that
//! fail; `JointStates::step(t, qd)` takes the time first, as every `step` does; the monitor's
//! observers are [`ResidualMonitor`], and `MonitorOutput` carries the sample time and the N1 in
//! force.
#![cfg_attr(not(feature = "std"), no_std)]

pub mod calibration;
pub mod discretize;
pub mod dynamics;
pub mod elapsed;
pub mod episode;
pub mod filter;
pub mod filter_bank;
pub mod matrix_exp;
pub mod monitor;
pub mod motor;
pub mod observer;
pub mod polynomial;
pub mod realization;
pub mod sample;
pub mod scalar;
#[cfg(feature = "serde")]
pub mod serde_array;
pub mod series;
pub mod sincos;
pub mod startup;
pub mod state_space;
pub mod supervisor;
pub mod thresholds;
pub mod transfer;
pub mod validate;

pub use calibration::{
    Calibration, CalibrationError, CalibrationOptions, Calibrator, Margins, SampleRole, StatePeaks,
};
pub use discretize::{Discretization, DiscretizeError};
pub use dynamics::{
    CoriolisTranspose, Gravity, Inertia, JointFriction, NoFriction, ObserverDynamics,
    ObserverTerms, TERMS_BATCH,
};
pub use episode::{Action, Episode, EpisodeKind, Reaction};
pub use filter::Filter;
pub use filter_bank::{ChannelFilter, FilterBank, NoSteadyState};
pub use monitor::{
    CollisionMonitor, FaultReason, JointLimits, MonitorOutput, RepeatTracker, ResidualMonitor,
    ResidualOutput, SampleFault, SampleLimits, Signal, StuckLimits, IMPACT_BAND_HZ,
    JOINT_LIMIT_FACTOR,
};
pub use motor::MotorModel;
pub use observer::{
    ConvolutionObserver, HoldGains, ObserverOptions, ObserverStart, ResidualFilter,
};
pub use sample::Sample;
pub use scalar::Scalar;
pub use series::Series;
pub use startup::{StartupCorrection, StartupFit, StartupFitter, StartupOptions};
pub use state_space::{ContinuousStateSpace, DiscreteStateSpace, DiscreteTransferFunction};
pub use supervisor::{
    detect, CollisionReaction, Detection, Event, EventKind, IsolationOptions, Priority, Supervisor,
    SupervisorOptions, SupervisorOutput, WARMUP_OVERRIDE,
};
pub use thresholds::{
    ContactGate, Motion, MotionFeatures, MotionTracker, ThresholdEnvelope, MAX_DYNAMIC_SLOPE,
};
pub use thresholds::{JointStateOptions, JointStates, JointThresholds};
pub use transfer::{ConvolutionFilter, TransferFunction};
pub use validate::ConfigError;

/// Declares filters by their Laplace transfer function F(s).
///
/// ```
/// use observer_core::{transfer_function, ConvolutionFilter, TransferFunction};
///
/// transfer_function! {
///     /// The paper's low-pass (Eq. 16 with α = β = K).
///     pub LowPass { k } = k / (s + k);
///
///     /// A lightly damped resonance, to show powers and functions.
///     pub Resonance { w, z } = w^2 / (s^2 + 2 * z * w * s + w^2);
///
///     /// A biproper section, usable only in series compositions.
///     #[biproper]
///     pub Lead { a, b } = (s + a) / (s + b);
/// }
///
/// let lp = LowPass::new(10.0_f64);
/// assert_eq!(lp.denominator(), [10.0]);          // s + 10, monic
/// assert_eq!(lp.derivative().numerator(), [-100.0]); // ḟ counterpart −K²/(s+K) (Eq. 20)
/// assert_eq!(Resonance::new(2.0_f32, 0.5).denominator(), [2.0, 4.0]);
/// assert_eq!(Lead::new(1.0_f64, 4.0).feedthrough(), 1.0);
/// ```
///
/// # Syntax
/// `#[attrs] vis Name { p1, p2, … } = F(s);`, any number per call. In F: numbers (exact decimal
/// rationals), the parameters, `s`, `+ - * /`, parentheses, `x^n` with an integer literal `n`
/// (binding tighter than `*`, `/` and unary minus: `-s^2 = -(s^2)`; negative `n` only on
/// parameter expressions), and `sqrt exp ln sin cos tan` on parameter-only expressions.
///
/// # Designs
/// Four design functions give the classic analog filters by name, as a whole body or as a
/// factor (`butterworth(2, wc) * s / (s + k)`); `n` is an integer literal 1..=10, frequencies are
/// parameter expressions in rad/s, `rp_db` a positive literal. The prototype is computed at
/// compile time in closed form and scaled, so the order is still a literal and the ḟ
/// counterpart is derived as for any F. Each equals scipy.signal's design with `analog=True`
/// (1e-12 relative, `tests/designs_reference.rs`):
///
/// | in the macro | scipy.signal | poles |
/// | --- | --- | --- |
/// | `butterworth(n, wc)` | `butter(n, wc, analog=True)` | n |
/// | `bessel(n, wc)` | `bessel(n, wc, analog=True, norm='phase')` | n |
/// | `chebyshev1(n, rp_db, wc)` | `cheby1(n, rp_db, wc, analog=True)` | n |
/// | `butterworth_bandpass(n, w1, w2)` | `butter(n, [w1, w2], 'bandpass', analog=True)` | 2n |
///
/// ```
/// use observer_core::{transfer_function, ConvolutionFilter, TransferFunction};
///
/// transfer_function! {
///     /// 4th-order Butterworth at ωc: the hand-derived form would be
///     /// ωc⁴/((s² + 2 sin(π/8) ωc s + ωc²)(s² + 2 sin(3π/8) ωc s + ωc²)).
///     pub Butter4 { wc } = butterworth(4, wc);
///     pub Cheby { wc } = chebyshev1(3, 1, wc);
///     pub Band { w1, w2 } = butterworth_bandpass(2, w1, w2);
/// }
///
/// let wc = 2.0 * core::f64::consts::PI * 19.5;
/// let f = Butter4::new(wc);
/// assert!((f.frequency_response(wc).norm() - 0.5f64.sqrt()).abs() < 1e-12); // −3 dB at ωc
/// assert!((f.dc_gain() - 1.0).abs() < 1e-12);
/// let _fdot = f.derivative(); // L{ḟ} = s·F(s), since f(0⁺) = 0 for four poles
/// assert_eq!(Band::new(10.0, 40.0).denominator().len(), 4);
/// # let _ = Cheby::new(wc);
/// ```
///
/// Filters of three poles and more are realized as a cascade of first- and second-order
/// sections when discretized ([`TransferFunction::state_space`]), which keeps f32 filters within
/// 1e-5 where the controller canonical form is not; see [`realization`] for the measurements.
///
/// # What it generates
/// For `pub LowPass { k } = k / (s + k);` the macro computes, exactly and at compile time,
/// F = (k)/(s + k): order 1, strictly proper, f(0⁺) = k; and s·F − f(0⁺) = (−k²)/(s + k). It
/// emits, naming only `::observer_core::__private` paths:
///
/// ```text
/// #[derive(Clone, Copy, Debug, PartialEq)]
/// pub struct LowPass<T = f64> { pub k: T }
/// impl<T: Scalar> LowPass<T> { pub const PARAMETERS: &[&str] = &["k"]; pub const fn new(k: T) -> Self }
/// impl<T: Scalar> TransferFunction<T, 1> for LowPass<T> {
///     fn denominator(&self) -> [T; 1] { let lead = 1; [k / lead] }
///     fn numerator(&self) -> [T; 1]   { let lead = 1; [k / lead] }
/// }
/// pub struct LowPassDerivative<T = f64> { pub k: T }       // the ḟ counterpart
/// impl<T: Scalar> TransferFunction<T, 1> for LowPassDerivative<T> { /* numerator [−k·k] */ }
/// impl<T: Scalar> ConvolutionFilter<T, 1> for LowPass<T> { type Derivative = LowPassDerivative<T>; … }
/// ```
///
/// The order (here 1) is a literal in the generated impls, so filter banks and observers are
/// sized by it at compile time. Common factors sᵏ of numerator and denominator cancel; other
/// common factors are not searched for, so write F in lowest terms.
///
/// # Errors (at compile time, spanned on the offending tokens)
/// Improper F; biproper F without `#[biproper]`; a denominator without `s`; an identically zero
/// F; unknown identifiers or functions; non-integer powers, negative powers of expressions in `s`;
/// `s` inside a function call; duplicate parameters or a parameter named `s`; an empty body; a
/// design order that is not an integer literal in 1..=10, a ripple that is not a positive
/// literal, a design in a denominator, a frequency with `s`, the wrong number of arguments.
pub use observer_macros::transfer_function;

/// Paths the code generated by [`transfer_function!`] names, so that the expansion never depends
/// on the user's imports. Not part of the public API.
#[doc(hidden)]
pub mod __private {
    pub use crate::scalar::Scalar;
    pub use crate::transfer::{ConvolutionFilter, TransferFunction};
    pub use core;
    pub use nalgebra;
}
