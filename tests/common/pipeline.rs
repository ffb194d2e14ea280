//! The user's workflow on one session folder, as the README describes it: identify friction
//! from the sweeps (if any), calibrate on `calib_free` and the labeled `calib_push`, replay the
//! test logs, score them against their truth. Only the calibration logs and labels feed the
//! settings; the test logs are only replayed.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use observer_core::{Calibration, CalibrationOptions, Episode};
use robots::model::builtin;
use tauwatch::log::{read_labels, read_log, ChannelCorrection};
use tauwatch::workflow::{
    fit_detector, friction_model, identify_joint, no_friction, replay_into, CalibrationSetup,
};

use super::scoring::{read_truth, Score};

pub const DT: f64 = 1e-3;

/// `name.csv.gz` if present (vendored fixtures), else `name.csv` (the shared originals).
pub fn log_path(dir: &Path, name: &str) -> PathBuf {
    let gz = dir.join(format!("{name}.csv.gz"));
    if gz.exists() {
        gz
    } else {
        dir.join(format!("{name}.csv"))
    }
}

pub struct SessionResult {
    pub score: Score,
    pub gravity: Option<robots::identify::inertial::InertialCorrection<6>>,
    pub model: robots::SerialChain<f64, 6>,
    pub calibration: Calibration<f64, 6>,
    pub friction: Option<([f64; 6], [f64; 6])>,
    pub torque_gain: Option<nalgebra::SVector<f64, 6>>,
    pub torque_delay: Option<f64>,
    /// The torque channel's low-pass time constant found with it, s (0: none).
    pub torque_lowpass: f64,
    pub episodes: Vec<(String, Vec<Episode<f64, 6>>)>,
    /// Per test log, how near it came to a false alarm: the largest |LPOB| / N1 in force away
    /// from the true events (from 50 ms before each to 1 s after it) and after the warm-up, with
    /// its joint (1…6) and time.
    pub margins: Vec<(String, f64, usize, f64)>,
}

/// How a session is calibrated.
#[derive(Clone, Copy, Debug)]
pub struct SessionOptions {
    /// Friction from the sweeps where the session has them.
    pub use_sweeps: bool,
    /// Without sweeps, friction identified from the ordinary motion (else no compensation).
    pub identify_friction: bool,
    /// A gain and sign per joint of the logged torque identified, and applied to every log.
    pub identify_torque_gain: bool,
    /// The torque channel's delay found by cross-correlation, and every log realigned by it.
    pub identify_torque_delay: bool,
    /// An unmodelled payload looked for on the last body.
    pub identify_payload: bool,
    /// Each joint's rotor inertia identified.
    pub identify_armature: bool,
    /// Every log's torque passed through a sensor (delay s, first-order time constant s)
    /// before anything reads it, as a joint-torque-sensor channel logs it.
    pub sensor: Option<(f64, f64)>,
    /// Calibrated without labels, as an arm with only collision-free logs is: the labelled
    /// pushes are cut out of `calib_push` (from 50 ms before each to 0.3 s after it, leaving
    /// gaps that end segments) and both logs are given as collision-free.
    pub collision_free_only: bool,
}

impl Default for SessionOptions {
    fn default() -> Self {
        Self {
            use_sweeps: true,
            identify_friction: true,
            identify_torque_gain: false,
            identify_torque_delay: false,
            identify_payload: false,
            identify_armature: false,
            sensor: None,
            collision_free_only: false,
        }
    }
}

/// The torque a sensor `delay` s late through a first-order low-pass of `time_constant` s
/// logs (exact for a torque held over each period; at rest before the log), as the reallike
/// `sensor_delay` session's `torque_sensor` model describes it.
pub fn through_sensor(
    log: &[tauwatch::log::Sample<6>],
    delay: f64,
    time_constant: f64,
) -> Vec<tauwatch::log::Sample<6>> {
    let dt = log[1].t - log[0].t;
    let a = (-dt / time_constant).exp();
    let mut y = log[0].tau;
    let smoothed: Vec<_> = log
        .iter()
        .map(|s| {
            y = y * a + s.tau * (1.0 - a);
            y
        })
        .collect();
    let k = (delay / dt).round() as usize;
    log.iter()
        .enumerate()
        .map(|(i, s)| tauwatch::log::Sample {
            tau: smoothed[i.saturating_sub(k)],
            ..*s
        })
        .collect()
}

pub fn run_session(dir: &Path, tests: &[&str]) -> SessionResult {
    run_session_with(dir, tests, SessionOptions::default())
}

