//! The one documented set of plant and scenario parameters ([`Setup`]) and the scenarios built
//! from it: Figs. 4–6, the polishing pass of Table 9 / Fig. 8 and the ablation sweep; with the
//! names the outputs give to sensing cases and controllers.

use nalgebra::Vector3;
use serde::Serialize;

use crate::metrics::SegmentSpec;
use faac_control::plant::{SensingCase, SurfaceProfile};
use faac_control::sim::Scenario;

/// The one set of plant and scenario parameters every controller runs on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Setup {
    /// Contact stiffnesses of the Figs. 4–6 columns (N/m).
    pub fig_stiffness: Vec<f64>,
    /// Duration of a Figs. 4–6 run (s).
    pub fig_duration: f64,
    /// Initial gap between tool and surface (m).
    pub gap: f64,
    /// First and second desired force of Figs. 4–6 (N); the change happens at half time.
    pub fig_forces: (f64, f64),
    /// First noise seed of the Figs. 4–6 and polishing runs; the figures draw this seed's runs.
    pub seed: u64,
    /// Number of seeds every stochastic run of Figs. 4–6 and of the polishing pass repeats on:
    /// `seed`, `seed + 1`, …; at each seed every controller sees the same noise sequence (paired).
    /// The noise-free Case A runs once.
    pub replicates: u64,
    /// Polishing: desired force (N).
    pub polish_force: f64,
    /// Polishing: dwell at the first teaching point before moving (s).
    pub polish_dwell: f64,
    /// Polishing: path length along the surface (m).
    pub polish_length: f64,
    /// Polishing: feed speed (m/s).
    pub polish_speed: f64,
    /// Polishing: spacing of the teaching points (m).
    pub polish_teach_spacing: f64,
    /// Polishing: base contact stiffness (N/m), scaled by the profile's factor.
    pub polish_stiffness: f64,
    /// Polishing: crown height of the fender section (m).
    pub polish_crown: f64,
    /// Polishing: height of the wheel-arch lip (m), its centre and half-width (m).
    pub polish_lip: (f64, f64, f64),
    /// Polishing: stiffness factor at the lip (the lip is stiffer than the open panel).
    pub polish_lip_stiffness: f64,
    /// Polishing: sensing case.
    pub polish_case: &'static str,
    /// Sweep: number of log-spaced stiffnesses between `sweep_range`.
    pub sweep_stiffness_count: usize,
    /// Sweep: stiffness range (N/m).
    pub sweep_range: (f64, f64),
    /// Sweep: number of noise seeds per case B/C point (Case A is noise-free: one run).
    pub sweep_seeds: u64,
    /// Sweep: run duration (s).
    pub sweep_duration: f64,
    /// Sweep: desired force (N).
    pub sweep_force: f64,
    /// Fraction of a segment, at its end, that counts as steady state.
    pub steady_fraction: f64,
    /// Force beyond which a run counts as diverged (N).
    pub diverge_force: f64,
    /// How deep the taught path lies, as a multiple of the deepest contact: see [`teach`].
    /// `None`: the scenarios state no depth and the AAC law keeps the rules' `aac_ref_offset`.
    pub teach_ratio: Option<f64>,
}

/// The default of [`Setup::teach_ratio`]: the taught path lies twice the deepest contact inside
/// the surface, so that the AAC law's steady stiffness on the softest contact of an experiment
/// equals that contact's stiffness (K* = F_d k_e/(k_e Δ − F_d) = k_e at Δ = 2 F_d/k_e), and is
/// softer on every stiffer one.
pub const TEACH_RATIO: f64 = 2.0;

/// Where a scenario's taught path lies (the AAC law's Δ_r, [`Scenario::teach_depth`]): the
/// operator teaches the path once per experiment, `ratio` times as deep inside the surface as
/// the experiment's deepest contact sinks (`deepest`, max F_d / min k_e over the experiment:
/// every stiffness of Figs. 4–6 or of the sweep, the one scenario elsewhere). Δ_r is measured
/// from the reference, so the reference's own height above the surface is added (the approach
/// gap for a reference that stays at the start; about 0 on teaching points on the surface).
/// The same for every controller; only the AAC law reads it.
pub fn teach(sc: &mut Scenario, ratio: Option<f64>, deepest: f64, ts: f64) {
    sc.teach_depth = ratio.map(|r| sc.reference_clearance(ts) + r * deepest);
}

impl Setup {
    /// The seeds of a stochastic run, in order (`replicates` of them from `seed`; at least one).
    pub fn seeds(&self) -> Vec<u64> {
        (0..self.replicates.max(1)).map(|i| self.seed + i).collect()
    }

    /// The seeds a run of sensing case `case` repeats on: one for the noise-free Case A.
    pub fn seeds_for(&self, case: SensingCase) -> Vec<u64> {
        if case == SensingCase::Ideal {
            vec![self.seed]
        } else {
            self.seeds()
        }
    }

