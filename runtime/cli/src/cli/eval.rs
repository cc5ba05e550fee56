//! `faac eval`: evaluate a map over a table (fuzzylite's `.fld` format or CSV, from a file or
//! stdin), writing the same table with the outputs computed to stdout, in the format it was read
//! in, row by row in constant memory. See `faac_cli::evaluate` for the rules and
//! `faac_cli::table` for the formats and limits.

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use faac_cli::evaluate::{self, Batch, EvalError};
use faac_cli::systems::Format;
use faac_cli::table::{TableFormat, TableReader, TableWriter};
use faac_dsl::ir::Sampling;

use super::source;

/// Which evaluator computes the outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EngineArg {
    /// The reference evaluator (the specification; no build step).
    Reference,
    /// The code `include_fz!` generates, built once by rustc into a cached shared library and
    /// run in this process.
    Compiled,
}

/// Arguments of `faac eval`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `.fz`, FLL or FIS file.
    pub file: PathBuf,
    /// The table: a `.fld` or `.csv` file (default, or `-`: stdin).
    pub table: Option<PathBuf>,
    /// The map to evaluate (needed when the file holds several).
    #[arg(long)]
    pub map: Option<String>,
    /// Replace every integral defuzzifier's sampling: `exact`, `samples:N` (N points, both ends)
    /// or `midpoint:N` (fuzzylite's N midpoints).
    #[arg(long, value_parser = source::parse_sampling)]
    pub defuzz: Option<Sampling>,
    /// The evaluator.
    #[arg(long, value_enum, default_value_t = EngineArg::Reference)]
    pub engine: EngineArg,
    /// The file's format (default: from its extension).
    #[arg(long, value_enum)]
    pub from: Option<Format>,
    /// The table's format (default: from its extension; on stdin, CSV if its header has a comma).
    #[arg(long, value_enum)]
    pub table_format: Option<TableFormat>,
    /// Compare the computed outputs with the table's output columns, and fail if any differs by
    /// more than this fraction of the output's range (the report goes to stderr).
    #[arg(long, value_name = "TOLERANCE", conflicts_with = "explain")]
    pub check: Option<f64>,
    /// Instead of the table, print for each row every input term's membership, every rule's
    /// degree, each output's aggregated fuzzy set and its defuzzified value (reference
    /// evaluator).
    #[arg(long)]
    pub explain: bool,
    /// Evaluate under other semantics than the map declares: `exact` (exact comparisons, NaN
    /// propagates), `fuzzylite` (comparisons within 1e-6, NaN to the default) or `matlab` (as
    /// exact). Default: the map's own (`faac check` shows it).
    #[arg(long, value_parser = parse_semantics)]
    pub semantics: Option<faac_dsl::ir::Semantics>,
}

/// `exact`, `fuzzylite` or `matlab`.
pub fn parse_semantics(s: &str) -> Result<faac_dsl::ir::Semantics, String> {
    faac_dsl::ir::Semantics::named(s)
        .ok_or_else(|| format!("`{s}`: expected `exact`, `fuzzylite` or `matlab`"))
}

/// Runs `faac eval`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(t) = args.check {
        anyhow::ensure!(t.is_finite() && t >= 0.0, "--check {t}: the tolerance must be a finite number >= 0");
    }
    anyhow::ensure!(
        !(args.explain && args.engine == EngineArg::Compiled),
        "--explain shows the reference evaluator's steps; leave out --engine compiled"
    );
    let Some(mut system) = source::load_system(&args.file, args.from, args.map.as_deref())? else {
        return Ok(ExitCode::from(1));
    };
    if let Some(sampling) = args.defuzz {
        system.set_sampling(sampling);
    }
    if let Some(semantics) = args.semantics {
        system.semantics = semantics;
    }
    faac_cli::import::check_evaluable(&system)?;
    let (name, input) = open_table(args.table.as_ref())?;
    let format = args.table_format.or_else(|| args.table.as_deref().and_then(TableFormat::of));
    let mut reader = TableReader::new(input, format).with_context(|| name.clone())?;
    let mut out = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock());
    if args.explain {
        let done = faac_cli::explain::stream(&system, &mut reader, &mut out);
        return finish(done.map(|()| None), &name);
    }
    let mut engine: Box<dyn Batch + '_> = match args.engine {
        EngineArg::Reference => Box::new(evaluate::Reference::new(&system)),
        EngineArg::Compiled => Box::new(source::compiled_engine(&system)?),
    };
    let mut writer = TableWriter::new(out, reader.format());
    let check = evaluate::stream(&system, &mut reader, &mut writer, engine.as_mut(), args.check);
    finish(check, &name)
}

/// The table's name for messages and its reader: the file, or stdin.
fn open_table(path: Option<&PathBuf>) -> anyhow::Result<(String, Box<dyn BufRead>)> {
    match path {
        Some(p) if p.as_os_str() != "-" => {
            let file = std::fs::File::open(p).with_context(|| format!("cannot read `{}`", p.display()))?;
            Ok((p.display().to_string(), Box::new(BufReader::with_capacity(1 << 16, file))))
        }
        _ => Ok(("stdin".to_string(), Box::new(BufReader::with_capacity(1 << 16, std::io::stdin())))),
    }
}

/// The exit status of a finished (or failed) evaluation: the check's verdict on stderr.
fn finish(result: Result<Option<evaluate::Check>, EvalError>, table: &str) -> anyhow::Result<ExitCode> {
    match result {
        Ok(Some(c)) => {
            source::eprint(&c.summary())?;
            Ok(if c.passed() { ExitCode::SUCCESS } else { ExitCode::from(1) })
        }
        Ok(None) => Ok(ExitCode::SUCCESS),
        Err(EvalError::Write(e)) => Err(source::stdout_error(e)),
        Err(e @ EvalError::Table(_)) => Err(anyhow::Error::new(e).context(table.to_string())),
        Err(e) => Err(e.into()),
    }
}
