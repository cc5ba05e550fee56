//! What the mechanisms experiment's runs say together: whether each ablation's metrics differ
//! from `faac`'s (and, where none does, why, computed from `faac`'s runs), the coverage of each
//! map input pooled over the scenarios, and the coverage warnings.

use serde::Serialize;

use crate::metrics::SegmentMetrics;
use crate::stats::Estimate;
use crate::study::analysis::claims::estimate;
use crate::study::experiments::mechanisms::{
    pooled, share_of, Activity, ActivityRow, Coverage, CoverageRow, MapInput, MechRuns,
};

/// Share of a universe's samples at one edge above which the report warns.
pub const EDGE_WARN: f64 = 0.05;
/// Share of a universe the observed range must cover, below which the report warns.
pub const RANGE_WARN: f64 = 0.01;

/// How an ablation's metrics differ from `faac`'s.
#[derive(Debug, Clone, Serialize)]
pub struct AblationDiff {
    /// The ablation.
    pub controller: String,
    /// The scenario (and seed) with the largest difference, its metric, faac's and the ablation's
    /// values at that seed;
    /// `None` when every metric of every scenario is equal (up to [`SAME`]).
    pub largest: Option<(String, String, f64, f64)>,
    /// Scenarios in which at least one metric differs at some seed.
    pub scenarios_differing: usize,
    /// Why the metrics cannot differ, computed from `faac`'s runs, when none differs.
    pub why_not: Option<String>,
}

/// Two metric values count as the same when they differ by at most this, relative to the larger
/// magnitude (and at least 1): rounding, not behaviour.
pub const SAME: f64 = 1e-9;

/// A quantity's mean over the seeds with its 95 % Student-t interval (`claims::estimate`; one
/// seed is its own zero-width interval), over the seeds at which it is finite; `None` when it
/// is finite at none.
pub fn over_seeds(values: impl Iterator<Item = f64>) -> Option<Estimate> {
    let xs: Vec<f64> = values.filter(|v| v.is_finite()).collect();
    estimate(&xs)
}

/// The items of `rows` grouped by `key`, groups in order of first appearance, items in order.
pub fn groups<T, K: PartialEq>(rows: &[T], key: impl Fn(&T) -> K) -> Vec<Vec<&T>> {
    let mut keys: Vec<K> = Vec::new();
    let mut out: Vec<Vec<&T>> = Vec::new();
    for r in rows {
        let k = key(r);
        if let Some(i) = keys.iter().position(|x| *x == k) {
            out[i].push(r);
        } else {
            keys.push(k);
            out.push(vec![r]);
        }
    }
    out
}

/// A quantity of one run of the experiment.
pub type RunValue = fn(&ActivityRow) -> f64;

/// The quantities of an activity row summarised over the seeds, in the report's column order:
/// name, whether it is a share (shown in %), its value in a run.
pub const SUMMARY_COLUMNS: &[(&str, bool, RunValue)] = &[
    ("in contact %", true, |r| share_of(r.activity.in_contact, r.activity.samples)),
    ("MAFM ≠ 0 %", true, |r| r.activity.mafm),
    ("DMRFM ≠ 0 %", true, |r| r.activity.dmrfm),
    ("RQ-SFM ≠ 0 %", true, |r| r.activity.rqsfm),
    ("RQ-SFM > 0 %", true, |r| r.activity.rqsfm_up),
    ("adaptive % (all)", true, |r| share_of(r.activity.adaptive, r.activity.samples)),
    ("gate closed % (adaptive)", true, |r| r.activity.gate_closed),
    ("η_T < 1 % (adaptive)", true, |r| r.activity.eta_below_one),
    ("recovery % (in contact)", true, |r| r.activity.recovery_in_contact),
    ("recovery % (all)", true, |r| r.activity.recovery),
    ("max force (N)", false, |r| if r.m.diverged { f64::NAN } else { r.m.max_force }),
    ("ss STD (N)", false, |r| if r.m.diverged { f64::NAN } else { r.m.ss_std }),
    ("contact losses", false, |r| f64::from(r.m.contact_losses)),
];

/// One scenario and variant of the mechanisms experiment over its seeds.
#[derive(Debug, Clone, Serialize)]
pub struct ActivitySummary {
    /// Scenario name.
    pub scenario: String,
    /// Variant.
    pub controller: String,
    /// Seeds run.
    pub seeds: usize,
    /// Seeds at which the run diverged.
    pub diverged: usize,
    /// Mean over the seeds with its 95 % interval of each of [`SUMMARY_COLUMNS`], in order.
    pub values: Vec<Option<Estimate>>,
    /// Range of the applied λ_s over every seed's run (kg).
    pub lambda_s: (f64, f64),
}

