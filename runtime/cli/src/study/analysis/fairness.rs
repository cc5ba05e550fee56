//! One fairness rule for the values the paper leaves open, applied to every controller alike
//! and shown beside the literal choices of the rules (docs/study.md, "The fairness rule"); the
//! report's section is `report::fairness`.
//!
//! The rule: **every open contact-axis damping is critical at the scenario's nominal contact
//! stiffness.** A controller whose initial damping the paper does not state starts each contact
//! with λ_D,3(0) = 2ζ·√(λ_M,3(0)·(K + k_e)), ζ = 1, from its own initial mass and its stiffness
//! in contact (K = 0 for FAAC's family, Algorithm 2); the axes across the contact, which touch
//! nothing, get λ_D = 2ζ·√(λ_M·λ_K) from their own mass and stiffness. The paper states AAC 1's
//! and AAC 2's (M, D) (§5.1), so the rule leaves them as stated; it sets only what is open, and
//! the same way for every controller that has it open. ζ = 1 is the textbook boundary between
//! an oscillating and a creeping contact, fixed before any run; nothing in it is chosen per
//! controller or by outcome.
//!
//! Three settings run side by side on the claim controllers: the rules as written with AAC's
//! Δ_r from the rules (`aac_ref_offset`), the rules as written with Δ_r from each scenario
//! (the study's default, `setup::scenarios::teach`), and the rule on top of the latter.

use serde::Serialize;

use crate::study::analysis::claims::{self, Verdict};
use crate::study::experiments::figs::{fig_cases, FigRow};
use crate::study::experiments::polishing::{polishing, PolishRow};
use crate::study::setup::bench::Bench;
use crate::study::setup::options::Options;
use crate::study::setup::scenarios::Setup;
use faac_control::config::ControllerConfig;

/// The damping ratio the rule sets.
pub const ZETA: f64 = 1.0;

/// What the rule sets on one contact stiffness.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RuleValues {
    /// Where the stiffness comes from (a Figs. 4–6 column, the polishing panel).
    pub scenario: String,
    /// Nominal contact stiffness (N/m).
    pub k_e: f64,
    /// λ_D,3(0) (N·s/m).
    pub lambda_d3_init: f64,
    /// r_IMD = λ_D,3(0)/λ_M,3(0) that follows (1/s).
    pub r_imd: f64,
    /// λ_D across the contact (N·s/m).
    pub lambda_d_trans: f64,
}

impl RuleValues {
    /// The schema overrides that apply these values.
    fn overrides(&self) -> Vec<(String, f64)> {
        vec![("lambda_d3_init".into(), self.lambda_d3_init), ("lambda_d_trans".into(), self.lambda_d_trans)]
    }
}

/// The rule's values on stiffness `k_e`, from the parameters of a controller whose initial
/// damping is open (the shared operating point).
pub fn rule_values(open: &ControllerConfig, scenario: &str, k_e: f64) -> RuleValues {
    let p = &open.params;
    let lambda_d3_init = 2.0 * ZETA * (p.lambda_m3_init * k_e).sqrt();
    RuleValues {
        scenario: scenario.into(),
        k_e,
        lambda_d3_init,
        r_imd: lambda_d3_init / p.lambda_m3_init,
        lambda_d_trans: 2.0 * ZETA * (p.lambda_m_trans * p.lambda_k_trans).sqrt(),
    }
}

/// One setting's results.
#[derive(Debug, Clone)]
pub struct Setting {
    /// Short identifier (CSV).
    pub id: &'static str,
    /// What it sets.
    pub label: &'static str,
    /// Table 9 rows.
    pub polish: Vec<PolishRow>,
    /// Every claim's verdict.
    pub verdicts: Vec<Verdict>,
    /// Why it could not run (a value the rules' checks refuse).
    pub refused: Option<String>,
}

/// The comparison.
#[derive(Debug, Clone)]
pub struct Fairness {
    /// What the rule sets, per nominal stiffness; empty when no claim controller has an open
    /// initial damping.
    pub values: Vec<RuleValues>,
    /// The rules' Δ_r, the literal choices, the rule.
    pub settings: Vec<Setting>,
    /// The claim controllers as the rule builds them for the polishing panel.
    pub rule_configs: Vec<(String, ControllerConfig)>,
}

