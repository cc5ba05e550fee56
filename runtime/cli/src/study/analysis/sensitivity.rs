//! How far each of the paper's claims survives the values it leaves open: a global sensitivity
//! analysis over every open choice (docs/study.md, "Global sensitivity").
//!
//! The factors are the open choices: every `choice [lo, hi]` of the rules in use that a claim
//! controller reads (`faac_dsl::ir::Program::choices`) and the scenario's own open values
//! ([`scenario_choices`]). A design lives in the unit cube; [`space`] maps it to values, with
//! λ_s(0) drawn over the part of its range the controller accepts, `[2 kg, min(5 kg, λ_M,3(0))]`
//! (`stats::design::Factor::capped_by`), so that every point of the cube is feasible and no point
//! is refused. At each point the claim controllers (AAC 1, AAC 2, FAAC-M, FAAC) are rebuilt with
//! the values replaced, the polishing pass and the Figs. 4–6 cases re-run on the setup's seeds
//! (10 in the full study), and every claim of [`CLAIMS`] evaluated: its verdict and its margin.
//! The designs:
//! - **one at a time** (pictures): each factor over `levels` values of its unit range, the
//!   others at their declared values;
//! - **Morris** screening of every factor: `morris_r` trajectories (Campolongo's spread
//!   selection) on a `morris_levels` grid; μ* with a bootstrap interval and σ per claim;
//! - **Sobol'**: first- and total-order indices with bootstrap intervals (Saltelli's design on a
//!   scrambled Sobol' sequence, `sobol_n` rows) over the `sobol_top` factors that Morris ranks
//!   first, the others at their declared values;
//! - **box**: `box_points` points of a scrambled Sobol' sequence over every factor at once: the
//!   fraction of the box in which each claim holds, with a Wilson interval;
//! - **grid**: the two factors of largest total-order index on a `levels × levels` grid.

use rayon::prelude::*;
use serde::Serialize;

use crate::engine::Engine;
use crate::stats::design::{Factor as DesignFactor, Scale, Space};
use crate::stats::interval::RESAMPLES;
use crate::stats::morris::{Morris, MorrisIndex};
use crate::stats::proportion::wilson;
use crate::stats::sobol::{sequence, Saltelli, SobolIndex};
use crate::stats::{Estimate, Verdict, LEVEL};
use crate::study::analysis::claims::{self, CLAIMS};
use crate::study::experiments::figs::fig_cases;
use crate::study::experiments::polishing::polishing;
use crate::study::setup::bench::{Bench, CLAIM_CONTROLLERS};
use crate::study::setup::options::{Options, SensitivityRun};
use crate::study::setup::progress::Progress;
use crate::study::setup::scenarios::{Setup, TEACH_RATIO};
use faac_dsl::ir::Choice;

/// Seed of the Morris trajectories.
const MORRIS_SEED: u64 = 17;
/// Seed of the box's scrambled Sobol' sequence.
const BOX_SEED: u32 = 11;
/// Seed of the Saltelli design's scrambled Sobol' sequence.
const SOBOL_SEED: u32 = 23;
/// Seed of the bootstrap resampling of μ* and of the Sobol' indices.
const BOOT_SEED: u64 = 29;

/// A factor that must not exceed another: (factor, the factor that caps it). The controller
/// refuses λ_s(0) > λ_M,3(0) (Eq. 26).
const CAPPED: &[(&str, &str)] = &[("lambda_s_init", "lambda_m3_init")];

/// Where a factor acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Target {
    /// A schema value of the rules (every claim controller that reads it).
    Rules,
    /// A value of the scenario ([`Setup`]).
    Scenario,
}

/// One factor of the study: an open choice and where it acts.
#[derive(Debug, Clone, PartialEq)]
pub struct Factor {
    /// The choice: name, declared value, range, spacing, unit and reason.
    pub choice: Choice,
    /// Rules or scenario.
    pub target: Target,
    /// The factor whose value caps this one's range (index), if any.
    pub capped_by: Option<usize>,
}

