//! A calibrated detector as a program runs it: `detector.toml` (or flags) resolved once into
//! the arm model, the friction compensation, the filters, the supervisor and the log layout,
//! and replayed over logs or arrays into episodes, repairs and rejected samples.
//!
//! A [`Detector`] is immutable; a [`Session`] is one run of it, the one runtime that
//! `tauwatch observe`, the Python package and a live stream step, so a log gives the same
//! events through each. The joint count `N` is the arm's: the detector, the session and the
//! replays are generic in it, and only the settings file's resolution is for 6 joints so far.

mod error;
mod plausible;
mod replay;
mod session;
mod stream;
mod verdict;

pub use crate::report::LogReplay;
pub use error::DetectorError;
pub use plausible::{MAX_SIGN_SCALE, PAYLOAD_FACTOR};
pub use session::Session;
pub use stream::{stream_log, STEP_BLOCK};
pub use verdict::{Watched, MAX_BEYOND_LIMITS, MIN_BEYOND_LIMITS};

use std::path::{Path, PathBuf};

use filters::{BandPass2, LowPass1};
use nalgebra::SVector;
use observer_core::{
    CollisionMonitor, JointThresholds, ObserverOptions, SampleLimits, StartupOptions,
    SupervisorOptions,
};
use robots::dynamics::rest_torque_spread::RestTorqueSpread;
use robots::model::friction::SmoothStribeck;
use robots::model::inertial::Payload;
use robots::model::ripple::{RippleDynamics, TorqueRipple};
use robots::{ChainDynamics, SerialChain};

use crate::log::{ChannelCorrection, ColumnMap};
use crate::settings::{Arm, DetectorFile, FilterSection};
use crate::workflow::{Monitor, FRICTION_SIGN_SCALE};

/// What a run sets over the detector file (the command's flags): each `None` keeps the file's.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    /// The arm of this run (`--robot`/`--urdf`); it must be the arm the file was calibrated on.
    pub arm: Option<Arm>,
    /// The friction model (`--friction`).
    pub friction: Option<SmoothStribeck<f64, 6>>,
    /// A tool the calibration did not have (`--payload`): replaces the file's `[payload]`.
    pub payload: Option<Payload<f64>>,
    /// N1 on every joint and state, N·m.
    pub lpob_threshold: Option<f64>,
    /// N2 on every joint and state, N·m.
    pub impact_threshold: Option<f64>,
    /// The log layout (`--format` and the input flags over the file's `[input]`).
    pub map: Option<ColumnMap<6>>,
}

/// The resolved settings of one detector of an `N`-joint arm: immutable;
/// [`Detector::session`] builds the state a run steps.
#[derive(Clone, Debug)]
pub struct Detector<const N: usize = 6> {
    /// The arm model: the URDF's or built-in one with `[model]` and the payload applied.
    pub model: SerialChain<f64, N>,
    /// What an input sample must satisfy (the arm's velocity and effort limits).
    pub limits: SampleLimits<f64, N>,
    /// The drives' torque ripple, if any.
    pub ripple: Option<TorqueRipple<N>>,
    /// What the calibration left unknown of the torque at rest, if known (`[model_spread]`).
    pub spread: Option<RestTorqueSpread<f64, N>>,
    /// The friction compensation.
    pub friction: SmoothStribeck<f64, N>,
    /// The calibration's sample period, s (a log at another period is refused).
    pub dt: Option<f64>,
    /// LPOB, BPOB and impact-band frequencies.
    pub filters: FilterSection,
    /// Thresholds, distinction, episodes, isolation, reactions.
    pub supervisor: SupervisorOptions<f64, N>,
    /// Eq. 34, if enabled.
    pub startup: Option<StartupOptions<f64, N>>,
    /// How logs are read, and the arm's channel corrections (q's sign and offset, the
    /// torque's gain and delay) that a session applies to samples from memory.
    pub map: ColumnMap<N>,
    /// The settings file this detector came from, if any (what [`Detector::file`] gives back).
    file: Option<DetectorFile>,
}

