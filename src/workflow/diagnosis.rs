//! What is wrong with a set of calibration logs, before any detection runs: how each joint's
//! logged torque relates to the model's (slope, sign, correlation, delay), said in plain
//! sentences with the number, for `tauwatch check` and `calibrate`.

use observer_core::{JointStateOptions, ObserverOptions};
use robots::identify::sensor_response::{SensorFit, SensorResponse};
use robots::identify::torque_fit::{JointTorqueFit, TorqueFit};
use robots::identify::torque_gain::{GainFit, JointGain};

use super::calibration::each_free_moving;
use super::{CalibrationSetup, WorkflowError};
use crate::log::{Label, Sample};
use filters::paper::ObserverError;

/// Longest torque delay looked for, s.
pub const MAX_TORQUE_DELAY: f64 = 0.2;

/// Longest torque-sensor time constant looked for, s (the reallike sensors: 10–30 ms).
pub const MAX_TORQUE_LOWPASS: f64 = 0.05;

/// A delay is reported when, lined up by it, the model leaves less than this share of the
/// torque it left unexplained. Measured: 0.76 for the reallike `sensor_delay` session (61 ms
/// late), 0.83 and 0.92 for unmodelled friction that only looks like a lag (the friction
/// session at 100 Hz, `heavy_friction_100hz`), 0.67 for a pure 50 ms delay, ≈ 1 for logs on
/// time. Friction and a lag trade against each other in the fit, so the margin is small.
pub const DELAY_EVIDENCE: f64 = 0.8;

/// A correlation above this says the logged torque follows the model's.
const FOLLOWS: f64 = 0.8;

/// Below this plain correlation (and without a fit beyond friction) a joint's torque says
/// nothing of its constant: too little of it is the model's.
const TOO_LITTLE: f64 = 0.5;

/// The diagnosis of one set of logs.
#[derive(Clone, Debug)]
pub struct Diagnosis<const N: usize> {
    /// Per joint, the logged torque against the model's.
    pub joints: [JointTorqueFit; N],
    /// Per joint, the logged torque against the model's and the joint's friction together:
    /// the gain beyond friction, and the sign the friction shows.
    pub gains: [JointGain; N],
    /// The channel's delay (s) and how much of the unexplained torque it leaves (ratio).
    pub common_delay: Option<(f64, f64)>,
    /// The channel's pure delay and low-pass, fitted together where a delay shows.
    pub sensor: Option<SensorResponse>,
}

impl<const N: usize> Diagnosis<N> {
    /// The delay of the torque channel after the state, s, when it explains the torque
    /// clearly better than no delay: what is left unexplained falls below [`DELAY_EVIDENCE`].
    pub fn torque_delay(&self) -> Option<f64> {
        let lag = self
            .common_delay
            .filter(|(d, ratio)| *d > 0.0 && *ratio < DELAY_EVIDENCE)
            .map(|(d, _)| d)?;
        Some(self.sensor.map_or(lag, |s| s.delay))
    }

    /// The torque channel's low-pass time constant, s, where a delay shows and the fit of
    /// both finds one.
    pub fn torque_lowpass(&self) -> Option<f64> {
        self.torque_delay()?;
        self.sensor.map(|s| s.time_constant).filter(|t| *t > 0.0)
    }

    /// One plain sentence per problem found, with its number.
    pub fn sentences(&self) -> Vec<String> {
        let mut out = self.torque_sentences();
        out.extend(self.delay_sentence());
        out
    }

