#![no_main]
//! `cargo +nightly fuzz run supervisor`: see `src/supervisor.rs` for what is checked.
libfuzzer_sys::fuzz_target!(|data: &[u8]| tauwatch_fuzz::supervisor::check(data));
