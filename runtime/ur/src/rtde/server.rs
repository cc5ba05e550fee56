//! The virtual robot: an RTDE server, a script port and a minimal dashboard, on loopback.
//!
//! It behaves as ur_rtde and the official Python client expect (docs/rtde.md §§2–3): exactly one
//! reply per request with the request's type, nothing unsolicited before the 'S' reply,
//! input recipe ids sequential from 1 per connection, 'v' answered any number of times,
//! trailing commas tolerated, `NOT_FOUND` with recipe id 0, `IN_USE` when another connection
//! owns an input, and the UR type of every field.
//!
//! Time is a controller tick counter: `timestamp = tick / rate` (125 Hz for the CB3 UR10,
//! 500 Hz for the UR10e). In real-time mode a ticker thread advances it at the model's rate
//! and sends each started connection its package every `rate / frequency` ticks, right after
//! the advance (one wake-up per cycle; a late ticker catches up tick by tick). In lockstep mode
//! (tests) there is no ticker: every input data package advances one tick and is answered by
//! one output data package, so tests synchronise on packages, never on sleeps.
//!
//! When a program uploaded to the script port is recognised (`def name():` … `end`), it is
//! "run": runtime_state becomes PLAYING and its `global *_reg = N` lines and
//! `rtde_set_watchdog` call tell which registers carry the target pose, the command and the
//! heartbeat. Command 1 servos the plant to the target, command 2 stops the program.

use std::collections::HashMap;
use std::io::{BufRead, BufReader, ErrorKind, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use thiserror::Error;

use super::codec::{
    input_type, output_type, ControllerVersion, DataType, FieldType, Framer, ProtocolVersion, Recipe, Reply,
    Request, Value,
};
use super::plant::{TrackingContactPlant, VirtualPlant};

pub use super::modes::{
    runtime_state, ROBOT_MODE_RUNNING, SAFETY_BIT_EMERGENCY_STOP, SAFETY_BIT_NORMAL,
    SAFETY_BIT_PROTECTIVE_STOP, SAFETY_MODE_NORMAL, SAFETY_MODE_PROTECTIVE_STOP,
};
use super::modes::{ROBOT_MODE_IDLE, ROBOT_MODE_POWER_OFF, ROBOT_MODE_POWER_ON};

/// The robot model served.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// CB3 UR10, controller 3.15, 125 Hz.
    Ur10,
    /// e-Series UR10e, controller 5.15, 500 Hz.
    Ur10e,
}

impl Model {
    /// Controller version reported by 'v'.
    pub fn version(self) -> ControllerVersion {
        let (major, minor) = match self {
            Self::Ur10 => (3, 15),
            Self::Ur10e => (5, 15),
        };
        ControllerVersion { major, minor, bugfix: 0, build: 0 }
    }

    /// Controller rate in Hz.
    pub fn rate(self) -> f64 {
        match self {
            Self::Ur10 => 125.0,
            Self::Ur10e => 500.0,
        }
    }

