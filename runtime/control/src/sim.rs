//! Closed-loop simulation: controller + inner position loop + contact plane + sensing, with the
//! passivity audit alongside. Deterministic: a scenario and a seed give the same trace, bit for bit.

use nalgebra::{Matrix3, Vector3};

use crate::audit::Audit;
use crate::config::ControllerConfig;
use crate::controller::{Controller, StepInput, StepOutput};
use crate::plant::{Plane, Plant, PlantParams, SensingCase, Sensor, SensorParams};

/// A simulation scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Number of control steps.
    pub steps: usize,
    /// Desired-force schedule `(from time s, magnitude N)`, sorted by time; F_d points along the
    /// surface normal (the force the surface should exert on the tool). Before the first entry F_d = 0.
    pub f_d_schedule: Vec<(f64, f64)>,
    /// The contact surface.
    pub surface: Plane,
    /// Initial tool position (robot and command at rest).
    pub start: Vector3<f64>,
    /// Reference position x_r (used when `path` is empty).
    pub x_r: Vector3<f64>,
    /// Time-stamped reference waypoints `(t s, x_r)`, sorted by time: x_r is interpolated
    /// linearly between them and held beyond the ends (teaching points of §5.1).
    pub path: Vec<(f64, Vector3<f64>)>,
    /// Tool rotation R_EE.
    pub r_ee: Matrix3<f64>,
    /// Sensing case.
    pub sensing: SensingCase,
    /// Sensor parameters.
    pub sensor: SensorParams,
    /// The plant: inner loop, command latency, set-point limits, arm ([`PlantParams::paper`]
    /// by default).
    pub plant: PlantParams,
    /// Noise seed.
    pub seed: u64,
    /// How far the taught path lies inside the surface the tool touches (m): the AAC law's Δ_r,
    /// which places its spring target `x_r − Δ_r Q_3` under a force command. A property of the
    /// teaching, not of a controller, so a scenario that states it sets it for every controller
    /// (only the AAC law reads it; FAAC's family holds λ_K,3 = 0 under a force command). `None`:
    /// the rules' `aac_ref_offset`.
    pub teach_depth: Option<f64>,
}

