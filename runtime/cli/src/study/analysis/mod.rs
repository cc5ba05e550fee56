//! The analyses: what the experiments' [`Results`](crate::study::experiments::Results) say about
//! the paper. The claims as tests on measured results ([`claims`]), the fairness settings
//! ([`fairness`]), the claims against the open choices ([`sensitivity`]), who ranks first over
//! feed × crown ([`scenario_map`]), what each scenario demands along the normal
//! ([`demands`]) and the mechanism activity and coverage across runs ([`mechanisms`]). The
//! fairness settings, the sensitivity points and the scenario map re-run experiments on changed
//! values: they call the experiments below them, never the report above.

pub mod claims;
pub mod demands;
pub mod fairness;
pub mod mechanisms;
pub mod scenario_map;
pub mod sensitivity;

use crate::study::analysis::claims::Verdict;
use crate::study::analysis::demands::Demands;
use crate::study::analysis::fairness::Fairness;
use crate::study::analysis::mechanisms::Mechanisms;
use crate::study::analysis::scenario_map::Cell;
use crate::study::analysis::sensitivity::Sensitivity;

/// Everything the analyses found: the one value, beside the results, that the report reads.
pub struct Analyses {
    /// Every claim's verdict on the study's own results.
    pub claims: Vec<Verdict>,
    /// The fairness settings beside the literal choices.
    pub fairness: Fairness,
    /// What each scenario demands along the normal; `None` without a variant.
    pub demands: Option<Demands>,
    /// Mechanism activity across runs, ablations against `faac`, pooled coverage.
    pub mechanisms: Mechanisms,
    /// The sensitivity study, if it ran.
    pub sensitivity: Option<Sensitivity>,
    /// The scenario map, if it ran.
    pub scenario_map: Option<Vec<Cell>>,
}