    /// The study's defaults (`quick` shortens every run and thins the sweep, for tests).
    pub fn new(quick: bool) -> Self {
        Setup {
            fig_stiffness: vec![5e3, 5e4, 5e5],
            fig_duration: if quick { 3.0 } else { 8.0 },
            gap: 2e-3,
            fig_forces: (10.0, 20.0),
            seed: 1,
            replicates: if quick { 3 } else { 10 },
            polish_force: 20.0,
            polish_dwell: 2.0,
            polish_length: if quick { 0.2 } else { 0.6 },
            polish_speed: 0.05,
            polish_teach_spacing: 0.1,
            polish_stiffness: 3e4,
            polish_crown: 0.015,
            polish_lip: (0.004, 0.42, 0.02),
            polish_lip_stiffness: 4.0,
            polish_case: "C",
            sweep_stiffness_count: if quick { 4 } else { 20 },
            sweep_range: (1e3, 1e6),
            sweep_seeds: if quick { 2 } else { 10 },
            sweep_duration: if quick { 1.0 } else { 3.0 },
            sweep_force: 20.0,
            steady_fraction: 0.25,
            diverge_force: 1000.0,
            teach_ratio: Some(TEACH_RATIO),
        }
    }

    /// Surface height (m) and stiffness factor at arc length `s` of the polishing surface: a
    /// crowned panel `crown·sin(π s/L)` with a Gaussian wheel-arch lip.
    pub fn polish_surface(&self, s: f64) -> (f64, f64) {
        let (lip_h, lip_c, lip_w) = self.polish_lip;
        let z = ((s - lip_c) / lip_w).powi(2);
        let lip = (-z).exp();
        let crown = self.polish_crown * (std::f64::consts::PI * s / self.polish_length).sin();
        (crown + lip_h * lip, 1.0 + (self.polish_lip_stiffness - 1.0) * lip)
    }
}

/// A case's letter.
pub fn case_letter(c: SensingCase) -> &'static str {
    match c {
        SensingCase::Ideal => "A",
        SensingCase::Noisy => "B",
        SensingCase::Filtered => "C",
        SensingCase::Measured => "M",
    }
}

/// Parses `A`, `B` or `C`.
pub fn parse_case(s: &str) -> Option<SensingCase> {
    match s.trim() {
        "A" | "a" => Some(SensingCase::Ideal),
        "B" | "b" => Some(SensingCase::Noisy),
        "C" | "c" => Some(SensingCase::Filtered),
        _ => None,
    }
}

/// What a sensing case feeds the controller, for captions and tables.
pub fn case_description(c: SensingCase) -> &'static str {
    match c {
        SensingCase::Ideal => "ideal force feedback",
        SensingCase::Noisy => "uniform ±2 N noise per axis",
        SensingCase::Filtered => "±2 N noise, then a 50 Hz first-order low-pass",
        SensingCase::Measured => "measured sensor: Gaussian noise, optional band-limited noise and low-pass",
    }
}

/// A case's position in the per-case arrays of the sweep summary (A, B, C); `None` for the
/// measured case, which the sweep does not run.
pub fn case_index(c: SensingCase) -> Option<usize> {
    match c {
        SensingCase::Ideal => Some(0),
        SensingCase::Noisy => Some(1),
        SensingCase::Filtered => Some(2),
        SensingCase::Measured => None,
    }
}

/// The paper's name of a controller (`aac1` → "AAC 1"); other variants keep their own.
pub fn controller_label(name: &str) -> &str {
    match name {
        "aac1" => "AAC 1",
        "aac2" => "AAC 2",
        "faac_m" => "FAAC-M",
        "faac" => "FAAC",
        other => other,
    }
}

/// The number of samples of `duration` at sample time `ts`.
pub fn steps(duration: f64, ts: f64) -> usize {
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, reason = "short positive durations")]
    let n = (duration / ts).round() as usize;
    n
}

/// The Figs. 4–6 scenario: approach across `gap`, contact, regulation at the first force, then
/// the second force from half time; noise seed `seed`.
pub fn fig_scenario(setup: &Setup, ts: f64, k_e: f64, case: SensingCase, seed: u64) -> Scenario {
    let (f1, f2) = setup.fig_forces;
    let mut sc = Scenario::flat(
        steps(setup.fig_duration, ts),
        k_e,
        setup.gap,
        vec![(0.0, f1), (setup.fig_duration / 2.0, f2)],
        case,
        seed,
    );
    let k_min = setup.fig_stiffness.iter().copied().fold(k_e, f64::min);
    teach(&mut sc, setup.teach_ratio, f1.max(f2) / k_min, ts);
    sc
}

