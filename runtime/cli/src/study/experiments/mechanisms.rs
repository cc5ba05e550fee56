//! The mechanisms experiment: every scenario of `setup::mechanisms` run for every variant on
//! each of the study's paired noise seeds (`Setup::seeds`: every variant at a seed sees the same
//! noise sequence), and per run the mechanism activity (how often each map's output is non-zero, a tank gate closed,
//! η_T < 1, recovery running) and, for `faac`, how the map inputs cover their universes. What
//! these say across runs (does an ablation differ, pooled coverage, warnings) is
//! `analysis::mechanisms`. The scenarios include the regime ones on a UR-like plant
//! (`setup::regime`); `faac` under each ε combination on them is `experiments::regime`.

use std::ops::Range;

use rayon::prelude::*;
use serde::Serialize;

use crate::metrics::{segment, SegmentMetrics};
use crate::study::setup::bench::Bench;
use crate::study::setup::mechanisms::{MechScenario, MechSetup};
use crate::study::setup::progress::Progress;
use crate::study::setup::regime::{all_scenarios, RegimeSetup};
use crate::study::setup::scenarios::spec;
use faac_control::controller::StepOutput;
use faac_control::sim::{simulate, Scenario, Trace};
use faac_dsl::ir::Program;

/// Bins of each coverage histogram over the universe.
pub const BINS: usize = 40;

/// A map output counts as non-zero when its magnitude exceeds this share of its output
/// universe's width (1e-12: far above rounding of an exact centroid, 3.5·10⁻¹⁸ kg under the
/// reference engine, far below any output that moves a parameter).
pub const ZERO_SHARE: f64 = 1e-12;

/// The non-zero thresholds of the three maps' outputs: [`ZERO_SHARE`] of each output universe's
/// width (0 for a map the rules lack: exact comparison).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tolerances {
    /// MAFM (kg).
    pub mafm: f64,
    /// DMRFM.
    pub dmrfm: f64,
    /// RQ-SFM (kg).
    pub rqsfm: f64,
}

impl Tolerances {
    /// From the output universes of the maps the rules' variants put in each slot (the first
    /// variant that fills it).
    pub fn of(program: &Program) -> Self {
        let width = |slot: fn(&faac_dsl::ir::Variant) -> Option<usize>| {
            program
                .variants
                .iter()
                .find_map(slot)
                .and_then(|m| program.maps.get(m))
                .map_or(0.0, |m| m.outputs.first().map_or(0.0, |v| ZERO_SHARE * (v.hi - v.lo)))
        };
        Tolerances { mafm: width(|v| v.mafm), dmrfm: width(|v| v.dmrfm), rqsfm: width(|v| v.rqsfm) }
    }
}

/// How often each mechanism acted in one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Activity {
    /// Samples of the run.
    pub samples: usize,
    /// Samples in contact (‖F'_ext,3‖ > F_contact).
    pub in_contact: usize,
    /// Samples in which the controller adapts: a force is commanded or recovery runs. The tank
    /// gates act in every one of them, in contact or not.
    pub adaptive: usize,
    /// Share of in-contact samples with MAFM's output non-zero (beyond [`Tolerances`]).
    pub mafm: f64,
    /// Share of in-contact samples with DMRFM's output non-zero.
    pub dmrfm: f64,
    /// Share of in-contact samples with RQ-SFM's output non-zero.
    pub rqsfm: f64,
    /// Share of in-contact samples with RQ-SFM's output above its tolerance (raising λ_s).
    pub rqsfm_up: f64,
    /// Share of adaptive samples with a tank gate closed (β'_r, β'_f or β_m below 1).
    pub gate_closed: f64,
    /// Share of adaptive samples with η_T < 1.
    pub eta_below_one: f64,
    /// Share of in-contact samples with recovery running.
    pub recovery_in_contact: f64,
    /// Share of all samples with recovery running.
    pub recovery: f64,
    /// Largest RQ-SFM output of the run (kg); 0 if it never ran.
    pub max_d_lambda_s: f64,
    /// Range of the applied λ_s over the run (kg).
    pub lambda_s: (f64, f64),
}

/// `count / of`, 0 when `of` is 0.
#[allow(clippy::cast_precision_loss, reason = "sample counts are far below 2^52")]
pub fn share_of(count: usize, of: usize) -> f64 {
    if of == 0 {
        0.0
    } else {
        count as f64 / of as f64
    }
}

