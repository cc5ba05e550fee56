//! The plant as one stepped object, [`Plant`]: the inner position loop ([`super::InnerLoop`]:
//! command latency, set-point limits, Eq. 21), optionally a compliant arm between the loop and
//! the tool, and the contact surface ([`super::Plane`]).
//!
//! With [`PlantParams::paper`] (no latency, no limits, a rigid arm) it is the paper's plant of
//! §4.2.1 and Table 2, bit for bit what the simulation stepped before this type existed: the
//! tool is where Eq. (21) puts it, its velocity is the backward difference over one sample, and
//! the contact force is the plane's at that position and velocity.
//!
//! With an [`ArmParams`] the tool is a mass `m_t` hung on a spring `k_a` and damper
//! `c_a = 2 ζ_a √(k_a m_t)` from the position `x_m` the loop reaches, per axis:
//!
//! ```text
//! m_t ẍ = k_a (x_m − x) + c_a (ẋ_m − ẋ) + F_contact(x, ẋ)
//! ```
//!
//! so that a contact force deflects the tool by about `F/k_a` away from where the loop put it,
//! and the contact sees the series stiffness of arm and surface. The loop itself is a position
//! source: the reaction of the arm spring does not act back on Eq. (21) (our assumption: a UR's
//! joint servos hold their position against the 10–100 N of polishing, and the compliance that a
//! contact feels is the structure's and the tool's, lumped in `k_a`). Over each control period `x_m` moves linearly
//! from its last to its new value, and the tool is integrated by semi-implicit Euler in
//! [`Plant::substeps`] equal substeps (the count is chosen in [`substeps_for`]).
//!
//! Everything is allocated at construction; a step allocates nothing.

use nalgebra::Vector3;

use super::{inner_loop_coefficients, InnerLoop, InnerLoopParams, Plane};

/// Limits on the motion of the set-point the inner loop tracks, on the norm of its velocity and
/// acceleration (Cartesian, at the tool centre point).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateLimits {
    /// Largest set-point speed ‖u̇‖ (m/s).
    pub speed: f64,
    /// Largest set-point acceleration ‖ü‖ (m/s²).
    pub accel: f64,
}

/// A second-order rate limiter on the delayed command: the set-point `u` follows it with
/// ‖u̇‖ ≤ speed and ‖Δu̇‖ ≤ accel·T per sample. It is transparent while the command itself stays
/// within the limits (it then lands on the command every sample), and it brakes ahead of a
/// command that jumped, so that it stops on it instead of overshooting: the velocity it asks for
/// is the command's own velocity plus a correction of the remaining lag, capped at the speed
/// from which steps shrinking by accel·T per sample stop within that lag.
#[derive(Debug, Clone)]
pub(crate) struct RateLimiter {
    lim: RateLimits,
    ts: f64,
    u: Vector3<f64>,
    v: Vector3<f64>,
    target_prev: Vector3<f64>,
}

/// `v` scaled down to norm `max` if it is longer.
fn clamp_norm(v: Vector3<f64>, max: f64) -> Vector3<f64> {
    let n = v.norm();
    if n > max {
        v * (max / n)
    } else {
        v
    }
}

impl RateLimiter {
    /// At rest at `x0`, stepped every `ts` seconds.
    pub(crate) fn new(lim: RateLimits, x0: Vector3<f64>, ts: f64) -> Self {
        RateLimiter { lim, ts, u: x0, v: Vector3::zeros(), target_prev: x0 }
    }

    /// The set-point after one sample towards `target`.
    pub(crate) fn step(&mut self, target: Vector3<f64>) -> Vector3<f64> {
        let ts = self.ts;
        let a_t = self.lim.accel * ts;
        let v_target = (target - self.target_prev) / ts;
        let lag = self.target_prev - self.u;
        self.target_prev = target;
        let d = lag.norm();
        // Steps of a·T·n, a·T·(n − 1), … cover a·T²·n(n + 1)/2: the braking speed for a lag d.
        let brake =
            if a_t.is_finite() { a_t * 0.5 * ((1.0 + 8.0 * d / (a_t * ts)).sqrt() - 1.0) } else { d / ts };
        let correction = if d > 0.0 { lag * (brake.min(d / ts) / d) } else { Vector3::zeros() };
        let want = clamp_norm(v_target + correction, self.lim.speed);
        self.v += clamp_norm(want - self.v, a_t);
        self.u += self.v * ts;
        self.u
    }
}

