//! `faac export`: the maps of a `.fz` file in fuzzylite's FLL or MATLAB's `.fis` format.
//!
//! Both formats hold one system per file: with `--map NAME` the output is one loadable file;
//! without it every map is written, one system after the other (split them at the `Engine:` or
//! `[System]` lines before loading). See `faac_dsl::export` for what each format can express.

use std::path::PathBuf;
use std::process::ExitCode;

use faac_dsl::export;

use super::source;

/// Target format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// fuzzylite language (fuzzylite 6/7, pyfuzzylite).
    Fll,
    /// MATLAB Fuzzy Logic Toolbox `.fis`.
    Fis,
}

/// Arguments of `faac export`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `.fz` file.
    pub file: PathBuf,
    /// The target format.
    #[arg(long, value_enum)]
    pub to: Format,
    /// Export only this map (default: every map).
    #[arg(long)]
    pub map: Option<String>,
}

/// Runs `faac export`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let Some(program) = source::load(&args.file)? else {
        return Ok(ExitCode::from(1));
    };
    let text = match &args.map {
        Some(name) => {
            let map = source::find_map(&program, &args.file, name)?;
            match args.to {
                Format::Fll => export::to_fll_map(&program, map),
                Format::Fis => export::to_fis_map(&program, map),
            }
        }
        None => match args.to {
            Format::Fll => export::to_fll(&program),
            Format::Fis => export::to_fis(&program),
        },
    };
    source::print_stdout(&text)?;
    Ok(ExitCode::SUCCESS)
}
