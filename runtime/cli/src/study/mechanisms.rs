//! The mechanisms experiment (issue #11, items 4 and 5): scenarios that exercise each of FAAC's
//! mechanisms (release and re-application of F_d, a contact loss, command latency, sensor
//! models, pad/panel stiffness and feed speed, values in [`MechSetup`] and docs/study.md), run
//! for `faac` and its ablations; per run the mechanism activity (how often each map's output
//! is non-zero, a tank gate closed, η_T < 1, recovery running), whether each ablation's metrics
//! differ from `faac`'s, and, for `faac`, how the map inputs cover their universes.

use std::ops::Range;

use nalgebra::Vector3;
use rayon::prelude::*;
use serde::Serialize;

use crate::study::experiments::Bench;
use crate::study::metrics::{segment, SegmentMetrics};
use crate::study::setup::{spec, steps, teach, TEACH_RATIO};
use faac_control::controller::StepOutput;
use faac_control::plant::{SensingCase, SensorParams, SurfaceProfile};
use faac_control::sim::{simulate, Scenario, Trace};
use faac_dsl::ir::Program;

/// Share of a universe's samples at one edge above which the report warns.
pub const EDGE_WARN: f64 = 0.05;
/// Share of a universe the observed range must cover, below which the report warns.
pub const RANGE_WARN: f64 = 0.01;
/// Bins of each coverage histogram over the universe.
pub const BINS: usize = 40;

/// The values of the mechanisms experiment; each one's source is in docs/study.md.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MechSetup {
    /// Desired force (N): 20 N, the most uniform removal on a UR (hardware.md §3 [P2]).
    pub force: f64,
    /// Initial gap above the surface (m), as in the rest of the study.
    pub gap: f64,
    /// Nominal contact stiffness (N/m): a 15 N/mm pad in series with a 30 N/mm mid-panel.
    pub k_nominal: f64,
    /// Compliant contact (N/m): a flat mid-panel, lower end of the series range (≈3 N/mm).
    pub k_soft: f64,
    /// Stiff contact (N/m): near an edge the panel is rigid and k_eff ≈ k_pad, upper end 50 N/mm.
    pub k_edge: f64,
    /// Duration of the constant-force scenarios (s).
    pub duration: f64,
    /// Release scenario: F_d is set to 0 at the first time and re-applied at the second (s);
    /// it ends at the third.
    pub release: (f64, f64, f64),
    /// Step scenario: dwell (s), feed speed (m/s), depth of the step down (m), start of the
    /// lower level and its length along the path (m), chamfer length of each edge (m).
    pub step: (f64, f64, f64, f64, f64, f64),
    /// Command delays (samples): none, a middle value, and the UR10e's servoj lag.
    pub delays: Vec<usize>,
    /// Measured sensor nominal σ (N) and the sweep's ends.
    pub sigma: (f64, f64, f64),
    /// Band-limited noise: σ (N) and corner (Hz).
    pub band: (f64, f64),
    /// Software low-pass cut-off of the measured sensor (Hz).
    pub lowpass_hz: f64,
    /// Feed speeds over the crowned pass (m/s).
    pub feeds: Vec<f64>,
    /// Crowned pass: length (m), sagitta (m), dwell before moving (s).
    pub crown: (f64, f64, f64),
    /// Noise seed.
    pub seed: u64,
    /// Depth of the taught path as a multiple of each scenario's deepest contact (setup::teach).
    pub teach_ratio: Option<f64>,
}

impl MechSetup {
    /// The defaults; `quick` shortens the runs (tests).
    pub fn new(quick: bool) -> Self {
        MechSetup {
            force: 20.0,
            gap: 2e-3,
            k_nominal: 1e4,
            k_soft: 3e3,
            k_edge: 5e4,
            duration: if quick { 2.0 } else { 5.0 },
            release: if quick { (1.5, 2.5, 4.0) } else { (3.0, 5.0, 8.0) },
            step: if quick {
                (1.5, 0.02, 3e-3, 0.01, 0.02, 5e-3)
            } else {
                (2.0, 0.02, 3e-3, 0.02, 0.06, 5e-3)
            },
            delays: vec![0, 8, 17],
            sigma: (0.2, 0.1, 0.4),
            band: (0.3, 10.0),
            lowpass_hz: 20.0,
            feeds: vec![0.005, 0.02, 0.05],
            crown: if quick { (0.06, 3e-3, 1.5) } else { (0.4, 0.02, 2.0) },
            seed: 1,
            teach_ratio: Some(TEACH_RATIO),
        }
    }

