//! The driver of the study: it calls the stages in order, each reading what the one below
//! produced (`study::stages::STAGES`): the setup and the controllers (`setup`), the experiments
//! into one `Results` (`experiments`), the analyses of those results (`analysis`), then the
//! figures, the data files and the report (`report`).
//!
//! Controllers differ only by their variant in the rules file: the setup is shared by all of
//! them.

use std::path::PathBuf;
use std::time::Instant;

use crate::study::analysis::claims;
use crate::study::analysis::demands::demands;
use crate::study::analysis::fairness::{fairness, Fairness};
use crate::study::analysis::mechanisms::{findings, Mechanisms};
use crate::study::analysis::scenario_map::{scenario_map, Axes, Cell};
use crate::study::analysis::sensitivity::{sensitivity, Design, Sensitivity};
use crate::study::analysis::tuning::{tuned_arm, Tuned};
use crate::study::analysis::Analyses;
use crate::study::experiments::figs::{fig_cases, FigCases, FigRow};
use crate::study::experiments::mechanisms::{mechanisms, MechRuns};
use crate::study::experiments::polishing::{polishing, PolishRow, Polishing};
use crate::study::experiments::regime::{regime, RegimeRuns};
use crate::study::experiments::sweep::{ablation_sweep, Sweep, SweepSummary};
use crate::study::experiments::Results;
use crate::study::report::evidence::write_evidence;
use crate::study::report::figures::draw;
use crate::study::report::files::{write_data, write_report, OutDir};
use crate::study::report::sections::{build_report, Timing};
use crate::study::report::sensitivity::{grid_figure, scenario_figure};
use crate::study::setup::bench::Bench;
use crate::study::setup::options::{Options, SensitivityRun, StudyError};

/// Everything a study run produced.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The report's path (`report.md`).
    pub report_md: PathBuf,
    /// The HTML report's path.
    pub report_html: PathBuf,
    /// Figs. 4–6 metrics.
    pub figs: Vec<FigRow>,
    /// Polishing metrics.
    pub polish: Vec<PolishRow>,
    /// Sweep summaries.
    pub sweep: Vec<SweepSummary>,
    /// The mechanisms experiment's runs.
    pub mechanisms: MechRuns,
    /// Timing.
    pub timing: Timing,
    /// Every file written, relative to the output folder.
    pub files: Vec<PathBuf>,
    /// Every claim at every fairness setting (the rows of `claims.csv`).
    pub claims: Vec<claims::ClaimRow>,
}

/// The study as `faac study` runs it: [`run`] under the output rule ([`crate::out_dir::guarded`]:
/// `opts.out` checked first, a previous study output replaced, anything else non-empty refused
/// unless `force`; the manifest written at the end).
pub fn run_guarded(opts: &Options, force: bool) -> Result<Outcome, StudyError> {
    crate::out_dir::guarded(
        &opts.out,
        crate::out_dir::Writer::Study,
        force,
        |o: &Outcome| o.files.clone(),
        || run(opts),
    )
}

/// Runs the whole study and writes every output into `opts.out`.
pub fn run(opts: &Options) -> Result<Outcome, StudyError> {
    let t_all = Instant::now();
    let dir = OutDir::create(&opts.out)?;
    let bench = Bench::new(opts)?;

    let u = unsharded(&bench, opts);
    let t_sweep = Instant::now();
    let sweep = ablation_sweep(&bench, opts);
    let sweep_time = t_sweep.elapsed().as_secs_f64();
    let t_sens = Instant::now();
    let sensitivity = Design::of(opts.sensitivity, opts.quick).map(|d| sensitivity(&bench, opts, d));
    let scenario_map = Axes::of(opts.sensitivity).map(|a| scenario_map(&bench, opts, &a, None));
    let sensitivity_time = t_sens.elapsed().as_secs_f64();
    let timing = Timing {
        simulation: u.simulation,
        sweep: sweep_time,
        mechanisms: u.mechanisms_time,
        sensitivity: sensitivity_time,
        plotting: 0.0,
        writing: 0.0,
        total: 0.0,
        threads: rayon::current_num_threads(),
    };
    let (res, an) = assemble(bench, u, sweep, sensitivity, scenario_map);
    write_outputs(res, &an, opts, dir, timing, t_all)
}

