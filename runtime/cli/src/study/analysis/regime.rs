//! The regime each mechanism exists for (issue #19, item 3), what its runs say: how each
//! combination's run of `faac` differs from `faac_no_rqsfm` in the same scenario at the same
//! seed, each combination over the seeds ([`ComboSummary`]: activity and the paired difference
//! faac − faac_no_rqsfm as means with 95 % intervals), in which scenarios RQ-SFM raised λ_s
//! ([`acting`]), and what Table 6 lets RQ-SFM do at all, computed from the rules' map
//! ([`Table6`]).

use serde::Serialize;

use crate::metrics::SegmentMetrics;
use crate::stats::Estimate;
use crate::study::analysis::mechanisms::{groups, largest_difference, over_seeds, union};
use crate::study::experiments::mechanisms::{ActivityRow, MechRuns};
use crate::study::experiments::regime::{ComboRun, RegimeRuns};
use crate::study::setup::bench::Bench;
use faac_control::config::MapFn;
use faac_dsl::ir::Program;

/// The regime findings.
#[derive(Debug, Clone, Serialize)]
pub struct RegimeFindings {
    /// Per combination run (parallel to `RegimeRuns::combos`): the largest difference from
    /// `faac_no_rqsfm`'s metrics in the same scenario (metric, this run's, `faac_no_rqsfm`'s);
    /// `None` when every metric is equal up to rounding or `faac_no_rqsfm` did not run, and for
    /// a run with the tank at T_min (`faac_no_rqsfm` runs only at the rules' T(0), so a difference
    /// there would be the tank's, not RQ-SFM's).
    pub vs_no_rqsfm: Vec<Option<(String, f64, f64)>>,
    /// One entry per scenario and combination, over the seeds, in the runs' order.
    pub summary: Vec<ComboSummary>,
    /// Table 6's evidence; `None` when the rules have no `faac` with an RQ-SFM.
    pub table6: Option<Table6>,
}

/// The findings of the regime runs `reg`, against the mechanisms experiment's `runs`.
pub fn findings(bench: &Bench, runs: &MechRuns, reg: &RegimeRuns) -> RegimeFindings {
    let vs_no_rqsfm: Vec<Option<(String, f64, f64)>> = reg
        .combos
        .iter()
        .map(|c| {
            if c.tank_empty {
                return None;
            }
            let base = no_rqsfm(runs, c)?;
            largest_difference(&c.m, &base.m).map(|(name, a, b, _)| (name.to_string(), a, b))
        })
        .collect();
    let summary = summarise(runs, &reg.combos, &vs_no_rqsfm);
    let faac = bench.variants().iter().any(|v| v == "faac").then(|| bench.config("faac"));
    let table6 = faac.and_then(|c| c.rqsfm.as_ref().and_then(|f| table6(&bench.program, f)));
    RegimeFindings { vs_no_rqsfm, summary, table6 }
}

/// `faac_no_rqsfm`'s run in the scenario of `c` at its seed.
fn no_rqsfm<'a>(runs: &'a MechRuns, c: &ComboRun) -> Option<&'a ActivityRow> {
    runs.activity
        .iter()
        .find(|r| r.controller == "faac_no_rqsfm" && r.scenario == c.scenario && r.seed == c.seed)
}

/// One scenario and combination of the regime runs over the seeds.
#[derive(Debug, Clone, Serialize)]
pub struct ComboSummary {
    /// Scenario name.
    pub scenario: String,
    /// See [`ComboRun::universe`].
    pub universe: f64,
    /// See [`ComboRun::measured`].
    pub measured: bool,
    /// See [`ComboRun::tank_empty`].
    pub tank_empty: bool,
    /// Seeds run.
    pub seeds: usize,
    /// Seeds at which λ_s left its floor.
    pub raised: usize,
    /// Largest |κ_ε ε| / universe and STD(x_c − x) (m) over every seed.
    pub eps_reach: f64,
    /// See `eps_reach`.
    pub max_std: f64,
    /// λ_s range over every seed (kg).
    pub lambda_s: (f64, f64),
    /// Means over the seeds with 95 % intervals: shares of RQ-SFM ≠ 0 and > 0 (in contact) and
    /// of a gate closed (adaptive samples), force STD (N), contact losses.
    pub rqsfm: Option<Estimate>,
    /// See `rqsfm`.
    pub rqsfm_up: Option<Estimate>,
    /// See `rqsfm`.
    pub gate_closed: Option<Estimate>,
    /// See `rqsfm`.
    pub force_std: Option<Estimate>,
    /// See `rqsfm`.
    pub contact_losses: Option<Estimate>,
    /// Seeds at which some force metric differs from `faac_no_rqsfm`'s at the same seed; `None`
    /// with the tank at T_min or without `faac_no_rqsfm`.
    pub differing: Option<usize>,
    /// faac − faac_no_rqsfm at the same seed (paired), mean with its 95 % interval: force STD
    /// (N) and max force (N); `None` where `differing` is, or no seed has both finite.
    pub d_force_std: Option<Estimate>,
    /// See `d_force_std`.
    pub d_max_force: Option<Estimate>,
}