    /// The nominal measured sensor: σ, no band-limited noise, the software low-pass.
    fn nominal_sensor(&self) -> SensorParams {
        SensorParams::measured(self.sigma.0, None, Some(self.lowpass_hz))
    }
}

/// One scenario of the experiment.
#[derive(Debug, Clone)]
pub struct MechScenario {
    /// Short name.
    pub name: String,
    /// What it exercises.
    pub description: String,
    /// The scenario.
    pub scenario: Scenario,
    /// Sample range over which the force metrics are taken (F_d constant over it).
    pub window: Range<usize>,
}

/// A flat scenario on stiffness `k_e` at constant F_d with the nominal measured sensor.
fn flat(ms: &MechSetup, ts: f64, duration: f64, k_e: f64) -> Scenario {
    let mut sc = Scenario::flat(
        steps(duration, ts),
        k_e,
        ms.gap,
        vec![(0.0, ms.force)],
        SensingCase::Measured,
        ms.seed,
    );
    sc.sensor = ms.nominal_sensor();
    sc
}

fn scenario(
    name: impl Into<String>,
    description: impl Into<String>,
    sc: Scenario,
    from: usize,
) -> MechScenario {
    let window = from.min(sc.steps)..sc.steps;
    MechScenario { name: name.into(), description: description.into(), scenario: sc, window }
}

/// Every scenario of the experiment, in report order.
pub fn mech_scenarios(ms: &MechSetup, ts: f64) -> Vec<MechScenario> {
    let mut out = vec![release_scenario(ms, ts), step_scenario(ms, ts)];
    for &d in &ms.delays {
        let mut sc = flat(ms, ts, ms.duration, ms.k_nominal);
        sc.delay = d;
        out.push(scenario(
            format!("delay_{d}"),
            format!("command delay {d} samples, nominal contact and sensor"),
            sc,
            0,
        ));
    }
    out.extend(sensor_scenarios(ms, ts));
    for (name, k, what) in
        [("k_soft", ms.k_soft, "compliant mid-panel"), ("k_edge", ms.k_edge, "stiff, near an edge")]
    {
        out.push(scenario(name, format!("k_e = {k:.0e} N/m ({what})"), flat(ms, ts, ms.duration, k), 0));
    }
    for &v in &ms.feeds {
        out.push(crown_scenario(ms, ts, v));
    }
    for m in &mut out {
        let deepest = m.scenario.deepest_contact();
        teach(&mut m.scenario, ms.teach_ratio, deepest, ts);
    }
    out
}

/// F_d released to 0 (recovery runs, the tool lifts off) and re-applied (a new contact);
/// metrics over the second contact.
fn release_scenario(ms: &MechSetup, ts: f64) -> MechScenario {
    let (off, on, end) = ms.release;
    let mut sc = flat(ms, ts, end, ms.k_nominal);
    sc.f_d_schedule = vec![(0.0, ms.force), (off, 0.0), (on, ms.force)];
    let d = format!("F_d = {} N, 0 from {off} s, {} N again from {on} s", ms.force, ms.force);
    scenario("release", d, sc, steps(on, ts))
}

