//! The user's workflow on one session folder, as the README describes it: identify friction
//! from the sweeps (if any), calibrate on `calib_free` and the labeled `calib_push` through the
//! calibration operation (`workflow::calibrate`, what `tauwatch calibrate` runs), resolve the
//! detector file it writes as `observe` does, replay the test logs through it, and score them
//! against their truth. Only the calibration logs and labels feed the settings; the test logs
//! are only replayed.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use observer_core::{Episode, MonitorOutput, SupervisorOptions};
use tauwatch::detector::{Detector, Overrides};
use tauwatch::log::{read_labels, read_log};
use tauwatch::report::Each;
use tauwatch::settings::{Arm, BuiltinArm, IdentificationOptions, InputSection, RobotSection};
use tauwatch::workflow::{
    calibrate, friction_model, identify_joint, no_friction, CalibrationInputs, CalibrationLog,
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

/// What a session gave, through the calibration operation and the detector it wrote.
pub struct SessionResult {
    pub score: Score,
    /// The detector's arm model (`[model]` applied).
    pub model: robots::SerialChain<f64, 6>,
    /// The detector's thresholds and decisions.
    pub supervisor: SupervisorOptions<f64, 6>,
    /// What the calibration found, as `tauwatch calibrate` prints it.
    pub report: tauwatch::workflow::CalibrationReport,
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
    // Friction from the sweeps, as `identify-friction` finds it, where the session has them.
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
        Some(friction_model(&coulomb, &viscous))
    } else if o.identify_friction {
        // No sweeps: friction from the ordinary motion, with the inertial correction.
        None
    } else {
        Some(no_friction())
    };
    let sensed = |log: Vec<tauwatch::log::Sample<6>>| match o.sensor {
        Some((d, t)) => through_sensor(&log, d, t),
        None => log,
    };
    let free = sensed(read_log::<6>(&log_path(dir, "calib_free")).unwrap());
    let push = sensed(read_log::<6>(&log_path(dir, "calib_push")).unwrap());
    let labels_path = dir.join("calib_push.labels.csv");
    let labels = read_labels(&labels_path).unwrap();
    let log = |name: &str, samples: Vec<tauwatch::log::Sample<6>>, labels| CalibrationLog {
        path: dir.join(name),
        samples,
        labels,
        repairs: Default::default(),
    };
    let push_log = if o.collision_free_only {
        // The pushes cut out, as an arm with only collision-free logs is calibrated.
        let cut = push
            .iter()
            .filter(|s| {
                !labels
                    .iter()
                    .any(|l| s.t >= l.t_start - 0.05 && s.t <= l.t_end + 0.3)
            })
            .copied()
            .collect();
        log("calib_push_cut.csv", cut, None)
    } else {
        log("calib_push.csv", push, Some((labels_path, labels)))
    };
    // The calibration operation, as `tauwatch calibrate` and Python's `calibrate` run it.
    let inputs = CalibrationInputs {
        arm: Arm::builtin(BuiltinArm::Ur5),
        robot: RobotSection {
            builtin: Some(BuiltinArm::Ur5),
            urdf: None,
            identity: Some(Arm::builtin(BuiltinArm::Ur5).identity()),
        },
        input: InputSection::csv(),
        friction,
        logs: vec![log("calib_free.csv", free, None), push_log],
        destination: PathBuf::from("detector.toml"),
    };
    let options = IdentificationOptions {
        identify_torque_gain: o.identify_torque_gain,
        identify_torque_delay: o.identify_torque_delay,
        identify_payload: o.identify_payload,
        identify_armature: o.identify_armature,
        ..IdentificationOptions::default()
    };
    let outcome = calibrate(&inputs, &options).unwrap();
    let (file, report) = (outcome.file, outcome.report);
    // The detector as `observe` resolves the file, and each test log replayed through it.
    let detector = Detector::from_file(file.clone(), None, Overrides::default()).unwrap();
    let input = file.input.clone().unwrap_or_else(InputSection::csv);
    let mut score = Score::default();
    let mut episodes = Vec::new();
    let mut margins = Vec::new();
    for name in tests {
        let log = sensed(read_log::<6>(&log_path(dir, name)).unwrap());
        let truth = read_truth(&dir.join(format!("{name}.json")));
        let mut worst = (0.0f64, 0usize, f64::NAN);
        // Detection is armed only after the warm-up at the log's start and after each gap.
        let warmup = detector.supervisor.warmup;
        let mut armed_from = f64::NEG_INFINITY;
        let mut first = true;
        let r = detector
            .replay_samples(
                &log,
                &mut Each(|s: &tauwatch::log::Sample<6>, o: &MonitorOutput<f64, 6>| {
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
                }),
            )
            .unwrap();
        margins.push((name.to_string(), worst.0, worst.1, worst.2));
        score.add(name, &truth, &r.episodes);
        episodes.push((name.to_string(), r.episodes));
    }
    SessionResult {
        score,
        model: detector.model,
        supervisor: detector.supervisor,
        report,
        torque_gain: input.torque_gain,
        torque_delay: input.torque_delay,
        torque_lowpass: input.torque_lowpass.unwrap_or(0.0),
        friction: Some((
            detector.friction.joints.map(|j| j.coulomb),
            detector.friction.joints.map(|j| j.viscous),
        )),
        episodes,
        margins,
    }
}