/// Sizes of the designs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Design {
    /// Values per factor in the one-at-a-time lines (0: the declared point alone).
    pub oat_levels: usize,
    /// Values per axis of the joint grid.
    pub levels: usize,
    /// Morris trajectories (0: no Morris, no Sobol', no grid).
    pub morris_r: usize,
    /// Levels of the Morris grid.
    pub morris_levels: usize,
    /// Rows N of the Saltelli design (a power of two; 0: none).
    pub sobol_n: usize,
    /// Factors of the Sobol' analysis (the first by Morris).
    pub sobol_top: usize,
    /// Points of the box design (0: none).
    pub box_points: usize,
    /// Whether the joint grid runs.
    pub grid: bool,
}

impl Design {
    /// The full study (`faac study --sensitivity`), sized for 20 minutes on 2 cores at 10 seeds
    /// a point (docs/study.md, BENCHMARKS.md).
    pub const FULL: Design = Design {
        oat_levels: 0,
        levels: 5,
        morris_r: 10,
        morris_levels: 4,
        sobol_n: 32,
        sobol_top: 4,
        box_points: 64,
        grid: true,
    };
    /// `--quick --sensitivity`: every design at its smallest, for tests.
    pub const QUICK: Design = Design {
        oat_levels: 0,
        levels: 2,
        morris_r: 2,
        morris_levels: 4,
        sobol_n: 4,
        sobol_top: 2,
        box_points: 4,
        grid: true,
    };

    /// The design a run of sensitivity level `run` includes, if any: none in the main job (its
    /// minute holds the claims over the seeds and the fairness arms), [`Design::FULL`] under
    /// `--sensitivity`, [`Design::QUICK`] under `--quick --sensitivity`.
    pub fn of(run: SensitivityRun, quick: bool) -> Option<Design> {
        match run {
            SensitivityRun::Off | SensitivityRun::Default => None,
            SensitivityRun::Full if quick => Some(Design::QUICK),
            SensitivityRun::Full => Some(Design::FULL),
        }
    }
}

/// Which design a point belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Kind {
    /// Every factor at its declared value.
    Baseline,
    /// One factor (its index) moved.
    OneAtATime(usize),
    /// A point of a Morris trajectory.
    Morris,
    /// A point of the box.
    Box,
    /// A point of the Saltelli design.
    Sobol,
    /// The two grid factors moved.
    Grid,
}

impl Kind {
    /// The name `sensitivity.csv` gives the design.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Baseline => "baseline",
            Kind::OneAtATime(_) => "one_at_a_time",
            Kind::Morris => "morris",
            Kind::Box => "box",
            Kind::Sobol => "sobol",
            Kind::Grid => "grid",
        }
    }
}

/// One evaluated point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointResult {
    /// Its design.
    pub kind: Kind,
    /// One value per factor, SI.
    pub values: Vec<f64>,
    /// One verdict per claim of [`CLAIMS`] (`None`: undecided); empty when refused.
    pub verdicts: Vec<Option<Verdict>>,
    /// One margin per claim (`claims::Outcome::index_margin`; NaN when none); empty when refused.
    pub margins: Vec<f64>,
    /// Why the controller refused the values, if it did.
    pub refused: Option<String>,
}

