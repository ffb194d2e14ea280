//! `--input input.toml`: a file holding only an `[input]` section, so that `calibrate` and
//! `check` read a controller's own logs (a custom layout, units, joint directions, a motor
//! model) as `observe --config` does, and `detector.toml` carries the layout on.

use std::path::Path;

use serde::Deserialize;

use super::{read_toml, InputSection, SettingsError};

/// The file: `[input]` and nothing else (another table is an error naming it, so that a
/// detector.toml given by mistake is not half read).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InputFile {
    input: InputSection,
}

/// Reads `path`'s `[input]` section and checks that it describes a layout the reader can
/// follow (the same check as a detector file's `[input]`).
///
/// # Errors
/// [`SettingsError`] naming the file, with toml's line and key, or the key and what was
/// expected.
pub fn read_input_file(path: &Path) -> Result<InputSection, SettingsError> {
    let f: InputFile = read_toml(path)?;
    f.input
        .column_map()
        .map_err(|message| SettingsError::Invalid {
            file: path.into(),
            key: "input".into(),
            message,
        })?;
    Ok(f.input)
}

#[cfg(test)]
mod tests {
    use super::read_input_file;
    use crate::settings::LogFormat;

    fn read(text: &str) -> Result<crate::settings::InputSection, String> {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("input.toml");
        std::fs::write(&p, text).unwrap();
        read_input_file(&p).map_err(|e| e.to_string())
    }

    #[test]
    fn a_custom_layout_is_read() {
        let s = read(
            "[input]\nformat = \"custom\"\ndelimiter = \"blanks\"\nheader = false\ntime = \"1\"\n\
             q = \"{j+1}\"\nqd = \"{j+7}\"\ntau = \"{j+13}\"\nangle_unit = \"deg\"\n",
        )
        .unwrap();
        assert_eq!(s.format, LogFormat::Custom);
        assert_eq!(s.q.as_deref(), Some("{j+1}"));
    }

    #[test]
    fn another_table_or_a_bad_layout_is_an_error_naming_the_file() {
        let e = read("[input]\nformat = \"csv\"\n[robot]\nbuiltin = \"ur5\"\n").unwrap_err();
        assert!(e.contains("input.toml") && e.contains("robot"), "{e}");
        let e = read("[input]\nformat = \"custom\"\ntime = \"t\"\nq = \"q{j}\"\n").unwrap_err();
        assert!(e.contains("input.toml") && e.contains("tau"), "{e}");
        let e = read("format = \"csv\"\n").unwrap_err();
        assert!(e.contains("input.toml") && e.contains("input"), "{e}");
    }
}
