//! Log replay as a user does it offline: identify friction from sweeps, calibrate the detector
//! on collision-free and labelled push logs, then replay test logs into episodes. Generic over
//! the number of joints `N`.
//!
//! Calibration replays logs through the observers alone ([`PaperResiduals`]): nothing there
//! needs thresholds, which are what it computes. The monitor is the paper's (LPOB 19.5 Hz,
//! BPOB 4.6–19.5 Hz) on a [`ChainDynamics`] model with Coulomb + viscous friction compensation
//! ([`SmoothStribeck`] with no Stribeck term).

mod budget;
mod calibrate;
mod calibration;
pub mod contamination;
mod coverage;
mod diagnosis;
mod friction;
mod limits;
mod push_check;
mod replay;
mod roles;
mod startup;
mod trimmed_fit;

pub use crate::settings::SpreadSigmas;
pub use budget::{residual_budget, JointBudget};
pub use calibrate::report as calibration_report;
pub use calibrate::report::{CalibrationReport, Finding};
pub use calibrate::{
    calibrate, CalibrateError, CalibrationInputs, CalibrationLog, CalibrationOutcome,
    MAX_CALIBRATION_SAMPLES,
};
pub use calibration::{calibrate_thresholds, fit_inertial, Calibrated};
pub use coverage::{
    smallest_n1, spread_coverage, spread_matters, SpreadCoverage, COVERAGE_QUANTILE,
};
pub use diagnosis::{diagnose, Diagnosis, DELAY_EVIDENCE, MAX_TORQUE_DELAY};
pub use friction::{friction_model, identify_joint, no_friction, FRICTION_SIGN_SCALE};
pub use limits::{covering_logs, LimitFindings, RaisedLimit};
pub use push_check::{push_strengths, PushStrength, PUSH_EVIDENCE};
pub use replay::{replay, replay_into, Replay};
pub use roles::{role_at, EXCLUDED, PUSH_GUARD_S};
pub use startup::calibrate_startup;
pub use trimmed_fit::{
    fit_detector, relabelled, with_found_events, MAX_EXCLUDED_FRACTION, MAX_TRIM_ROUNDS,
};

use filters::paper::{paper_monitor, paper_residuals, ObserverError, PaperMonitor, PaperResiduals};
use nalgebra::SVector;
use observer_core::{CalibrationError, ObserverOptions, SampleLimits, SupervisorOptions};
use robots::dynamics::rest_torque_spread::RestTorqueSpread;
use robots::model::friction::SmoothStribeck;
use robots::model::ripple::{RippleDynamics, TorqueRipple};
use robots::{ChainDynamics, SerialChain};

/// The arm model the workflow runs: the rigid-body chain with the drives' torque ripple, if any.
pub type ArmDynamics<const N: usize> = RippleDynamics<ChainDynamics<f64, N>, N>;

/// The paper's monitor of an `N`-joint arm model with a smoothed Stribeck friction model.
pub type Monitor<const N: usize> = PaperMonitor<f64, ArmDynamics<N>, SmoothStribeck<f64, N>, N>;

/// The observers of [`Monitor`] without its supervisor.
pub type Residuals<const N: usize> = PaperResiduals<f64, ArmDynamics<N>, SmoothStribeck<f64, N>, N>;

/// What every calibration step runs on: the arm model, the friction compensation and the
/// sample period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CalibrationSetup<const N: usize> {
    /// The arm model.
    pub model: SerialChain<f64, N>,
    /// The friction compensation (from sweeps, or the starting point of its identification).
    pub friction: SmoothStribeck<f64, N>,
    /// The sample period, s.
    pub dt: f64,
    /// Identify each joint's Coulomb and viscous friction from the collision-free motion,
    /// jointly with the inertial correction (for arms without sweeps).
    pub identify_friction: bool,
    /// Identify a gain (and sign) per joint of the logged torque, jointly with the inertial
    /// correction (for logs of motor currents converted with published constants).
    pub identify_torque_gain: bool,
    /// Look for an unmodelled payload on the last body (a tool): its mass gets a prior of
    /// [`PAYLOAD_PRIOR`] kg instead of 10 % of the URDF's.
    pub identify_payload: bool,
    /// Identify each joint's rotor inertia (armature), jointly with the inertial correction
    /// (a real drive's, which a URDF lacks).
    pub identify_armature: bool,
    /// The drives' torque ripple the model adds ([`robots::model::ripple`]), if any.
    pub ripple: Option<TorqueRipple<N>>,
    /// Identify a torque ripple at once and twice per motor revolution on these gears
    /// (motor revolutions per joint revolution), jointly with the inertial correction.
    pub identify_ripple: Option<SVector<f64, N>>,
    /// What an input sample must satisfy (the arm's velocity and effort limits).
    pub limits: SampleLimits<f64, N>,
    /// The torque channel's first-order low-pass time constant, s (0: none).
    pub torque_lowpass: f64,
    /// What a calibration left unknown of the model's torque at rest, which N1 grows with
    /// ([`robots::identify::gravity_spread`]), if known.
    pub spread: Option<RestTorqueSpread<f64, N>>,
    /// How many of its standard deviations N1 grows by ([`fit_detector`] sets
    /// `CalibrationOptions::envelope_spread` from it; [`SpreadSigmas::Auto`] by default).
    pub spread_sigmas: SpreadSigmas,
}