/// The scenario's open values as choices: the polishing cell of §5 that the paper describes
/// only qualitatively. Ranges from `../shared/notes/hardware.md` (sections 3, 4 and 6); values
/// SI, units as displayed.
pub fn scenario_choices(setup: &Setup) -> Vec<Choice> {
    let c = |name: &str, value: f64, lo: f64, hi: f64, unit: &str, reason: &str| Choice {
        block: "scenario".into(),
        name: name.into(),
        value,
        lo: lo.min(value),
        hi: hi.max(value),
        log: lo > 0.0 && hi / lo >= 10.0,
        unit: unit.into(),
        unit_factor: faac_dsl::front::fz::parse::unit_text(unit).map_or(1.0, |u| u.factor),
        reason: reason.into(),
        line: 0,
    };
    vec![
        c(
            "polish_speed",
            setup.polish_speed,
            0.005,
            0.05,
            "mm/s",
            "robot feed for a fender pass, 5–50 mm/s (hand slow-cut speed 6–13 mm/s is the lower anchor)",
        ),
        c(
            "polish_stiffness",
            setup.polish_stiffness,
            3e3,
            5e4,
            "N/m",
            "pad and mid-panel in series, 3–30 N/mm; a pad alone 5–50 N/mm",
        ),
        c("polish_crown", setup.polish_crown, 0.005, 0.04, "mm", "height change over a 400 mm pass, 5–40 mm"),
        c(
            "polish_lip_stiffness",
            setup.polish_lip_stiffness,
            1.0,
            10.0,
            "",
            "edge stiffness ≥ 100 N/mm against 10–100 N/mm mid-panel: a factor of 1–10",
        ),
        c(
            "teach_ratio",
            setup.teach_ratio.unwrap_or(TEACH_RATIO),
            1.25,
            5.0,
            "",
            "depth of the taught path (AAC's Δ_r) in deepest contacts: the paper teaches on the surface and \
             gives no depth; 1.25–5 puts AAC's steady stiffness on the softest contact between 4 k_e and k_e/4",
        ),
    ]
}

/// Sets the scenario value `name` of `setup`; `false` when it names none.
pub fn apply_scenario(setup: &mut Setup, name: &str, value: f64) -> bool {
    let slot = match name {
        "polish_speed" => &mut setup.polish_speed,
        "polish_stiffness" => &mut setup.polish_stiffness,
        "polish_crown" => &mut setup.polish_crown,
        "polish_lip_stiffness" => &mut setup.polish_lip_stiffness,
        "teach_ratio" => {
            setup.teach_ratio = Some(value);
            return true;
        }
        _ => return false,
    };
    *slot = value;
    true
}

/// Every factor: the rules' choices that a claim controller reads, then the scenario's; a
/// capped factor records its cap's index.
pub fn factors(bench: &Bench) -> Vec<Factor> {
    let read = |c: &Choice| {
        CLAIM_CONTROLLERS
            .iter()
            .filter_map(|n| bench.program.variant(n))
            .any(|v| v.value(&c.name).is_some() && v.fixed(&c.name).is_none())
    };
    let mut out: Vec<Factor> = Vec::new();
    for c in bench.program.choices.iter().filter(|c| read(c)) {
        if !out.iter().any(|f| f.choice.name == c.name) {
            out.push(Factor { choice: c.clone(), target: Target::Rules, capped_by: None });
        }
    }
    out.extend(scenario_choices(&bench.setup).into_iter().map(|choice| Factor {
        choice,
        target: Target::Scenario,
        capped_by: None,
    }));
    for &(name, cap) in CAPPED {
        let (Some(i), Some(j)) =
            (out.iter().position(|f| f.choice.name == name), out.iter().position(|f| f.choice.name == cap))
        else {
            continue;
        };
        if j < i {
            out[i].capped_by = Some(j);
        }
    }
    out
}

/// The map from the unit cube to the factors' values (log or linear as declared; a capped factor
/// over the feasible part of its range).
pub fn space(factors: &[Factor]) -> Space {
    let build = || -> crate::stats::Result<Space> {
        let fs = factors
            .iter()
            .map(|f| {
                let c = &f.choice;
                let scale = if c.log { Scale::Log } else { Scale::Linear };
                match f.capped_by {
                    Some(j) => DesignFactor::capped_by(&c.name, c.lo, c.hi, scale, j),
                    None => DesignFactor::from_choice(c),
                }
            })
            .collect::<crate::stats::Result<Vec<_>>>()?;
        Space::new(fs)
    };
    build().expect("every declared choice has a usable range (faac check verifies lo < hi, lo > 0 on log)")
}

/// The declared point in unit coordinates.
pub fn declared_unit(factors: &[Factor]) -> Vec<f64> {
    let values: Vec<f64> = factors.iter().map(|f| f.choice.value).collect();
    space(factors).unit(&values).expect("one value per factor")
}

