#![no_main]
//! `cargo +nightly fuzz run urdf`: see `src/urdf.rs` for what is checked.
libfuzzer_sys::fuzz_target!(|data: &[u8]| tauwatch_fuzz::urdf::check(data));
