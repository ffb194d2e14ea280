//! The commands' error: one line, reported with context by `main` (exit code 2).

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
    tauwatch::detector::DetectorError,
    tauwatch::settings::SettingsError,
    tauwatch::workflow::WorkflowError,
    tauwatch::workflow::CalibrateError,
    tauwatch::report::ReportError,
    filters::paper::ObserverError,
    observer_core::ConfigError,
    robots::identify::friction::SweepError
);

/// The result of a subcommand.
pub type CliResult<T> = Result<T, CliError>;