/// The values of unit point `u` (what a point's row in `sensitivity.csv` records).
pub fn values_at(factors: &[Factor], u: &[f64]) -> Vec<f64> {
    let clamped: Vec<f64> = u.iter().map(|x| x.clamp(0.0, 1.0)).collect();
    space(factors).map(&clamped).expect("a unit point of the right length")
}

/// Runs the claim controllers at `values` (one per factor) and evaluates every claim.
fn run_point(
    base: &Bench,
    engine: &Engine,
    opts: &Options,
    factors: &[Factor],
    kind: Kind,
    values: Vec<f64>,
) -> PointResult {
    let mut setup = base.setup.clone();
    let mut overrides = Vec::new();
    for (f, &v) in factors.iter().zip(&values) {
        match f.target {
            Target::Rules => overrides.push((f.choice.name.clone(), v)),
            Target::Scenario => {
                apply_scenario(&mut setup, &f.choice.name, v);
            }
        }
    }
    let names = base.claim_controllers();
    match base.for_point(engine, &overrides, setup, &names) {
        Err(e) => PointResult {
            kind,
            values,
            verdicts: Vec::new(),
            margins: Vec::new(),
            refused: Some(e.to_string()),
        },
        Ok(bench) => {
            let figs = fig_cases(&bench, opts).rows;
            let polish = polishing(&bench).rows;
            let outcomes = claims::evaluate(&figs, &polish);
            PointResult {
                kind,
                values,
                verdicts: outcomes.iter().map(|o| o.verdict).collect(),
                margins: outcomes.iter().map(|o| o.index_margin).collect(),
                refused: None,
            }
        }
    }
}

/// A point of a design: its kind and its unit coordinates.
type UnitPoint = (Kind, Vec<f64>);

/// The baseline, then each factor over `levels` values of its unit range (others declared);
/// the baseline alone when `levels` is 0.
pub fn one_at_a_time(factors: &[Factor], levels: usize) -> Vec<UnitPoint> {
    let base = declared_unit(factors);
    let n = levels.max(2);
    let mut points = vec![(Kind::Baseline, base.clone())];
    for i in (0..factors.len()).filter(|_| levels > 0) {
        for l in 0..n {
            let mut p = base.clone();
            #[allow(clippy::cast_precision_loss, reason = "small counts")]
            let u = l as f64 / (n - 1) as f64;
            p[i] = u;
            points.push((Kind::OneAtATime(i), p));
        }
    }
    points
}

/// The Morris design over every factor.
pub fn morris(factors: &[Factor], design: Design) -> Option<Morris> {
    (design.morris_r > 0 && !factors.is_empty())
        .then(|| {
            Morris::campolongo(
                factors.len(),
                design.morris_levels,
                design.morris_r,
                10 * design.morris_r,
                MORRIS_SEED,
            )
            .ok()
        })
        .flatten()
}

/// The points of a scrambled Sobol' sequence over every factor.
pub fn box_design(factors: &[Factor], n: usize) -> Vec<UnitPoint> {
    if n == 0 || factors.is_empty() {
        return Vec::new();
    }
    sequence(n, factors.len(), BOX_SEED)
        .map_or_else(|_| Vec::new(), |s| s.into_iter().map(|u| (Kind::Box, u)).collect())
}

/// The Saltelli design over the factors `top` (indices), the others at their declared values.
pub fn sobol_design(factors: &[Factor], top: &[usize], n: usize) -> Option<(Saltelli, Vec<UnitPoint>)> {
    let s = Saltelli::new(top.len(), n, SOBOL_SEED).ok()?;
    let base = declared_unit(factors);
    let points = s
        .points()
        .into_iter()
        .map(|u| {
            let mut p = base.clone();
            for (&i, &x) in top.iter().zip(&u) {
                p[i] = x;
            }
            (Kind::Sobol, p)
        })
        .collect();
    Some((s, points))
}

