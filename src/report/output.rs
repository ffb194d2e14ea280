//! Output files as a careful tool writes them: whole or not at all (a temporary file in the
//! target folder, renamed over the target), named so that a killed run's leftover is found
//! (`.NAME.XXXXXX.partial`) and unique per run (two runs into one folder never share one),
//! with the permissions the umask gives (0666 less the umask, as any file a user creates),
//! never onto one of the run's inputs and never over something that is not a regular file
//! (`-o /dev/full` as root would otherwise replace the device node).

use std::io::{self, Write};
use std::path::Path;

use tempfile::NamedTempFile;

use super::ReportError;

/// Writes `contents` to `path` through a temporary file in the same folder and a rename, so an
/// interrupted run never leaves a file that looks complete.
///
/// # Errors
/// [`ReportError`] when `path` is refused ([`check_output`]) or cannot be written.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), ReportError> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    check_output(path, [])?;
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    let io = |e| ReportError::io(path, e);
    let mut tmp = temporary_in(dir, &name, "").map_err(|e| ReportError::io(dir, e))?;
    tmp.write_all(contents)
        .and_then(|()| tmp.as_file().sync_all())
        .map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

/// Draws `dir/name.png` under a temporary name and renames it, so a failed or interrupted plot
/// never leaves a half-written PNG (the temporary file is removed on failure).
///
/// # Errors
/// [`ReportError`] when the file is refused, cannot be created, or `draw` fails.
pub fn write_png_atomic(
    dir: &Path,
    name: &str,
    draw: impl FnOnce(&Path) -> Result<(), crate::plot::PlotError>,
) -> Result<(), ReportError> {
    let png = dir.join(format!("{name}.png"));
    check_output(&png, [])?;
    // A unique temporary file of this run (two runs into one folder never share one); the
    // plotter writes it by path, and it is removed if drawing fails.
    let tmp = temporary_in(dir, name, ".png").map_err(|e| ReportError::io(dir, e))?;
    let partial = tmp.into_temp_path();
    draw(&partial)?;
    partial
        .persist(&png)
        .map_err(|e| ReportError::io(&png, e.error))
}

/// A new temporary file in `dir` for the output `name`: `.NAME.XXXXXX.partial` then `ext`
/// (`""`, or `".png"` for a writer that picks the format by the extension), created with mode
/// 0666 less the umask.
///
/// # Errors
/// The I/O error of its creation.
pub fn temporary_in(dir: &Path, name: &str, ext: &str) -> io::Result<NamedTempFile> {
    remove_abandoned(dir, name);
    let f = create_temporary(dir, name, ext)?;
    // Locked while this run writes it: a later run tells an abandoned one by its free lock.
    // Where the file system has no locks the file is written all the same.
    let _ = f.as_file().try_lock();
    Ok(f)
}

/// How old an unlocked `.partial` file must be before a run takes it for a killed run's
/// leftover, s: a run locks its file at once, so this only covers the instant between.
pub const ABANDONED_AFTER: u64 = 60;

/// Removes the `.NAME.XXXXXX.partial*` files in `dir` that no run holds (their lock is free:
/// the run that made them was killed before it could rename or remove them) and that are
/// older than [`ABANDONED_AFTER`]. A file that cannot be read or locked is left.
fn remove_abandoned(dir: &Path, name: &str) {
    let prefix = format!(".{name}.");
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let file = e.file_name();
        let file = file.to_string_lossy();
        if !(file.starts_with(&prefix) && file.contains(".partial")) {
            continue;
        }
        let old = e
            .metadata()
            .ok()
            .filter(std::fs::Metadata::is_file)
            .and_then(|m| m.modified().ok())
            .and_then(|m| m.elapsed().ok())
            .is_some_and(|age| age.as_secs() >= ABANDONED_AFTER);
        if !old {
            continue;
        }
        if let Ok(f) = std::fs::File::open(e.path()) {
            if f.try_lock().is_ok() {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

/// The temporary file itself.
fn create_temporary(dir: &Path, name: &str, ext: &str) -> io::Result<NamedTempFile> {
    let prefix = format!(".{name}.");
    let suffix = format!(".partial{ext}");
    let mut b = tempfile::Builder::new();
    b.prefix(&prefix).suffix(&suffix);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(dir)
}

/// Why an output path is refused.
#[derive(Debug, thiserror::Error)]
pub enum OutputRefused {
    /// It exists and is no regular file.
    #[error("{path}: exists and is not a regular file (a device, a folder, a pipe); refusing to replace it")]
    NotRegular {
        /// The output.
        path: String,
    },
    /// It is one of the run's inputs.
    #[error("{path}: is also an input of this run ({what}); refusing to overwrite it")]
    IsInput {
        /// The output.
        path: String,
        /// Which input.
        what: String,
    },
}

/// Whether two paths name the same existing file (same device and inode on unix).
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        #[cfg(unix)]
        (Ok(x), Ok(y)) => {
            use std::os::unix::fs::MetadataExt;
            x.dev() == y.dev() && x.ino() == y.ino()
        }
        #[cfg(not(unix))]
        (Ok(_), Ok(_)) => match (a.canonicalize(), b.canonicalize()) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        },
        _ => false,
    }
}

/// Checks `path` may be written: if it exists it is a regular file and none of `inputs`
/// (each with what it is, as `("--free", path)`).
///
/// # Errors
/// [`OutputRefused`] naming the path and, for an input, which one.
pub fn check_output<'a>(
    path: &Path,
    inputs: impl IntoIterator<Item = (&'a str, &'a Path)>,
) -> Result<(), OutputRefused> {
    let Ok(meta) = std::fs::metadata(path) else {
        return Ok(()); // a new file
    };
    if !meta.is_file() {
        return Err(OutputRefused::NotRegular {
            path: path.display().to_string(),
        });
    }
    for (what, input) in inputs {
        if same_file(path, input) {
            return Err(OutputRefused::IsInput {
                path: path.display().to_string(),
                what: format!("{what} {}", input.display()),
            });
        }
    }
    Ok(())
}

/// Report names for logs, one each: the file name without `.csv`/`.gz`/`.txt`, and where two
/// logs share it (`a/test_00.csv`, `b/test_00.csv`) the parent folder's name before it
/// (`a_test_00`), then a count (`test_00-2`), so that no log's outputs overwrite another's.
pub fn report_names(paths: &[&Path], base: impl Fn(&Path) -> String) -> Vec<String> {
    let bases: Vec<String> = paths.iter().map(|p| base(p)).collect();
    let mut names: Vec<String> = Vec::with_capacity(paths.len());
    for (i, p) in paths.iter().enumerate() {
        let shared = bases.iter().filter(|b| **b == bases[i]).count() > 1;
        let mut name = if shared {
            match p
                .parent()
                .and_then(|d| d.file_name())
                .map(|d| d.to_string_lossy().into_owned())
            {
                Some(dir) => format!("{dir}_{}", bases[i]),
                None => bases[i].clone(),
            }
        } else {
            bases[i].clone()
        };
        let stem = name.clone();
        let mut k = 2;
        while names.contains(&name) {
            name = format!("{stem}-{k}");
            k += 1;
        }
        names.push(name);
    }
    names
}

/// A log's name for reports: the file name without `.csv`/`.gz`.
pub fn log_name(path: &Path) -> String {
    let mut name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    for ext in [".gz", ".csv", ".txt", ".mcap"] {
        if let Some(s) = name.strip_suffix(ext) {
            name = s.to_string();
        }
    }
    name
}
