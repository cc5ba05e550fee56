//! `faac virtual-robot`.

use std::process::ExitCode;

/// Arguments of `faac virtual-robot`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `faac virtual-robot`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`faac virtual-robot` is not implemented yet")
}
