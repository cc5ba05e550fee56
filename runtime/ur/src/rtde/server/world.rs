//! The virtual robot's world: controller time, the plant, the registers, the modes, the running
//! program and the faults. No sockets, no threads, no locks: [`World::advance`] is one
//! controller cycle and [`World::output`] the value of an output field at this cycle.

use thiserror::Error;

use super::io::{Io, Touched};
use super::program::{parse_program, servo_program_name, Program};
use crate::rtde::codec::{output_type, DataType, Value};
use crate::rtde::modes::{
    runtime_state, ROBOT_MODE_POWER_ON, ROBOT_MODE_RUNNING, SAFETY_BIT_NORMAL, SAFETY_BIT_PROTECTIVE_STOP,
    SAFETY_MODE_NORMAL, SAFETY_MODE_PROTECTIVE_STOP,
};
use crate::rtde::plant::VirtualPlant;

pub use crate::model::Model;

impl Model {
    /// Whether the controller has this output field (CB3 3.15 lacks `ft_raw_wrench`).
    pub(super) fn has_output(self, name: &str) -> bool {
        match name {
            "ft_raw_wrench" => self.spec().e_series,
            "actual_current_as_torque" => false,
            _ => output_type(name).is_some(),
        }
    }
}

/// A fault to inject.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FaultKind {
    /// Close every RTDE connection.
    Drop,
    /// Stop streaming data packages.
    Stall,
    /// Protective stop: safety_mode 3, safety_status_bits bit 2, motion held.
    ProtectiveStop,
    /// `actual_TCP_force` becomes NaN.
    NanForce,
    /// `actual_TCP_force` z jumps by [`FORCE_SPIKE_N`].
    ForceSpike,
    /// `timestamp` stops advancing.
    FrozenTimestamp,
}

/// Size of the injected force spike, N.
pub const FORCE_SPIKE_N: f64 = 1000.0;

impl FaultKind {
    /// Every fault kind.
    pub const ALL: [FaultKind; 6] = [
        Self::Drop,
        Self::Stall,
        Self::ProtectiveStop,
        Self::NanForce,
        Self::ForceSpike,
        Self::FrozenTimestamp,
    ];

    /// Command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Drop => "drop",
            Self::Stall => "stall",
            Self::ProtectiveStop => "protective-stop",
            Self::NanForce => "nan-force",
            Self::ForceSpike => "force-spike",
            Self::FrozenTimestamp => "frozen-timestamp",
        }
    }
}

/// A fault at a controller time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    /// What happens.
    pub kind: FaultKind,
    /// Controller time (`timestamp`) at which it happens, s.
    pub at: f64,
}

/// A `KIND@SECONDS` argument that does not parse.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum FaultParseError {
    /// No `@`.
    #[error("fault `{0}` is not KIND@SECONDS")]
    Syntax(String),
    /// Unknown kind.
    #[error("unknown fault kind `{kind}` (known: drop, stall, protective-stop, nan-force, force-spike, frozen-timestamp)")]
    Kind {
        /// The kind given.
        kind: String,
    },
    /// Bad time.
    #[error("fault time `{0}` is not a finite number of seconds >= 0")]
    Time(String),
}

impl std::str::FromStr for Fault {
    type Err = FaultParseError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (kind, at) = s.split_once('@').ok_or_else(|| FaultParseError::Syntax(s.to_owned()))?;
        let kind = FaultKind::ALL
            .into_iter()
            .find(|k| k.name() == kind)
            .ok_or_else(|| FaultParseError::Kind { kind: kind.to_owned() })?;
        let at: f64 = at.parse().map_err(|_| FaultParseError::Time(at.to_owned()))?;
        if !(at.is_finite() && at >= 0.0) {
            return Err(FaultParseError::Time(at.to_string()));
        }
        Ok(Self { kind, at })
    }
}

