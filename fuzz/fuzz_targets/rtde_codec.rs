//! Arbitrary bytes through the RTDE framer and every decoder, with round trips:
//! `faac_ur::rtde::fuzz::rtde_codec`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| faac_ur::rtde::fuzz::rtde_codec(data));