impl Scenario {
    /// A tool pointing down (tool z = −normal) `gap` above a horizontal plane of stiffness `k_e`
    /// through the origin, reference at the start, with the paper's inner loop and sensor values.
    pub fn flat(
        steps: usize,
        k_e: f64,
        gap: f64,
        f_d_schedule: Vec<(f64, f64)>,
        sensing: SensingCase,
        seed: u64,
    ) -> Self {
        let start = Vector3::new(0.0, 0.0, gap);
        Scenario {
            steps,
            f_d_schedule,
            surface: Plane {
                point: Vector3::zeros(),
                normal: Vector3::z(),
                stiffness: k_e,
                damping: 0.0,
                profile: None,
            },
            start,
            x_r: start,
            path: Vec::new(),
            r_ee: Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)),
            sensing,
            sensor: SensorParams::paper(),
            plant: PlantParams::paper(),
            seed,
            teach_depth: None,
        }
    }

    /// The deepest a contact of this scenario sinks under its largest desired force (m):
    /// `max F_d / min k_e(s)` over the schedule and the surface's stiffness profile; 0 without a
    /// force command.
    pub fn deepest_contact(&self) -> f64 {
        let f_max = self.f_d_schedule.iter().map(|&(_, f)| f).fold(0.0, f64::max);
        let factor = self
            .surface
            .profile
            .as_ref()
            .map_or(1.0, |p| p.knots.iter().map(|&(_, _, k)| k).fold(f64::INFINITY, f64::min));
        f_max / (self.surface.stiffness * factor)
    }

    /// Where the reference lies above the surface while a force is commanded (m): the median,
    /// over the steps with F_d > 0 sampled every `ts`, of the reference's height above the
    /// surface under it (negative: inside). The approach gap on a flat scenario whose reference
    /// stays at the start; about 0 when the path runs on teaching points on the surface.
    #[allow(clippy::cast_precision_loss, reason = "step counts are far below 2^52")]
    pub fn reference_clearance(&self, ts: f64) -> f64 {
        let mut h: Vec<f64> = (0..self.steps)
            .map(|k| k as f64 * ts)
            .filter(|&t| self.f_d_at(t) > 0.0)
            .map(|t| {
                let x = self.x_r_at(t);
                (x - self.surface.point).dot(&self.surface.normal) - self.surface.profile_at(&x).0
            })
            .collect();
        if h.is_empty() {
            return 0.0;
        }
        h.sort_by(f64::total_cmp);
        h[h.len() / 2]
    }

    /// The normal velocity the surface demands of a tool that follows the reference path (m/s):
    /// the steepest rise and the steepest fall of the surface height under the path's tangential
    /// motion, sampled every `ts`. Both 0 on a flat surface or a path that stands still.
    pub fn normal_demand(&self, ts: f64) -> (f64, f64) {
        let height = |t: f64| self.surface.profile_at(&self.x_r_at(t)).0;
        let (mut rise, mut fall) = (0.0_f64, 0.0_f64);
        let mut h_prev = height(0.0);
        for k in 1..self.steps {
            #[allow(clippy::cast_precision_loss, reason = "step counts are far below 2^52")]
            let h = height(k as f64 * ts);
            let rate = (h - h_prev) / ts;
            rise = rise.max(rate);
            fall = fall.max(-rate);
            h_prev = h;
        }
        (rise, fall)
    }

    fn x_r_at(&self, t: f64) -> Vector3<f64> {
        let p = &self.path;
        let Some(&(t0, x0)) = p.first() else {
            return self.x_r;
        };
        if t <= t0 {
            return x0;
        }
        let i = p.partition_point(|&(ti, _)| ti <= t);
        if i >= p.len() {
            return p[p.len() - 1].1;
        }
        let ((ta, xa), (tb, xb)) = (p[i - 1], p[i]);
        let u = if tb > ta { (t - ta) / (tb - ta) } else { 1.0 };
        xa + u * (xb - xa)
    }

    fn f_d_at(&self, t: f64) -> f64 {
        self.f_d_schedule.iter().take_while(|(t0, _)| *t0 <= t).last().map_or(0.0, |(_, f)| *f)
    }
}

/// Per-step traces of a simulation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// Time (s).
    pub t: Vec<f64>,
    /// Desired force magnitude (N).
    pub f_d: Vec<f64>,
    /// True normal contact force (N).
    pub f_true: Vec<f64>,
    /// Measured force along the normal (N).
    pub f_meas: Vec<f64>,
    /// Robot position along the normal (m).
    pub x: Vec<f64>,
    /// Command position along the normal (m).
    pub x_c: Vec<f64>,
    /// Controller outputs.
    pub out: Vec<StepOutput>,
    /// Contact losses: falling crossings of the true force below F_contact after first contact.
    pub contact_losses: usize,
    /// The passivity audit.
    pub audit: Audit,
    /// Per step: the true and measured force, the position, and the controller's command and
    /// state ([`StepOutput::finite`]) were all finite. A step that is not marks the run
    /// diverged, whatever its force reads (a NaN position gives no contact force).
    pub finite: Vec<bool>,
}

impl Trace {
    /// Every step of `range` was finite (see [`Trace::finite`]).
    pub fn finite_over(&self, range: std::ops::Range<usize>) -> bool {
        self.finite[range].iter().all(|&f| f)
    }
}

/// Runs a scenario.
pub fn simulate(cfg: &ControllerConfig, sc: &Scenario) -> Trace {
    simulate_observed(cfg, sc, |_, _| {})
}

