//! How far each of the paper's claims survives the values it leaves open.
//!
//! The factors are the open choices: every `choice [lo, hi]` of the rules in use
//! (`faac_dsl::ir::Program::choices`) and the scenario's own open values
//! ([`scenario_choices`]). At each point of a design the claim controllers (AAC 1, AAC 2,
//! FAAC-M, FAAC) are rebuilt with the rules' values replaced, the polishing pass and the
//! Figs. 4–6 cases are re-run on the changed setup, and every claim of [`claims::CLAIMS`] is
//! evaluated. The designs:
//! - **one at a time**: each factor over `levels` values of its range, the others at their
//!   declared values;
//! - **joint grid**: the two most influential factors (most claims whose verdict flips along
//!   their one-at-a-time line) on a `levels × levels` grid;
//! - **box**: a Latin hypercube of `box_points` points over every factor's range at once
//!   (log-uniform for log ranges, fixed seed); the fraction of it in which a claim holds is the
//!   report's "fraction of the choice box".
//!
//! A point whose values the controller refuses (a cross check fails) is recorded as refused,
//! never dropped silently.

use rand::seq::SliceRandom as _;
use rand::SeedableRng as _;
use rayon::prelude::*;
use serde::Serialize;

use crate::engine::Engine;
use crate::study::analysis::claims::{self, CLAIMS};
use crate::study::experiments::figs::fig_cases;
use crate::study::experiments::polishing::polishing;
use crate::study::setup::bench::{Bench, CLAIM_CONTROLLERS};
use crate::study::setup::options::{Options, SensitivityRun};
use crate::study::setup::progress::Progress;
use crate::study::setup::scenarios::{Setup, TEACH_RATIO};
use faac_dsl::ir::Choice;

/// Seed of the box design's permutations.
const BOX_SEED: u64 = 11;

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
}

/// Sizes of the designs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Design {
    /// Values per factor in the one-at-a-time lines and per axis of the joint grid.
    pub levels: usize,
    /// Points of the box design (0: none).
    pub box_points: usize,
    /// Whether the joint grid runs.
    pub grid: bool,
}

impl Design {
    /// The full study (`faac study --sensitivity`): 7 levels, a 7 × 7 grid, 64 box points.
    pub const FULL: Design = Design { levels: 7, box_points: 64, grid: true };
    /// The main job's small part: each factor at both ends of its range, no grid, no box.
    pub const DEFAULT: Design = Design { levels: 2, box_points: 0, grid: false };

