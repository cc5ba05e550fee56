//! The safety layer: a [`Robot`] decorator that knows nothing of the controller.
//!
//! Every state read and every target sent is checked against [`Limits`]: workspace box,
//! maximum TCP speed, maximum per-cycle step of the commanded position, maximum force
//! (abort), NaN/∞ in any reading, stale data (no package for longer than `stale_after`, or a
//! timestamp that has not advanced for `frozen_cycles` packages), robot or safety mode not
//! normal, program not running, and an external stop request (a signal: [`StopRequest`]).
//!
//! Each violation ends in the same controlled stop: the commanded velocity is ramped to
//! zero over `ramp_cycles` cycles (when the link and the robot still allow motion), the
//! program is stopped and the link closed, and a [`StopReport`] naming the limit and the
//! values is written to the log, which is flushed. The violation is returned as
//! [`RobotError::SafetyStop`]; afterwards every call returns [`RobotError::Stopped`].
//!
//! Architecture Invariant: a violation never reaches the robot as a command; the offending
//! target is not sent.

use std::io::Write;
use std::sync::Arc;
use std::time::{Duration, Instant};

use nalgebra::{Rotation3, Vector3};

pub use super::stop_request::{StopCause, StopRequest};
use super::{Pose, Robot, RobotError, RobotState, ROBOT_MODE_RUNNING, RUNTIME_PLAYING, SAFETY_MODE_NORMAL};
use crate::rtde::client::ClientError;
use crate::rtde::modes::{
    SAFETY_BIT_EMERGENCY_STOP, SAFETY_BIT_PROTECTIVE_STOP, SAFETY_MODE_PROTECTIVE_STOP,
};

/// Safety limits: the `[limits]` table of a run configuration (docs/deploy.md §5), where the
/// workspace box, the speed, the step and the force are required, `frozen_cycles` and
/// `ramp_cycles` default to 2 and 5, unknown keys are errors and `require_program` is not a key
/// (it is set by the run: false for a dry run).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields, expecting = "struct LimitSection")]
pub struct Limits {
    /// Lower corner of the workspace box (x, y, z), m.
    pub workspace_min: [f64; 3],
    /// Upper corner of the workspace box (x, y, z), m.
    pub workspace_max: [f64; 3],
    /// Maximum linear TCP speed, m/s.
    pub max_tcp_speed: f64,
    /// Maximum change of the commanded position per cycle, m.
    pub max_step: f64,
    /// Maximum change of the commanded orientation per cycle (the angle of the rotation from
    /// the last command, or from the actual pose before the first command), rad.
    #[serde(default = "default_max_rotation_step")]
    pub max_rotation_step: f64,
    /// Maximum force magnitude (x, y, z), N.
    pub max_force: f64,
    /// Packages with a timestamp that has not advanced, tolerated before stopping minus one:
    /// the stop happens at the `frozen_cycles`-th such package.
    #[serde(default = "default_frozen_cycles")]
    pub frozen_cycles: u32,
    /// Cycles over which the commanded velocity is ramped to zero (0: stop at once, leaving
    /// the deceleration to the robot's `stopj`).
    #[serde(default = "default_ramp_cycles")]
    pub ramp_cycles: u32,
    /// Require `runtime_state == PLAYING` (false for a dry run).
    #[serde(skip, default = "default_require_program")]
    pub require_program: bool,
}

fn default_frozen_cycles() -> u32 {
    2
}

fn default_ramp_cycles() -> u32 {
    5
}

fn default_max_rotation_step() -> f64 {
    0.005
}

fn default_require_program() -> bool {
    true
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            workspace_min: [-1.3, -1.3, -0.1],
            workspace_max: [1.3, 1.3, 1.3],
            max_tcp_speed: 0.25,
            max_step: 0.002,
            max_rotation_step: default_max_rotation_step(),
            max_force: 150.0,
            frozen_cycles: default_frozen_cycles(),
            ramp_cycles: default_ramp_cycles(),
            require_program: default_require_program(),
        }
    }
}

