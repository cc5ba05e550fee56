//! `faac run`.

use std::process::ExitCode;

/// Arguments of `faac run`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `faac run`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`faac run` is not implemented yet")
}
