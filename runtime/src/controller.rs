//! The FAAC controller: one pure, allocation-free step for every variant (paper §2–§4).
//!
//! | code | paper |
//! |---|---|
//! | [`task_basis`] | Q, Eqs. (3)–(5) |
//! | `fp = Qᵀ F_ext`, `fd` | F'_ext, f_d, Eq. (6) |
//! | `fe`, `dfe` | f_e, Δf_e, Eqs. (23)–(24) |
//! | `eps` | ε, Eq. (16) |
//! | [`SlidingStd`] | STD(x_c − x), §4.4 |
//! | `lambda_s`, `lambda_m3`, `r_md`, `lambda_d3` candidates | Eqs. (25), (28), (29), (31)–(34) |
//! | `eta_t` | η_T, Eqs. (35)–(37) |
//! | applied updates | Eqs. (38)–(41), (27) |
//! | tank | Eqs. (42)–(46), Algorithm 1 |
//! | recovery | Algorithm 2, Eqs. (48)–(53) |
//! | [`integrate_axis`] | Eq. (47), discretised (see `docs/runtime.md`) |
//! | AAC stiffness law | control notes §2 |

use nalgebra::{Matrix3, Vector3};

use crate::config::{ControllerConfig, Range};
use crate::eigenbasis::task_basis;
use crate::tank::{tank_rate, TankLimits};
use crate::window::SlidingStd;

/// One sample of controller input (world frame, SI, sensor convention).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInput {
    /// Measured F_ext: force the environment exerts on the tool.
    pub f_ext: Vector3<f64>,
    /// Measured robot position x.
    pub x: Vector3<f64>,
    /// Tool rotation R_EE (columns: tool x, y, z axes in the world frame).
    pub r_ee: Matrix3<f64>,
    /// Desired contact force F_d (force on the tool, pointing out of the surface).
    pub f_d: Vector3<f64>,
    /// Reference position x_r.
    pub x_r: Vector3<f64>,
}

/// One sample of controller output: the command and the diagnostics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutput {
    /// Command position x_c for the inner position loop.
    pub x_c: Vector3<f64>,
    /// Applied λ_M,3 (kg).
    pub lambda_m3: f64,
    /// Applied λ_D,3 (N·s/m).
    pub lambda_d3: f64,
    /// Applied λ_K,3 (N/m).
    pub lambda_k3: f64,
    /// Applied r_MD.
    pub r_md: f64,
    /// Applied λ_s (kg).
    pub lambda_s: f64,
    /// Tank energy T after the step (J).
    pub tank: f64,
    /// Admissibility factor η_T used this step.
    pub eta_t: f64,
    /// Rendering-quality index ε (N).
    pub eps: f64,
    /// STD(x_c − x) over the window (m).
    pub std: f64,
    /// Force error f_e (N).
    pub f_e: f64,
    /// Force-error rate Δf_e (N/s).
    pub dfe: f64,
    /// ‖F'_ext,3‖ > F_contact.
    pub in_contact: bool,
    /// False when the input was not finite; the command is then held and nothing is updated.
    pub valid: bool,
}

/// Per-axis mass, damping and stiffness eigenvalues (index 2 is the contact axis).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Eigen {
    m: Vector3<f64>,
    d: Vector3<f64>,
    k: Vector3<f64>,
}

/// Result of one per-axis implicit-midpoint solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisStep {
    /// Mean velocity over the step, w = (v⁺ + v)/2 = Δx_c/T_s.
    pub w: f64,
    /// End-of-step velocity v⁺ = 2w − v.
    pub v_next: f64,
}

/// Mass, damping and (gated) stiffness of one eigen-axis over one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisParams {
    /// Mass eigenvalue (kg).
    pub m: f64,
    /// Damping eigenvalue (N·s/m).
    pub d: f64,
    /// Stiffness eigenvalue times the gate β'_r (N/m).
    pub k: f64,
}

