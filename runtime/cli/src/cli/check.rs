//! `faac check`: compile a `.fz` file, print every diagnostic, and summarise a clean file. The
//! work is [`faac_cli::check::check`]; this module reads the file and prints.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;

/// Arguments of `faac check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `.fz` file to check (default: the shipped rules, as compiled into the binary).
    pub file: Option<PathBuf>,
}

/// Runs `faac check`: diagnostics to stderr, a summary to stdout when there is no error; exit
/// code 1 if any error was found.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let (name, bytes) = match &args.file {
        Some(path) => {
            let bytes = std::fs::read(path).with_context(|| format!("cannot read `{}`", path.display()))?;
            (path.display().to_string(), bytes)
        }
        None => (super::SHIPPED_RULES_NAME.to_string(), super::SHIPPED_RULES.as_bytes().to_vec()),
    };
    let report = faac_cli::check::check(&name, &bytes);
    faac_cli::stderr!("{}", report.stderr)?;
    faac_cli::stdout!("{}", report.stdout)?;
    Ok(if report.ok() { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
