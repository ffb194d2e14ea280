//! The physical range of each setting on the arm it runs on (issue 37, finding 2): a finite
//! value can still be absurd. A threshold above what the joint can exert detects nothing, a
//! friction sign scale of 1e300 rad/s or a viscous coefficient of 1e12 turns the whole log into
//! an event, and a payload of 1e6 kg moves every gravity torque past the rating. Each is one
//! line naming the file, the key, the value and the range.
//!
//! The arm's rated torque per joint is the monitor's torque limit over
//! [`JOINT_LIMIT_FACTOR`]: the description's effort limit, or what the calibration logs
//! reached where they went beyond it, or 1e4 / 3 N·m where the arm gives none.

use std::path::Path;

use nalgebra::SVector;
use observer_core::validate::Shown;
use observer_core::{ObserverDynamics, JOINT_LIMIT_FACTOR};
use robots::ChainDynamics;

use super::{Detector, DetectorError};
use crate::settings::BuiltinArm;

/// The broadest friction sign scale ε accepted, rad/s: friction turns from one direction to
/// the other within a few mrad/s to a few hundredths of a rad/s on every drive; at 1 rad/s it
/// would never reach its Coulomb level in ordinary motion.
pub const MAX_SIGN_SCALE: f64 = 1.0;

/// A payload may weigh at most this many times the arm's rated payload (or the arm's own mass
/// where no rating is known).
pub const PAYLOAD_FACTOR: f64 = 3.0;

/// Poses the rest torque's spread is checked at: every joint at each of these angles in turn,
/// rad.
const SPREAD_POSES: [f64; 5] = [-3.0, -1.5, 0.0, 1.5, 3.0];

/// Where a checked value came from: a key of the file, or the flag that replaced it.
pub(super) struct Sources<'a> {
    /// The settings file.
    pub file: &'a Path,
    /// The arm the file names as built in, if it is one.
    pub builtin: Option<BuiltinArm>,
    /// `--lpob-threshold` replaced the file's N1.
    pub lpob_flag: bool,
    /// `--impact-threshold` replaced the file's N2.
    pub impact_flag: bool,
    /// `--payload` replaced the file's payload.
    pub payload_flag: bool,
    /// The file's `[limits]` set the torque limits (so the rating is theirs over 3).
    pub file_limits: bool,
}

impl Detector {
    /// The joints' rated torques, N·m.
    pub fn rated_torque(&self) -> SVector<f64, 6> {
        self.limits.max_torque / JOINT_LIMIT_FACTOR
    }

    /// Checks every setting against its physical range on this arm.
    ///
    /// # Errors
    /// [`DetectorError::Implausible`] for the first value out of range.
    pub(super) fn check_plausible(
        &self,
        src: &Sources<'_>,
        payload: Option<f64>,
    ) -> Result<(), DetectorError> {
        let out = |key: String, value: f64, expected: String| DetectorError::Implausible {
            file: src.file.into(),
            key,
            value,
            expected,
        };
        let rated = self.rated_torque();
        let rating = |i: usize| {
            if src.file_limits {
                format!(
                    "joint {}'s rated torque, {} N·m ([limits] max_torque[{}] = {} over {JOINT_LIMIT_FACTOR})",
                    i + 1,
                    Shown(rated[i]),
                    i + 1,
                    Shown(self.limits.max_torque[i])
                )
            } else {
                format!("joint {}'s rated torque, {} N·m", i + 1, Shown(rated[i]))
            }
        };
        let s = &self.supervisor;
        for (base, flag, t) in [
            (
                "supervisor.lpob_thresholds",
                src.lpob_flag.then_some("--lpob-threshold"),
                &s.lpob_thresholds,
            ),
            (
                "supervisor.impact_thresholds",
                src.impact_flag.then_some("--impact-threshold"),
                &s.impact_thresholds,
            ),
        ] {
            for (state, v) in [("rest", &t.rest), ("moving", &t.moving)] {
                for i in 0..6 {
                    if !(v[i] < rated[i]) {
                        let key =
                            flag.map_or_else(|| format!("{base}.{state}[{}]", i + 1), String::from);
                        return Err(out(
                            key,
                            v[i],
                            format!(
                                "below {} (a threshold there detects nothing the joint can exert)",
                                rating(i)
                            ),
                        ));
                    }
                }
            }
        }
        let f = &self.friction;
        for i in 0..6 {
            if !(f.epsilon[i] < MAX_SIGN_SCALE) {
                return Err(out(
                    format!("friction.epsilon[{}]", i + 1),
                    f.epsilon[i],
                    format!("a sign scale below {MAX_SIGN_SCALE} rad/s"),
                ));
            }
            let j = &f.joints[i];
            for (name, v) in [
                ("coulomb", j.coulomb),
                ("stribeck", j.stribeck),
                ("offset", j.offset.abs()),
                ("viscous", j.viscous),
            ] {
                if !(v <= rated[i]) {
                    return Err(out(
                        format!("friction.joints[{}].{name}", i + 1),
                        v,
                        format!(
                            "at most {}{}",
                            rating(i),
                            if name == "viscous" { " per rad/s" } else { "" },
                        ),
                    ));
                }
            }
        }
        if let Some(m) = payload {
            let (limit, what) = match src.builtin {
                Some(b) => (
                    PAYLOAD_FACTOR * b.rated_payload(),
                    format!("{PAYLOAD_FACTOR} × the {}'s rated payload", b.name()),
                ),
                None => (
                    PAYLOAD_FACTOR * self.model.joints.iter().map(|j| j.mass).sum::<f64>(),
                    format!("{PAYLOAD_FACTOR} × the arm's own mass"),
                ),
            };
            if !(m <= limit) {
                let key = if src.payload_flag {
                    "--payload"
                } else {
                    "payload.mass"
                };
                return Err(out(
                    key.into(),
                    m,
                    format!("at most {what}, {} kg", Shown(limit)),
                ));
            }
        }
        if let Some(spread) = self.spread {
            let mut d = ChainDynamics::new(self.model).with_rest_spread(spread);
            for j in 0..6 {
                for a in SPREAD_POSES {
                    let mut q = SVector::<f64, 6>::zeros();
                    q[j] = a;
                    let sigma = d.rest_torque_spread(&q);
                    if let Some(i) = (0..6).find(|&i| !(sigma[i] <= rated[i])) {
                        return Err(out(
                            "model_spread".into(),
                            sigma[i],
                            format!(
                                "a spread of the rest torque below {} at every pose (this is its standard deviation at q{} = {a} rad)",
                                rating(i),
                                j + 1
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}