/// The polishing scenario: the tool starts `gap` above the first teaching point, dwells, then
/// follows the teaching points (on the surface, every `polish_teach_spacing`) at the feed speed;
/// x_r is their linear interpolation, the surface between them is curved; noise seed `seed`.
pub fn polish_scenario(setup: &Setup, ts: f64, seed: u64) -> Scenario {
    let case = parse_case(setup.polish_case).unwrap_or(SensingCase::Filtered);
    let travel = setup.polish_length / setup.polish_speed;
    let duration = setup.polish_dwell + travel;
    let mut sc = Scenario::flat(
        steps(duration, ts),
        setup.polish_stiffness,
        setup.gap,
        vec![(0.0, setup.polish_force)],
        case,
        seed,
    );
    let knots = (0..=600)
        .map(|i| {
            let s = setup.polish_length * f64::from(i) / 600.0;
            let (h, k) = setup.polish_surface(s);
            (s, h, k)
        })
        .collect();
    sc.surface.profile = Some(SurfaceProfile { tangent: Vector3::x(), knots });
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, reason = "a handful of points")]
    let n_teach = (setup.polish_length / setup.polish_teach_spacing).round().max(1.0) as u32;
    let mut path = vec![(0.0, sc.start)];
    for i in 0..=n_teach {
        let s = setup.polish_length * f64::from(i) / f64::from(n_teach);
        let (h, _) = setup.polish_surface(s);
        path.push((setup.polish_dwell + s / setup.polish_speed, Vector3::new(s, 0.0, h)));
    }
    sc.path = path;
    let deepest = sc.deepest_contact();
    teach(&mut sc, setup.teach_ratio, deepest, ts);
    sc
}

/// The sweep scenario: flat surface, approach across `gap`, constant force.
pub fn sweep_scenario(setup: &Setup, ts: f64, k_e: f64, case: SensingCase, seed: u64) -> Scenario {
    let mut sc = Scenario::flat(
        steps(setup.sweep_duration, ts),
        k_e,
        setup.gap,
        vec![(0.0, setup.sweep_force)],
        case,
        seed,
    );
    teach(&mut sc, setup.teach_ratio, setup.sweep_force / setup.sweep_range.0.min(k_e), ts);
    sc
}

/// What a segment of desired force `f_d` is measured against, for a variant whose contact
/// threshold is `f_contact`.
pub fn spec(setup: &Setup, f_d: f64, f_contact: f64) -> SegmentSpec {
    SegmentSpec { f_d, f_contact, steady_fraction: setup.steady_fraction, diverge_force: setup.diverge_force }
}

/// The sweep's stiffnesses, log-spaced.
pub fn sweep_stiffnesses(setup: &Setup) -> Vec<f64> {
    let (lo, hi) = setup.sweep_range;
    let n = setup.sweep_stiffness_count.max(2);
    (0..n)
        .map(|i| {
            #[allow(clippy::cast_precision_loss, reason = "small counts")]
            let u = i as f64 / (n - 1) as f64;
            (lo.ln() + u * (hi.ln() - lo.ln())).exp()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// AAC's steady stiffness on a flat contact of stiffness `k` at force `f`, with its target
    /// `below` the surface.
    fn k_star(f: f64, k: f64, below: f64) -> f64 {
        f * k / (k * below - f)
    }

    #[test]
    fn an_experiment_is_taught_once_at_twice_its_deepest_contact() {
        let s = Setup::new(false);
        let (ts, f) = (0.002, s.fig_forces.0.max(s.fig_forces.1));
        let depths: Vec<f64> = s
            .fig_stiffness
            .iter()
            .map(|&k| fig_scenario(&s, ts, k, SensingCase::Ideal, s.seed).teach_depth.expect("stated"))
            .collect();
        // One depth for the three columns: the gap plus twice the softest column's compression.
        let want = s.gap + 2.0 * f / 5e3;
        assert!(depths.iter().all(|d| (d - want).abs() < 1e-12), "{depths:?} vs {want}");
        // K* equals the softest contact's stiffness there and is softer, positive, on the others.
        for &k in &s.fig_stiffness {
            let ks = k_star(f, k, want - s.gap);
            assert!(ks > 0.0 && ks <= 5e3 * (1.0 + 1e-9), "k {k}: K* {ks}");
        }
        // The polishing pass: teaching points on the surface, so Δ_r is about twice F_d/k_e.
        let p = polish_scenario(&s, ts, s.seed).teach_depth.expect("stated");
        let twice = 2.0 * s.polish_force / s.polish_stiffness;
        assert!((p - twice).abs() < 0.15 * twice, "{p} vs {twice}");
        // Without a ratio the scenarios state nothing and the rules' value applies.
        let none = Setup { teach_ratio: None, ..s.clone() };
        assert_eq!(polish_scenario(&none, ts, 1).teach_depth, None);
        let sweep = sweep_scenario(&s, ts, 1e6, SensingCase::Ideal, 0).teach_depth.expect("stated");
        assert!((sweep - (s.gap + 2.0 * s.sweep_force / s.sweep_range.0)).abs() < 1e-12, "{sweep}");
    }
}
