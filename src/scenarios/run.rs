//! One scenario end to end: simulate collision-free, calibrate on it, simulate with the forces,
//! replay and score.

use nalgebra::SVector;
use observer_core::CalibrationOptions;
use robots::model::friction::SmoothStribeck;
use robots::simulation::measurement::Noise;
use robots::simulation::{PointToPoint, SimError, Simulator};
use robots::SerialChain;

use super::catalogue::{Force, Scenario};
use super::plant::{gains, perturbed, plant_friction, SimSettings};
use crate::log::Sample;
use crate::report::{LogReplay, Sink};
use crate::scoring::{Score, Scored, TruthEvent};
use crate::workflow::{
    fit_detector, friction_model, replay, replay_into, CalibrationSetup, Monitor, WorkflowError,
};

/// A simulated, measured run and its truth.
#[derive(Clone, Debug)]
pub struct Run {
    /// What the controller logs (noisy, quantized).
    pub log: Vec<Sample<6>>,
    /// The true external torque per sample.
    pub tau_ext: Vec<SVector<f64, 6>>,
    /// The true events.
    pub truth: Vec<TruthEvent>,
}

/// Simulates `forces` on `plant` along `motion` under the PD controller designed for `model`
/// (the arm the user knows), logs with the measurement model.
///
/// # Errors
/// [`SimError`] for an invalid argument or a diverging run.
pub fn simulate(
    model: &SerialChain<f64, 6>,
    plant: &SerialChain<f64, 6>,
    motion: PointToPoint<6>,
    forces: &[Force],
    seconds: f64,
    settings: &SimSettings,
    rng: &mut Noise,
) -> Result<Run, SimError> {
    let mut sim = Simulator::new(
        *plant,
        plant_friction(settings.friction),
        gains(model, &motion.from),
        motion,
        1e-3,
        10,
    )?;
    for f in forces {
        sim.push(f.force)?;
    }
    let measurement = settings.measurement()?;
    let samples = sim.run(seconds)?;
    let mut log = Vec::with_capacity(samples.len());
    let mut tau_ext = Vec::with_capacity(samples.len());
    for s in &samples {
        // The controller logs currents and reports τ = n_har·K_dri·i_m.
        log.push(measurement.measure(s, rng).sample);
        tau_ext.push(s.tau_ext);
    }
    let truth = forces
        .iter()
        .map(|f| {
            let (a, b) = f.window();
            let mut peak = [0.0f64; 6];
            for (s, e) in samples.iter().zip(&tau_ext) {
                if s.t >= a && s.t <= b {
                    for i in 0..6 {
                        peak[i] = peak[i].max(e[i].abs());
                    }
                }
            }
            TruthEvent {
                kind: f.kind,
                link: f.force.link,
                t_start: a,
                t_end: b,
                peak_tau: peak,
            }
        })
        .collect();
    Ok(Run {
        log,
        tau_ext,
        truth,
    })
}

