//! Subcommands of the `faac` command line, one module each.

pub mod check;
pub mod emit;
pub mod export;
pub mod run;
pub mod source;
pub mod study;
pub mod surface;
pub mod virtual_robot;

/// The shipped rules file, as compiled into the binary.
pub const SHIPPED_RULES: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../rules/faac.fz"));
/// Display name of the shipped rules file.
pub const SHIPPED_RULES_NAME: &str = "rules/faac.fz";