/// [`simulate`], calling `observe` with each step's controller input and output, in order (to
/// record what the controller saw, as the C API's fixture does).
pub fn simulate_observed(
    cfg: &ControllerConfig,
    sc: &Scenario,
    mut observe: impl FnMut(&StepInput, &StepOutput),
) -> Trace {
    let ts = cfg.params.sample_time;
    let f_contact = cfg.params.f_contact;
    let mut cfg = cfg.clone();
    if let Some(d) = sc.teach_depth {
        cfg.params.aac_ref_offset = d;
    }
    let mut ctl = Controller::new(cfg, sc.start, sc.r_ee);
    let mut plant = Plant::new(&sc.plant, ts, sc.start, sc.surface.clone());
    let mut sensor = Sensor::new(sc.sensing, sc.sensor, ts, sc.seed);
    let mut tr = Trace { audit: Audit::new(), ..Default::default() };
    for v in [&mut tr.t, &mut tr.f_d, &mut tr.f_true, &mut tr.f_meas, &mut tr.x, &mut tr.x_c] {
        v.reserve_exact(sc.steps);
    }
    tr.out.reserve_exact(sc.steps);
    tr.finite.reserve_exact(sc.steps);
    let n = sc.surface.normal;
    let mut touched = false;
    let mut above = false;
    for k in 0..sc.steps {
        #[allow(clippy::cast_precision_loss, reason = "step counts are far below 2^52")]
        let t = k as f64 * ts;
        let x = plant.position();
        let f_true = plant.contact_force();
        let f_meas = sensor.measure(&f_true);
        let fd = sc.f_d_at(t);
        let input = StepInput { f_ext: f_meas, x, r_ee: sc.r_ee, f_d: fd * n, x_r: sc.x_r_at(t) };
        let (v0, t0, xc0) = (ctl.storage(), ctl.tank(), ctl.x_c());
        let out = ctl.step(&input);
        observe(&input, &out);
        tr.audit.record(v0, ctl.storage(), t0, ctl.tank(), (out.x_c - xc0).dot(&f_meas));
        let fn_true = f_true.dot(&n);
        if fn_true > f_contact {
            touched = true;
            above = true;
        } else if above && touched {
            tr.contact_losses += 1;
            above = false;
        }
        tr.t.push(t);
        tr.f_d.push(fd);
        tr.f_true.push(fn_true);
        tr.f_meas.push(f_meas.dot(&n));
        tr.x.push(x.dot(&n));
        tr.x_c.push(out.x_c.dot(&n));
        tr.out.push(out);
        let state = f_true.iter().chain(f_meas.iter()).chain(x.iter()).all(|v| v.is_finite());
        tr.finite.push(state && out.finite());
        plant.step(out.x_c);
    }
    tr
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::test_values::{config, lookup, FAAC};
    use crate::config::Mechanisms;
    use crate::plant::SurfaceProfile;

    fn mean_tail(v: &[f64], n: usize) -> f64 {
        v[v.len() - n..].iter().sum::<f64>() / n as f64
    }

    #[test]
    fn faac_tracks_the_desired_force_and_stays_passive() {
        // The contact-axis time constant is about λ_D,3/k_e (6 s at 1e3 N/m), so tracking is
        // checked on the stiffer surfaces only; passivity on all.
        for k_e in [1e3, 1e4, 1e5, 1e6] {
            let sc = Scenario::flat(2000, k_e, 2e-3, vec![(0.0, 20.0)], SensingCase::Ideal, 1);
            let tr = simulate(&config("faac"), &sc);
            let f = mean_tail(&tr.f_true, 100);
            eprintln!(
                "k_e {k_e}: f {f:.3} max {:.2} losses {} tank {:.3} lm {:.2} ls {:.2} r {:.2} audit {:?}",
                tr.f_true.iter().cloned().fold(0.0, f64::max),
                tr.contact_losses,
                tr.out.last().unwrap().tank,
                tr.out.last().unwrap().lambda_m3,
                tr.out.last().unwrap().lambda_s,
                tr.out.last().unwrap().r_md,
                tr.audit
            );
            if k_e >= 1e4 {
                assert!((f - 20.0).abs() < 0.5, "k_e {k_e}: {f}");
            }
            assert!(tr.audit.passive(), "{:?}", tr.audit);
        }
    }

    /// A tank of 1e308 J (accepted by the checks) overflows to ∞ and the state to NaN: the
    /// position goes NaN, the plane then reads no force, and only the finiteness record shows it.
    #[test]
    fn a_tank_of_1e308_j_marks_the_steps_non_finite() {
        let v = crate::maps::faac::variant("faac").unwrap();
        let values = |n: &str| match n {
            "tank_max" | "tank_init" => Some(1e308),
            n => lookup(v.values, n),
        };
        let c = ControllerConfig::new(
            "huge_tank",
            v.mafm.map(|_| crate::config::test_values::mafm_stub()),
            v.dmrfm.map(|_| crate::config::test_values::dmrfm_stub()),
            v.rqsfm.map(|_| crate::config::test_values::rqsfm_stub()),
            Mechanisms::of(v),
            &|n| lookup(v.fixed, n),
            &values,
        )
        .expect("1e308 J passes the configuration checks");
        let tr = simulate(&c, &Scenario::flat(2000, 1e4, 1e-3, vec![(0.0, 20.0)], SensingCase::Ideal, 0));
        assert_eq!(tr.finite.len(), 2000);
        assert!(!tr.finite_over(0..2000), "non-finite steps are recorded");
        let first = tr.finite.iter().position(|f| !f).unwrap();
        eprintln!("first non-finite step {first}: {:?}", tr.out[first]);
        // The same scenario with the shipped tank stays finite throughout.
        let ok = simulate(
            &config("faac"),
            &Scenario::flat(2000, 1e4, 1e-3, vec![(0.0, 20.0)], SensingCase::Ideal, 0),
        );
        assert!(ok.finite_over(0..2000));
    }

    #[test]
    fn same_seed_same_trace() {
        let sc = Scenario::flat(600, 3e4, 1e-3, vec![(0.0, 20.0), (0.8, 0.0)], SensingCase::Filtered, 42);
        let a = simulate(&config("faac"), &sc);
        let b = simulate(&config("faac"), &sc);
        assert_eq!(a, b);
        let c = simulate(&config("faac"), &Scenario { seed: 43, ..sc });
        assert_ne!(a.f_meas, c.f_meas);
    }

    /// §3.1: with admittance stiffness k_d > 0 the steady-state force error is −A k_d/(k_d + k_e),
    /// Eq. (13); with k_d = 0 it vanishes. Ideal plant tracking (the inner loop has unity DC gain).
    #[test]
    fn scalar_steady_state_error_eq_13() {
        for (k_d, k_e) in [(5000.0, 10000.0), (2000.0, 1e5), (0.0, 10000.0), (0.0, 1e5)] {
            let cfg = ControllerConfig::new(
                "scalar",
                None,
                None,
                None,
                Mechanisms { tank: false, recovery: false, stiffness_adaptation: false, eps_measured: false },
                &|n| (n == "lambda_k3").then_some(k_d),
                &|n| lookup(FAAC, n),
            )
            .unwrap();
            let mut sc = Scenario::flat(6000, k_e, 0.0, vec![(0.0, 20.0)], SensingCase::Ideal, 0);
            // Reference on the surface (x_r = 0 of Eq. 7), contact at the start.
            sc.start = Vector3::zeros();
            sc.x_r = Vector3::zeros();
            let tr = simulate(&cfg, &sc);
            let err = mean_tail(&tr.f_true, 50) - 20.0;
            let want = -20.0 * k_d / (k_d + k_e);
            assert!((err - want).abs() < 1e-3, "k_d {k_d} k_e {k_e}: {err} vs {want}");
        }
    }

    #[test]
    fn aac_adapts_stiffness_to_the_force_and_release_lifts_off() {
        let sc = Scenario::flat(1900, 1e4, 1e-3, vec![(0.0, 20.0), (4.0, 0.0)], SensingCase::Ideal, 0);
        let tr = simulate(&config("aac1"), &sc);
        let f = mean_tail(&tr.f_true, 100);
        assert!((f - 20.0).abs() < 0.5, "{f}");
        // K* = F_d k_e/(k_e Δ_r − F_d) = 20·1e4/(500 − 20) on a flat surface (docs/runtime.md, "AAC"),
        // with Δ_r measured from x_r, 1 mm above the surface.
        let k_star = 20.0 * 1e4 / (1e4 * (0.05 - 1e-3) - 20.0);
        let k = tr.out.last().unwrap().lambda_k3;
        assert!((k - k_star).abs() / k_star < 0.02, "{k} vs {k_star}");
        assert_eq!(tr.contact_losses, 0);

        let sc = Scenario::flat(3000, 1e5, 1e-3, vec![(0.0, 20.0), (3.0, 0.0)], SensingCase::Ideal, 0);
        assert_eq!(sc.steps as f64 * 0.002, 6.0);
        let tr = simulate(&config("faac"), &sc);
        assert_eq!(tr.contact_losses, 1, "the release at 3 s (of 6) lifts the tool off once");
        assert!(tr.f_true.last().unwrap().abs() < 1e-12, "unilateral contact: no force after lift-off");
    }

    #[test]
    fn the_scenarios_teach_depth_moves_aac_and_leaves_faac_alone() {
        let base = Scenario::flat(1500, 1e4, 1e-3, vec![(0.0, 20.0)], SensingCase::Noisy, 3);
        let deep = Scenario { teach_depth: Some(0.01), ..base.clone() };
        // Δ_r = 10 mm instead of the rules' 50: K* = 20·1e4/(1e4·(0.01 − 1e-3) − 20).
        let tr = simulate(&config("aac1"), &Scenario { sensing: SensingCase::Ideal, ..deep.clone() });
        let k_star = 20.0 * 1e4 / (1e4 * (0.01 - 1e-3) - 20.0);
        let k = tr.out.last().unwrap().lambda_k3;
        assert!((k - k_star).abs() / k_star < 0.02, "{k} vs {k_star}");
        // FAAC holds λ_K,3 = 0 under a force command: the same trace, bit for bit.
        assert_eq!(simulate(&config("faac"), &base), simulate(&config("faac"), &deep));
        assert_ne!(simulate(&config("aac1"), &base), simulate(&config("aac1"), &deep));
    }

    #[test]
    fn demand_and_deepest_contact_follow_the_surface() {
        let mut sc = Scenario::flat(1000, 2e4, 1e-3, vec![(0.0, 10.0), (1.0, 30.0)], SensingCase::Ideal, 0);
        assert_eq!(sc.normal_demand(0.002), (0.0, 0.0));
        assert!((sc.deepest_contact() - 30.0 / 2e4).abs() < 1e-15);
        assert!((sc.reference_clearance(0.002) - 1e-3).abs() < 1e-15, "the reference stays at the start");
        // A ramp of slope 0.1 then back down at slope 0.05, crossed at 10 mm/s; half as stiff at the top.
        sc.surface.profile = Some(SurfaceProfile {
            tangent: Vector3::x(),
            knots: vec![(0.0, 0.0, 1.0), (0.01, 1e-3, 0.5), (0.03, 0.0, 1.0)],
        });
        sc.path = vec![(0.0, Vector3::zeros()), (2.0, Vector3::new(0.02, 0.0, 0.0))];
        let (rise, fall) = sc.normal_demand(0.002);
        assert!((rise - 1e-3).abs() < 1e-9 && (fall - 0.5e-3).abs() < 1e-9, "{rise} {fall}");
        assert!((sc.deepest_contact() - 30.0 / 1e4).abs() < 1e-15);
        // The path runs on the flat start, then over the ramp: the reference is below it.
        assert!(sc.reference_clearance(0.002) < 0.0);
    }
}