/// The ranges [`Limits::validate`] accepts (docs/deploy.md §5). A value outside them is
/// refused before anything connects.
pub mod ranges {
    /// Every workspace coordinate lies in ±`WORKSPACE` m: a UR10's reach is 1.3 m.
    pub const WORKSPACE: f64 = 2.0;
    /// `max_tcp_speed` in (0, `MAX_TCP_SPEED`] m/s: above a UR's own 1.5 m/s default tool speed
    /// limit, it would not be a limit.
    pub const MAX_TCP_SPEED: f64 = 2.0;
    /// `max_step` in (0, `MAX_STEP`] m per cycle (5 m/s at 500 Hz).
    pub const MAX_STEP: f64 = 0.01;
    /// `max_rotation_step` in (0, `MAX_ROTATION_STEP`] rad per cycle (25 rad/s at 500 Hz).
    pub const MAX_ROTATION_STEP: f64 = 0.05;
    /// `max_force` in (0, `MAX_FORCE`] N.
    pub const MAX_FORCE: f64 = 1000.0;
    /// `frozen_cycles` in 1..=`MAX_FROZEN_CYCLES`.
    pub const MAX_FROZEN_CYCLES: u32 = 50;
    /// `ramp_cycles` in 0..=`MAX_RAMP_CYCLES`: at most 50 ms at 500 Hz, 0.2 s at 125 Hz, so
    /// that a stop always ends within a second ([`super::STOP_RAMP_BUDGET`]).
    pub const MAX_RAMP_CYCLES: u32 = 25;
}

/// Limits that cannot be enforced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LimitsError {
    /// A workspace box with an empty or non-finite side, or outside the robot's reach.
    #[error(
        "workspace_min[{axis}] = {min} must be below workspace_max[{axis}] = {max}, both within ±{} m",
        ranges::WORKSPACE
    )]
    Workspace {
        /// The axis (0 x, 1 y, 2 z).
        axis: usize,
        /// `workspace_min[axis]`.
        min: f64,
        /// `workspace_max[axis]`.
        max: f64,
    },
    /// A speed, step or force limit outside its range.
    #[error("{name} = {value:?} must be a number in (0, {max}] {unit}")]
    OutOfRange {
        /// The limit's name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The largest value accepted.
        max: f64,
        /// Its unit.
        unit: &'static str,
    },
    /// A cycle count outside its range.
    #[error("{name} = {value} must be in {min}..={max}")]
    Cycles {
        /// The limit's name.
        name: &'static str,
        /// Its value.
        value: u32,
        /// The smallest value accepted.
        min: u32,
        /// The largest value accepted.
        max: u32,
    },
}

impl LimitsError {
    /// The `[limits]` key at fault (`workspace_min` for a box error).
    pub fn key(&self) -> &'static str {
        match self {
            LimitsError::Workspace { .. } => "workspace_min",
            LimitsError::OutOfRange { name, .. } | LimitsError::Cycles { name, .. } => name,
        }
    }
}

impl Limits {
    /// Checks that the limits can be enforced and are in their ranges ([`ranges`]): a
    /// workspace box with finite sides within reach, min below max on every axis; speed, step,
    /// rotation step and force limits in (0, max]; `frozen_cycles` in 1..=50 and
    /// `ramp_cycles` in 0..=25.
    pub fn validate(&self) -> Result<(), LimitsError> {
        for axis in 0..3 {
            let (min, max) = (self.workspace_min[axis], self.workspace_max[axis]);
            let reach = |x: f64| x.abs() <= ranges::WORKSPACE;
            if !(min.is_finite() && max.is_finite() && min < max && reach(min) && reach(max)) {
                return Err(LimitsError::Workspace { axis, min, max });
            }
        }
        for (name, value, max, unit) in [
            ("max_tcp_speed", self.max_tcp_speed, ranges::MAX_TCP_SPEED, "m/s"),
            ("max_step", self.max_step, ranges::MAX_STEP, "m"),
            ("max_rotation_step", self.max_rotation_step, ranges::MAX_ROTATION_STEP, "rad"),
            ("max_force", self.max_force, ranges::MAX_FORCE, "N"),
        ] {
            if !(value > 0.0 && value <= max) {
                return Err(LimitsError::OutOfRange { name, value, max, unit });
            }
        }
        for (name, value, min, max) in [
            ("frozen_cycles", self.frozen_cycles, 1, ranges::MAX_FROZEN_CYCLES),
            ("ramp_cycles", self.ramp_cycles, 0, ranges::MAX_RAMP_CYCLES),
        ] {
            if !(min..=max).contains(&value) {
                return Err(LimitsError::Cycles { name, value, min, max });
            }
        }
        Ok(())
    }

