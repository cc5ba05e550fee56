//! The plant of the simulations: the reduced-order inner position loop (paper §4.2.1, Eqs.
//! 17–22, Table 2), a unilateral contact plane, and the sensing chain of §4.8 (Cases A–C).
//! [`Plant`] (in `plant/robot.rs`) composes them into the one plant the simulation and the
//! virtual robot step: the paper's by default, or a UR-like one with command latency,
//! set-point speed and acceleration limits and a compliant arm (docs/runtime.md, "Plant").

mod robot;

use nalgebra::Vector3;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot::RateLimiter;
pub use robot::{ArmParams, Plant, PlantError, PlantParams, RateLimits, MAX_SUBSTEPS, SUBSTEP_ANGLE};

/// Physical parameters of the reduced-order inner loop (§4.2.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InnerLoopParams {
    /// Equivalent inertia J (kg·m²).
    pub inertia: f64,
    /// Viscous coefficient B (N·m·s).
    pub viscous: f64,
    /// Closed-loop natural frequency ω_n (rad/s).
    pub omega_n: f64,
    /// Closed-loop damping ratio ζ.
    pub zeta: f64,
}

impl InnerLoopParams {
    /// The paper's values: J = 1, B = 10, ω_n = 2π·166 Hz, ζ = 1 (§4.2.1).
    pub fn paper() -> Self {
        InnerLoopParams {
            inertia: 1.0,
            viscous: 10.0,
            omega_n: 2.0 * std::f64::consts::PI * 166.0,
            zeta: 1.0,
        }
    }

    /// PD gains `k_P = ω_n² J`, `k_D = 2ζω_n J − B` (§4.2.1).
    pub fn gains(&self) -> (f64, f64) {
        (
            self.omega_n * self.omega_n * self.inertia,
            2.0 * self.zeta * self.omega_n * self.inertia - self.viscous,
        )
    }
}

/// Coefficients of Eq. (21): `x[t] = Σ α_i x_c[t−i] − Σ β_j x[t−j]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InnerLoopCoefficients {
    /// α_0, α_1, α_2.
    pub alpha: [f64; 3],
    /// β_1, β_2.
    pub beta: [f64; 2],
}

/// Computes α, β from J, B, k_P, k_D and T_s. Paper Table 2 (A_pos … F_pos), Eq. (21).
pub fn inner_loop_coefficients(p: &InnerLoopParams, ts: f64) -> InnerLoopCoefficients {
    let (kp, kd) = p.gains();
    let (j, b) = (p.inertia, p.viscous);
    let t2 = ts * ts;
    let a_pos = 4.0 * j + kp * t2 - 2.0 * ts * (b + kd);
    let b_pos = 2.0 * kp * t2 - 8.0 * j;
    let c_pos = 4.0 * j + kp * t2 + 2.0 * ts * (b + kd);
    let d_pos = kp * t2 - 2.0 * ts * kd;
    let e_pos = 2.0 * kp * t2;
    let f_pos = kp * t2 + 2.0 * ts * kd;
    InnerLoopCoefficients {
        alpha: [f_pos / c_pos, e_pos / c_pos, d_pos / c_pos],
        beta: [b_pos / c_pos, a_pos / c_pos],
    }
}

/// Coefficients of Eq. (22): `x_c[t] = Σ γ_i A[t−i] − Σ δ_j x_c[t−j]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdmittanceCoefficients {
    /// γ_0, γ_1, γ_2.
    pub gamma: [f64; 3],
    /// δ_1, δ_2.
    pub delta: [f64; 2],
}

/// Tustin coefficients of `m ẍ + d ẋ + k x = A`. Paper Table 2 (u_Ad, v_Ad, w_Ad), Eq. (22).
pub fn admittance_coefficients(m: f64, d: f64, k: f64, ts: f64) -> AdmittanceCoefficients {
    let t2 = ts * ts;
    let u = 4.0 * m - 2.0 * d * ts + k * t2;
    let v = 2.0 * k * t2 - 8.0 * m;
    let w = 4.0 * m + 2.0 * d * ts + k * t2;
    AdmittanceCoefficients { gamma: [t2 / w, 2.0 * t2 / w, t2 / w], delta: [v / w, u / w] }
}