/// Runs the three settings; `figs` and `polish` are the study's own results (the literal
/// setting), so that setting is not run twice.
pub fn fairness(base: &Bench, opts: &Options, figs: &[FigRow], polish: &[PolishRow]) -> Fairness {
    let names = base.claim_controllers();
    let literal = Setting {
        id: "literal",
        label: "rules as written, Δ_r from each scenario (the study's results)",
        polish: polish.iter().filter(|p| names.contains(&p.controller.as_str())).cloned().collect(),
        verdicts: claims::evaluate(figs, polish),
        refused: None,
    };
    let mut rules_setup = base.setup.clone();
    rules_setup.teach_ratio = None;
    let rules_offset =
        run_setting("rules_offset", "rules as written, Δ_r = the rules' aac_ref_offset", || {
            let b = base.for_point(&opts.engine, &[], rules_setup.clone(), &names)?;
            Ok((fig_cases(&b, opts).rows, polishing(&b).rows))
        });
    let open = names.iter().map(|n| base.config(n)).find(|c| c.fixed.lambda_d3.is_none());
    let Some(open) = open else {
        return Fairness {
            values: Vec::new(),
            settings: vec![rules_offset, literal],
            rule_configs: Vec::new(),
        };
    };
    let setup = &base.setup;
    let columns: Vec<RuleValues> = setup
        .fig_stiffness
        .iter()
        .map(|&k| rule_values(open, &format!("Figs. 4–6 at k_e = {k:.0e} N/m"), k))
        .collect();
    let panel = rule_values(open, "polishing panel", setup.polish_stiffness);
    let rule = run_setting("rule", "the fairness rule: open dampings critical at the nominal k_e", || {
        let mut fig_rows = Vec::new();
        for v in &columns {
            let column = Setup { fig_stiffness: vec![v.k_e], ..setup.clone() };
            let b = base.for_point(&opts.engine, &v.overrides(), column, &names)?;
            fig_rows.extend(fig_cases(&b, opts).rows);
        }
        let b = base.for_point(&opts.engine, &panel.overrides(), setup.clone(), &names)?;
        Ok((fig_rows, polishing(&b).rows))
    });
    let rule_configs = names
        .iter()
        .filter_map(|n| Some(((*n).to_string(), opts.engine.config_with(n, &panel.overrides()).ok()?)))
        .collect();
    let mut values = columns;
    values.push(panel);
    Fairness { values, settings: vec![rules_offset, literal, rule], rule_configs }
}

fn run_setting(
    id: &'static str,
    label: &'static str,
    run: impl FnOnce() -> Result<(Vec<FigRow>, Vec<PolishRow>), faac_control::variants::VariantError>,
) -> Setting {
    match run() {
        Ok((figs, polish)) => {
            let verdicts = claims::evaluate(&figs, &polish);
            Setting { id, label, polish, verdicts, refused: None }
        }
        Err(e) => {
            Setting { id, label, polish: Vec::new(), verdicts: Vec::new(), refused: Some(e.to_string()) }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_is_critical_damping_from_the_controllers_own_mass() {
        let faac = faac_control::variants::config("faac").unwrap();
        let v = rule_values(&faac, "panel", 3e4);
        let p = &faac.params;
        // ζ = D/(2√(M k)) = 1 on the contact axis and D/(2√(M K)) = 1 across it.
        assert!((v.lambda_d3_init / (2.0 * (p.lambda_m3_init * 3e4).sqrt()) - 1.0).abs() < 1e-12);
        assert!(
            (v.lambda_d_trans / (2.0 * (p.lambda_m_trans * p.lambda_k_trans).sqrt()) - 1.0).abs() < 1e-12
        );
        assert!((v.r_imd * p.lambda_m3_init - v.lambda_d3_init).abs() < 1e-9);
        // Stiffer contact, more damping, as √k_e.
        let stiff = rule_values(&faac, "edge", 12e4);
        assert!((stiff.lambda_d3_init / v.lambda_d3_init - 2.0).abs() < 1e-12);
    }
}
