//! The PNG plot of a run as a sink: the traces kept as an envelope while the run steps, the
//! figure drawn with its episodes when it ends, written whole or not at all.

use std::path::PathBuf;

use nalgebra::SVector;
use observer_core::MonitorOutput;

use super::{output, LogReplay, ReportError, Sink};
use crate::log::Sample;
use crate::plot::Envelope;

/// `DIR/NAME.png`, drawn at the end of the run.
#[derive(Debug)]
pub struct PlotFile {
    dir: PathBuf,
    name: String,
    envelope: Envelope,
}

impl PlotFile {
    /// The plot `dir/name.png`, titled `name`.
    pub fn new(dir: impl Into<PathBuf>, name: impl Into<String>) -> Self {
        Self {
            dir: dir.into(),
            name: name.into(),
            envelope: Envelope::new(),
        }
    }
}

impl Sink<6> for PlotFile {
    fn sample(
        &mut self,
        s: &Sample<6>,
        o: &MonitorOutput<f64, 6>,
        truth: Option<&SVector<f64, 6>>,
    ) -> Result<(), ReportError> {
        let unknown = [f64::NAN; 6];
        self.envelope.push_with_truth(
            s.t,
            &o.lpob.into(),
            &o.impact.into(),
            &o.lpob_thresholds.into(),
            &truth.map_or(unknown, |v| (*v).into()),
        );
        Ok(())
    }

    fn finish(&mut self, run: &LogReplay<6>) -> Result<(), ReportError> {
        let Self {
            dir,
            name,
            envelope,
        } = self;
        output::write_png_atomic(dir, name, |p| {
            crate::plot::plot(p, name, envelope, &run.episodes)
        })
    }
}
