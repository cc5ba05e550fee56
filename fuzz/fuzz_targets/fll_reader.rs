//! Arbitrary bytes as a fuzzylite FLL file: `faac_cli::fuzz::fll_reader`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| faac_cli::fuzz::fll_reader(data));
