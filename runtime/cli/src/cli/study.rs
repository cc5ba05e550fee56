//! `faac study`: the comparative simulation study (Figs. 4–6, Table 9, Fig. 8, ablation sweep).

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::Context as _;
use faac_cli::study::engine::{program_of, Engine, Rules};
use faac_cli::study::run::{self, parse_case, Options, FIG_CONTROLLERS};
use faac_control::plant::SensingCase;

/// Which evaluator provides the maps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EngineArg {
    /// The maps compiled into the binary (`include_fz!`).
    Compiled,
    /// The reference evaluator interpreting `--rules`.
    Reference,
}

/// Arguments of `faac study`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output folder.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Sensing cases, comma-separated (A, B, C).
    #[arg(long, value_delimiter = ',', value_parser = parse_case_arg, default_value = "A,B,C")]
    pub cases: Vec<SensingCase>,
    /// Controllers drawn in Figs. 4–6, comma-separated: any variant the rules declare (every
    /// variant runs in every experiment and the sweep).
    #[arg(long, value_delimiter = ',', value_parser = parse_controller, default_value = "aac1,faac_m,faac")]
    pub controllers: Vec<String>,
    /// Short runs and a thin sweep (for a quick look and the tests).
    #[arg(long)]
    pub quick: bool,
    /// Rules file, interpreted by the reference evaluator (implies `--engine reference`).
    #[arg(long)]
    pub rules: Option<PathBuf>,
    /// Map evaluator [default: compiled, or reference with `--rules`].
    #[arg(long, value_enum)]
    pub engine: Option<EngineArg>,
}

fn parse_case_arg(s: &str) -> Result<SensingCase, String> {
    parse_case(s).ok_or_else(|| format!("unknown sensing case `{s}` (expected A, B or C)"))
}

fn parse_controller(s: &str) -> Result<String, String> {
    let s = s.trim();
    let mut chars = s.chars();
    let first_ok = chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    if first_ok && chars.all(|c| c.is_ascii_alphanumeric() || c == '_') {
        Ok(s.to_string())
    } else {
        Err(format!("`{s}` is not a variant name (letters, digits and `_`, not starting with a digit)"))
    }
}

/// The reference engine over the rules file `rules` (the shipped rules when `None`): the
/// study's `--engine reference` and `faac run --rules`.
pub fn reference_engine(rules: Option<&std::path::Path>) -> anyhow::Result<Engine> {
    let rules = match rules {
        Some(p) => {
            let s = faac_cli::rules::read(p).with_context(|| format!("cannot read {}", p.display()))?;
            let program = Arc::new(program_of(&s.name, &s.text, s.compiled)?);
            Rules { name: s.name, text: s.text, program }
        }
        None => Rules::shipped()?,
    };
    Ok(Engine::Reference(Arc::new(rules)))
}

/// Runs `faac study`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let engine = match (args.engine, &args.rules) {
        (Some(EngineArg::Compiled), Some(_)) => anyhow::bail!(
            "--rules is interpreted by the reference evaluator: drop --engine compiled (the compiled \
             engine runs the rules built into this binary, rules/faac.fz)"
        ),
        (Some(EngineArg::Compiled), None) | (None, None) => Engine::Compiled,
        (Some(EngineArg::Reference), _) | (None, Some(_)) => reference_engine(args.rules.as_deref())?,
    };
    let mut cases = args.cases;
    cases.dedup();
    let opts = Options {
        out: args.out,
        cases,
        controllers: args.controllers,
        quick: args.quick,
        engine,
        progress: true,
    };
    let o = run::run(&opts)?;
    println!("report: {}", o.report_md.display());
    println!("        {}", o.report_html.display());
    println!(
        "{} files; simulation {:.2} s, sweep {:.2} s, plotting {:.2} s, writing {:.2} s, total {:.2} s ({} threads)",
        o.files.len(),
        o.timing.simulation,
        o.timing.sweep,
        o.timing.plotting,
        o.timing.writing,
        o.timing.total,
        o.timing.threads
    );
    Ok(ExitCode::SUCCESS)
}

/// The main job (`faac` with no subcommand): the full study into `out/`.
pub fn run_default() -> anyhow::Result<ExitCode> {
    run(Args {
        out: PathBuf::from("out"),
        cases: vec![SensingCase::Ideal, SensingCase::Noisy, SensingCase::Filtered],
        controllers: FIG_CONTROLLERS.iter().map(|s| (*s).to_string()).collect(),
        quick: false,
        rules: None,
        engine: None,
    })
}
