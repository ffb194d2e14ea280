//! What one run gave, as a sink collects it: the samples stepped, the period, the episodes,
//! the repairs of its input and the samples the monitor rejected. Every replay collects one,
//! hands it to the other sinks at the end, and returns it.

use observer_core::{Episode, MonitorOutput};

use super::{Rejected, ReportError, Sink};
use crate::log::{Repairs, Sample};

/// What one log (or one stream, or one log's arrays) gave.
#[derive(Clone, Debug)]
pub struct LogReplay<const N: usize = 6> {
    /// Samples replayed.
    pub samples: usize,
    /// The sample period, s.
    pub dt: f64,
    /// Every episode in time order (one still open at the end is closed there).
    pub episodes: Vec<Episode<f64, N>>,
    /// What was repaired in the input: by the log reader for a file, by the session for
    /// arrays and streams (gaps filled, repeats dropped).
    pub repairs: Repairs,
    /// The input samples the monitor rejected.
    pub rejected: Rejected,
}

impl<const N: usize> LogReplay<N> {
    /// Nothing yet, at period `dt` s.
    pub fn new(dt: f64) -> Self {
        Self {
            samples: 0,
            dt,
            episodes: Vec::new(),
            repairs: Repairs::default(),
            rejected: Rejected::default(),
        }
    }
}

impl<const N: usize> Sink<N> for LogReplay<N> {
    fn sample(
        &mut self,
        _s: &Sample<N>,
        o: &MonitorOutput<f64, N>,
        _truth: Option<&nalgebra::SVector<f64, N>>,
    ) -> Result<(), ReportError> {
        self.samples += 1;
        self.rejected.record(o.t, o.fault);
        Ok(())
    }

    fn episode(&mut self, e: &Episode<f64, N>) -> Result<(), ReportError> {
        self.episodes.push(*e);
        Ok(())
    }
}
