//! Fairness: the values the paper leaves open set by declared rules, each applied to every
//! controller it names alike, and shown side by side with Table 9 and every claim under each
//! (docs/study.md, "Fairness: five arms"); the report's section is `report::fairness`.
//!
//! The arms (each rule was committed before any run that used it; [`Arm::fixed_at`]):
//! - **(a) `literal`**: the rules as written, AAC's Δ_r from each scenario (the study's results);
//! - **(b) `rule_faac`**: every open contact-axis damping critical (ζ = 1) at the scenario's
//!   nominal contact stiffness: λ_D,3(0) = 2ζ·√(λ_M,3(0)·k_e) for FAAC's family (K = 0 in
//!   contact, Algorithm 2), and across the contact λ_D = 2ζ·√(λ_M·λ_K) for all four. The paper
//!   states AAC 1's and AAC 2's (M, D) (§5.1), so this arm leaves them;
//! - **(c) `rule_all`**: (b), and AAC 1's and AAC 2's stated contact-axis damping replaced by
//!   ζ = 1 as well: λ_D,3 = 2ζ·√(M·(K(0) + k_e)) from each one's stated mass M and its stiffness
//!   at contact onset K(0) (`aac_stiffness_init`);
//! - **(d) `agnostic`**: one damping for FAAC's family that does not know k_e: ζ = 1 at the
//!   nominal panel stiffness [`K_NOMINAL`] of `../shared/notes/hardware.md` §4/§6 (pad in series
//!   with a mid-panel, 10 N/mm), the same in every column and scenario; across the contact as (b);
//!   chosen from the hardware notes, before and without any outcome;
//! - **(e) `tuned`**: an equal tuning budget (`analysis::tuning`; `--sensitivity`
//!   only).
//!
//! A supplementary setting, `rules_offset`, runs the rules as written with the rules' own
//! `aac_ref_offset` as AAC's Δ_r.

use serde::Serialize;

use crate::study::analysis::claims::{self, Outcome};
use crate::study::experiments::figs::{fig_cases, FigRow};
use crate::study::experiments::polishing::{polishing, PolishRow};
use crate::study::setup::bench::Bench;
use crate::study::setup::options::Options;
use crate::study::setup::scenarios::Setup;
use faac_control::config::ControllerConfig;
use faac_control::variants::VariantError;

/// The damping ratio the rules set.
pub const ZETA: f64 = 1.0;

/// The k_e-agnostic arm's contact stiffness (N/m): the nominal panel of the hardware notes.
pub const K_NOMINAL: f64 = 1e4;

/// One arm: its identifier, what it sets, and the commit at which its rule was fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Arm {
    /// Short identifier (CSV).
    pub id: &'static str,
    /// What it sets.
    pub label: &'static str,
    /// The commit of this repository at which the arm's rule was fixed, before its first run.
    pub fixed_at: &'static str,
}

/// (a) The rules as written.
pub const LITERAL: Arm = Arm {
    id: "literal",
    label: "(a) the rules as written, AAC's Δ_r from each scenario (the study's results)",
    fixed_at: "b1357ee",
};
/// (b) ζ = 1 for FAAC's family at each scenario's k_e.
pub const RULE_FAAC: Arm = Arm {
    id: "rule_faac",
    label: "(b) open dampings critical at each scenario's k_e (FAAC's family; across the contact all four)",
    fixed_at: "b1357ee",
};
/// (c) ζ = 1 for every controller, AAC included.
pub const RULE_ALL: Arm = Arm {
    id: "rule_all",
    label: "(c) (b), and AAC 1's and AAC 2's contact damping critical too, from their stated mass and K(0)",
    fixed_at: "8fb7eb0",
};
/// (d) One k_e-agnostic damping for FAAC's family.
pub const AGNOSTIC: Arm = Arm {
    id: "agnostic",
    label: "(d) FAAC's family critically damped at the nominal panel k_e = 1e4 N/m in every column",
    fixed_at: "8fb7eb0",
};
/// The supplementary setting: the rules' own Δ_r.
pub const RULES_OFFSET: Arm = Arm {
    id: "rules_offset",
    label: "supplementary: the rules as written, AAC's Δ_r = the rules' aac_ref_offset",
    fixed_at: "b1357ee",
};

/// What a rule sets on one contact stiffness.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RuleValues {
    /// The arm.
    pub arm: &'static str,
    /// Where the stiffness comes from (a Figs. 4–6 column, the polishing panel).
    pub scenario: String,
    /// Contact stiffness the rule uses (N/m).
    pub k_e: f64,
    /// λ_D,3(0) of FAAC's family (N·s/m).
    pub lambda_d3_init: f64,
    /// r_IMD = λ_D,3(0)/λ_M,3(0) that follows (1/s).
    pub r_imd: f64,
    /// λ_D across the contact (N·s/m).
    pub lambda_d_trans: f64,
    /// AAC 1's and AAC 2's contact-axis damping (N·s/m), when the arm sets it.
    pub aac_d3: Option<(f64, f64)>,
}

