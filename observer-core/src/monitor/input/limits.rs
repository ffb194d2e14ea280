//! What an input sample must satisfy before it reaches a filter: the arm's limits, a step
//! no motion can make, and the stuck-channel limits.

use nalgebra::SVector;

use super::fault::{FaultReason, SampleFault, Signal};
use super::stuck::StuckLimits;
use crate::scalar::Scalar;
use crate::validate::{positive, positive_vector, ConfigError};

/// Plausibility limits of an input sample, per joint where the arm's limits differ per joint.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SampleLimits<T: Scalar, const N: usize> {
    /// Largest credible |q_i|, rad (joints may turn several times: 100 by default).
    pub max_position: T,
    /// Largest credible |q̇_i|, rad/s (50 by default, above any industrial arm's joint speed;
    /// [`from_joint_limits`](Self::from_joint_limits) sets three times the arm's own limits).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub max_velocity: SVector<T, N>,
    /// Largest credible |τ_i|, N·m (1e4 by default; three times the effort limit with
    /// [`from_joint_limits`](Self::from_joint_limits)).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub max_torque: SVector<T, N>,
    /// How many rejected samples in a row are bridged by holding the last valid one (5).
    pub max_bridged: u32,
    /// Largest credible |Δq_i − Δt·(q̇_i + q̇_i,prev)/2|, rad: how far a position may move from
    /// the last valid one beyond what the two velocities account for (trapezoid rule). An
    /// encoder glitch or a position spike inside `max_position` fails it; an impact does not
    /// (at 100 Hz a velocity change of 1 rad/s within one row leaves 5 mrad). 0.02 by default:
    /// a 0.02 rad glitch moves the UR5's gravity torque by ≈ 2 N·m for one sample, 0.2 N·m
    /// in the low-pass residual.
    pub max_position_step: T,
    /// The most repeats in a row of a bit-identical value per channel ([`StuckLimits`]; off by
    /// default, calibrated by `calibrate`): a longer run is a stuck channel, and the observers
    /// stop until it changes.
    #[cfg_attr(feature = "serde", serde(default))]
    pub stuck: StuckLimits<N>,
}

impl<T: Scalar, const N: usize> Default for SampleLimits<T, N> {
    fn default() -> Self {
        Self {
            max_position: T::of_f64(100.0),
            max_velocity: SVector::repeat(T::of_f64(50.0)),
            max_torque: SVector::repeat(T::of_f64(1e4)),
            max_bridged: 5,
            max_position_step: T::of_f64(0.02),
            stuck: StuckLimits::OFF,
        }
    }
}

/// The largest credible |q̇_i| and |τ_i| per joint (`[limits]` in detector.toml): the
/// [`SampleLimits`] an arm's description gives, raised where its calibration logs showed the
/// arm moving beyond them ([`SampleLimits::covering`]).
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
pub struct JointLimits<T: Scalar, const N: usize> {
    /// Largest credible |q̇_i|, rad/s.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub max_velocity: SVector<T, N>,
    /// Largest credible |τ_i|, N·m.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub max_torque: SVector<T, N>,
}

impl<T: Scalar, const N: usize> JointLimits<T, N> {
    /// Checks every limit is finite and > 0.
    ///
    /// # Errors
    /// [`ConfigError`] naming the limit.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive_vector("max_velocity", &self.max_velocity)?;
        positive_vector("max_torque", &self.max_torque)
    }
}

/// How far beyond an arm's rated limit a logged value is still taken as physical: a drive's
/// peak torque is commonly 1.5–2× its rated one, a torque sensor sees the impact torque on top,
/// and a published current constant may be off by 60 % before its gain is identified
/// (2 × 1.6 ≈ 3).
pub const JOINT_LIMIT_FACTOR: f64 = 3.0;

impl<T: Scalar, const N: usize> SampleLimits<T, N> {
    /// The default limits, with |q̇_i| and |τ_i| bounded by [`JOINT_LIMIT_FACTOR`] × the arm's
    /// velocity and effort limits (a URDF's `<limit velocity effort>`) where it gives them:
    /// a torque spike of 1e4 N·m on a UR5 shoulder rated 150 N·m is a fault, not a collision.
    /// A joint without a limit (`None`, or not finite and > 0) keeps the default.
    pub fn from_joint_limits(velocity: [Option<f64>; N], effort: [Option<f64>; N]) -> Self {
        let mut l = Self::default();
        for i in 0..N {
            for (limit, max) in [
                (velocity[i], &mut l.max_velocity[i]),
                (effort[i], &mut l.max_torque[i]),
            ] {
                if let Some(x) = limit.filter(|x| x.is_finite() && *x > 0.0) {
                    *max = T::of_f64(JOINT_LIMIT_FACTOR * x).min(*max);
                }
            }
        }
        l
    }

