//! What the subcommands share: the arm, the log layout, the error type, atomic output files.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use robots::SerialChain;
use tauwatch::log::ColumnMap;
use tauwatch::settings::{BuiltinArm, InputSection, LogFormat};

/// A command-line error: one line, already naming the file, line and column where it applies.
#[derive(Debug)]
pub struct CliError(pub String);

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

macro_rules! from_error {
    ($($t:ty),*) => {$(
        impl From<$t> for CliError {
            fn from(e: $t) -> Self {
                CliError(e.to_string())
            }
        }
    )*};
}
from_error!(
    tauwatch::log::LogError,
    tauwatch::settings::SettingsError,
    tauwatch::replay::ReplayError,
    filters::paper::ObserverError,
    observer_core::ConfigError,
    robots::friction_id::SweepError
);

/// The result of a subcommand.
pub type CliResult<T> = Result<T, CliError>;

/// `--robot` or `--urdf`.
#[derive(Args, Clone, Debug)]
pub struct RobotArgs {
    /// A built-in arm.
    #[arg(long, value_enum, conflicts_with = "urdf")]
    pub robot: Option<BuiltinArm>,
    /// A URDF file of a 6-joint serial arm.
    #[arg(long, value_name = "FILE")]
    pub urdf: Option<PathBuf>,
}

impl RobotArgs {
    pub fn given(&self) -> bool {
        self.robot.is_some() || self.urdf.is_some()
    }

    /// The model; `None` when neither flag is given.
    pub fn model(&self) -> CliResult<Option<SerialChain<f64, 6>>> {
        if let Some(r) = self.robot {
            return Ok(Some(r.model()));
        }
        if let Some(u) = &self.urdf {
            return SerialChain::<f64, 6>::from_urdf_file(u)
                .map(Some)
                .map_err(|e| CliError(format!("{}: {e}", u.display())));
        }
        Ok(None)
    }
}

/// How to read the logs.
#[derive(Args, Clone, Debug)]
pub struct InputArgs {
    /// Log layout (a config's [input] section can also give a custom column mapping).
    #[arg(long, value_enum)]
    pub format: Option<LogFormat>,
    /// Gear ratios n_har of joints 1..6, comma separated (logs of motor currents).
    #[arg(long, value_delimiter = ',')]
    pub gear_ratio: Option<Vec<f64>>,
    /// Torque constants K_dri of joints 1..6 in N·m/A, comma separated.
    #[arg(long, value_delimiter = ',')]
    pub torque_constant: Option<Vec<f64>>,
    /// Resample logs with irregular time stamps onto this period, s (linear interpolation of
    /// q, q̇ and τ; without it an irregular log is rejected).
    #[arg(long, value_name = "SECONDS")]
    pub resample: Option<f64>,
}

impl InputArgs {
    /// The input section: the flags over `base` (a config's section), over the CSV default.
    pub fn section(&self, base: Option<&InputSection>) -> InputSection {
        let mut s = base.cloned().unwrap_or_else(InputSection::csv);
        if let Some(f) = self.format {
            s.format = f;
        }
        let six = |v: &Option<Vec<f64>>| {
            v.as_ref()
                .filter(|v| v.len() == 6)
                .map(|v| nalgebra::SVector::<f64, 6>::from_column_slice(v))
        };
        if let Some(g) = six(&self.gear_ratio) {
            s.gear_ratio = Some(g);
        }
        if let Some(k) = six(&self.torque_constant) {
            s.torque_constant = Some(k);
        }
        if self.resample.is_some() {
            s.resample = self.resample;
        }
        s
    }

    pub fn column_map(&self, base: Option<&InputSection>) -> CliResult<ColumnMap> {
        for (name, v) in [
            ("--gear-ratio", &self.gear_ratio),
            ("--torque-constant", &self.torque_constant),
        ] {
            if let Some(v) = v {
                if v.len() != 6 || v.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                    return Err(CliError(format!(
                        "{name}: expected 6 positive numbers separated by commas, got {v:?}"
                    )));
                }
            }
        }
        self.section(base)
            .column_map()
            .map_err(|e| CliError(format!("input: {e}")))
    }
}

/// Draws `dir/name.png` under a temporary name and renames it, so a failed or interrupted plot
/// never leaves a half-written PNG (the temporary file is removed on failure).
pub fn write_png_atomic(
    dir: &Path,
    name: &str,
    draw: impl FnOnce(&Path) -> Result<(), tauwatch::plot::PlotError>,
) -> CliResult<()> {
    let partial = dir.join(format!(".{name}.partial.png"));
    let png = dir.join(format!("{name}.png"));
    if let Err(e) = draw(&partial) {
        let _ = std::fs::remove_file(&partial);
        return Err(CliError(e.to_string()));
    }
    std::fs::rename(&partial, &png).map_err(|e| CliError(format!("{}: {e}", png.display())))
}

/// Writes `contents` to `path` through a temporary file in the same folder and a rename, so an
/// interrupted run never leaves a file that looks complete.
pub fn write_atomic(path: &Path, contents: &[u8]) -> CliResult<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(|e| {
        CliError(format!(
            "{}: cannot create a temporary file: {e}",
            dir.display()
        ))
    })?;
    tmp.write_all(contents)
        .and_then(|_| tmp.as_file().sync_all())
        .map_err(|e| CliError(format!("{}: {e}", path.display())))?;
    tmp.persist(path)
        .map_err(|e| CliError(format!("{}: {}", path.display(), e.error)))?;
    Ok(())
}

/// A log's name for reports: the file name without `.csv`/`.gz`.
pub fn log_name(path: &Path) -> String {
    let mut name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    for ext in [".gz", ".csv", ".txt"] {
        if let Some(s) = name.strip_suffix(ext) {
            name = s.to_string();
        }
    }
    name
}
