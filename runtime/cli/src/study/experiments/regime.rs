//! The regime each mechanism exists for (issue #19, item 3), the runs of it: `faac` in every
//! scenario of the mechanisms experiment (its own and the regime ones of `setup::regime`)
//! under each combination of ε universe (Table 1's literal ±5·10⁶ N, and physical scales, read
//! through κ_ε = `eps_scale`) and ε source (commanded motion, Eq. 16 as written, or the
//! measured position, `eps_measured`), and once with the tank at T_min at the start, each on
//! the mechanisms experiment's paired seeds (`MechRuns::seeds`). What these
//! runs say (against `faac_no_rqsfm`, and Table 6's evidence) is `analysis::regime`.

use rayon::prelude::*;
use serde::Serialize;

use crate::metrics::SegmentMetrics;
use crate::study::experiments::mechanisms::{activity, reseeded, window_metrics, Activity, MechRuns};
use crate::study::setup::bench::Bench;
use crate::study::setup::progress::Progress;
use crate::study::setup::regime::{all_scenarios, RegimeSetup};
use faac_control::sim::simulate;
use faac_dsl::ir::Program;

/// One run of `faac` under one combination.
#[derive(Debug, Clone, Serialize)]
pub struct ComboRun {
    /// Scenario name.
    pub scenario: String,
    /// Noise seed of the run (the same noise as every variant's run at this seed).
    pub seed: u64,
    /// The |ε| (N) mapped onto the edge of Table 1's ε universe: Table 1's own half-width for
    /// the literal universe, a physical scale otherwise (κ_ε = Table 1's half-width / this).
    pub universe: f64,
    /// ε from the measured position (`eps_measured`) rather than the commanded motion.
    pub measured: bool,
    /// The tank starts at T_min (`tank_init` at the lower end of its choice) instead of the
    /// rules' T(0).
    pub tank_empty: bool,
    /// Mechanism activity.
    pub activity: Activity,
    /// Largest |κ_ε·ε| RQ-SFM read, as a share of its universe's half-width, over the samples
    /// in which the maps ran (0 if none).
    pub eps_reach: f64,
    /// Largest STD(x_c − x) RQ-SFM read (m), over the same samples.
    pub max_std: f64,
    /// Force metrics over the scenario's window.
    pub m: SegmentMetrics,
}

/// The regime runs.
#[derive(Debug, Clone, Serialize)]
pub struct RegimeRuns {
    /// Half-width of the rules' ε universe (N); NaN when the rules have no `rqsfm` map.
    pub eps_half_width: f64,
    /// `faac` under every combination of [`combo_list`] in every scenario (empty when the rules
    /// declare no `faac` or no `rqsfm` map).
    pub combos: Vec<ComboRun>,
}

/// The half-width of the ε universe of the rules' map called `rqsfm`.
pub fn eps_half_width(program: &Program) -> Option<f64> {
    let m = program.maps.iter().find(|m| m.name == "rqsfm")?;
    let v = m.inputs.first()?;
    Some(v.lo.abs().max(v.hi.abs()))
}

/// The combinations run: (ε universe, ε measured, tank empty at the start). Every ε universe ×
/// source with the rules' T(0), and the tank at T_min with Eq. (16) and Table 1 as written.
pub fn combo_list(half_width: f64, physical: &[f64]) -> Vec<(f64, bool, bool)> {
    let universes = std::iter::once(half_width).chain(physical.iter().copied());
    let mut out: Vec<(f64, bool, bool)> =
        universes.flat_map(|u| [(u, false, false), (u, true, false)]).collect();
    out.push((half_width, false, true));
    out
}

/// Runs `faac` under every combination of [`combo_list`] in every scenario of the mechanisms
/// experiment `runs` (rebuilt at `faac`'s sample time) on each of its seeds, in parallel; the
/// runs ordered by scenario, combination, then seed; with a progress bar when `progress`.
pub fn regime(bench: &Bench, runs: &MechRuns, progress: bool) -> RegimeRuns {
    let Some(half_width) = eps_half_width(&bench.program) else {
        return RegimeRuns { eps_half_width: f64::NAN, combos: Vec::new() };
    };
    if !bench.variants().iter().any(|v| v == "faac") {
        return RegimeRuns { eps_half_width: half_width, combos: Vec::new() };
    }
    let rs: &RegimeSetup = &runs.regime;
    let scenarios = all_scenarios(&runs.setup, rs, &bench.setup, bench.ts("faac"));
    let list = combo_list(half_width, &rs.physical_universes);
    let seeds = &runs.seeds;
    let mut jobs: Vec<(usize, (f64, bool, bool), u64)> = Vec::new();
    for i in 0..scenarios.len() {
        for &c in &list {
            jobs.extend(seeds.iter().map(|&s| (i, c, s)));
        }
    }
    let bar = Progress::new("regime combinations", jobs.len() as u64, progress);
    let combos = jobs
        .par_iter()
        .map(|&(i, (universe, measured, tank_empty), seed)| {
            let s = &scenarios[i];
            let mut cfg = bench.config("faac").clone();
            cfg.params.eps_scale = half_width / universe;
            cfg.mechanisms.eps_measured = measured;
            if tank_empty {
                cfg.params.tank_init = cfg.params.tank_min;
            }
            let tr = simulate(&cfg, &reseeded(&s.scenario, seed));
            let ran = || tr.out.iter().filter(|o| o.maps_ran);
            let eps_reach =
                ran().map(|o| (cfg.params.eps_scale * o.eps).abs() / half_width).fold(0.0, f64::max);
            let run = ComboRun {
                scenario: s.name.clone(),
                seed,
                universe,
                measured,
                tank_empty,
                activity: activity(&tr, &runs.tolerances),
                eps_reach,
                max_std: ran().map(|o| o.std).fold(0.0, f64::max),
                m: window_metrics(bench, "faac", &runs.setup, &tr, s.window.clone()),
            };
            bar.inc();
            run
        })
        .collect();
    bar.finish();
    RegimeRuns { eps_half_width: half_width, combos }
}
