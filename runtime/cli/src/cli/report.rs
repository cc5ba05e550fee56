//! `faac report RUN_DIR [--force]`: a run's `report.md` and self-contained `report.html`
//! ([`faac_cli::run_report`]), written into the run's folder.

use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `faac report`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The folder `faac run` wrote (trace.csv, metrics.json).
    pub run_dir: PathBuf,
    /// Replace the folder's existing report (never through a symbolic link).
    #[arg(long)]
    pub force: bool,
}

/// Runs `faac report`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let written = faac_cli::run_report::write(&args.run_dir, args.force)?;
    faac_cli::stderrln!("report: {} and {}", written.markdown.display(), written.html.display())?;
    Ok(ExitCode::SUCCESS)
}
