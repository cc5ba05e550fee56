//! `faac surface`.

use std::process::ExitCode;

/// Arguments of `faac surface`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `faac surface`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`faac surface` is not implemented yet")
}