/// The activity of a run, from its controller outputs and desired forces; a map output counts
/// as non-zero beyond `tol`.
pub fn activity(tr: &Trace, tol: &Tolerances) -> Activity {
    let out = &tr.out;
    let contact: Vec<&StepOutput> = out.iter().filter(|o| o.in_contact).collect();
    let adaptive: Vec<&StepOutput> =
        out.iter().zip(&tr.f_d).filter(|(o, &fd)| fd > 0.0 || o.recovering).map(|(o, _)| o).collect();
    let n = contact.len();
    let count = |f: &dyn Fn(&StepOutput) -> bool| contact.iter().filter(|o| f(o)).count();
    let in_adaptive =
        |f: &dyn Fn(&StepOutput) -> bool| share_of(adaptive.iter().filter(|o| f(o)).count(), adaptive.len());
    let gate = |o: &StepOutput| o.beta_r < 1.0 || o.beta_f < 1.0 || o.beta_m < 1.0;
    let (lo, hi) = out
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), o| (a.min(o.lambda_s), b.max(o.lambda_s)));
    Activity {
        samples: out.len(),
        in_contact: n,
        adaptive: adaptive.len(),
        mafm: share_of(count(&|o| o.d_lambda_m3.abs() > tol.mafm), n),
        dmrfm: share_of(count(&|o| o.d_r_md.abs() > tol.dmrfm), n),
        rqsfm: share_of(count(&|o| o.d_lambda_s.abs() > tol.rqsfm), n),
        rqsfm_up: share_of(count(&|o| o.d_lambda_s > tol.rqsfm), n),
        gate_closed: in_adaptive(&gate),
        eta_below_one: in_adaptive(&|o| o.eta_t < 1.0),
        recovery_in_contact: share_of(count(&|o| o.recovering), n),
        recovery: share_of(out.iter().filter(|o| o.recovering).count(), out.len()),
        max_d_lambda_s: out.iter().filter(|o| o.maps_ran).map(|o| o.d_lambda_s).fold(0.0, f64::max),
        lambda_s: (lo, hi),
    }
}

/// How one map input's samples fall on its universe `[lo, hi]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Coverage {
    /// Samples (steps in which the map ran).
    pub samples: usize,
    /// Share of samples below `lo` (clamped to it).
    pub below: f64,
    /// Share of samples above `hi` (clamped to it).
    pub above: f64,
    /// Smallest and largest raw value; NaN without samples.
    pub min: f64,
    /// See `min`.
    pub max: f64,
    /// Share of the universe's width covered by the observed range, clamped to the universe.
    pub range_share: f64,
    /// Counts over [`BINS`] equal bins of `[lo, hi]`, of the in-universe samples.
    pub hist: Vec<u64>,
}

/// The share of `[lo, hi]` that `[min, max]` covers (0 without samples).
pub fn range_share(n: usize, min: f64, max: f64, lo: f64, hi: f64) -> f64 {
    if n == 0 {
        0.0
    } else {
        ((max.min(hi) - min.max(lo)) / (hi - lo)).max(0.0)
    }
}

/// The coverage of `values` on `[lo, hi]` with `bins` bins (non-finite values are skipped).
pub fn coverage(values: impl Iterator<Item = f64>, lo: f64, hi: f64, bins: usize) -> Coverage {
    let bins = bins.max(1);
    let mut hist = vec![0u64; bins];
    let (mut n, mut below, mut above) = (0usize, 0usize, 0usize);
    let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        n += 1;
        min = min.min(v);
        max = max.max(v);
        if v < lo {
            below += 1;
        } else if v > hi {
            above += 1;
        } else {
            #[allow(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                clippy::cast_precision_loss,
                reason = "a bin index"
            )]
            let i = (((v - lo) / (hi - lo)) * bins as f64) as usize;
            hist[i.min(bins - 1)] += 1;
        }
    }
    let range_share = range_share(n, min, max, lo, hi);
    if n == 0 {
        (min, max) = (f64::NAN, f64::NAN);
    }
    Coverage { samples: n, below: share_of(below, n), above: share_of(above, n), min, max, range_share, hist }
}

