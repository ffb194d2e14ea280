//! The fuzz targets' checks (`fuzz/src/`) on every input kept in `fuzz/corpus/` (seeds and what
//! fuzzing found worth keeping) and `fuzz/regressions/` (inputs that once crashed): no panic,
//! and each check's properties hold. Fuzzing itself runs on nightly with `cargo fuzz` (see
//! `fuzz/README.md`); this test keeps its findings in every `cargo test`.

#[path = "../fuzz/src/log_reader.rs"]
mod log_reader;
#[path = "../fuzz/src/scratch.rs"]
mod scratch;
#[path = "../fuzz/src/settings.rs"]
mod settings;
#[path = "../fuzz/src/supervisor.rs"]
mod supervisor;
#[path = "../fuzz/src/urdf.rs"]
mod urdf;

use std::path::Path;

/// Runs `check` on every file of `fuzz/corpus/<target>` and `fuzz/regressions/<target>`;
/// returns how many there were.
fn run_kept(target: &str, check: fn(&[u8])) -> usize {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let mut n = 0;
    for kind in ["corpus", "regressions"] {
        let dir = root.join(kind).join(target);
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        let mut files: Vec<_> = entries.filter_map(|e| Some(e.ok()?.path())).collect();
        files.sort();
        for f in files {
            let data = std::fs::read(&f).unwrap();
            let name = f.display().to_string();
            let outcome = std::panic::catch_unwind(|| check(&data));
            assert!(outcome.is_ok(), "{name} fails its check");
            n += 1;
        }
    }
    n
}

#[test]
fn log_reader_corpus() {
    let n = run_kept("log_reader", log_reader::check);
    assert!(n >= 5, "only {n} inputs kept for the log reader");
}

#[test]
fn settings_corpus() {
    let n = run_kept("settings", settings::check);
    assert!(n >= 4, "only {n} inputs kept for the settings");
}

#[test]
fn supervisor_corpus() {
    let n = run_kept("supervisor", supervisor::check);
    assert!(n >= 8, "only {n} inputs kept for the supervisor");
}

#[test]
fn urdf_corpus() {
    let n = run_kept("urdf", urdf::check);
    assert!(n >= 1, "only {n} inputs kept for the URDF loader");
}

/// The seeds are inputs the checks accept all the way: a detector file that reads, a URDF
/// that loads (else the corpus would only fuzz the error paths).
#[test]
fn seeds_reach_the_end_of_their_checks() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus");
    for name in ["detector", "detector_full"] {
        let data = std::fs::read(root.join("settings").join(name)).unwrap();
        let path = scratch::file_with("seed.toml", &data[1..]);
        if let Err(e) = tauwatch::settings::DetectorFile::read(&path) {
            panic!("seed {name}: {e}");
        }
    }
    let urdf = std::fs::read_to_string(root.join("urdf/ur5")).unwrap();
    tauwatch::robots::SerialChain::<f64, 6>::from_urdf_str(&urdf).unwrap();
    let data = std::fs::read(root.join("log_reader/csv")).unwrap();
    let path = scratch::file_with("seed.csv", &data[1..]);
    let log = tauwatch::log::read_log::<6>(&path).unwrap();
    assert_eq!(log.len(), 59);
}
