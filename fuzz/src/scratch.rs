//! One scratch file per input kind and process: the readers take paths (they sniff gzip and
//! name the file in errors), so each input is written to a file first.

use std::path::PathBuf;

/// `name` in this process's scratch folder, written with `data`.
pub fn file_with(name: &str, data: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tauwatch-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("the scratch folder can be made");
    let path = dir.join(name);
    std::fs::write(&path, data).expect("the scratch file can be written");
    path
}
