//! `faac study`.

use std::process::ExitCode;

/// Arguments of `faac study`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `faac study`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`faac study` is not implemented yet")
}

/// The main job (`faac` with no subcommand).
pub fn run_default() -> anyhow::Result<ExitCode> {
    anyhow::bail!("the main job is not implemented yet")
}