/// Prior scale of an unmodelled payload's mass, kg.
pub const PAYLOAD_PRIOR: f64 = 10.0;

impl<const N: usize> CalibrationSetup<N> {
    /// A setup that keeps `friction` as given.
    pub fn new(model: SerialChain<f64, N>, friction: SmoothStribeck<f64, N>, dt: f64) -> Self {
        Self {
            model,
            friction,
            dt,
            identify_friction: false,
            identify_torque_gain: false,
            identify_payload: false,
            identify_armature: false,
            ripple: None,
            identify_ripple: None,
            limits: SampleLimits::default(),
            torque_lowpass: 0.0,
            spread: None,
            spread_sigmas: SpreadSigmas::Auto,
        }
    }

    /// The same setup for a torque channel logged through a first-order low-pass.
    pub fn with_torque_lowpass(self, time_constant: f64) -> Self {
        Self {
            torque_lowpass: time_constant,
            ..self
        }
    }

    /// The same setup with the arm's input limits.
    pub fn with_limits(self, limits: SampleLimits<f64, N>) -> Self {
        Self { limits, ..self }
    }

    /// The same setup, identifying a torque ripple on these gears.
    pub fn identifying_ripple(self, gear_ratio: SVector<f64, N>) -> Self {
        Self {
            identify_ripple: Some(gear_ratio),
            ..self
        }
    }

    /// The same setup with another torque ripple.
    pub fn with_ripple(&self, ripple: Option<TorqueRipple<N>>) -> Self {
        Self { ripple, ..*self }
    }

    /// The same setup, growing N1 by `sigmas` standard deviations of the rest torque's spread.
    pub fn with_spread_sigmas(self, sigmas: SpreadSigmas) -> Self {
        Self {
            spread_sigmas: sigmas,
            ..self
        }
    }

    /// The same setup with another rest torque spread.
    pub fn with_spread(&self, spread: Option<RestTorqueSpread<f64, N>>) -> Self {
        Self { spread, ..*self }
    }

    /// The setup's arm model as the monitor runs it.
    pub fn dynamics(&self) -> ArmDynamics<N> {
        let chain = ChainDynamics::new(self.model);
        let chain = match self.spread {
            Some(s) => chain.with_rest_spread(s),
            None => chain,
        };
        RippleDynamics::new(chain, self.ripple)
    }

    /// The same setup, looking for an unmodelled payload.
    pub fn identifying_payload(self) -> Self {
        Self {
            identify_payload: true,
            ..self
        }
    }

    /// The same setup, identifying each joint's rotor inertia.
    pub fn identifying_armature(self) -> Self {
        Self {
            identify_armature: true,
            ..self
        }
    }

    /// The same setup, identifying each joint's torque gain and sign.
    pub fn identifying_torque_gain(self) -> Self {
        Self {
            identify_torque_gain: true,
            ..self
        }
    }

    /// The same setup, identifying friction from ordinary motion.
    pub fn identifying_friction(self) -> Self {
        Self {
            identify_friction: true,
            ..self
        }
    }

    /// The same setup with another friction compensation.
    pub fn with_friction(&self, friction: SmoothStribeck<f64, N>) -> Self {
        Self { friction, ..*self }
    }

    /// The paper's monitor on this setup with these supervisor settings.
    ///
    /// # Errors
    /// [`ObserverError`] for an invalid period or setting.
    pub fn monitor(
        &self,
        supervisor: SupervisorOptions<f64, N>,
    ) -> Result<Monitor<N>, ObserverError> {
        Ok(paper_monitor(
            self.dynamics(),
            self.friction,
            ObserverOptions::new(self.dt),
            supervisor,
        )?
        .with_sample_limits(self.limits)?
        .with_torque_lowpass(self.torque_lowpass)?)
    }

    /// The monitor's observers alone, for a calibration replay.
    ///
    /// # Errors
    /// [`ObserverError`] for an invalid period.
    pub fn residuals(&self) -> Result<Residuals<N>, ObserverError> {
        Ok(paper_residuals(
            self.dynamics(),
            self.friction,
            ObserverOptions::new(self.dt),
        )?
        .with_sample_limits(self.limits)?
        .with_torque_lowpass(self.torque_lowpass)?)
    }

    /// The same setup on another model (the corrected one).
    pub fn with_model(&self, model: SerialChain<f64, N>) -> Self {
        Self { model, ..*self }
    }
}

/// Why a calibration step failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WorkflowError {
    /// The monitor could not be built.
    #[error(transparent)]
    Observer(#[from] ObserverError),
    /// The calibration rule could not be applied.
    #[error(transparent)]
    Calibration(#[from] CalibrationError),
    /// A log given as free of forces has events over much of it: it holds forces, or the model
    /// does not fit it.
    #[error("calibration log {} (in the order given): {events} event(s), beyond the level for {covered:.2} s of its {span:.2} s: it holds forces over much of it (label them), or the model does not fit it (check the URDF); or calibrate on another log", log + 1)]
    Contaminated {
        /// The log's index, 0-based.
        log: usize,
        /// Seconds its events cover.
        covered: f64,
        /// Its span, s.
        span: f64,
        /// How many events.
        events: usize,
    },
}
