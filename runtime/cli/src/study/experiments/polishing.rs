//! The polishing pass of Table 9 / Fig. 8: one curved, lipped surface followed along taught
//! points, every polishing controller at its own sample time; metrics over the common window
//! after the dwell.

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
    /// Metrics over the common contact window.
    pub m: SegmentMetrics,
}

/// Results of the polishing pass, in [`Bench::polish_controllers`] order.
pub struct Polishing {
    /// The controllers.
    pub controllers: Vec<String>,
    /// One trace per controller.
    pub traces: Vec<Trace>,
    /// Metrics over the common contact window, from the end of the dwell.
    pub rows: Vec<PolishRow>,
    /// Time of the first sample at or above F_contact (s), if any.
    pub first_contacts: Vec<Option<f64>>,
}

impl Polishing {
    /// The trace of `controller`, if it ran.
    pub fn trace(&self, controller: &str) -> Option<&Trace> {
        self.controllers.iter().position(|c| c == controller).map(|i| &self.traces[i])
    }
}

/// The polishing pass of Table 9 / Fig. 8: one scenario (at each controller's own rate), every
/// polishing controller in parallel.
pub fn polishing(bench: &Bench) -> Polishing {
    let setup = &bench.setup;
    let controllers = bench.polish_controllers();
    let traces: Vec<Trace> = controllers
        .par_iter()
        .map(|c| simulate(bench.config(c), &polish_scenario(setup, bench.ts(c))))
        .collect();
    let rows = controllers
        .iter()
        .zip(&traces)
        .map(|(c, tr)| {
            let (ts, f_contact) = (bench.ts(c), bench.f_contact(c));
            let range = steps(setup.polish_dwell, ts).min(tr.f_true.len())..tr.f_true.len();
            PolishRow {
                controller: c.clone(),
                m: segment(&tr.f_true[range.clone()], ts, &spec(setup, setup.polish_force, f_contact))
                    .with_state(tr.finite_over(range)),
            }
        })
        .collect();
    let first_contacts = controllers
        .iter()
        .zip(&traces)
        .map(|(c, tr)| tr.f_true.iter().position(|&f| f >= bench.f_contact(c)).map(|i| tr.t[i]))
        .collect();
    Polishing { controllers, traces, rows, first_contacts }
}
