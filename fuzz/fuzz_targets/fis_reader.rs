//! Arbitrary bytes as a MATLAB FIS file: `faac_cli::fuzz::fis_reader`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| faac_cli::fuzz::fis_reader(data));