pub fn run_session_with(dir: &Path, tests: &[&str], o: SessionOptions) -> SessionResult {
    let mut coulomb = [0.0; 6];
    let mut viscous = [0.0; 6];
    let mut have = false;
    for j in 0..6 {
        let p = log_path(dir, &format!("sweep_j{}", j + 1));
        if !p.exists() || !o.use_sweeps {
            continue;
        }
        have = true;
        let log = read_log::<6>(&p).unwrap();
        let fit = identify_joint(&log, j, log[1].t - log[0].t).unwrap();
        coulomb[j] = fit.coulomb;
        viscous[j] = fit.viscous;
    }
    let friction = if have {
        friction_model(&coulomb, &viscous)
    } else {
        no_friction()
    };
    let sensed = |log: Vec<tauwatch::log::Sample<6>>| match o.sensor {
        Some((d, t)) => through_sensor(&log, d, t),
        None => log,
    };
    let mut free = sensed(read_log::<6>(&log_path(dir, "calib_free")).unwrap());
    let mut push = sensed(read_log::<6>(&log_path(dir, "calib_push")).unwrap());
    let labels = read_labels(&dir.join("calib_push.labels.csv")).unwrap();
    let mut delay = None;
    let mut lowpass = 0.0;
    if o.identify_torque_delay {
        let dt = free[1].t - free[0].t;
        let d = tauwatch::workflow::diagnose(
            &CalibrationSetup::new(builtin::UR5, friction, dt),
            &[(&free, &[]), (&push, &labels)],
            CalibrationOptions::default().joint_states,
        )
        .unwrap();
        delay = d.torque_delay().map(|d| (d, dt));
        lowpass = d.torque_lowpass().unwrap_or(0.0);
        if let Some((d, dt)) = delay {
            free = ChannelCorrection::torque_delay(d).log(&free, dt);
            push = ChannelCorrection::torque_delay(d).log(&push, dt);
        }
    }
    // The log's own period (the reallike `heavy_friction_100hz` session is logged at 100 Hz).
    let dt = free[1].t - free[0].t;
    let mut setup = CalibrationSetup::new(builtin::UR5, friction, dt)
        .with_limits(tauwatch::settings::BuiltinArm::Ur5.limits())
        .with_torque_lowpass(lowpass);
    if !have && o.identify_friction {
        // No sweeps: friction from the ordinary motion, with the inertial correction.
        setup = setup.identifying_friction();
    }
    if o.identify_torque_gain {
        setup = setup.identifying_torque_gain();
    }
    if o.identify_payload {
        setup = setup.identifying_payload();
    }
    if o.identify_armature {
        setup = setup.identifying_armature();
    }
    let cut: Vec<tauwatch::log::Sample<6>>;
    let logs: [(&[tauwatch::log::Sample<6>], &[tauwatch::log::Label]); 2] = if o.collision_free_only
    {
        cut = push
            .iter()
            .filter(|s| {
                !labels
                    .iter()
                    .any(|l| s.t >= l.t_start - 0.05 && s.t <= l.t_end + 0.3)
            })
            .copied()
            .collect();
        [(&free, &[]), (&cut, &[])]
    } else {
        [(&free, &[]), (&push, &labels)]
    };
    let calibrated = fit_detector(&setup, &logs, CalibrationOptions::default()).unwrap();
    let calibration = calibrated.calibration;
    let model = calibrated.model;
    // The stuck-channel limits the calibration found, as `observe` runs them.
    let setup = setup
        .with_friction(calibrated.friction)
        .with_limits(setup.limits.with_stuck(calibrated.stuck));
    let mut score = Score::default();
    let mut episodes = Vec::new();
    let mut margins = Vec::new();
    for name in tests {
        let mut log = sensed(read_log::<6>(&log_path(dir, name)).unwrap());
        if let Some((d, dt)) = delay {
            log = ChannelCorrection::torque_delay(d).log(&log, dt);
        }
        if let Some(k) = &calibrated.torque_gain {
            log = ChannelCorrection::torque_gain(k).values_of(&log);
        }
        let mut m = setup
            .with_model(model)
            .with_spread(
                calibrated
                    .spread
                    .filter(|_| calibration.lpob_envelope.spread.iter().any(|u| *u > 0.0)),
            )
            .monitor(calibration.supervisor_options())
            .unwrap();
        let truth = read_truth(&dir.join(format!("{name}.json")));
        let mut worst = (0.0f64, 0usize, f64::NAN);
        // Detection is armed only after the warm-up at the log's start and after each gap.
        let warmup = calibration.supervisor_options().warmup;
        let mut armed_from = f64::NEG_INFINITY;
        let mut first = true;
        let r = replay_into(&mut m, &log, |s, o| {
            if first || o.gap.is_some() {
                armed_from = s.t + warmup;
                first = false;
            }
            if s.t < armed_from
                || truth
                    .iter()
                    .any(|e| s.t >= e.t_start - 0.05 && s.t <= e.t_end + 1.0)
            {
                return;
            }
            for j in 0..6 {
                let ratio = o.lpob[j].abs() / o.lpob_thresholds[j];
                // NaN counts as the worst (a comparison that drops NaN would hide it).
                if !(ratio <= worst.0) {
                    worst = (
                        if ratio.is_finite() {
                            ratio
                        } else {
                            f64::INFINITY
                        },
                        j + 1,
                        s.t,
                    );
                }
            }
        })
        .unwrap();
        margins.push((name.to_string(), worst.0, worst.1, worst.2));
        score.add(name, &truth, &r.episodes);
        episodes.push((name.to_string(), r.episodes));
    }
    SessionResult {
        score,
        gravity: calibrated.inertial,
        model,
        calibration,
        torque_gain: calibrated.torque_gain,
        torque_delay: delay.map(|d| d.0),
        torque_lowpass: lowpass,
        friction: Some((
            calibrated.friction.joints.map(|j| j.coulomb),
            calibrated.friction.joints.map(|j| j.viscous),
        )),
        episodes,
        margins,
    }
}