/// The arm between the inner loop and the tool, per axis: tool mass, spring and damping ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmParams {
    /// Arm (structure and tool) stiffness k_a at the tool (N/m).
    pub stiffness: f64,
    /// Effective moving mass m_t at the tool (kg).
    pub mass: f64,
    /// Damping ratio ζ_a of the arm mode alone: c_a = 2 ζ_a √(k_a m_t).
    pub damping_ratio: f64,
}

impl ArmParams {
    /// The arm's damping c_a (N·s/m).
    pub fn damping(&self) -> f64 {
        2.0 * self.damping_ratio * (self.stiffness * self.mass).sqrt()
    }
}

/// Everything the plant is made of, besides the surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantParams {
    /// The inner loop of Eq. (21) (J, B, ω_n, ζ).
    pub inner: InnerLoopParams,
    /// Command latency, in samples, before the loop.
    pub delay: usize,
    /// Limits on the delayed set-point; `None` for none (the paper's).
    pub limits: Option<RateLimits>,
    /// The compliant arm; `None` for a rigid one (the paper's).
    pub arm: Option<ArmParams>,
}

impl PlantParams {
    /// The paper's plant (§4.2.1, Table 2): its inner loop, no latency, no limits, a rigid arm.
    pub fn paper() -> Self {
        PlantParams { inner: InnerLoopParams::paper(), delay: 0, limits: None, arm: None }
    }

    /// Checks every value a caller may take from a user: finite positive inertia, ω_n and
    /// limits, non-negative viscosity and damping ratios, a positive arm stiffness and mass, a
    /// latency of at most [`MAX_DELAY`] samples, and at most [`MAX_SUBSTEPS`] substeps against a
    /// surface as stiff as `surface_stiffness` (N/m) with damping `surface_damping` (N·s/m)
    /// at period `ts`.
    pub fn check(&self, ts: f64, surface_stiffness: f64, surface_damping: f64) -> Result<(), PlantError> {
        let i = &self.inner;
        let positive = |name: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(PlantError::Value { name, value: v, want: "finite and positive" })
            }
        };
        let non_negative = |name: &'static str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(PlantError::Value { name, value: v, want: "finite and not negative" })
            }
        };
        positive("sample time", ts)?;
        positive("inertia J", i.inertia)?;
        non_negative("viscous B", i.viscous)?;
        positive("ω_n", i.omega_n)?;
        positive("ζ", i.zeta)?;
        if self.delay > MAX_DELAY {
            return Err(PlantError::Delay(self.delay));
        }
        if let Some(l) = self.limits {
            positive("speed limit", l.speed)?;
            positive("acceleration limit", l.accel)?;
        }
        if let Some(a) = self.arm {
            positive("arm stiffness", a.stiffness)?;
            positive("arm mass", a.mass)?;
            non_negative("arm damping ratio", a.damping_ratio)?;
            let n = substeps_for(&a, surface_stiffness, surface_damping, ts);
            if n > MAX_SUBSTEPS {
                return Err(PlantError::Substeps(n));
            }
        }
        Ok(())
    }
}

/// The longest command latency [`PlantParams::check`] accepts (samples): 10 s at 500 Hz.
pub const MAX_DELAY: usize = 5000;

/// The most substeps per control period; [`Plant::new`] never uses more (and
/// [`PlantParams::check`] refuses values that would need more).
pub const MAX_SUBSTEPS: usize = 4096;

