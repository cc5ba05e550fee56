//! `faac surface`: a map's outputs over an N×N grid of two of its inputs, as CSV. The plane and
//! the CSV are [`faac_cli::surface`]'s.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;

use faac_cli::evaluate::{Batch, Reference};
use faac_cli::surface::{parse_at, parse_range, plane, write_surface};
use faac_cli::systems::Format;
use faac_dsl::ir::{Sampling, System};

use super::source;

/// Which implementation evaluates the map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Engine {
    /// The reference evaluator (the specification).
    Reference,
    /// The code `include_fz!` generates for the map, built once by rustc into a cached shared
    /// library (as `faac eval --engine compiled`).
    Compiled,
    /// The maps compiled into this binary from `rules/faac.fz` (the controller's own code); only
    /// for that file as it was when the binary was built, and only with its declared
    /// defuzzifiers.
    Builtin,
}

/// Arguments of `faac surface`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `.fz`, FLL or FIS file.
    pub file: PathBuf,
    /// The map to evaluate (needed when the file holds several).
    #[arg(long)]
    pub map: Option<String>,
    /// The file's format (default: from its extension).
    #[arg(long, value_enum)]
    pub from: Option<Format>,
    /// Points per input, 2 to 2001: the grid has N² points.
    #[arg(long, default_value_t = 41, value_parser = clap::value_parser!(u32).range(2..=2001))]
    pub grid: u32,
    /// The input along the grid's first axis (default: the map's first input).
    #[arg(long, value_name = "NAME")]
    pub x: Option<String>,
    /// The input along the second axis (default: the first input that is not `--x`).
    #[arg(long, value_name = "NAME")]
    pub y: Option<String>,
    /// Hold an input that is not on the grid at VALUE (default: the middle of its range).
    #[arg(long, value_name = "NAME=VALUE", value_parser = parse_at)]
    pub at: Vec<(String, f64)>,
    /// Span an axis over [LO, HI] instead of its input's range.
    #[arg(long, value_name = "NAME=LO:HI", value_parser = parse_range)]
    pub range: Vec<(String, (f64, f64))>,
    /// Replace every integral defuzzifier's sampling: `exact`, `samples:N` or `midpoint:N`.
    #[arg(long, value_parser = source::parse_sampling)]
    pub defuzz: Option<Sampling>,
    /// The evaluator.
    #[arg(long, value_enum, default_value_t = Engine::Reference)]
    pub engine: Engine,
}

/// Runs `faac surface`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let Some(mut system) = source::load_system(&args.file, args.from, args.map.as_deref())? else {
        return Ok(ExitCode::from(1));
    };
    let declared = system.clone();
    if let Some(sampling) = args.defuzz {
        system.set_sampling(sampling);
    }
    faac_cli::import::check_evaluable(&system)?;
    let plane = plane(&system, args.x.as_deref(), args.y.as_deref(), &args.at, &args.range)?;
    let mut engine: Box<dyn Batch + '_> = match args.engine {
        Engine::Reference => Box::new(Reference::new(&system)),
        Engine::Compiled => Box::new(source::compiled_engine(&system)?),
        Engine::Builtin => Box::new(builtin(&args, &system, &declared)?),
    };
    let out = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock());
    write_surface(&system, &plane, args.grid, engine.as_mut(), out).map_err(source::stdout_closed)?;
    Ok(ExitCode::SUCCESS)
}

/// The map compiled into this binary, as a [`Batch`]: refused unless the file is the shipped
/// rules as built and the defuzzifier the declared one.
fn builtin(args: &Args, system: &System, declared: &System) -> anyhow::Result<Builtin> {
    let bytes = faac_cli::systems::read_bounded(&args.file)
        .with_context(|| format!("cannot read `{}`", args.file.display()))?;
    anyhow::ensure!(
        bytes == super::SHIPPED_RULES.as_bytes(),
        "`--engine builtin` evaluates the maps compiled into this binary from {}; `{}` differs from it \
         (rebuild with `cargo build --release` after editing the shipped rules, or use `--engine compiled`)",
        super::SHIPPED_RULES_NAME,
        args.file.display()
    );
    anyhow::ensure!(
        system == declared,
        "`--engine builtin` has only the declared defuzzifier of `{}`; use `--engine compiled` with `--defuzz`",
        system.name
    );
    let map = faac_control::maps::MAPS
        .iter()
        .find(|m| m.name == system.name)
        .ok_or_else(|| anyhow::anyhow!("map `{}` is not compiled into this binary", system.name))?;
    Ok(Builtin(map.eval))
}

/// A FAAC map of the binary as a [`Batch`] (two inputs, one output).
struct Builtin(fn(f64, f64) -> f64);

impl Batch for Builtin {
    fn process(&mut self, inputs: &[f64], outputs: &mut [f64], rows: usize) -> Result<(), String> {
        for r in 0..rows {
            outputs[r] = (self.0)(inputs[2 * r], inputs[2 * r + 1]);
        }
        Ok(())
    }
}
