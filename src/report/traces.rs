//! The sink a command hands to the monitor: every sample's output goes to the residual CSV and
//! the plot's envelope, and the closed episodes and faults are kept, in one pass over the log.

use nalgebra::SVector;
use observer_core::{Episode, MonitorOutput};

use super::{ReportError, ResidualCsv};
use crate::log::Sample;
use crate::plot::Envelope;

/// What one replay leaves for the report.
#[derive(Debug, Default)]
pub struct Traces {
    csv: Option<ResidualCsv>,
    /// The plot's traces, if a plot is wanted.
    pub envelope: Option<Envelope>,
    /// The episodes closed so far, in order.
    pub episodes: Vec<Episode<f64, 6>>,
    /// Rejected input samples.
    pub faults: usize,
    /// The rejected samples for the report: count, bridged, the first ones with their times.
    pub rejected: super::Rejected,
    /// Samples seen.
    pub samples: usize,
}

impl Traces {
    /// A sink writing `csv` (if given) and keeping an envelope for a plot if `plot`.
    pub fn new(csv: Option<ResidualCsv>, plot: bool) -> Self {
        Self {
            csv,
            envelope: plot.then(Envelope::new),
            episodes: Vec::new(),
            faults: 0,
            rejected: super::Rejected::default(),
            samples: 0,
        }
    }

    /// One sample with its output, and the true external torque where it is known.
    ///
    /// # Errors
    /// [`ReportError`] if the CSV row cannot be written.
    pub fn push(
        &mut self,
        s: &Sample<6>,
        o: &MonitorOutput<f64, 6>,
        truth: Option<&SVector<f64, 6>>,
    ) -> Result<(), ReportError> {
        self.samples += 1;
        self.faults += usize::from(o.fault.is_some());
        self.rejected.record(o.t, o.fault);
        if let Some(e) = o.closed {
            self.episodes.push(e);
        }
        if let Some(env) = self.envelope.as_mut() {
            let unknown = [f64::NAN; 6];
            env.push_with_truth(
                s.t,
                &o.lpob.into(),
                &o.impact.into(),
                &o.lpob_thresholds.into(),
                &truth.map_or(unknown, |v| (*v).into()),
            );
        }
        match self.csv.as_mut() {
            Some(csv) => csv.push(s, o, truth),
            None => Ok(()),
        }
    }

    /// Ends the replay: the episode still open (from the monitor's `finish`) is kept, and the
    /// CSV is renamed into place.
    ///
    /// # Errors
    /// [`ReportError`] if the CSV cannot be completed.
    pub fn finish(&mut self, open: Option<Episode<f64, 6>>) -> Result<(), ReportError> {
        self.episodes.extend(open);
        match self.csv.take() {
            Some(csv) => csv.persist(),
            None => Ok(()),
        }
    }
}
