//! Arbitrary bytes as a `.fz` file, through `faac check`'s path: `faac_cli::fuzz::fz_front_end`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| faac_cli::fuzz::fz_front_end(data));
