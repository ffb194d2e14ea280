#![doc = include_str!("../README.md")]
//!
//! The library side of the root package re-exports the workspace crates, so that the README's
//! examples compile as doctests and a user can depend on `tauwatch` alone.

pub use filters;
pub use observer_core;
pub use robots;

pub mod detector;
pub mod estimate;
pub mod log;
pub mod plot;
pub mod prelude;
pub mod report;
pub mod scenarios;
pub mod scoring;
pub mod settings;
pub mod workflow;

/// The guides' Rust code blocks, compiled and run as doctests as the README's are.
#[cfg(doctest)]
mod guides {
    #[doc = include_str!("../docs/library.md")]
    struct Library;
}