/// The paired difference of `metric` between each run and `faac_no_rqsfm`'s at its seed.
fn paired(runs: &MechRuns, g: &[&ComboRun], metric: impl Fn(&SegmentMetrics) -> f64) -> Option<Estimate> {
    let diffs = g.iter().filter_map(|c| no_rqsfm(runs, c).map(|b| metric(&c.m) - metric(&b.m)));
    over_seeds(diffs)
}

/// One summary per scenario and combination of `combos` (with `vs`, parallel to them).
fn summarise(runs: &MechRuns, combos: &[ComboRun], vs: &[Option<(String, f64, f64)>]) -> Vec<ComboSummary> {
    let pairs: Vec<(&ComboRun, bool)> = combos.iter().zip(vs).map(|(c, v)| (c, v.is_some())).collect();
    groups(&pairs, |(c, _)| (c.scenario.clone(), c.universe.to_bits(), c.measured, c.tank_empty))
        .into_iter()
        .map(|g| {
            let runs_of: Vec<&ComboRun> = g.iter().map(|(c, _)| *c).collect();
            let first = runs_of[0];
            let compared = !first.tank_empty && runs_of.iter().any(|c| no_rqsfm(runs, c).is_some());
            let fin = |v: f64, m: &SegmentMetrics| if m.diverged { f64::NAN } else { v };
            let est = |f: &dyn Fn(&ComboRun) -> f64| over_seeds(runs_of.iter().map(|c| f(c)));
            ComboSummary {
                scenario: first.scenario.clone(),
                universe: first.universe,
                measured: first.measured,
                tank_empty: first.tank_empty,
                seeds: g.len(),
                raised: runs_of.iter().filter(|c| c.activity.lambda_s.1 > c.activity.lambda_s.0).count(),
                eps_reach: runs_of.iter().map(|c| c.eps_reach).fold(0.0, f64::max),
                max_std: runs_of.iter().map(|c| c.max_std).fold(0.0, f64::max),
                lambda_s: union(runs_of.iter().map(|c| c.activity.lambda_s)),
                rqsfm: est(&|c| c.activity.rqsfm),
                rqsfm_up: est(&|c| c.activity.rqsfm_up),
                gate_closed: est(&|c| c.activity.gate_closed),
                force_std: est(&|c| fin(c.m.force_std, &c.m)),
                contact_losses: est(&|c| f64::from(c.m.contact_losses)),
                differing: compared.then(|| g.iter().filter(|(_, d)| *d).count()),
                d_force_std: if compared { paired(runs, &runs_of, |m| fin(m.force_std, m)) } else { None },
                d_max_force: if compared { paired(runs, &runs_of, |m| fin(m.max_force, m)) } else { None },
            }
        })
        .collect()
}

/// The scenarios in which `faac` under an ε combination (the rules' T(0)) moved λ_s off its
/// floor at some seed, and in which its metrics differ from `faac_no_rqsfm`'s at some seed.
pub fn acting(
    summary: &[ComboSummary],
    universe: f64,
    measured: bool,
) -> (Vec<&ComboSummary>, Vec<&ComboSummary>) {
    let mine =
        || summary.iter().filter(move |c| c.universe == universe && c.measured == measured && !c.tank_empty);
    let raised = mine().filter(|c| c.raised > 0).collect();
    let differs = mine().filter(|c| c.differing.is_some_and(|d| d > 0)).collect();
    (raised, differs)
}

