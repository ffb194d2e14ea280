//! Thresholds bounded by the arm's state, not one number per joint (time-variant thresholds,
//! as in Sotoudehnejad et al. 2012, "Counteracting modeling errors for sensitive
//! observer-based manipulator collision detection").
//!
//! A model is never exact, and its errors scale with the motion: an inertial error ΔM·q̈ with
//! the dynamic torque, a friction error with the speed, a mass or centre-of-mass error with
//! gravity, and a torque channel that lags the state by d with the torque's change over d.
//! A threshold fitted on calibration motions as one number is exceeded by a motion twice as
//! fast. So N1 is
//!
//! N1_i(t) = max(N_i\[state\], A_i\[state\] + b_i·|q̇_i| + c_i·D_i(t) + e_i·Δ_i(t) + d_i·|G_i(q)|
//!                + u_i·σ_i(q)),
//!
//! with N_i the constant thresholds of [`crate::thresholds`] (the peak rule: the envelope only
//! ever raises N1, so a detector with an envelope is never more sensitive, nor more prone to
//! false alarms, than one without it where the arm moves as it did in calibration), A_i the
//! envelope's own constant per joint state, and
//! * D_i the **held dynamic torque**: the peak of |d_i| decaying with time constant `hold`,
//!   d = f * (Mq̈ + Cq̇) the model's own motion torque through the LPOB filter
//!   ([`ResidualFilter::dynamic_torque`](crate::ResidualFilter::dynamic_torque)): what an
//!   inertial error scales with;
//! * Δ_i the **recent change of the model torque**: the peak of |τ̂_i − LP_hold(τ̂_i)|, the
//!   model's whole torque τ̂ = f * (Mq̈ + Cq̇ + G + F) less its own low-pass at `hold`,
//!   decaying with time constant `hold` as D does. A torque channel that is smoothed or late
//!   by d reads τ̂(t − d), so its residual is the change of τ̂ over d, which this covers — the
//!   change of gravity and friction included, which D misses. It is held because the
//!   residual does not fall with it: where τ̂ turns back, τ̂ − LP_hold(τ̂) passes through zero
//!   while the model's error of the motion before is still in the residual. Unheld, N1 of
//!   joint 4 dipped from 16 N·m to 0.29 N·m 0.14 s after a 337 N·m impact on the simulated
//!   suite's run 764, under the rebound's −0.24 N·m: a false contact.
//!
//!   Both are capped by the motors' reading while a collision is under way (below);
//! * σ_i the **spread of the model's torque at rest** at the pose,
//!   [`ObserverDynamics::rest_torque_spread`](crate::ObserverDynamics::rest_torque_spread):
//!   the posterior standard deviation of G_i(q) + F_o,i that the calibration's fit left. The
//!   other slopes are fitted on the calibration logs, so they cover the model's errors where
//!   the logs went; σ is what says how wrong the model may be where they did not (a pose no
//!   calibration motion reached: an elbow on its other side). u is not fitted — the logs
//!   cannot show it — but a number of standard deviations the calibration is asked for
//!   ([`SPREAD_SIGMAS`] on the joints where it matters, by default).
//!
//! # Why these features and not the acceleration
//! Every feature that a collision moves lifts the threshold just when the collision should
//! cross it. A collision's torque τ_ext accelerates the arm: q̈ = M⁻¹τ_ext, which on a wrist
//! (M ≈ 0.01 kg·m²) is a hundred times τ_ext, so a term c·‖q̈‖ would hide every wrist impact.
//! Speed and gravity do not move within the milliseconds of a detection at all.
//!
//! # A collision does not lift them
//! The model's torques see a collision's torque one to one: an impact accelerates the arm,
//! so d and τ̂ take f * τ_ext on top of the motion's torque, and so does the residual r,
//! while the motors' torque τ = τ̂ − r = f * τ_m does not move with it (the controller
//! answers only over its own loop). With the model's readings alone, N1 rose by
//! (c + e)·margin of the collision's own residual, 0.4–0.5 where the calibration asked for
//! the largest slopes: at 100 Hz an impact's whole residual falls in one row, and N1 of a
//! simulated M0609's joint 1 went from 7.6 to 11.9 N·m under its 9.1 N·m LPOB (README,
//! *Rehearsing a real arm*). So at run time, where over the last [`CONTACT_WINDOW`] the
//! residual rose by at least half of the constant N1 and the motors made less than
//! [`MOTORS_FOLLOW`] of the model's rise, the residual is taken for a contact's until it falls
//! below half of N1 again, and meanwhile each feature takes the smaller of the model's and the
//! motors' reading: min(|d|, |d − r|) and min(|τ̂ − LP(τ̂)|, |τ − LP(τ)|), the low-pass of τ̂
//! following τ so that the change after the contact does not remember it. With a contact x
//! on top, min(|d₀ + x|, |d₀ − ε|) ≤ |d₀| + |ε| (d₀ the motion's torque, ε the model's error
//! in r) whatever x is.
//!
//! Why a gate and not the minimum everywhere: free of contact the two readings differ by the
//! model's error and the sample's noise, and at 1 kHz the motors' per-sample step is mostly
//! noise (on the reallike `payload_fast` arm, 55–82 % of the moving samples would have
//! counted as "not followed"), so an ungated minimum fed the calibration's fit readings that
//! change at random. Noise never moves the residual by half of N1 within 10 ms (N1 is at
//! least twice the calibration's peak), and a collision N1 can find always does. A slow push
//! needs nothing: the controller holds the motion, so the model's readings do not see it.
//! What is left is a late torque channel: its onset looks as a collision does (only τ̂
//! moves) and lifts N1 by the model's readings, as before, so `check` finds the delay and
//! `[input] torque_delay` takes it out first. The calibration's logs are collision-free: it
//! reads the model alone. It keeps (c + e)·margin ≤ [`MAX_DYNAMIC_SLOPE`].

