//! What stops a calibration: one line naming the file, the line and the value where it applies.

use std::path::PathBuf;

use crate::log::LogError;
use crate::settings::SettingsError;
use crate::workflow::WorkflowError;

/// Why [`calibrate`](super::calibrate) or [`CalibrationInputs::read`](super::CalibrationInputs::read)
/// could not give a detector.
#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    /// A log or labels file that cannot be read.
    #[error(transparent)]
    Log(#[from] LogError),
    /// A settings file (friction, input layout) that cannot be read, or a result that fails
    /// the file's own checks.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// The fits and the threshold rule.
    #[error(transparent)]
    Workflow(#[from] WorkflowError),
    /// The input layout cannot map these logs.
    #[error("input: {0}")]
    Layout(String),
    /// Push logs and labels files that do not pair up.
    #[error("{push} --push logs but {labels} --labels files: give one labels file per push log")]
    Unpaired {
        /// Push logs given.
        push: usize,
        /// Labels files given.
        labels: usize,
    },
    /// No log at all.
    #[error("calibrate needs at least one log (--free, or --push with its --labels)")]
    NoLogs,
    /// A log too short to have a sample period.
    #[error("{}: {samples} valid sample(s): a calibration log needs at least 2 (a few minutes of motion are enough)", path.display())]
    TooShort {
        /// The log.
        path: PathBuf,
        /// Its samples.
        samples: usize,
    },
    /// The logs hold more samples than the calibration keeps in memory.
    #[error("{}: the calibration logs hold more than {limit} samples, the most calibrate reads (--max-samples; it keeps them in memory, about 480 bytes a sample); a few minutes of motion are enough: give shorter logs", path.display())]
    TooManySamples {
        /// The log that went past it.
        path: PathBuf,
        /// The bound.
        limit: usize,
    },
    /// Logs of different rates.
    #[error("{}: sample period {period} s differs from the first log's {first} s; calibrate logs of one rate", path.display())]
    Period {
        /// The log.
        path: PathBuf,
        /// Its period, s.
        period: f64,
        /// The first log's, s.
        first: f64,
    },
    /// `ripple_gear_ratio` that is not one non-zero number per joint.
    #[error("--ripple-gear-ratio: expected {joints} non-zero numbers separated by commas, got {given:?}")]
    RippleGearRatio {
        /// The arm's joints.
        joints: usize,
        /// What was given.
        given: Vec<f64>,
    },
    /// A label over a window that shows no push.
    #[error("{}: line {line}: the label {t_start}…{t_end} s shows no push in {}: {why}; correct its times, or remove it", labels.display(), log.display())]
    NoPush {
        /// The labels file.
        labels: PathBuf,
        /// Its line, 1-based (the header is line 1).
        line: usize,
        /// The label's start, s.
        t_start: f64,
        /// Its end, s.
        t_end: f64,
        /// The push log.
        log: PathBuf,
        /// What the window shows instead.
        why: String,
    },
}
