//! The polishing pass of Table 9 / Fig. 8: one curved, lipped surface followed along taught
//! points, every polishing controller at its own sample time; metrics over the common window
//! after the dwell. Every controller repeats the pass on the setup's seeds (`Setup::seeds`),
//! all of them on the same noise sequence at a seed; the traces kept are the first seed's.

use rayon::prelude::*;
use serde::Serialize;

use crate::metrics::{segment, SegmentMetrics};
use crate::study::setup::bench::Bench;
use crate::study::setup::scenarios::{polish_scenario, spec, steps};
use faac_control::sim::{simulate, Trace};

/// One row of the polishing table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PolishRow {
    /// Variant.
    pub controller: String,
    /// Noise seed.
    pub seed: u64,
    /// Desired force (N).
    pub f_d: f64,
    /// Metrics over the common contact window.
    pub m: SegmentMetrics,
}

/// Results of the polishing pass, in [`Bench::polish_controllers`] order.
pub struct Polishing {
    /// The controllers.
    pub controllers: Vec<String>,
    /// One trace per controller, at the first seed.
    pub traces: Vec<Trace>,
    /// Metrics over the common contact window, from the end of the dwell: one row per
    /// controller and seed, controllers in order, seeds in order within each.
    pub rows: Vec<PolishRow>,
    /// Time of the first sample at or above F_contact (s), if any, at the first seed.
    pub first_contacts: Vec<Option<f64>>,
}

impl Polishing {
    /// The trace of `controller`, if it ran.
    pub fn trace(&self, controller: &str) -> Option<&Trace> {
        self.controllers.iter().position(|c| c == controller).map(|i| &self.traces[i])
    }
}

/// The polishing pass of Table 9 / Fig. 8: one scenario (at each controller's own rate), every
/// polishing controller at every seed, in parallel.
pub fn polishing(bench: &Bench) -> Polishing {
    let setup = &bench.setup;
    let controllers = bench.polish_controllers();
    let jobs: Vec<(&String, u64)> =
        controllers.iter().flat_map(|c| setup.seeds().into_iter().map(move |s| (c, s))).collect();
    let done: Vec<(PolishRow, Option<Trace>)> = jobs
        .par_iter()
        .map(|&(c, seed)| {
            let tr = simulate(bench.config(c), &polish_scenario(setup, bench.ts(c), seed));
            let (ts, f_contact) = (bench.ts(c), bench.f_contact(c));
            let range = steps(setup.polish_dwell, ts).min(tr.f_true.len())..tr.f_true.len();
            let row = PolishRow {
                controller: c.clone(),
                seed,
                f_d: setup.polish_force,
                m: segment(&tr.f_true[range.clone()], ts, &spec(setup, setup.polish_force, f_contact))
                    .with_state(tr.finite_over(range)),
            };
            (row, (seed == setup.seed).then_some(tr))
        })
        .collect();
    let mut out = Polishing { controllers, traces: Vec::new(), rows: Vec::new(), first_contacts: Vec::new() };
    for (row, trace) in done {
        if let Some(tr) = trace {
            let f_contact = bench.f_contact(&row.controller);
            out.first_contacts.push(tr.f_true.iter().position(|&f| f >= f_contact).map(|i| tr.t[i]));
            out.traces.push(tr);
        }
        out.rows.push(row);
    }
    out
}
