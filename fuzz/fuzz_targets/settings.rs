#![no_main]
//! `cargo +nightly fuzz run settings`: see `src/settings.rs` for what is checked.
libfuzzer_sys::fuzz_target!(|data: &[u8]| tauwatch_fuzz::settings::check(data));
