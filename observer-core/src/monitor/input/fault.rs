//! What is said of an input sample that fails its checks: which input, why, and whether the
//! observers bridged it.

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

/// Why an input sample was rejected.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum FaultReason {
    /// NaN, ±inf, or beyond the [`SampleLimits`] of its signal.
    #[default]
    Limit,
    /// A position where the velocities say it cannot be
    /// ([`SampleLimits::max_position_step`]): an encoder glitch.
    Step,
    /// A value repeated bit for bit longer than its channel's [`StuckLimits`](super::StuckLimits).
    Stuck,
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
    /// stopped (too many faults in a row, or a stuck channel) and will restart at the next
    /// valid sample.
    pub bridged: bool,
    /// What was wrong with it.
    #[cfg_attr(feature = "serde", serde(default))]
    pub reason: FaultReason,
}

impl SampleFault {
    /// A finite torque reading beyond its limit: a channel at (or past) its rating, which an
    /// impact drives it to, rather than a value no sensor can give.
    pub fn is_saturation(&self) -> bool {
        self.signal == Signal::Torque && self.reason == FaultReason::Limit && self.value.is_finite()
    }
}