use nalgebra::SVector;

use crate::scalar::Scalar;
use crate::validate::{non_negative, ConfigError};

/// The largest sum of the torque slopes (c + e)·margin the calibration sets: N1 grows by at
/// most this fraction of the torques it reads, and a collision the gate misses (a late
/// channel's onset looks the same) raises it by at most this fraction of its own residual.
pub const MAX_DYNAMIC_SLOPE: f64 = 0.5;

/// The span over which a rise of the residual counts as a collision's, s: one 100 Hz row, and
/// about the 19.5 Hz LPOB's own time constant (8.2 ms), over which a collision's residual rises.
pub const CONTACT_WINDOW: f64 = 0.01;

/// The least share of the model torque's rise over [`CONTACT_WINDOW`] that the motors' torque
/// must make for the rise to count as the arm's own motion (see the module documentation, *A
/// collision does not lift them*). A collision's rise the motors do not make at all (0); at
/// 100 Hz the row in which a fast motion starts carries a logged torque that stands for the
/// whole row, and the motors made 44 % of the model's rise there on the reallike
/// `payload_fast` arm rehearsed as a controller's log (the rest is the row's hold).
pub const MOTORS_FOLLOW: f64 = 0.25;

/// u: the standard deviations of the rest torque's spread a calibration that asks for it
/// ([`CalibrationOptions::envelope_spread`](crate::CalibrationOptions::envelope_spread))
/// should add to N1. The posterior is Gaussian only as far as the model's form is right, and
/// a wrong form (a torque constant left slightly off, friction the model lacks) hides in it:
/// on the reallike `current_gains` arm calibrated from its 20 s `calib_free` alone, the rest
/// residual at poses the log never reached was 3.3–3.8 σ. So 4, not the 3 of a Gaussian
/// bound. Not on every joint: where the posterior is wide because the logs are noisy (heavy
/// friction at 100 Hz) and N1 already covers it, 4 σ hides contacts the calibrated N1 finds
/// (`tauwatch::workflow::SpreadSigmas::Auto` chooses the joints).
pub const SPREAD_SIGMAS: f64 = 4.0;

/// The slopes of N1 in the arm's state (the module documentation's b, c, d), per joint; zero
/// slopes give the constant thresholds of [`crate::thresholds`].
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
pub struct ThresholdEnvelope<T: Scalar, const N: usize> {
    /// A while the joint rests or has just started or stopped, N·m.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub rest: SVector<T, N>,
    /// A while the joint has been moving, N·m.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub moving: SVector<T, N>,
    /// b: N·m per rad/s of the joint's speed (friction-model error).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub speed: SVector<T, N>,
    /// c: N·m per N·m of the held dynamic torque (inertial error).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub dynamic: SVector<T, N>,
    /// e: N·m per N·m of the model torque's recent change (a smoothed or late torque channel).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub change: SVector<T, N>,
    /// d: N·m per N·m of the joint's gravity torque (mass and centre-of-mass errors).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub gravity: SVector<T, N>,
    /// u: N·m per N·m of the standard deviation of the model's rest torque at the pose
    /// (poses the calibration did not visit); optional, default 0.
    #[cfg_attr(
        feature = "serde",
        serde(with = "crate::serde_array::vector", default = "zero_vector")
    )]
    pub spread: SVector<T, N>,
    /// The held dynamic torque decays, and the change is taken against a low-pass, with this
    /// time constant, s (0.1: longer than the LPOB's 8 ms and than the 40–100 ms by which a
    /// torque sensor's channel may lag).
    pub hold: T,
}