impl Detector {
    /// Reads `path` (validated, [`DetectorFile::read`]) and resolves it with no overrides.
    ///
    /// # Errors
    /// [`DetectorError`] naming the file, the key and the value.
    pub fn read(path: &Path) -> Result<Self, DetectorError> {
        Self::from_file(DetectorFile::read(path)?, Some(path), Overrides::default())
    }

    /// Resolves a detector file with a run's overrides. `path` names the file in errors
    /// (and a relative URDF path there is relative to it, as [`DetectorFile::read`] made it).
    ///
    /// # Errors
    /// [`DetectorError::ArmMismatch`] when the run's arm is not the one calibrated; a bad URDF,
    /// payload or input layout.
    pub fn from_file(
        cfg: DetectorFile,
        path: Option<&Path>,
        overrides: Overrides,
    ) -> Result<Self, DetectorError> {
        let file = path.map_or_else(|| PathBuf::from("detector.toml"), Path::to_path_buf);
        let given = overrides.arm.is_some();
        let arm = match overrides.arm {
            Some(a) => a,
            None => file_arm(&cfg, &file)?,
        };
        // Settings calibrated on one arm are never run on another: the arm's parameters must
        // be the ones the calibration recorded (or, in a file without the record, its own
        // arm's).
        let recorded = match (&cfg.robot.identity, given) {
            (Some(id), _) => Some(id.clone()),
            (None, true) => Some(file_arm(&cfg, &file)?.identity()),
            (None, false) => None,
        };
        let this = arm.identity();
        if let Some(recorded) = recorded.filter(|r| r.fingerprint != this.fingerprint) {
            return Err(DetectorError::ArmMismatch {
                file,
                recorded: crate::log::clip(&recorded.name),
                recorded_fingerprint: recorded.fingerprint,
                this: this.name,
                this_fingerprint: this.fingerprint,
            });
        }
        let model = match &overrides.payload {
            // The flag replaces the file's payload: the model without it, then this one.
            Some(p) => {
                p.validate().map_err(DetectorError::Payload)?;
                let without = cfg
                    .model
                    .as_ref()
                    .map_or(arm.model, |m| m.apply_to(&arm.model));
                p.attach_to(&without)
            }
            None => cfg.apply_model(&arm.model),
        };
        let mut supervisor = cfg.supervisor;
        if let Some(a) = overrides.lpob_threshold {
            supervisor.lpob_thresholds = JointThresholds::uniform(SVector::repeat(a));
        }
        if let Some(b) = overrides.impact_threshold {
            supervisor.impact_thresholds = JointThresholds::uniform(SVector::repeat(b));
        }
        let mut map = match overrides.map {
            Some(m) => m,
            None => cfg
                .input
                .clone()
                .unwrap_or_else(crate::settings::InputSection::csv)
                .column_map()
                .map_err(DetectorError::Input)?,
        };
        map.bag.joints.clone_from(&arm.joint_names);
        let sources = plausible::Sources {
            file: &file,
            builtin: cfg.robot.builtin.filter(|_| !given),
            lpob_flag: overrides.lpob_threshold.is_some(),
            impact_flag: overrides.impact_threshold.is_some(),
            payload_flag: overrides.payload.is_some(),
            file_limits: cfg.limits.is_some(),
        };
        let payload = overrides.payload.or(cfg.payload).map(|p| p.mass);
        let d = Self {
            model,
            limits: match &cfg.limits {
                Some(l) => arm.limits.with_joint_limits(l),
                None => arm.limits,
            }
            .with_stuck(cfg.stuck.unwrap_or_default()),
            ripple: cfg.ripple,
            spread: cfg.model_spread,
            friction: overrides.friction.unwrap_or(cfg.friction),
            dt: Some(cfg.dt),
            filters: cfg.filters,
            supervisor,
            startup: cfg.startup,
            map,
            file: Some(cfg),
        };
        d.check_plausible(&sources, payload)?;
        Ok(d)
    }