/// The inner position loop, Eq. (21) on each translational axis, with an optional pure delay of
/// `delay` samples on the command and optional limits on the speed and acceleration of the
/// delayed set-point it tracks (order: delay, limits, Eq. 21).
#[derive(Debug, Clone)]
pub struct InnerLoop {
    c: InnerLoopCoefficients,
    xc: [Vector3<f64>; 3],
    x: [Vector3<f64>; 2],
    delay: Vec<Vector3<f64>>,
    head: usize,
    limiter: Option<RateLimiter>,
}

impl InnerLoop {
    /// At rest at `x0`; the delay line (allocated here, once) holds `x0`.
    pub fn new(c: InnerLoopCoefficients, x0: Vector3<f64>, delay: usize) -> Self {
        InnerLoop { c, xc: [x0; 3], x: [x0; 2], delay: vec![x0; delay], head: 0, limiter: None }
    }

    /// [`InnerLoop::new`] whose delayed set-point moves within `limits` (`None`: unlimited),
    /// stepped every `ts` seconds.
    pub fn limited(
        c: InnerLoopCoefficients,
        x0: Vector3<f64>,
        delay: usize,
        limits: Option<RateLimits>,
        ts: f64,
    ) -> Self {
        InnerLoop { limiter: limits.map(|l| RateLimiter::new(l, x0, ts)), ..InnerLoop::new(c, x0, delay) }
    }

    /// Current position x[t−1] (the last output).
    pub fn position(&self) -> Vector3<f64> {
        self.x[0]
    }

    /// Feeds the command x_c[t] and returns x[t]. Paper Eq. (21).
    pub fn step(&mut self, x_c: Vector3<f64>) -> Vector3<f64> {
        let cmd = if self.delay.is_empty() {
            x_c
        } else {
            let out = self.delay[self.head];
            self.delay[self.head] = x_c;
            self.head = (self.head + 1) % self.delay.len();
            out
        };
        let cmd = self.limiter.as_mut().map_or(cmd, |l| l.step(cmd));
        self.xc = [cmd, self.xc[0], self.xc[1]];
        let a = self.c.alpha;
        let b = self.c.beta;
        let x =
            a[0] * self.xc[0] + a[1] * self.xc[1] + a[2] * self.xc[2] - b[0] * self.x[0] - b[1] * self.x[1];
        self.x = [x, self.x[0]];
        x
    }
}

/// A height and stiffness profile along one tangential direction of a [`Plane`]: piecewise
/// linear between knots `(s, height, stiffness factor)`, `s = (x − point)·tangent`, held constant
/// beyond the first and last knot. Heights raise the surface along its normal.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceProfile {
    /// Unit tangent along which `s` is measured.
    pub tangent: Vector3<f64>,
    /// Knots `(s m, height m, stiffness factor)`, sorted by `s`, at least one.
    pub knots: Vec<(f64, f64, f64)>,
}

impl SurfaceProfile {
    /// Height (m) and stiffness factor at arc length `s`; NaN for a NaN `s` (a diverged
    /// position), so that the contact force is NaN and the run is marked diverged.
    pub fn at(&self, s: f64) -> (f64, f64) {
        let k = &self.knots;
        let Some(&(s0, h0, f0)) = k.first() else {
            return (0.0, 1.0);
        };
        if s.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        if s <= s0 {
            return (h0, f0);
        }
        let i = k.partition_point(|&(si, _, _)| si <= s);
        if i >= k.len() {
            let (_, h, f) = k[k.len() - 1];
            return (h, f);
        }
        let ((sa, ha, fa), (sb, hb, fb)) = (k[i - 1], k[i]);
        let u = if sb > sa { (s - sa) / (sb - sa) } else { 1.0 };
        (ha + u * (hb - ha), fa + u * (fb - fa))
    }
}

/// A contact surface: the half-space behind `point` along `-normal`, raised by an optional
/// height profile, is solid. Without a profile it is a flat plane of uniform stiffness.
#[derive(Debug, Clone, PartialEq)]
pub struct Plane {
    /// A point on the surface.
    pub point: Vector3<f64>,
    /// Unit normal pointing out of the surface.
    pub normal: Vector3<f64>,
    /// Contact stiffness k_e (N/m).
    pub stiffness: f64,
    /// Contact damping c_e (N·s/m), may be 0.
    pub damping: f64,
    /// Height and stiffness profile; `None` is flat and uniform. The contact force stays along
    /// `normal` (the profile's slopes are taken as small).
    pub profile: Option<SurfaceProfile>,
}

