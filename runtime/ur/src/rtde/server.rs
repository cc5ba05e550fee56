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
//! When a program uploaded to the script port is this project's servo program (`def
//! faac_servo():` … `end`, runtime/ur/script/faac_servo.script), it is "run": runtime_state
//! becomes PLAYING and its `global *_reg = N` lines and `rtde_set_watchdog` call tell which
//! registers carry the target pose, the command and the heartbeat. Command 1 servos the plant
//! to the target, command 2 stops the program. Any other program (ur_rtde's `rtde_control`,
//! say) is refused: logged, runtime_state STOPPED, and named by the dashboard's `programState`.
//!
//! What the protocol cannot carry (why a setup was refused, an input value not applied, a
//! refused program) goes to [`ServerConfig::log`], one line each.
//!
//! Two layers. The robot itself is pure: `world` (time, plant, registers, modes, program,
//! faults), `session` (one RTDE connection's state and replies), `program` (the script port's
//! text), `dashboard` (its answer lines) and `control` (the world and its sessions: a request
//! in, replies out; a tick in, the due packages out). This file is the socket layer: the
//! listeners, the accept loops, the ticker thread, the read loops and the writes, which hold
//! the pure layer behind one lock and only move bytes between it and the sockets.

mod control;
mod dashboard;
mod io;
mod program;
mod session;
mod world;

use std::io::{BufRead, BufReader, ErrorKind, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use thiserror::Error;

use super::codec::Framer;
use super::plant::{TrackingContactPlant, VirtualPlant};
use control::UrControl;
use session::Outbound;

pub use super::modes::{
    runtime_state, ROBOT_MODE_RUNNING, SAFETY_BIT_EMERGENCY_STOP, SAFETY_BIT_NORMAL,
    SAFETY_BIT_PROTECTIVE_STOP, SAFETY_MODE_NORMAL, SAFETY_MODE_PROTECTIVE_STOP,
};
pub use program::{parse_program, Program};
pub use world::{Fault, FaultKind, FaultParseError, Model, FORCE_SPIKE_N};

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
    /// Where the virtual robot logs what the protocol cannot carry (a refused setup or
    /// program, an input not applied), one line each; stderr by default.
    pub log: Box<dyn Write + Send>,
}

/// Initial TCP pose of the default plant: 0.2 m above the contact plane at z = 0.
pub const HOME_POSE: [f64; 6] = [0.5, 0.0, 0.2, 0.0, std::f64::consts::PI, 0.0];

