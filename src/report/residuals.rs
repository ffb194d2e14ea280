//! The residual CSV of `observe --out` and `simulate`: per sample the time, the LPOB, BPOB and
//! impact-band residuals, the N1 in force and the priority, and, for a simulation, the true
//! external torque. Written to a temporary file beside the target and renamed by
//! [`ResidualCsv::persist`], so an interrupted run never leaves a CSV that looks complete.

use std::fmt::Write as _;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use observer_core::{MonitorOutput, Priority};

use super::ReportError;
use crate::log::Sample;

/// Joints of the arms the commands run.
const N: usize = 6;

/// The writer of one residual CSV.
pub struct ResidualCsv {
    path: PathBuf,
    /// `None` once persisted.
    writer: Option<csv::Writer<BufWriter<tempfile::NamedTempFile>>>,
    with_truth: bool,
    /// One reused buffer for every cell: no allocation per sample.
    cell: String,
}

/// The priority as the CSV spells it.
fn priority_name(p: Priority) -> &'static str {
    match p {
        Priority::Normal => "normal",
        Priority::Contact => "contact",
        Priority::Collision => "collision",
    }
}

impl ResidualCsv {
    /// Starts `path` (written on [`persist`](Self::persist)); `with_truth` adds the
    /// `tau_ext1..6` columns of a simulation.
    ///
    /// # Errors
    /// [`ReportError::Io`] if the temporary file cannot be created or the header written.
    pub fn create(path: &Path, with_truth: bool) -> Result<Self, ReportError> {
        let dir = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let io = |e: std::io::Error| ReportError::io(path, e);
        let name = path
            .file_name()
            .map_or_else(|| "residuals".into(), |n| n.to_string_lossy().into_owned());
        let tmp = super::output::temporary_in(dir, &name, "").map_err(io)?;
        let mut writer = csv::Writer::from_writer(BufWriter::new(tmp));
        let mut header = vec!["t".to_string()];
        for p in ["lpob", "bpob", "impact", "n1"] {
            header.extend((1..=N).map(|j| format!("{p}{j}")));
        }
        header.push("priority".into());
        if with_truth {
            header.extend((1..=N).map(|j| format!("tau_ext{j}")));
        }
        writer
            .write_record(&header)
            .map_err(|e| ReportError::csv(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            writer: Some(writer),
            with_truth,
            cell: String::with_capacity(32),
        })
    }

    /// One sample and its output (and the true external torque, for a simulation).
    ///
    /// # Errors
    /// [`ReportError`] if the row cannot be written.
    pub fn push(
        &mut self,
        s: &Sample<N>,
        o: &MonitorOutput<f64, N>,
        truth: Option<&nalgebra::SVector<f64, N>>,
    ) -> Result<(), ReportError> {
        let Self {
            path,
            writer,
            with_truth,
            cell,
        } = self;
        let Some(writer) = writer.as_mut() else {
            return Ok(());
        };
        let csv = |e| ReportError::csv(path, e);
        let mut field = |w: &mut csv::Writer<_>, args: std::fmt::Arguments| {
            cell.clear();
            let _ = cell.write_fmt(args);
            w.write_field(cell.as_bytes())
        };
        field(writer, format_args!("{}", s.t)).map_err(csv)?;
        for v in [&o.lpob, &o.bpob, &o.impact, &o.lpob_thresholds] {
            for x in v.iter() {
                field(writer, format_args!("{x:.5}")).map_err(csv)?;
            }
        }
        writer.write_field(priority_name(o.priority)).map_err(csv)?;
        if *with_truth {
            let unknown = nalgebra::SVector::repeat(f64::NAN);
            for x in truth.unwrap_or(&unknown).iter() {
                field(writer, format_args!("{x:.5}")).map_err(csv)?;
            }
        }
        writer.write_record(None::<&[u8]>).map_err(csv)
    }

    /// Flushes the rows and renames the file to its path (once: later rows are not written).
    ///
    /// # Errors
    /// [`ReportError::Io`] if the data cannot be written or the file renamed.
    pub fn persist(&mut self) -> Result<(), ReportError> {
        let Some(writer) = self.writer.take() else {
            return Ok(());
        };
        let path = &self.path;
        let buffered = writer
            .into_inner()
            .map_err(|e| ReportError::io(path, e.into_error()))?;
        let tmp = buffered
            .into_inner()
            .map_err(|e| ReportError::io(path, e.into_error()))?;
        tmp.as_file()
            .sync_all()
            .map_err(|e| ReportError::io(path, e))?;
        tmp.persist(path)
            .map_err(|e| ReportError::io(path, e.error))?;
        Ok(())
    }

    /// The file it will be renamed to.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl super::Sink<N> for ResidualCsv {
    fn sample(
        &mut self,
        s: &Sample<N>,
        o: &MonitorOutput<f64, N>,
        truth: Option<&nalgebra::SVector<f64, N>>,
    ) -> Result<(), ReportError> {
        self.push(s, o, truth)
    }

    fn finish(&mut self, _run: &super::LogReplay<N>) -> Result<(), ReportError> {
        self.persist()
    }
}

impl std::fmt::Debug for ResidualCsv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ResidualCsv")
            .field("path", &self.path)
            .field("with_truth", &self.with_truth)
            .finish()
    }
}