impl<T: Scalar, const N: usize> Default for ThresholdEnvelope<T, N> {
    /// Zero: the thresholds do not depend on the state.
    fn default() -> Self {
        Self {
            rest: SVector::zeros(),
            moving: SVector::zeros(),
            speed: SVector::zeros(),
            dynamic: SVector::zeros(),
            change: SVector::zeros(),
            gravity: SVector::zeros(),
            spread: SVector::zeros(),
            hold: T::of_f64(0.1),
        }
    }
}

impl<T: Scalar, const N: usize> ThresholdEnvelope<T, N> {
    /// The envelope where `moving[i]` says joint i has been moving for a while
    /// ([`JointStates::settled`](crate::thresholds::JointStates::settled)), for these features (N1 is the larger of it and the
    /// constant thresholds).
    #[inline]
    pub fn evaluate(&self, moving: &[bool; N], f: &MotionFeatures<T, N>) -> SVector<T, N> {
        SVector::from_fn(|i, _| {
            let a = if moving[i] {
                self.moving[i]
            } else {
                self.rest[i]
            };
            a + self.speed[i] * f.speed[i]
                + self.dynamic[i] * f.dynamic[i]
                + self.change[i] * f.change[i]
                + self.gravity[i] * f.gravity[i]
                + self.spread[i] * f.spread[i]
        })
    }

    /// Whether every slope is zero (then the envelope is a constant that the features do not
    /// move).
    pub fn is_constant(&self) -> bool {
        self.speed
            .iter()
            .chain(self.dynamic.iter())
            .chain(self.change.iter())
            .chain(self.gravity.iter())
            .chain(self.spread.iter())
            .all(|s| *s == T::zero())
    }

    /// Checks every slope and the hold are finite and ≥ 0, and each joint's torque slopes
    /// c + e below 1 (at 1 a collision lifts the threshold as fast as its residual rises).
    ///
    /// # Errors
    /// [`ConfigError::OutOfRange`] naming the field (`lpob_envelope.speed`, …).
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (field, v) in [
            ("lpob_envelope.rest", &self.rest),
            ("lpob_envelope.moving", &self.moving),
            ("lpob_envelope.speed", &self.speed),
            ("lpob_envelope.dynamic", &self.dynamic),
            ("lpob_envelope.change", &self.change),
            ("lpob_envelope.gravity", &self.gravity),
            ("lpob_envelope.spread", &self.spread),
        ] {
            for x in v.iter() {
                non_negative(field, *x)?;
            }
        }
        for (c, e) in self.dynamic.iter().zip(self.change.iter()) {
            if !(*c + *e < T::one()) {
                return Err(ConfigError::OutOfRange {
                    field: "lpob_envelope.dynamic",
                    value: (*c + *e).as_f64(),
                    expected: "dynamic + change < 1 per joint: at 1 a collision lifts N1 as fast as its residual",
                });
            }
        }
        non_negative("lpob_envelope.hold", self.hold)
    }
}

#[cfg(feature = "serde")]
fn zero_vector<T: Scalar, const N: usize>() -> SVector<T, N> {
    SVector::zeros()
}

/// The arm's state as the thresholds see it, per joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionFeatures<T: Scalar, const N: usize> {
    /// |q̇_i|, rad/s.
    pub speed: SVector<T, N>,
    /// The held |f * (Mq̈ + Cq̇)_i| (through a contact, the motors' reading caps it), N·m.
    pub dynamic: SVector<T, N>,
    /// The peak of |τ̂_i − LP_hold(τ̂_i)| decaying with `hold` (through a contact, the
    /// motors' reading caps it): the model torque's recent change, N·m.
    pub change: SVector<T, N>,
    /// |G_i(q)|, N·m.
    pub gravity: SVector<T, N>,
    /// σ_i(q), the rest torque's spread at the pose, N·m.
    pub spread: SVector<T, N>,
}

impl<T: Scalar, const N: usize> MotionFeatures<T, N> {
    /// All zero (an arm at rest with no gravity load).
    pub fn zero() -> Self {
        Self {
            speed: SVector::zeros(),
            dynamic: SVector::zeros(),
            change: SVector::zeros(),
            gravity: SVector::zeros(),
            spread: SVector::zeros(),
        }
    }
}
