//! Output files written whole or not at all, and the names reports give logs.

use std::path::Path;

use super::error::{CliError, CliResult};
pub use tauwatch::report::output::log_name;

/// Draws `dir/name.png` whole or not at all ([`tauwatch::report::output::write_png_atomic`]).
pub fn write_png_atomic(
    dir: &Path,
    name: &str,
    draw: impl FnOnce(&Path) -> Result<(), tauwatch::plot::PlotError>,
) -> CliResult<()> {
    tauwatch::report::output::write_png_atomic(dir, name, draw).map_err(|e| CliError(e.to_string()))
}

/// Refuses an output path that exists and is no regular file, or that is one of `inputs`.
///
/// # Errors
/// [`CliError`] naming the path and the input.
pub fn check_output<'a>(
    path: &Path,
    inputs: impl IntoIterator<Item = (&'a str, &'a Path)>,
) -> CliResult<()> {
    tauwatch::report::output::check_output(path, inputs).map_err(|e| CliError(e.to_string()))
}

/// Writes `contents` to `path` whole or not at all ([`tauwatch::report::output::write_atomic`]).
pub fn write_atomic(path: &Path, contents: &[u8]) -> CliResult<()> {
    tauwatch::report::output::write_atomic(path, contents).map_err(|e| CliError(e.to_string()))
}