/// The robot as the controller sees it, one tick at a time.
pub(super) struct World {
    /// The model served.
    pub(super) model: Model,
    /// Controller ticks since the start.
    pub(super) tick: u64,
    /// The motion model.
    pub(super) plant: Box<dyn VirtualPlant>,
    target: [f64; 6],
    in_int: [i32; 48],
    in_double: [f64; 48],
    out_int: [i32; 48],
    out_double: [f64; 48],
    /// `runtime_state`.
    pub(super) runtime_state: u32,
    /// `robot_mode`.
    pub(super) robot_mode: i32,
    safety_mode: i32,
    safety_status_bits: u32,
    /// The recognised program, once one was uploaded.
    pub(super) program: Option<Program>,
    /// The text of the recognised program.
    pub(super) program_text: Option<String>,
    /// The name of the last program uploaded, when it was refused (not this project's).
    pub(super) refused_program: Option<String>,
    io: Io,
    heartbeat_tick: u64,
    faults: Vec<(Fault, Option<u64>)>,
    /// Data packages are no longer sent ([`FaultKind::Stall`]).
    pub(super) stalled: bool,
    frozen_timestamp: Option<f64>,
    nan_force: bool,
    force_spike: bool,
    /// Lines for the virtual robot's log (program uploads, starts and stops, faults), taken by
    /// [`World::take_events`]; at most [`MAX_EVENTS`] wait, the rest are counted in `dropped_events`.
    events: Vec<String>,
    dropped_events: u64,
}

/// The most log lines a [`World`] keeps until they are taken.
const MAX_EVENTS: usize = 64;

impl World {
    /// A world at tick 0: the plant at rest where it is, no program, every mode normal.
    pub(super) fn new(model: Model, faults: &[Fault], plant: Box<dyn VirtualPlant>) -> Self {
        Self {
            model,
            tick: 0,
            target: plant.pose(),
            plant,
            in_int: [0; 48],
            in_double: [0.0; 48],
            out_int: [0; 48],
            out_double: [0.0; 48],
            runtime_state: runtime_state::STOPPED,
            robot_mode: ROBOT_MODE_RUNNING,
            safety_mode: SAFETY_MODE_NORMAL,
            safety_status_bits: SAFETY_BIT_NORMAL,
            program: None,
            program_text: None,
            refused_program: None,
            io: Io::new(),
            heartbeat_tick: 0,
            faults: faults.iter().map(|f| (*f, None)).collect(),
            stalled: false,
            frozen_timestamp: None,
            nan_force: false,
            force_spike: false,
            events: Vec::new(),
            dropped_events: 0,
        }
    }

    /// Queues one line for the log.
    fn event(&mut self, line: String) {
        if self.events.len() < MAX_EVENTS {
            self.events.push(line);
        } else {
            self.dropped_events += 1;
        }
    }

    /// The log lines queued since the last call, oldest first, and a line counting those that
    /// did not fit.
    pub(super) fn take_events(&mut self) -> Vec<String> {
        let mut out = std::mem::take(&mut self.events);
        if self.dropped_events > 0 {
            out.push(format!("{} more events not logged (queue full)", self.dropped_events));
            self.dropped_events = 0;
        }
        out
    }

    /// Adds a fault, to fire at its time (at the next tick if that time has passed).
    pub(super) fn inject(&mut self, fault: Fault) {
        self.faults.push((fault, None));
    }

    /// Controller time, s.
    pub(super) fn time(&self) -> f64 {
        self.tick as f64 / self.model.rate()
    }

    /// One controller cycle: faults, the program, the plant. Returns whether a
    /// [`FaultKind::Drop`] fired: every RTDE connection is then to be closed.
    #[must_use]
    pub(super) fn advance(&mut self) -> bool {
        self.tick += 1;
        let dropped = self.fire_faults();
        self.run_program();
        let dt = 1.0 / self.model.rate();
        let target = self.target;
        self.plant.step(&target, dt);
        dropped
    }

