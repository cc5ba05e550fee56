//! `faac replay RUN_DIR`: a controller re-run open loop over a recorded run's measured forces
//! and poses ([`faac_cli::replay`]), its commands and parameters written beside the recorded
//! ones into a new folder (`out/replays/<UTC time>`, or `--out`).
//!
//! The controller is the run's (its variant, and its rules file when the run had `--rules`:
//! the copy in the run folder) unless `--controller NAME` (another variant) or `--rules FILE`
//! (a .fz, .fll or .fis file, run by the reference evaluator) says otherwise.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;

use faac_cli::engine::Engine;
use faac_cli::out_dir::{check_no_symlink, same_file, OutDir, Writer, REPLAYS};
use faac_cli::replay::{replay, ReplaySummary};
use faac_cli::run_record::{read_record, RunRecord};
use faac_cli::{stderrln, stdoutln};

/// Arguments of `faac replay`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run folder (`faac run`'s output: trace.csv and replay.json).
    run_dir: PathBuf,
    /// Rules file (.fz, .fll or .fis): its variant runs with the reference evaluator
    /// [default: the run's rules: the compiled variants, or the run's own --rules copy].
    #[arg(long)]
    rules: Option<PathBuf>,
    /// The variant to replay [default: the run's].
    #[arg(long)]
    controller: Option<String>,
    /// Output folder (replay.csv, summary.json, manifest.json) [default: a new folder
    /// out/replays/<UTC time>, never reused]. A folder that holds a replay's results is
    /// refused unless --force; the run folder itself always.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace the results in --out (never through a symbolic link).
    #[arg(long)]
    force: bool,
}

/// The engine: `--rules`, else the run's rules copy, else the compiled variants.
fn engine(args: &Args, record: &RunRecord) -> anyhow::Result<Engine> {
    match (&args.rules, &record.rules) {
        (Some(path), _) => Engine::reference_of(Some(path)),
        (None, Some(name)) => {
            let path = args.run_dir.join(name);
            Engine::reference_of(Some(&path))
                .context("the run's rules copy (give --rules FILE to replay other rules)")
        }
        (None, None) => Ok(Engine::Compiled),
    }
}

/// The output folder, checked (and refused when it is the run folder), then created.
fn out_dir(args: &Args) -> anyhow::Result<OutDir> {
    match &args.out {
        Some(dir) => {
            anyhow::ensure!(
                !same_file(dir, &args.run_dir),
                "--out {} is the run folder: a replay never writes into the run it replays; choose another --out",
                dir.display()
            );
            Ok(OutDir::check(dir, Writer::Replay, args.force)?.create()?)
        }
        None => {
            check_no_symlink(&Path::new("out").join(REPLAYS))?;
            Ok(OutDir::new_replay(Path::new("out"))?)
        }
    }
}

/// Runs `faac replay`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    check_no_symlink(&args.run_dir)?;
    anyhow::ensure!(
        args.run_dir.is_dir(),
        "{}: not a folder\n    hint: give the folder `faac run` wrote (out/runs/<UTC time>, or its --out)",
        args.run_dir.display()
    );
    let record = read_record(&args.run_dir)?;
    let engine = engine(&args, &record)?;
    let name = args.controller.clone().unwrap_or_else(|| record.controller.clone());
    let cfg = engine.config(&name).with_context(|| format!("no variant `{name}` to replay"))?;
    anyhow::ensure!(
        cfg.params.sample_time.to_bits() == record.sample_time.to_bits(),
        "variant `{name}` steps every {} s, the run every {} s: a replay steps once per recorded cycle; choose a variant of the run's sample time",
        cfg.params.sample_time,
        record.sample_time
    );
    let mut dir = out_dir(&args)?;
    let mut summary: Option<ReplaySummary> = None;
    dir.write("replay.csv", |p| -> anyhow::Result<()> {
        let mut w = std::io::BufWriter::new(std::fs::OpenOptions::new().write(true).open(p)?);
        summary = Some(replay(&args.run_dir, &record, cfg, &mut w)?);
        w.into_inner().map_err(|e| e.into_error())?.sync_data()?;
        Ok(())
    })?;
    let summary = summary.context("the replay wrote nothing")?;
    let json = serde_json::json!({
        "run": args.run_dir.display().to_string(),
        "recorded_controller": record.controller,
        "engine": engine.name(),
        "rules": args.rules.as_ref().map(|p| p.display().to_string()).or(record.rules.clone()),
        "summary": summary,
        "bit_identical": summary.bit_identical(),
    });
    dir.write_bytes("summary.json", serde_json::to_string_pretty(&json)?.as_bytes())?;
    let out = dir.root().to_path_buf();
    dir.finish(Some(serde_json::json!({ "run": args.run_dir.display().to_string(), "controller": name })))?;
    stdoutln!(
        "replayed `{name}` ({}) over {} recorded cycles of `{}`:\n{}",
        engine.name(),
        summary.rows,
        record.controller,
        summary.table()
    )?;
    let verdict =
        if summary.bit_identical() { "every command and parameter bit-identical" } else { "differs" };
    stderrln!("{verdict}; results in {}", out.display())?;
    Ok(ExitCode::SUCCESS)
}
