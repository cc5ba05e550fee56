//! `faac emit`.

use std::process::ExitCode;

/// Arguments of `faac emit`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `faac emit`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`faac emit` is not implemented yet")
}
