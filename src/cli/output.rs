//! Output files written whole or not at all, and the names reports give logs.

use std::io::Write;
use std::path::Path;

use super::error::{CliError, CliResult};
pub use tauwatch::report::output::log_name;
use tauwatch::report::output::temporary_in;

/// Draws `dir/name.png` under a temporary name and renames it, so a failed or interrupted plot
/// never leaves a half-written PNG (the temporary file is removed on failure).
pub fn write_png_atomic(
    dir: &Path,
    name: &str,
    draw: impl FnOnce(&Path) -> Result<(), tauwatch::plot::PlotError>,
) -> CliResult<()> {
    let png = dir.join(format!("{name}.png"));
    check_output(&png, [])?;
    // A unique temporary file of this run (two runs into one folder never share one); the
    // plotter writes it by path, and it is removed if drawing fails.
    let tmp = temporary_in(dir, name, ".png").map_err(|e| {
        CliError(format!(
            "{}: cannot create a temporary file: {e}",
            dir.display()
        ))
    })?;
    let partial = tmp.into_temp_path();
    draw(&partial).map_err(|e| CliError(e.to_string()))?;
    partial
        .persist(&png)
        .map_err(|e| CliError(format!("{}: {}", png.display(), e.error)))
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

/// Writes `contents` to `path` through a temporary file in the same folder and a rename, so an
/// interrupted run never leaves a file that looks complete.
pub fn write_atomic(path: &Path, contents: &[u8]) -> CliResult<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    check_output(path, [])?;
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    let mut tmp = temporary_in(dir, &name, "").map_err(|e| {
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