/// The tool moves at the feed speed onto a level `depth` lower and back up: contact is lost at
/// the step down and regained on the lower level, then the step up pushes into the tool.
fn step_scenario(ms: &MechSetup, ts: f64) -> MechScenario {
    let (dwell, speed, depth, start, length, chamfer) = ms.step;
    let travel = start + length + 2.0 * chamfer + 0.02;
    let mut sc = flat(ms, ts, dwell + travel / speed, ms.k_nominal);
    let knots = vec![
        (start, 0.0, 1.0),
        (start + chamfer, -depth, 1.0),
        (start + chamfer + length, -depth, 1.0),
        (start + 2.0 * chamfer + length, 0.0, 1.0),
    ];
    sc.surface.profile = Some(SurfaceProfile { tangent: Vector3::x(), knots });
    let z = sc.start.z;
    sc.path =
        vec![(0.0, sc.start), (dwell, sc.start), (dwell + travel / speed, Vector3::new(travel, 0.0, z))];
    let d = format!(
        "{} mm step down over {} mm, {} mm lower level, back up; feed {} mm/s",
        depth * 1e3,
        chamfer * 1e3,
        length * 1e3,
        speed * 1e3
    );
    scenario("step", d, sc, 0)
}

/// The sensing scenarios: the paper's ±2 N uniform case, and the measured sensor at both ends of
/// its σ range, unfiltered, and with band-limited noise.
fn sensor_scenarios(ms: &MechSetup, ts: f64) -> Vec<MechScenario> {
    let (nominal, lo, hi) = ms.sigma;
    let (band_sigma, band_hz) = ms.band;
    let lp = Some(ms.lowpass_hz);
    let cases: [(&str, String, SensingCase, SensorParams); 5] = [
        ("sense_B", "paper Case B: uniform ±2 N per axis".into(), SensingCase::Noisy, SensorParams::paper()),
        (
            "sense_lo",
            format!("Gaussian σ {lo} N, {} Hz low-pass", ms.lowpass_hz),
            SensingCase::Measured,
            SensorParams::measured(lo, None, lp),
        ),
        (
            "sense_hi",
            format!("Gaussian σ {hi} N, {} Hz low-pass", ms.lowpass_hz),
            SensingCase::Measured,
            SensorParams::measured(hi, None, lp),
        ),
        (
            "sense_raw",
            format!("Gaussian σ {nominal} N, unfiltered"),
            SensingCase::Measured,
            SensorParams::measured(nominal, None, None),
        ),
        (
            "sense_band",
            format!(
                "Gaussian σ {nominal} N + band-limited σ {band_sigma} N at {band_hz} Hz, {} Hz low-pass",
                ms.lowpass_hz
            ),
            SensingCase::Measured,
            SensorParams::measured(nominal, Some((band_sigma, band_hz)), lp),
        ),
    ];
    cases
        .into_iter()
        .map(|(name, d, case, p)| {
            let mut sc = flat(ms, ts, ms.duration, ms.k_nominal);
            sc.sensing = case;
            sc.sensor = p;
            scenario(name, d, sc, 0)
        })
        .collect()
}

/// A crowned pass (parabola of the given sagitta over its length) followed at `speed` along
/// teaching points every 0.1 m on the surface, after a dwell.
fn crown_scenario(ms: &MechSetup, ts: f64, speed: f64) -> MechScenario {
    let (length, sag, dwell) = ms.crown;
    let mut sc = flat(ms, ts, dwell + length / speed, ms.k_nominal);
    let h = |s: f64| 4.0 * sag * s * (length - s) / (length * length);
    let knots = (0..=200).map(|i| f64::from(i) * length / 200.0).map(|s| (s, h(s), 1.0)).collect();
    sc.surface.profile = Some(SurfaceProfile { tangent: Vector3::x(), knots });
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, reason = "a handful of points")]
    let n = (length / 0.1).round().max(1.0) as u32;
    let mut path = vec![(0.0, sc.start)];
    for i in 0..=n {
        let s = length * f64::from(i) / f64::from(n);
        path.push((dwell + s / speed, Vector3::new(s, 0.0, h(s))));
    }
    sc.path = path;
    let d = format!("crowned pass, {} mm sagitta over {} m, feed {} mm/s", sag * 1e3, length, speed * 1e3);
    scenario(format!("feed_{:.0}", speed * 1e3), d, sc, 0)
}