/// A map input: the variable, its universe, the maps that read it, and the step field it is.
#[derive(Debug, Clone, Serialize)]
pub struct MapInput {
    /// Variable name in the rules.
    pub name: String,
    /// Maps reading it (upper case).
    pub maps: Vec<String>,
    /// Universe of discourse.
    pub lo: f64,
    /// See `lo`.
    pub hi: f64,
    /// Unit as written.
    pub unit: Option<String>,
    /// The map reads this input times the controller's κ_ε (`eps_scale`): ε.
    pub scaled: bool,
    #[serde(skip)]
    field: fn(&StepOutput) -> f64,
}

/// The step field carrying a FAAC map's input `index` (MAFM and DMRFM: f_e, Δf_e; RQ-SFM: ε,
/// STD(x_c − x)), as the controller hands them to the map (unclamped).
fn input_field(map: &str, index: usize) -> Option<fn(&StepOutput) -> f64> {
    match (map, index) {
        ("mafm" | "dmrfm", 0) => Some(|o| o.f_e),
        ("mafm" | "dmrfm", 1) => Some(|o| o.dfe),
        ("rqsfm", 0) => Some(|o| o.eps),
        ("rqsfm", 1) => Some(|o| o.std),
        _ => None,
    }
}

/// The inputs of the compiled maps, one entry per variable, with its universe from `program`.
pub fn map_inputs(program: &Program) -> Vec<MapInput> {
    let mut out: Vec<MapInput> = Vec::new();
    for m in &program.maps {
        for (i, input) in m.inputs.iter().enumerate() {
            let (Some(field), Some(v)) = (input_field(&m.name, i), program.variable_named(&input.name))
            else {
                continue;
            };
            if let Some(e) = out.iter_mut().find(|e| e.name == v.name) {
                e.maps.push(m.name.to_uppercase());
                continue;
            }
            out.push(MapInput {
                name: v.name.clone(),
                maps: vec![m.name.to_uppercase()],
                lo: v.lo,
                hi: v.hi,
                unit: v.unit.clone(),
                scaled: m.name == "rqsfm" && i == 0,
                field,
            });
        }
    }
    out
}

/// One run of the experiment.
#[derive(Debug, Clone, Serialize)]
pub struct ActivityRow {
    /// Scenario name.
    pub scenario: String,
    /// Variant.
    pub controller: String,
    /// Noise seed of the run.
    pub seed: u64,
    /// Mechanism activity.
    pub activity: Activity,
    /// Force metrics over the scenario's window.
    pub m: SegmentMetrics,
}

/// Coverage of one map input in one scenario, for `faac`, pooled over the seeds.
#[derive(Debug, Clone, Serialize)]
pub struct CoverageRow {
    /// Scenario name.
    pub scenario: String,
    /// Input variable.
    pub input: String,
    /// Universe.
    pub lo: f64,
    /// See `lo`.
    pub hi: f64,
    /// The coverage.
    pub c: Coverage,
}

/// Everything the experiment ran: its values, its scenarios, and one row per run.
#[derive(Debug, Clone)]
pub struct MechRuns {
    /// The values.
    pub setup: MechSetup,
    /// Scenario names and descriptions, in order.
    pub scenarios: Vec<(String, String)>,
    /// The map inputs and their universes.
    pub inputs: Vec<MapInput>,
    /// The noise seeds every scenario repeats on, in order (paired over the variants).
    pub seeds: Vec<u64>,
    /// One row per scenario, variant and seed (seeds innermost).
    pub activity: Vec<ActivityRow>,
    /// One row per scenario and map input, for `faac`, pooled over the seeds.
    pub coverage: Vec<CoverageRow>,
    /// The non-zero thresholds of the map outputs.
    pub tolerances: Tolerances,
    /// The values of the regime scenarios (UR-like plant).
    pub regime: RegimeSetup,
}

