//! `faac export`: the maps of a `.fz` file in fuzzylite's FLL or MATLAB's `.fis` format.
//!
//! Both formats hold one system per file: with `--map NAME` the output is one loadable file;
//! without it every map is written, one system after the other (split them at the `Engine:` or
//! `[System]` lines before loading). The writers are `faac_dsl::front::fll` and
//! `faac_dsl::front::fis`, the same that `faac import` reads back with.
//!
//! What FIS cannot say: a map's sampling and its inputs' `outside clamp`. MATLAB's `evalfis`
//! samples 101 points and handles out-of-range inputs itself; a map that defuzzifies otherwise
//! (`centroid exact`, `midpoint N`) or clamps is written without them, with a note on stderr. Anything else FIS cannot express is an error that
//! names it. FLL records every sampling (fuzzylite reads `exact` and `samples N` as its nearest
//! `Centroid N`, with a `# faac-sampling:` comment that `faac import` honours).

use std::path::PathBuf;
use std::process::ExitCode;

use faac_cli::systems;
use faac_dsl::back::{fis, fll};
use faac_dsl::ir::{Defuzzifier, Sampling, System};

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
    let loaded = systems::load(&args.file, Some(systems::Format::Fz))?;
    faac_cli::stderr!("{}", loaded.report())?;
    if loaded.has_errors() {
        return Ok(ExitCode::from(1));
    }
    let chosen: Vec<&System> = match &args.map {
        Some(name) => vec![loaded.system(Some(name)).map_err(anyhow::Error::msg)?],
        None => loaded.systems.iter().collect(),
    };
    let mut text = String::new();
    for system in chosen {
        match args.to {
            Format::Fll => text.push_str(&fll::write(system)),
            Format::Fis => text.push_str(&to_fis(system)?),
        }
    }
    source::print_stdout(&text)?;
    Ok(ExitCode::SUCCESS)
}

/// One system as FIS, its sampling made MATLAB's (with a note when that changes it).
fn to_fis(system: &System) -> anyhow::Result<String> {
    let mut s = system.clone();
    for i in &mut s.inputs {
        if i.lock_range {
            faac_cli::stderrln!(
                "note: map `{}`, input `{}`: a .fis file cannot say `outside clamp`; MATLAB's evalfis handles out-of-range inputs itself",
                system.name, i.name
            )?;
            i.lock_range = false;
        }
    }
    for o in &mut s.outputs {
        let declared = faac_dsl::back::fz::defuzzifier(o.defuzzifier);
        if let Some(Defuzzifier::Integral { sampling, .. }) = &mut o.defuzzifier {
            if *sampling != Sampling::Endpoints(faac_dsl::ir::names::FIS_SAMPLES) {
                faac_cli::stderrln!(
                    "note: map `{}`, output `{}`: a .fis file cannot say `{declared}`; MATLAB samples {} points",
                    system.name,
                    o.name,
                    faac_dsl::ir::names::FIS_SAMPLES
                )?;
                *sampling = Sampling::Endpoints(faac_dsl::ir::names::FIS_SAMPLES);
            }
        }
    }
    fis::write(&s).map_err(|e| anyhow::anyhow!("map `{}`: {e}", system.name))
}
