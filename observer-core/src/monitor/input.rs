//! What an input sample must satisfy before it reaches a filter, and what is said when it
//! does not.

use nalgebra::SVector;

use crate::scalar::Scalar;
use crate::validate::{positive, ConfigError};

/// Which input a fault was found in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Signal {
    /// Joint positions q.
    Position,
    /// Joint velocities q̇.
    Velocity,
    /// Motor torques τ (or currents).
    Torque,
}

/// A rejected input sample.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SampleFault {
    /// The input.
    pub signal: Signal,
    /// The joint, 1-based.
    pub joint: usize,
    /// The value (NaN, ±inf or out of range).
    pub value: f64,
    /// `true` if the last valid sample stood in for it; `false` once the observers were
    /// stopped (too many faults in a row) and will restart at the next valid sample.
    pub bridged: bool,
}

/// Plausibility limits of an input sample.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SampleLimits<T> {
    /// Largest credible |q_i|, rad (joints may turn several times: 100 by default).
    pub max_position: T,
    /// Largest credible |q̇_i|, rad/s (50 by default, above any industrial arm's joint speed).
    pub max_velocity: T,
    /// Largest credible |τ_i|, N·m (1e4 by default).
    pub max_torque: T,
    /// How many rejected samples in a row are bridged by holding the last valid one (5).
    pub max_bridged: u32,
    /// Largest credible |Δq_i − Δt·(q̇_i + q̇_i,prev)/2|, rad: how far a position may move from
    /// the last valid one beyond what the two velocities account for (trapezoid rule). An
    /// encoder glitch or a position spike inside `max_position` fails it; an impact does not
    /// (at 100 Hz a velocity change of 1 rad/s within one row leaves 5 mrad). 0.02 by default:
    /// a 0.02 rad glitch moves the UR5's gravity torque by ≈ 2 N·m for one sample, 0.2 N·m
    /// in the low-pass residual.
    pub max_position_step: T,
}

impl<T: Scalar> Default for SampleLimits<T> {
    fn default() -> Self {
        Self {
            max_position: T::of_f64(100.0),
            max_velocity: T::of_f64(50.0),
            max_torque: T::of_f64(1e4),
            max_bridged: 5,
            max_position_step: T::of_f64(0.02),
        }
    }
}

impl<T: Scalar> SampleLimits<T> {
    /// Checks every limit is finite and > 0.
    ///
    /// # Errors
    /// [`ConfigError`] naming the limit.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("max_position", self.max_position)?;
        positive("max_velocity", self.max_velocity)?;
        positive("max_torque", self.max_torque)?;
        positive("max_position_step", self.max_position_step)
    }

    /// The first joint whose position moved from the last valid sample (`q0`, `qd0`, `elapsed`
    /// s before) by more than [`max_position_step`](Self::max_position_step) beyond what the
    /// velocities account for, if any.
    pub fn check_step<const N: usize>(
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
                });
            }
        }
        None
    }

    /// The first value of the sample outside the limits (NaN and ±inf included), if any.
    pub fn check<const N: usize>(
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
                & (qd[i].abs() <= l.max_velocity)
                & (tau[i].abs() <= l.max_torque);
        }
        if ok {
            return None;
        }
        for (signal, v, max) in [
            (Signal::Position, q, l.max_position),
            (Signal::Velocity, qd, l.max_velocity),
            (Signal::Torque, tau, l.max_torque),
        ] {
            for i in 0..N {
                if !v[i].is_finite() || v[i].abs() > max {
                    return Some(SampleFault {
                        signal,
                        joint: i + 1,
                        value: v[i].as_f64(),
                        bridged: true,
                    });
                }
            }
        }
        None
    }
}
