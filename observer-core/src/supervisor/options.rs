//! The supervisor's settings: thresholds, timings, isolation and the reaction.

use nalgebra::SVector;

use crate::scalar::Scalar;
use crate::thresholds::ThresholdEnvelope;
use crate::thresholds::{JointStateOptions, JointThresholds};
use crate::validate::{in_range, non_negative, ConfigError};

/// What the supervisor does about a collision.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum CollisionReaction {
    /// Stop the arm.
    #[default]
    Stop,
    /// Move the collided joint the way the external torque pushes it, i.e. away from the
    /// obstacle, opposite to the direction in which the arm struck it (paper Sect. 5.4).
    Retreat,
}

/// How the link is decided (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct IsolationOptions<T> {
    /// Longest isolation window after a collision's detection, s (0.03).
    pub window: T,
    /// A joint carries the event when its LPOB exceeded this multiple of N1 (1.0).
    pub margin: T,
    /// … and its peak is at least this fraction of the largest joint's peak (0.1 for a
    /// contact, whose LPOB follows the force) …
    pub relative: T,
    /// … (for a collision, 0.1: the same as the "≥ 10 % of the peak" by which a blind hit joint
    /// is excused; on the simulated suite 0.07 named more hit links, on the MuJoCo sessions it
    /// named a joint carrying 8 % of the peak) …
    pub collision_relative: T,
    /// … and at least this torque, N·m (1.0): below it a joint's share cannot be told from the
    /// model error at the accelerations of a hit.
    pub min_torque: T,
}

impl<T: Scalar> Default for IsolationOptions<T> {
    fn default() -> Self {
        Self {
            window: T::of_f64(0.03),
            margin: T::one(),
            relative: T::of_f64(0.1),
            collision_relative: T::of_f64(0.1),
            min_torque: T::one(),
        }
    }
}

/// Settings of a [`Supervisor`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SupervisorOptions<T: Scalar, const N: usize> {
    /// N1: LPOB thresholds per joint and joint state, N·m (the constant part A of the envelope).
    pub lpob_thresholds: JointThresholds<T, N>,
    /// How N1 grows with the arm's state (zero slopes by default: constant thresholds).
    #[cfg_attr(feature = "serde", serde(default))]
    pub lpob_envelope: ThresholdEnvelope<T, N>,
    /// N2: impact-band thresholds per joint and joint state, N·m.
    pub impact_thresholds: JointThresholds<T, N>,
    /// ρ: a collision needs impact band ≥ ρ·LPOB on the joint (0.25).
    pub impact_ratio: T,
    /// A contact episode detected less than this long before a collision is that collision's
    /// own rise (the LPOB crosses N1 a few ms before the impact band crosses N2): it becomes the
    /// collision episode instead of being closed, s (0.05).
    pub upgrade_window: T,
    /// An episode ends once every joint's LPOB has stayed below this fraction of N1 … (0.5)
    pub release_fraction: T,
    /// … for this long, s (0.1).
    pub release_time: T,
    /// A collision's onset ([`Episode::t_start`]) is the first sample of the run in which the
    /// impact band exceeded this fraction of N2 (0.5): the band of an impact rises within a few
    /// ms, so half its threshold dates the start without the noise floor's early crossings.
    pub onset_fraction: T,
    /// When a joint counts as resting (selects the thresholds).
    pub joint_states: JointStateOptions<T>,
    /// Detection is armed this long after the first sample (and after a restart), s (0.05).
    /// The steady-state start takes the first sample as the constant past, measurement noise
    /// included; that noise decays with the LPOB's 8 ms time constant, to 0.2 % in 0.05 s.
    pub warmup: T,
    /// How the link is decided.
    pub isolation: IsolationOptions<T>,
    /// A contact pauses the task once it has lasted this long, s (paper: 0.5).
    pub pause_after: T,
    /// A paused task resumes this long after the contact has gone, s (paper: 2).
    pub resume_after: T,
    /// Stop or retreat on a collision.
    pub reaction: CollisionReaction,
}

impl<T: Scalar, const N: usize> SupervisorOptions<T, N> {
    /// The defaults with the same N1 (LPOB) and N2 (impact band) in every joint state.
    pub fn new(lpob_thresholds: SVector<T, N>, impact_thresholds: SVector<T, N>) -> Self {
        Self::scheduled(
            JointThresholds::uniform(lpob_thresholds),
            JointThresholds::uniform(impact_thresholds),
        )
    }

    /// The defaults with state-scheduled thresholds.
    pub fn scheduled(lpob: JointThresholds<T, N>, impact: JointThresholds<T, N>) -> Self {
        Self {
            lpob_thresholds: lpob,
            lpob_envelope: ThresholdEnvelope::default(),
            impact_thresholds: impact,
            impact_ratio: T::of_f64(0.25),
            upgrade_window: T::of_f64(0.05),
            release_fraction: T::of_f64(0.5),
            release_time: T::of_f64(0.1),
            onset_fraction: T::of_f64(0.5),
            joint_states: JointStateOptions::default(),
            warmup: T::of_f64(0.05),
            isolation: IsolationOptions::default(),
            pause_after: T::of_f64(0.5),
            resume_after: T::of_f64(2.0),
            reaction: CollisionReaction::Stop,
        }
    }

    /// Checks every field: thresholds finite and > 0, timings finite and ≥ 0, fractions in
    /// their ranges.
    ///
    /// # Errors
    /// [`ConfigError`] naming the field and the value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.lpob_thresholds
            .validate("lpob_thresholds.rest", "lpob_thresholds.moving")?;
        self.lpob_envelope.validate()?;
        self.impact_thresholds
            .validate("impact_thresholds.rest", "impact_thresholds.moving")?;
        in_range(
            "impact_ratio",
            self.impact_ratio,
            0.0,
            10.0,
            "a ratio in [0, 10]",
        )?;
        in_range(
            "release_fraction",
            self.release_fraction,
            0.0,
            1.0,
            "a fraction in [0, 1]",
        )?;
        non_negative("release_time", self.release_time)?;
        in_range(
            "onset_fraction",
            self.onset_fraction,
            0.0,
            1.0,
            "a fraction in [0, 1]",
        )?;
        non_negative("upgrade_window", self.upgrade_window)?;
        self.joint_states.validate()?;
        non_negative("warmup", self.warmup)?;
        non_negative("isolation.window", self.isolation.window)?;
        in_range(
            "isolation.margin",
            self.isolation.margin,
            0.0,
            1e3,
            "a factor in [0, 1000]",
        )?;
        in_range(
            "isolation.relative",
            self.isolation.relative,
            0.0,
            1.0,
            "a fraction in [0, 1]",
        )?;
        in_range(
            "isolation.collision_relative",
            self.isolation.collision_relative,
            0.0,
            1.0,
            "a fraction in [0, 1]",
        )?;
        non_negative("isolation.min_torque", self.isolation.min_torque)?;
        non_negative("pause_after", self.pause_after)?;
        non_negative("resume_after", self.resume_after)
    }
}
