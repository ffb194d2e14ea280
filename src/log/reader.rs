//! The streaming reader: rows, put back in time order, on the sample grid, with velocities,
//! then (optionally) resampled, as an iterator of samples that stops at the first error
//! (returned as the last item). What was repaired on the way is in [`LogReader::faults`].

use std::path::Path;

use super::error::LogError;
use super::layout::ColumnMap;
use super::ordered::Ordered;
use super::repairs::Repairs;
use super::resample::Resampler;
use super::rows::Rows;
use super::timeline::Timeline;
use super::velocity::Velocities;
use super::Sample;
use super::TorqueDelay;

/// A streaming reader of an `N`-joint log: an iterator of samples that stops at the first
/// error (returned as the last item). Memory stays flat in the log's length.
pub struct LogReader<const N: usize> {
    rows: Rows<N>,
    ordered: Ordered<N>,
    timeline: Timeline<N>,
    velocities: Velocities<N>,
    repairs: Repairs,
    resampler: Option<Resampler<N>>,
    /// The torque delay, s, and the samples held to apply it.
    delay: Option<TorqueDelay<N>>,
    done: bool,
    count: usize,
}

impl<const N: usize> LogReader<N> {
    /// Opens `path` with the column layout `map`.
    ///
    /// # Errors
    /// [`LogError`] for an unreadable file, a header without the needed columns, duplicate
    /// columns, columns for more joints than the arm has, or a bad motor model.
    pub fn open(path: &Path, map: &ColumnMap<N>) -> Result<Self, LogError> {
        Ok(Self {
            rows: Rows::open(path, map)?,
            ordered: Ordered::new(map.reorder_window),
            timeline: Timeline::new(map.resample.is_none(), map.dt_tolerance),
            velocities: Velocities::new(),
            repairs: Repairs::default(),
            resampler: map.resample.map(Resampler::new),
            delay: (map.torque_delay > 0.0).then(|| TorqueDelay::new(map.torque_delay, None)),
            done: false,
            count: 0,
        })
    }

    /// The sample period, once two samples have been read (the resampling period when
    /// resampling).
    pub fn dt(&self) -> Option<f64> {
        match &self.resampler {
            Some(r) if self.count > 0 => Some(r.period),
            _ => self.timeline.dt,
        }
    }

    /// What was repaired so far: reordered, repeated and off-grid rows, and gaps.
    pub fn repairs(&self) -> &Repairs {
        &self.repairs
    }

    /// Samples returned so far.
    pub fn samples_read(&self) -> usize {
        self.count
    }

    /// The next sample with the torque of `delay` later (the state's own torque).
    fn next_sample(&mut self) -> Result<Option<Sample<N>>, LogError> {
        if self.delay.is_none() {
            return self.next_undelayed();
        }
        loop {
            let dt = self.dt();
            if let Some(s) = self.delay.as_mut().and_then(|d| d.pop(dt)) {
                return Ok(Some(s));
            }
            match self.next_undelayed()? {
                Some(s) => {
                    if let Some(d) = self.delay.as_mut() {
                        d.push(s);
                    }
                }
                // The last samples' torque was never logged: they end the log.
                None => return Ok(None),
            }
        }
    }

    fn next_undelayed(&mut self) -> Result<Option<Sample<N>>, LogError> {
        let Self {
            rows,
            ordered,
            timeline,
            velocities,
            resampler,
            repairs,
            ..
        } = self;
        match resampler {
            Some(r) => {
                let s = r.next(|| velocities.next(timeline, ordered, rows, repairs));
                if let Some(gap) = r.gap.take() {
                    repairs.add_gap(gap);
                }
                s
            }
            None => Ok(velocities
                .next(timeline, ordered, rows, repairs)?
                .map(|(s, _)| s)),
        }
    }
}

impl<const N: usize> Iterator for LogReader<N> {
    type Item = Result<Sample<N>, LogError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        match self.next_sample() {
            Ok(Some(s)) => {
                self.count += 1;
                Some(Ok(s))
            }
            Ok(None) => {
                self.done = true;
                if let Some(why) = self.rows.truncated() {
                    self.repairs.truncated = Some(why.clone());
                }
                (self.count < 2).then(|| {
                    Err(LogError::TooShort {
                        file: self.rows.file.clone(),
                        found: self.count,
                        needed: 2,
                        duplicates: self.repairs.duplicates,
                    })
                })
            }
            Err(e) => {
                self.done = true;
                Some(Err(e))
            }
        }
    }
}

/// Reads a whole `t,q..,qd..,tau..` log of an `N`-joint arm (for tests and small logs; the
/// command-line tools stream with [`LogReader`]).
///
/// # Errors
/// [`LogError`] naming the file, line and column.
pub fn read_log<const N: usize>(path: &Path) -> Result<Vec<Sample<N>>, LogError> {
    read_log_with(path, &ColumnMap::csv())
}

/// As [`read_log`] with another column layout.
///
/// # Errors
/// [`LogError`] naming the file, line and column.
pub fn read_log_with<const N: usize>(
    path: &Path,
    map: &ColumnMap<N>,
) -> Result<Vec<Sample<N>>, LogError> {
    LogReader::<N>::open(path, map)?.collect()
}