    /// Parses `ur10` or `ur10e`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "ur10" => Some(Self::Ur10),
            "ur10e" => Some(Self::Ur10e),
            _ => None,
        }
    }

    /// Whether the controller has this output field (CB3 3.15 lacks `ft_raw_wrench`).
    fn has_output(self, name: &str) -> bool {
        match name {
            "ft_raw_wrench" => self == Self::Ur10e,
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

/// Errors starting the virtual robot.
#[derive(Debug, Error)]
pub enum ServerError {
    /// Refused to listen on a non-loopback address.
    #[error("refusing to listen on non-loopback address {0} (pass --allow-remote to override)")]
    Remote(SocketAddr),
    /// Could not bind.
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// Address.
        addr: SocketAddr,
        /// Cause.
        source: std::io::Error,
    },
    /// Could not start a thread.
    #[error("cannot start a server thread: {0}")]
    Thread(std::io::Error),
}

/// Configuration of the virtual robot.
pub struct ServerConfig {
    /// Robot model.
    pub model: Model,
    /// Faults to inject.
    pub faults: Vec<Fault>,
    /// Lockstep mode (one output package per input package, no real-time ticker).
    pub lockstep: bool,
    /// Highest protocol version accepted (2; 1 to exercise a client's fallback).
    pub max_protocol: u16,
    /// Allow binding non-loopback addresses.
    pub allow_remote: bool,
    /// The motion model.
    pub plant: Box<dyn VirtualPlant>,
}

/// Initial TCP pose of the default plant: 0.2 m above the contact plane at z = 0.
pub const HOME_POSE: [f64; 6] = [0.5, 0.0, 0.2, 0.0, std::f64::consts::PI, 0.0];

impl ServerConfig {
    /// Defaults: real-time, protocol 2, loopback only, the placeholder plant at
    /// [`HOME_POSE`] with 20 Hz bandwidth and a 10 kN/m plane at z = 0.
    pub fn new(model: Model) -> Self {
        Self {
            model,
            faults: Vec::new(),
            lockstep: false,
            max_protocol: 2,
            allow_remote: false,
            plant: Box::new(TrackingContactPlant::new(HOME_POSE, 20.0, 0.0, 1.0e4)),
        }
    }
}

impl std::fmt::Debug for ServerConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ServerConfig")
            .field("model", &self.model)
            .field("faults", &self.faults)
            .field("lockstep", &self.lockstep)
            .field("max_protocol", &self.max_protocol)
            .finish_non_exhaustive()
    }
}

/// Registers used by a recognised program.
#[derive(Debug, Clone, PartialEq)]
pub struct Program {
    /// Name after `def`.
    pub name: String,
    /// First of six input double registers holding the target pose.
    pub target_reg: usize,
    /// Input int register with the command (1 servo, 2 stop).
    pub command_reg: usize,
    /// Input int register watched by `rtde_set_watchdog`, if any.
    pub heartbeat_reg: Option<usize>,
    /// Output int register set to 1 while the program runs.
    pub handshake_reg: usize,
    /// Watchdog minimum frequency, Hz (0 = none).
    pub watchdog_hz: f64,
}

/// Recognises an uploaded program: `def name():` first, `end` last.
pub fn parse_program(text: &str) -> Option<Program> {
    let lines: Vec<&str> =
        text.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('#')).collect();
    let name = lines.first()?.strip_prefix("def ")?.strip_suffix("():")?.trim().to_owned();
    if *lines.last()? != "end" || name.is_empty() {
        return None;
    }
    let mut p = Program {
        name,
        target_reg: 24,
        command_reg: 24,
        heartbeat_reg: None,
        handshake_reg: 24,
        watchdog_hz: 0.0,
    };
    for line in &lines {
        let line = line.strip_prefix("global ").unwrap_or(line);
        if let Some((key, value)) = line.split_once('=') {
            let value = value.trim().parse::<usize>().ok().filter(|v| *v < 48);
            match (key.trim(), value) {
                ("target_reg", Some(v)) if v + 6 <= 48 => p.target_reg = v,
                ("command_reg", Some(v)) => p.command_reg = v,
                ("heartbeat_reg", Some(v)) => p.heartbeat_reg = Some(v),
                ("handshake_reg", Some(v)) => p.handshake_reg = v,
                _ => {}
            }
        }
        if let Some(args) = line.strip_prefix("rtde_set_watchdog(") {
            if let Some(hz) = args.split(',').nth(1).and_then(|s| s.trim().parse::<f64>().ok()) {
                p.watchdog_hz = hz;
            }
        }
    }
    Some(p)
}

struct World {
    model: Model,
    tick: u64,
    plant: Box<dyn VirtualPlant>,
    target: [f64; 6],
    in_int: [i32; 48],
    in_double: [f64; 48],
    out_int: [i32; 48],
    out_double: [f64; 48],
    runtime_state: u32,
    robot_mode: i32,
    safety_mode: i32,
    safety_status_bits: u32,
    program: Option<Program>,
    program_text: Option<String>,
    heartbeat_tick: u64,
    faults: Vec<(Fault, Option<u64>)>,
    stalled: bool,
    frozen_timestamp: Option<f64>,
    nan_force: bool,
    force_spike: bool,
    owners: HashMap<String, u64>,
    rtde_streams: Vec<(u64, TcpStream)>,
    other_streams: Vec<(u64, TcpStream)>,
}

