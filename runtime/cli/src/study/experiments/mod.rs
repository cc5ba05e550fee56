//! The experiments of the study, one module each, each returning its results: the sensing
//! cases of Figs. 4–6 ([`figs`]), the polishing pass of Table 9 / Fig. 8 ([`polishing`]), the
//! ablation sweep ([`sweep`]) and the mechanisms experiment ([`mechanisms`]). They run on one
//! `setup::bench::Bench` and together make the [`Results`] that the analyses and the report
//! read.

pub mod figs;
pub mod mechanisms;
pub mod polishing;
pub mod regime;
pub mod sweep;

use crate::study::experiments::figs::FigCases;
use crate::study::experiments::mechanisms::MechRuns;
use crate::study::experiments::polishing::Polishing;
use crate::study::experiments::regime::RegimeRuns;
use crate::study::experiments::sweep::Sweep;
use crate::study::setup::bench::Bench;

/// Everything the experiments ran, with what they ran on: the one value the analyses and the
/// report read.
pub struct Results {
    /// Setup, rules and controllers.
    pub bench: Bench,
    /// Figs. 4–6.
    pub figs: FigCases,
    /// Table 9 / Fig. 8.
    pub polish: Polishing,
    /// The ablation sweep.
    pub sweep: Sweep,
    /// The mechanisms experiment's runs.
    pub mechanisms: MechRuns,
    /// `faac` under each ε combination in the mechanisms experiment's scenarios.
    pub regime: RegimeRuns,
}