/// The largest angle (rad) the fastest mode of the tool turns in one substep: ω·h ≤ 0.025.
/// Semi-implicit Euler on an undamped oscillator is stable up to ω·h = 2 and errs in frequency
/// by about (ω·h)²/24; what limits the accuracy is the unilateral contact, whose onset and
/// release fall inside a substep, an error of first order in h (about v·h/2 of depth at the
/// crossing). The bound is set so that the test `halving_the_substep_changes_the_force_little`
/// holds: halving h changes the force of a bouncing 20 N contact at 5·10⁵ N/m by under 0.05 N.
/// (At ω·h ≤ 0.1 it changed it by 0.11 N.)
pub const SUBSTEP_ANGLE: f64 = 0.025;

/// Why plant values are refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantError {
    /// A value out of its domain.
    #[error("plant {name} = {value} must be {want}")]
    Value {
        /// What the value is.
        name: &'static str,
        /// The value.
        value: f64,
        /// Its domain.
        want: &'static str,
    },
    /// Too long a latency.
    #[error("plant latency of {0} samples exceeds {MAX_DELAY}")]
    Delay(usize),
    /// Too stiff for the substep bound.
    #[error("the arm against this surface needs {0} substeps per period, more than {MAX_SUBSTEPS}")]
    Substeps(usize),
}

/// The substep count for `arm` against a surface of stiffness up to `k_e` (N/m) and damping
/// `c_e` (N·s/m) at period `ts`: the smallest N with ω·T/N ≤ [`SUBSTEP_ANGLE`] for the tool's
/// fastest mode in contact, ω = √((k_a + k_e)/m_t), and with (c_a + c_e)·T/(m_t N) ≤ the same
/// bound for its damping (an explicit damping term is stable for c·h/m < 2). At least 1.
pub fn substeps_for(arm: &ArmParams, k_e: f64, c_e: f64, ts: f64) -> usize {
    let omega = ((arm.stiffness + k_e.max(0.0)) / arm.mass).sqrt();
    let rate = omega.max((arm.damping() + c_e.max(0.0)) / arm.mass);
    let n = (rate * ts / SUBSTEP_ANGLE).ceil();
    if !n.is_finite() {
        return usize::MAX;
    }
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, reason = "clamped to [1, 1e9]")]
    let n = n.clamp(1.0, 1e9) as usize;
    n
}

/// The compliant arm's state and constants.
#[derive(Debug, Clone)]
struct Arm {
    p: ArmParams,
    damping: f64,
    substeps: usize,
}

impl Arm {
    /// Integrates the tool over one period while the loop moves from `xm0` to `xm1`.
    fn integrate(
        &self,
        surface: &Plane,
        (xm0, xm1): (Vector3<f64>, Vector3<f64>),
        x: &mut Vector3<f64>,
        v: &mut Vector3<f64>,
        ts: f64,
    ) {
        #[allow(clippy::cast_precision_loss, reason = "at most MAX_SUBSTEPS")]
        let n = self.substeps as f64;
        let h = ts / n;
        let vm = (xm1 - xm0) / ts;
        let (k, c, inv_m) = (self.p.stiffness, self.damping, 1.0 / self.p.mass);
        for i in 0..self.substeps {
            #[allow(clippy::cast_precision_loss, reason = "at most MAX_SUBSTEPS")]
            let xm = xm0 + (xm1 - xm0) * (i as f64 / n);
            let f = k * (xm - *x) + c * (vm - *v) + surface.force(x, v);
            *v += f * (h * inv_m);
            *x += *v * h;
        }
    }
}

/// The plant the simulation and the virtual robot step: see the module documentation.
#[derive(Debug, Clone)]
pub struct Plant {
    inner: InnerLoop,
    arm: Option<Arm>,
    surface: Plane,
    ts: f64,
    x: Vector3<f64>,
    x_prev: Vector3<f64>,
    v: Vector3<f64>,
    loop_pos: Vector3<f64>,
}

