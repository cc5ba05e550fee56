//! `faac surface`: a map's output over an N×N grid of its inputs, as CSV.
//!
//! Output: the header `in0,in1,out` with the map's input names in signature order and its output
//! name, then N² rows. The grid spans both input universes with N points each,
//! `x_i = lo + i·(hi − lo)/(N − 1)` (the last point is `hi` exactly); the FIRST input varies
//! fastest. Numbers use Rust's shortest round-trip formatting, so reading a row back gives the
//! exact `f64` values that were evaluated.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use faac_dsl::ir::{Defuzzifier, MapId, Program, Sampling};

use super::source;

/// Which implementation evaluates the map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Engine {
    /// The reference evaluator `faac_dsl::eval` (the specification).
    Reference,
    /// The code `include_fz!` generated from `rules/faac.fz` inside this binary; only for that
    /// file as it was when the binary was built, and only with its declared defuzzifiers.
    Compiled,
}

/// Arguments of `faac surface`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `.fz` file.
    pub file: PathBuf,
    /// The map to evaluate.
    #[arg(long)]
    pub map: String,
    /// Points per input, 2 to 2001: the grid has N² points.
    #[arg(long, value_parser = clap::value_parser!(u32).range(2..=2001))]
    pub grid: u32,
    /// Replace the map's defuzzifier: `exact`, `samples:N` or `midpoint:N`.
    #[arg(long, value_parser = super::eval::parse_defuzz)]
    pub defuzz: Option<Sampling>,
    /// The evaluator.
    #[arg(long, value_enum, default_value_t = Engine::Reference)]
    pub engine: Engine,
}

/// Runs `faac surface`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let Some(program) = source::load(&args.file)? else {
        return Ok(ExitCode::from(1));
    };
    let map = source::find_map(&program, &args.file, &args.map)?;
    anyhow::ensure!(
        program.maps[map].inputs.len() == 2 && program.maps[map].outputs.len() == 1,
        "`faac surface` draws maps with two inputs and one output; `{}` is {}",
        args.map,
        Program::signature(&program.maps[map])
    );
    let declared = match program.maps[map].outputs[0].defuzzifier {
        Some(Defuzzifier::Integral { sampling, .. }) => Some(sampling),
        _ => None,
    };
    let mut system = program.maps[map].clone();
    if let Some(s) = args.defuzz {
        system.set_sampling(s);
    }
    let csv = match args.engine {
        Engine::Reference => {
            surface_csv(&program, map, args.grid, &|x0, x1| faac_dsl::eval::eval(&system, &[x0, x1])[0])
        }
        Engine::Compiled => {
            let bytes = std::fs::read(&args.file)?;
            anyhow::ensure!(
                bytes == super::SHIPPED_RULES.as_bytes(),
                "`--engine compiled` evaluates the maps compiled into this binary from {}; `{}` differs from it \
                 (rebuild with `cargo build --release` after editing the shipped rules, or use `--engine reference`)",
                super::SHIPPED_RULES_NAME,
                args.file.display()
            );
            anyhow::ensure!(
                args.defuzz.is_none() || args.defuzz == declared,
                "`--engine compiled` has only the declared defuzzifier of `{}`; use `--engine reference` with `--defuzz`",
                args.map
            );
            let compiled = faac_control::maps::MAPS
                .iter()
                .find(|m| m.name == args.map)
                .ok_or_else(|| anyhow::anyhow!("map `{}` is not compiled into this binary", args.map))?;
            surface_csv(&program, map, args.grid, &compiled.eval)
        }
    };
    source::print_stdout(&csv)?;
    Ok(ExitCode::SUCCESS)
}

/// The `n` grid points spanning `[lo, hi]`, both ends included (`n ≥ 2`).
pub fn grid(lo: f64, hi: f64, n: u32) -> Vec<f64> {
    let last = n.saturating_sub(1).max(1);
    (0..n).map(|i| if i == last { hi } else { lo + f64::from(i) * (hi - lo) / f64::from(last) }).collect()
}

/// The CSV text of the surface of `map` evaluated by `eval`: header, then one row per grid point,
/// first input fastest.
pub fn surface_csv(program: &Program, map: MapId, n: u32, eval: &dyn Fn(f64, f64) -> f64) -> String {
    let m = &program.maps[map];
    let (v0, v1, output) = (&m.inputs[0], &m.inputs[1], &m.outputs[0]);
    let mut out = String::new();
    let _ = writeln!(out, "{},{},{}", v0.name, v1.name, output.name);
    let xs0 = grid(v0.lo, v0.hi, n);
    for x1 in grid(v1.lo, v1.hi, n) {
        for &x0 in &xs0 {
            let y = eval(x0, x1);
            let _ = writeln!(out, "{x0},{x1},{y}");
        }
    }
    out
}
