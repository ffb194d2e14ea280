//! The settings files of the command-line tools, each a view of the library's own types
//! (serde), validated once where the file is read, and written with a comment per key:
//!
//! * `detector.toml` ([`DetectorFile`], `tauwatch calibrate`): everything `tauwatch observe`
//!   needs — the arm, the period, the filters, the friction model
//!   ([`robots::model::friction::SmoothStribeck`]), the corrected inertial parameters
//!   ([`robots::model::inertial::InertialParameters`]), the supervisor
//!   ([`observer_core::SupervisorOptions`], thresholds included), the start-of-motion
//!   correction ([`observer_core::StartupOptions`]), the log layout, and the margins left on the
//!   calibration logs;
//! * `friction.toml` ([`FrictionFile`], `tauwatch identify-friction`): per joint the Eq. 40
//!   levels' fits and the model kept;
//! * `input.toml` ([`read_input_file`], `calibrate --input`, `check --input`): only `[input]`,
//!   the layout of a controller's own logs before there is a detector file.
//!
//! Unknown keys are errors (a typo must not silently fall back to a default), and so are
//! per-joint arrays of the wrong length. The comments come from one key → doc table
//! ([`docs`]); a test fails when a key has none.

pub mod detector;
pub mod docs;
pub mod error;
pub mod friction_file;
pub mod identification;
pub mod input;
pub mod input_file;
pub mod reference;
pub mod robot;

pub use detector::{CalibrationSection, DetectorFile, FilterSection};
pub use error::SettingsError;
pub use friction_file::{FrictionFile, FrictionModelKind, JointFrictionFit};
pub use identification::{spread_sigmas, IdentificationOptions, SpreadSigmas};
pub use input::{EffortKind, InputSection, LogFormat};
pub use input_file::read_input_file;
pub use robot::{Arm, ArmIdentity, BuiltinArm, RobotSection};

use std::path::Path;

use serde::Deserialize;

/// Reads `path` into `T`, errors naming the file with toml's line, column and key.
pub(crate) fn read_toml<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, SettingsError> {
    let text = std::fs::read_to_string(path).map_err(|source| SettingsError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    toml::from_str(&text).map_err(|e| SettingsError::Parse {
        file: path.to_path_buf(),
        message: parse_message(&text, &e),
    })
}

/// What `toml` reported, as one short line: the line and column of the offending span and
/// the message, without the source line `toml` quotes (a 1 MB array would be echoed whole),
/// clipped to [`crate::log::ECHO_LIMIT`] characters.
pub(crate) fn parse_message(text: &str, e: &toml::de::Error) -> String {
    let message = crate::log::clip(&e.message().trim_end().replace('\n', " "));
    match e.span() {
        Some(span) => {
            let at = span.start.min(text.len());
            let before = &text.as_bytes()[..at];
            let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
            let column = before.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
            // The key of the line, where it has one (`key = value`).
            let start = at - (column - 1);
            let rest = &text[start..];
            let line_text = rest.split('\n').next().unwrap_or("");
            match line_text.split_once('=') {
                Some((key, _)) if !key.trim().is_empty() && !key.contains('[') => format!(
                    "line {line}, column {column} (`{}`): {message}",
                    crate::log::clip(key.trim())
                ),
                _ => format!("line {line}, column {column}: {message}"),
            }
        }
        None => message,
    }
}
