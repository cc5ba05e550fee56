//! Arbitrary bytes as packed study shard folders, verified as `faac study merge` verifies them:
//! `faac_cli::fuzz::shard_merge`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| faac_cli::fuzz::shard_merge(data));