impl Plane {
    /// The surface's height (m, along `normal`) and stiffness factor under position `x`: the
    /// profile at `s = (x − point)·tangent`, or (0, 1) without a profile.
    pub fn profile_at(&self, x: &Vector3<f64>) -> (f64, f64) {
        self.profile.as_ref().map_or((0.0, 1.0), |p| p.at((x - self.point).dot(&p.tangent)))
    }

    /// The stiffest the surface gets anywhere (N/m): k_e times the profile's largest factor.
    pub fn max_stiffness(&self) -> f64 {
        let factor = self
            .profile
            .as_ref()
            .map_or(1.0, |p| p.knots.iter().map(|&(_, _, f)| f).fold(f64::NEG_INFINITY, f64::max));
        // A profile without knots reads factor 1 everywhere (`SurfaceProfile::at`).
        self.stiffness * if factor.is_finite() { factor } else { 1.0 }
    }

    /// Force the surface exerts on the tool at position `x` moving with velocity `xdot`:
    /// `max(0, k_e(s) δ − c_e ẋ·n)·n` for penetration `δ = (p − x)·n + h(s) > 0`, zero otherwise
    /// (`h = 0`, `k_e(s) = k_e` without a profile).
    /// Unilateral: it pushes, never pulls (Eq. 18 restricted to contact).
    pub fn force(&self, x: &Vector3<f64>, xdot: &Vector3<f64>) -> Vector3<f64> {
        let (height, factor) = self.profile_at(x);
        let depth = (self.point - x).dot(&self.normal) + height;
        if depth <= 0.0 {
            return Vector3::zeros();
        }
        (factor * self.stiffness * depth - self.damping * xdot.dot(&self.normal)).max(0.0) * self.normal
    }
}

/// Sensing conditions of §4.8, Table 8.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensingCase {
    /// Case A: ideal force feedback.
    Ideal,
    /// Case B: additive noise.
    Noisy,
    /// Case C: Case B followed by a first-order low-pass.
    Filtered,
    /// A measured sensor (not in the paper; docs/study.md): white Gaussian noise of σ
    /// [`SensorParams::sigma`] per axis, plus optional band-limited noise
    /// ([`SensorParams::band_sigma`], [`SensorParams::band_hz`]), then optionally the first-order
    /// low-pass at [`SensorParams::cutoff_hz`] ([`SensorParams::lowpass`]).
    Measured,
}

/// Sensor parameters (§4.8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorParams {
    /// Noise amplitude a: every axis gets independent noise uniform on [−a, a] (N).
    pub noise_amplitude: f64,
    /// Low-pass cut-off f_c (Hz).
    pub cutoff_hz: f64,
    /// Measured case: white Gaussian noise σ per axis (N).
    pub sigma: f64,
    /// Measured case: standard deviation of the band-limited noise per axis (N); 0 for none.
    pub band_sigma: f64,
    /// Measured case: bandwidth of the band-limited noise (Hz): white Gaussian noise through a
    /// first-order low-pass at this corner, scaled to `band_sigma` in steady state.
    pub band_hz: f64,
    /// Measured case: the first-order low-pass at `cutoff_hz` follows the noise.
    pub lowpass: bool,
}

impl SensorParams {
    /// The paper's "2 N magnitude" (read as uniform on ±2 N per axis) and 50 Hz cut-off (§4.8).
    /// The measured-case fields are zero (Cases A–C do not read them).
    pub fn paper() -> Self {
        SensorParams {
            noise_amplitude: 2.0,
            cutoff_hz: 50.0,
            sigma: 0.0,
            band_sigma: 0.0,
            band_hz: 0.0,
            lowpass: false,
        }
    }

    /// A measured sensor: Gaussian σ per axis (N), optional band-limited noise `(σ N, corner
    /// Hz)`, optional low-pass cut-off (Hz). The uniform amplitude is zero.
    pub fn measured(sigma: f64, band: Option<(f64, f64)>, lowpass_hz: Option<f64>) -> Self {
        let (band_sigma, band_hz) = band.unwrap_or((0.0, 0.0));
        SensorParams {
            noise_amplitude: 0.0,
            cutoff_hz: lowpass_hz.unwrap_or(0.0),
            sigma,
            band_sigma,
            band_hz,
            lowpass: lowpass_hz.is_some(),
        }
    }
}

