//! Fairness arm (e): an equal tuning budget. Each claim controller's free contact-axis
//! parameters are tuned by the same optimiser, with the same number of runs and the same
//! objective, on a tuning scenario that is none of the judged ones; then the tuned controllers
//! are judged on Figs. 4–6 and the polishing pass like every other arm (docs/study.md,
//! "Fairness: five arms"). Runs under `faac study --sensitivity` only.
//!
//! - **Free parameters** ([`FREE`]): the open choices that a controller's own contact-axis law
//!   reads. AAC: its stiffness law's gain and K(0) (its M and D are stated by the paper, §5.1);
//!   FAAC-M: λ_M,3(0), λ_D,3(0), λ_s(0) and the free-motion stiffness λ_K,3,nom of its recovery;
//!   FAAC: those and r_MD(0) and the tank's T(0). Each over its declared range, λ_s(0) capped by
//!   λ_M,3(0) as in the sensitivity.
//! - **Optimiser**: a seeded quasi-random search: the declared values, then the first
//!   [`BUDGET`] − 1 points of a scrambled Sobol' sequence (seed [`SEARCH_SEED`]) over the
//!   controller's unit cube; the best objective wins (ties: the earlier point).
//! - **Budget**: [`BUDGET`] = 64 runs of the tuning scenario per controller.
//! - **Objective**: the mean over the tuning seeds of the force STD after the dwell (N) + 10 N
//!   per contact loss + 20 N when the controller does not track (no contact, or mean steady error
//!   beyond 5 % of F_d) + 1000 N when it diverges.
//! - **Tuning scenario**: the polishing pass on another panel: 0.4 m at 20 mm/s, crown 20 mm, no
//!   wheel-arch lip, k_e = 10⁴ N/m (the hardware notes' nominal panel), Case C sensing, on as
//!   many noise seeds as the study judges on (10; 3 under `--quick`) from [`TUNING_SEED`] (none of
//!   the judging seeds), every candidate on the same seeds.

use rayon::prelude::*;
use serde::Serialize;

use crate::metrics::segment;
use crate::stats::sobol::sequence;
use crate::study::analysis::claims::TRACKING_TOLERANCE;
use crate::study::analysis::fairness::{run_setting, Arm, Setting};
use crate::study::analysis::sensitivity::{space, Factor, Target};
use crate::study::experiments::figs::fig_cases;
use crate::study::experiments::polishing::polishing;
use crate::study::setup::bench::Bench;
use crate::study::setup::options::Options;
use crate::study::setup::progress::Progress;
use crate::study::setup::scenarios::{polish_scenario, spec, steps, Setup};
use faac_control::sim::simulate;

/// Runs of the tuning scenario per controller.
pub const BUDGET: usize = 64;
/// Seed of the search's Sobol' sequence.
pub const SEARCH_SEED: u32 = 31;
/// First noise seed of the tuning scenario (the judging seeds are 1 to `replicates`).
pub const TUNING_SEED: u64 = 101;

/// (e) The equal tuning budget.
pub const TUNED: Arm = Arm {
    id: "tuned",
    label: "(e) each controller's free contact-axis parameters tuned with the same budget (64 runs), optimiser and objective on a tuning panel, judged here",
    fixed_at: "92b0bf7",
};

/// Each claim controller's free parameters (schema names), in the order of the rules' choices.
pub const FREE: &[(&str, &[&str])] = &[
    ("aac1", &["aac_gain", "aac_stiffness_init"]),
    ("aac2", &["aac_gain", "aac_stiffness_init"]),
    ("faac_m", &["lambda_m3_init", "lambda_d3_init", "lambda_s_init", "lambda_k3_nom"]),
    (
        "faac",
        &["lambda_m3_init", "lambda_d3_init", "r_md_init", "lambda_s_init", "lambda_k3_nom", "tank_init"],
    ),
];

/// One controller's search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tuned {
    /// Variant.
    pub controller: String,
    /// The values chosen, by schema name (SI).
    pub values: Vec<(String, f64)>,
    /// The objective at the declared values and at the chosen ones.
    pub declared_objective: f64,
    /// See `declared_objective`.
    pub objective: f64,
    /// Candidates evaluated (the budget).
    pub runs: usize,
    /// Noise seeds each candidate ran on (its objective is the mean over them).
    pub seeds: usize,
}

/// The tuning scenario's setup, from the study's (no longer than the study's own pass, so that
/// `--quick` stays short).
pub fn tuning_setup(base: &Setup) -> Setup {
    Setup {
        polish_length: base.polish_length.min(0.4),
        polish_speed: 0.02,
        polish_crown: 0.02,
        polish_lip: (0.0, base.polish_lip.1, base.polish_lip.2),
        polish_stiffness: 1e4,
        seed: TUNING_SEED,
        ..base.clone()
    }
}

/// The objective of one candidate: its mean over the tuning seeds (`setup.seeds()`); `None`
/// when the controller refuses the values.
fn objective(
    base: &Bench,
    opts: &Options,
    name: &str,
    overrides: &[(String, f64)],
    setup: &Setup,
) -> Option<f64> {
    let b = base.for_point(&opts.engine, overrides, setup.clone(), &[name]).ok()?;
    let seeds = setup.seeds();
    let total: f64 = seeds.iter().map(|&seed| run_objective(&b, name, setup, seed)).sum();
    #[allow(clippy::cast_precision_loss, reason = "a few seeds")]
    let mean = total / seeds.len() as f64;
    Some(mean)
}

