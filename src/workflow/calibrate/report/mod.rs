//! What a calibration found, as typed findings in the order they were found: each carries its
//! numbers and whether the written detector applies it, and its `Display` is the sentence the
//! command prints. Front ends present them; the library prints nothing.

mod logs;
mod model;
mod thresholds;
mod torque;

use std::fmt;

use serde::Serialize;

pub use logs::{
    CalibratedOn, CentreOfMass, LabelledPushes, LogRead, LogsRead, StuckChannels, UnlabelledForce,
};
pub use model::{
    Armature, BodyExcitation, Excitation, FrictionIdentified, ModelCorrection, Payload,
    RestTorqueSpread, Ripple, StribeckExcess,
};
pub use thresholds::{Detectable, Envelope, ResidualBudget, StartupCorrection, Thresholds};
pub use torque::{JointGain, RealignedByDelay, SuspectedPayload, TorqueChannel};

use crate::workflow::LimitFindings;
use crate::workflow::RaisedLimit;

/// The report of one calibration.
#[derive(Clone, Debug, Default, Serialize)]
pub struct CalibrationReport {
    /// What was found, in order.
    pub findings: Vec<Finding>,
}

impl CalibrationReport {
    /// The findings of one kind ([`Finding::kind`]).
    pub fn of_kind<'a>(&'a self, kind: &'a str) -> impl Iterator<Item = &'a Finding> + 'a {
        self.findings.iter().filter(move |f| f.kind() == kind)
    }
}

impl fmt::Display for CalibrationReport {
    /// Every finding's sentences, one line each.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for finding in &self.findings {
            writeln!(f, "{finding}")?;
        }
        Ok(())
    }
}

/// One thing a calibration found.
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Finding {
    /// The logs read, and what the reader repaired in each.
    Logs(LogsRead),
    /// A centre of mass its link cannot carry, moved to the link's midpoint.
    CentreOfMass(CentreOfMass),
    /// The arm's rated limits against what the logs show it doing.
    Limits(LimitFindings),
    /// The torque channel against the model: gains, signs, a delay.
    TorqueChannel(TorqueChannel),
    /// The logs realigned by the torque channel's delay before the calibration.
    RealignedByDelay(RealignedByDelay),
    /// A force where none is labelled, excluded from the fits and the thresholds.
    UnlabelledForce(UnlabelledForce),
    /// The labelled pushes, each above the collision-free noise.
    LabelledPushes(LabelledPushes),
    /// A limit the torques corrected by the identified gain go beyond.
    LimitWithGain(RaisedLimit),
    /// What the calibration ran on.
    CalibratedOn(CalibratedOn),
    /// The model correction's effect on the residual.
    ModelCorrection(ModelCorrection),
    /// The payload found on the last body (`identify_payload`).
    Payload(Payload),
    /// The rotor inertia per joint (`identify_armature`).
    Armature(Armature),
    /// The drives' torque ripple (`ripple_gear_ratio`).
    Ripple(Ripple),
    /// A joint's identified torque gain or sign (`identify_torque_gain`).
    TorqueGain(JointGain),
    /// The friction identified from the collision-free motion.
    Friction(FrictionIdentified),
    /// The thresholds per joint.
    Thresholds(Thresholds),
    /// What the collision-free residual is made of.
    ResidualBudget(ResidualBudget),
    /// How well the logs determine each body's inertial parameters.
    Excitation(Excitation),
    /// The model's torque at rest, uncertain where the logs did not go.
    RestTorqueSpread(RestTorqueSpread),
    /// The start-of-motion correction (Eq. 34).
    Startup(StartupCorrection),
    /// The smallest torque and force the detector sees.
    Detectable(Detectable),
    /// The stuck-channel limits.
    StuckChannels(StuckChannels),
}

