//! The regime each mechanism exists for (issue #19, item 3), what its runs say: how each
//! combination's run of `faac` differs from `faac_no_rqsfm` in the same scenario, in which
//! scenarios RQ-SFM raised λ_s ([`acting`]), and what Table 6 lets RQ-SFM do at all, computed
//! from the rules' map ([`Table6`]).

use serde::Serialize;

use crate::study::analysis::mechanisms::largest_difference;
use crate::study::experiments::mechanisms::MechRuns;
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
    /// Table 6's evidence; `None` when the rules have no `faac` with an RQ-SFM.
    pub table6: Option<Table6>,
}

/// The findings of the regime runs `reg`, against the mechanisms experiment's `runs`.
pub fn findings(bench: &Bench, runs: &MechRuns, reg: &RegimeRuns) -> RegimeFindings {
    let vs_no_rqsfm = reg
        .combos
        .iter()
        .map(|c| {
            if c.tank_empty {
                return None;
            }
            let base =
                runs.activity.iter().find(|r| r.controller == "faac_no_rqsfm" && r.scenario == c.scenario)?;
            largest_difference(&c.m, &base.m).map(|(name, a, b, _)| (name.to_string(), a, b))
        })
        .collect();
    let faac = bench.variants().iter().any(|v| v == "faac").then(|| bench.config("faac"));
    let table6 = faac.and_then(|c| c.rqsfm.as_ref().and_then(|f| table6(&bench.program, f)));
    RegimeFindings { vs_no_rqsfm, table6 }
}

/// The scenarios in which `faac` under an ε combination (the rules' T(0)) moved λ_s off its
/// floor, and in which its metrics differ from `faac_no_rqsfm`'s (`vs`, parallel to `combos`).
pub fn acting<'a>(
    combos: &'a [ComboRun],
    vs: &[Option<(String, f64, f64)>],
    universe: f64,
    measured: bool,
) -> (Vec<&'a str>, Vec<&'a str>) {
    let mine = || {
        combos
            .iter()
            .zip(vs)
            .filter(move |(c, _)| c.universe == universe && c.measured == measured && !c.tank_empty)
    };
    let raised = mine()
        .filter(|(c, _)| c.activity.lambda_s.1 > c.activity.lambda_s.0)
        .map(|(c, _)| c.scenario.as_str());
    let differs = mine().filter(|(_, v)| v.is_some()).map(|(c, _)| c.scenario.as_str());
    (raised.collect(), differs.collect())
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
        let runs = mechanisms(&bench, true);
        let reg = regime(&bench, &runs);
        let found = findings(&bench, &runs, &reg);
        assert_eq!(reg.combos.len(), runs.scenarios.len() * 7);
        assert_eq!(reg.eps_half_width, 5e6);
        let row = |s: &str, v: &str| {
            runs.activity.iter().find(|r| r.scenario == s && r.controller == v).expect("row")
        };
        for (c, vs) in reg.combos.iter().zip(&found.vs_no_rqsfm) {
            let literal = c.universe == reg.eps_half_width && !c.tank_empty;
            match (literal, c.measured) {
                (true, false) => assert_eq!(c.m, row(&c.scenario, "faac").m, "{}", c.scenario),
                (true, true) => assert_eq!(c.m, row(&c.scenario, "faac_eps_x").m, "{}", c.scenario),
                _ => {}
            }
            if c.activity.lambda_s.1 == c.activity.lambda_s.0 && !c.tank_empty {
                assert!(vs.is_none(), "{c:?}: {vs:?}");
            }
        }
        assert!(reg.combos.iter().any(|c| c.tank_empty && c.activity.gate_closed > 0.0));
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