impl World {
    fn time(&self) -> f64 {
        self.tick as f64 / self.model.rate()
    }

    /// One controller cycle: faults, the program, the plant.
    fn advance(&mut self) {
        self.tick += 1;
        let time = self.time();
        let tick = self.tick;
        let mut fire = Vec::new();
        for (fault, fired) in &mut self.faults {
            if fired.is_none() && time + 1e-9 >= fault.at {
                *fired = Some(tick);
                fire.push(fault.kind);
            }
        }
        for kind in fire {
            match kind {
                FaultKind::Drop => {
                    for (_, s) in self.rtde_streams.drain(..) {
                        let _ = s.shutdown(Shutdown::Both);
                    }
                }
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
        let hold = self.plant.pose();
        match (&self.program, self.runtime_state) {
            (Some(p), runtime_state::PLAYING) => {
                let stale = tick.saturating_sub(self.heartbeat_tick) as f64 / self.model.rate();
                let watchdog = p.watchdog_hz > 0.0 && stale > 1.0 / p.watchdog_hz;
                match self.in_int[p.command_reg] {
                    _ if watchdog || self.safety_mode != SAFETY_MODE_NORMAL => self.stop_program(),
                    2 => self.stop_program(),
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
        let dt = 1.0 / self.model.rate();
        let target = self.target;
        self.plant.step(&target, dt);
    }

    fn stop_program(&mut self) {
        if let Some(p) = &self.program {
            self.out_int[p.handshake_reg] = 0;
        }
        self.runtime_state = runtime_state::STOPPED;
        self.target = self.plant.pose();
    }

    fn start_program(&mut self, text: String, program: Program) {
        self.program_text = Some(text);
        self.program = Some(program);
        self.heartbeat_tick = self.tick;
        self.runtime_state = runtime_state::PLAYING;
    }

    fn write_input(&mut self, name: &str, value: Value) {
        let register = |prefix: &str| {
            name.strip_prefix(prefix).and_then(|i| i.parse::<usize>().ok()).filter(|i| *i < 48)
        };
        match value {
            Value::Int32(v) => {
                if let Some(i) = register("input_int_register_") {
                    self.in_int[i] = v;
                    if self.program.as_ref().and_then(|p| p.heartbeat_reg) == Some(i) {
                        self.heartbeat_tick = self.tick;
                    }
                }
            }
            Value::Double(v) => {
                if let Some(i) = register("input_double_register_") {
                    self.in_double[i] = v;
                }
            }
            _ => {}
        }
    }

    fn output(&self, name: &str, t: DataType) -> Value {
        let register = |prefix: &str| {
            name.strip_prefix(prefix).and_then(|i| i.parse::<usize>().ok()).filter(|i| *i < 48)
        };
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
            "speed_scaling" | "target_speed_fraction" => Value::Double(1.0),
            _ => {
                if let Some(i) = register("output_int_register_") {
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

struct Shared {
    world: Mutex<World>,
    /// The streaming (real-time mode) RTDE connections; the ticker sends their packages.
    links: Mutex<Vec<Arc<Link>>>,
    shutdown: AtomicBool,
    lockstep: bool,
    max_protocol: u16,
    next_conn: AtomicU64,
}

impl Shared {
    fn world(&self) -> MutexGuard<'_, World> {
        // A poisoned lock means a server thread panicked; the data is still usable.
        self.world.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn links(&self) -> MutexGuard<'_, Vec<Arc<Link>>> {
        self.links.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// A running virtual robot. Dropping it stops it.
pub struct VirtualRobot {
    /// RTDE address.
    pub rtde_addr: SocketAddr,
    /// Script port address.
    pub script_addr: SocketAddr,
    /// Dashboard address.
    pub dashboard_addr: SocketAddr,
    shared: Arc<Shared>,
    threads: Vec<JoinHandle<()>>,
}

/// Where to listen.
#[derive(Debug, Clone, Copy)]
pub struct Listen {
    /// RTDE (30004).
    pub rtde: SocketAddr,
    /// Script port (30002).
    pub script: SocketAddr,
    /// Dashboard (29999).
    pub dashboard: SocketAddr,
}

impl Listen {
    /// All three on `ip` with free ports (port 0), for tests.
    pub fn any_port(ip: std::net::IpAddr) -> Self {
        let a = SocketAddr::new(ip, 0);
        Self { rtde: a, script: a, dashboard: a }
    }
}

fn bind(addr: SocketAddr, allow_remote: bool) -> Result<TcpListener, ServerError> {
    if !addr.ip().is_loopback() && !allow_remote {
        return Err(ServerError::Remote(addr));
    }
    TcpListener::bind(addr).map_err(|source| ServerError::Bind { addr, source })
}

fn local(l: &TcpListener, addr: SocketAddr) -> Result<SocketAddr, ServerError> {
    l.local_addr().map_err(|source| ServerError::Bind { addr, source })
}

impl VirtualRobot {
    /// Binds the three ports and starts serving.
    pub fn start(config: ServerConfig, listen: Listen) -> Result<Self, ServerError> {
        let rtde = bind(listen.rtde, config.allow_remote)?;
        let script = bind(listen.script, config.allow_remote)?;
        let dashboard = bind(listen.dashboard, config.allow_remote)?;
        let world = World {
            model: config.model,
            tick: 0,
            target: config.plant.pose(),
            plant: config.plant,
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
            heartbeat_tick: 0,
            faults: config.faults.iter().map(|f| (*f, None)).collect(),
            stalled: false,
            frozen_timestamp: None,
            nan_force: false,
            force_spike: false,
            owners: HashMap::new(),
            rtde_streams: Vec::new(),
            other_streams: Vec::new(),
        };
        let shared = Arc::new(Shared {
            world: Mutex::new(world),
            links: Mutex::new(Vec::new()),
            shutdown: AtomicBool::new(false),
            lockstep: config.lockstep,
            max_protocol: config.max_protocol,
            next_conn: AtomicU64::new(1),
        });
        let mut robot = Self {
            rtde_addr: local(&rtde, listen.rtde)?,
            script_addr: local(&script, listen.script)?,
            dashboard_addr: local(&dashboard, listen.dashboard)?,
            shared: Arc::clone(&shared),
            threads: Vec::new(),
        };
        let spawn = |name: &str, f: Box<dyn FnOnce() + Send>| {
            std::thread::Builder::new().name(name.to_owned()).spawn(f).map_err(ServerError::Thread)
        };
        let s = Arc::clone(&shared);
        robot.threads.push(spawn("vr-rtde", Box::new(move || accept_loop(&s, rtde, serve_rtde)))?);
        let s = Arc::clone(&shared);
        robot.threads.push(spawn("vr-script", Box::new(move || accept_loop(&s, script, serve_script)))?);
        let s = Arc::clone(&shared);
        robot
            .threads
            .push(spawn("vr-dashboard", Box::new(move || accept_loop(&s, dashboard, serve_dashboard)))?);
        if !config.lockstep {
            let s = Arc::clone(&shared);
            robot.threads.push(spawn("vr-ticker", Box::new(move || ticker(&s)))?);
        }
        Ok(robot)
    }

    /// Controller time at which a fault fired, if it has.
    pub fn fault_fired_at(&self, kind: FaultKind) -> Option<f64> {
        let w = self.shared.world();
        let rate = w.model.rate();
        w.faults
            .iter()
            .find(|(f, fired)| f.kind == kind && fired.is_some())
            .and_then(|(_, fired)| fired.map(|t| t as f64 / rate))
    }

    /// Current runtime_state.
    pub fn runtime_state(&self) -> u32 {
        self.shared.world().runtime_state
    }

    /// The last program text uploaded and recognised.
    pub fn program_text(&self) -> Option<String> {
        self.shared.world().program_text.clone()
    }

    /// The recognised program.
    pub fn program(&self) -> Option<Program> {
        self.shared.world().program.clone()
    }

    /// Current plant pose.
    pub fn pose(&self) -> [f64; 6] {
        self.shared.world().plant.pose()
    }

    /// Controller time, s.
    pub fn time(&self) -> f64 {
        self.shared.world().time()
    }

    /// Stops all threads and closes all connections.
    pub fn shutdown(&mut self) {
        if self.shared.shutdown.swap(true, Ordering::SeqCst) {
            return;
        }
        {
            let mut w = self.shared.world();
            for (_, s) in w.rtde_streams.drain(..) {
                let _ = s.shutdown(Shutdown::Both);
            }
            for (_, s) in w.other_streams.drain(..) {
                let _ = s.shutdown(Shutdown::Both);
            }
        }
        // Wake the accept loops; if one cannot be woken, leave its thread detached rather
        // than block here (it ends with the process).
        let woken = [self.rtde_addr, self.script_addr, self.dashboard_addr]
            .iter()
            .all(|addr| TcpStream::connect_timeout(addr, Duration::from_millis(500)).is_ok());
        for t in self.threads.drain(..) {
            if woken {
                let _ = t.join();
            }
        }
    }
}

impl Drop for VirtualRobot {
    fn drop(&mut self) {
        self.shutdown();
    }
}

fn accept_loop(shared: &Arc<Shared>, listener: TcpListener, serve: fn(Arc<Shared>, TcpStream)) {
    for stream in listener.incoming() {
        if shared.shutdown.load(Ordering::SeqCst) {
            return;
        }
        let Ok(stream) = stream else { continue };
        let s = Arc::clone(shared);
        let _ = std::thread::Builder::new().name("vr-conn".into()).spawn(move || serve(s, stream));
    }
}

/// How long before each tick the ticker stops sleeping and spins.
const SPIN: Duration = Duration::from_micros(300);

fn ticker(shared: &Arc<Shared>) {
    let period = Duration::from_secs_f64(1.0 / shared.world().model.rate());
    let mut next = Instant::now() + period;
    while !shared.shutdown.load(Ordering::SeqCst) {
        let now = Instant::now();
        if next > now {
            // Sleep to shortly before the tick, then spin: a sleeping thread wakes up late by
            // tens to hundreds of µs (more on a virtual machine), a controller's clock does not.
            if next - now > SPIN {
                std::thread::sleep(next - now - SPIN);
            }
            while Instant::now() < next {
                std::hint::spin_loop();
            }
        } else if now - next > period * 20 {
            next = now;
        }
        next += period;
        let tick = {
            let mut world = shared.world();
            world.advance();
            world.tick
        };
        // Every due connection gets this tick's package from this thread, right after the
        // advance: one wake-up per cycle, and a package per tick even when the thread was late
        // (it then catches up tick by tick, as the controller's real-time loop does).
        let links: Vec<Arc<Link>> = shared.links().clone();
        for link in links {
            let due = {
                let c = link.conn();
                c.started && !c.closed && tick % c.decimation == 0
            };
            if due && !send_data(shared, &link) {
                // A client that does not read is cut off, as a controller does.
                link.conn().closed = true;
                let _ = link.writer.lock().unwrap_or_else(|e| e.into_inner()).shutdown(Shutdown::Both);
            }
        }
    }
}

/// Per-connection RTDE state shared by the connection's reader and the ticker (which streams).
struct Conn {
    id: u64,
    protocol: ProtocolVersion,
    outputs: Option<Recipe>,
    decimation: u64,
    inputs: Vec<Recipe>,
    started: bool,
    closed: bool,
}

struct Link {
    conn: Mutex<Conn>,
    writer: Mutex<TcpStream>,
}

impl Link {
    fn conn(&self) -> MutexGuard<'_, Conn> {
        self.conn.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn send(&self, reply: &Reply, protocol: ProtocolVersion) -> bool {
        let Ok(bytes) = reply.encode(protocol) else { return false };
        let mut w = self.writer.lock().unwrap_or_else(|e| e.into_inner());
        w.write_all(&bytes).is_ok()
    }
}

/// Builds the data package of a connection from the world, `None` if stalled or no recipe.
fn data_package(world: &World, conn: &Conn) -> Option<Reply> {
    if world.stalled {
        return None;
    }
    let recipe = conn.outputs.as_ref()?;
    let values: Vec<Value> = recipe.fields.iter().map(|(n, t)| world.output(n, *t)).collect();
    let payload = recipe.encode(&values).ok()?;
    Some(Reply::Data { recipe_id: (conn.protocol == ProtocolVersion::V2).then_some(recipe.id), payload })
}

fn serve_rtde(shared: Arc<Shared>, stream: TcpStream) {
    let _ = stream.set_nodelay(true);
    let Ok(writer) = stream.try_clone() else { return };
    let id = shared.next_conn.fetch_add(1, Ordering::SeqCst);
    if let Ok(s) = stream.try_clone() {
        shared.world().rtde_streams.push((id, s));
    }
    let link = Arc::new(Link {
        conn: Mutex::new(Conn {
            id,
            protocol: ProtocolVersion::V2,
            outputs: None,
            decimation: 1,
            inputs: Vec::new(),
            started: false,
            closed: false,
        }),
        writer: Mutex::new(writer),
    });
    if !shared.lockstep {
        // A client that stops reading must not block the ticker for long.
        let _ = link.writer.lock().unwrap_or_else(|e| e.into_inner()).set_write_timeout(Some(WRITE_TIMEOUT));
        shared.links().push(Arc::clone(&link));
    }
    read_loop(&shared, &link, stream);
    link.conn().closed = true;
    shared.links().retain(|l| l.conn().id != id);
    {
        let mut w = shared.world();
        w.owners.retain(|_, owner| *owner != id);
        w.rtde_streams.retain(|(i, _)| *i != id);
    }
}

/// How long the ticker waits for a client's socket to take a package before cutting it off.
const WRITE_TIMEOUT: Duration = Duration::from_millis(100);

fn read_loop(shared: &Shared, link: &Link, mut stream: TcpStream) {
    let mut framer = Framer::new();
    let mut buf = [0u8; 4096];
    loop {
        let n = match stream.read(&mut buf) {
            Ok(0) => return,
            Ok(n) => n,
            Err(e) if e.kind() == ErrorKind::Interrupted => continue,
            Err(_) => return,
        };
        framer.push(&buf[..n]);
        loop {
            let raw = match framer.next_package() {
                Ok(Some(raw)) => raw,
                Ok(None) => break,
                Err(_) => return,
            };
            let protocol = link.conn().protocol;
            let Ok(req) = Request::decode(protocol, &raw) else { return };
            if !handle(shared, link, req) {
                return;
            }
        }
    }
}

/// Answers one request; `false` closes the connection.
fn handle(shared: &Shared, link: &Link, req: Request) -> bool {
    let model = shared.world().model;
    let protocol = link.conn().protocol;
    let reply = match req {
        Request::RequestProtocolVersion { version } => {
            let accepted = (1..=shared.max_protocol).contains(&version);
            if accepted {
                if let Some(v) = ProtocolVersion::from_number(version) {
                    link.conn().protocol = v;
                }
            }
            // The reply goes out in the version that was in force when asked.
            return link.send(&Reply::ProtocolVersion { accepted }, protocol);
        }
        Request::GetUrcontrolVersion => Reply::UrcontrolVersion(model.version()),
        Request::SetupOutputs { frequency, names } => {
            let types: Vec<FieldType> = names
                .iter()
                .map(|n| match output_type(n) {
                    Some(t) if model.has_output(n) => FieldType::Type(t),
                    _ => FieldType::NotFound,
                })
                .collect();
            let ok = types.iter().all(|t| matches!(t, FieldType::Type(_)));
            let mut conn = link.conn();
            if ok {
                let frequency =
                    frequency.filter(|f| *f > 0.0 && f.is_finite()).unwrap_or(model.rate()).min(model.rate());
                conn.decimation = ((model.rate() / frequency).round() as u64).max(1);
                conn.outputs = Some(Recipe {
                    id: 1,
                    fields: names
                        .iter()
                        .zip(&types)
                        .filter_map(|(n, t)| match t {
                            FieldType::Type(t) => Some((n.clone(), *t)),
                            _ => None,
                        })
                        .collect(),
                });
            }
            Reply::SetupOutputs { recipe_id: Some(if ok { 1 } else { 0 }), types }
        }
        Request::SetupInputs { names } => {
            // Lock order everywhere: world, then conn.
            let mut world = shared.world();
            let mut conn = link.conn();
            let types: Vec<FieldType> = names
                .iter()
                .map(|n| match input_type(n) {
                    None => FieldType::NotFound,
                    Some(_) if world.owners.get(n).is_some_and(|o| *o != conn.id) => FieldType::InUse,
                    Some(t) => FieldType::Type(t),
                })
                .collect();
            let ok = !names.is_empty() && types.iter().all(|t| matches!(t, FieldType::Type(_)));
            let mut recipe_id = 0;
            if ok {
                recipe_id = u8::try_from(conn.inputs.len() + 1).unwrap_or(0);
                for n in &names {
                    world.owners.insert(n.clone(), conn.id);
                }
                let fields = names
                    .iter()
                    .zip(&types)
                    .filter_map(|(n, t)| match t {
                        FieldType::Type(t) => Some((n.clone(), *t)),
                        _ => None,
                    })
                    .collect();
                conn.inputs.push(Recipe { id: recipe_id, fields });
            }
            Reply::SetupInputs { recipe_id, types }
        }
        Request::Start => {
            let accepted = link.conn().outputs.is_some();
            if !link.send(&Reply::Start { accepted }, protocol) {
                return false;
            }
            if accepted {
                link.conn().started = true;
                if shared.lockstep {
                    return send_data(shared, link);
                }
            }
            return true;
        }
        Request::Pause => {
            link.conn().started = false;
            Reply::Pause { accepted: true }
        }
        Request::Data { recipe_id, payload } => {
            let values = {
                let conn = link.conn();
                conn.inputs
                    .iter()
                    .find(|r| r.id == recipe_id)
                    .and_then(|r| r.decode(&payload).ok().map(|v| (r.fields.clone(), v)))
            };
            if let Some((fields, values)) = values {
                let mut world = shared.world();
                for ((name, _), v) in fields.iter().zip(values) {
                    world.write_input(name, v);
                }
            }
            if shared.lockstep && link.conn().started {
                shared.world().advance();
                return send_data(shared, link);
            }
            return true;
        }
        Request::Text(_) => return true,
    };
    link.send(&reply, protocol)
}

fn send_data(shared: &Shared, link: &Link) -> bool {
    let (package, protocol) = {
        let world = shared.world();
        let conn = link.conn();
        (data_package(&world, &conn), conn.protocol)
    };
    match package {
        Some(p) => link.send(&p, protocol),
        None => true,
    }
}

/// A script or dashboard connection, registered for shutdown while it lives.
struct Registered<'a> {
    shared: &'a Shared,
    id: u64,
}

impl Drop for Registered<'_> {
    fn drop(&mut self) {
        self.shared.world().other_streams.retain(|(i, _)| *i != self.id);
    }
}

fn register<'a>(shared: &'a Shared, stream: &TcpStream) -> Registered<'a> {
    let id = shared.next_conn.fetch_add(1, Ordering::SeqCst);
    if let Ok(s) = stream.try_clone() {
        shared.world().other_streams.push((id, s));
    }
    Registered { shared, id }
}

fn serve_script(shared: Arc<Shared>, mut stream: TcpStream) {
    let _registered = register(&shared, &stream);
    let mut text = Vec::new();
    let mut buf = [0u8; 8192];
    loop {
        match stream.read(&mut buf) {
            Ok(0) | Err(_) => break,
            Ok(n) => text.extend_from_slice(&buf[..n]),
        }
        if text.len() > 1 << 20 {
            return;
        }
        if let Ok(t) = std::str::from_utf8(&text) {
            if t.trim_end().ends_with("\nend") && parse_program(t).is_some() {
                break;
            }
        }
    }
    let text = String::from_utf8_lossy(&text).into_owned();
    if let Some(program) = parse_program(&text) {
        shared.world().start_program(text, program);
    }
}

fn serve_dashboard(shared: Arc<Shared>, stream: TcpStream) {
    let Ok(mut writer) = stream.try_clone() else { return };
    let _registered = register(&shared, &stream);
    if writer.write_all(b"Connected: Universal Robots Dashboard Server\n").is_err() {
        return;
    }
    let mut reader = BufReader::new(stream);
    let mut line = String::new();
    loop {
        line.clear();
        match reader.read_line(&mut line) {
            Ok(0) | Err(_) => return,
            Ok(_) => {}
        }
        let answer = dashboard_answer(&shared, line.trim());
        if writer.write_all(answer.as_bytes()).is_err() || writer.write_all(b"\n").is_err() {
            return;
        }
    }
}

fn dashboard_answer(shared: &Shared, command: &str) -> String {
    let mut w = shared.world();
    let v = w.model.version();
    match command {
        "PolyscopeVersion" => {
            format!("URSoftware {}.{}.{}.{} (faac virtual robot)", v.major, v.minor, v.bugfix, v.build)
        }
        "get serial number" => "20250000001".into(),
        "is in remote control" => "true".into(),
        "stop" => {
            w.stop_program();
            "Stopped".into()
        }
        "power on" => {
            w.robot_mode = ROBOT_MODE_IDLE;
            "Powering on".into()
        }
        "brake release" => {
            w.robot_mode = ROBOT_MODE_RUNNING;
            "Brake releasing".into()
        }
        "robotmode" => {
            let name = match w.robot_mode {
                ROBOT_MODE_POWER_OFF => "POWER_OFF",
                ROBOT_MODE_POWER_ON => "POWER_ON",
                ROBOT_MODE_IDLE => "IDLE",
                ROBOT_MODE_RUNNING => "RUNNING",
                _ => "BOOTING",
            };
            format!("Robotmode: {name}")
        }
        "programState" => {
            let name = w.program.as_ref().map_or("<unnamed>", |p| p.name.as_str()).to_owned();
            let state = if w.runtime_state == runtime_state::PLAYING { "PLAYING" } else { "STOPPED" };
            format!("{state} {name}")
        }
        other => format!("could not understand: '{other}'"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fault_syntax() {
        assert_eq!("stall@0.5".parse::<Fault>().unwrap(), Fault { kind: FaultKind::Stall, at: 0.5 });
        assert_eq!(
            "melt@1".parse::<Fault>().unwrap_err().to_string(),
            "unknown fault kind `melt` (known: drop, stall, protective-stop, nan-force, force-spike, frozen-timestamp)"
        );
        assert_eq!("drop".parse::<Fault>().unwrap_err().to_string(), "fault `drop` is not KIND@SECONDS");
        assert!("drop@-1".parse::<Fault>().is_err());
        assert!("drop@nan".parse::<Fault>().is_err());
    }

    #[test]
    fn program_recognition() {
        let p = parse_program("def prog():\n  global target_reg = 30\n  global command_reg = 31\n  global heartbeat_reg = 32\n  rtde_set_watchdog(\"input_int_register_32\", 10.5, \"stop\")\nend\n").unwrap();
        assert_eq!(
            (p.name.as_str(), p.target_reg, p.command_reg, p.heartbeat_reg, p.watchdog_hz),
            ("prog", 30, 31, Some(32), 10.5)
        );
        assert_eq!(parse_program("textmsg(1)\n"), None);
        assert_eq!(parse_program("def x():\n  sync()\n"), None);
    }

    #[test]
    fn refuses_non_loopback() {
        let l = Listen::any_port("0.0.0.0".parse().unwrap());
        let err = VirtualRobot::start(ServerConfig::new(Model::Ur10e), l).err().unwrap();
        assert_eq!(
            err.to_string(),
            "refusing to listen on non-loopback address 0.0.0.0:0 (pass --allow-remote to override)"
        );
    }
}