/// What Table 6 lets RQ-SFM do, computed from the rules' map (κ_ε = 1).
#[derive(Debug, Clone, Serialize)]
pub struct Table6 {
    /// Half-width of ε's universe (N).
    pub eps_half_width: f64,
    /// Peaks of ε's PS and PB terms (N).
    pub ps_peak: f64,
    /// See `ps_peak`.
    pub pb_peak: f64,
    /// Lower edge of the STD column (m) from which any rule but ZE fires: where the
    /// ZE column's term starts.
    pub std_ze_foot: f64,
    /// The contact force bound of the argument (N).
    pub force_bound: f64,
    /// Degree of ε PS at `force_bound`.
    pub ps_degree_at_bound: f64,
    /// Largest Δλ*_s (kg per sample) over |ε| ≤ `force_bound` and STD over its universe (a
    /// grid of 101 × 201 points).
    pub max_up_at_bound: f64,
    /// Δλ*_s at ε = 0, STD at the ZE peak (kg per sample).
    pub ze_ze: f64,
    /// Δλ*_s at ε at the PS peak and at the PB peak, STD at the ZE peak (kg per sample).
    pub ps_ze: f64,
    /// See `ps_ze`.
    pub pb_ze: f64,
    /// (ε N, STD m, Δλ*_s kg): the map on a small grid, for the report.
    pub grid: Vec<(f64, f64, f64)>,
}

/// A triangle's feet and peak `(a, b, c)`.
#[derive(Debug, Clone, Copy)]
struct Triangle {
    a: f64,
    b: f64,
    c: f64,
}

/// The triangle of term `name` of input `input` of `map`; `None` if it is not a triangle.
fn term(map: &faac_dsl::ir::System, input: usize, name: &str) -> Option<Triangle> {
    let t = map.inputs.get(input)?.terms.iter().find(|t| t.name == name)?;
    match t.shape {
        faac_dsl::ir::Shape::Triangle { a, b, c } => Some(Triangle { a, b, c }),
        _ => None,
    }
}

/// The contact force bound of the Table 6 argument (N): above every force of the study.
const FORCE_BOUND: f64 = 25.0;

