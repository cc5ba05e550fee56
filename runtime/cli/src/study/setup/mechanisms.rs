//! The scenarios of the mechanisms experiment (issue #11, items 4 and 5), chosen to exercise
//! each of FAAC's mechanisms: release and re-application of F_d, a contact loss, command
//! latency, sensor models, pad/panel stiffness and feed speed; the values in [`MechSetup`] with
//! their sources in docs/study.md. The experiment itself is `experiments::mechanisms`; the
//! scenarios on a UR-like plant that follow these are `setup::regime`.

use std::ops::Range;

use nalgebra::Vector3;
use serde::Serialize;

use crate::study::setup::scenarios::{steps, teach, TEACH_RATIO};
use faac_control::plant::{SensingCase, SensorParams, SurfaceProfile};
use faac_control::sim::Scenario;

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
    /// Noise seed the scenarios are built with; the experiment re-runs each on every seed of the
    /// study (`Setup::seeds`, `experiments::mechanisms::reseeded`).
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
    pub fn nominal_sensor(&self) -> SensorParams {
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
pub fn flat(ms: &MechSetup, ts: f64, duration: f64, k_e: f64) -> Scenario {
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

/// A scenario named `name`, its metrics over the samples from `from` to the end.
pub fn scenario(
    name: impl Into<String>,
    description: impl Into<String>,
    sc: Scenario,
    from: usize,
) -> MechScenario {
    let window = from.min(sc.steps)..sc.steps;
    MechScenario { name: name.into(), description: description.into(), scenario: sc, window }
}

/// The scenarios of the experiment on the paper's plant, in report order (the regime scenarios
/// follow them: `setup::regime::all_scenarios`).
pub fn mech_scenarios(ms: &MechSetup, ts: f64) -> Vec<MechScenario> {
    let mut out = vec![release_scenario(ms, ts), step_scenario(ms, ts)];
    for &d in &ms.delays {
        let mut sc = flat(ms, ts, ms.duration, ms.k_nominal);
        sc.plant.delay = d;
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
