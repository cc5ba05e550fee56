//! The FAAC controller: one pure, allocation-free step for every variant (paper §2–§4).
//!
//! | code | paper |
//! |---|---|
//! | [`task_basis`] | Q, Eqs. (3)–(5) |
//! | `fp = Qᵀ F_ext`, `fd` | F'_ext, f_d, Eq. (6) |
//! | `fe`, `dfe` | f_e, Δf_e, Eqs. (23)–(24) |
//! | `eps` | ε, Eq. (16): commanded motion, or the measured position with `eps_measured` |
//! | `eps_scale` | κ_ε: RQ-SFM reads κ_ε·ε (docs/runtime.md, "ε and its universe") |
//! | [`SlidingStd`] | STD(x_c − x), §4.4 |
//! | `lambda_s`, `lambda_m3`, `r_md`, `lambda_d3` candidates | Eqs. (25), (28), (29), (31)–(34) |
//! | `eta_t` | η_T, Eqs. (35)–(37) |
//! | applied updates | Eqs. (38)–(41), (27) |
//! | tank | Eqs. (42)–(46), Algorithm 1 |
//! | recovery | Algorithm 2, Eqs. (48)–(53) |
//! | [`integrate_axis`] | Eq. (47), discretised (see `docs/runtime.md`) |
//! | AAC stiffness law | `docs/runtime.md`, "AAC" |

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
    /// Rendering-quality index ε (N), Eq. (16) (from the measured position under
    /// `eps_measured`); RQ-SFM reads `eps_scale`·ε.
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
    /// MAFM's output Δλ*_M,3 this step (kg), Eq. (25): 0 when MAFM is off or did not run (out
    /// of contact, no force command, recovery). Its inputs are `f_e` and `dfe`, unclamped.
    pub d_lambda_m3: f64,
    /// DMRFM's output Δr*_MD this step, Eq. (28); 0 when it did not run. Inputs `f_e`, `dfe`.
    pub d_r_md: f64,
    /// RQ-SFM's output Δλ*_s this step (kg), Eq. (29); 0 when it did not run. Inputs `eps`, `std`.
    pub d_lambda_s: f64,
    /// The maps were evaluated this step (force command and contact, no AAC).
    pub maps_ran: bool,
    /// Controller-side gate β'_r on the reference-spring power, as integrated (Eq. 46, after
    /// the tank-floor re-integration); 1 with the tank off.
    pub beta_r: f64,
    /// Controller-side gate β'_f on the force-drive power, as integrated (Eq. 46); 1 with the
    /// tank off.
    pub beta_f: f64,
    /// Tank-side gate β_m on the parametric energy (Eq. 45).
    pub beta_m: f64,
    /// Recovery (Algorithm 2, Eqs. 48–53) set this step's candidates.
    pub recovering: bool,
}

impl StepOutput {
    /// The step took its input (`valid`) and its command and state are finite: x_c, the
    /// applied λ_M,3, λ_D,3, λ_K,3, r_MD, λ_s and the tank energy. (The diagnostics are not
    /// part of it.)
    pub fn finite(&self) -> bool {
        self.valid
            && self.x_c.iter().all(|v| v.is_finite())
            && [self.lambda_m3, self.lambda_d3, self.lambda_k3, self.r_md, self.lambda_s, self.tank]
                .iter()
                .all(|v| v.is_finite())
    }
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
    /// The measured positions x[k−1], x[k−2] (world frame), for ε under `eps_measured`.
    x_hist: [Vector3<f64>; 2],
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
            d_lambda_m3: 0.0,
            d_r_md: 0.0,
            d_lambda_s: 0.0,
            maps_ran: false,
            beta_r: 1.0,
            beta_f: 1.0,
            beta_m: 1.0,
            recovering: false,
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
            x_hist: [x_c0; 2],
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

