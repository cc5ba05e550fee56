//! `faac eval`: evaluate a map over a table read from stdin (fuzzylite's `.fld` dataset format),
//! writing the same table with the outputs computed to stdout. See `faac_cli::evaluate`.

use std::io::Read as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use faac_cli::systems::{self, Format};
use faac_cli::table::Table;
use faac_dsl::ir::{Sampling, Semantics};

use super::source;

/// Which evaluator computes the outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EngineArg {
    /// The reference evaluator (the specification; no build step).
    Reference,
    /// The code `include_fz!` generates, built once into a cached helper program.
    Compiled,
}

/// Arguments of `faac eval`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `.fz`, FLL or FIS file.
    pub file: PathBuf,
    /// The map to evaluate (needed when the file holds several).
    #[arg(long)]
    pub map: Option<String>,
    /// Replace every integral defuzzifier's sampling: `exact`, `samples:N` (N points, both ends)
    /// or `midpoint:N` (fuzzylite's N midpoints).
    #[arg(long, value_parser = parse_defuzz)]
    pub defuzz: Option<Sampling>,
    /// The evaluator.
    #[arg(long, value_enum, default_value_t = EngineArg::Reference)]
    pub engine: EngineArg,
    /// The file's format (default: from its extension).
    #[arg(long, value_enum)]
    pub from: Option<Format>,
    /// Compare the computed outputs with the table's output columns, and fail if any differs by
    /// more than this fraction of the output's range (the report goes to stderr).
    #[arg(long, value_name = "TOLERANCE")]
    pub check: Option<f64>,
    /// Evaluate under other semantics than the map declares: `exact` (exact comparisons, NaN
    /// propagates), `fuzzylite` (comparisons within 1e-6, NaN to the default) or `matlab` (as
    /// exact). Default: the map's own (`faac check` shows it).
    #[arg(long, value_parser = parse_semantics)]
    pub semantics: Option<Semantics>,
}

/// `exact`, `fuzzylite` or `matlab`.
pub fn parse_semantics(s: &str) -> Result<Semantics, String> {
    Semantics::named(s).ok_or_else(|| format!("`{s}`: expected `exact`, `fuzzylite` or `matlab`"))
}

/// `exact`, `samples:N` (N ≥ 2) or `midpoint:N` (N ≥ 1), N at most 1000000
/// (`faac_dsl::front::parse_sampling`).
pub fn parse_defuzz(s: &str) -> Result<Sampling, String> {
    faac_dsl::front::parse_sampling(s).map_err(|e| e.to_string())
}

/// Runs `faac eval`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(t) = args.check {
        anyhow::ensure!(t.is_finite() && t >= 0.0, "--check {t}: the tolerance must be a finite number >= 0");
    }
    let loaded = systems::load(&args.file, args.from)?;
    faac_cli::stderr!("{}", loaded.report())?;
    if loaded.has_errors() {
        return Ok(ExitCode::from(1));
    }
    let mut system = loaded.system(args.map.as_deref()).map_err(anyhow::Error::msg)?.clone();
    if let Some(sampling) = args.defuzz {
        system.set_sampling(sampling);
    }
    if let Some(semantics) = args.semantics {
        system.semantics = semantics;
    }
    faac_cli::import::check_evaluable(&system)?;
    let mut text = String::new();
    std::io::stdin().read_to_string(&mut text).context("cannot read the table from stdin")?;
    let mut table = Table::parse(&text).context("stdin")?;
    let check = match args.engine {
        EngineArg::Reference => {
            let mut engine = faac_dsl::eval::Evaluator::new(&system);
            faac_cli::evaluate::evaluate(&system, &mut table, args.check, |x| engine.process(x))?
        }
        EngineArg::Compiled => faac_cli::compiled::evaluate(&system, &mut table, args.check)?,
    };
    source::print_stdout(&table.write())?;
    Ok(match check {
        Some(c) => {
            faac_cli::stderr!("{}", c.summary())?;
            if c.passed() {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            }
        }
        None => ExitCode::SUCCESS,
    })
}