impl RuleValues {
    /// The schema overrides that apply these values.
    fn overrides(&self) -> Vec<(String, f64)> {
        vec![("lambda_d3_init".into(), self.lambda_d3_init), ("lambda_d_trans".into(), self.lambda_d_trans)]
    }
}

/// Critical damping of mass `m` on stiffness `k`.
fn critical(m: f64, k: f64) -> f64 {
    2.0 * ZETA * (m * k).sqrt()
}

/// The rule's values on stiffness `k_e`, from the parameters of a controller whose initial
/// damping is open (the shared operating point); `aac` (AAC 1's and AAC 2's configurations) when
/// the arm damps them too.
pub fn rule_values(
    arm: &'static str,
    open: &ControllerConfig,
    aac: Option<(&ControllerConfig, &ControllerConfig)>,
    scenario: &str,
    k_e: f64,
) -> RuleValues {
    let p = &open.params;
    let lambda_d3_init = critical(p.lambda_m3_init, k_e);
    let aac_d = |c: &ControllerConfig| {
        critical(c.fixed.lambda_m3.unwrap_or(c.params.lambda_m3_init), c.params.aac_stiffness_init + k_e)
    };
    RuleValues {
        arm,
        scenario: scenario.into(),
        k_e,
        lambda_d3_init,
        r_imd: lambda_d3_init / p.lambda_m3_init,
        lambda_d_trans: critical(p.lambda_m_trans, p.lambda_k_trans),
        aac_d3: aac.map(|(a1, a2)| (aac_d(a1), aac_d(a2))),
    }
}

/// One arm's results.
#[derive(Debug, Clone)]
pub struct Setting {
    /// The arm.
    pub arm: Arm,
    /// Table 9 rows (every seed).
    pub polish: Vec<PolishRow>,
    /// Every claim's outcome.
    pub outcomes: Vec<Outcome>,
    /// Why it could not run (a value the rules' checks refuse).
    pub refused: Option<String>,
}

/// The comparison.
#[derive(Debug, Clone)]
pub struct Fairness {
    /// What the rules set, per arm and stiffness; empty when no claim controller has an open
    /// initial damping.
    pub values: Vec<RuleValues>,
    /// The arms, in order (a)–(d), then the supplementary setting, then (e) when it ran.
    pub settings: Vec<Setting>,
    /// The claim controllers as arm (b) builds them for the polishing panel.
    pub rule_configs: Vec<(String, ControllerConfig)>,
}

/// Runs the arms (a)–(d) and the supplementary setting; `figs` and `polish` are the study's own
/// results (arm (a)), so that arm is not run twice.
pub fn fairness(base: &Bench, opts: &Options, figs: &[FigRow], polish: &[PolishRow]) -> Fairness {
    let names = base.claim_controllers();
    let literal = Setting {
        arm: LITERAL,
        polish: polish.iter().filter(|p| names.contains(&p.controller.as_str())).cloned().collect(),
        outcomes: claims::evaluate(figs, polish),
        refused: None,
    };
    let mut rules_setup = base.setup.clone();
    rules_setup.teach_ratio = None;
    let rules_offset = run_setting(RULES_OFFSET, || {
        let b = base.for_point(&opts.engine, &[], rules_setup.clone(), &names)?;
        Ok((fig_cases(&b, opts).rows, polishing(&b).rows))
    });
    let open = names.iter().map(|n| base.config(n)).find(|c| c.fixed.lambda_d3.is_none());
    let Some(open) = open else {
        return Fairness {
            values: Vec::new(),
            settings: vec![literal, rules_offset],
            rule_configs: Vec::new(),
        };
    };
    let aacs = names.contains(&"aac1") && names.contains(&"aac2");
    let aac = aacs.then(|| (base.config("aac1"), base.config("aac2")));
    let setup = &base.setup;
    let columns = |arm, aac, k: Option<f64>| -> Vec<RuleValues> {
        let mut v: Vec<RuleValues> = setup
            .fig_stiffness
            .iter()
            .map(|&c| rule_values(arm, open, aac, &format!("Figs. 4–6 at k_e = {c:.0e} N/m"), k.unwrap_or(c)))
            .collect();
        v.push(rule_values(arm, open, aac, "polishing panel", k.unwrap_or(setup.polish_stiffness)));
        v
    };
    let arms = [
        (RULE_FAAC, columns(RULE_FAAC.id, None, None)),
        (RULE_ALL, columns(RULE_ALL.id, aac, None)),
        (AGNOSTIC, columns(AGNOSTIC.id, None, Some(K_NOMINAL))),
    ];
    let mut settings = vec![literal];
    for (arm, values) in &arms {
        settings.push(run_setting(*arm, || run_rule(base, opts, &names, values)));
    }
    settings.push(rules_offset);
    let panel = arms[0].1.last().expect("the polishing panel").overrides();
    let rule_configs = names
        .iter()
        .filter_map(|n| Some(((*n).to_string(), opts.engine.config_with(n, &panel).ok()?)))
        .collect();
    let values = arms.into_iter().flat_map(|(_, v)| v).collect();
    Fairness { values, settings, rule_configs }
}