    /// The output of the last step; before the first, the initial state (x_c0, the initial
    /// parameters and tank, open gates, `valid`). A step refused for a non-finite input leaves
    /// it as it was, but for `valid = false`.
    pub fn last_output(&self) -> &StepOutput {
        &self.last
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
    ///
    /// The stages, in the paper's order: [`Self::measure`] (Eqs. 4–6, 16, 23–24, the window of
    /// §4.4), [`Self::candidates`] (Eqs. 25–34 or Algorithm 2's recovery targets), the
    /// admissibility factor [`Self::admissibility`] (Eqs. 35–37), [`Self::apply`] (Eqs. 38–41,
    /// 27), the controller-side gates [`Self::gates`] (Eqs. 42, 45–46) and the gated
    /// integration of Eq. (47) with the tank update [`Self::integrate_gated`] (Eq. 43,
    /// Algorithm 1). The output carries each map's output and the gates as applied.
    pub fn step(&mut self, input: &StepInput) -> StepOutput {
        if !input_is_finite(input) {
            self.last.valid = false;
            return self.last;
        }
        let s = self.measure(input);
        let c = self.candidates(&s);
        // The velocity in the new basis, at the start of the step.
        let vb = s.q.transpose() * self.v;
        let eta = self.admissibility(&c, &vb);
        let de_param = self.apply(&c, eta, &s.q);
        let drive = self.drive(input, &s);
        let g = self.gates(&vb, &drive, de_param);
        let (w, v_next, g) = self.integrate_gated(&s, &vb, &drive, g);
        self.x_c += s.q * (self.cfg.params.sample_time * w);
        self.v = s.q * v_next;
        self.a3_prev = (v_next[2] - vb[2]) * self.inv_ts;
        self.v3_prev = v_next[2];
        self.fe_prev = s.fe;
        self.x_hist = [input.x, self.x_hist[0]];
        self.started = true;
        self.last = self.output(&s, &c, eta, &g);
        self.last
    }

    /// Basis, contact-axis signals and the vibration metric. Paper Eqs. (4)–(6), (23)–(24),
    /// (16), and STD(x_c − x) along Q_3 (§4.4).
    fn measure(&mut self, input: &StepInput) -> Signals {
        let p = &self.cfg.params;
        let q = task_basis(&input.f_d, &input.r_ee);
        let fd = input.f_d.norm();
        let fp = q.transpose() * input.f_ext;
        let f3 = fp[2];
        let fe = fd - f3;
        let dfe = if self.started { (fe - self.fe_prev) * self.inv_ts } else { 0.0 };
        let (a3, v3) = if self.cfg.mechanisms.eps_measured {
            self.measured_motion(&q, &input.x)
        } else {
            (self.a3_prev, self.v3_prev)
        };
        let eps = f3 - fd - (self.lambda_m3 * a3 + self.lambda_d3 * v3);
        let std = self.window.push(q.column(2).dot(&(self.x_c - input.x)));
        Signals { q, fd, force_mode: fd > 0.0, fp, in_contact: f3.abs() > p.f_contact, fe, dfe, eps, std }
    }

    /// The measured acceleration and velocity along Q_3 that ε reads under `eps_measured`:
    /// backward differences of the measured position over the last two samples,
    /// `ẋ_3 = (x[k] − x[k−1])/T`, `ẍ_3 = (x[k] − 2x[k−1] + x[k−2])/T²` (Eq. 16 with x in place of
    /// x_c; docs/runtime.md, "ε and its universe"). Before two samples are seen, the history
    /// holds the initial command position, where the tool starts at rest.
    fn measured_motion(&self, q: &Matrix3<f64>, x: &Vector3<f64>) -> (f64, f64) {
        let q3 = q.column(2);
        let (p0, p1, p2) = (q3.dot(x), q3.dot(&self.x_hist[0]), q3.dot(&self.x_hist[1]));
        ((p0 - 2.0 * p1 + p2) * self.inv_ts * self.inv_ts, (p0 - p1) * self.inv_ts)
    }

    /// Candidate λ_s, λ_M,3, r_MD and λ_K,3 for this step, with the variant's fixed values in
    /// place: the AAC stiffness law, the fuzzy maps in contact (Eqs. 25, 28, 29, 31–33, and
    /// Algorithm 2, line 2: λ_K,3 = 0 under a force command), or the recovery targets when the
    /// force command is released (Eqs. 48–53).
    fn candidates(&mut self, s: &Signals) -> Candidates {
        let p = self.cfg.params;
        let fixed = self.cfg.fixed;
        let mech = self.cfg.mechanisms;
        let mut c = Candidates {
            lambda_s: self.lambda_s,
            lambda_m3: self.lambda_m3,
            r_md: self.r_md,
            lambda_k3: p.lambda_k3_nom,
            recovering: false,
            maps: None,
        };
        if mech.stiffness_adaptation {
            c.lambda_k3 = self.aac_stiffness(s);
        } else if s.force_mode {
            c.lambda_k3 = 0.0;
            if s.in_contact {
                self.adapt(s, &mut c);
            }
        } else if mech.recovery {
            self.recovery_targets(&mut c);
        }
        c.lambda_s = fixed.lambda_s.unwrap_or(c.lambda_s);
        c.lambda_m3 = fixed.lambda_m3.unwrap_or(c.lambda_m3);
        c.r_md = fixed.r_md.unwrap_or(c.r_md);
        c.lambda_k3 = fixed.lambda_k3.unwrap_or(c.lambda_k3);
        c
    }

    /// The AAC baseline's stiffness: integral adaptation of λ_K,3 on the force error under a
    /// force command, reset to its initial value without one (docs/runtime.md, "AAC").
    fn aac_stiffness(&mut self, s: &Signals) -> f64 {
        let p = &self.cfg.params;
        if s.force_mode {
            self.aac_k = p.aac_stiffness.sat(self.aac_k + p.sample_time * p.aac_gain * s.fe);
            self.aac_k
        } else {
            self.aac_k = p.aac_stiffness_init;
            p.lambda_k3_nom
        }
    }

    /// The fuzzy maps' candidates, saturated. Paper Eqs. (29)/(31) for λ_s, (25)/(32) for
    /// λ_M,3 and (28)/(33) for r_MD. RQ-SFM reads κ_ε·ε (`eps_scale`; 1 is Table 1's universe
    /// as written).
    fn adapt(&self, s: &Signals, c: &mut Candidates) {
        let p = &self.cfg.params;
        let map = |m: &Option<crate::config::MapFn>, a: f64, b: f64| {
            m.as_ref().map_or(0.0, |f| finite_or_zero(f(a, b)))
        };
        let d = MapOutputs {
            d_lambda_m3: map(&self.cfg.mafm, s.fe, s.dfe),
            d_r_md: map(&self.cfg.dmrfm, s.fe, s.dfe),
            d_lambda_s: map(&self.cfg.rqsfm, p.eps_scale * s.eps, s.std),
        };
        c.lambda_s = p.lambda_s.sat(self.lambda_s + d.d_lambda_s);
        c.lambda_m3 = Range { min: c.lambda_s, max: p.lambda_m3.max }.sat(self.lambda_m3 + d.d_lambda_m3);
        c.r_md = p.r_md.sat(self.r_md + d.d_r_md);
        c.maps = Some(d);
    }

    /// Recovery towards the nominal parameters: Eqs. (49)–(53), and Eq. (48) with the gain
    /// T_s/τ_dyn capped at 1 (a direct reset at most).
    fn recovery_targets(&self, c: &mut Candidates) {
        let p = &self.cfg.params;
        let sigma = self.limits.fill(self.tank);
        let zeta = self.lambda_d3 / (2.0 * (self.lambda_m3 * self.lambda_k3.max(p.lambda_k_eps)).sqrt());
        let phi = ((p.zeta_min - zeta) / p.zeta_min).clamp(0.0, 1.0);
        let tau = if sigma > 0.0 {
            (p.tau_base * (1.0 / sigma + p.rho).ln() * (1.0 + p.gamma_d * phi)).min(p.tau_max)
        } else {
            p.tau_max
        };
        let g = (p.sample_time / tau).min(1.0);
        c.lambda_s = self.lambda_s + g * (p.lambda_s_init - self.lambda_s);
        c.lambda_m3 = self.lambda_m3 + g * (p.lambda_m3_init - self.lambda_m3);
        let lambda_d3 = self.lambda_d3 + g * (p.lambda_d3_init - self.lambda_d3);
        c.r_md = lambda_d3 / (self.r_imd * c.lambda_m3);
        c.lambda_k3 = self.lambda_k3 + g * (p.lambda_k3_nom - self.lambda_k3);
        c.recovering = true;
    }

    /// The admissibility factor η_T of Eqs. (35)–(37), plus the discrete guard that an admitted
    /// mass increase never takes more than T − T_min out of the tank.
    fn admissibility(&self, c: &Candidates, vb: &Vector3<f64>) -> f64 {
        let p = &self.cfg.params;
        let de_candidate = 0.5 * (c.lambda_m3 - self.lambda_m3) * vb[2] * vb[2];
        let mut eta = 1.0;
        if self.cfg.mechanisms.tank && de_candidate > 0.0 {
            if !c.recovering {
                eta = self.limits.eta_t(self.tank, de_candidate * self.inv_ts);
            }
            eta = eta.min(((self.tank - p.tank_min) / de_candidate).max(0.0));
        }
        eta
    }

    /// Applies the admitted updates and the new basis. Paper Eqs. (38)–(41), with Eq. (27).
    /// Returns the parametric energy ½ẋ_cᵀ(M_new − M_old)ẋ_c = T_s·P_m of Eq. (42), basis
    /// rotation included.
    fn apply(&mut self, c: &Candidates, eta: f64, q: &Matrix3<f64>) -> f64 {
        let e_old = self.storage();
        self.lambda_s += eta * (c.lambda_s - self.lambda_s);
        self.lambda_m3 += eta * (c.lambda_m3 - self.lambda_m3);
        self.r_md += eta * (c.r_md - self.r_md);
        self.lambda_d3 = self.cfg.fixed.lambda_d3.unwrap_or(self.r_md * self.r_imd * self.lambda_m3);
        self.lambda_k3 = c.lambda_k3;
        self.eig.m[2] = self.lambda_m3;
        self.eig.d[2] = self.lambda_d3;
        self.eig.k[2] = self.lambda_k3;
        self.q = *q;
        self.storage() - e_old
    }

    /// The reference error and the desired-force drive in the eigenbasis. AAC places its spring
    /// target Δ_r beyond the reference, into the surface, and has no force feed-forward.
    fn drive(&self, input: &StepInput, s: &Signals) -> Drive {
        let p = &self.cfg.params;
        let aac = self.cfg.mechanisms.stiffness_adaptation;
        let c_f = if aac { 0.0 } else { 1.0 };
        let x_r = if aac && s.force_mode { input.x_r - p.aac_ref_offset * s.q.column(2) } else { input.x_r };
        Drive { e: s.q.transpose() * (x_r - self.x_c), fd_b: Vector3::new(0.0, 0.0, c_f * s.fd) }
    }

    /// Controller-side gates from the powers at the start of the step, Eqs. (42), (45)–(46),
    /// and the tank-side α and β_m of Eqs. (44)–(45).
    fn gates(&self, vb: &Vector3<f64>, d: &Drive, de_param: f64) -> Gates {
        let (mut g_r, mut g_f) = (1.0, 1.0);
        let tank = self.tank;
        if self.cfg.mechanisms.tank {
            let p_r = (self.eig.k.component_mul(vb)).dot(&d.e);
            let p_f = -vb.dot(&d.fd_b);
            g_r = self.limits.beta_prime(tank, p_r);
            g_f = self.limits.beta_prime(tank, p_f);
        }
        Gates { g_r, g_f, alpha: self.limits.alpha(tank), beta_m: self.limits.beta(tank, de_param), de_param }
    }

    /// Integrates Eq. (47) per eigen-axis and updates the tank (Eq. 43, Algorithm 1). If the
    /// tank-side bookkeeping would take the tank below T_min, the gate of every term that drew
    /// energy is closed and the step integrated again (at most twice more). Returns the mean
    /// and end-of-step velocities in the eigenbasis and the gates as integrated.
    fn integrate_gated(
        &mut self,
        s: &Signals,
        vb: &Vector3<f64>,
        d: &Drive,
        mut g: Gates,
    ) -> (Vector3<f64>, Vector3<f64>, Gates) {
        let p = &self.cfg.params;
        let (ts, tank_on, tank_before) = (p.sample_time, self.cfg.mechanisms.tank, self.tank);
        let mut w = Vector3::zeros();
        let mut v_next = Vector3::zeros();
        let mut tank_energy = 0.0;
        for _ in 0..3 {
            for i in 0..3 {
                let axis = AxisParams { m: self.eig.m[i], d: self.eig.d[i], k: g.g_r * self.eig.k[i] };
                let a = integrate_axis(axis, vb[i], s.fp[i], d.e[i], g.g_f * d.fd_b[i], ts);
                w[i] = a.w;
                v_next[i] = a.v_next;
            }
            let p_d = self.eig.d.component_mul(&w).dot(&w);
            let p_r: f64 = (0..3).map(|i| self.eig.k[i] * w[i] * (d.e[i] - 0.5 * ts * w[i])).sum();
            let p_f = -w.dot(&d.fd_b);
            tank_energy =
                ts * tank_rate(g.alpha, p_d, [g.g_r, g.g_f, 0.0], [p_r, p_f, 0.0]) - g.beta_m * g.de_param;
            if !tank_on || tank_before + tank_energy >= p.tank_min {
                break;
            }
            let (r_open, f_open) = (g.g_r * p_r > 0.0, g.g_f * p_f > 0.0);
            if !r_open && !f_open {
                break;
            }
            if r_open {
                g.g_r = 0.0;
            }
            if f_open {
                g.g_f = 0.0;
            }
        }
        if tank_on {
            self.tank = self.limits.update(tank_before, tank_energy);
        }
        (w, v_next, g)
    }

    /// The step's output from the applied state, the candidates and the gates.
    fn output(&self, s: &Signals, c: &Candidates, eta: f64, g: &Gates) -> StepOutput {
        let d = c.maps.unwrap_or_default();
        StepOutput {
            x_c: self.x_c,
            lambda_m3: self.lambda_m3,
            lambda_d3: self.lambda_d3,
            lambda_k3: self.lambda_k3,
            r_md: self.r_md,
            lambda_s: self.lambda_s,
            tank: self.tank,
            eta_t: eta,
            eps: s.eps,
            std: s.std,
            f_e: s.fe,
            dfe: s.dfe,
            in_contact: s.in_contact,
            valid: true,
            d_lambda_m3: d.d_lambda_m3,
            d_r_md: d.d_r_md,
            d_lambda_s: d.d_lambda_s,
            maps_ran: c.maps.is_some(),
            beta_r: g.g_r,
            beta_f: g.g_f,
            beta_m: g.beta_m,
            recovering: c.recovering,
        }
    }
}

/// True when every component of the input is finite.
fn input_is_finite(input: &StepInput) -> bool {
    input
        .f_ext
        .iter()
        .chain(input.x.iter())
        .chain(input.f_d.iter())
        .chain(input.x_r.iter())
        .chain(input.r_ee.iter())
        .all(|v| v.is_finite())
}

/// What one step measures: the basis and the contact-axis signals.
#[derive(Debug, Clone, Copy)]
struct Signals {
    /// Task basis Q (Eqs. 4–5).
    q: Matrix3<f64>,
    /// ‖F_d‖ = f_d (Eq. 6).
    fd: f64,
    /// A force is commanded (f_d > 0).
    force_mode: bool,
    /// F'_ext = Qᵀ F_ext (Eq. 6).
    fp: Vector3<f64>,
    /// |f'_ext,3| > F_contact.
    in_contact: bool,
    /// f_e (Eq. 23).
    fe: f64,
    /// Δf_e (Eq. 24).
    dfe: f64,
    /// ε (Eq. 16).
    eps: f64,
    /// STD(x_c − x) (§4.4).
    std: f64,
}

/// Candidate parameters before admissibility (the starred values of Eqs. 31–33).
#[derive(Debug, Clone, Copy)]
struct Candidates {
    lambda_s: f64,
    lambda_m3: f64,
    r_md: f64,
    lambda_k3: f64,
    /// The candidates are recovery targets (Algorithm 2), not map outputs.
    recovering: bool,
    /// The maps' outputs, when they ran.
    maps: Option<MapOutputs>,
}

/// The three maps' outputs of one step (Eqs. 25, 28, 29), non-finite values read as 0.
#[derive(Debug, Clone, Copy, Default)]
struct MapOutputs {
    d_lambda_m3: f64,
    d_r_md: f64,
    d_lambda_s: f64,
}

/// The reference error e = Qᵀ(x_r − x_c) and the force drive f_d Q_3 in the eigenbasis.
#[derive(Debug, Clone, Copy)]
struct Drive {
    e: Vector3<f64>,
    fd_b: Vector3<f64>,
}

/// The tank gates of one step: controller-side β'_r and β'_f (Eq. 46), α (Eq. 44), β_m
/// (Eq. 45) and the parametric energy T_s·P_m they act on.
#[derive(Debug, Clone, Copy)]
struct Gates {
    g_r: f64,
    g_f: f64,
    alpha: f64,
    beta_m: f64,
    de_param: f64,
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
    fn output_reports_map_outputs_gates_and_recovery() {
        let mut cfg = config("faac");
        cfg.mafm = Some(std::sync::Arc::new(|_, _| 0.25));
        cfg.dmrfm = Some(std::sync::Arc::new(|_, _| -1.5));
        cfg.rqsfm = None;
        let mut c = Controller::new(cfg, Vector3::zeros(), Matrix3::identity());
        // In contact under a force command: the maps run and their outputs are reported.
        let o = c.step(&input(Vector3::new(0.0, 0.0, 10.0), 20.0));
        assert!(o.maps_ran && !o.recovering);
        assert_eq!((o.d_lambda_m3, o.d_r_md, o.d_lambda_s), (0.25, -1.5, 0.0));
        // Force command, no contact: no map runs.
        let o = c.step(&input(Vector3::zeros(), 20.0));
        assert!(!o.maps_ran);
        assert_eq!((o.d_lambda_m3, o.d_r_md), (0.0, 0.0));
        // Released: recovery sets the candidates.
        let o = c.step(&input(Vector3::zeros(), 0.0));
        assert!(o.recovering && !o.maps_ran);
        // No recovery variant: never recovering.
        let mut n = Controller::new(config("faac_no_recovery"), Vector3::zeros(), Matrix3::identity());
        assert!(!n.step(&input(Vector3::zeros(), 0.0)).recovering);
    }

    #[test]
    fn an_empty_tank_closes_the_force_gate_eq_46() {
        // Out of contact under a force command, the drive f_d accelerates the command into the
        // surface, drawing P_f > 0 from the tank; with the tank at T_min that gate closes.
        let mut c = Controller::new(config("faac"), Vector3::zeros(), Matrix3::identity());
        c.tank = 0.2;
        let mut closed = false;
        for _ in 0..20 {
            let o = c.step(&input(Vector3::zeros(), 20.0));
            assert!(o.beta_r >= 0.0 && o.beta_r <= 1.0 && o.beta_f >= 0.0 && o.beta_f <= 1.0);
            closed |= o.beta_f < 1.0;
        }
        assert!(closed, "the force gate never closed at T_min");
        // With the tank off the gates stay open.
        let mut c = Controller::new(config("faac_no_tank"), Vector3::zeros(), Matrix3::identity());
        let o = c.step(&input(Vector3::zeros(), 20.0));
        assert_eq!((o.beta_r, o.beta_f, o.beta_m), (1.0, 1.0, 1.0));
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
    fn aac_adapts_stiffness_by_its_law() {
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
