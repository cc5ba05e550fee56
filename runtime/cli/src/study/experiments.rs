//! The experiments of the study, one function each, each returning its results: the sensing
//! cases of Figs. 4–6 ([`fig_cases`]), the polishing pass of Table 9 / Fig. 8 ([`polishing`])
//! and the ablation sweep ([`ablation_sweep`]). They run on one [`Bench`] and together make the
//! [`Results`] that the plotting, writing and report stages read.

use std::io::IsTerminal as _;

use rayon::prelude::*;
use serde::Serialize;

use crate::study::engine::compile_program;
use crate::study::metrics::{segment, SegmentMetrics};
use crate::study::run::{Options, StudyError, ALL_VARIANTS, POLISH_CONTROLLERS};
use crate::study::setup::{
    case_letter, fig_scenario, polish_scenario, spec, steps, sweep_scenario, sweep_stiffnesses, Setup,
};
use crate::study::{SHIPPED_RULES, SHIPPED_RULES_NAME};
use faac_control::config::ControllerConfig;
use faac_control::plant::SensingCase;
use faac_control::sim::{simulate, Trace};
use faac_control::variants::VariantError;
use faac_dsl::ir::Program;

/// One row of the Figs. 4–6 metrics table.
#[derive(Debug, Clone, Serialize)]
pub struct FigRow {
    /// Sensing case letter.
    pub case: &'static str,
    /// Variant.
    pub controller: String,
    /// Contact stiffness (N/m).
    pub k_e: f64,
    /// Segment 1 (first F_d) or 2 (after the change).
    pub segment: u8,
    /// Desired force of the segment (N).
    pub f_d: f64,
    /// Metrics.
    pub m: SegmentMetrics,
}

/// One row of the polishing table.
#[derive(Debug, Clone, Serialize)]
pub struct PolishRow {
    /// Variant.
    pub controller: String,
    /// Metrics over the common contact window.
    pub m: SegmentMetrics,
}

/// One sweep run.
#[derive(Debug, Clone, Serialize)]
pub struct SweepRow {
    /// Variant.
    pub controller: String,
    /// Sensing case letter.
    pub case: &'static str,
    /// Contact stiffness (N/m).
    pub k_e: f64,
    /// Noise seed.
    pub seed: u64,
    /// Metrics.
    pub m: SegmentMetrics,
}

/// Per-variant summary of the sweep.
#[derive(Debug, Clone, Serialize)]
pub struct SweepSummary {
    /// Variant.
    pub controller: String,
    /// Runs.
    pub runs: usize,
    /// Median steady-state force STD (N), over the runs that made contact.
    pub median_ss_std: f64,
    /// Median steady-state STD per case A, B, C (N); NaN where the case was not run.
    pub median_ss_std_by_case: [f64; 3],
    /// Worst overshoot (%).
    pub worst_overshoot_pct: f64,
    /// Median overshoot (%).
    pub median_overshoot_pct: f64,
    /// Total contact losses.
    pub contact_losses: u64,
    /// Runs with at least one contact loss.
    pub runs_with_losses: usize,
    /// Diverged runs.
    pub diverged: usize,
    /// Runs that never touched the surface.
    pub no_contact: usize,
}

/// What every experiment runs on: the setup, the shipped rules and each controller, built once.
pub(super) struct Bench {
    /// The plant and scenario parameters.
    pub setup: Setup,
    /// The shipped rules (map universes for the map surfaces, variants for the report).
    pub program: Program,
    /// Controllers by variant name.
    configs: Vec<(String, ControllerConfig)>,
    /// Sample time (s), of the first controller.
    pub ts: f64,
    /// Contact threshold F_contact (N), of the first controller.
    pub f_contact: f64,
}

impl Bench {
    /// Compiles the shipped rules and builds the controllers of Figs. 4–6, then those of the
    /// polishing pass and every other variant.
    pub fn new(opts: &Options) -> Result<Self, StudyError> {
        let setup = Setup::new(opts.quick);
        let program = compile_program(SHIPPED_RULES_NAME, SHIPPED_RULES)?;
        let mut names: Vec<String> = opts.controllers.clone();
        for n in POLISH_CONTROLLERS.iter().chain(ALL_VARIANTS) {
            if !names.iter().any(|m| m == n) {
                names.push((*n).to_string());
            }
        }
        let configs: Vec<(String, ControllerConfig)> = names
            .iter()
            .map(|n| Ok((n.clone(), opts.engine.config(n)?)))
            .collect::<Result<_, VariantError>>()?;
        let ts = configs[0].1.params.sample_time;
        let f_contact = configs[0].1.params.f_contact;
        Ok(Bench { setup, program, configs, ts, f_contact })
    }