impl Plant {
    /// At rest at `x0` against `surface`, stepped every `ts` seconds. The substep count is
    /// capped at [`MAX_SUBSTEPS`]; [`PlantParams::check`] refuses values that reach the cap.
    pub fn new(p: &PlantParams, ts: f64, x0: Vector3<f64>, surface: Plane) -> Self {
        let inner = InnerLoop::limited(inner_loop_coefficients(&p.inner, ts), x0, p.delay, p.limits, ts);
        let arm = p.arm.map(|a| Arm {
            p: a,
            damping: a.damping(),
            substeps: substeps_for(&a, surface.max_stiffness(), surface.damping, ts).min(MAX_SUBSTEPS),
        });
        Plant { inner, arm, surface, ts, x: x0, x_prev: x0, v: Vector3::zeros(), loop_pos: x0 }
    }

    /// The tool's position x (what the controller measures).
    pub fn position(&self) -> Vector3<f64> {
        self.x
    }

    /// The tool's velocity: the backward difference over the last period for a rigid arm, the
    /// integrated velocity for a compliant one.
    pub fn velocity(&self) -> Vector3<f64> {
        self.v
    }

    /// Where the inner loop put the arm, x_m (equal to the tool's position for a rigid arm).
    pub fn loop_position(&self) -> Vector3<f64> {
        self.loop_pos
    }

    /// The force the surface exerts on the tool now.
    pub fn contact_force(&self) -> Vector3<f64> {
        self.surface.force(&self.x, &self.v)
    }

    /// The surface.
    pub fn surface(&self) -> &Plane {
        &self.surface
    }

    /// Substeps per period (1 for a rigid arm).
    pub fn substeps(&self) -> usize {
        self.arm.as_ref().map_or(1, |a| a.substeps)
    }

