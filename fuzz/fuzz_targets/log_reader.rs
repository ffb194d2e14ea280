#![no_main]
//! `cargo +nightly fuzz run log_reader`: see `src/log_reader.rs` for what is checked.
libfuzzer_sys::fuzz_target!(|data: &[u8]| tauwatch_fuzz::log_reader::check(data));