/// What a study run and a merge of shards both run whole: Figs. 4–6, the polishing pass and
/// the fairness settings (timed together as `simulation`), and the mechanisms experiment with
/// its findings.
pub(super) struct Unsharded {
    pub figs: FigCases,
    pub polish: Polishing,
    pub fairness: Fairness,
    pub tuning: Vec<Tuned>,
    pub mechanisms: MechRuns,
    pub regime: RegimeRuns,
    pub findings: Mechanisms,
    pub simulation: f64,
    pub mechanisms_time: f64,
}

/// Runs the experiments that are never split into shards, and the analyses of them that
/// re-run experiments (the fairness settings).
pub(super) fn unsharded(bench: &Bench, opts: &Options) -> Unsharded {
    let t_sim = Instant::now();
    let figs = fig_cases(bench, opts);
    let polish = polishing(bench);
    let mut fairness = fairness(bench, opts, &figs.rows, &polish.rows);
    let mut tuning = Vec::new();
    if opts.sensitivity == SensitivityRun::Full {
        let (setting, tuned) = tuned_arm(bench, opts);
        fairness.settings.push(setting);
        tuning = tuned;
    }
    let simulation = t_sim.elapsed().as_secs_f64();
    let t_mech = Instant::now();
    let mechanisms = mechanisms(bench, opts.quick, opts.progress);
    let regime = regime(bench, &mechanisms, opts.progress);
    let findings = findings(&mechanisms, bench.variants());
    let mechanisms_time = t_mech.elapsed().as_secs_f64();
    Unsharded { figs, polish, fairness, tuning, mechanisms, regime, findings, simulation, mechanisms_time }
}

/// The experiments' [`Results`] and the [`Analyses`] of a run, from its unsharded parts, its
/// sweep, and its sensitivity study and scenario map if they ran.
pub(super) fn assemble(
    bench: Bench,
    u: Unsharded,
    sweep: Sweep,
    sensitivity: Option<Sensitivity>,
    scenario_map: Option<Vec<Cell>>,
) -> (Results, Analyses) {
    let Unsharded { figs, polish, fairness, tuning, mechanisms, regime, findings, .. } = u;
    let claims = claims::evaluate(&figs.rows, &polish.rows);
    let settings: Vec<(&'static str, &[claims::Outcome])> =
        fairness.settings.iter().map(|s| (s.arm.id, s.outcomes.as_slice())).collect();
    let claim_rows = claims::rows(&settings);
    let demands = demands(&bench, &fairness, &mechanisms.setup);
    let regime_found = crate::study::analysis::regime::findings(&bench, &mechanisms, &regime);
    let res = Results { bench, figs, polish, sweep, mechanisms, regime };
    let an = Analyses {
        claims,
        claim_rows,
        fairness,
        tuning,
        demands,
        mechanisms: findings,
        regime: regime_found,
        sensitivity,
        scenario_map,
    };
    (res, an)
}

/// The figures, the data files and the report of `res` and `an`; `timing` gets the plotting,
/// writing and total times (from `t_all`).
pub(super) fn write_outputs(
    res: Results,
    an: &Analyses,
    opts: &Options,
    mut dir: OutDir,
    mut timing: Timing,
    t_all: Instant,
) -> Result<Outcome, StudyError> {
    let t_plot = Instant::now();
    dir.files.extend(draw(&res, an, opts)?);
    if let Some(s) = &an.sensitivity {
        dir.files.extend(grid_figure(s, dir.root)?.unwrap_or_default());
    }
    if let Some(cells) = &an.scenario_map {
        dir.files.extend(scenario_figure(cells, res.bench.variants(), dir.root)?);
    }
    timing.plotting = t_plot.elapsed().as_secs_f64();

    let t_write = Instant::now();
    write_data(&res, an, &opts.controllers, &mut dir)?;
    write_evidence(an, &res.bench.provenance, &mut dir)?;
    let (report_md, report_html) = write_report(&build_report(&res, an, opts, &timing), &mut dir)?;
    timing.writing = t_write.elapsed().as_secs_f64();
    timing.total = t_all.elapsed().as_secs_f64();
    dir.json("timing.json", &timing)?;
    let files = dir.files;
    Ok(Outcome {
        report_md,
        report_html,
        figs: res.figs.rows,
        polish: res.polish.rows,
        sweep: res.sweep.summary,
        mechanisms: res.mechanisms,
        timing,
        files,
        claims: an.claim_rows.clone(),
    })
}