impl ServerConfig {
    /// Defaults: real-time, protocol 2, loopback only, the placeholder plant at
    /// [`HOME_POSE`] with 20 Hz bandwidth and a 10 kN/m plane at z = 0, logging to stderr.
    pub fn new(model: Model) -> Self {
        Self {
            model,
            faults: Vec::new(),
            lockstep: false,
            max_protocol: 2,
            allow_remote: false,
            plant: Box::new(TrackingContactPlant::new(HOME_POSE, 20.0, 0.0, 1.0e4)),
            log: Box::new(std::io::stderr()),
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

/// One RTDE connection's socket: a handle to shut it down with, and its writer.
struct Link {
    id: u64,
    socket: TcpStream,
    writer: Mutex<TcpStream>,
}

impl Link {
    /// The writer. A read loop holds it from answering a request to the end of writing the
    /// answer, so the replies (the 'S' reply first) go out before any package the ticker
    /// builds after the request.
    fn writer(&self) -> MutexGuard<'_, TcpStream> {
        self.writer.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// Encodes and writes one package; `false` when either fails.
fn send(writer: &mut TcpStream, out: &Outbound) -> bool {
    let Ok(bytes) = out.reply.encode(out.protocol) else { return false };
    writer.write_all(&bytes).is_ok()
}

struct Shared {
    control: Mutex<UrControl>,
    log: Mutex<Box<dyn Write + Send>>,
    /// Every RTDE connection.
    links: Mutex<Vec<Arc<Link>>>,
    /// The script and dashboard connections, for shutdown.
    others: Mutex<Vec<(u64, TcpStream)>>,
    shutdown: AtomicBool,
    next_conn: AtomicU64,
}

impl Shared {
    /// The pure layer. A poisoned lock (here and below) means a server thread panicked; the
    /// data is still usable.
    fn control(&self) -> MutexGuard<'_, UrControl> {
        self.control.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn links(&self) -> MutexGuard<'_, Vec<Arc<Link>>> {
        self.links.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn others(&self) -> MutexGuard<'_, Vec<(u64, TcpStream)>> {
        self.others.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Writes `line` to the log, if there is one; a log that cannot be written is not an
    /// error of the robot.
    fn log(&self, line: Option<String>) {
        if let Some(line) = line {
            let mut log = self.log.lock().unwrap_or_else(|e| e.into_inner());
            let _ = writeln!(log, "virtual robot: {line}");
        }
    }

    /// Writes each line of `lines` to the log.
    fn log_all(&self, lines: Vec<String>) {
        for line in lines {
            self.log(Some(line));
        }
    }

    fn link(&self, id: u64) -> Option<Arc<Link>> {
        self.links().iter().find(|l| l.id == id).cloned()
    }

    /// Shuts every RTDE connection down (a drop fault); called with the control lock held, so
    /// that no one sees the world after the drop before the connections are closed.
    fn drop_rtde(&self) {
        for link in self.links().iter() {
            let _ = link.socket.shutdown(Shutdown::Both);
        }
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
    pub fn start(mut config: ServerConfig, listen: Listen) -> Result<Self, ServerError> {
        let rtde = bind(listen.rtde, config.allow_remote)?;
        let script = bind(listen.script, config.allow_remote)?;
        let dashboard = bind(listen.dashboard, config.allow_remote)?;
        let lockstep = config.lockstep;
        let log = std::mem::replace(&mut config.log, Box::new(std::io::sink()));
        let shared = Arc::new(Shared {
            log: Mutex::new(log),
            control: Mutex::new(UrControl::new(config)),
            links: Mutex::new(Vec::new()),
            others: Mutex::new(Vec::new()),
            shutdown: AtomicBool::new(false),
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
        if !lockstep {
            let s = Arc::clone(&shared);
            robot.threads.push(spawn("vr-ticker", Box::new(move || ticker(&s)))?);
        }
        Ok(robot)
    }

    /// Injects a fault while the robot runs (at controller time `fault.at`, or at the next
    /// cycle if that time has passed): for tests that fault a run after its connect.
    pub fn inject(&self, fault: Fault) {
        self.shared.control().world.inject(fault);
    }

    /// Controller time at which a fault fired, if it has.
    pub fn fault_fired_at(&self, kind: FaultKind) -> Option<f64> {
        self.shared.control().world.fault_fired_at(kind)
    }

    /// Current runtime_state.
    pub fn runtime_state(&self) -> u32 {
        self.shared.control().world.runtime_state
    }

    /// The last program text uploaded and recognised.
    pub fn program_text(&self) -> Option<String> {
        self.shared.control().world.program_text.clone()
    }

    /// The recognised program.
    pub fn program(&self) -> Option<Program> {
        self.shared.control().world.program.clone()
    }

    /// Current plant pose.
    pub fn pose(&self) -> [f64; 6] {
        self.shared.control().world.plant.pose()
    }

    /// A reader of the plant's TCP pose and contact wrench (base frame, without the injected
    /// force faults) for another thread: the source of a virtual F/T sensor
    /// ([`super::netft_server::VirtualNetFt`]).
    pub fn contact(&self) -> impl FnMut() -> ([f64; 6], [f64; 6]) + Send + 'static {
        let shared = Arc::clone(&self.shared);
        move || {
            let c = shared.control();
            (c.world.plant.pose(), c.world.plant.force())
        }
    }

    /// Controller time, s.
    pub fn time(&self) -> f64 {
        self.shared.control().world.time()
    }

    /// Stops all threads and closes all connections.
    pub fn shutdown(&mut self) {
        if self.shared.shutdown.swap(true, Ordering::SeqCst) {
            return;
        }
        self.shared.drop_rtde();
        for (_, s) in self.shared.others().drain(..) {
            let _ = s.shutdown(Shutdown::Both);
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
    let period = Duration::from_secs_f64(1.0 / shared.control().world.model.rate());
    let mut next = Instant::now() + period;
    let mut late = LateTicks::new(period);
    while !shared.shutdown.load(Ordering::SeqCst) {
        let now = Instant::now();
        shared.log(late.note(now, next));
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
        let (packages, events) = {
            let mut control = shared.control();
            let tick = control.tick();
            if tick.drop_connections {
                shared.drop_rtde();
            }
            (tick.packages, control.world.take_events())
        };
        // Every due connection gets this tick's package from this thread, right after the
        // advance: one wake-up per cycle, and a package per tick even when the thread was late
        // (it then catches up tick by tick, as the controller's real-time loop does).
        for (id, package) in packages {
            let Some(link) = shared.link(id) else { continue };
            if !send(&mut link.writer(), &package) {
                // A client that does not read is cut off, as a controller does.
                shared.control().cut_off(id);
                let _ = link.socket.shutdown(Shutdown::Both);
                shared.log(Some(format!("rtde connection {id} cut off: it does not take its packages")));
            }
        }
        shared.log_all(events);
    }
}

/// The ticker's own lateness: a tick handled more than [`LateTicks::THRESHOLD`] periods after
/// its time is late; the log gets at most one line a second, counting the late ticks since the
/// last line and the worst lateness among them.
struct LateTicks {
    period: Duration,
    count: u64,
    worst: Duration,
    last_line: Option<Instant>,
}

impl LateTicks {
    /// Periods of lateness from which a tick counts as late.
    const THRESHOLD: u32 = 1;

    fn new(period: Duration) -> Self {
        Self { period, count: 0, worst: Duration::ZERO, last_line: None }
    }

    /// Notes the tick due at `due`, handled at `now`; returns the line to log, if one is due.
    fn note(&mut self, now: Instant, due: Instant) -> Option<String> {
        let lateness = now.saturating_duration_since(due);
        if lateness > self.period * Self::THRESHOLD {
            self.count += 1;
            self.worst = self.worst.max(lateness);
        }
        let line_due = self.last_line.is_none_or(|t| now.duration_since(t) >= Duration::from_secs(1));
        if self.count == 0 || !line_due {
            return None;
        }
        self.last_line = Some(now);
        let line = format!(
            "late ticks: {} more than {:.1} ms late since the last report, worst {:.1} ms",
            self.count,
            (self.period * Self::THRESHOLD).as_secs_f64() * 1e3,
            self.worst.as_secs_f64() * 1e3
        );
        self.count = 0;
        self.worst = Duration::ZERO;
        Some(line)
    }
}

fn serve_rtde(shared: Arc<Shared>, stream: TcpStream) {
    let _ = stream.set_nodelay(true);
    let Ok(writer) = stream.try_clone() else { return };
    let Ok(socket) = stream.try_clone() else { return };
    let id = shared.next_conn.fetch_add(1, Ordering::SeqCst);
    shared.log(Some(format!("rtde connection {id} from {}", peer(&stream))));
    let link = Arc::new(Link { id, socket, writer: Mutex::new(writer) });
    let lockstep = {
        let mut control = shared.control();
        control.open(id);
        control.lockstep
    };
    if !lockstep {
        // A client that stops reading must not block the ticker for long.
        let _ = link.writer().set_write_timeout(Some(WRITE_TIMEOUT));
    }
    shared.links().push(Arc::clone(&link));
    read_loop(&shared, &link, stream);
    shared.links().retain(|l| l.id != id);
    shared.control().close(id);
    shared.log(Some(format!("rtde connection {id} closed")));
}

/// The peer of `stream`, for the log.
fn peer(stream: &TcpStream) -> String {
    stream.peer_addr().map_or_else(|_| "an unknown peer".to_owned(), |a| a.to_string())
}

/// How long the ticker waits for a client's socket to take a package before cutting it off.
const WRITE_TIMEOUT: Duration = Duration::from_millis(100);

/// Cuts the bytes of one RTDE connection into packages and has each answered; returns when the
/// connection ends, a package does not decode or a reply cannot be written.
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
            let mut writer = link.writer();
            let (answer, events) = {
                let mut control = shared.control();
                let Some(answer) = control.receive(link.id, &raw) else { return };
                if answer.drop_connections {
                    shared.drop_rtde();
                }
                (answer, control.world.take_events())
            };
            let sent = answer.replies.iter().all(|reply| send(&mut writer, reply));
            drop(writer);
            shared.log(answer.log);
            shared.log_all(events);
            if !sent {
                return;
            }
        }
    }
}

/// A script or dashboard connection, registered for shutdown while it lives.
struct Registered<'a> {
    shared: &'a Shared,
    id: u64,
}

impl Drop for Registered<'_> {
    fn drop(&mut self) {
        self.shared.others().retain(|(i, _)| *i != self.id);
    }
}

fn register<'a>(shared: &'a Shared, stream: &TcpStream) -> Registered<'a> {
    let id = shared.next_conn.fetch_add(1, Ordering::SeqCst);
    if let Ok(s) = stream.try_clone() {
        shared.others().push((id, s));
    }
    Registered { shared, id }
}

fn serve_script(shared: Arc<Shared>, mut stream: TcpStream) {
    let _registered = register(&shared, &stream);
    shared.log(Some(format!("script connection from {}", peer(&stream))));
    let mut text = Vec::new();
    let mut buf = [0u8; 8192];
    loop {
        match stream.read(&mut buf) {
            Ok(0) | Err(_) => break,
            Ok(n) => text.extend_from_slice(&buf[..n]),
        }
        if text.len() > program::MAX_UPLOAD {
            shared.log(Some(format!("script upload refused: over {} bytes", program::MAX_UPLOAD)));
            return;
        }
        if program::upload_complete(&text) {
            break;
        }
    }
    let text = String::from_utf8_lossy(&text).into_owned();
    let (refused, events) = {
        let mut control = shared.control();
        (control.upload(text), control.world.take_events())
    };
    shared.log(refused);
    shared.log_all(events);
}

fn serve_dashboard(shared: Arc<Shared>, stream: TcpStream) {
    let Ok(mut writer) = stream.try_clone() else { return };
    let _registered = register(&shared, &stream);
    shared.log(Some(format!("dashboard connection from {}", peer(&stream))));
    if writer.write_all(dashboard::GREETING).is_err() {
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
        let (answer, events) = {
            let mut control = shared.control();
            (control.dashboard(line.trim()), control.world.take_events())
        };
        shared.log_all(events);
        if writer.write_all(answer.as_bytes()).is_err() || writer.write_all(b"\n").is_err() {
            return;
        }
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

    /// A tick more than a period late is counted; the log gets at most one line a second with
    /// the count and the worst lateness since the last line.
    #[test]
    fn late_ticks_are_reported_once_a_second() {
        let period = Duration::from_millis(2);
        let mut late = LateTicks::new(period);
        let t0 = Instant::now();
        let ms = |m: u64| Duration::from_millis(m);
        assert_eq!(late.note(t0 + ms(1), t0), None, "1 ms late is within a period");
        assert_eq!(
            late.note(t0 + ms(7), t0 + ms(2)).as_deref(),
            Some("late ticks: 1 more than 2.0 ms late since the last report, worst 5.0 ms")
        );
        assert_eq!(late.note(t0 + ms(20), t0 + ms(10)), None, "within the second: counted");
        assert_eq!(late.note(t0 + ms(33), t0 + ms(30)), None);
        assert_eq!(
            late.note(t0 + ms(1010), t0 + ms(1009)).as_deref(),
            Some("late ticks: 2 more than 2.0 ms late since the last report, worst 10.0 ms")
        );
        assert_eq!(late.note(t0 + ms(3000), t0 + ms(3000)), None, "nothing late since");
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
