//! A detector over one log file or one log's arrays, through one [`Session`](super::Session): episodes, the
//! repairs and the rejected samples, in one pass.

use std::path::{Path, PathBuf};

use super::stream_log;
use super::{Detector, DetectorError, Session};
use crate::log::{LogReader, Sample};
use crate::report::{LogReplay, Sink};

impl<const N: usize> Detector<N> {
    /// The sample period of a log whose first two sample times are `t0` and `t1` (`None`:
    /// one sample), checked against the calibration's.
    fn period(&self, file: &Path, t0: f64, t1: Option<f64>) -> Result<f64, DetectorError> {
        let dt = match (t1, self.dt) {
            (Some(t1), _) => t1 - t0,
            (None, Some(d)) => d,
            (None, None) => 1e-3,
        };
        if let Some(calibrated) = self.dt {
            if !((dt - calibrated).abs() <= 0.01 * calibrated) {
                return Err(DetectorError::Period {
                    file: file.into(),
                    dt,
                    calibrated,
                });
            }
        }
        Ok(dt)
    }

    /// Replays the log at `path` (read with this detector's layout, repaired as
    /// [`crate::log`] says) and hands every sample with its output to `sink`; with
    /// `read_ahead` the log is parsed on a thread of its own. Stops at the first error of
    /// the log or the sink.
    ///
    /// # Errors
    /// [`DetectorError`] for an unreadable log or one at another period than calibrated, or
    /// the sink's error.
    pub fn replay_file(
        &self,
        path: &Path,
        read_ahead: bool,
        sink: &mut impl Sink<N>,
    ) -> Result<LogReplay<N>, DetectorError> {
        let mut reader = LogReader::<N>::open(path, &self.map)?;
        // The first sample alone does not give the period: read two, then build the monitor.
        let first = reader
            .next()
            .ok_or_else(|| DetectorError::NoSamples { file: path.into() })??;
        let second = reader.next().transpose()?;
        let dt = self.period(path, first.t, second.as_ref().map(|s| s.t))?;
        let mut session = self.session(dt)?;
        let mut summary = LogReplay::new(dt);
        let head: Vec<_> = std::iter::once(first).chain(second).collect();
        summary.repairs = stream_log(
            &mut session,
            &head,
            reader,
            read_ahead,
            &mut (&mut summary, &mut *sink),
        )?;
        end(&mut session, summary, sink)
    }

    /// Replays samples already in memory (one log's, in SI units, in time order on one
    /// grid: a step that is not a whole number of periods is an error) through one
    /// [`Session`](super::Session), and hands every stepped sample with its output to `sink`. The session
    /// corrects them as a reader corrects a file's (q's sign and offset, the torque's gain and
    /// delay), so `sink` sees the corrected samples; with a delay, the last states (whose
    /// torque came after the end) and those whose torque fell in a gap are not stepped. A gap
    /// of up to [`MAX_GAP_PERIODS`](crate::log::MAX_GAP_PERIODS) periods is filled as in a
    /// file (`repairs` counts it), and a longer one restarts the observers.
    ///
    /// # Errors
    /// [`DetectorError::Arrays`] for times that are not finite, not increasing or off the
    /// grid, or for arrays no longer than the torque delay (no state has its torque);
    /// [`DetectorError::Period`] at another period than calibrated.
    pub fn replay_samples(
        &self,
        samples: &[Sample<N>],
        sink: &mut impl Sink<N>,
    ) -> Result<LogReplay<N>, DetectorError> {
        let arrays = PathBuf::from("arrays");
        let Some(first) = samples.first() else {
            return Err(DetectorError::NoSamples { file: arrays });
        };
        let dt = self.period(&arrays, first.t, samples.get(1).map(|s| s.t))?;
        check_grid(samples, dt, self.map.dt_tolerance)?;
        let mut session = self.session(dt)?;
        let mut summary = LogReplay::new(dt);
        session.step_block(samples, &mut (&mut summary, &mut *sink))?;
        if summary.samples == 0 {
            return Err(DetectorError::Arrays(format!(
                "arrays: {} samples, none with its torque: [input] torque_delay = {} s is {} periods",
                samples.len(),
                self.map.torque_delay,
                crate::log::ChannelCorrection::of(&self.map).delay_periods(dt)
            )));
        }
        summary.repairs = session.repairs().clone();
        end(&mut session, summary, sink)
    }
}

/// The end of a replay: the episode still open closed and handed on, the summary to `sink`.
fn end<const N: usize>(
    session: &mut Session<N>,
    mut summary: LogReplay<N>,
    sink: &mut impl Sink<N>,
) -> Result<LogReplay<N>, DetectorError> {
    if let Some(e) = session.finish() {
        summary.episodes.push(e);
        sink.episode(&e)?;
    }
    sink.finish(&summary)?;
    Ok(summary)
}

/// Every time finite and increasing, each step a whole number of periods `dt` within
/// `tolerance` (relative): what a log reader guarantees of a file's samples.
fn check_grid<const N: usize>(
    samples: &[Sample<N>],
    dt: f64,
    tolerance: f64,
) -> Result<(), DetectorError> {
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(DetectorError::Arrays(format!(
            "t[1] - t[0] = {dt} s: the sample period must be positive and finite"
        )));
    }
    for (k, w) in samples.windows(2).enumerate() {
        let step = w[1].t - w[0].t;
        let periods = (step / dt).round();
        if !(step > 0.0 && periods >= 1.0 && (step - periods * dt).abs() <= tolerance * dt) {
            return Err(DetectorError::Arrays(format!(
                "t[{}] = {} s after t[{k}] = {} s: expected a time after it by a whole number of periods of {dt} s",
                k + 1,
                w[1].t,
                w[0].t
            )));
        }
    }
    Ok(())
}