/// Runs the experiment: every scenario × every variant of the rules in use (each at its own
/// sample time) × every seed of the study (`Setup::seeds`), in parallel; per run its activity
/// and force metrics, and for `faac` the coverage of each map input, pooled over the seeds; with
/// a progress bar when `progress`.
pub fn mechanisms(bench: &Bench, quick: bool, progress: bool) -> MechRuns {
    let ms = MechSetup::new(quick);
    let rs = RegimeSetup::new();
    let tol = Tolerances::of(&bench.program);
    let seeds = bench.setup.seeds();
    let variants: Vec<&str> = bench.variants().iter().map(String::as_str).collect();
    let per_variant: Vec<Vec<MechScenario>> =
        variants.iter().map(|v| all_scenarios(&ms, &rs, &bench.setup, bench.ts(v))).collect();
    let scs = &per_variant[0];
    let inputs = map_inputs(&bench.program);
    let mut jobs: Vec<(usize, usize, u64)> = Vec::new();
    for i in 0..scs.len() {
        for j in 0..variants.len() {
            jobs.extend(seeds.iter().map(|&s| (i, j, s)));
        }
    }
    let bar = Progress::new("mechanisms", jobs.len() as u64, progress);
    let runs: Vec<(ActivityRow, Vec<CoverageRow>)> = jobs
        .par_iter()
        .map(|&(i, j, seed)| {
            let (s, v) = (&per_variant[j][i], variants[j]);
            let tr = simulate(bench.config(v), &reseeded(&s.scenario, seed));
            let row = ActivityRow {
                scenario: s.name.clone(),
                controller: v.to_string(),
                seed,
                activity: activity(&tr, &tol),
                m: window_metrics(bench, v, &ms, &tr, s.window.clone()),
            };
            let kappa = bench.config(v).params.eps_scale;
            let cov = if v == "faac" { coverage_rows(&s.name, &inputs, &tr, kappa) } else { Vec::new() };
            bar.inc();
            (row, cov)
        })
        .collect();
    bar.finish();
    let (activity, coverage): (Vec<ActivityRow>, Vec<Vec<CoverageRow>>) = runs.into_iter().unzip();
    let coverage = pool_seeds(scs, &inputs, &coverage.concat());
    let scenarios = scs.iter().map(|s| (s.name.clone(), s.description.clone())).collect();
    MechRuns { setup: ms, scenarios, inputs, seeds, activity, coverage, tolerances: tol, regime: rs }
}

/// `sc` with its noise seed replaced by `seed` (the sensor's noise is the only random draw).
pub fn reseeded(sc: &Scenario, seed: u64) -> Scenario {
    Scenario { seed, ..sc.clone() }
}

/// One coverage row per scenario and input: the seeds' rows of it pooled ([`pooled`]).
fn pool_seeds(scs: &[MechScenario], inputs: &[MapInput], rows: &[CoverageRow]) -> Vec<CoverageRow> {
    let mut out = Vec::new();
    for s in scs {
        for inp in inputs {
            let mine: Vec<&Coverage> =
                rows.iter().filter(|r| r.scenario == s.name && r.input == inp.name).map(|r| &r.c).collect();
            if mine.is_empty() {
                continue;
            }
            out.push(CoverageRow {
                scenario: s.name.clone(),
                input: inp.name.clone(),
                lo: inp.lo,
                hi: inp.hi,
                c: pooled(&mine, inp.lo, inp.hi),
            });
        }
    }
    out
}

/// Coverages of one input on `[lo, hi]` pooled: counts summed, shares weighted by samples,
/// the observed range the union of the parts'.
pub fn pooled(parts: &[&Coverage], lo: f64, hi: f64) -> Coverage {
    let n: usize = parts.iter().map(|c| c.samples).sum();
    #[allow(clippy::cast_precision_loss, reason = "sample counts")]
    let weighted = |f: fn(&Coverage) -> f64| {
        if n == 0 {
            0.0
        } else {
            parts.iter().map(|c| f(c) * c.samples as f64).sum::<f64>() / n as f64
        }
    };
    let min = parts.iter().map(|c| c.min).filter(|v| v.is_finite()).fold(f64::INFINITY, f64::min);
    let max = parts.iter().map(|c| c.max).filter(|v| v.is_finite()).fold(f64::NEG_INFINITY, f64::max);
    let bins = parts.first().map_or(BINS, |c| c.hist.len());
    let hist = (0..bins).map(|b| parts.iter().map(|c| c.hist.get(b).copied().unwrap_or(0)).sum()).collect();
    let range_share = range_share(n, min, max, lo, hi);
    let (min, max) = if n == 0 { (f64::NAN, f64::NAN) } else { (min, max) };
    Coverage {
        samples: n,
        below: weighted(|c| c.below),
        above: weighted(|c| c.above),
        min,
        max,
        range_share,
        hist,
    }
}

