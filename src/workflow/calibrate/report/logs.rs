//! The findings about the logs themselves: what was read and repaired, the labels, the forces
//! nobody labelled, the channels' stuck-value limits.

use std::fmt;

use serde::Serialize;

use super::lines;
use crate::log::Repairs;
use crate::workflow::{PUSH_EVIDENCE, PUSH_GUARD_S};

/// One log read.
#[derive(Clone, Debug, Serialize)]
pub struct LogRead {
    /// Its path.
    pub path: String,
    /// Its samples.
    pub samples: usize,
    /// What the reader repaired in it.
    pub repairs: Repairs,
}

/// The logs read.
#[derive(Clone, Debug, Serialize)]
pub struct LogsRead {
    /// Samples per second.
    pub rate: f64,
    /// Each log, in the order given.
    pub logs: Vec<LogRead>,
}

impl fmt::Display for LogsRead {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "logs ({} samples per second):", self.rate.round())?;
        for l in &self.logs {
            write!(f, "\n  {}: {} samples, {}", l.path, l.samples, l.repairs)?;
        }
        Ok(())
    }
}

/// A body whose centre of mass the URDF puts off its link: the correction starts it at the
/// link's midpoint.
#[derive(Clone, Debug, Serialize)]
pub struct CentreOfMass {
    /// The body, 1-based.
    pub body: usize,
    /// Whether it is the last body (its link is its joint's frame origin).
    pub last: bool,
    /// Its distance from the link, m.
    pub distance: f64,
    /// The most expected, m.
    pub limit: f64,
    /// Where the correction starts it, m in its frame.
    pub midpoint: [f64; 3],
}

impl fmt::Display for CentreOfMass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let link = if self.last {
            format!("the origin of joint {}'s frame", self.body)
        } else {
            format!(
                "the segment from joint {} to joint {}",
                self.body,
                self.body + 1
            )
        };
        let m = self.midpoint;
        write!(
            f,
            "  body {}: the URDF puts its centre of mass {:.3} m from its link ({link}; at most {:.3} m expected): its inertial origin is probably not in the link's frame; the model correction starts it at the link's midpoint ({:.3}, {:.3}, {:.3}) m",
            self.body, self.distance, self.limit, m[0], m[1], m[2]
        )
    }
}

/// A force where none was labelled: excluded from the fits and the thresholds.
#[derive(Clone, Debug, Serialize)]
pub struct UnlabelledForce {
    /// The log.
    pub log: String,
    /// Its start and end, s.
    pub t_start: f64,
    /// Its end, s.
    pub t_end: f64,
    /// The joint where it is strongest, 1-based.
    pub joint: usize,
    /// Its peak there, N·m.
    pub peak: f64,
    /// The level the log's free motion stays within there, N·m.
    pub level: f64,
}

impl fmt::Display for UnlabelledForce {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: a force from {:.3} s to {:.3} s where none is labelled (joint {}: {:.2} N·m, the log's free motion stays within {:.2} N·m there): excluded from the fits and the thresholds; label it if it was a push",
            self.log, self.t_start, self.t_end, self.joint, self.peak, self.level
        )
    }
}

/// The labelled pushes and the weakest of them.
#[derive(Clone, Debug, Serialize)]
pub struct LabelledPushes {
    /// How many.
    pub count: usize,
    /// The weakest's largest LPOB ÷ the collision-free peak (above [`PUSH_EVIDENCE`]).
    pub weakest: f64,
    /// Its joint, 1-based.
    pub joint: usize,
}

impl fmt::Display for LabelledPushes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        debug_assert!(self.weakest > PUSH_EVIDENCE);
        write!(
            f,
            "labelled pushes: {}, each above the collision-free noise (the weakest at {:.1} × its peak, joint {})",
            self.count, self.weakest, self.joint
        )
    }
}

/// What the calibration ran on.
#[derive(Clone, Debug, Serialize)]
pub struct CalibratedOn {
    /// Collision-free logs.
    pub free: usize,
    /// Logs with labelled pushes.
    pub push: usize,
}

impl fmt::Display for CalibratedOn {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "calibrated on {} logs ({} collision-free, {} with pushes; samples within {PUSH_GUARD_S} s after a push ignored)",
            self.free + self.push,
            self.free,
            self.push
        )
    }
}

/// The stuck-channel limits: a value repeated bit for bit more often in a row is a fault.
#[derive(Clone, Debug, Serialize)]
pub struct StuckChannels {
    /// Per joint, for q (`u32::MAX`: never).
    pub position: Vec<u32>,
    /// For q̇.
    pub velocity: Vec<u32>,
    /// For τ.
    pub torque: Vec<u32>,
}

impl fmt::Display for StuckChannels {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let list = |v: &[u32]| {
            v.iter()
                .map(|n| {
                    if *n == u32::MAX {
                        "-".to_string()
                    } else {
                        n.to_string()
                    }
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        lines(
            f,
            [format!(
                "stuck channels: a value repeated bit for bit more often in a row than q [{}], q̇ [{}], τ [{}] is a stuck channel (2 × the longest run in these logs + 2)",
                list(&self.position),
                list(&self.velocity),
                list(&self.torque)
            )],
        )
    }
}
