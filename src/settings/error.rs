//! Why a settings file could not be used.

use std::path::PathBuf;

/// Why a settings file could not be used; every variant names the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SettingsError {
    /// The file could not be read.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The TOML is malformed, a key is missing, unknown or of the wrong type, or an array has
    /// the wrong length.
    #[error("{file}: {message}")]
    Parse {
        /// The file.
        file: PathBuf,
        /// What `toml` reported (with line, column and key).
        message: String,
    },
    /// A library type refused a value (`[section] key = value: expected …`).
    #[error("{file}: [{section}] {source}")]
    Config {
        /// The file.
        file: PathBuf,
        /// The section (`supervisor`, `friction`, …).
        section: &'static str,
        /// The key, value and expectation.
        source: observer_core::ConfigError,
    },
    /// A value is outside its range.
    #[error("{file}: {key}: {message}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// The key (dotted path).
        key: String,
        /// The value and what was expected.
        message: String,
    },
}
