//! `faac study`: the comparative simulation study (Figs. 4–6, Table 9, Fig. 8, ablation sweep).

use std::path::PathBuf;
use std::process::ExitCode;

use faac_cli::engine::{Engine, EngineChoice};
use faac_cli::out_dir::{guarded, Writer};
use faac_cli::study::run;
use faac_cli::study::setup::bench::FIG_CONTROLLERS;
use faac_cli::study::setup::options::{Options, SensitivityRun};
use faac_cli::study::setup::scenarios::parse_case;
use faac_cli::study::setup::shard::Shard;
use faac_control::plant::SensingCase;

/// Arguments of `faac study`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    /// `merge`: join the folders of `--shard` runs.
    #[command(subcommand)]
    pub merge: Option<MergeCommand>,
    /// Output folder: absent, empty, or a previous output of `faac study` (its manifest.json
    /// says so), which is replaced; any other non-empty folder is refused unless --force.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Write into a non-empty --out that no `faac study` wrote (never through a symbolic link).
    #[arg(long)]
    pub force: bool,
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
    pub engine: Option<EngineChoice>,
    /// The full sensitivity study (every open choice over its range, the two most influential
    /// jointly, a Latin hypercube over all) and the 5 × 4 scenario map; without it the study
    /// runs a small part (each choice at both ends, a 3 × 2 map).
    #[arg(long)]
    pub sensitivity: bool,
    /// Run only part K of N of the large experiments (sweep, sensitivity points, scenario
    /// map) into `--out`, for a batch-scheduler array; join the parts with `faac study merge`.
    #[arg(long, value_parser = Shard::parse, value_name = "K/N")]
    pub shard: Option<Shard>,
}

/// `faac study merge DIR... [--out DIR]`.
#[derive(Debug, clap::Subcommand)]
pub enum MergeCommand {
    /// Joins the output folders of `faac study --shard K/N` (every K of one N, same rules and
    /// options) into the outputs of one run.
    Merge {
        /// The shards' output folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder (never one of the shards' folders, nor inside one; the rule of
        /// `faac study --out`).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Write into a non-empty --out that no `faac study` wrote.
        #[arg(long)]
        force: bool,
    },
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

/// Runs `faac study`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(MergeCommand::Merge { dirs, out, force }) = args.merge {
        // Refused before a shard is read: the output must not destroy an input.
        faac_cli::out_dir::check_not_input(&out, &dirs)?;
        let o = guarded(
            &out,
            Writer::Merge,
            force,
            |o: &run::Outcome| o.files.clone(),
            || faac_cli::study::merge::merge(&dirs, out.clone(), true),
        )?;
        print_outcome(&o)?;
        return Ok(ExitCode::SUCCESS);
    }
    let engine = Engine::of_options(args.engine, args.rules.as_deref(), faac_cli::engine::read_rules)?;
    let mut cases = args.cases;
    cases.dedup();
    let opts = Options {
        out: args.out,
        cases,
        controllers: args.controllers,
        quick: args.quick,
        engine,
        progress: true,
        sensitivity: if args.sensitivity { SensitivityRun::Full } else { SensitivityRun::Default },
    };
    if let Some(shard) = args.shard {
        let files = guarded(&opts.out, Writer::Shard, args.force, Clone::clone, || {
            faac_cli::study::merge::run_shard(&opts, shard)
        })?;
        faac_cli::stdoutln!(
            "shard {}/{}: {} files in {}; join with `faac study merge`",
            shard.k,
            shard.n,
            files.len(),
            opts.out.display()
        )?;
        return Ok(ExitCode::SUCCESS);
    }
    let o = run::run_guarded(&opts, args.force)?;
    print_outcome(&o)?;
    Ok(ExitCode::SUCCESS)
}

fn print_outcome(o: &run::Outcome) -> anyhow::Result<()> {
    faac_cli::stdoutln!("report: {}", o.report_md.display())?;
    faac_cli::stdoutln!("        {}", o.report_html.display())?;
    faac_cli::stdoutln!(
        "{} files; simulation {:.2} s, sweep {:.2} s, mechanisms {:.2} s, sensitivity {:.2} s, plotting {:.2} s, writing {:.2} s, total {:.2} s ({} threads)",
        o.files.len(),
        o.timing.simulation,
        o.timing.sweep,
        o.timing.mechanisms,
        o.timing.sensitivity,
        o.timing.plotting,
        o.timing.writing,
        o.timing.total,
        o.timing.threads
    )?;
    Ok(())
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
        sensitivity: false,
        shard: None,
        merge: None,
        force: false,
    })
}
