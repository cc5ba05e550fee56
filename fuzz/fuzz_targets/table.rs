//! Arbitrary bytes as a table of `faac eval` (`.fld` or CSV): `faac_cli::fuzz::table`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| faac_cli::fuzz::table(data));