    /// Fires the faults due at this tick; returns whether one of them was a drop.
    fn fire_faults(&mut self) -> bool {
        let time = self.time();
        let tick = self.tick;
        let mut fire = Vec::new();
        for (fault, fired) in &mut self.faults {
            if fired.is_none() && time + 1e-9 >= fault.at {
                *fired = Some(tick);
                fire.push(fault.kind);
            }
        }
        let mut dropped = false;
        for kind in fire {
            self.event(format!("fault `{}` injected at t = {:.3} s", kind.name(), self.time()));
            match kind {
                FaultKind::Drop => dropped = true,
                FaultKind::Stall => self.stalled = true,
                FaultKind::ProtectiveStop => {
                    self.safety_mode = SAFETY_MODE_PROTECTIVE_STOP;
                    self.safety_status_bits = SAFETY_BIT_PROTECTIVE_STOP;
                }
                FaultKind::NanForce => self.nan_force = true,
                FaultKind::ForceSpike => self.force_spike = true,
                FaultKind::FrozenTimestamp => {
                    self.frozen_timestamp = Some((tick - 1) as f64 / self.model.rate())
                }
            }
        }
        dropped
    }

    /// The program's cycle: watchdog, command register, handshake; sets this tick's target.
    fn run_program(&mut self) {
        let tick = self.tick;
        let hold = self.plant.pose();
        match (&self.program, self.runtime_state) {
            (Some(p), runtime_state::PLAYING) => {
                let stale = tick.saturating_sub(self.heartbeat_tick) as f64 / self.model.rate();
                let watchdog = p.watchdog_hz > 0.0 && stale > 1.0 / p.watchdog_hz;
                match self.in_int[p.command_reg] {
                    _ if watchdog => self.stop_program("watchdog: no heartbeat"),
                    _ if self.safety_mode != SAFETY_MODE_NORMAL => self.stop_program("safety stop"),
                    2 => self.stop_program("stop command"),
                    1 => {
                        self.out_int[p.handshake_reg] = 1;
                        let r = p.target_reg;
                        self.target.copy_from_slice(&self.in_double[r..r + 6]);
                    }
                    _ => self.out_int[p.handshake_reg] = 1,
                }
            }
            _ => self.target = hold,
        }
        if self.safety_mode != SAFETY_MODE_NORMAL || self.runtime_state != runtime_state::PLAYING {
            self.target = hold;
        }
    }

    /// Stops the program (command 2, the watchdog, a safety stop or the dashboard's `stop`,
    /// named by `reason` in the log line when a program was playing).
    pub(super) fn stop_program(&mut self, reason: &str) {
        if self.runtime_state == runtime_state::PLAYING {
            let name = self.program.as_ref().map_or("?", |p| p.name.as_str()).to_owned();
            self.event(format!("program `{name}` stopped at t = {:.3} s ({reason})", self.time()));
        }
        if let Some(p) = &self.program {
            self.out_int[p.handshake_reg] = 0;
        }
        self.runtime_state = runtime_state::STOPPED;
        self.target = self.plant.pose();
    }

    /// Text received on the script port (docs/rtde.md §4): runs it when it is this project's
    /// servo program. Another program is refused: it replaces the running one, as on a real
    /// controller, but does not run, so runtime_state is STOPPED; the answer is the line
    /// saying so. Text that is no program is ignored.
    pub(super) fn upload(&mut self, text: String) -> Option<String> {
        let program = parse_program(&text)?;
        let ours = servo_program_name();
        if program.name != ours {
            self.stop_program("another program uploaded");
            let line = format!(
                "refused program `{}` from the script port: only this project's servo program \
                 (`{ours}`, runtime/ur/script/faac_servo.script) runs on the virtual robot",
                program.name
            );
            self.refused_program = Some(program.name);
            return Some(line);
        }
        self.refused_program = None;
        if self.runtime_state == runtime_state::PLAYING {
            let old = self.program.as_ref().map_or("?", |p| p.name.as_str()).to_owned();
            self.event(format!("program `{old}` replaced by an upload at t = {:.3} s", self.time()));
        }
        self.event(format!("program `{}` uploaded ({} bytes)", program.name, text.len()));
        self.event(format!("program `{}` started at t = {:.3} s", program.name, self.time()));
        self.program_text = Some(text);
        self.program = Some(program);
        self.heartbeat_tick = self.tick;
        self.runtime_state = runtime_state::PLAYING;
        None
    }

