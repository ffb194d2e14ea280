//! Thresholds that know the arm's state (paper Eq. 32 with per-joint N_i, scheduled).
//!
//! A joint at standstill sticks: static friction holds it with any torque up to its breakaway
//! value, which no function F(q̇) can model, and when it breaks away (or stops) the friction
//! jumps between the static and the kinetic value within a few ms. The residual of a resting
//! joint, and of one that has just changed state, therefore carries up to the breakaway torque,
//! while a joint that has been moving for a while carries only the error of the friction model.
//! One threshold per joint would be set by the first and blind the second; so each joint has a
//! *rest* threshold, in force while |q̇_i| is below `standstill_speed` and for `transition_hold`
//! after the joint starts or stops, and a *moving* threshold otherwise.

use nalgebra::SVector;

use crate::elapsed::reached;
use crate::scalar::Scalar;
use crate::validate::{non_negative, positive, positive_vector, ConfigError};

/// A per-joint threshold for each joint state, N·m.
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
pub struct JointThresholds<T: Scalar, const N: usize> {
    /// In force while the joint rests or has just started or stopped.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub rest: SVector<T, N>,
    /// In force while the joint has been moving for longer than the transition hold.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_array::vector"))]
    pub moving: SVector<T, N>,
}

impl<T: Scalar, const N: usize> JointThresholds<T, N> {
    /// The same thresholds in every state.
    pub fn uniform(n: SVector<T, N>) -> Self {
        Self { rest: n, moving: n }
    }

    /// The thresholds in force for the given joint states.
    #[inline]
    pub fn select(&self, state: &JointStates<T, N>) -> SVector<T, N> {
        self.select_settled(&state.settled())
    }

    /// The thresholds in force where `moving[i]` says joint i has been moving for a while
    /// ([`JointStates::settled`]).
    #[inline]
    pub fn select_settled(&self, moving: &[bool; N]) -> SVector<T, N> {
        SVector::from_fn(|i, _| {
            if moving[i] {
                self.moving[i]
            } else {
                self.rest[i]
            }
        })
    }

    /// Checks every entry is finite and > 0; `rest` and `moving` name the two vectors in the
    /// error (`"lpob_thresholds.rest"`, …).
    ///
    /// # Errors
    /// [`ConfigError::Threshold`] naming the vector and the joint.
    pub fn validate(&self, rest: &'static str, moving: &'static str) -> Result<(), ConfigError> {
        positive_vector(rest, &self.rest)?;
        positive_vector(moving, &self.moving)
    }
}

/// When a joint counts as resting.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct JointStateOptions<T: Scalar> {
    /// A joint slower than this is at rest, rad/s.
    pub standstill_speed: T,
    /// How long after a joint starts or stops its rest thresholds stay in force, s.
    pub transition_hold: T,
}

impl<T: Scalar> Default for JointStateOptions<T> {
    /// 0.005 rad/s and 0.05 s. The speed is the friction compensation's sign scale ε (the
    /// program's `FRICTION_SIGN_SCALE`; 25× the velocity noise of an encoder-derived q̇): above
    /// it the compensation gives ≥ 76 % of F_c with the motion's sign, and a joint there slides
    /// with kinetic friction, which the moving threshold (fitted on the same rows) covers; below
    /// it the joint may stick. At 2ε (0.01 rad/s, the value before) a joint crawling at 6–9
    /// mrad/s through a whole move met its rest threshold, which covers static friction up to
    /// breakaway, and an impact on its link was named one link short. The hold is six LPOB time
    /// constants at 19.5 Hz, so a breakaway transient has decayed before the moving threshold
    /// applies.
    fn default() -> Self {
        Self {
            standstill_speed: T::of_f64(0.005),
            transition_hold: T::of_f64(0.05),
        }
    }
}

impl<T: Scalar> JointStateOptions<T> {
    /// Checks the speed is > 0 and the hold ≥ 0, both finite.
    ///
    /// # Errors
    /// [`ConfigError::OutOfRange`] naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("joint_states.standstill_speed", self.standstill_speed)?;
        non_negative("joint_states.transition_hold", self.transition_hold)
    }
}

/// Tracks, per joint, whether it moves and when it last started or stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointStates<T: Scalar, const N: usize> {
    options: JointStateOptions<T>,
    moving: [bool; N],
    changed_at: [Option<T>; N],
    now: T,
}

impl<T: Scalar, const N: usize> JointStates<T, N> {
    /// Every joint at rest, settled.
    pub fn new(options: JointStateOptions<T>) -> Self {
        Self {
            options,
            moving: [false; N],
            changed_at: [None; N],
            now: T::zero(),
        }
    }

    /// The sample at time `t` (s) with joint velocities `qd`. A non-finite velocity leaves the
    /// joint's state as it was.
    #[inline]
    pub fn step(&mut self, t: T, qd: &SVector<T, N>) {
        self.now = t;
        for i in 0..N {
            if !qd[i].is_finite() {
                continue;
            }
            let moving = qd[i].abs() >= self.options.standstill_speed;
            if moving != self.moving[i] {
                self.moving[i] = moving;
                self.changed_at[i] = Some(t);
            }
        }
    }

    /// Has joint `i` (0-based) been moving for longer than the transition hold?
    #[inline]
    pub fn settled_moving(&self, i: usize) -> bool {
        self.moving[i]
            && self.changed_at[i]
                .is_none_or(|c| reached(self.now - c, self.options.transition_hold))
    }

    /// [`settled_moving`](Self::settled_moving) of every joint.
    #[inline]
    pub fn settled(&self) -> [bool; N] {
        core::array::from_fn(|i| self.settled_moving(i))
    }

    /// Back to every joint at rest, settled.
    pub fn reset(&mut self) {
        *self = Self::new(self.options);
    }
}