/// One axis of Eq. (47) in the eigenbasis, discretised by the implicit midpoint rule with the
/// parameters held over the step:
/// `m (v⁺ − v) = T [f − d w + g_r k (e − T w/2) − g_f f_d]`, `w = (v + v⁺)/2`, `Δx = T w`,
/// where `e = x_r − x_c` at the start of the step (so `e − T w/2` is the midpoint error).
/// Solved in closed form; the denominator is positive for m > 0, d, k ≥ 0. Paper Eq. (47).
#[inline]
pub fn integrate_axis(axis: AxisParams, v: f64, f: f64, e: f64, f_drive: f64, ts: f64) -> AxisStep {
    let AxisParams { m, d, k: k_gated } = axis;
    let u = f - f_drive + k_gated * e;
    let w = (2.0 * m * v + ts * u) / (2.0 * m + ts * d + 0.5 * k_gated * ts * ts);
    AxisStep { w, v_next: 2.0 * w - v }
}

/// The FAAC controller state.
#[derive(Debug, Clone)]
pub struct Controller {
    cfg: ControllerConfig,
    limits: TankLimits,
    r_imd: f64,
    inv_ts: f64,
    x_c: Vector3<f64>,
    v: Vector3<f64>,
    q: Matrix3<f64>,
    eig: Eigen,
    lambda_m3: f64,
    lambda_d3: f64,
    lambda_k3: f64,
    r_md: f64,
    lambda_s: f64,
    aac_k: f64,
    tank: f64,
    fe_prev: f64,
    started: bool,
    a3_prev: f64,
    v3_prev: f64,
    window: SlidingStd,
    last: StepOutput,
}