    /// Controller time at which a fault of this kind fired, if one has.
    pub(super) fn fault_fired_at(&self, kind: FaultKind) -> Option<f64> {
        let rate = self.model.rate();
        self.faults
            .iter()
            .find(|(f, fired)| f.kind == kind && fired.is_some())
            .and_then(|(_, fired)| fired.map(|t| t as f64 / rate))
    }

    /// Whether the virtual robot takes input field `name`: a general-purpose int or double
    /// register, or I/O it reflects in its outputs ([`Io::takes`]). Any other name is
    /// answered `NOT_FOUND` at setup.
    pub(super) fn takes_input(name: &str) -> bool {
        register_index(name, "input_int_register_").is_some()
            || register_index(name, "input_double_register_").is_some()
            || Io::takes(name)
    }

    /// Writes the fields of one input data package, then applies the I/O they touched; the
    /// answer is a line when a value was not applied (out of range).
    pub(super) fn write_inputs<'a>(
        &mut self,
        fields: impl Iterator<Item = (&'a str, Value)>,
    ) -> Option<String> {
        let mut touched = Touched::default();
        for (name, value) in fields {
            let int = register_index(name, "input_int_register_");
            let double = register_index(name, "input_double_register_");
            match (value, int, double) {
                (Value::Int32(v), Some(i), _) => {
                    self.in_int[i] = v;
                    if self.program.as_ref().and_then(|p| p.heartbeat_reg) == Some(i) {
                        self.heartbeat_tick = self.tick;
                    }
                }
                (Value::Double(v), _, Some(i)) => self.in_double[i] = v,
                _ => {
                    if let Some(group) = self.io.write(name, value) {
                        touched.add(group);
                    }
                }
            }
        }
        self.io.apply(touched)
    }

    /// The value of output field `name` of type `t` at this tick.
    pub(super) fn output(&self, name: &str, t: DataType) -> Value {
        let register = |prefix: &str| register_index(name, prefix);
        let force = || {
            let mut f = self.plant.force();
            if self.force_spike {
                f[2] += FORCE_SPIKE_N;
            }
            if self.nan_force {
                f = [f64::NAN; 6];
            }
            f
        };
        let program_running = self.runtime_state == runtime_state::PLAYING;
        match name {
            "timestamp" => Value::Double(self.frozen_timestamp.unwrap_or_else(|| self.time())),
            "actual_TCP_pose" => Value::Vector6d(self.plant.pose()),
            "actual_TCP_speed" => Value::Vector6d(self.plant.speed()),
            "actual_TCP_force" | "ft_raw_wrench" => Value::Vector6d(force()),
            "target_TCP_pose" => Value::Vector6d(self.target),
            "robot_mode" => Value::Int32(self.robot_mode),
            "safety_mode" | "safety_status" => Value::Int32(self.safety_mode),
            "safety_status_bits" => Value::Uint32(self.safety_status_bits),
            "runtime_state" => Value::Uint32(self.runtime_state),
            "robot_status_bits" => Value::Uint32(
                u32::from(self.robot_mode >= ROBOT_MODE_POWER_ON) | (u32::from(program_running) << 1),
            ),
            // The plant does not slow down with the speed slider (target_speed_fraction).
            "speed_scaling" => Value::Double(1.0),
            _ => {
                if let Some(v) = self.io.output(name) {
                    v
                } else if let Some(i) = register("output_int_register_") {
                    Value::Int32(self.out_int[i])
                } else if let Some(i) = register("output_double_register_") {
                    Value::Double(self.out_double[i])
                } else if let Some(i) = register("input_int_register_") {
                    Value::Int32(self.in_int[i])
                } else if let Some(i) = register("input_double_register_") {
                    Value::Double(self.in_double[i])
                } else {
                    Value::zero(t)
                }
            }
        }
    }
}

/// Index `N` of register `{prefix}N`, N in 0..48.
fn register_index(name: &str, prefix: &str) -> Option<usize> {
    name.strip_prefix(prefix).and_then(|i| i.parse::<usize>().ok()).filter(|i| *i < 48)
}
