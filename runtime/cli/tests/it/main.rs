//! Integration tests of `faac-cli`: the `faac` command as a user runs it, the study, the fuzz regressions.
//!
//! One integration-test binary for the package (ARCHITECTURE.md, "Tests"): every former
//! `tests/*.rs` file is a module here, so the package's tests link once.

mod c_lib;
mod cli_check;
mod cli_export;
mod cli_study;
mod cli_surface;
mod cli_systems;
mod error_chain;
mod fuzz_regressions;
mod import_eval;
mod lock_previous;
mod readers_refuse;
mod run_log;
mod run_process;
mod run_report;
mod study;
mod virtual_world;