    /// Whether position `p` (x, y, z; further entries ignored) is inside the workspace box,
    /// faces included; false for NaN.
    pub fn in_workspace(&self, p: &[f64]) -> bool {
        (0..3).all(|i| p[i] >= self.workspace_min[i] && p[i] <= self.workspace_max[i])
    }
}

/// Which limit stopped the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Limit {
    /// An external stop request (Ctrl+C, SIGTERM, SIGHUP: [`StopRequest`]).
    ExternalStop,
    /// The link broke or no package came in time.
    Stale,
    /// The timestamp stopped advancing.
    FrozenTimestamp,
    /// NaN or ∞ in a reading.
    NonFinite,
    /// robot_mode not RUNNING.
    RobotMode,
    /// safety_mode not NORMAL or a stop bit set.
    SafetyMode,
    /// The program is not running.
    ProgramNotRunning,
    /// Force magnitude above the maximum.
    Force,
    /// TCP speed above the maximum.
    Speed,
    /// Actual or commanded position outside the workspace box.
    Workspace,
    /// Commanded step above the maximum.
    Step,
    /// Commanded rotation per cycle above the maximum.
    RotationStep,
}

/// Why and when the safety layer stopped the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct StopReport {
    /// The limit.
    pub limit: Limit,
    /// A message naming the limit and the values.
    pub message: String,
    /// Index of the offending cycle (0 = the first state read through the layer).
    pub cycle: u64,
    /// Estimated controller time of the offending cycle: the last advancing timestamp plus
    /// one period per cycle since (the robot's clock, which starts at the controller's boot).
    pub time: f64,
    /// The same time from the first state read through the layer (the run's clock), s.
    pub run_time: f64,
    /// Wall time the stop ramp took (zero when there was none), at most
    /// [`STOP_RAMP_BUDGET`] plus one cycle.
    pub ramp: Duration,
    /// Wall time of the robot's stop handshake (`Robot::stop`: the stop command until the
    /// program leaves PLAYING, and closing the link), at most `rtde_robot::STOP_WAIT` plus one
    /// read for the RTDE robot.
    pub handshake: Duration,
}

impl std::fmt::Display for StopReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "safety stop at cycle {} ({} s into the run; robot clock {} s): {}",
            self.cycle,
            fixed(self.run_time, 3),
            fixed(self.time, 4),
            self.message
        )
    }
}

/// The safety decorator.
pub struct SafeRobot<R: Robot> {
    inner: R,
    limits: Limits,
    stop_request: Arc<StopRequest>,
    log: Box<dyn Write + Send>,
    cycle: u64,
    last_time: Option<f64>,
    /// The first finite timestamp read: the start of the run's clock.
    first_time: Option<f64>,
    cycles_since_advance: u32,
    last_state: Option<RobotState>,
    commanded: Option<Pose>,
    previous: Option<Pose>,
    stopped: Option<StopReport>,
}

/// `x` with `decimals` decimals while its magnitude is below 10⁶, else in scientific notation
/// with 4 significant decimals (`1.0000e300`, not 300 digits); NaN and ∞ as Rust writes them.
/// Every number of a stop message goes through it: a reading from a broken sensor or a diverged
/// law can be any `f64`.
pub fn fixed(x: f64, decimals: usize) -> String {
    if x.is_finite() && x.abs() >= 1e6 {
        format!("{x:.4e}")
    } else {
        format!("{x:.decimals$}")
    }
}

/// `x` in Rust's shortest round-trip form below 10⁶ in magnitude, else as [`fixed`] does.
fn num(x: f64) -> String {
    if x.is_finite() && x.abs() >= 1e6 {
        fixed(x, 0)
    } else {
        x.to_string()
    }
}

fn fmt3(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|&x| fixed(x, 4)).collect();
    format!("[{}]", parts.join(", "))
}