    /// The design a run of sensitivity level `run` includes, if any.
    pub fn of(run: SensitivityRun) -> Option<Design> {
        match run {
            SensitivityRun::Off => None,
            SensitivityRun::Default => Some(Design::DEFAULT),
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
    /// The two grid factors moved.
    Grid,
    /// Every factor moved (box design).
    Box,
}

/// One evaluated point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointResult {
    /// Its design.
    pub kind: Kind,
    /// One value per factor, SI.
    pub values: Vec<f64>,
    /// One verdict per claim of [`CLAIMS`]; empty when refused.
    pub verdicts: Vec<Option<bool>>,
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

/// Every factor: the rules' choices that a claim controller reads, then the scenario's.
pub fn factors(bench: &Bench) -> Vec<Factor> {
    let read = |c: &Choice| {
        CLAIM_CONTROLLERS
            .iter()
            .filter_map(|n| bench.program.variant(n))
            .any(|v| v.value(&c.name).is_some() && v.fixed(&c.name).is_none())
    };
    let mut seen = Vec::new();
    let mut out = Vec::new();
    for c in bench.program.choices.iter().filter(|c| read(c)) {
        if !seen.contains(&c.name) {
            seen.push(c.name.clone());
            out.push(Factor { choice: c.clone(), target: Target::Rules });
        }
    }
    out.extend(
        scenario_choices(&bench.setup).into_iter().map(|choice| Factor { choice, target: Target::Scenario }),
    );
    out
}

/// The value at fraction `u` ∈ [0, 1] of a choice's range, geometric if log.
pub fn at(c: &Choice, u: f64) -> f64 {
    if c.log {
        c.lo * (c.hi / c.lo).powf(u)
    } else {
        c.lo + (c.hi - c.lo) * u
    }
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
        Err(e) => PointResult { kind, values, verdicts: Vec::new(), refused: Some(e.to_string()) },
        Ok(bench) => {
            let figs = fig_cases(&bench, opts).rows;
            let polish = polishing(&bench).rows;
            let verdicts = claims::evaluate(&figs, &polish).into_iter().map(|v| v.holds).collect();
            PointResult { kind, values, verdicts, refused: None }
        }
    }
}

/// The one-at-a-time design: the baseline, then each factor over `levels` values.
pub fn one_at_a_time(factors: &[Factor], levels: usize) -> Vec<(Kind, Vec<f64>)> {
    let base: Vec<f64> = factors.iter().map(|f| f.choice.value).collect();
    let mut points = vec![(Kind::Baseline, base.clone())];
    for (i, f) in factors.iter().enumerate() {
        for v in f.choice.samples(levels) {
            let mut p = base.clone();
            p[i] = v;
            points.push((Kind::OneAtATime(i), p));
        }
    }
    points
}

/// A Latin hypercube of `n` points over every factor's range (stratum midpoints, one
/// permutation per factor from a fixed seed).
pub fn box_design(factors: &[Factor], n: usize) -> Vec<(Kind, Vec<f64>)> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(BOX_SEED);
    let perms: Vec<Vec<usize>> = factors
        .iter()
        .map(|_| {
            let mut p: Vec<usize> = (0..n).collect();
            p.shuffle(&mut rng);
            p
        })
        .collect();
    #[allow(clippy::cast_precision_loss, reason = "small counts")]
    let u = |k: usize| (k as f64 + 0.5) / n as f64;
    (0..n)
        .map(|j| (Kind::Box, factors.iter().zip(&perms).map(|(f, p)| at(&f.choice, u(p[j]))).collect()))
        .collect()
}

