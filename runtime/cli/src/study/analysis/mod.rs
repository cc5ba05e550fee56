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
pub mod regime;
pub mod scenario_map;
pub mod sensitivity;
pub mod tuning;

use crate::study::analysis::claims::{ClaimRow, Outcome};
use crate::study::analysis::demands::Demands;
use crate::study::analysis::fairness::Fairness;
use crate::study::analysis::mechanisms::Mechanisms;
use crate::study::analysis::regime::RegimeFindings;
use crate::study::analysis::scenario_map::Cell;
use crate::study::analysis::sensitivity::Sensitivity;
use crate::study::analysis::tuning::Tuned;

/// Everything the analyses found: the one value, beside the results, that the report reads.
pub struct Analyses {
    /// Every claim's outcome on the study's own results (arm (a), the literal values).
    pub claims: Vec<Outcome>,
    /// Every claim at every fairness arm, Holm-adjusted together (`claims.csv`).
    pub claim_rows: Vec<ClaimRow>,
    /// The fairness arms beside the literal choices (arm (e) among them when it ran).
    pub fairness: Fairness,
    /// Arm (e)'s search per claim controller; empty when it did not run.
    pub tuning: Vec<Tuned>,
    /// What each scenario demands along the normal; `None` without a variant.
    pub demands: Option<Demands>,
    /// Mechanism activity across runs, ablations against `faac`, pooled coverage.
    pub mechanisms: Mechanisms,
    /// What the regime runs say (RQ-SFM under each ε combination, Table 6's evidence).
    pub regime: RegimeFindings,
    /// The sensitivity study, if it ran.
    pub sensitivity: Option<Sensitivity>,
    /// The scenario map, if it ran.
    pub scenario_map: Option<Vec<Cell>>,
}