/// Why a scenario could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The simulation failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// Calibration failed.
    #[error(transparent)]
    Workflow(#[from] WorkflowError),
    /// The monitor could not be built.
    #[error(transparent)]
    Observer(#[from] filters::paper::ObserverError),
    /// A setting of the monitor is invalid.
    #[error(transparent)]
    Config(#[from] observer_core::ConfigError),
    /// A sweep gave no usable levels.
    #[error("friction sweep: {0}")]
    Sweep(String),
    /// A report of the run could not be written.
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
}

/// The detector a scenario calibrated: the corrected model, the friction compensation and the
/// supervisor settings.
#[derive(Clone, Copy, Debug)]
pub struct ScenarioDetector {
    /// The model with its inertial correction.
    pub model: SerialChain<f64, 6>,
    /// The friction compensation.
    pub friction: SmoothStribeck<f64, 6>,
    /// Thresholds and decision settings.
    pub options: observer_core::SupervisorOptions<f64, 6>,
    /// What the calibration left unknown of the torque at rest (N1 grows with it).
    pub spread: Option<robots::dynamics::rest_torque_spread::RestTorqueSpread<f64, 6>>,
}

impl ScenarioDetector {
    /// A fresh monitor.
    ///
    /// # Errors
    /// [`ScenarioError::Observer`] for invalid settings.
    pub fn monitor(&self) -> Result<Monitor<6>, ScenarioError> {
        Ok(self.setup().monitor(self.options)?)
    }

    /// The model, friction and period the detector runs on.
    pub fn setup(&self) -> CalibrationSetup<6> {
        CalibrationSetup::new(self.model, self.friction, 1e-3).with_spread(self.spread)
    }
}

/// The outcome of one scenario.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The test run.
    pub run: Run,
    /// The detector calibrated on the collision-free run.
    pub detector: ScenarioDetector,
    /// The detector's episodes on the test run.
    pub episodes: Vec<observer_core::Episode<f64, 6>>,
    /// The score against the truth (the test run and its collision-free twin).
    pub score: Score,
}

/// The observer's friction model: the simulated arm's with a 10 % error.
fn observer_friction(settings: &SimSettings) -> SmoothStribeck<f64, 6> {
    let fc = [1.0, 1.0, 1.0, 0.3, 0.3, 0.3].map(|s: f64| s * settings.friction * 0.9);
    friction_model(&fc, &fc)
}

/// Runs a scenario: simulate the arm collision-free and calibrate on it, simulate it again with
/// the forces and replay that, and also replay a second collision-free run of another seed
/// (false alarms there count as well).
///
/// # Errors
/// [`ScenarioError`].
pub fn run_scenario(
    model: &SerialChain<f64, 6>,
    scenario: &Scenario,
    settings: &SimSettings,
) -> Result<Outcome, ScenarioError> {
    run_scenario_into(model, scenario, settings, &mut ())
}

/// As [`run_scenario`], handing the test run to `sink`: every sample with the detector's
/// output and the true external torque, each event and episode, and the run's summary at its
/// end (a report's traces and files, without a second replay).
///
/// # Errors
/// [`ScenarioError`].
pub fn run_scenario_into(
    model: &SerialChain<f64, 6>,
    scenario: &Scenario,
    settings: &SimSettings,
    sink: &mut impl Sink<6>,
) -> Result<Outcome, ScenarioError> {
    let mut rng = Noise::new(settings.seed);
    let plant = perturbed(model, settings.mismatch, &mut rng);
    let sim = |forces: &[Force], rng: &mut Noise| {
        simulate(
            model,
            &plant,
            scenario.motion,
            forces,
            scenario.seconds,
            settings,
            rng,
        )
    };
    let free = sim(&[], &mut rng)?;
    let friction = observer_friction(settings);
    let setup = CalibrationSetup::new(*model, friction, 1e-3);
    let cal = fit_detector(&setup, &[(&free.log, &[])], CalibrationOptions::default())?;
    let detector = ScenarioDetector {
        model: cal.model,
        friction,
        options: cal.calibration.supervisor_options(),
        spread: cal.spread.filter(|_| {
            cal.calibration
                .lpob_envelope
                .spread
                .iter()
                .any(|u| *u > 0.0)
        }),
    };
    let run = sim(&scenario.forces, &mut rng)?;
    let mut k = 0;
    let mut summary = LogReplay::new(1e-3);
    let mut scored = Scored::new(scenario.name.clone(), run.truth.clone());
    let mut failed = Ok(());
    let r = replay_into(&mut detector.monitor()?, &run.log, |s, o| {
        if failed.is_ok() {
            failed = (&mut summary, &mut *sink).output(s, o, Some(&run.tau_ext[k]));
        }
        k += 1;
    })?;
    failed?;
    // The episode still open at the end, closed there.
    for e in &r.episodes[summary.episodes.len()..] {
        (&mut summary, &mut *sink).episode(e)?;
    }
    (&mut scored, &mut *sink).finish(&summary)?;
    let mut score = scored.score;
    let other = sim(&[], &mut rng)?;
    let quiet = replay(&mut detector.monitor()?, &other.log)?;
    score.add(
        &format!("{} (collision-free twin)", scenario.name),
        &[],
        &quiet.episodes,
    );
    Ok(Outcome {
        run,
        detector,
        episodes: r.episodes,
        score,
    })
}