/// The angle of the rotation from pose `a`'s orientation to pose `b`'s (rotation vectors in
/// entries 3..6), rad, in [0, π]; NaN if either is not finite.
pub fn rotation_angle(a: &Pose, b: &Pose) -> f64 {
    let r = |p: &Pose| Rotation3::from_scaled_axis(Vector3::new(p[3], p[4], p[5]));
    if a.iter().chain(b).any(|x| !x.is_finite()) {
        return f64::NAN;
    }
    r(a).angle_to(&r(b))
}

/// The longest the stop ramp may take, wall time: with the robot's stop handshake
/// (`RtdeRobot::stop`, at most `STOP_WAIT`) and the log writer's bounded wait, a stop ends
/// well within a second.
pub const STOP_RAMP_BUDGET: Duration = Duration::from_millis(250);

fn norm3(v: &[f64]) -> f64 {
    v.iter().take(3).map(|x| x * x).sum::<f64>().sqrt()
}

impl<R: Robot> SafeRobot<R> {
    /// Wraps `inner` after checking the limits ([`Limits::validate`]): limits that cannot be
    /// enforced are refused before anything runs.
    pub fn try_new(
        inner: R,
        limits: Limits,
        stop_request: Arc<StopRequest>,
        log: Box<dyn Write + Send>,
    ) -> Result<Self, LimitsError> {
        limits.validate()?;
        Ok(Self::new(inner, limits, stop_request, log))
    }

    /// Wraps `inner` with the limits as given (see [`SafeRobot::try_new`] for the checked
    /// form). A request on `stop_request` (from a signal handler) stops at the next cycle; the
    /// report goes to `log`.
    pub fn new(inner: R, limits: Limits, stop_request: Arc<StopRequest>, log: Box<dyn Write + Send>) -> Self {
        Self {
            inner,
            limits,
            stop_request,
            log,
            cycle: 0,
            last_time: None,
            first_time: None,
            cycles_since_advance: 0,
            last_state: None,
            commanded: None,
            previous: None,
            stopped: None,
        }
    }

    /// The report of the stop, once stopped.
    pub fn stop_report(&self) -> Option<&StopReport> {
        self.stopped.as_ref()
    }

    /// The wrapped robot.
    pub fn inner(&self) -> &R {
        &self.inner
    }

    fn time_estimate(&self) -> f64 {
        self.last_time.unwrap_or(0.0) + f64::from(self.cycles_since_advance) * self.inner.period()
    }

    fn check_state(&mut self, s: &RobotState) -> Option<(Limit, String)> {
        let l = &self.limits;
        let readings: [(&str, &[f64]); 4] = [
            ("timestamp", std::slice::from_ref(&s.timestamp)),
            ("actual_TCP_pose", &s.tcp_pose),
            ("actual_TCP_speed", &s.tcp_speed),
            ("actual_TCP_force", &s.tcp_force),
        ];
        let raw = s.ft_raw_wrench.unwrap_or([0.0; 6]);
        for (name, v) in readings.into_iter().chain([("ft_raw_wrench", &raw[..])]) {
            if v.iter().any(|x| !x.is_finite()) {
                return Some((Limit::NonFinite, format!("non-finite reading {name} = {v:?}")));
            }
        }
        if self.cycles_since_advance >= l.frozen_cycles {
            return Some((
                Limit::FrozenTimestamp,
                format!(
                    "timestamp frozen at {} s for {} packages (limit {})",
                    num(s.timestamp),
                    self.cycles_since_advance,
                    l.frozen_cycles
                ),
            ));
        }
        if s.robot_mode != ROBOT_MODE_RUNNING {
            return Some((
                Limit::RobotMode,
                format!("robot_mode is {} (expected {ROBOT_MODE_RUNNING}, RUNNING)", s.robot_mode),
            ));
        }
        const STOP_BITS: u32 = SAFETY_BIT_PROTECTIVE_STOP | SAFETY_BIT_EMERGENCY_STOP;
        if s.safety_mode != SAFETY_MODE_NORMAL || s.safety_status_bits & STOP_BITS != 0 {
            let what = if s.safety_status_bits & SAFETY_BIT_EMERGENCY_STOP != 0 {
                "emergency stop"
            } else if s.safety_status_bits & SAFETY_BIT_PROTECTIVE_STOP != 0
                || s.safety_mode == SAFETY_MODE_PROTECTIVE_STOP
            {
                "protective stop"
            } else {
                "not normal"
            };
            return Some((
                Limit::SafetyMode,
                format!(
                    "{what}: safety_mode {} (expected {SAFETY_MODE_NORMAL}), safety_status_bits 0x{:x}",
                    s.safety_mode, s.safety_status_bits
                ),
            ));
        }
        if l.require_program && s.runtime_state != RUNTIME_PLAYING {
            return Some((
                Limit::ProgramNotRunning,
                format!(
                    "robot program not running: runtime_state {} (expected {RUNTIME_PLAYING}, PLAYING)",
                    s.runtime_state
                ),
            ));
        }
        // Every force reading the state carries: the robot's estimate, and the raw or external
        // sensor's wrench when there is one (whichever the controller reads, the limit holds).
        let sensors = [("actual_TCP_force", Some(s.tcp_force)), ("ft_raw_wrench", s.ft_raw_wrench)];
        for (name, w) in sensors {
            let Some(w) = w else { continue };
            let force = norm3(&w);
            if force > l.max_force {
                return Some((
                    Limit::Force,
                    format!(
                        "force {} N exceeds the limit {} N ({name} {})",
                        fixed(force, 1),
                        l.max_force,
                        fmt3(&w[..3])
                    ),
                ));
            }
        }
        let speed = norm3(&s.tcp_speed);
        if speed > l.max_tcp_speed {
            return Some((
                Limit::Speed,
                format!("tcp speed {} m/s exceeds the limit {} m/s", fixed(speed, 4), l.max_tcp_speed),
            ));
        }
        self.check_workspace("actual position", &s.tcp_pose)
    }