/// The joint grid of factors `a` and `b` over their unit ranges, the others declared.
pub fn grid_design(factors: &[Factor], a: usize, b: usize, levels: usize) -> Vec<UnitPoint> {
    let base = declared_unit(factors);
    let n = levels.max(2);
    #[allow(clippy::cast_precision_loss, reason = "small counts")]
    let at = |l: usize| l as f64 / (n - 1) as f64;
    let mut points = Vec::new();
    for y in 0..n {
        for x in 0..n {
            let mut p = base.clone();
            p[a] = at(x);
            p[b] = at(y);
            points.push((Kind::Grid, p));
        }
    }
    points
}

/// Runs `points` (all, or a shard's part) in parallel, with progress.
pub fn run_points(
    base: &Bench,
    opts: &Options,
    factors: &[Factor],
    points: Vec<UnitPoint>,
    label: &str,
) -> Vec<PointResult> {
    let bar = Progress::new(label, points.len() as u64, opts.progress);
    let out = points
        .into_par_iter()
        .map(|(kind, u)| {
            let r = run_point(base, &opts.engine, opts, factors, kind, values_at(factors, &u));
            bar.inc();
            r
        })
        .collect();
    bar.finish();
    out
}

/// The points that depend on no other point's result: the baseline, the one-at-a-time lines,
/// the Morris trajectories and the box (Sobol's factors come from Morris, the grid's from Sobol').
pub fn independent_points(factors: &[Factor], design: Design) -> Vec<UnitPoint> {
    let mut points = one_at_a_time(factors, design.oat_levels);
    if let Some(m) = morris(factors, design) {
        points.extend(m.points().into_iter().map(|u| (Kind::Morris, u)));
    }
    points.extend(box_design(factors, design.box_points));
    points
}

/// One claim's Morris indices (one per factor), or why there are none.
pub type MorrisRow = Result<Vec<MorrisIndex>, String>;
/// One claim's Sobol' indices (one per factor of the analysis), or why there are none.
pub type SobolRow = Result<Vec<SobolIndex>, String>;

/// Everything the sensitivity study measured.
#[derive(Debug, Clone)]
pub struct Sensitivity {
    /// The factors, in declaration order.
    pub factors: Vec<Factor>,
    /// The design's sizes.
    pub design: Design,
    /// Every point: baseline and one-at-a-time, Morris, box, then Sobol' and the grid.
    pub points: Vec<PointResult>,
    /// Per claim, the Morris indices of every factor.
    pub morris: Vec<MorrisRow>,
    /// The factors of the Sobol' analysis (indices), by Morris rank.
    pub sobol_factors: Vec<usize>,
    /// Per claim, the Sobol' indices of `sobol_factors`.
    pub sobol: Vec<SobolRow>,
    /// Per claim, how many points' margins were not finite and were replaced by the design's
    /// worst finite margin (a subject that never touched) before the indices.
    pub replaced: Vec<usize>,
    /// The grid's factors (x, y), when the grid ran.
    pub grid: Option<(usize, usize)>,
}

/// The margins of claim `c` at `points`, non-finite ones replaced by the smallest finite one;
/// with the number replaced. `None` when no margin is finite.
fn claim_margins(points: &[&PointResult], c: usize) -> Option<(Vec<f64>, usize)> {
    let raw: Vec<f64> = points.iter().map(|p| p.margins.get(c).copied().unwrap_or(f64::NAN)).collect();
    let worst = raw.iter().copied().filter(|x| x.is_finite()).fold(f64::INFINITY, f64::min);
    if !worst.is_finite() {
        return None;
    }
    let replaced = raw.iter().filter(|x| !x.is_finite()).count();
    Some((raw.into_iter().map(|x| if x.is_finite() { x } else { worst }).collect(), replaced))
}

/// Per claim, Morris indices over the Morris points (in design order).
fn morris_indices(m: &Morris, points: &[&PointResult]) -> (Vec<MorrisRow>, Vec<usize>) {
    CLAIMS
        .iter()
        .enumerate()
        .map(|(c, _)| match claim_margins(points, c) {
            None => (Err("no finite margin".to_string()), points.len()),
            Some((y, n)) => (m.analyze(&y, RESAMPLES, BOOT_SEED, LEVEL).map_err(|e| e.to_string()), n),
        })
        .unzip()
}