/// Table 6's evidence from the rules' RQ-SFM (`map`, as the controller calls it) and its input
/// terms; `None` when the rules have no map called `rqsfm` on the scale NB … PB.
fn table6(program: &Program, map: &MapFn) -> Option<Table6> {
    let m = program.maps.iter().find(|m| m.name == "rqsfm")?;
    let (ps, pb) = (term(m, 0, "PS")?, term(m, 0, "PB")?);
    let (std_ze, e, std) = (term(m, 1, "ZE")?, m.inputs.first()?, m.inputs.get(1)?);
    let mu = |t: Triangle, x: f64| ((x - t.a) / (t.b - t.a)).min((t.c - x) / (t.c - t.b)).max(0.0);
    let (s_lo, s_hi) = (std.lo, std.hi);
    let mut max_up = f64::NEG_INFINITY;
    for i in 0..=100 {
        let x = -FORCE_BOUND + 2.0 * FORCE_BOUND * f64::from(i) / 100.0;
        for j in 0..=200 {
            max_up = max_up.max(map(x, s_lo + (s_hi - s_lo) * f64::from(j) / 200.0));
        }
    }
    let stds = [0.0, 0.25e-3, 0.5e-3, 0.75e-3, 1e-3, 1.5e-3, 2e-3];
    let epss = [0.0, FORCE_BOUND, 1e3, 1e5, ps.b, pb.b];
    let grid = epss.iter().flat_map(|&x| stds.iter().map(move |&s| (x, s, map(x, s)))).collect();
    Some(Table6 {
        eps_half_width: e.hi.abs().max(e.lo.abs()),
        ps_peak: ps.b,
        pb_peak: pb.b,
        std_ze_foot: std_ze.a,
        force_bound: FORCE_BOUND,
        ps_degree_at_bound: mu(ps, FORCE_BOUND),
        max_up_at_bound: max_up,
        ze_ze: map(0.0, std_ze.b),
        ps_ze: map(ps.b, std_ze.b),
        pb_ze: map(pb.b, std_ze.b),
        grid,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::experiments::mechanisms::mechanisms;
    use crate::study::experiments::regime::regime;

    /// The regime part of the `--quick` mechanisms experiment: every combination in every
    /// scenario; the declared `faac` and `faac_eps_x` are the combinations "Table 1's universe,
    /// ε from x_c / from x"; a run whose λ_s never leaves its floor is `faac_no_rqsfm`'s; with the
    /// tank empty at the start a gate closes somewhere.
    #[test]
    fn the_regime_combinations_are_consistent() {
        let bench = crate::study::setup::bench::quick_test_bench();
        let runs = mechanisms(&bench, true, false);
        let reg = regime(&bench, &runs, false);
        let found = findings(&bench, &runs, &reg);
        assert_eq!(reg.combos.len(), runs.scenarios.len() * 7 * runs.seeds.len());
        assert_eq!(found.summary.len(), runs.scenarios.len() * 7);
        assert!(found.summary.iter().all(|s| s.seeds == runs.seeds.len()));
        assert_eq!(reg.eps_half_width, 5e6);
        let row = |s: &str, v: &str, seed: u64| {
            runs.activity
                .iter()
                .find(|r| r.scenario == s && r.controller == v && r.seed == seed)
                .expect("row")
        };
        for (c, vs) in reg.combos.iter().zip(&found.vs_no_rqsfm) {
            let literal = c.universe == reg.eps_half_width && !c.tank_empty;
            match (literal, c.measured) {
                (true, false) => assert_eq!(c.m, row(&c.scenario, "faac", c.seed).m, "{}", c.scenario),
                (true, true) => assert_eq!(c.m, row(&c.scenario, "faac_eps_x", c.seed).m, "{}", c.scenario),
                _ => {}
            }
            if c.activity.lambda_s.1 == c.activity.lambda_s.0 && !c.tank_empty {
                assert!(vs.is_none(), "{c:?}: {vs:?}");
            }
        }
        assert!(reg.combos.iter().any(|c| c.tank_empty && c.activity.gate_closed > 0.0));
        // Over the seeds: where no seed differs from faac_no_rqsfm the paired difference is 0
        // exactly; the noise differs between seeds, so the force STD's interval has a width; the
        // mean is the seeds' mean.
        for s in &found.summary {
            if s.differing == Some(0) {
                let d = s.d_force_std.expect("paired");
                assert_eq!((d.value, d.interval.width()), (0.0, 0.0), "{s:?}");
            }
            assert_eq!(s.differing.is_none(), s.tank_empty, "{s:?}");
        }
        let literal = |name: &str| {
            found
                .summary
                .iter()
                .find(|s| s.scenario == name && s.universe == 5e6 && !s.measured && !s.tank_empty)
        };
        let b = literal("sense_B").expect("sense_B");
        let f = b.force_std.expect("force STD");
        assert!(f.interval.width() > 0.0, "{b:?}");
        let seeds: Vec<f64> = reg
            .combos
            .iter()
            .filter(|c| c.scenario == "sense_B" && c.universe == 5e6 && !c.measured && !c.tank_empty)
            .map(|c| c.m.force_std)
            .collect();
        #[allow(clippy::cast_precision_loss)]
        let mean = seeds.iter().sum::<f64>() / seeds.len() as f64;
        assert!((f.value - mean).abs() < 1e-12 && seeds.len() == runs.seeds.len(), "{seeds:?}");
        let names: Vec<&str> = runs.scenarios.iter().map(|(n, _)| n.as_str()).collect();
        for n in ["ur_nominal", "stiff_paper_d17", "stiff_d8", "stiff_d17", "table9_nominal"] {
            assert!(names.contains(&n), "{names:?}");
        }
    }

    /// Table 6 on the shipped rules: a contact force of at most 25 N reaches ε's PS term only to a
    /// degree of 10⁻⁵, so RQ-SFM's upward output there is negligible; its reachable output, at ε
    /// ZE and STD at the ZE peak (1 mm), is negative; only ε of the order of 10⁶ N raises λ_s.
    #[test]
    fn table6_lets_a_contact_force_raise_lambda_s_only_negligibly() {
        let program = crate::reference::shipped();
        let cfg = faac_control::variants::config("faac").expect("faac");
        let t = table6(&program, cfg.rqsfm.as_ref().expect("rqsfm")).expect("rqsfm on NB…PB");
        assert_eq!((t.eps_half_width, t.ps_peak, t.pb_peak), (5e6, 2.5e6, 5e6));
        assert!((t.ps_degree_at_bound - 1e-5).abs() < 1e-12, "{}", t.ps_degree_at_bound);
        assert!(t.max_up_at_bound > 0.0 && t.max_up_at_bound < 1e-6, "{}", t.max_up_at_bound);
        assert!(t.ze_ze < -0.04, "{}", t.ze_ze);
        assert!(t.ps_ze > 0.01 && t.pb_ze > t.ps_ze, "{} {}", t.ps_ze, t.pb_ze);
        assert!((t.std_ze_foot - 0.5e-3).abs() < 1e-15, "{}", t.std_ze_foot);
        // Below the ZE column's foot every rule is ZE: the output is exactly 0 for any ε.
        assert!(t.grid.iter().filter(|&&(_, s, _)| s < t.std_ze_foot).all(|&(_, _, y)| y == 0.0));
    }
}