impl Finding {
    /// Its kind, as the JSON and Python name it (`torque_gain`, `thresholds`, …).
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Logs(_) => "logs",
            Self::CentreOfMass(_) => "centre_of_mass",
            Self::Limits(_) => "limits",
            Self::TorqueChannel(_) => "torque_channel",
            Self::RealignedByDelay(_) => "realigned_by_delay",
            Self::UnlabelledForce(_) => "unlabelled_force",
            Self::LabelledPushes(_) => "labelled_pushes",
            Self::LimitWithGain(_) => "limit_with_gain",
            Self::CalibratedOn(_) => "calibrated_on",
            Self::ModelCorrection(_) => "model_correction",
            Self::Payload(_) => "payload",
            Self::Armature(_) => "armature",
            Self::Ripple(_) => "ripple",
            Self::TorqueGain(_) => "torque_gain",
            Self::Friction(_) => "friction",
            Self::Thresholds(_) => "thresholds",
            Self::ResidualBudget(_) => "residual_budget",
            Self::Excitation(_) => "excitation",
            Self::RestTorqueSpread(_) => "rest_torque_spread",
            Self::Startup(_) => "startup",
            Self::Detectable(_) => "detectable",
            Self::StuckChannels(_) => "stuck_channels",
        }
    }

    /// Whether the written detector applies it: `Some(true)` applied, `Some(false)` found but
    /// not applied (the sentence says which option applies it), `None` a measurement.
    pub fn applied(&self) -> Option<bool> {
        match self {
            Self::CentreOfMass(_)
            | Self::Limits(_)
            | Self::RealignedByDelay(_)
            | Self::UnlabelledForce(_)
            | Self::LimitWithGain(_)
            | Self::ModelCorrection(_)
            | Self::Armature(_)
            | Self::Ripple(_)
            | Self::TorqueGain(_)
            | Self::Friction(_)
            | Self::Thresholds(_)
            | Self::Startup(_)
            | Self::StuckChannels(_) => Some(true),
            Self::Payload(p) => Some(p.mass.is_some()),
            Self::TorqueChannel(t) => t.applied(),
            Self::RestTorqueSpread(s) => Some(s.sigmas > 0.0),
            Self::Logs(_)
            | Self::LabelledPushes(_)
            | Self::CalibratedOn(_)
            | Self::ResidualBudget(_)
            | Self::Excitation(_)
            | Self::Detectable(_) => None,
        }
    }
}

impl fmt::Display for Finding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Logs(x) => x.fmt(f),
            Self::CentreOfMass(x) => x.fmt(f),
            Self::Limits(x) => lines(f, x.sentences().iter().map(|s| format!("  {s}"))),
            Self::TorqueChannel(x) => x.fmt(f),
            Self::RealignedByDelay(x) => x.fmt(f),
            Self::UnlabelledForce(x) => x.fmt(f),
            Self::LabelledPushes(x) => x.fmt(f),
            Self::LimitWithGain(x) => {
                write!(f, "  with the identified torque gain, {}", x.sentence())
            }
            Self::CalibratedOn(x) => x.fmt(f),
            Self::ModelCorrection(x) => x.fmt(f),
            Self::Payload(x) => x.fmt(f),
            Self::Armature(x) => x.fmt(f),
            Self::Ripple(x) => x.fmt(f),
            Self::TorqueGain(x) => x.fmt(f),
            Self::Friction(x) => x.fmt(f),
            Self::Thresholds(x) => x.fmt(f),
            Self::ResidualBudget(x) => x.fmt(f),
            Self::Excitation(x) => x.fmt(f),
            Self::RestTorqueSpread(x) => x.fmt(f),
            Self::Startup(x) => x.fmt(f),
            Self::Detectable(x) => x.fmt(f),
            Self::StuckChannels(x) => x.fmt(f),
        }
    }
}

/// Writes `lines`, one a line (no newline after the last).
pub(crate) fn lines(
    f: &mut fmt::Formatter<'_>,
    lines: impl IntoIterator<Item = String>,
) -> fmt::Result {
    for (i, l) in lines.into_iter().enumerate() {
        if i > 0 {
            f.write_str("\n")?;
        }
        f.write_str(&l)?;
    }
    Ok(())
}

/// A table row: the name, then each joint's value in 8 columns.
pub(crate) fn row(name: &str, v: &[f64]) -> String {
    let cells: Vec<String> = v.iter().map(|x| format!("{x:8.3}")).collect();
    format!("  {name:<22}{}", cells.join(""))
}

/// A table's header: the name, then the joints' (or bodies') numbers.
pub(crate) fn header(name: &str, n: usize) -> String {
    format!(
        "  {:<22}{}",
        name,
        (1..=n).map(|j| format!("{j:>8}")).collect::<String>()
    )
}