impl Controller {
    /// A controller at rest at `x_c0` with tool rotation `r_ee`, parameters at their initial values.
    pub fn new(cfg: ControllerConfig, x_c0: Vector3<f64>, r_ee: Matrix3<f64>) -> Self {
        let p = cfg.params;
        let f = cfg.fixed;
        let r_imd = cfg.r_imd();
        let lambda_m3 = f.lambda_m3.unwrap_or(p.lambda_m3_init);
        let r_md = f.r_md.unwrap_or(p.r_md_init);
        let lambda_d3 = f.lambda_d3.unwrap_or(r_md * r_imd * lambda_m3);
        let lambda_k3 = f.lambda_k3.unwrap_or(p.lambda_k3_nom);
        let lambda_s = f.lambda_s.unwrap_or(p.lambda_s_init);
        let eig = Eigen {
            m: Vector3::new(p.lambda_m_trans, p.lambda_m_trans, lambda_m3),
            d: Vector3::new(p.lambda_d_trans, p.lambda_d_trans, lambda_d3),
            k: Vector3::new(p.lambda_k_trans, p.lambda_k_trans, lambda_k3),
        };
        let last = StepOutput {
            x_c: x_c0,
            lambda_m3,
            lambda_d3,
            lambda_k3,
            r_md,
            lambda_s,
            tank: p.tank_init,
            eta_t: 1.0,
            eps: 0.0,
            std: 0.0,
            f_e: 0.0,
            dfe: 0.0,
            in_contact: false,
            valid: true,
        };
        Controller {
            limits: TankLimits { min: p.tank_min, max: p.tank_max },
            r_imd,
            inv_ts: 1.0 / p.sample_time,
            x_c: x_c0,
            v: Vector3::zeros(),
            q: r_ee,
            eig,
            lambda_m3,
            lambda_d3,
            lambda_k3,
            r_md,
            lambda_s,
            aac_k: p.aac_stiffness_init,
            tank: p.tank_init,
            fe_prev: 0.0,
            started: false,
            a3_prev: 0.0,
            v3_prev: 0.0,
            window: SlidingStd::new(p.n_w),
            last,
            cfg,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &ControllerConfig {
        &self.cfg
    }

    /// Command position x_c.
    pub fn x_c(&self) -> Vector3<f64> {
        self.x_c
    }

    /// Command velocity ẋ_c at the end of the last step.
    pub fn velocity(&self) -> Vector3<f64> {
        self.v
    }

    /// Tank energy T.
    pub fn tank(&self) -> f64 {
        self.tank
    }

    /// Current mass matrix M_d = Q Λ_M Qᵀ. Paper Eq. (3).
    pub fn mass_matrix(&self) -> Matrix3<f64> {
        crate::eigenbasis::compose(&self.q, &self.eig.m)
    }

    /// Storage `V = ½ ẋ_cᵀ M_d ẋ_c` with the current parameters. Paper Eq. (54).
    pub fn storage(&self) -> f64 {
        let vb = self.q.transpose() * self.v;
        0.5 * (self.eig.m.component_mul(&vb)).dot(&vb)
    }

    /// One control step. Allocation-free; never panics.
    pub fn step(&mut self, input: &StepInput) -> StepOutput {
        let finite = input
            .f_ext
            .iter()
            .chain(input.x.iter())
            .chain(input.f_d.iter())
            .chain(input.x_r.iter())
            .chain(input.r_ee.iter())
            .all(|v| v.is_finite());
        if !finite {
            self.last.valid = false;
            return self.last;
        }
        let p = self.cfg.params;
        let fixed = self.cfg.fixed;
        let mech = self.cfg.mechanisms;
        let ts = p.sample_time;

        // Eqs. (4)–(6).
        let q = task_basis(&input.f_d, &input.r_ee);
        let fd = input.f_d.norm();
        let force_mode = fd > 0.0;
        let fp = q.transpose() * input.f_ext;
        let f3 = fp[2];
        let in_contact = f3.abs() > p.f_contact;

        // Eqs. (23)–(24), (16), and the vibration metric of §4.4 along Q_3.
        let fe = fd - f3;
        let dfe = if self.started { (fe - self.fe_prev) * self.inv_ts } else { 0.0 };
        let eps = f3 - fd - (self.lambda_m3 * self.a3_prev + self.lambda_d3 * self.v3_prev);
        let std = self.window.push(q.column(2).dot(&(self.x_c - input.x)));

        // Candidate values (Eqs. 25, 28, 29, 31–34) or recovery targets (Eqs. 48–53).
        let (mut ls_c, mut lm_c, mut r_c) = (self.lambda_s, self.lambda_m3, self.r_md);
        let lk;
        let mut recovering = false;
        if mech.stiffness_adaptation {
            if force_mode {
                self.aac_k = p.aac_stiffness.sat(self.aac_k + ts * p.aac_gain * (fd - f3));
                lk = self.aac_k;
            } else {
                self.aac_k = p.aac_stiffness_init;
                lk = p.lambda_k3_nom;
            }
        } else if force_mode {
            // Algorithm 2, line 2.
            lk = 0.0;
            if in_contact {
                let map = |m: &Option<crate::config::MapFn>, a: f64, b: f64| {
                    m.as_ref().map_or(0.0, |f| finite_or_zero(f(a, b)))
                };
                ls_c = p.lambda_s.sat(self.lambda_s + map(&self.cfg.rqsfm, eps, std));
                lm_c = Range { min: ls_c, max: p.lambda_m3.max }
                    .sat(self.lambda_m3 + map(&self.cfg.mafm, fe, dfe));
                r_c = p.r_md.sat(self.r_md + map(&self.cfg.dmrfm, fe, dfe));
            }
        } else if mech.recovery {
            // Eqs. (49)–(53); Eq. (48) with the gain T_s/τ_dyn capped at 1 (a direct reset at most).
            let sigma = self.limits.fill(self.tank);
            let zeta = self.lambda_d3 / (2.0 * (self.lambda_m3 * self.lambda_k3.max(p.lambda_k_eps)).sqrt());
            let phi = ((p.zeta_min - zeta) / p.zeta_min).clamp(0.0, 1.0);
            let tau = if sigma > 0.0 {
                (p.tau_base * (1.0 / sigma + p.rho).ln() * (1.0 + p.gamma_d * phi)).min(p.tau_max)
            } else {
                p.tau_max
            };
            let g = (ts / tau).min(1.0);
            let nominal_d3 = p.lambda_d3_init;
            ls_c = self.lambda_s + g * (p.lambda_s_init - self.lambda_s);
            lm_c = self.lambda_m3 + g * (p.lambda_m3_init - self.lambda_m3);
            let ld_c = self.lambda_d3 + g * (nominal_d3 - self.lambda_d3);
            r_c = ld_c / (self.r_imd * lm_c);
            lk = self.lambda_k3 + g * (p.lambda_k3_nom - self.lambda_k3);
            recovering = true;
        } else {
            lk = p.lambda_k3_nom;
        }
        ls_c = fixed.lambda_s.unwrap_or(ls_c);
        lm_c = fixed.lambda_m3.unwrap_or(lm_c);
        r_c = fixed.r_md.unwrap_or(r_c);
        let lk = fixed.lambda_k3.unwrap_or(lk);

        // Eqs. (35)–(37), plus the discrete guard that an admitted mass increase never takes
        // more than T − T_min out of the tank.
        let vb = q.transpose() * self.v;
        let de_candidate = 0.5 * (lm_c - self.lambda_m3) * vb[2] * vb[2];
        let mut eta = 1.0;
        if mech.tank && de_candidate > 0.0 {
            if !recovering {
                eta = self.limits.eta_t(self.tank, de_candidate * self.inv_ts);
            }
            eta = eta.min(((self.tank - p.tank_min) / de_candidate).max(0.0));
        }

        // Eqs. (38)–(41), with Eq. (27).
        let e_old = 0.5 * {
            let vo = self.q.transpose() * self.v;
            self.eig.m.component_mul(&vo).dot(&vo)
        };
        self.lambda_s += eta * (ls_c - self.lambda_s);
        self.lambda_m3 += eta * (lm_c - self.lambda_m3);
        self.r_md += eta * (r_c - self.r_md);
        self.lambda_d3 = fixed.lambda_d3.unwrap_or(self.r_md * self.r_imd * self.lambda_m3);
        self.lambda_k3 = lk;
        self.eig.m[2] = self.lambda_m3;
        self.eig.d[2] = self.lambda_d3;
        self.eig.k[2] = self.lambda_k3;
        self.q = q;
        let e_new = 0.5 * self.eig.m.component_mul(&vb).dot(&vb);
        // Parametric energy ½ẋ_cᵀ(M_new − M_old)ẋ_c = T_s·P_m, Eq. (42) (basis rotation included).
        let de_param = e_new - e_old;

        // Reference: AAC places its spring target Δ_r beyond the reference, into the surface.
        let c_f = if mech.stiffness_adaptation { 0.0 } else { 1.0 };
        let x_r = if mech.stiffness_adaptation && force_mode {
            input.x_r - p.aac_ref_offset * q.column(2)
        } else {
            input.x_r
        };
        let e = q.transpose() * (x_r - self.x_c);
        let fd_b = Vector3::new(0.0, 0.0, c_f * fd);

        // Controller-side gates from the powers at the start of the step, Eqs. (42), (45)–(46).
        let (mut g_r, mut g_f) = (1.0, 1.0);
        let tank_before = self.tank;
        if mech.tank {
            let p_r = (self.eig.k.component_mul(&vb)).dot(&e);
            let p_f = -vb.dot(&fd_b);
            g_r = self.limits.beta_prime(tank_before, p_r);
            g_f = self.limits.beta_prime(tank_before, p_f);
        }
        let alpha = self.limits.alpha(tank_before);
        let beta_m = self.limits.beta(tank_before, de_param);

        // Integrate; if the tank-side bookkeeping would take the tank below T_min, close the
        // gate of every term that drew energy and integrate again (at most twice more).
        let mut w = Vector3::zeros();
        let mut v_next = Vector3::zeros();
        let mut tank_energy = 0.0;
        for _ in 0..3 {
            for i in 0..3 {
                let s = integrate_axis(
                    AxisParams { m: self.eig.m[i], d: self.eig.d[i], k: g_r * self.eig.k[i] },
                    vb[i],
                    fp[i],
                    e[i],
                    g_f * fd_b[i],
                    ts,
                );
                w[i] = s.w;
                v_next[i] = s.v_next;
            }
            let p_d = self.eig.d.component_mul(&w).dot(&w);
            let p_r: f64 = (0..3).map(|i| self.eig.k[i] * w[i] * (e[i] - 0.5 * ts * w[i])).sum();
            let p_f = -w.dot(&fd_b);
            tank_energy = ts * tank_rate(alpha, p_d, [g_r, g_f, 0.0], [p_r, p_f, 0.0]) - beta_m * de_param;
            if !mech.tank || tank_before + tank_energy >= p.tank_min {
                break;
            }
            let (r_open, f_open) = (g_r * p_r > 0.0, g_f * p_f > 0.0);
            if !r_open && !f_open {
                break;
            }
            if r_open {
                g_r = 0.0;
            }
            if f_open {
                g_f = 0.0;
            }
        }
        if mech.tank {
            self.tank = self.limits.update(tank_before, tank_energy);
        }

        self.x_c += q * (ts * w);
        self.v = q * v_next;
        self.a3_prev = (v_next[2] - vb[2]) * self.inv_ts;
        self.v3_prev = v_next[2];
        self.fe_prev = fe;
        self.started = true;
        self.last = StepOutput {
            x_c: self.x_c,
            lambda_m3: self.lambda_m3,
            lambda_d3: self.lambda_d3,
            lambda_k3: self.lambda_k3,
            r_md: self.r_md,
            lambda_s: self.lambda_s,
            tank: self.tank,
            eta_t: eta,
            eps,
            std,
            f_e: fe,
            dfe,
            in_contact,
            valid: true,
        };
        self.last
    }
}

#[inline]
fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::test_values::config;

    fn input(f_ext: Vector3<f64>, f_d: f64) -> StepInput {
        StepInput {
            f_ext,
            x: Vector3::zeros(),
            r_ee: Matrix3::identity(),
            f_d: Vector3::new(0.0, 0.0, f_d),
            x_r: Vector3::zeros(),
        }
    }

    #[test]
    fn integrate_axis_hand_computed_and_energy_exact() {
        // m = 2, d = 10, k = 100, v = 0.5, f = 3, e = 0.01, drive 1, T = 0.01:
        // u = 3 − 1 + 1 = 3; w = (2·2·0.5 + 0.03)/(4 + 0.1 + 0.005) = 2.03/4.105.
        let s = integrate_axis(AxisParams { m: 2.0, d: 10.0, k: 100.0 }, 0.5, 3.0, 0.01, 1.0, 0.01);
        assert!((s.w - 2.03 / 4.105).abs() < 1e-15);
        assert!((s.v_next - (2.0 * 2.03 / 4.105 - 0.5)).abs() < 1e-15);
        // ½m(v⁺² − v²) = T w (f − d w + k(e − T w/2) − drive), exactly.
        let lhs = 0.5 * 2.0 * (s.v_next * s.v_next - 0.25);
        let rhs = 0.01 * s.w * (3.0 - 10.0 * s.w + 100.0 * (0.01 - 0.005 * s.w) - 1.0);
        assert!((lhs - rhs).abs() < 1e-15);
    }

    #[test]
    fn first_step_signals_follow_eqs_16_23_24() {
        let mut c = Controller::new(config("faac"), Vector3::zeros(), Matrix3::identity());
        let o = c.step(&input(Vector3::new(0.0, 0.0, 5.0), 20.0));
        assert_eq!(o.f_e, 15.0);
        assert_eq!(o.dfe, 0.0);
        assert_eq!(o.eps, 5.0 - 20.0);
        assert!(o.in_contact);
        let o2 = c.step(&input(Vector3::new(0.0, 0.0, 8.0), 20.0));
        assert!((o2.f_e - 12.0).abs() < 1e-12);
        assert!((o2.dfe - (12.0 - 15.0) / 0.002).abs() < 1e-9);
        // Force regulation: λ_K,3 = 0 (Algorithm 2), λ_D,3 = r_MD r_IMD λ_M,3 (Eq. 27).
        assert_eq!(o2.lambda_k3, 0.0);
        assert!((o2.lambda_d3 - o2.r_md * 2000.0 * o2.lambda_m3).abs() < 1e-9);
    }

    #[test]
    fn candidate_saturation_eq_31_32_33() {
        // Maps that always ask for a big increase: after one contact step every value moves by
        // at most one map output and stays in its range.
        let mut cfg = config("faac");
        cfg.mafm = Some(std::sync::Arc::new(|_, _| 0.5));
        cfg.dmrfm = Some(std::sync::Arc::new(|_, _| 2.5));
        cfg.rqsfm = Some(std::sync::Arc::new(|_, _| 0.05));
        let mut c = Controller::new(cfg, Vector3::zeros(), Matrix3::identity());
        // At rest, P*_m = 0 so η_T = 1 and the candidates are applied in full.
        let o = c.step(&input(Vector3::new(0.0, 0.0, 10.0), 20.0));
        assert_eq!(o.eta_t, 1.0);
        assert!((o.lambda_s - 2.05).abs() < 1e-12);
        assert!((o.lambda_m3 - 3.5).abs() < 1e-12);
        assert!((o.r_md - 3.5).abs() < 1e-12);
        for _ in 0..400 {
            let o = c.step(&input(Vector3::new(0.0, 0.0, 10.0), 20.0));
            assert!(o.lambda_s <= 5.0 && o.lambda_m3 <= 10.0 && o.r_md <= 20.0);
            assert!(o.lambda_m3 >= o.lambda_s);
        }
    }

    #[test]
    fn eta_t_scales_an_active_mass_update_eq_37() {
        let mut cfg = config("faac");
        cfg.mafm = Some(std::sync::Arc::new(|_, _| 0.5));
        cfg.dmrfm = None;
        cfg.rqsfm = None;
        let mut c = Controller::new(cfg, Vector3::zeros(), Matrix3::identity());
        // Out of contact with a force command: the command accelerates into −z (no adaptation).
        for _ in 0..50 {
            c.step(&input(Vector3::zeros(), 20.0));
        }
        let t = c.tank();
        let v3 = c.velocity()[2];
        assert!(v3 < 0.0);
        let m = c.last.lambda_m3;
        let o = c.step(&input(Vector3::new(0.0, 0.0, 3.0), 20.0));
        let expect_eta = ((t - 0.2) / (10.0 - 0.2)).clamp(0.0, 1.0);
        assert!((o.eta_t - expect_eta).abs() < 1e-12, "{} vs {}", o.eta_t, expect_eta);
        assert!((o.lambda_m3 - (m + expect_eta * 0.5)).abs() < 1e-12);
    }

    #[test]
    fn recovery_returns_to_nominal_eq_48() {
        let mut cfg = config("faac");
        cfg.mafm = Some(std::sync::Arc::new(|_, _| 0.5));
        let mut c = Controller::new(cfg, Vector3::zeros(), Matrix3::identity());
        for _ in 0..20 {
            c.step(&input(Vector3::new(0.0, 0.0, 10.0), 20.0));
        }
        assert!(c.last.lambda_m3 > 3.0);
        let before = c.last;
        let o = c.step(&input(Vector3::zeros(), 0.0));
        // One recovery step moves every parameter towards its nominal value, never past it.
        assert!(o.lambda_m3 < before.lambda_m3 && o.lambda_m3 >= 3.0);
        assert!(o.lambda_k3 > 0.0 && o.lambda_k3 <= 5000.0);
        for _ in 0..20000 {
            c.step(&input(Vector3::zeros(), 0.0));
        }
        assert!((c.last.lambda_m3 - 3.0).abs() < 1e-6);
        assert!((c.last.lambda_k3 - 5000.0).abs() < 1e-3);
        assert!((c.last.lambda_d3 - 6000.0).abs() < 1e-3);
    }

    #[test]
    fn tank_off_keeps_gates_open_and_tank_constant() {
        let mut c = Controller::new(config("faac_no_tank"), Vector3::zeros(), Matrix3::identity());
        for _ in 0..100 {
            let o = c.step(&input(Vector3::new(0.0, 0.0, 3.0), 20.0));
            assert_eq!(o.tank, 5.0);
            assert_eq!(o.eta_t, 1.0);
        }
    }

    #[test]
    fn aac_adapts_stiffness_eq_control_notes() {
        let mut c = Controller::new(config("aac1"), Vector3::zeros(), Matrix3::identity());
        let o = c.step(&input(Vector3::new(0.0, 0.0, 5.0), 20.0));
        // K = clamp(1000 + 0.002·2000·(20 − 5)) = 1060.
        assert!((o.lambda_k3 - 1060.0).abs() < 1e-9);
        assert_eq!(o.lambda_m3, 0.5);
        assert_eq!(o.lambda_d3, 1000.0);
    }

    #[test]
    fn non_finite_input_holds_the_command() {
        let mut c = Controller::new(config("faac"), Vector3::zeros(), Matrix3::identity());
        let a = c.step(&input(Vector3::new(0.0, 0.0, 3.0), 20.0));
        let b = c.step(&input(Vector3::new(f64::NAN, 0.0, 3.0), 20.0));
        assert!(!b.valid);
        assert_eq!(a.x_c, b.x_c);
    }
}
