//! `faac-tests`: end-to-end tests (`tests/tests/*.rs`) and benchmarks (`tests/benches`).
