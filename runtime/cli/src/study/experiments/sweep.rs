//! The ablation sweep: every variant × sensing case × log-spaced contact stiffness × noise
//! seed on a flat surface at constant force, with one summary per variant.

use rayon::prelude::*;
use serde::Serialize;

use crate::metrics::{segment, SegmentMetrics};
use crate::study::setup::bench::Bench;
use crate::study::setup::options::Options;
use crate::study::setup::progress::Progress;
use crate::study::setup::scenarios::{case_letter, spec, sweep_scenario, sweep_stiffnesses, Setup};
use crate::study::setup::shard::Shard;
use faac_control::plant::SensingCase;
use faac_control::sim::simulate;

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

/// Results of the ablation sweep.
pub struct Sweep {
    /// Every run, by variant, case, stiffness, seed.
    pub rows: Vec<SweepRow>,
    /// One summary per variant, in file order.
    pub summary: Vec<SweepSummary>,
}

/// The ablation sweep: every variant × case × log-spaced stiffness × seed, in parallel.
pub fn ablation_sweep(bench: &Bench, opts: &Options) -> Sweep {
    Sweep::from_rows(sweep_rows(bench, opts, None), bench.variants())
}

impl Sweep {
    /// The sweep of `rows` (in job order), summarised per variant in `variants` order.
    pub fn from_rows(rows: Vec<SweepRow>, variants: &[String]) -> Self {
        let summary = summarise(&rows, variants);
        Sweep { rows, summary }
    }
}

/// The sweep's runs, all or `shard`'s part, in job order.
pub fn sweep_rows(bench: &Bench, opts: &Options, shard: Option<Shard>) -> Vec<SweepRow> {
    let setup = &bench.setup;
    let mut jobs = sweep_jobs(setup, bench.variants(), &opts.cases);
    if let Some(s) = shard {
        jobs = s.select(jobs);
    }
    let bar = Progress::new("ablation sweep", jobs.len() as u64, opts.progress);
    let rows: Vec<SweepRow> = jobs
        .par_iter()
        .map(|&(v, case, k, seed)| {
            let (ts, f_contact) = (bench.ts(v), bench.f_contact(v));
            let tr = simulate(bench.config(v), &sweep_scenario(setup, ts, k, case, seed));
            bar.inc();
            SweepRow {
                controller: v.to_string(),
                case: case_letter(case),
                k_e: k,
                seed,
                m: segment(&tr.f_true, ts, &spec(setup, setup.sweep_force, f_contact))
                    .with_state(tr.finite_over(0..tr.f_true.len())),
            }
        })
        .collect();
    bar.finish();
    rows
}

/// The sweep's runs: (variant, case, stiffness, seed); Case A is noise-free, so one seed.
pub fn sweep_jobs<'a>(
    setup: &Setup,
    variants: &'a [String],
    cases: &[SensingCase],
) -> Vec<(&'a str, SensingCase, f64, u64)> {
    let ks = sweep_stiffnesses(setup);
    let mut jobs = Vec::new();
    for v in variants {
        for &case in cases {
            let seeds = if case == SensingCase::Ideal { 1 } else { setup.sweep_seeds };
            for &k in &ks {
                for seed in 0..seeds {
                    jobs.push((v.as_str(), case, k, seed));
                }
            }
        }
    }
    jobs
}

/// The median of the finite values of `v`; NaN when there are none.
pub fn median(mut v: Vec<f64>) -> f64 {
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