/// The joint grid of factors `a` and `b`, the others at their declared values.
pub fn grid_design(factors: &[Factor], a: usize, b: usize, levels: usize) -> Vec<(Kind, Vec<f64>)> {
    let base: Vec<f64> = factors.iter().map(|f| f.choice.value).collect();
    let (xs, ys) = (factors[a].choice.samples(levels), factors[b].choice.samples(levels));
    let mut points = Vec::new();
    for &y in &ys {
        for &x in &xs {
            let mut p = base.clone();
            p[a] = x;
            p[b] = y;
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
    points: Vec<(Kind, Vec<f64>)>,
    label: &str,
) -> Vec<PointResult> {
    let bar = Progress::new(label, points.len() as u64, opts.progress);
    let out = points
        .into_par_iter()
        .map(|(kind, values)| {
            let r = run_point(base, &opts.engine, opts, factors, kind, values);
            bar.inc();
            r
        })
        .collect();
    bar.finish();
    out
}

/// Per factor, the number of claims whose verdict differs between two of its one-at-a-time
/// points (or the baseline).
pub fn influence(factors: &[Factor], points: &[PointResult]) -> Vec<usize> {
    let baseline = points.iter().find(|p| p.kind == Kind::Baseline);
    (0..factors.len())
        .map(|i| {
            let line: Vec<&PointResult> =
                points.iter().filter(|p| p.kind == Kind::OneAtATime(i)).chain(baseline).collect();
            (0..CLAIMS.len())
                .filter(|&c| {
                    let seen = |b: bool| line.iter().any(|p| p.verdicts.get(c) == Some(&Some(b)));
                    seen(true) && seen(false)
                })
                .count()
        })
        .collect()
}

/// The two most influential factors (ties: declaration order), if there are two.
pub fn top_two(influence: &[usize]) -> Option<(usize, usize)> {
    let mut order: Vec<usize> = (0..influence.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(influence[i]));
    (order.len() >= 2).then(|| (order[0], order[1]))
}

/// Everything the sensitivity study measured.
#[derive(Debug, Clone)]
pub struct Sensitivity {
    /// The factors, in declaration order.
    pub factors: Vec<Factor>,
    /// The design's sizes.
    pub design: Design,
    /// Every point: baseline and one-at-a-time, then the grid, then the box.
    pub points: Vec<PointResult>,
    /// Claims flipped along each factor's line.
    pub influence: Vec<usize>,
    /// The grid's factors (x, y), when the grid ran.
    pub grid: Option<(usize, usize)>,
}

/// The points that depend on no other point's result: the baseline, the one-at-a-time lines
/// and the box (the grid's factors are chosen from the lines' results).
pub fn independent_points(factors: &[Factor], design: Design) -> Vec<(Kind, Vec<f64>)> {
    let mut points = one_at_a_time(factors, design.levels);
    if design.box_points > 0 {
        points.extend(box_design(factors, design.box_points));
    }
    points
}

/// Completes a study from the results of its independent points (in
/// [`independent_points`] order): the influence of each factor, then the joint grid.
pub fn finish(
    base: &Bench,
    opts: &Options,
    factors: Vec<Factor>,
    design: Design,
    independent: Vec<PointResult>,
) -> Sensitivity {
    let (mut points, boxed): (Vec<PointResult>, Vec<PointResult>) =
        independent.into_iter().partition(|p| p.kind != Kind::Box);
    let influence = influence(&factors, &points);
    let grid = if design.grid { top_two(&influence) } else { None };
    if let Some((a, b)) = grid {
        points.extend(run_points(
            base,
            opts,
            &factors,
            grid_design(&factors, a, b, design.levels),
            "sensitivity grid",
        ));
    }
    points.extend(boxed);
    Sensitivity { factors, design, points, influence, grid }
}

/// Runs the sensitivity study on `design`.
pub fn sensitivity(base: &Bench, opts: &Options, design: Design) -> Sensitivity {
    let factors = factors(base);
    let independent = run_points(base, opts, &factors, independent_points(&factors, design), "sensitivity");
    finish(base, opts, factors, design, independent)
}

/// One claim's summary over a sensitivity study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClaimSummary {
    /// The claim's id.
    pub claim: &'static str,
    /// Verdict at the declared values.
    pub baseline: Option<bool>,
    /// Box points where it holds, and where it was decided (refused and undecided excluded).
    pub box_holds: usize,
    /// Box points where it was decided.
    pub box_decided: usize,
    /// The factors whose one-at-a-time line flips it, each with the values at which it holds.
    pub deciding: Vec<(String, Vec<f64>)>,
}

impl ClaimSummary {
    /// The fraction of the box in which the claim holds, if the box ran and decided it.
    pub fn box_fraction(&self) -> Option<f64> {
        #[allow(clippy::cast_precision_loss, reason = "small counts")]
        (self.box_decided > 0).then(|| self.box_holds as f64 / self.box_decided as f64)
    }
}

/// Per claim: baseline verdict, fraction of the box, the deciding factors.
pub fn summarise(s: &Sensitivity) -> Vec<ClaimSummary> {
    let baseline = s.points.iter().find(|p| p.kind == Kind::Baseline);
    CLAIMS
        .iter()
        .enumerate()
        .map(|(c, claim)| {
            let verdict = |p: &PointResult| p.verdicts.get(c).copied().flatten();
            let boxed: Vec<bool> =
                s.points.iter().filter(|p| p.kind == Kind::Box).filter_map(verdict).collect();
            let deciding = s
                .factors
                .iter()
                .enumerate()
                .filter_map(|(i, f)| {
                    let line: Vec<&PointResult> =
                        s.points.iter().filter(|p| p.kind == Kind::OneAtATime(i)).chain(baseline).collect();
                    let holds: Vec<f64> =
                        line.iter().filter(|p| verdict(p) == Some(true)).map(|p| p.values[i]).collect();
                    let fails = line.iter().any(|p| verdict(p) == Some(false));
                    (!holds.is_empty() && fails).then(|| (f.choice.name.clone(), holds))
                })
                .collect();
            ClaimSummary {
                claim: claim.id,
                baseline: baseline.and_then(verdict),
                box_holds: boxed.iter().filter(|&&b| b).count(),
                box_decided: boxed.len(),
                deciding,
            }
        })
        .collect()
}
