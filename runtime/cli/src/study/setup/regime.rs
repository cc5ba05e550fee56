//! The regime each mechanism exists for (issue #19, item 3), the setup of it: a UR-like plant
//! ([`RegimeSetup`]: the inner loop of Eq. 21 at a finite bandwidth, command latency, set-point
//! speed and acceleration limits, a compliant arm; `faac_control::plant::Plant`), each value an
//! open choice with its range and source ([`plant_choices`], docs/study.md), and its scenarios
//! ([`scenarios`]): the nominal contact on it, the paper's stiffest contact (Figs. 4–6,
//! 5·10⁵ N/m) with 8 and 17 samples of latency, on it and on the paper's plant, and the
//! polishing pass of Table 9 at the notes' nominal values (feed 20 mm/s, 17 samples of latency,
//! the measured sensor). They run in the mechanisms experiment after its own scenarios
//! ([`all_scenarios`]); `experiments::regime` runs `faac` under each ε combination on them.

use serde::Serialize;

use crate::study::setup::mechanisms::{flat, mech_scenarios, scenario, MechScenario, MechSetup};
use crate::study::setup::scenarios::{polish_scenario, steps, teach, Setup};
use faac_control::plant::{ArmParams, InnerLoopParams, PlantParams, RateLimits, SensingCase};
use faac_dsl::ir::Choice;

/// The UR-like plant and the regime scenarios' values; each one's source is in docs/study.md
/// ("The regime each mechanism exists for") and in [`plant_choices`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegimeSetup {
    /// Inner-loop natural frequency f_n = ω_n/2π (Hz), ζ = 1, J and B the paper's.
    pub bandwidth_hz: f64,
    /// Command latency of the nominal UR-like plant (samples).
    pub delay: usize,
    /// Set-point speed limit (m/s).
    pub speed: f64,
    /// Set-point acceleration limit (m/s²).
    pub accel: f64,
    /// Arm stiffness at the tool (N/m).
    pub arm_stiffness: f64,
    /// Effective moving mass at the tool (kg).
    pub arm_mass: f64,
    /// Damping ratio of the arm mode.
    pub arm_damping_ratio: f64,
    /// The paper's stiffest contact of Figs. 4–6 (N/m).
    pub k_stiff: f64,
    /// Latencies of the stiff scenarios (samples).
    pub stiff_delays: Vec<usize>,
    /// Feed of the nominal Table 9 pass (m/s).
    pub nominal_feed: f64,
    /// The physical ε universes (half-widths, N) run beside Table 1's.
    pub physical_universes: Vec<f64>,
}

impl RegimeSetup {
    /// The defaults (docs/study.md).
    pub fn new() -> Self {
        RegimeSetup {
            bandwidth_hz: 10.0,
            delay: 17,
            speed: 1.0,
            accel: 10.0,
            arm_stiffness: 3e5,
            arm_mass: 5.0,
            arm_damping_ratio: 0.05,
            k_stiff: 5e5,
            stiff_delays: vec![8, 17],
            nominal_feed: 0.02,
            physical_universes: vec![500.0, 10.0],
        }
    }

    /// The UR-like plant with `delay` samples of latency.
    pub fn plant(&self, delay: usize) -> PlantParams {
        PlantParams {
            inner: InnerLoopParams {
                omega_n: 2.0 * std::f64::consts::PI * self.bandwidth_hz,
                ..InnerLoopParams::paper()
            },
            delay,
            limits: Some(RateLimits { speed: self.speed, accel: self.accel }),
            arm: Some(ArmParams {
                stiffness: self.arm_stiffness,
                mass: self.arm_mass,
                damping_ratio: self.arm_damping_ratio,
            }),
        }
    }
}

impl Default for RegimeSetup {
    fn default() -> Self {
        Self::new()
    }
}

