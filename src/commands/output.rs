//! Output files written whole or not at all, and the names reports give logs.

use std::io::Write;
use std::path::Path;

use super::error::{CliError, CliResult};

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