/// The smallest low and the largest high of `ranges`.
pub fn union(ranges: impl Iterator<Item = (f64, f64)>) -> (f64, f64) {
    ranges.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (lo, hi)| (a.min(lo), b.max(hi)))
}

/// One summary per scenario and variant of `rows`, in the rows' order.
pub fn summarise(rows: &[ActivityRow]) -> Vec<ActivitySummary> {
    groups(rows, |r| (r.scenario.clone(), r.controller.clone()))
        .into_iter()
        .map(|g| ActivitySummary {
            scenario: g[0].scenario.clone(),
            controller: g[0].controller.clone(),
            seeds: g.len(),
            diverged: g.iter().filter(|r| r.m.diverged).count(),
            values: SUMMARY_COLUMNS.iter().map(|(_, _, f)| over_seeds(g.iter().map(|r| f(r)))).collect(),
            lambda_s: union(g.iter().map(|r| r.activity.lambda_s)),
        })
        .collect()
}

/// The mechanisms experiment's findings.
#[derive(Debug, Clone, Serialize)]
pub struct Mechanisms {
    /// One entry per scenario and variant: the activity over the seeds.
    pub summary: Vec<ActivitySummary>,
    /// Per map input, the coverage pooled over every scenario (for the histograms).
    pub pooled: Vec<Coverage>,
    /// One entry per ablation.
    pub diffs: Vec<AblationDiff>,
    /// Coverage warnings.
    pub warnings: Vec<String>,
}

/// The findings of `runs`, whose variants are `variants` (in file order): each variant's
/// comparison with `faac` (when `faac` ran), the pooled coverage and the warnings.
pub fn findings(runs: &MechRuns, variants: &[String]) -> Mechanisms {
    let pooled = pool(&runs.inputs, &runs.coverage);
    let diffs = if variants.iter().any(|v| v == "faac") {
        variants
            .iter()
            .filter(|v| *v != "faac")
            .map(|v| ablation_diff(v, &runs.activity, &runs.coverage))
            .collect()
    } else {
        Vec::new()
    };
    let warnings = coverage_warnings(&runs.coverage);
    Mechanisms { summary: summarise(&runs.activity), pooled, diffs, warnings }
}

/// Per input, the scenarios' coverages pooled (`experiments::mechanisms::pooled`).
fn pool(inputs: &[MapInput], rows: &[CoverageRow]) -> Vec<Coverage> {
    inputs
        .iter()
        .map(|inp| {
            let mine: Vec<&Coverage> = rows.iter().filter(|r| r.input == inp.name).map(|r| &r.c).collect();
            pooled(&mine, inp.lo, inp.hi)
        })
        .collect()
}

