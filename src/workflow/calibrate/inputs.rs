//! What a calibration runs on: the arm, the logs' layout, the logs with their labels, and the
//! friction from sweeps if there are any; read from files as every front end gives them.

use std::path::{Path, PathBuf};

use robots::model::friction::SmoothStribeck;

use super::CalibrateError;
use crate::log::{check_labels, read_labels, ColumnMap, Label, LogReader, Repairs, Sample};
use crate::settings::{Arm, FrictionFile, InputSection, RobotSection};
use crate::workflow::FRICTION_SIGN_SCALE;

/// Samples a calibration holds at most, over all its logs. It keeps them in memory (the fits
/// pass over them several times): 152 bytes a sample of 6 joints, and the thresholds'
/// envelope fit 6 × 56 more, about 480 at the peak (1.72 GB measured on a one-hour log at
/// 1 kHz), so this bound is about 1.9 GB — 66 minutes at 1 kHz, 11 hours at 100 Hz, where a
/// calibration needs a minute.
pub const MAX_CALIBRATION_SAMPLES: usize = 4_000_000;

/// One log of a calibration.
#[derive(Clone, Debug)]
pub struct CalibrationLog {
    /// Where it came from (its name in the report and in `[calibration] logs`).
    pub path: PathBuf,
    /// Its samples, as the reader gives them.
    pub samples: Vec<Sample<6>>,
    /// Its labelled pushes and the file they came from; `None`: a collision-free log.
    pub labels: Option<(PathBuf, Vec<Label>)>,
    /// What the reader repaired in it.
    pub repairs: Repairs,
}

impl CalibrationLog {
    /// The log's labels (none for a collision-free log).
    pub fn labels(&self) -> &[Label] {
        self.labels.as_ref().map_or(&[], |(_, l)| l.as_slice())
    }
}

/// Everything [`calibrate`](super::calibrate) needs besides its options.
#[derive(Clone, Debug)]
pub struct CalibrationInputs {
    /// The arm (its model as given, rated limits and joint names).
    pub arm: Arm,
    /// How the written file names the arm.
    pub robot: RobotSection,
    /// The layout the logs were read with, carried on to `observe`.
    pub input: InputSection,
    /// Friction from `identify-friction` (sweeps); `None`: identified from the logs.
    pub friction: Option<SmoothStribeck<f64, 6>>,
    /// The collision-free logs first, then the push logs.
    pub logs: Vec<CalibrationLog>,
    /// The file the detector is for: its checks name it (`detector.toml` by default).
    pub destination: PathBuf,
}

impl CalibrationInputs {
    /// Reads the collision-free logs `free`, the push logs `push` with their `labels` (one file
    /// each, in order) and the `friction` file, with the layout `input`, holding at most
    /// `max_samples` samples over all of them.
    ///
    /// # Errors
    /// [`CalibrateError`]: a log, labels or friction file that cannot be read (named, with its
    /// line), unpaired labels, a layout that cannot map the logs, logs past `max_samples`.
    pub fn read(
        arm: Arm,
        robot: RobotSection,
        input: InputSection,
        free: &[PathBuf],
        push: &[PathBuf],
        labels: &[PathBuf],
        friction: Option<&Path>,
        max_samples: usize,
    ) -> Result<Self, CalibrateError> {
        if push.len() != labels.len() {
            return Err(CalibrateError::Unpaired {
                push: push.len(),
                labels: labels.len(),
            });
        }
        let mut map = input.column_map().map_err(CalibrateError::Layout)?;
        map.bag.joints.clone_from(&arm.joint_names);
        let friction = friction
            .map(|p| FrictionFile::read(p).map(|f| f.model(FRICTION_SIGN_SCALE)))
            .transpose()?;
        let mut logs = Vec::new();
        let mut budget = max_samples;
        for p in free {
            let (samples, repairs) = read_all(p, &map, &mut budget, max_samples)?;
            logs.push(CalibrationLog {
                path: p.clone(),
                samples,
                labels: None,
                repairs,
            });
        }
        for (p, l) in push.iter().zip(labels) {
            let found = read_labels(l)?;
            let (samples, repairs) = read_all(p, &map, &mut budget, max_samples)?;
            if let (Some(a), Some(b)) = (samples.first(), samples.last()) {
                check_labels(l, &found, (a.t, b.t), 6)?;
            }
            logs.push(CalibrationLog {
                path: p.clone(),
                samples,
                labels: Some((l.clone(), found)),
                repairs,
            });
        }
        Ok(Self {
            arm,
            robot,
            input,
            friction,
            logs,
            destination: PathBuf::from("detector.toml"),
        })
    }

    /// The logs' common sample period, s.
    ///
    /// # Errors
    /// No log, a log of fewer than 2 samples, or logs of different rates (named).
    pub fn period(&self) -> Result<f64, CalibrateError> {
        let first = self.logs.first().ok_or(CalibrateError::NoLogs)?;
        let period = |l: &CalibrationLog| match l.samples.as_slice() {
            [a, b, ..] => Ok(b.t - a.t),
            s => Err(CalibrateError::TooShort {
                path: l.path.clone(),
                samples: s.len(),
            }),
        };
        let dt = period(first)?;
        for l in &self.logs {
            let d = period(l)?;
            if (d - dt).abs() > 0.01 * dt {
                return Err(CalibrateError::Period {
                    path: l.path.clone(),
                    period: d,
                    first: dt,
                });
            }
        }
        Ok(dt)
    }
}

/// A whole log, and what the reader repaired in it; `budget` is what is left of `limit`, and a
/// log that would go past it is an error, read no further.
fn read_all(
    path: &Path,
    map: &ColumnMap<6>,
    budget: &mut usize,
    limit: usize,
) -> Result<(Vec<Sample<6>>, Repairs), CalibrateError> {
    let mut reader = LogReader::<6>::open(path, map)?;
    let mut log = Vec::new();
    for s in reader.by_ref() {
        if log.len() == *budget {
            return Err(CalibrateError::TooManySamples {
                path: path.into(),
                limit,
            });
        }
        log.push(s?);
    }
    *budget -= log.len();
    Ok((log, reader.repairs().clone()))
}