/// The `n` factors Morris ranks first: each factor's μ* as a share of the largest μ* of the same
/// comparison claim, maximised over the comparisons; ties by declaration order.
pub fn top_factors(morris: &[MorrisRow], k: usize, n: usize) -> Vec<usize> {
    let mut score = vec![0.0f64; k];
    for (row, claim) in morris.iter().zip(&CLAIMS) {
        let Ok(row) = row else { continue };
        if claim.is_value() {
            continue;
        }
        let top = row.iter().map(|m| m.mu_star.value).fold(0.0, f64::max);
        if top > 0.0 {
            for (s, m) in score.iter_mut().zip(row) {
                *s = s.max(m.mu_star.value / top);
            }
        }
    }
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&a, &b| score[b].total_cmp(&score[a]));
    order.truncate(n.min(k));
    order
}

/// The two factors of the Sobol' analysis with the largest total-order index over the
/// comparison claims.
fn grid_axes(sobol: &[SobolRow], factors: &[usize]) -> Option<(usize, usize)> {
    let mut score = vec![0.0f64; factors.len()];
    for (row, claim) in sobol.iter().zip(&CLAIMS) {
        let Ok(row) = row else { continue };
        if claim.is_value() {
            continue;
        }
        for (s, i) in score.iter_mut().zip(row) {
            *s = s.max(i.total.value);
        }
    }
    let mut order: Vec<usize> = (0..factors.len()).collect();
    order.sort_by(|&a, &b| score[b].total_cmp(&score[a]));
    (order.len() >= 2).then(|| (factors[order[0]], factors[order[1]]))
}

/// Completes a study from the results of its independent points (in [`independent_points`]
/// order): Morris indices, then the Sobol' design over the top factors, then the grid.
pub fn finish(
    base: &Bench,
    opts: &Options,
    factors: Vec<Factor>,
    design: Design,
    mut points: Vec<PointResult>,
) -> Sensitivity {
    let k = factors.len();
    let mut s = Sensitivity {
        factors,
        design,
        points: Vec::new(),
        morris: Vec::new(),
        sobol_factors: Vec::new(),
        sobol: Vec::new(),
        replaced: vec![0; CLAIMS.len()],
        grid: None,
    };
    if let Some(m) = morris(&s.factors, design) {
        let mp: Vec<&PointResult> = points.iter().filter(|p| p.kind == Kind::Morris).collect();
        let (rows, replaced) = morris_indices(&m, &mp);
        s.morris = rows;
        s.replaced = replaced;
        s.sobol_factors = top_factors(&s.morris, k, design.sobol_top);
    }
    if let Some((saltelli, sp)) = sobol_design(&s.factors, &s.sobol_factors, design.sobol_n) {
        let run = run_points(base, opts, &s.factors, sp, "sensitivity: Sobol'");
        let refs: Vec<&PointResult> = run.iter().collect();
        s.sobol = (0..CLAIMS.len())
            .map(|c| match claim_margins(&refs, c) {
                None => Err("no finite margin".to_string()),
                Some((y, _)) => saltelli.analyze(&y, RESAMPLES, BOOT_SEED, LEVEL).map_err(|e| e.to_string()),
            })
            .collect();
        points.extend(run);
        s.grid = if design.grid { grid_axes(&s.sobol, &s.sobol_factors) } else { None };
    }
    if let Some((a, b)) = s.grid {
        points.extend(run_points(
            base,
            opts,
            &s.factors,
            grid_design(&s.factors, a, b, design.levels),
            "sensitivity grid",
        ));
    }
    s.points = points;
    s
}

/// Runs the sensitivity study on `design`.
pub fn sensitivity(base: &Bench, opts: &Options, design: Design) -> Sensitivity {
    let factors = factors(base);
    let independent = run_points(base, opts, &factors, independent_points(&factors, design), "sensitivity");
    finish(base, opts, factors, design, independent)
}