/// The metrics compared between an ablation and `faac`, by name.
fn metric_values(m: &SegmentMetrics) -> [(&'static str, f64); 10] {
    [
        ("overshoot %", m.overshoot_pct),
        ("settling (s)", m.settling_time.unwrap_or(f64::NAN)),
        ("ss mean error (N)", m.ss_mean_error),
        ("ss STD (N)", m.ss_std),
        ("max abs error (N)", m.max_abs_error),
        ("min force (N)", m.min_force),
        ("max force (N)", m.max_force),
        ("force STD (N)", m.force_std),
        ("contact losses", f64::from(m.contact_losses)),
        ("time detached (s)", m.time_detached),
    ]
}

/// The largest relative difference between two metric sets: (metric, a, b, relative size).
pub fn largest_difference(a: &SegmentMetrics, b: &SegmentMetrics) -> Option<(&'static str, f64, f64, f64)> {
    let mut best: Option<(&'static str, f64, f64, f64)> = None;
    for ((name, x), (_, y)) in metric_values(a).into_iter().zip(metric_values(b)) {
        let rel = if x.is_nan() && y.is_nan() {
            0.0
        } else if x.is_nan() || y.is_nan() {
            f64::INFINITY
        } else {
            (x - y).abs() / x.abs().max(y.abs()).max(1.0)
        };
        if rel > SAME && best.is_none_or(|(_, _, _, r)| rel > r) {
            best = Some((name, x, y, rel));
        }
    }
    best
}

/// Compares an ablation's metrics with `faac`'s in every scenario, at each seed (paired).
fn ablation_diff(variant: &str, rows: &[ActivityRow], coverage: &[CoverageRow]) -> AblationDiff {
    let mut largest: Option<(String, String, f64, f64, f64)> = None;
    let mut differing: Vec<&str> = Vec::new();
    for r in rows.iter().filter(|r| r.controller == variant) {
        let Some(f) =
            rows.iter().find(|f| f.controller == "faac" && f.scenario == r.scenario && f.seed == r.seed)
        else {
            continue;
        };
        let diverged = f.m.diverged != r.m.diverged;
        let d = largest_difference(&f.m, &r.m).or(diverged.then_some((
            "diverged",
            f64::from(u8::from(f.m.diverged)),
            f64::from(u8::from(r.m.diverged)),
            1.0,
        )));
        if let Some((name, x, y, rel)) = d {
            if !differing.contains(&r.scenario.as_str()) {
                differing.push(&r.scenario);
            }
            if largest.as_ref().is_none_or(|l| rel > l.4) {
                largest = Some((format!("{} (seed {})", r.scenario, r.seed), name.to_string(), x, y, rel));
            }
        }
    }
    let why_not = largest.is_none().then(|| why_identical(variant, rows, coverage));
    AblationDiff {
        controller: variant.to_string(),
        largest: largest.map(|(s, n, x, y, _)| (s, n, x, y)),
        scenarios_differing: differing.len(),
        why_not,
    }
}

/// The largest raw value of `input` over every scenario's `faac` run, with its share of the
/// input's universe width.
fn input_max(coverage: &[CoverageRow], input: &str) -> (f64, f64) {
    let rows: Vec<&CoverageRow> = coverage.iter().filter(|r| r.input == input && r.c.samples > 0).collect();
    let max = rows.iter().map(|r| r.c.max).fold(f64::NEG_INFINITY, f64::max);
    let width = rows.first().map_or(f64::NAN, |r| r.hi - r.lo);
    (max, max / width)
}

/// Why removing a mechanism changed nothing, from `faac`'s activity and coverage over every
/// scenario.
fn why_identical(variant: &str, rows: &[ActivityRow], coverage: &[CoverageRow]) -> String {
    let faac: Vec<&Activity> = rows.iter().filter(|r| r.controller == "faac").map(|r| &r.activity).collect();
    let max = |f: fn(&Activity) -> f64| faac.iter().map(|a| f(a)).fold(0.0, f64::max);
    let ls_lo = faac.iter().map(|a| a.lambda_s.0).fold(f64::INFINITY, f64::min);
    let ls_hi = faac.iter().map(|a| a.lambda_s.1).fold(f64::NEG_INFINITY, f64::max);
    match variant {
        "faac_no_rqsfm" => {
            let (eps, eps_share) = input_max(coverage, "eps");
            let (std, std_share) = input_max(coverage, "std_pos_err");
            format!(
                "in faac, RQ-SFM's largest output over every scenario is {:.3e} kg and λ_s stays in [{ls_lo}, {ls_hi}] kg \
                 (its lower bound, where a zero or negative Δλ*_s is clamped away, Eq. 31); its inputs never leave the \
                 centre/bottom of their universes: ε at most {eps:.3e} N ({:.2e} of its universe's width), \
                 STD(x_c − x) at most {std:.3e} m ({:.2e} of its width)",
                max(|a| a.max_d_lambda_s),
                eps_share,
                std_share
            )
        }
        "faac_eps_x" => {
            let mine: Vec<&Activity> =
                rows.iter().filter(|r| r.controller == variant).map(|r| &r.activity).collect();
            let lo = mine.iter().map(|a| a.lambda_s.0).fold(f64::INFINITY, f64::min);
            let hi = mine.iter().map(|a| a.lambda_s.1).fold(f64::NEG_INFINITY, f64::max);
            let up = mine.iter().map(|a| a.rqsfm_up).fold(0.0, f64::max);
            format!(
                "ε reaches only RQ-SFM; in faac_eps_x λ_s stays in [{lo}, {hi}] kg and RQ-SFM's output is positive in at \
                 most {:.2} % of in-contact samples, so the run is faac's",
                100.0 * up
            )
        }
        "faac_no_recovery" => format!(
            "in faac, recovery runs in at most {:.2} % of any scenario's samples",
            100.0 * max(|a| a.recovery)
        ),
        "faac_no_tank" => format!(
            "in faac, a tank gate closes in at most {:.2} % and η_T < 1 in at most {:.2} % of in-contact samples",
            100.0 * max(|a| a.gate_closed),
            100.0 * max(|a| a.eta_below_one)
        ),
        "faac_no_dmrfm" => format!("in faac, DMRFM's output is non-zero in at most {:.2} % of in-contact samples", 100.0 * max(|a| a.dmrfm)),
        _ => "no mechanism-specific reason computed".to_string(),
    }
}

/// A warning per scenario and input with more than [`EDGE_WARN`] of its samples at an edge, or an
/// observed range under [`RANGE_WARN`] of the universe.
fn coverage_warnings(rows: &[CoverageRow]) -> Vec<String> {
    let mut out = Vec::new();
    for r in rows.iter().filter(|r| r.c.samples > 0) {
        for (edge, share, at) in [("lower", r.c.below, r.lo), ("upper", r.c.above, r.hi)] {
            if share > EDGE_WARN {
                out.push(format!(
                    "{}: {} is clamped at its {edge} edge ({at}) in {:.1} % of samples (> {:.0} %)",
                    r.scenario,
                    r.input,
                    100.0 * share,
                    100.0 * EDGE_WARN
                ));
            }
        }
        if r.c.range_share < RANGE_WARN {
            out.push(format!(
                "{}: {} spans [{:.3e}, {:.3e}], {:.4} % of its universe [{}, {}] (< {:.0} %)",
                r.scenario,
                r.input,
                r.c.min,
                r.c.max,
                100.0 * r.c.range_share,
                r.lo,
                r.hi,
                100.0 * RANGE_WARN
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::experiments::mechanisms::{coverage, mechanisms};

    /// The `--quick` experiment on the compiled maps.
    fn quick() -> (MechRuns, Mechanisms) {
        let bench = crate::study::setup::bench::quick_test_bench();
        let runs = mechanisms(&bench, true, false);
        let found = findings(&runs, bench.variants());
        (runs, found)
    }

    fn row<'a>(m: &'a MechRuns, scenario: &str, variant: &str) -> &'a ActivityRow {
        m.activity
            .iter()
            .find(|r| r.scenario == scenario && r.controller == variant && r.seed == 1)
            .expect("row")
    }

    /// The scenarios exercise the mechanisms, and every ablation but one that cannot (with its
    /// computed reason) changes some scenario's metrics.
    #[test]
    fn the_scenarios_exercise_every_mechanism() {
        let (m, found) = quick();
        assert_eq!(
            m.activity.len(),
            m.scenarios.len() * faac_control::variants::names().len() * m.seeds.len()
        );
        assert_eq!(m.seeds, [1, 2, 3], "the quick study's paired seeds");
        assert_eq!(found.summary.len(), m.scenarios.len() * faac_control::variants::names().len());
        assert!(found.summary.iter().all(|s| s.seeds == 3));
        // Recovery runs while F_d = 0 for faac, never without it, and the tool touches again.
        let (f, n) = (row(&m, "release", "faac"), row(&m, "release", "faac_no_recovery"));
        assert!(f.activity.recovery > 0.1, "{:?}", f.activity);
        assert_eq!(n.activity.recovery, 0.0);
        assert!(f.m.first_contact.is_some(), "re-contact after the release");
        // The step loses contact and regains it.
        let s = row(&m, "step", "faac");
        assert!(s.m.contact_losses >= 1 && s.activity.in_contact > s.activity.samples / 2, "{:?}", s.m);
        // The maps act in contact; η_T scales updates in some faac run, never without the tank.
        let d = row(&m, "delay_17", "faac");
        assert!(d.activity.mafm > 0.5 && d.activity.dmrfm > 0.5, "{:?}", d.activity);
        let of = |v: &'static str| m.activity.iter().filter(move |r| r.controller == v).map(|r| &r.activity);
        assert!(of("faac").any(|a| a.eta_below_one > 0.0));
        assert!(of("faac_no_tank")
            .chain(of("faac_m"))
            .all(|a| a.eta_below_one == 0.0 && a.gate_closed == 0.0));
        assert!(of("faac_no_dmrfm").chain(of("faac_m")).all(|a| a.dmrfm == 0.0));
        for diff in &found.diffs {
            if diff.controller == "faac_no_rqsfm" || diff.controller == "faac_eps_x" {
                continue;
            }
            assert!(diff.largest.is_some() && diff.why_not.is_none(), "{diff:?}");
        }
        // ε from x acts only through RQ-SFM: faac_eps_x differs exactly when its λ_s moved.
        let moved_x = of("faac_eps_x").any(|a| a.lambda_s.1 > a.lambda_s.0);
        let x = found.diffs.iter().find(|d| d.controller == "faac_eps_x").expect("compared");
        assert_eq!(x.largest.is_some(), moved_x, "{x:?}");
        // RQ-SFM: its ablation differs exactly when λ_s moved in some faac run.
        let moved = m
            .activity
            .iter()
            .filter(|r| r.controller == "faac")
            .any(|r| r.activity.lambda_s.1 > r.activity.lambda_s.0);
        let rq = found.diffs.iter().find(|d| d.controller == "faac_no_rqsfm").expect("compared");
        assert_eq!(rq.largest.is_some(), moved, "{rq:?}");
        assert_eq!(rq.why_not.is_some(), !moved);
    }

    /// Coverage rows exist for each input of each scenario and agree with the pooled histogram.
    #[test]
    fn coverage_rows_pool_into_the_histograms() {
        let (m, found) = quick();
        let names: Vec<&str> = m.inputs.iter().map(|i| i.name.as_str()).collect();
        assert_eq!(names, ["fe", "dfe", "eps", "std_pos_err"]);
        assert_eq!(m.inputs[0].maps, ["MAFM", "DMRFM"]);
        assert_eq!(m.coverage.len(), m.scenarios.len() * m.inputs.len());
        for (inp, pooled) in m.inputs.iter().zip(&found.pooled) {
            let rows: Vec<&CoverageRow> = m.coverage.iter().filter(|r| r.input == inp.name).collect();
            let n: usize = rows.iter().map(|r| r.c.samples).sum();
            assert_eq!(pooled.samples, n);
            let inside: u64 = pooled.hist.iter().sum();
            #[allow(clippy::cast_precision_loss)]
            let clamped = (pooled.below + pooled.above) * n as f64;
            assert!((inside as f64 + clamped - n as f64).abs() < 1e-6, "{}", inp.name);
        }
        // ε covers almost none of Table 1's ±5·10⁶: the report warns about it in every scenario.
        let eps_warnings = found.warnings.iter().filter(|w| w.contains(": eps spans")).count();
        assert_eq!(eps_warnings, m.scenarios.len(), "{:?}", found.warnings);
    }

    #[test]
    fn warnings_fire_above_five_percent_and_below_one_percent() {
        let row = |input: &str, v: Vec<f64>| CoverageRow {
            scenario: "s".into(),
            input: input.into(),
            lo: 0.0,
            hi: 100.0,
            c: coverage(v.into_iter(), 0.0, 100.0, 10),
        };
        // 6 % below the universe: a lower-edge warning; range full.
        let mut edge: Vec<f64> = (0..94).map(f64::from).collect();
        edge.extend([-1.0; 6]);
        // 4 % above: no warning.
        let mut fine: Vec<f64> = (0..96).map(f64::from).collect();
        fine.extend([101.0; 4]);
        let w = coverage_warnings(&[row("a", edge), row("b", fine), row("c", vec![50.0, 50.5])]);
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(w[0].starts_with("s: a is clamped at its lower edge"), "{w:?}");
        assert!(w[1].starts_with("s: c spans"), "{w:?}");
    }

    #[test]
    fn largest_difference_ignores_rounding() {
        let m = SegmentMetrics {
            first_contact: Some(0.1),
            overshoot_pct: 5.0,
            settling_time: None,
            ss_mean_error: 0.1,
            ss_std: 0.2,
            max_abs_error: 3.0,
            min_force: 1.0,
            max_force: 21.0,
            force_std: 2.0,
            contact_losses: 0,
            time_detached: 0.0,
            diverged: false,
        };
        assert!(largest_difference(&m, &m).is_none());
        let close = SegmentMetrics { ss_std: 0.2 + 1e-12, ..m };
        assert!(largest_difference(&m, &close).is_none());
        let other = SegmentMetrics { max_force: 24.0, min_force: 1.1, ..m };
        let (name, a, b, _) = largest_difference(&m, &other).unwrap();
        assert_eq!((name, a, b), ("max force (N)", 21.0, 24.0), "3/24 beats 0.1/1.1 relative to 1");
    }
}