    /// The controller of variant `name` (the first controller for a name not built).
    pub fn config(&self, name: &str) -> &ControllerConfig {
        self.configs.iter().find(|(m, _)| m == name).map_or(&self.configs[0].1, |(_, c)| c)
    }
}

/// One run of Figs. 4–6.
pub(super) struct FigRun {
    /// Sensing case.
    pub case: SensingCase,
    /// Variant.
    pub controller: String,
    /// Contact stiffness (N/m).
    pub k_e: f64,
}

/// Results of Figs. 4–6.
pub(super) struct FigCases {
    /// The runs, by case, then controller, then stiffness.
    pub runs: Vec<FigRun>,
    /// One trace per run.
    pub traces: Vec<Trace>,
    /// Two rows per run, one per desired force.
    pub rows: Vec<FigRow>,
}

impl FigCases {
    /// The trace of the first run of `case`, `controller` and `k_e` (the first trace if none).
    pub fn trace(&self, case: SensingCase, controller: &str, k_e: f64) -> &Trace {
        let i = self
            .runs
            .iter()
            .position(|r| r.case == case && r.controller == controller && r.k_e == k_e)
            .unwrap_or(0);
        &self.traces[i]
    }
}

/// Figs. 4–6: every selected case × controller × stiffness, in parallel.
pub(super) fn fig_cases(bench: &Bench, opts: &Options) -> FigCases {
    let mut runs = Vec::new();
    for &case in &opts.cases {
        for c in &opts.controllers {
            for &k_e in &bench.setup.fig_stiffness {
                runs.push(FigRun { case, controller: c.clone(), k_e });
            }
        }
    }
    let traces: Vec<Trace> = runs
        .par_iter()
        .map(|r| simulate(bench.config(&r.controller), &fig_scenario(&bench.setup, bench.ts, r.k_e, r.case)))
        .collect();
    let rows = runs.iter().zip(&traces).flat_map(|(r, tr)| fig_segments(bench, r, tr)).collect();
    FigCases { runs, traces, rows }
}

/// The metrics of a Figs. 4–6 run before and after the change of F_d at half time.
fn fig_segments(bench: &Bench, run: &FigRun, tr: &Trace) -> [FigRow; 2] {
    let setup = &bench.setup;
    let half = steps(setup.fig_duration / 2.0, bench.ts);
    let (f1, f2) = setup.fig_forces;
    [(1u8, f1, 0..half), (2, f2, half..tr.f_true.len())].map(|(seg, f_d, range)| FigRow {
        case: case_letter(run.case),
        controller: run.controller.clone(),
        k_e: run.k_e,
        segment: seg,
        f_d,
        m: segment(&tr.f_true[range.clone()], bench.ts, &spec(setup, f_d, bench.f_contact))
            .with_state(tr.finite_over(range)),
    })
}

/// Results of the polishing pass, in [`POLISH_CONTROLLERS`] order.
pub(super) struct Polishing {
    /// One trace per controller.
    pub traces: Vec<Trace>,
    /// Metrics over the common contact window, from the end of the dwell.
    pub rows: Vec<PolishRow>,
    /// Time of the first sample at or above F_contact (s), if any.
    pub first_contacts: Vec<Option<f64>>,
}

/// The polishing pass of Table 9 / Fig. 8: one scenario, every polishing controller in parallel.
pub(super) fn polishing(bench: &Bench) -> Polishing {
    let setup = &bench.setup;
    let (ts, f_contact) = (bench.ts, bench.f_contact);
    let sc = polish_scenario(setup, ts);
    let traces: Vec<Trace> = POLISH_CONTROLLERS.par_iter().map(|c| simulate(bench.config(c), &sc)).collect();
    let window = steps(setup.polish_dwell, ts);
    let rows = POLISH_CONTROLLERS
        .iter()
        .zip(&traces)
        .map(|(c, tr)| PolishRow {
            controller: (*c).to_string(),
            m: {
                let range = window.min(tr.f_true.len())..tr.f_true.len();
                segment(&tr.f_true[range.clone()], ts, &spec(setup, setup.polish_force, f_contact))
                    .with_state(tr.finite_over(range))
            },
        })
        .collect();
    let first_contacts =
        traces.iter().map(|tr| tr.f_true.iter().position(|&f| f >= f_contact).map(|i| tr.t[i])).collect();
    Polishing { traces, rows, first_contacts }
}