    fn check_workspace(&self, what: &str, p: &Pose) -> Option<(Limit, String)> {
        let l = &self.limits;
        (!l.in_workspace(p)).then(|| {
            (
                Limit::Workspace,
                format!(
                    "{what} {} outside the workspace box {} .. {}",
                    fmt3(&p[..3]),
                    fmt3(&l.workspace_min),
                    fmt3(&l.workspace_max)
                ),
            )
        })
    }

    fn check_target(&self, target: &Pose) -> Option<(Limit, String)> {
        if target.iter().any(|x| !x.is_finite()) {
            return Some((Limit::NonFinite, format!("non-finite target pose {target:?}")));
        }
        if let Some(v) = self.check_workspace("commanded position", target) {
            return Some(v);
        }
        let from = self.commanded.or(self.last_state.map(|s| s.tcp_pose))?;
        let d = [target[0] - from[0], target[1] - from[1], target[2] - from[2]];
        let step = norm3(&d);
        if step > self.limits.max_step {
            return Some((
                Limit::Step,
                format!(
                    "commanded step {} m exceeds the per-cycle limit {} m (from {} to {})",
                    fixed(step, 5),
                    self.limits.max_step,
                    fmt3(&from[..3]),
                    fmt3(&target[..3])
                ),
            ));
        }
        let turn = rotation_angle(&from, target);
        (turn.is_nan() || turn > self.limits.max_rotation_step).then(|| {
            (
                Limit::RotationStep,
                format!(
                    "commanded rotation {turn:.5} rad exceeds the per-cycle limit {} rad (from {} to {})",
                    self.limits.max_rotation_step,
                    fmt3(&from[3..]),
                    fmt3(&target[3..])
                ),
            )
        })
    }

    /// The stop ramp: from the last command, the last commanded position step scaled by
    /// n/(n+1), (n−1)/(n+1), …, 1/(n+1) (n = `ramp_cycles`), each target clamped into the
    /// workspace box, the orientation held at the last command's. So every ramp step is
    /// finite, inside the box, at most the last accepted step (itself within `max_step`) times
    /// a factor that falls each cycle, and turns by 0 rad: a deceleration to a hold, never the
    /// pre-stop velocity and never a jump. The ramp ends early on any link error and after
    /// [`STOP_RAMP_BUDGET`] of wall time.
    fn ramp(&mut self) {
        let (Some(last), Some(prev)) = (self.commanded, self.previous) else { return };
        let v = [last[0] - prev[0], last[1] - prev[1], last[2] - prev[2]];
        let n = self.limits.ramp_cycles;
        let (lo, hi) = (self.limits.workspace_min, self.limits.workspace_max);
        let started = Instant::now();
        let mut p = last;
        for k in 1..=n {
            if started.elapsed() >= STOP_RAMP_BUDGET {
                break;
            }
            let scale = 1.0 - f64::from(k) / (f64::from(n) + 1.0);
            for i in 0..3 {
                p[i] = (p[i] + v[i] * scale).clamp(lo[i], hi[i]);
            }
            if p.iter().any(|x| !x.is_finite())
                || self.inner.send_target(&p).is_err()
                || self.inner.read_state().is_err()
            {
                break;
            }
        }
    }