/// The objective of one run of the tuning scenario at `seed`.
fn run_objective(b: &Bench, name: &str, setup: &Setup, seed: u64) -> f64 {
    let ts = b.ts(name);
    let tr = simulate(b.config(name), &polish_scenario(setup, ts, seed));
    let range = steps(setup.polish_dwell, ts).min(tr.f_true.len())..tr.f_true.len();
    let m = segment(&tr.f_true[range.clone()], ts, &spec(setup, setup.polish_force, b.f_contact(name)))
        .with_state(tr.finite_over(range));
    if m.diverged {
        return 1000.0 + 1000.0;
    }
    let tracks =
        m.first_contact.is_some() && m.ss_mean_error.abs() <= TRACKING_TOLERANCE * setup.polish_force;
    let std = if m.force_std.is_finite() { m.force_std } else { 0.0 };
    std + 10.0 * f64::from(m.contact_losses) + if tracks { 0.0 } else { 20.0 }
}

/// The factors of `name`'s free parameters, from the rules' choices.
fn free_factors(base: &Bench, name: &str) -> Vec<Factor> {
    let free = FREE.iter().find(|(n, _)| *n == name).map_or(&[][..], |(_, f)| *f);
    let mut out: Vec<Factor> = Vec::new();
    for p in free {
        if let Some(c) = base.program.choices.iter().find(|c| c.name == *p) {
            out.push(Factor { choice: c.clone(), target: Target::Rules, capped_by: None });
        }
    }
    if let (Some(i), Some(j)) = (
        out.iter().position(|f| f.choice.name == "lambda_s_init"),
        out.iter().position(|f| f.choice.name == "lambda_m3_init"),
    ) {
        out[i].capped_by = (j < i).then_some(j);
    }
    out
}

/// Tunes `name` within the budget.
fn tune(base: &Bench, opts: &Options, name: &str, setup: &Setup, bar: &Progress) -> Tuned {
    let factors = free_factors(base, name);
    let declared: Vec<(String, f64)> =
        factors.iter().map(|f| (f.choice.name.clone(), f.choice.value)).collect();
    let mut candidates = vec![declared.clone()];
    if !factors.is_empty() {
        let sp = space(&factors);
        let points = sequence(BUDGET - 1, factors.len(), SEARCH_SEED).unwrap_or_default();
        candidates.extend(points.iter().filter_map(|u| {
            let v = sp.map(u).ok()?;
            Some(factors.iter().zip(v).map(|(f, x)| (f.choice.name.clone(), x)).collect())
        }));
    }
    let scores: Vec<f64> = candidates
        .par_iter()
        .map(|c| {
            let j = objective(base, opts, name, c, setup).unwrap_or(f64::INFINITY);
            bar.inc();
            j
        })
        .collect();
    let best =
        (0..scores.len()).min_by(|&a, &b| scores[a].total_cmp(&scores[b]).then(a.cmp(&b))).unwrap_or(0);
    Tuned {
        controller: name.to_string(),
        values: candidates[best].clone(),
        declared_objective: scores[0],
        objective: scores[best],
        runs: candidates.len(),
        seeds: setup.seeds().len(),
    }
}

/// Arm (e): tunes every claim controller, then judges the tuned ones on the study's experiments.
pub fn tuned_arm(base: &Bench, opts: &Options) -> (Setting, Vec<Tuned>) {
    let names = base.claim_controllers();
    let setup = tuning_setup(&base.setup);
    let bar = Progress::new("tuning (arm e)", (names.len() * BUDGET) as u64, opts.progress);
    let tuned: Vec<Tuned> = names.iter().map(|n| tune(base, opts, n, &setup, &bar)).collect();
    bar.finish();
    let setting = run_setting(TUNED, || {
        let mut figs = Vec::new();
        let mut polish = Vec::new();
        for t in &tuned {
            let b = base.for_point(&opts.engine, &t.values, base.setup.clone(), &[t.controller.as_str()])?;
            figs.extend(fig_cases(&b, opts).rows);
            polish.extend(polishing(&b).rows);
        }
        Ok((figs, polish))
    });
    (setting, tuned)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_budget_and_free_parameters_are_declared_for_every_claim_controller() {
        for c in crate::study::setup::bench::CLAIM_CONTROLLERS {
            assert!(FREE.iter().any(|(n, f)| *n == c && !f.is_empty()), "{c}");
        }
        // FAAC-M and FAAC share every parameter FAAC-M tunes; the AACs tune their own law only.
        let (m, f) = (FREE[2].1, FREE[3].1);
        assert!(m.iter().all(|p| f.contains(p)));
        assert!(FREE[0].1.iter().all(|p| p.starts_with("aac_")));
        let s = tuning_setup(&Setup::new(false));
        assert!(s.seed > Setup::new(false).seeds().into_iter().max().unwrap());
        assert_eq!(s.seeds().len(), 10, "the objective is a mean over as many seeds as a judged cell");
        assert_eq!(s.polish_lip.0, 0.0);
    }
}