/// One claim's box: verdict counts and the fraction in which it holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoxFraction {
    /// Points where it holds.
    pub holds: u64,
    /// Points where it fails (a winner that does not track included).
    pub fails: u64,
    /// Of those, points where the winner does not track.
    pub untracked: u64,
    /// Points where it is inconclusive (counted apart).
    pub inconclusive: u64,
    /// Points where it could not be decided (a controller or case missing).
    pub undecided: u64,
    /// holds / (holds + fails) with its 95 % Wilson interval, if any point was decided.
    pub fraction: Option<Estimate>,
}

/// The box fraction of claim `c` over the box points of `s`.
pub fn box_fraction(s: &Sensitivity, c: usize) -> Option<BoxFraction> {
    let boxed: Vec<Option<Verdict>> = s
        .points
        .iter()
        .filter(|p| p.kind == Kind::Box && p.refused.is_none())
        .map(|p| p.verdicts.get(c).copied().flatten())
        .collect();
    if boxed.is_empty() {
        return None;
    }
    let count = |f: &dyn Fn(&Option<Verdict>) -> bool| boxed.iter().filter(|v| f(v)).count() as u64;
    let holds = count(&|v| *v == Some(Verdict::Holds));
    let fails = count(&|v| matches!(v, Some(Verdict::Fails(_))));
    Some(BoxFraction {
        holds,
        fails,
        untracked: count(&|v| *v == Some(Verdict::NOT_TRACKING)),
        inconclusive: count(&|v| *v == Some(Verdict::Inconclusive)),
        undecided: count(&|v| v.is_none()),
        fraction: wilson(holds, holds + fails, LEVEL).ok(),
    })
}

/// The verdict of claim `c` at the declared values (the baseline point).
pub fn baseline_verdict(s: &Sensitivity, c: usize) -> Option<Verdict> {
    s.points.iter().find(|p| p.kind == Kind::Baseline).and_then(|p| p.verdicts.get(c).copied().flatten())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn choice(name: &str, value: f64, lo: f64, hi: f64) -> Choice {
        Choice {
            block: "b".into(),
            name: name.into(),
            value,
            lo,
            hi,
            log: false,
            unit: String::new(),
            unit_factor: 1.0,
            reason: String::new(),
            line: 0,
        }
    }

    #[test]
    fn a_capped_factor_keeps_every_point_feasible_and_the_declared_point_maps_back() {
        let fs = vec![
            Factor {
                choice: choice("lambda_m3_init", 3.0, 2.0, 10.0),
                target: Target::Rules,
                capped_by: None,
            },
            Factor {
                choice: choice("lambda_s_init", 2.0, 2.0, 5.0),
                target: Target::Rules,
                capped_by: Some(0),
            },
        ];
        for (_, u) in box_design(&fs, 256) {
            let v = values_at(&fs, &u);
            assert!(v[1] <= v[0] + 1e-12 && v[1] >= 2.0, "λ_s(0) {} > λ_M,3(0) {}", v[1], v[0]);
        }
        let back = values_at(&fs, &declared_unit(&fs));
        assert!((back[0] - 3.0).abs() < 1e-12 && (back[1] - 2.0).abs() < 1e-12, "{back:?}");
        // The one-at-a-time line of λ_s(0) stays below the declared λ_M,3(0).
        for (_, u) in one_at_a_time(&fs, 5).into_iter().filter(|p| p.0 == Kind::OneAtATime(1)) {
            assert!(values_at(&fs, &u)[1] <= 3.0 + 1e-12);
        }
    }

    #[test]
    fn morris_ranks_the_factor_a_comparison_moves_first() {
        // Claim 0 (a comparison) depends on factor 2 only, strongly, and a little on factor 0.
        let k = 4;
        let m = Morris::campolongo(k, 4, 10, 40, 3).expect("design");
        let mut rows = vec![Err("n/a".to_string()); CLAIMS.len()];
        let y: Vec<f64> = m.points().iter().map(|u| 5.0 * u[2] + 0.5 * u[0]).collect();
        rows[0] = Ok(m.analyze(&y, 200, 1, LEVEL).expect("indices"));
        assert_eq!(top_factors(&rows, k, 2), vec![2, 0]);
    }
}