    /// Checks every limit is finite and > 0.
    ///
    /// # Errors
    /// [`ConfigError`] naming the limit.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("max_position", self.max_position)?;
        positive_vector("max_velocity", &self.max_velocity)?;
        positive_vector("max_torque", &self.max_torque)?;
        positive("max_position_step", self.max_position_step)?;
        self.stuck.validate()
    }

    /// The same limits with these stuck-channel limits.
    pub fn with_stuck(self, stuck: StuckLimits<N>) -> Self {
        Self { stuck, ..self }
    }

    /// The per-joint velocity and torque limits.
    pub fn joint_limits(&self) -> JointLimits<T, N> {
        JointLimits {
            max_velocity: self.max_velocity,
            max_torque: self.max_torque,
        }
    }

    /// The same limits with these per-joint velocity and torque limits.
    pub fn with_joint_limits(self, l: &JointLimits<T, N>) -> Self {
        Self {
            max_velocity: l.max_velocity,
            max_torque: l.max_torque,
            ..self
        }
    }

    /// The same limits raised, per joint, to at least [`JOINT_LIMIT_FACTOR`] × the peak |q̇|
    /// and |τ| an arm's collision-free logs showed: values an arm reached in ordinary motion
    /// are its own, whatever its description rates it at (the M0609's ROS 1 description gives
    /// every joint 30 N·m, and its shoulder carries 85 N·m in free motion: a collision on top
    /// was rejected as a fault, and missed). Never lowered. A non-finite peak leaves its joint.
    pub fn covering(self, velocity_peak: &SVector<T, N>, torque_peak: &SVector<T, N>) -> Self {
        let factor = T::of_f64(JOINT_LIMIT_FACTOR);
        let raise = |max: T, peak: T| {
            if peak.is_finite() && factor * peak > max {
                factor * peak
            } else {
                max
            }
        };
        Self {
            max_velocity: self.max_velocity.zip_map(velocity_peak, raise),
            max_torque: self.max_torque.zip_map(torque_peak, raise),
            ..self
        }
    }

    /// The first joint whose position moved from the last valid sample (`q0`, `qd0`, `elapsed`
    /// s before) by more than [`max_position_step`](Self::max_position_step) beyond what the
    /// velocities account for, if any.
    pub fn check_step(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        q0: &SVector<T, N>,
        qd0: &SVector<T, N>,
        elapsed: T,
    ) -> Option<SampleFault> {
        let half = elapsed * T::of_f64(0.5);
        for i in 0..N {
            let off = q[i] - q0[i] - half * (qd[i] + qd0[i]);
            if !(off.abs() <= self.max_position_step) {
                return Some(SampleFault {
                    signal: Signal::Position,
                    joint: i + 1,
                    value: q[i].as_f64(),
                    bridged: true,
                    reason: FaultReason::Step,
                });
            }
        }
        None
    }

    /// The first value of the sample outside the limits (NaN and ±inf included), if any.
    pub fn check(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau: &SVector<T, N>,
    ) -> Option<SampleFault> {
        let l = self;
        // Every value at once first (no early exit, so no branch per value; NaN fails `<=`),
        // then, for a bad sample only, which one.
        let mut ok = true;
        for i in 0..N {
            ok &= (q[i].abs() <= l.max_position)
                & (qd[i].abs() <= l.max_velocity[i])
                & (tau[i].abs() <= l.max_torque[i]);
        }
        if ok {
            return None;
        }
        let position = SVector::repeat(l.max_position);
        for (signal, v, max) in [
            (Signal::Position, q, &position),
            (Signal::Velocity, qd, &l.max_velocity),
            (Signal::Torque, tau, &l.max_torque),
        ] {
            for i in 0..N {
                if !v[i].is_finite() || v[i].abs() > max[i] {
                    return Some(SampleFault {
                        signal,
                        joint: i + 1,
                        value: v[i].as_f64(),
                        bridged: true,
                        reason: FaultReason::Limit,
                    });
                }
            }
        }
        None
    }
}
