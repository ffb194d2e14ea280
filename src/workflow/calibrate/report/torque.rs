//! The findings about the torque channel: its gain, sign and delay against the model's torque.

use std::fmt;

use serde::Serialize;

use super::lines;
use crate::workflow::Diagnosis;

/// What a fit with a payload on the last body finds, when the logs point to one.
#[derive(Clone, Debug, Serialize)]
pub struct SuspectedPayload {
    /// The payload's mass, kg, and its centre of mass in the last body's frame, m; `None`: the
    /// fit finds none (the URDF's masses are more likely off).
    pub found: Option<(f64, [f64; 3])>,
    /// The model's residual RMS before and after that fit, N·m.
    pub rms: (f64, f64),
}

/// The logged torque against the model's, before any correction.
#[derive(Clone, Debug, Serialize)]
pub struct TorqueChannel {
    /// Per joint, the logged torque's slope against the model's, and the correlation.
    pub slope: Vec<(f64, f64)>,
    /// Per joint, the slope beyond friction, and the partial correlation.
    pub gain: Vec<(f64, f64)>,
    /// The channel's delay after the state, s, where one shows.
    pub delay: Option<f64>,
    /// Its low-pass time constant, s, where one shows with the delay.
    pub lowpass: Option<f64>,
    /// The sentences of the gain and sign, joint by joint, each with its option.
    pub sentences: Vec<String>,
    /// The joints these logs cannot check, as a sentence.
    pub unchecked: Option<String>,
    /// The delay's sentence.
    pub delay_sentence: Option<String>,
    /// What a fit with a payload finds, where the logs point to one and no payload is
    /// identified.
    pub suspected_payload: Option<SuspectedPayload>,
    /// Whether the written detector applies the gains and signs this finds (the option
    /// `identify_torque_gain`).
    pub gain_applied: bool,
    /// Whether it applies the delay (`identify_torque_delay`).
    pub delay_applied: bool,
}

impl TorqueChannel {
    /// The diagnosis `d` as a finding.
    pub fn new(d: &Diagnosis<6>, gain_applied: bool, delay_applied: bool) -> Self {
        Self {
            slope: d.joints.iter().map(|j| (j.slope, j.correlation)).collect(),
            gain: d
                .gains
                .iter()
                .map(|g| (g.slope, g.partial_correlation))
                .collect(),
            delay: d.torque_delay(),
            lowpass: d.torque_lowpass(),
            sentences: d.torque_sentences(),
            unchecked: d.unchecked_sentence(),
            delay_sentence: d.delay_sentence(),
            suspected_payload: None,
            gain_applied,
            delay_applied,
        }
    }

    /// `None` when the channel follows the model; else whether all it found is applied.
    pub fn applied(&self) -> Option<bool> {
        let gains = !self.sentences.is_empty();
        let delay = self.delay.is_some();
        (gains || delay).then_some((!gains || self.gain_applied) && (!delay || self.delay_applied))
    }
}

impl fmt::Display for TorqueChannel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut out: Vec<String> = self.sentences.iter().map(|s| format!("  {s}")).collect();
        if let Some(p) = &self.suspected_payload {
            out.push(match p.found {
                Some((dm, c)) => format!(
                    "  a fit with a payload on body 6 finds {dm:.2} kg, centre of mass ({:.3}, {:.3}, {:.3}) m in its frame (model residual RMS {:.3} -> {:.3} N·m); calibrate --identify-payload uses it",
                    c[0], c[1], c[2], p.rms.0, p.rms.1
                ),
                None => "  a fit with a payload on body 6 finds none: the URDF's masses are more likely off".into(),
            });
        }
        if self.sentences.is_empty() && self.delay_sentence.is_none() {
            out.push(format!(
                "torque channel: {} torque follows the model's, without delay",
                if self.unchecked.is_some() {
                    "every checked joint's"
                } else {
                    "every joint's"
                }
            ));
        }
        out.extend(self.unchecked.iter().map(|s| format!("  {s}")));
        out.extend(self.delay_sentence.iter().map(|s| format!("  {s}")));
        lines(f, out)
    }
}

/// The logs realigned by the torque channel's delay (and the model's torque smoothed by its
/// low-pass) before the calibration.
#[derive(Clone, Debug, Serialize)]
pub struct RealignedByDelay {
    /// The delay, s.
    pub delay: f64,
    /// The low-pass time constant, s, if one was found.
    pub lowpass: Option<f64>,
}

impl fmt::Display for RealignedByDelay {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.lowpass {
            Some(t) => write!(
                f,
                "calibrating on the logs realigned by the torque delay of {:.0} ms, the model's torque smoothed by the sensor's low-pass of {:.0} ms",
                1e3 * self.delay,
                1e3 * t
            ),
            None => write!(
                f,
                "calibrating on the logs realigned by the torque delay of {:.0} ms",
                1e3 * self.delay
            ),
        }
    }
}

/// A joint whose identified torque gain is more than a tenth off 1, or its sign alone.
#[derive(Clone, Debug, Serialize)]
pub struct JointGain {
    /// 1-based.
    pub joint: usize,
    /// The gain written as `[input] torque_gain` (exactly −1: the sign alone).
    pub gain: f64,
}

impl JointGain {
    /// The joints of `gains` worth a sentence.
    pub fn notable(gains: &[f64]) -> Vec<Self> {
        gains
            .iter()
            .enumerate()
            .filter(|(_, g)| (**g + 1.0).abs() < 1e-9 || (**g - 1.0).abs() > 0.1)
            .map(|(j, g)| Self {
                joint: j + 1,
                gain: *g,
            })
            .collect()
    }
}

impl fmt::Display for JointGain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let g = self.gain;
        if (g + 1.0).abs() < 1e-9 {
            // Exactly −1 is the sign alone, from the friction (robots::identify::torque_gain).
            write!(
                f,
                "joint {}: the friction in the logged torque pushes with the motion, so its sign is flipped (written as input.torque_gain = -1); the model's torque on this joint is too small beside its friction to give its constant, which is kept",
                self.joint
            )
        } else {
            write!(
                f,
                "joint {}: the logged torque is {:.3} × the torque the model explains; its {} (written as input.torque_gain)",
                self.joint,
                1.0 / g,
                if g < 0.0 {
                    "sign is flipped"
                } else {
                    "constant is probably off"
                }
            )
        }
    }
}
