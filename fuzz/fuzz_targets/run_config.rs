//! Arbitrary bytes as a `faac run` configuration file: `faac_cli::fuzz::run_config`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| faac_cli::fuzz::run_config(data));
