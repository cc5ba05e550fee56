//! Figs. 4–6: every selected sensing case × variant × contact stiffness, an approach, a contact
//! and a change of F_d at half time; two metric rows per run, one per desired force. Every
//! noisy run repeats on the setup's seeds (`Setup::seeds_for`), every controller at a seed on
//! the same noise sequence; the traces kept are the first seed's (the figures draw them).

use rayon::prelude::*;
use serde::Serialize;

use crate::metrics::{segment, SegmentMetrics};
use crate::study::setup::bench::Bench;
use crate::study::setup::options::Options;
use crate::study::setup::scenarios::{case_letter, fig_scenario, spec, steps};
use faac_control::plant::SensingCase;
use faac_control::sim::{simulate, Trace};

/// One row of the Figs. 4–6 metrics table.
#[derive(Debug, Clone, Serialize)]
pub struct FigRow {
    /// Sensing case letter.
    pub case: &'static str,
    /// Variant.
    pub controller: String,
    /// Contact stiffness (N/m).
    pub k_e: f64,
    /// Noise seed.
    pub seed: u64,
    /// Segment 1 (first F_d) or 2 (after the change).
    pub segment: u8,
    /// Desired force of the segment (N).
    pub f_d: f64,
    /// Metrics.
    pub m: SegmentMetrics,
}

/// One run of Figs. 4–6.
pub struct FigRun {
    /// Sensing case.
    pub case: SensingCase,
    /// Variant.
    pub controller: String,
    /// Contact stiffness (N/m).
    pub k_e: f64,
    /// Noise seed.
    pub seed: u64,
}

/// Results of Figs. 4–6.
pub struct FigCases {
    /// The runs at the first seed, by case, then controller, then stiffness.
    pub runs: Vec<FigRun>,
    /// One trace per run of `runs`.
    pub traces: Vec<Trace>,
    /// Two rows per run at every seed, one per desired force.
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

/// Figs. 4–6: every selected case × variant × stiffness × seed, in parallel (the figures draw
/// the selected controllers at the first seed).
pub fn fig_cases(bench: &Bench, opts: &Options) -> FigCases {
    let mut all = Vec::new();
    for &case in &opts.cases {
        for c in bench.variants() {
            for &k_e in &bench.setup.fig_stiffness {
                for seed in bench.setup.seeds_for(case) {
                    all.push(FigRun { case, controller: c.clone(), k_e, seed });
                }
            }
        }
    }
    let first = bench.setup.seed;
    let done: Vec<([FigRow; 2], Option<Trace>)> = all
        .par_iter()
        .map(|r| {
            let ts = bench.ts(&r.controller);
            let sc = fig_scenario(&bench.setup, ts, r.k_e, r.case, r.seed);
            let tr = simulate(bench.config(&r.controller), &sc);
            (fig_segments(bench, r, &tr), (r.seed == first).then_some(tr))
        })
        .collect();
    let mut out = FigCases { runs: Vec::new(), traces: Vec::new(), rows: Vec::new() };
    for (run, (rows, trace)) in all.into_iter().zip(done) {
        out.rows.extend(rows);
        if let Some(tr) = trace {
            out.runs.push(run);
            out.traces.push(tr);
        }
    }
    out
}

/// The metrics of a Figs. 4–6 run before and after the change of F_d at half time.
fn fig_segments(bench: &Bench, run: &FigRun, tr: &Trace) -> [FigRow; 2] {
    let setup = &bench.setup;
    let (ts, f_contact) = (bench.ts(&run.controller), bench.f_contact(&run.controller));
    let half = steps(setup.fig_duration / 2.0, ts);
    let (f1, f2) = setup.fig_forces;
    [(1u8, f1, 0..half), (2, f2, half..tr.f_true.len())].map(|(seg, f_d, range)| FigRow {
        case: case_letter(run.case),
        controller: run.controller.clone(),
        k_e: run.k_e,
        seed: run.seed,
        segment: seg,
        f_d,
        m: segment(&tr.f_true[range.clone()], ts, &spec(setup, f_d, f_contact))
            .with_state(tr.finite_over(range)),
    })
}