    /// The sentences of the torque channel's gain and sign, joint by joint.
    pub fn torque_sentences(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (i, j) in self.joints.iter().enumerate() {
            let n = i + 1;
            if !j.slope.is_finite() || j.rows == 0 {
                out.push(format!(
                    "joint {n}: never moved long enough in the collision-free samples to be checked"
                ));
                continue;
            }
            // Beyond friction first: on a joint of large friction the plain correlation says
            // nothing, and the friction's own sign still shows a flipped channel.
            let g = &self.gains[i];
            if g.slope_identified() && g.slope < 0.0 {
                out.push(format!(
                    "joint {n}: beyond its friction, the torque follows {:.2} × the model's (partial correlation {:.2}); its sign is flipped{} (calibrate --identify-torque-gain)",
                    g.slope,
                    g.partial_correlation,
                    if (g.slope + 1.0).abs() > 0.15 { " and its constant is off" } else { "" }
                ));
                continue;
            }
            if g.slope_identified() && (g.slope - 1.0).abs() > 0.15 {
                out.push(format!(
                    "joint {n}: beyond its friction, the torque follows {:.2} × the model's (partial correlation {:.2}); its constant, or the model's inertia seen by this joint, is off (calibrate --identify-torque-gain, unless a payload explains it)",
                    g.slope, g.partial_correlation
                ));
                continue;
            }
            if !g.slope_identified() && g.friction_says_flipped() {
                out.push(format!(
                    "joint {n}: the friction in its torque pushes with the motion (Coulomb {:.2} N·m, viscous {:.2} N·m·s/rad as logged, {:.0} and {:.0} standard deviations), so its sign is flipped; beside the friction the model's torque explains too little of it (partial correlation {:.2}) to give its constant (calibrate --identify-torque-gain)",
                    g.friction[0], g.friction[1], g.friction_evidence[0], g.friction_evidence[1], g.partial_correlation
                ));
                continue;
            }
            if g.slope_identified() || j.correlation.abs() < TOO_LITTLE {
                continue; // right beyond friction, or too little torque to say anything
            }
            if j.slope < 0.0 {
                out.push(format!(
                    "joint {n}: the torque follows {:.2} × the model's (correlation {:.2}); its sign or constant is probably wrong",
                    j.slope, j.correlation
                ));
            } else if (j.slope - 1.0).abs() > 0.15 && j.correlation.abs() >= FOLLOWS {
                out.push(format!(
                    "joint {n}: the torque follows {:.2} × the model's (correlation {:.2}); its constant, or the model's inertia seen by this joint, is off",
                    j.slope, j.correlation
                ));
            }
        }
        let heavy = self.heavy_joints();
        if heavy.len() >= 2 {
            let slopes: Vec<String> = heavy
                .iter()
                .map(|&i| format!("joint {} {:.2}", i + 1, self.joints[i].slope))
                .collect();
            out.push(format!(
                "joints {} all carry more torque than the model ({}): an unmodelled payload or masses heavier than the URDF's is more likely than wrong constants (calibrate --identify-payload)",
                heavy.iter().map(|i| (i + 1).to_string()).collect::<Vec<_>>().join(", "),
                slopes.join(", ")
            ));
        }
        out
    }

    /// The joints whose torque constant these logs cannot check: moved, but neither the
    /// model's torque beyond friction (partial correlation below the identification's) nor
    /// the plain correlation (< 0.5, `TOO_LITTLE`) ties the logged torque to the model's, and the friction
    /// shows no flipped sign. A constant off there goes unseen until it shows as external
    /// torque in proportion to the joint's own torque (the controller's reaction to an impact
    /// above all). With each joint, its partial correlation.
    pub fn unchecked_joints(&self) -> Vec<(usize, f64)> {
        self.joints
            .iter()
            .zip(self.gains.iter())
            .enumerate()
            .filter(|(_, (j, g))| {
                j.slope.is_finite()
                    && j.rows > 0
                    && !g.slope_identified()
                    && !g.friction_says_flipped()
                    && j.correlation.abs() < TOO_LITTLE
            })
            .map(|(i, (_, g))| (i, g.partial_correlation))
            .collect()
    }

    /// The sentence naming the joints whose constant these logs cannot check, if any.
    pub fn unchecked_sentence(&self) -> Option<String> {
        let joints = self.unchecked_joints();
        if joints.is_empty() {
            return None;
        }
        let list: Vec<String> = joints
            .iter()
            .map(|(i, p)| format!("joint {} (partial correlation {:.2})", i + 1, p))
            .collect();
        Some(format!(
            "not checked: {}: beside friction the model's torque explains too little of the logged torque to check the joint's current constant or torque gain; an error there goes unseen until it shows as external torque in proportion to the joint's torque (motions that move these joints against gravity or accelerate them harder would check it)",
            list.join(", ")
        ))
    }

    /// The proximal joints (of the first three) whose torque follows more than 1.15 × the
    /// model's: when two or more do, all the same way, a load the model lacks (a tool, a
    /// payload) is more likely than several wrong constants.
    fn heavy_joints(&self) -> Vec<usize> {
        (0..N.min(3))
            .filter(|&i| {
                let j = &self.joints[i];
                j.slope > 1.15 && j.correlation >= FOLLOWS
            })
            .collect()
    }