    /// Advances one period with the command `x_c` and returns the tool's new position.
    pub fn step(&mut self, x_c: Vector3<f64>) -> Vector3<f64> {
        let xm0 = self.loop_pos;
        self.loop_pos = self.inner.step(x_c);
        self.x_prev = self.x;
        match &self.arm {
            None => {
                self.x = self.loop_pos;
                self.v = (self.x - self.x_prev) / self.ts;
            }
            Some(arm) => {
                arm.integrate(&self.surface, (xm0, self.loop_pos), &mut self.x, &mut self.v, self.ts)
            }
        }
        self.x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plane(k_e: f64) -> Plane {
        Plane { point: Vector3::zeros(), normal: Vector3::z(), stiffness: k_e, damping: 0.0, profile: None }
    }

    /// A UR-like plant: 10 Hz loop, 17 samples of latency, 1 m/s and 10 m/s², a 3e5 N/m arm.
    fn ur_like() -> PlantParams {
        PlantParams {
            inner: InnerLoopParams { omega_n: 2.0 * std::f64::consts::PI * 10.0, ..InnerLoopParams::paper() },
            delay: 17,
            limits: Some(RateLimits { speed: 1.0, accel: 10.0 }),
            arm: Some(ArmParams { stiffness: 3e5, mass: 5.0, damping_ratio: 0.05 }),
        }
    }

    /// A command that descends from `x0` at 20 mm/s to `depth` inside the surface, holds, then
    /// from 0.5 s moves by ±`depth` at 5 Hz: contact onset, a steady press, and a contact that
    /// is lost and regained every cycle.
    fn command(k: usize, x0: f64, depth: f64) -> Vector3<f64> {
        #[allow(clippy::cast_precision_loss)]
        let t = k as f64 * 0.002;
        let wave = if t > 0.5 { depth * (2.0 * std::f64::consts::PI * 5.0 * (t - 0.5)).sin() } else { 0.0 };
        Vector3::new(0.0, 0.0, (x0 - 0.02 * t).max(-depth) + wave)
    }

    /// The contact force over 2 s of [`command`] pressing to about 20 N (the study's F_d) on
    /// a surface of stiffness `k_e` in series with the arm, if any.
    fn forces(p: &PlantParams, k_e: f64, substeps: Option<usize>) -> Vec<f64> {
        let x0 = 1e-3;
        let series = p.arm.map_or(k_e, |a| a.stiffness * k_e / (a.stiffness + k_e));
        let depth = 20.0 / series;
        let mut plant = Plant::new(p, 0.002, Vector3::new(0.0, 0.0, x0), plane(k_e));
        if let (Some(n), Some(arm)) = (substeps, plant.arm.as_mut()) {
            arm.substeps = n;
        }
        (0..1000)
            .map(|k| {
                plant.step(command(k, x0, depth));
                plant.contact_force().z
            })
            .collect()
    }

    /// The paper's parameters give the paper's plant: Eq. (21) bit for bit, with the plane's
    /// force at the backward-difference velocity.
    #[test]
    fn paper_params_are_eq_21_bit_for_bit() {
        let ts = 0.002;
        let x0 = Vector3::new(0.1, 0.0, 1e-3);
        let surface = Plane { damping: 30.0, ..plane(1e4) };
        let mut p = Plant::new(&PlantParams::paper(), ts, x0, surface.clone());
        let mut eq21 = InnerLoop::new(inner_loop_coefficients(&InnerLoopParams::paper(), ts), x0, 0);
        let mut prev = x0;
        assert_eq!(p.substeps(), 1);
        for k in 0..400 {
            #[allow(clippy::cast_precision_loss)]
            let cmd = command(k, 1e-3, 2e-3) + Vector3::new(0.1, 1e-4 * (k as f64).sin(), 0.0);
            let x = eq21.step(cmd);
            assert_eq!(p.step(cmd), x);
            assert_eq!(p.contact_force(), surface.force(&x, &((x - prev) / ts)));
            assert_eq!(p.loop_position(), x);
            prev = x;
        }
    }

    /// With limits that never bind, a very stiff arm and the paper's loop, the UR-like plant
    /// reproduces the paper's force against the Table 2 contact (1e4 N/m) within 0.01 N: the arm
    /// then deflects by F/k_a ≈ 2·10⁻⁷ m (2 mN of contact force) and its mode (≈ 2 kHz) is
    /// far above the 5 Hz command, so what remains is the substep discretisation and the
    /// difference of the velocity a damped contact sees (backward difference against integrated).
    #[test]
    fn a_stiff_unlimited_arm_reproduces_the_paper_plant() {
        let paper = forces(&PlantParams::paper(), 1e4, None);
        let stiff = PlantParams {
            limits: Some(RateLimits { speed: 1e3, accel: 1e6 }),
            arm: Some(ArmParams { stiffness: 1e8, mass: 1.0, damping_ratio: 0.7 }),
            ..PlantParams::paper()
        };
        let near = forces(&stiff, 1e4, None);
        let worst = paper.iter().zip(&near).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(paper.iter().any(|&f| f > 15.0), "the command reaches contact");
        assert!(worst < 0.01, "max |ΔF| = {worst} N");
    }

    /// The arm deflects under the contact force: in steady contact the force is the series
    /// stiffness of arm and surface times how deep the loop pushed, and the tool sits F/k_a
    /// short of the loop's position.
    #[test]
    fn the_contact_deflects_the_tool_by_f_over_k_a() {
        let (k_a, k_e) = (3e5, 5e5);
        let p = PlantParams {
            arm: Some(ArmParams { stiffness: k_a, mass: 5.0, damping_ratio: 0.2 }),
            ..PlantParams::paper()
        };
        let mut plant = Plant::new(&p, 0.002, Vector3::new(0.0, 0.0, 1e-4), plane(k_e));
        let target = Vector3::new(0.0, 0.0, -1e-4);
        for _ in 0..3000 {
            plant.step(target);
        }
        let f = plant.contact_force().z;
        let series = k_a * k_e / (k_a + k_e);
        assert!((f - series * 1e-4).abs() < 1e-6 * f, "{f} vs {}", series * 1e-4);
        let deflection = plant.position().z - plant.loop_position().z;
        assert!((deflection - f / k_a).abs() < 1e-12, "{deflection} vs {}", f / k_a);
    }

    /// Halving the substep (doubling the count) changes the contact force of a UR-like plant
    /// against the paper's stiffest contact (5e5 N/m) by less than 0.05 N at any sample: a tenth
    /// of the smallest force difference the study counts as meaningful (0.5 N for a force STD).
    #[test]
    fn halving_the_substep_changes_the_force_little() {
        let p = ur_like();
        let plant = Plant::new(&p, 0.002, Vector3::zeros(), plane(5e5));
        let n = plant.substeps();
        assert_eq!(n, substeps_for(&p.arm.unwrap(), 5e5, 0.0, 0.002));
        // ω = √(8e5/5) = 400 rad/s: ω·T = 0.8, so 32 substeps of 0.025 rad.
        assert_eq!(n, 32);
        let a = forces(&p, 5e5, Some(n));
        let b = forces(&p, 5e5, Some(2 * n));
        let peak = a.iter().copied().fold(0.0, f64::max);
        let worst = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        eprintln!("{n} vs {} substeps: max |ΔF| = {worst:.2e} N (peak force {peak:.1} N)", 2 * n);
        assert!(
            peak > 20.0 && a.iter().filter(|&&f| f == 0.0).count() > 100,
            "presses and lifts off: {peak}"
        );
        assert!(worst < 0.05, "max |ΔF| = {worst} N");
    }

    /// The limiter keeps the set-point within its speed and acceleration, stops on a command that
    /// jumped without overshooting it, and is transparent to a command inside the limits.
    #[test]
    fn the_rate_limiter_brakes_and_is_transparent_within_its_limits() {
        let lim = RateLimits { speed: 0.1, accel: 2.0 };
        let ts = 0.002;
        let mut r = RateLimiter::new(lim, Vector3::zeros(), ts);
        let target = Vector3::new(0.01, 0.0, 0.0);
        let (mut u_prev, mut v_prev) = (Vector3::zeros(), Vector3::<f64>::zeros());
        let mut max_u: f64 = 0.0;
        for _ in 0..2000 {
            let u = r.step(target);
            let v = (u - u_prev) / ts;
            assert!(v.norm() <= lim.speed * (1.0 + 1e-12), "speed {}", v.norm());
            assert!(
                (v - v_prev).norm() <= lim.accel * ts * (1.0 + 1e-9),
                "accel {}",
                (v - v_prev).norm() / ts
            );
            max_u = max_u.max(u.x);
            (u_prev, v_prev) = (u, v);
        }
        assert!((u_prev - target).norm() < 1e-15, "stops on the command: {u_prev}");
        assert!(max_u <= target.x + 1e-15, "no overshoot: {max_u}");
        // A 5 Hz, 1 mm cosine from rest peaks at 31 mm/s and 1 m/s²: inside the limits, followed
        // to rounding.
        let mut r = RateLimiter::new(lim, Vector3::zeros(), ts);
        for k in 0..1000 {
            let t = f64::from(k) * ts;
            let c = Vector3::new(1e-3 * (1.0 - (2.0 * std::f64::consts::PI * 5.0 * t).cos()), 0.0, 0.0);
            assert!((r.step(c) - c).norm() < 1e-14, "step {k}");
        }
    }

    #[test]
    fn check_refuses_bad_values_with_their_name() {
        let ok = ur_like();
        assert_eq!(ok.check(0.002, 5e5, 0.0), Ok(()));
        assert_eq!(PlantParams::paper().check(0.002, 1e8, 0.0), Ok(()));
        let bad = PlantParams { arm: Some(ArmParams { mass: 0.0, ..ok.arm.unwrap() }), ..ok };
        assert!(bad.check(0.002, 5e5, 0.0).unwrap_err().to_string().contains("arm mass"));
        let nan = PlantParams { limits: Some(RateLimits { speed: f64::NAN, accel: 1.0 }), ..ok };
        assert!(matches!(nan.check(0.002, 5e5, 0.0), Err(PlantError::Value { name: "speed limit", .. })));
        let tiny = PlantParams { arm: Some(ArmParams { mass: 1e-9, ..ok.arm.unwrap() }), ..ok };
        assert!(matches!(tiny.check(0.002, 5e5, 0.0), Err(PlantError::Substeps(_))));
        let late = PlantParams { delay: MAX_DELAY + 1, ..ok };
        assert_eq!(late.check(0.002, 5e5, 0.0), Err(PlantError::Delay(MAX_DELAY + 1)));
    }
}