/// The sensing chain. Case C's filter is `y[k] = y[k−1] + a (u[k] − y[k−1])` with
/// `a = 1 − exp(−2π f_c T_s)`, the exact (pole-matched) discretisation of `1/(1 + s/(2π f_c))`
/// for a sample-and-hold input; at 50 Hz and 2 ms, a = 0.4665.
#[derive(Debug, Clone)]
pub struct Sensor {
    case: SensingCase,
    amplitude: f64,
    a: f64,
    y: Vector3<f64>,
    primed: bool,
    rng: ChaCha8Rng,
    measured: MeasuredNoise,
}

/// The measured case's noise state: σ, the band-limited AR(1) `b[k] = ρ b[k−1] + σ_b √(1−ρ²) n[k]`
/// with `ρ = exp(−2π f_b T_s)` (stationary standard deviation σ_b), and whether to filter.
#[derive(Debug, Clone, Copy)]
struct MeasuredNoise {
    sigma: f64,
    band_sigma: f64,
    rho: f64,
    band: Vector3<f64>,
    lowpass: bool,
}

impl Sensor {
    /// A seeded sensor: the same seed gives the same noise, bit for bit.
    pub fn new(case: SensingCase, p: SensorParams, ts: f64, seed: u64) -> Self {
        let a = 1.0 - (-2.0 * std::f64::consts::PI * p.cutoff_hz * ts).exp();
        Sensor {
            case,
            amplitude: p.noise_amplitude,
            a,
            y: Vector3::zeros(),
            primed: false,
            rng: ChaCha8Rng::seed_from_u64(seed),
            measured: MeasuredNoise {
                sigma: p.sigma,
                band_sigma: p.band_sigma,
                rho: (-2.0 * std::f64::consts::PI * p.band_hz * ts).exp(),
                band: Vector3::zeros(),
                lowpass: p.lowpass,
            },
        }
    }

