//! `faac check`.

use std::process::ExitCode;

/// Arguments of `faac check`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `faac check`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`faac check` is not implemented yet")
}