    /// The controlled stop: ramp ([`SafeRobot::ramp`], when the link and the robot still
    /// allow motion), stop, close, log, flush.
    ///
    /// `cycle` is the offending cycle; `state` the offending state, if one arrived.
    fn controlled_stop(
        &mut self,
        limit: Limit,
        message: String,
        cycle: u64,
        state: Option<RobotState>,
        link_usable: bool,
    ) -> RobotError {
        let time = self.time_estimate();
        let run_time = self.first_time.map_or(0.0, |t0| time - t0);
        let motion_allowed = state.or(self.last_state).is_some_and(|s| {
            s.robot_mode == ROBOT_MODE_RUNNING
                && s.safety_mode == SAFETY_MODE_NORMAL
                && s.runtime_state == RUNTIME_PLAYING
        });
        let ramp_started = Instant::now();
        if link_usable && motion_allowed {
            self.ramp();
        }
        let ramp = ramp_started.elapsed();
        let handshake_started = Instant::now();
        let stop = self.inner.stop();
        let handshake = handshake_started.elapsed();
        let report = StopReport { limit, message, cycle, time, run_time, ramp, handshake };
        let _ = writeln!(self.log, "{report}");
        if let Err(e) = stop {
            let _ = writeln!(self.log, "while stopping: {}", crate::error_chain(&e));
        }
        let _ = self.log.flush();
        self.stopped = Some(report.clone());
        RobotError::SafetyStop(report)
    }

    fn external_stop(&self) -> Option<(Limit, String)> {
        let cause = self.stop_request.cause()?;
        Some((Limit::ExternalStop, format!("external stop requested ({})", cause.name())))
    }
}

impl<R: Robot> Robot for SafeRobot<R> {
    fn read_state(&mut self) -> Result<RobotState, RobotError> {
        if self.stopped.is_some() {
            return Err(RobotError::Stopped);
        }
        if let Some((limit, message)) = self.external_stop() {
            let cycle = self.cycle;
            return Err(self.controlled_stop(limit, message, cycle, None, true));
        }
        let state = match self.inner.read_state() {
            Ok(s) => s,
            Err(e) => {
                self.cycles_since_advance += 1;
                let link = !matches!(
                    &e,
                    RobotError::Rtde(
                        ClientError::Closed { .. } | ClientError::Io { .. } | ClientError::Timeout { .. }
                    )
                );
                let cycle = self.cycle;
                // A sensor fault names the sensor; anything else is the robot's link.
                let what = match &e {
                    RobotError::Sensor(_) => crate::error_chain(&e),
                    _ => format!("no data from the robot: {}", crate::error_chain(&e)),
                };
                return Err(self.controlled_stop(Limit::Stale, what, cycle, None, link));
            }
        };
        match self.last_time {
            Some(t) if state.timestamp.partial_cmp(&t) != Some(std::cmp::Ordering::Greater) => {
                self.cycles_since_advance += 1
            }
            _ if state.timestamp.is_finite() => {
                self.last_time = Some(state.timestamp);
                self.first_time.get_or_insert(state.timestamp);
                self.cycles_since_advance = 0;
            }
            _ => self.cycles_since_advance += 1,
        }
        if let Some((limit, message)) = self.check_state(&state) {
            let cycle = self.cycle;
            return Err(self.controlled_stop(limit, message, cycle, Some(state), true));
        }
        self.last_state = Some(state);
        self.cycle += 1;
        Ok(state)
    }

