//! `faac export`.

use std::process::ExitCode;

/// Arguments of `faac export`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `faac export`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`faac export` is not implemented yet")
}