    /// A detector without a settings file: the arm, uniform thresholds N1 and N2 (N·m), the
    /// paper's filters, friction `friction` (none if `None`) and the log layout `map`.
    pub fn uncalibrated(
        arm: Arm,
        lpob_threshold: f64,
        impact_threshold: f64,
        friction: Option<SmoothStribeck<f64, 6>>,
        mut map: ColumnMap<6>,
    ) -> Self {
        map.bag.joints.clone_from(&arm.joint_names);
        Self {
            model: arm.model,
            limits: arm.limits,
            ripple: None,
            spread: None,
            friction: friction.unwrap_or_else(|| SmoothStribeck::none(FRICTION_SIGN_SCALE)),
            dt: None,
            filters: FilterSection::default(),
            supervisor: SupervisorOptions::new(
                SVector::repeat(lpob_threshold),
                SVector::repeat(impact_threshold),
            ),
            startup: None,
            map,
            file: None,
        }
    }
}

impl<const N: usize> Detector<N> {
    /// The settings file this detector was resolved from (before the overrides), if any.
    pub fn file(&self) -> Option<&DetectorFile> {
        self.file.as_ref()
    }

    /// A run of this detector at sample period `dt` s: its monitor, with the layout's
    /// channel correction and torque delay and the grid's tolerance. The monitor's clock
    /// starts at the first sample stepped.
    ///
    /// # Errors
    /// As [`Detector::monitor`].
    pub fn session(&self, dt: f64) -> Result<Session<N>, DetectorError> {
        Ok(Session::new(
            self.monitor(dt)?,
            ChannelCorrection::of(&self.map),
            dt,
            self.map.dt_tolerance,
        ))
    }

    /// The paper's monitor of this detector at sample period `dt` (LPOB + BPOB + supervisor,
    /// with the impact band, the arm's sample limits, the torque channel's low-pass and the
    /// start-up correction as set). It steps samples already corrected: a [`Session`] owns
    /// one and corrects what it is given.
    ///
    /// # Errors
    /// [`DetectorError::Filter`] if a filter frequency does not fit `dt`; a bad setting.
    pub fn monitor(&self, dt: f64) -> Result<Monitor<N>, DetectorError> {
        let filter = |key: &'static str| {
            move |e: &dyn std::fmt::Display| DetectorError::Filter {
                key,
                message: e.to_string(),
            }
        };
        let l = LowPass1::from_cutoff_hz(self.filters.lpob_hz, dt)
            .map_err(|e| filter("filters.lpob_hz")(&e))?;
        let b = BandPass2::from_band_hz(self.filters.bpob_low_hz, self.filters.bpob_high_hz, dt)
            .map_err(|e| filter("filters.bpob")(&e))?;
        let m = CollisionMonitor::new(
            RippleDynamics::new(
                // The spread costs a kinematics pass per pose step: only where N1 uses it.
                match self.spread {
                    Some(s)
                        if self
                            .supervisor
                            .lpob_envelope
                            .spread
                            .iter()
                            .any(|u| *u > 0.0) =>
                    {
                        ChainDynamics::new(self.model).with_rest_spread(s)
                    }
                    _ => ChainDynamics::new(self.model),
                },
                self.ripple,
            ),
            self.friction,
            l,
            b,
            ObserverOptions::new(dt),
            self.supervisor,
        )?
        .with_impact_band_hz(self.filters.impact_band_hz)?
        .with_sample_limits(self.limits)?
        .with_torque_lowpass(self.map.torque_lowpass)?;
        Ok(match self.startup {
            Some(o) => m.with_startup_correction(o)?,
            None => m,
        })
    }
}

/// The arm a detector file names: its built-in arm, or its URDF read from disk.
fn file_arm(cfg: &DetectorFile, file: &Path) -> Result<Arm, DetectorError> {
    match (&cfg.robot.builtin, &cfg.robot.urdf) {
        (Some(b), _) => Ok(Arm::builtin(*b)),
        (None, Some(u)) => urdf_arm(u),
        (None, None) => Err(DetectorError::NoRobot { file: file.into() }),
    }
}

/// The arm a URDF file describes (its `<robot name>` and model); errors name the file.
///
/// # Errors
/// [`DetectorError::Urdf`] for an unreadable or unusable URDF.
pub fn urdf_arm(path: &Path) -> Result<Arm, DetectorError> {
    let error = |source: robots::UrdfError| DetectorError::Urdf {
        file: path.into(),
        source,
    };
    let spec = robots::model::urdf::read_urdf_file(path).map_err(error)?;
    Arm::from_spec(&spec).map_err(error)
}
