//! Why a detector could not be resolved or run: one line, naming the file and the setting.

use std::path::PathBuf;

/// Why a detector could not be resolved from its settings, or a log or arrays replayed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DetectorError {
    /// The settings file is unreadable or invalid.
    #[error(transparent)]
    Settings(#[from] crate::settings::SettingsError),
    /// The settings name no arm.
    #[error("{file}: config has no robot")]
    NoRobot {
        /// The settings file.
        file: PathBuf,
    },
    /// The URDF cannot be read or is not a 6-joint serial arm.
    #[error("{file}: {source}")]
    Urdf {
        /// The URDF file.
        file: PathBuf,
        /// Why.
        source: robots::UrdfError,
    },
    /// The settings were calibrated on another arm than this run's.
    #[error("{file}: calibrated on the arm `{recorded}` (parameters {recorded_fingerprint}), but this run's arm is `{this}` (parameters {this_fingerprint}): calibrate this arm, or run without --robot/--urdf")]
    ArmMismatch {
        /// The settings file.
        file: PathBuf,
        /// The calibrated arm's name.
        recorded: String,
        /// Its parameters' fingerprint.
        recorded_fingerprint: String,
        /// This run's arm.
        this: String,
        /// Its fingerprint.
        this_fingerprint: String,
    },
    /// A setting is finite but outside its physical range on this arm.
    #[error("{file}: {key} = {}: expected {expected}", observer_core::validate::Shown(*.value))]
    Implausible {
        /// The settings file.
        file: PathBuf,
        /// The key (or the flag that set it).
        key: String,
        /// Its value.
        value: f64,
        /// The range.
        expected: String,
    },
    /// A payload is not physical.
    #[error("--payload: {0}")]
    Payload(observer_core::ConfigError),
    /// The log layout is inconsistent.
    #[error("input: {0}")]
    Input(String),
    /// A filter frequency does not fit the sample period.
    #[error("{key}: {message}")]
    Filter {
        /// `filters.lpob_hz` or `filters.bpob`.
        key: &'static str,
        /// Why.
        message: String,
    },
    /// A monitor setting was refused.
    #[error(transparent)]
    Config(#[from] observer_core::ConfigError),
    /// A report could not be written.
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
    /// A log could not be read.
    #[error(transparent)]
    Log(#[from] crate::log::LogError),
    /// More than [`super::MAX_BEYOND_LIMITS`] of a log's samples were beyond the joint limits:
    /// the limits are below what this arm reaches (or the log's units are not the settings').
    #[error("{log}: {beyond} of {samples} samples beyond the joint limits{first}: over {} %, the limits ([limits], or 3 × the arm's rating) are below this arm's range, or the log is not in rad, rad/s, N·m; raise them, or calibrate on this arm's logs", 100.0 * super::MAX_BEYOND_LIMITS)]
    BeyondLimits {
        /// The log's name.
        log: String,
        /// Samples beyond the limits.
        beyond: usize,
        /// Samples replayed.
        samples: usize,
        /// The first such value, as ` (the first: …)`, or empty.
        first: String,
    },
    /// A log has no samples.
    #[error("{file}: no samples")]
    NoSamples {
        /// The log.
        file: PathBuf,
    },
    /// A log's period is not the calibration's.
    #[error("{file}: sample period {dt} s, but the detector was calibrated at {calibrated} s")]
    Period {
        /// The log (or `arrays` for arrays).
        file: PathBuf,
        /// Its period, s.
        dt: f64,
        /// The calibration's, s.
        calibrated: f64,
    },
    /// A sample's time is not finite (the sample is dropped).
    #[error("t = {t} s{}: a sample's time must be finite", .last.map_or(String::new(), |l| format!(" after t = {l} s")))]
    SampleTime {
        /// Its time.
        t: f64,
        /// The last sample's time admitted before it, if any.
        last: Option<f64>,
    },
    /// Arrays handed to a replay are not samples of one log.
    #[error("{0}")]
    Arrays(String),
}