    /// One standard normal sample (Box–Muller on two uniforms of the seeded generator).
    fn normal(&mut self) -> f64 {
        let u1: f64 = self.rng.gen();
        let u2: f64 = self.rng.gen();
        (-2.0 * (1.0 - u1).ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    /// The measured case: white plus band-limited Gaussian noise, then the optional low-pass.
    fn measure_measured(&mut self, f: &Vector3<f64>) -> Vector3<f64> {
        let m = self.measured;
        let white = Vector3::from_fn(|_, _| m.sigma * self.normal());
        let gain = m.band_sigma * (1.0 - m.rho * m.rho).sqrt();
        let drive = Vector3::from_fn(|_, _| if m.band_sigma > 0.0 { gain * self.normal() } else { 0.0 });
        self.measured.band = m.rho * m.band + drive;
        let noisy = f + white + self.measured.band;
        if !m.lowpass {
            return noisy;
        }
        self.filter(noisy)
    }

    /// The first-order low-pass `y[k] = y[k−1] + a (u[k] − y[k−1])`, primed by its first input.
    fn filter(&mut self, u: Vector3<f64>) -> Vector3<f64> {
        if !self.primed {
            self.y = u;
            self.primed = true;
        } else {
            self.y += self.a * (u - self.y);
        }
        self.y
    }

    /// The filter coefficient a.
    pub fn filter_coefficient(&self) -> f64 {
        self.a
    }

    /// Measures the true force.
    pub fn measure(&mut self, f: &Vector3<f64>) -> Vector3<f64> {
        if self.case == SensingCase::Ideal {
            return *f;
        }
        if self.case == SensingCase::Measured {
            return self.measure_measured(f);
        }
        let amp = self.amplitude;
        let noisy = if amp > 0.0 { f + Vector3::from_fn(|_, _| self.rng.gen_range(-amp..=amp)) } else { *f };
        if self.case == SensingCase::Noisy {
            return noisy;
        }
        self.filter(noisy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table2_coefficients_match_the_derivation() {
        let c = inner_loop_coefficients(&InnerLoopParams::paper(), 0.002);
        let want_a = [0.7580, 0.5213, -0.2367];
        for (g, w) in c.alpha.iter().zip(want_a) {
            assert!((g - w).abs() < 5e-5, "{g} vs {w}");
        }
        assert!((c.beta[0] - 0.04210).abs() < 5e-6, "{}", c.beta[0]);
        assert!((c.beta[1] - 0.000443).abs() < 5e-7, "{}", c.beta[1]);
        let (kp, kd) = InnerLoopParams::paper().gains();
        assert!((kp - 1.0879e6).abs() < 1e2);
        assert!((kd - 2076.018).abs() < 1e-3);
        // Unity DC gain: Σα = 1 + Σβ.
        assert!((c.alpha.iter().sum::<f64>() - 1.0 - c.beta[0] - c.beta[1]).abs() < 1e-12);
    }

    #[test]
    fn admittance_coefficients_hand_computed() {
        // m = 1, d = 1000, k = 5000, T = 2 ms: u = 4 − 4 + 0.02 = 0.02, v = 0.04 − 8, w = 8.02.
        let a = admittance_coefficients(1.0, 1000.0, 5000.0, 0.002);
        assert!((a.gamma[0] - 4e-6 / 8.02).abs() < 1e-18);
        assert!((a.gamma[1] - 8e-6 / 8.02).abs() < 1e-18);
        assert!((a.delta[0] - (-7.96 / 8.02)).abs() < 1e-14);
        assert!((a.delta[1] - 0.02 / 8.02).abs() < 1e-14);
        // Steady-state gain 1/k.
        let g = a.gamma.iter().sum::<f64>() / (1.0 + a.delta[0] + a.delta[1]);
        assert!((g - 1.0 / 5000.0).abs() < 1e-15);
    }

    #[test]
    fn inner_loop_tracks_a_step_and_delay_shifts_it() {
        let c = inner_loop_coefficients(&InnerLoopParams::paper(), 0.002);
        let mut p = InnerLoop::new(c, Vector3::zeros(), 0);
        let mut d = InnerLoop::new(c, Vector3::zeros(), 2);
        let step = Vector3::new(1e-3, 0.0, 0.0);
        let mut xs = Vec::new();
        let mut ds = Vec::new();
        for _ in 0..50 {
            xs.push(p.step(step));
            ds.push(d.step(step));
        }
        assert!((xs[0].x - 0.7580e-3).abs() < 1e-7, "direct feed-through α0");
        assert!((xs[49] - step).norm() < 1e-12);
        assert_eq!(ds[0], Vector3::zeros());
        assert_eq!(ds[1], Vector3::zeros());
        assert_eq!(ds[2], xs[0]);
    }

    #[test]
    fn plane_is_unilateral() {
        let pl = Plane {
            point: Vector3::zeros(),
            normal: Vector3::z(),
            stiffness: 1e4,
            damping: 50.0,
            profile: None,
        };
        assert_eq!(pl.force(&Vector3::new(0.0, 0.0, 1e-3), &Vector3::zeros()), Vector3::zeros());
        let f = pl.force(&Vector3::new(0.3, 0.0, -1e-3), &Vector3::zeros());
        assert!((f - Vector3::new(0.0, 0.0, 10.0)).norm() < 1e-12);
        // Leaving fast: the damper would pull; the contact force is clipped at zero.
        assert_eq!(pl.force(&Vector3::new(0.0, 0.0, -1e-3), &Vector3::new(0.0, 0.0, 1.0)), Vector3::zeros());
        // A profile raising the surface by 1 mm and doubling k_e at s = 0.2 m (mid-way between knots).
        let prof = SurfaceProfile { tangent: Vector3::x(), knots: vec![(0.1, 0.0, 1.0), (0.3, 2e-3, 3.0)] };
        let pl = Plane { profile: Some(prof), damping: 0.0, ..pl };
        let f = pl.force(&Vector3::new(0.2, 0.0, 0.0), &Vector3::zeros());
        assert!((f.z - 2e4 * 1e-3).abs() < 1e-9, "{f}");
        assert_eq!(pl.force(&Vector3::new(0.0, 0.0, 1e-4), &Vector3::zeros()), Vector3::zeros());
        let f = pl.force(&Vector3::new(9.0, 0.0, 0.0), &Vector3::zeros());
        assert!((f.z - 3e4 * 2e-3).abs() < 1e-9, "held beyond the last knot: {f}");
        // A diverged position (NaN) is no panic (the profile lookup used to index knot −1): the
        // surface under it is NaN, the force pushes nothing, and the NaN state marks the run
        // diverged (study::metrics).
        assert!(pl.profile.as_ref().is_some_and(|p| p.at(f64::NAN).0.is_nan()));
        let f = pl.force(&Vector3::new(f64::NAN, 0.0, 0.0), &Vector3::zeros());
        assert!(f.z.is_nan() || f.z <= 0.0, "{f}");
    }

    #[test]
    fn sensing_chain_cases() {
        let f = Vector3::new(1.0, 2.0, 20.0);
        let mut a = Sensor::new(SensingCase::Ideal, SensorParams::paper(), 0.002, 1);
        assert_eq!(a.measure(&f), f);
        let mut b = Sensor::new(SensingCase::Noisy, SensorParams::paper(), 0.002, 1);
        let mut b2 = Sensor::new(SensingCase::Noisy, SensorParams::paper(), 0.002, 1);
        let mut max_dev: f64 = 0.0;
        let mut sum = 0.0;
        for _ in 0..20000 {
            let m = b.measure(&f);
            assert_eq!(m, b2.measure(&f), "same seed, same noise");
            max_dev = max_dev.max((m - f).amax());
            sum += m.z - f.z;
        }
        assert!(max_dev <= 2.0 && max_dev > 1.99);
        assert!((sum / 20000.0).abs() < 0.05);
        let mut c = Sensor::new(
            SensingCase::Filtered,
            SensorParams { noise_amplitude: 0.0, ..SensorParams::paper() },
            0.002,
            1,
        );
        assert!((c.filter_coefficient() - 0.46651).abs() < 1e-4);
        c.measure(&Vector3::zeros());
        let y = c.measure(&f);
        assert!((y - c.filter_coefficient() * f).norm() < 1e-12);
    }

    #[test]
    fn measured_sensor_statistics_and_seed() {
        let f = Vector3::new(0.0, 0.0, 20.0);
        let stats = |p: SensorParams, seed: u64| {
            let mut s = Sensor::new(SensingCase::Measured, p, 0.002, seed);
            let v: Vec<f64> = (0..40000).map(|_| s.measure(&f).z - 20.0).collect();
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64;
            // Lag-1 autocorrelation: ~0 for white noise, ρ-like for band-limited noise.
            let r1 =
                v.windows(2).map(|w| (w[0] - mean) * (w[1] - mean)).sum::<f64>() / (var * v.len() as f64);
            (mean, var.sqrt(), r1, v[..5].to_vec())
        };
        let (m, sd, r1, head) = stats(SensorParams::measured(0.2, None, None), 3);
        assert!(m.abs() < 0.01 && (sd - 0.2).abs() < 0.01 && r1.abs() < 0.03, "{m} {sd} {r1}");
        assert_eq!(head, stats(SensorParams::measured(0.2, None, None), 3).3, "same seed, same noise");
        assert_ne!(head, stats(SensorParams::measured(0.2, None, None), 4).3);
        // Band-limited only: σ_b in steady state, strongly correlated from sample to sample.
        let (_, sd, r1, _) = stats(SensorParams::measured(0.0, Some((0.3, 10.0)), None), 5);
        assert!((sd - 0.3).abs() < 0.05 && r1 > 0.8, "{sd} {r1}");
        // The low-pass reduces white noise: σ·√(a/(2 − a)) for the first-order filter.
        let (_, sd, _, _) = stats(SensorParams::measured(0.2, None, Some(20.0)), 6);
        let a = 1.0 - (-2.0 * std::f64::consts::PI * 20.0 * 0.002).exp();
        assert!((sd - 0.2 * (a / (2.0 - a)).sqrt()).abs() < 0.01, "{sd}");
    }

    /// §3.1 with the paper's own discretisation (Eq. 22): the steady-state force error of the
    /// Tustin admittance filter against a linear spring is −A k_d/(k_d + k_e), Eq. (13).
    #[test]
    fn tustin_admittance_steady_state_eq_13() {
        for (k_d, k_e) in [(5000.0, 10000.0), (1000.0, 1e5)] {
            let c = admittance_coefficients(1.0, 1000.0, k_d, 0.002);
            let (f_d, mut xc, mut a) = (20.0, [0.0f64; 3], [0.0f64; 3]);
            for _ in 0..20000 {
                // Eq. (20) with x_d = 0 and Eq. (7), the force of the previous command.
                let a_t = -k_e * xc[0] - f_d;
                a = [a_t, a[0], a[1]];
                let x = c.gamma[0] * a[0] + c.gamma[1] * a[1] + c.gamma[2] * a[2]
                    - c.delta[0] * xc[0]
                    - c.delta[1] * xc[1];
                xc = [x, xc[0], xc[1]];
            }
            let err = -k_e * xc[0] - f_d; // f_ext,ss − A, Eqs. (7), (12)
            let want = -f_d * k_d / (k_d + k_e);
            assert!((err - want).abs() < 1e-9, "{err} vs {want}");
        }
    }
}