/// A bench of the claim controllers `names` with a rule's `values` applied: its overrides, and
/// AAC's contact damping when the rule sets it.
fn rule_bench(
    base: &Bench,
    opts: &Options,
    names: &[&str],
    values: &RuleValues,
    setup: Setup,
) -> Result<Bench, VariantError> {
    let mut b = base.for_point(&opts.engine, &values.overrides(), setup, names)?;
    if let Some((d1, d2)) = values.aac_d3 {
        b.set_fixed_damping("aac1", d1);
        b.set_fixed_damping("aac2", d2);
    }
    Ok(b)
}

/// Figs. 4–6 column by column (each with the rule's values for its stiffness) and the polishing
/// pass (the last of `values`).
fn run_rule(
    base: &Bench,
    opts: &Options,
    names: &[&str],
    values: &[RuleValues],
) -> Result<(Vec<FigRow>, Vec<PolishRow>), VariantError> {
    let setup = &base.setup;
    let (panel, columns) = values.split_last().expect("columns and the panel");
    let mut fig_rows = Vec::new();
    for (v, &k) in columns.iter().zip(&setup.fig_stiffness) {
        let column = Setup { fig_stiffness: vec![k], ..setup.clone() };
        fig_rows.extend(fig_cases(&rule_bench(base, opts, names, v, column)?, opts).rows);
    }
    let b = rule_bench(base, opts, names, panel, setup.clone())?;
    Ok((fig_rows, polishing(&b).rows))
}

/// One arm's results from `run`, or its refusal.
pub fn run_setting(
    arm: Arm,
    run: impl FnOnce() -> Result<(Vec<FigRow>, Vec<PolishRow>), VariantError>,
) -> Setting {
    match run() {
        Ok((figs, polish)) => {
            let outcomes = claims::evaluate(&figs, &polish);
            Setting { arm, polish, outcomes, refused: None }
        }
        Err(e) => Setting { arm, polish: Vec::new(), outcomes: Vec::new(), refused: Some(e.to_string()) },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_is_critical_damping_from_the_controllers_own_mass() {
        let faac = faac_control::variants::config("faac").unwrap();
        let v = rule_values("rule_faac", &faac, None, "panel", 3e4);
        let p = &faac.params;
        // ζ = D/(2√(M k)) = 1 on the contact axis and D/(2√(M K)) = 1 across it.
        assert!((v.lambda_d3_init / (2.0 * (p.lambda_m3_init * 3e4).sqrt()) - 1.0).abs() < 1e-12);
        assert!(
            (v.lambda_d_trans / (2.0 * (p.lambda_m_trans * p.lambda_k_trans).sqrt()) - 1.0).abs() < 1e-12
        );
        assert!((v.r_imd * p.lambda_m3_init - v.lambda_d3_init).abs() < 1e-9);
        // Stiffer contact, more damping, as √k_e.
        let stiff = rule_values("rule_faac", &faac, None, "edge", 12e4);
        assert!((stiff.lambda_d3_init / v.lambda_d3_init - 2.0).abs() < 1e-12);
        assert_eq!(v.aac_d3, None, "arm (b) leaves AAC's stated damping");
    }

    #[test]
    fn arm_c_damps_aac_critically_from_its_stated_mass_and_onset_stiffness() {
        let (faac, a1, a2) = (
            faac_control::variants::config("faac").unwrap(),
            faac_control::variants::config("aac1").unwrap(),
            faac_control::variants::config("aac2").unwrap(),
        );
        let v = rule_values("rule_all", &faac, Some((&a1, &a2)), "panel", 3e4);
        let (d1, d2) = v.aac_d3.expect("set");
        let k = a1.params.aac_stiffness_init + 3e4;
        assert!((d1 / (2.0 * (0.5 * k).sqrt()) - 1.0).abs() < 1e-12, "AAC 1: M = 0.5 kg");
        assert!((d2 / (2.0 * (3.0 * k).sqrt()) - 1.0).abs() < 1e-12, "AAC 2: M = 3 kg");
        // The stated dampings (1000, 6000) are far above critical on this panel.
        assert!(d1 < 1000.0 && d2 < 6000.0);
    }
}