/// The force metrics of a run over the scenario's window.
pub fn window_metrics(
    bench: &Bench,
    variant: &str,
    ms: &MechSetup,
    tr: &Trace,
    w: Range<usize>,
) -> SegmentMetrics {
    segment(&tr.f_true[w.clone()], bench.ts(variant), &spec(&bench.setup, ms.force, bench.f_contact(variant)))
        .with_state(tr.finite_over(w))
}

/// The coverage of each map input, as the map reads it (ε times `kappa`, κ_ε), over the steps in
/// which the maps ran.
fn coverage_rows(scenario: &str, inputs: &[MapInput], tr: &Trace, kappa: f64) -> Vec<CoverageRow> {
    inputs
        .iter()
        .map(|inp| {
            let k = if inp.scaled { kappa } else { 1.0 };
            let values = tr.out.iter().filter(|o| o.maps_ran).map(|o| k * (inp.field)(o));
            CoverageRow {
                scenario: scenario.to_string(),
                input: inp.name.clone(),
                lo: inp.lo,
                hi: inp.hi,
                c: coverage(values, inp.lo, inp.hi, BINS),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use faac_control::plant::SensingCase;

    /// A map output counts as non-zero only beyond 10⁻¹² of its universe's width, and a closed
    /// gate counts in every adaptive sample (force command or recovery), in contact or not.
    #[test]
    fn activity_counts_beyond_the_tolerance_and_gates_in_every_adaptive_sample() {
        let cfg = faac_control::variants::config("faac").expect("faac");
        let sc = Scenario::flat(10, 1e4, 1e-3, vec![(0.0, 20.0), (0.012, 0.0)], SensingCase::Ideal, 0);
        let mut tr = simulate(&cfg, &sc);
        let tol = Tolerances::of(&crate::reference::shipped());
        for (got, want) in [(tol.mafm, 1e-12), (tol.dmrfm, 5e-12), (tol.rqsfm, 1e-13)] {
            assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
        }
        for (k, o) in tr.out.iter_mut().enumerate() {
            o.in_contact = k >= 4;
            o.recovering = false;
            o.d_lambda_s = if k % 2 == 0 { 3.5e-18 } else { 2e-13 };
            o.d_lambda_m3 = -0.2;
            o.d_r_md = 4e-12;
            (o.beta_r, o.beta_f, o.beta_m) = (1.0, if k < 2 { 0.5 } else { 1.0 }, 1.0);
        }
        // F_d = 20 N for 6 samples, then 0 with no recovery: 6 adaptive samples, 2 gates closed
        // (both before contact), 6 in-contact samples.
        let a = activity(&tr, &tol);
        assert_eq!((a.samples, a.in_contact, a.adaptive), (10, 6, 6));
        assert!((a.gate_closed - 2.0 / 6.0).abs() < 1e-12, "{}", a.gate_closed);
        assert!((a.rqsfm - 0.5).abs() < 1e-12 && (a.rqsfm_up - 0.5).abs() < 1e-12, "{a:?}");
        assert_eq!((a.mafm, a.dmrfm), (1.0, 0.0));
    }

    #[test]
    fn coverage_counts_edges_range_and_bins() {
        // Ten samples on [0, 10]: two below, one above, seven inside.
        let v = [-3.0, -0.5, 0.0, 1.0, 2.5, 5.0, 9.99, 10.0, 4.0, 12.0, f64::NAN];
        let c = coverage(v.iter().copied(), 0.0, 10.0, 5);
        assert_eq!(c.samples, 10, "NaN skipped");
        assert_eq!((c.below, c.above), (0.2, 0.1));
        assert_eq!((c.min, c.max), (-3.0, 12.0));
        assert_eq!(c.range_share, 1.0, "the observed range covers the universe");
        // Bins of width 2: [0,2): 0, 1; [2,4): 2.5; [4,6): 5, 4; [8,10]: 9.99, 10.
        assert_eq!(c.hist, vec![2, 1, 2, 0, 2]);
        let narrow = coverage([4.0, 4.05].into_iter(), 0.0, 10.0, 5);
        assert!((narrow.range_share - 0.005).abs() < 1e-12);
        let none = coverage(std::iter::empty(), 0.0, 1.0, 3);
        assert_eq!((none.samples, none.below, none.range_share), (0, 0.0, 0.0));
    }
}
