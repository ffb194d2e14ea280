//! What the fuzz targets check, one module per input kind. The root's `tests/fuzz_corpus.rs`
//! includes these files by path and runs them on the kept corpus and regressions, so that the
//! checks and the plain tests cannot drift apart.

pub mod log_reader;
mod scratch;
pub mod settings;
pub mod supervisor;
pub mod urdf;
