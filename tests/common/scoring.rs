//! The scoring lives in the library (`tauwatch::scoring`), shared with `tauwatch simulate`.
pub use tauwatch::scoring::*;