    fn send_target(&mut self, pose: &Pose) -> Result<(), RobotError> {
        if self.stopped.is_some() {
            return Err(RobotError::Stopped);
        }
        if let Some((limit, message)) = self.check_target(pose).or_else(|| self.external_stop()) {
            // The state this target answers has already been counted.
            let cycle = self.cycle.saturating_sub(1);
            return Err(self.controlled_stop(limit, message, cycle, None, true));
        }
        self.inner.send_target(pose)?;
        self.previous = self.commanded.or(self.last_state.map(|s| s.tcp_pose));
        self.commanded = Some(*pose);
        Ok(())
    }

    fn send_hold(&mut self) -> Result<(), RobotError> {
        if self.stopped.is_some() {
            return Err(RobotError::Stopped);
        }
        self.inner.send_hold()
    }

    fn stop(&mut self) -> Result<(), RobotError> {
        self.inner.stop()
    }

    fn period(&self) -> f64 {
        self.inner.period()
    }

    fn log_wait(&self) -> f64 {
        self.inner.log_wait()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    /// A robot that replays states and records what it is sent.
    struct Mock {
        cycle: u64,
        spike_at: u64,
        sent: Arc<Mutex<Vec<Pose>>>,
        stops: Arc<Mutex<u32>>,
    }

    impl Robot for Mock {
        fn read_state(&mut self) -> Result<RobotState, RobotError> {
            self.cycle += 1;
            let fz = if self.cycle >= self.spike_at { 500.0 } else { 0.0 };
            let pose = [0.5, 0.0, 0.2, 0.0, std::f64::consts::PI, 0.0];
            Ok(RobotState::running(self.cycle as f64 * 0.002, pose, [0.0, 0.0, fz, 0.0, 0.0, 0.0]))
        }

        fn send_target(&mut self, pose: &Pose) -> Result<(), RobotError> {
            self.sent.lock().unwrap().push(*pose);
            Ok(())
        }

        fn send_hold(&mut self) -> Result<(), RobotError> {
            Ok(())
        }

        fn stop(&mut self) -> Result<(), RobotError> {
            *self.stops.lock().unwrap() += 1;
            Ok(())
        }

        fn period(&self) -> f64 {
            0.002
        }
    }

    #[test]
    fn controlled_stop_ramps_the_velocity_to_zero_then_stops() {
        let sent = Arc::new(Mutex::new(Vec::new()));
        let stops = Arc::new(Mutex::new(0));
        let mock = Mock { cycle: 0, spike_at: 11, sent: Arc::clone(&sent), stops: Arc::clone(&stops) };
        let limits = Limits { ramp_cycles: 4, ..Limits::default() };
        let mut robot = SafeRobot::new(mock, limits, Arc::new(StopRequest::new()), Box::new(std::io::sink()));
        let mut k = 0.0;
        let result = crate::robot::run_loop(&mut robot, 100, |s| {
            k += 1.0;
            let mut t = s.tcp_pose;
            t[0] += 0.001 * k;
            Some(t)
        });
        let Err(RobotError::SafetyStop(report)) = result else { panic!("no safety stop: {result:?}") };
        assert_eq!(report.limit, Limit::Force);
        assert_eq!(report.cycle, 10);
        let sent = sent.lock().unwrap();
        // Ten law targets (1 mm apart), then four ramp targets with steps 4/5 … 1/5 mm.
        assert_eq!(sent.len(), 14);
        let steps: Vec<f64> = sent.windows(2).map(|w| (w[1][0] - w[0][0]) * 1000.0).collect();
        for (got, want) in steps[9..].iter().zip([0.8, 0.6, 0.4, 0.2]) {
            assert!((got - want).abs() < 1e-9, "ramp steps {:?}", &steps[9..]);
        }
        // Stopped by the layer, and again (idempotently) by run_loop.
        assert!(*stops.lock().unwrap() >= 1);
        assert!(matches!(robot.read_state(), Err(RobotError::Stopped)));
    }

    #[test]
    fn limits_outside_their_ranges_are_refused() {
        let ok = Limits::default();
        assert_eq!(ok.validate(), Ok(()));
        let cases = [
            (Limits { ramp_cycles: u32::MAX, ..ok.clone() }, "ramp_cycles = 4294967295 must be in 0..=25"),
            (Limits { ramp_cycles: 26, ..ok.clone() }, "ramp_cycles = 26 must be in 0..=25"),
            (Limits { frozen_cycles: 0, ..ok.clone() }, "frozen_cycles = 0 must be in 1..=50"),
            (Limits { max_step: 0.5, ..ok.clone() }, "max_step = 0.5 must be a number in (0, 0.01] m"),
            (
                Limits { max_rotation_step: f64::NAN, ..ok.clone() },
                "max_rotation_step = NaN must be a number in (0, 0.05] rad",
            ),
            (Limits { max_force: 1e308, ..ok.clone() }, "max_force = 1e308 must be a number in (0, 1000] N"),
            (
                Limits { workspace_max: [1.3, 1.3, 50.0], ..ok.clone() },
                "workspace_min[2] = -0.1 must be below workspace_max[2] = 50, both within ±2 m",
            ),
        ];
        for (limits, want) in cases {
            let got = limits.validate().unwrap_err().to_string();
            assert!(got.starts_with(want), "{got}");
        }
    }

    #[test]
    fn a_turn_above_the_rotation_limit_is_not_sent() {
        let sent = Arc::new(Mutex::new(Vec::new()));
        let mock = Mock { cycle: 0, spike_at: u64::MAX, sent: Arc::clone(&sent), stops: Arc::default() };
        let mut robot =
            SafeRobot::new(mock, Limits::default(), Arc::new(StopRequest::new()), Box::new(std::io::sink()));
        let mut k = 0.0;
        let result = crate::robot::run_loop(&mut robot, 100, |s| {
            k += 1.0;
            let mut t = s.tcp_pose;
            // 4 mrad per cycle is inside the 5 mrad limit; the fifth cycle turns by 10 mrad.
            t[4] -= if k < 5.0 { 0.004 * k } else { 0.016 + 0.010 };
            Some(t)
        });
        let Err(RobotError::SafetyStop(report)) = result else { panic!("no safety stop: {result:?}") };
        assert_eq!(report.limit, Limit::RotationStep);
        assert!(report.message.starts_with("commanded rotation 0.01"), "{}", report.message);
        let sent = sent.lock().unwrap();
        assert!(sent.iter().all(|p| (p[4] - std::f64::consts::PI).abs() <= 0.016 + 1e-12), "{sent:?}");
        // The ramp holds the last commanded orientation.
        let last_law = sent[3];
        assert!(sent[4..].iter().all(|p| p[3..] == last_law[3..]));
    }

    /// A reading far outside every range (a broken sensor, a diverged law) is printed to four
    /// decimals in scientific notation, not as the 300 digits of `{:.4}`; so is a commanded
    /// position and the stop's times.
    #[test]
    fn a_huge_coordinate_is_printed_to_sensible_precision() {
        assert_eq!(fixed(1e300, 4), "1.0000e300");
        assert_eq!(fixed(-2.5e7, 1), "-2.5000e7");
        assert_eq!(fixed(0.123456, 4), "0.1235");
        assert_eq!(fixed(f64::NAN, 4), "NaN");
        assert_eq!(num(1e300), "1.0000e300");
        assert_eq!(num(0.25), "0.25");
        struct Far;
        impl Robot for Far {
            fn read_state(&mut self) -> Result<RobotState, RobotError> {
                let pose = [1e300, -3e200, 0.2, 0.0, std::f64::consts::PI, 0.0];
                Ok(RobotState::running(1e300, pose, [0.0; 6]))
            }
            fn send_target(&mut self, _: &Pose) -> Result<(), RobotError> {
                Ok(())
            }
            fn send_hold(&mut self) -> Result<(), RobotError> {
                Ok(())
            }
            fn stop(&mut self) -> Result<(), RobotError> {
                Ok(())
            }
            fn period(&self) -> f64 {
                0.002
            }
        }
        let mut robot =
            SafeRobot::new(Far, Limits::default(), Arc::new(StopRequest::new()), Box::new(std::io::sink()));
        let Err(RobotError::SafetyStop(report)) = robot.read_state() else { panic!("no stop") };
        let text = report.to_string();
        assert!(text.contains("actual position [1.0000e300, -3.0000e200, 0.2000]"), "{text}");
        assert!(text.contains("robot clock 1.0000e300 s"), "{text}");
        assert!(text.len() < 250, "{} characters: {text}", text.len());
    }
}