    /// Do the logs point to an unmodelled payload (see [`Self::torque_sentences`])?
    pub fn payload_suspected(&self) -> bool {
        self.heavy_joints().len() >= 2
    }

    /// The sentence of the torque channel's delay, if it has one.
    pub fn delay_sentence(&self) -> Option<String> {
        let (Some(d), Some((_, ratio))) = (self.torque_delay(), self.common_delay) else {
            return None;
        };
        let ratio = self.sensor.map_or(ratio, |s| s.ratio);
        Some(match self.torque_lowpass() {
            Some(t) => format!(
                "the torque lags the state by {:.0} ms and is smoothed by a low-pass of {:.0} ms: lined up and smoothed alike, the model leaves {:.0} % of the torque it left unexplained; set [input] torque_delay = {d:.3} and torque_lowpass = {t:.3} (calibrate --identify-torque-delay)",
                1e3 * d,
                1e3 * t,
                100.0 * ratio
            ),
            None => format!(
                "the torque lags the state by {:.0} ms: lined up, the model leaves {:.0} % of the torque it left unexplained; set [input] torque_delay = {d:.3} (calibrate --identify-torque-delay)",
                1e3 * d,
                100.0 * ratio
            ),
        })
    }
}

/// Replays the logs through the setup's observers and fits each joint's logged torque
/// against the model's over the collision-free samples of moving joints.
///
/// # Errors
/// [`WorkflowError::Observer`] for an invalid period.
pub fn diagnose<const N: usize>(
    setup: &CalibrationSetup<N>,
    logs: &[(&[Sample<N>], &[Label])],
    states: JointStateOptions<f64>,
) -> Result<Diagnosis<N>, WorkflowError> {
    let dt = setup.dt;
    let lp = filters::LowPass1::from_cutoff_hz(filters::paper::LPOB_CUTOFF_HZ, dt)
        .map_err(ObserverError::from)?;
    let method = ObserverOptions::<f64, N>::new(dt).discretization;
    let mut fit =
        TorqueFit::<_, 1, N>::new(lp, dt, method, MAX_TORQUE_DELAY).map_err(ObserverError::from)?;
    let mut gain = GainFit::<_, 1, N>::new(lp, dt, method, setup.friction.epsilon)
        .map_err(ObserverError::from)?;
    for (log, labels) in logs {
        each_free_moving(
            setup,
            log,
            labels,
            states,
            |s, lpob, rows, segment_start| {
                if let Some(start) = segment_start {
                    fit.restart(start);
                    gain.restart(start);
                }
                let t = fit.add(&s.tau, lpob, rows);
                gain.add(&(lpob + t), &t, &s.qd, rows);
            },
        )?;
    }
    let joints = fit.finish();
    let gains = gain.finish();
    let common_delay = fit.common_delay(FOLLOWS);
    // Where a lag shows, its pure delay and low-pass together (a second replay: only a late
    // channel pays for it).
    let sensor = match common_delay {
        Some((lag, ratio)) if lag > 0.0 && ratio < DELAY_EVIDENCE => {
            let follow: Vec<usize> = (0..N)
                .filter(|&j| joints[j].correlation.abs() >= FOLLOWS && joints[j].unexplained > 0.0)
                .collect();
            let mut again =
                TorqueFit::<_, 1, N>::new(lp, dt, method, 0.0).map_err(ObserverError::from)?;
            let mut sensor = SensorFit::<N>::new();
            for (log, labels) in logs {
                each_free_moving(
                    setup,
                    log,
                    labels,
                    states,
                    |s, lpob, rows, segment_start| {
                        if let Some(start) = segment_start {
                            again.restart(start);
                            sensor.start_log();
                        }
                        let t = again.add(&s.tau, lpob, rows);
                        sensor.add(&(lpob + t), &t, rows);
                    },
                )?;
            }
            sensor.fit(dt, &follow, lag, MAX_TORQUE_DELAY, MAX_TORQUE_LOWPASS)
        }
        _ => None,
    };
    Ok(Diagnosis {
        joints,
        gains,
        common_delay,
        sensor,
    })
}