/// How often each mechanism acted in one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Activity {
    /// Samples of the run.
    pub samples: usize,
    /// Samples in contact (‖F'_ext,3‖ > F_contact).
    pub in_contact: usize,
    /// Share of in-contact samples with MAFM's output non-zero.
    pub mafm: f64,
    /// Share of in-contact samples with DMRFM's output non-zero.
    pub dmrfm: f64,
    /// Share of in-contact samples with RQ-SFM's output non-zero.
    pub rqsfm: f64,
    /// Share of in-contact samples with a tank gate closed (β'_r, β'_f or β_m below 1).
    pub gate_closed: f64,
    /// Share of in-contact samples with η_T < 1.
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

/// The activity of a run, from its controller outputs.
pub fn activity(out: &[StepOutput]) -> Activity {
    let contact: Vec<&StepOutput> = out.iter().filter(|o| o.in_contact).collect();
    let n = contact.len();
    let count = |f: &dyn Fn(&StepOutput) -> bool| contact.iter().filter(|o| f(o)).count();
    let gate = |o: &StepOutput| o.beta_r < 1.0 || o.beta_f < 1.0 || o.beta_m < 1.0;
    let (lo, hi) = out
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), o| (a.min(o.lambda_s), b.max(o.lambda_s)));
    Activity {
        samples: out.len(),
        in_contact: n,
        mafm: share_of(count(&|o| o.d_lambda_m3 != 0.0), n),
        dmrfm: share_of(count(&|o| o.d_r_md != 0.0), n),
        rqsfm: share_of(count(&|o| o.d_lambda_s != 0.0), n),
        gate_closed: share_of(count(&gate), n),
        eta_below_one: share_of(count(&|o| o.eta_t < 1.0), n),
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
fn range_share(n: usize, min: f64, max: f64, lo: f64, hi: f64) -> f64 {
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
    /// Mechanism activity.
    pub activity: Activity,
    /// Force metrics over the scenario's window.
    pub m: SegmentMetrics,
}

/// Coverage of one map input in one scenario, for `faac`.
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

/// How an ablation's metrics differ from `faac`'s.
#[derive(Debug, Clone, Serialize)]
pub struct AblationDiff {
    /// The ablation.
    pub controller: String,
    /// The scenario with the largest difference, its metric, faac's and the ablation's values;
    /// `None` when every metric of every scenario is equal (up to [`SAME`]).
    pub largest: Option<(String, String, f64, f64)>,
    /// Scenarios in which at least one metric differs.
    pub scenarios_differing: usize,
    /// Why the metrics cannot differ, computed from `faac`'s runs, when none differs.
    pub why_not: Option<String>,
}

/// Two metric values count as the same when they differ by at most this, relative to the larger
/// magnitude (and at least 1): rounding, not behaviour.
pub const SAME: f64 = 1e-9;

/// Everything the experiment produced.
#[derive(Debug, Clone, Serialize)]
pub struct Mechanisms {
    /// The values.
    pub setup: MechSetup,
    /// Scenario names and descriptions, in order.
    pub scenarios: Vec<(String, String)>,
    /// The map inputs and their universes.
    pub inputs: Vec<MapInput>,
    /// One row per scenario and variant.
    pub activity: Vec<ActivityRow>,
    /// One row per scenario and map input, for `faac`.
    pub coverage: Vec<CoverageRow>,
    /// Per map input, the coverage pooled over every scenario (for the histograms).
    pub pooled: Vec<Coverage>,
    /// One entry per ablation.
    pub diffs: Vec<AblationDiff>,
    /// Coverage warnings.
    pub warnings: Vec<String>,
}

/// Runs the experiment: every scenario × every variant of the rules in use (each at its own
/// sample time), in parallel.
pub(super) fn mechanisms(bench: &Bench, quick: bool) -> Mechanisms {
    let ms = MechSetup::new(quick);
    let variants: Vec<&str> = bench.variants().iter().map(String::as_str).collect();
    let per_variant: Vec<Vec<MechScenario>> =
        variants.iter().map(|v| mech_scenarios(&ms, bench.ts(v))).collect();
    let scs = &per_variant[0];
    let inputs = map_inputs(&bench.program);
    let jobs: Vec<(usize, usize)> =
        (0..scs.len()).flat_map(|i| (0..variants.len()).map(move |j| (i, j))).collect();
    let runs: Vec<(ActivityRow, Vec<CoverageRow>)> = jobs
        .par_iter()
        .map(|&(i, j)| {
            let (s, v) = (&per_variant[j][i], variants[j]);
            let tr = simulate(bench.config(v), &s.scenario);
            let row = ActivityRow {
                scenario: s.name.clone(),
                controller: v.to_string(),
                activity: activity(&tr.out),
                m: window_metrics(bench, v, &ms, &tr, s.window.clone()),
            };
            let cov = if v == "faac" { coverage_rows(&s.name, &inputs, &tr) } else { Vec::new() };
            (row, cov)
        })
        .collect();
    let (activity, coverage): (Vec<ActivityRow>, Vec<Vec<CoverageRow>>) = runs.into_iter().unzip();
    let coverage: Vec<CoverageRow> = coverage.into_iter().flatten().collect();
    let pooled = pool(&inputs, &coverage);
    let diffs = if variants.contains(&"faac") {
        variants.iter().filter(|v| **v != "faac").map(|v| ablation_diff(v, &activity, &coverage)).collect()
    } else {
        Vec::new()
    };
    let warnings = coverage_warnings(&coverage);
    let scenarios = scs.iter().map(|s| (s.name.clone(), s.description.clone())).collect();
    Mechanisms { setup: ms, scenarios, inputs, activity, coverage, pooled, diffs, warnings }
}

fn window_metrics(
    bench: &Bench,
    variant: &str,
    ms: &MechSetup,
    tr: &Trace,
    w: Range<usize>,
) -> SegmentMetrics {
    segment(&tr.f_true[w.clone()], bench.ts(variant), &spec(&bench.setup, ms.force, bench.f_contact(variant)))
        .with_state(tr.finite_over(w))
}

/// The coverage of each map input over the steps in which the maps ran.
fn coverage_rows(scenario: &str, inputs: &[MapInput], tr: &Trace) -> Vec<CoverageRow> {
    inputs
        .iter()
        .map(|inp| CoverageRow {
            scenario: scenario.to_string(),
            input: inp.name.clone(),
            lo: inp.lo,
            hi: inp.hi,
            c: coverage(tr.out.iter().filter(|o| o.maps_ran).map(inp.field), inp.lo, inp.hi, BINS),
        })
        .collect()
}

/// Per input, the scenarios' coverages summed (counts, shares weighted by samples).
fn pool(inputs: &[MapInput], rows: &[CoverageRow]) -> Vec<Coverage> {
    inputs
        .iter()
        .map(|inp| {
            let mine: Vec<&Coverage> = rows.iter().filter(|r| r.input == inp.name).map(|r| &r.c).collect();
            let n: usize = mine.iter().map(|c| c.samples).sum();
            #[allow(clippy::cast_precision_loss, reason = "sample counts")]
            let weighted = |f: fn(&Coverage) -> f64| {
                if n == 0 {
                    0.0
                } else {
                    mine.iter().map(|c| f(c) * c.samples as f64).sum::<f64>() / n as f64
                }
            };
            let min = mine.iter().map(|c| c.min).filter(|v| v.is_finite()).fold(f64::INFINITY, f64::min);
            let max = mine.iter().map(|c| c.max).filter(|v| v.is_finite()).fold(f64::NEG_INFINITY, f64::max);
            let hist = (0..BINS).map(|b| mine.iter().map(|c| c.hist[b]).sum()).collect();
            let range_share = range_share(n, min, max, inp.lo, inp.hi);
            Coverage {
                samples: n,
                below: weighted(|c| c.below),
                above: weighted(|c| c.above),
                min,
                max,
                range_share,
                hist,
            }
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
fn largest_difference(a: &SegmentMetrics, b: &SegmentMetrics) -> Option<(&'static str, f64, f64, f64)> {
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

/// Compares an ablation's metrics with `faac`'s in every scenario.
fn ablation_diff(variant: &str, rows: &[ActivityRow], coverage: &[CoverageRow]) -> AblationDiff {
    let mut largest: Option<(String, String, f64, f64, f64)> = None;
    let mut differing = 0;
    for r in rows.iter().filter(|r| r.controller == variant) {
        let Some(f) = rows.iter().find(|f| f.controller == "faac" && f.scenario == r.scenario) else {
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
            differing += 1;
            if largest.as_ref().is_none_or(|l| rel > l.4) {
                largest = Some((r.scenario.clone(), name.to_string(), x, y, rel));
            }
        }
    }
    let why_not = largest.is_none().then(|| why_identical(variant, rows, coverage));
    AblationDiff {
        controller: variant.to_string(),
        largest: largest.map(|(s, n, x, y, _)| (s, n, x, y)),
        scenarios_differing: differing,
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
    use crate::study::engine::Engine;
    use crate::study::run::{Options, FIG_CONTROLLERS};

    /// The `--quick` experiment on the compiled maps.
    fn quick() -> Mechanisms {
        let opts = Options {
            out: std::env::temp_dir(),
            cases: vec![SensingCase::Ideal],
            controllers: FIG_CONTROLLERS.iter().map(|s| (*s).to_string()).collect(),
            quick: true,
            engine: Engine::Compiled,
            progress: false,
            sensitivity: crate::study::run::SensitivityRun::Off,
        };
        mechanisms(&Bench::new(&opts).expect("the bench builds"), true)
    }

    fn row<'a>(m: &'a Mechanisms, scenario: &str, variant: &str) -> &'a ActivityRow {
        m.activity.iter().find(|r| r.scenario == scenario && r.controller == variant).expect("row")
    }

    /// The scenarios exercise the mechanisms, and every ablation but one that cannot (with its
    /// computed reason) changes some scenario's metrics.
    #[test]
    fn the_scenarios_exercise_every_mechanism() {
        let m = quick();
        assert_eq!(m.activity.len(), m.scenarios.len() * faac_control::variants::names().len());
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
        for diff in &m.diffs {
            if diff.controller == "faac_no_rqsfm" {
                continue;
            }
            assert!(diff.largest.is_some() && diff.why_not.is_none(), "{diff:?}");
        }
        // RQ-SFM: its ablation differs exactly when λ_s moved in some faac run.
        let moved = m
            .activity
            .iter()
            .filter(|r| r.controller == "faac")
            .any(|r| r.activity.lambda_s.1 > r.activity.lambda_s.0);
        let rq = m.diffs.iter().find(|d| d.controller == "faac_no_rqsfm").expect("compared");
        assert_eq!(rq.largest.is_some(), moved, "{rq:?}");
        assert_eq!(rq.why_not.is_some(), !moved);
    }

    /// Coverage rows exist for each input of each scenario and agree with the pooled histogram.
    #[test]
    fn coverage_rows_pool_into_the_histograms() {
        let m = quick();
        let names: Vec<&str> = m.inputs.iter().map(|i| i.name.as_str()).collect();
        assert_eq!(names, ["fe", "dfe", "eps", "std_pos_err"]);
        assert_eq!(m.inputs[0].maps, ["MAFM", "DMRFM"]);
        assert_eq!(m.coverage.len(), m.scenarios.len() * m.inputs.len());
        for (inp, pooled) in m.inputs.iter().zip(&m.pooled) {
            let rows: Vec<&CoverageRow> = m.coverage.iter().filter(|r| r.input == inp.name).collect();
            let n: usize = rows.iter().map(|r| r.c.samples).sum();
            assert_eq!(pooled.samples, n);
            let inside: u64 = pooled.hist.iter().sum();
            #[allow(clippy::cast_precision_loss)]
            let clamped = (pooled.below + pooled.above) * n as f64;
            assert!((inside as f64 + clamped - n as f64).abs() < 1e-6, "{}", inp.name);
        }
        // ε covers almost none of Table 1's ±5·10⁶: the report warns about it in every scenario.
        let eps_warnings = m.warnings.iter().filter(|w| w.contains(": eps spans")).count();
        assert_eq!(eps_warnings, m.scenarios.len(), "{:?}", m.warnings);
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