/// Results of the ablation sweep.
pub(super) struct Sweep {
    /// Every run, by variant, case, stiffness, seed.
    pub rows: Vec<SweepRow>,
    /// One summary per variant, in [`ALL_VARIANTS`] order.
    pub summary: Vec<SweepSummary>,
}

/// The ablation sweep: every variant × case × log-spaced stiffness × seed, in parallel.
pub(super) fn ablation_sweep(bench: &Bench, opts: &Options) -> Sweep {
    let setup = &bench.setup;
    let jobs = sweep_jobs(setup, &opts.cases);
    let bar = progress_bar(jobs.len() as u64, opts.progress);
    bar.set_message("ablation sweep");
    let rows: Vec<SweepRow> = jobs
        .par_iter()
        .map(|&(v, case, k, seed)| {
            let tr = simulate(bench.config(v), &sweep_scenario(setup, bench.ts, k, case, seed));
            bar.inc(1);
            SweepRow {
                controller: v.to_string(),
                case: case_letter(case),
                k_e: k,
                seed,
                m: segment(&tr.f_true, bench.ts, &spec(setup, setup.sweep_force, bench.f_contact))
                    .with_state(tr.finite_over(0..tr.f_true.len())),
            }
        })
        .collect();
    bar.finish_and_clear();
    let variants: Vec<String> = ALL_VARIANTS.iter().map(|s| (*s).to_string()).collect();
    let summary = summarise(&rows, &variants);
    Sweep { rows, summary }
}

/// The sweep's runs: (variant, case, stiffness, seed); Case A is noise-free, so one seed.
fn sweep_jobs(setup: &Setup, cases: &[SensingCase]) -> Vec<(&'static str, SensingCase, f64, u64)> {
    let ks = sweep_stiffnesses(setup);
    let mut jobs = Vec::new();
    for v in ALL_VARIANTS {
        for &case in cases {
            let seeds = if case == SensingCase::Ideal { 1 } else { setup.sweep_seeds };
            for &k in &ks {
                for seed in 0..seeds {
                    jobs.push((*v, case, k, seed));
                }
            }
        }
    }
    jobs
}

/// A progress bar over `len` runs, drawn only when asked for and stdout is a terminal.
fn progress_bar(len: u64, show: bool) -> indicatif::ProgressBar {
    indicatif::ProgressBar::with_draw_target(
        Some(len),
        if show && std::io::stdout().is_terminal() {
            indicatif::ProgressDrawTarget::stdout()
        } else {
            indicatif::ProgressDrawTarget::hidden()
        },
    )
}

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Summarises sweep rows per variant, in `variants` order.
pub fn summarise(rows: &[SweepRow], variants: &[String]) -> Vec<SweepSummary> {
    variants
        .iter()
        .map(|v| {
            let mine: Vec<&SweepRow> = rows.iter().filter(|r| &r.controller == v).collect();
            let by_case = ["A", "B", "C"]
                .map(|c| median(mine.iter().filter(|r| r.case == c).map(|r| r.m.ss_std).collect()));
            SweepSummary {
                controller: v.clone(),
                runs: mine.len(),
                median_ss_std: median(mine.iter().map(|r| r.m.ss_std).collect()),
                median_ss_std_by_case: by_case,
                worst_overshoot_pct: mine.iter().map(|r| r.m.overshoot_pct).fold(0.0, f64::max),
                median_overshoot_pct: median(mine.iter().map(|r| r.m.overshoot_pct).collect()),
                contact_losses: mine.iter().map(|r| u64::from(r.m.contact_losses)).sum(),
                runs_with_losses: mine.iter().filter(|r| r.m.contact_losses > 0).count(),
                diverged: mine.iter().filter(|r| r.m.diverged).count(),
                no_contact: mine.iter().filter(|r| r.m.first_contact.is_none()).count(),
            }
        })
        .collect()
}

/// Everything the experiments produced, with what they ran on: the one value the plotting,
/// writing and report stages read.
pub(super) struct Results {
    /// Setup, rules and controllers.
    pub bench: Bench,
    /// Figs. 4–6.
    pub figs: FigCases,
    /// Table 9 / Fig. 8.
    pub polish: Polishing,
    /// The ablation sweep.
    pub sweep: Sweep,
    /// Mechanism activity and universe coverage.
    pub mechanisms: crate::study::mechanisms::Mechanisms,
}
