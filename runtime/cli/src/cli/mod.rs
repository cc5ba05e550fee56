//! Subcommands of the `faac` command line, one module each.

pub mod check;
pub mod emit;
pub mod eval;
pub mod export;
pub mod import;
pub mod plot;
pub mod replay;
pub mod report;
pub mod run;
pub mod run_files;
#[cfg(test)]
mod run_netft_tests;
pub mod source;
pub mod study;
pub mod surface;
pub mod virtual_robot;

pub use faac_cli::engine::{SHIPPED_RULES, SHIPPED_RULES_NAME};