/// The UR-like plant's values as open choices, with their ranges and reasons (hardware.md
/// sections in brackets; SI values, units as displayed). They shape only the regime scenarios,
/// not the paper-plant runs of Figs. 4–6 and Table 9, so the sensitivity study does not vary them.
pub fn plant_choices(rs: &RegimeSetup) -> Vec<Choice> {
    let c = |name: &str, value: f64, lo: f64, hi: f64, unit: &str, reason: &str| Choice {
        block: "plant".into(),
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
    #[allow(clippy::cast_precision_loss, reason = "a latency of tens of samples")]
    let delay = rs.delay as f64;
    vec![
        c("latency", delay, 2.0, 60.0, "samples", "servoj(t = 2 ms, lookahead 0.03 s) lags its target by ≈ 17 cycles on a UR10e [S, §2 U4]; 2–3 for speedj, ≈ 60 with lookahead 0.1 s [§6]"),
        c("bandwidth", rs.bandwidth_hz, 3.0, 166.0, "Hz", "servoj tracking is estimated at 3–10 Hz [E, §2]; the latency carries its lag here (the loop's own low-frequency lag is B/(J ω_n²) = 2.5 ms at 10 Hz), so the upper estimate; up to the paper's 166 Hz (§4.2.1)"),
        c("speed_limit", rs.speed, 0.25, 2.5, "m/s", "joint speeds 120°/s (base, shoulder) and 180°/s (elbow, wrists) [S: UR10 and UR10e user manuals, via UR's ROS 2 description]; at 0.6–1.3 m of lever 1.3–2.5 m/s [D]; 0.25 m/s is URScript movel's default speed [S]. Never reached in polishing (normal speeds of mm/s)"),
        c("accel_limit", rs.accel, 1.2, 40.0, "m/s²", "UR publishes no acceleration limit, only joint torques [S: UR's ROS 2 description]; 1.2 m/s² is URScript movel's default tool acceleration [S], a programmed move's, not the arm's limit; 40 m/s² is an estimate of what the shoulder's 330 N·m moves at the tool [E]"),
        c("arm_stiffness", rs.arm_stiffness, 1e5, 1e6, "N/m", "no published stiffness of a UR10/UR10e found [E]; from 10⁵ N/m (7× the 15 N/mm pad, §6, so that the pad stays the softer part) to 10⁶ N/m, the order of a heavy industrial arm"),
        c("arm_mass", rs.arm_mass, 2.0, 15.0, "kg", "moving mass at the tool along the normal [E]: a wheel and spindle of a few kg, up to the 10 kg payload [S] plus reflected arm mass"),
        c("arm_damping_ratio", rs.arm_damping_ratio, 0.02, 0.2, "", "structural damping of the arm mode [E]: lightly damped"),
    ]
}

/// The regime scenarios (sample time `ts`), each taught as the mechanisms experiment's are: see
/// the module documentation. `setup` gives the polishing pass's geometry.
pub fn scenarios(ms: &MechSetup, rs: &RegimeSetup, setup: &Setup, ts: f64) -> Vec<MechScenario> {
    let nominal_plant = rs.plant(rs.delay);
    let mut ur = flat(ms, ts, ms.duration, ms.k_nominal);
    ur.plant = nominal_plant;
    let mut out = vec![scenario(
        "ur_nominal",
        format!(
            "UR-like plant ({} samples latency), k_e = {:.0e} N/m, nominal sensor",
            rs.delay, ms.k_nominal
        ),
        ur,
        0,
    )];
    let mut paper = flat(ms, ts, ms.duration, rs.k_stiff);
    paper.plant.delay = rs.delay;
    out.push(scenario(
        format!("stiff_paper_d{}", rs.delay),
        format!("paper's plant, {} samples latency, k_e = {:.0e} N/m", rs.delay, rs.k_stiff),
        paper,
        0,
    ));
    for &d in &rs.stiff_delays {
        let mut sc = flat(ms, ts, ms.duration, rs.k_stiff);
        sc.plant = rs.plant(d);
        out.push(scenario(
            format!("stiff_d{d}"),
            format!(
                "UR-like plant, {d} samples latency, k_e = {:.0e} N/m (Figs. 4–6's stiffest)",
                rs.k_stiff
            ),
            sc,
            0,
        ));
    }
    let pass = Setup { polish_speed: rs.nominal_feed, ..setup.clone() };
    let mut sc = polish_scenario(&pass, ts, pass.seed);
    sc.sensing = SensingCase::Measured;
    sc.sensor = ms.nominal_sensor();
    sc.plant = nominal_plant;
    let what = format!(
        "Table 9's pass at the notes' nominal values: feed {} mm/s, {} samples latency, measured sensor, UR-like plant",
        rs.nominal_feed * 1e3,
        rs.delay
    );
    out.push(scenario("table9_nominal", what, sc, steps(pass.polish_dwell, ts)));
    for m in &mut out {
        let deepest = m.scenario.deepest_contact();
        teach(&mut m.scenario, ms.teach_ratio, deepest, ts);
    }
    out
}

/// Every scenario of the mechanisms experiment, in report order: those on the paper's plant
/// ([`mech_scenarios`]), then the regime scenarios ([`scenarios`]).
pub fn all_scenarios(ms: &MechSetup, rs: &RegimeSetup, setup: &Setup, ts: f64) -> Vec<MechScenario> {
    let mut out = mech_scenarios(ms, ts);
    out.extend(scenarios(ms, rs, setup, ts));
    out
}
