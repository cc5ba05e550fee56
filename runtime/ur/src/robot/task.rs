//! A force-controlled task on a [`Robot`]: phases with an F_d schedule and a reference
//! trajectory interpolated between teaching points, the controller stepped once per data
//! package, and a log written by a background thread.
//!
//! One package, one cycle: [`run_task`] reads a state, takes the force from the configured
//! [`ForceSource`], steps the [`Controller`] and writes the command back, through
//! [`run_loop`]. Nothing is allocated per cycle, on the RTDE path included: the loop's state is
//! fixed-size, the client reads and writes packages in buffers it keeps, and the compiled maps
//! allocate nothing (`runtime/ur/tests/rtde_no_alloc.rs` counts the loop thread's allocations
//! against the virtual robot). The first cycle builds the controller and the segments.
//!
//! The log: every cycle sends one [`Record`] (a `Copy` struct) into a bounded crossbeam
//! queue; a writer thread, which drains the queue every few milliseconds (so the loop never
//! wakes it), appends it to a CSV file, keeps it for the end-of-run metrics and,
//! every `status_every` records, refreshes one status line on the terminal. The queue holds
//! [`LogConfig::capacity`] records (the whole run by default, allocated before the loop), so
//! a full queue means the writer has stalled for the whole run. If it is full anyway the loop
//! waits at most one control period, then ends the loop, which stops the robot as at the end
//! of a run (the servo program's stop command, `stopj`), and reports [`TaskError::LogQueueFull`]: it never blocks indefinitely and never drops a
//! record silently (the stalled writer is then given [`STALLED_WRITER_WAIT`] to finish, and
//! abandoned with an empty log if it does not). At the end the records sent and written are
//! counted and must match.

use std::io::Write;
use std::path::PathBuf;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{bounded, Receiver, SendTimeoutError, Sender, TryRecvError, TrySendError};
use nalgebra::{Matrix3, Rotation3, Vector3};

use super::{run_loop, LoopReport, Pose, Robot, RobotError, RobotState};
use faac_control::config::ControllerConfig;
use faac_control::controller::{Controller, StepInput, StepOutput};

/// One phase of the task, resolved: cycles, whether F_d is applied, reference end points.
#[derive(Debug, Clone, PartialEq)]
pub struct Phase {
    /// Name (approach, polish, retract, ...).
    pub name: String,
    /// Length in control cycles (> 0).
    pub cycles: u64,
    /// Apply the task's F_d during this phase (otherwise F_d = 0).
    pub contact: bool,
    /// Reference position x_r at the phase's start; `None`: where the previous phase ended
    /// (the robot's start position for the first phase).
    pub from: Option<Vector3<f64>>,
    /// x_r at the phase's end (linear in between); `None`: the same as `from`.
    pub to: Option<Vector3<f64>>,
}

/// The task: phases, F_d, tool orientation.
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    /// Phases in order.
    pub phases: Vec<Phase>,
    /// Desired contact force F_d while in contact (force on the tool, out of the surface), N.
    pub f_d: Vector3<f64>,
    /// Tool orientation (rotation vector) commanded throughout; `None`: the start orientation.
    pub rotation: Option<[f64; 3]>,
}

/// A phase with both end points known.
#[derive(Debug, Clone, Copy)]
struct Segment {
    start: u64,
    cycles: u64,
    contact: bool,
    from: Vector3<f64>,
    to: Vector3<f64>,
}

impl Task {
    /// Total cycles.
    pub fn cycles(&self) -> u64 {
        self.phases.iter().map(|p| p.cycles).sum()
    }

    /// First cycle of each phase and its length.
    pub fn boundaries(&self) -> Vec<(u64, u64)> {
        let mut k = 0;
        self.phases
            .iter()
            .map(|p| {
                let b = (k, p.cycles);
                k += p.cycles;
                b
            })
            .collect()
    }

    fn segments(&self, start: Vector3<f64>) -> Vec<Segment> {
        let mut at = start;
        let mut k = 0;
        self.phases
            .iter()
            .map(|p| {
                let from = p.from.unwrap_or(at);
                let to = p.to.unwrap_or(from);
                at = to;
                let s = Segment { start: k, cycles: p.cycles, contact: p.contact, from, to };
                k += p.cycles;
                s
            })
            .collect()
    }
}

/// Where `f_d` at cycle `k` and `x_r` come from.
fn reference(segments: &[Segment], f_d: Vector3<f64>, k: u64) -> (usize, Vector3<f64>, Vector3<f64>) {
    let i = segments.iter().rposition(|s| s.start <= k).unwrap_or(0);
    let s = &segments[i];
    #[allow(clippy::cast_precision_loss, reason = "cycle counts are far below 2^52")]
    let frac = ((k - s.start) as f64 / s.cycles as f64).min(1.0);
    let x_r = s.from + (s.to - s.from) * frac;
    (i, x_r, if s.contact { f_d } else { Vector3::zeros() })
}

/// An external force/torque sensor read once per cycle.
pub trait ForceSensor: Send {
    /// The wrench the environment exerts on the tool, world frame, N and N·m.
    fn wrench(&mut self) -> std::io::Result<Pose>;
}

/// Where the controller's F_ext comes from.
pub enum ForceSource {
    /// `actual_TCP_force` (the controller's estimate, base frame).
    TcpForce,
    /// `ft_raw_wrench` (e-Series only; the robot must subscribe to it).
    FtRawWrench,
    /// An external sensor.
    External(Box<dyn ForceSensor>),
}

impl std::fmt::Debug for ForceSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ForceSource::TcpForce => "TcpForce",
            ForceSource::FtRawWrench => "FtRawWrench",
            ForceSource::External(_) => "External",
        })
    }
}

impl ForceSource {
    fn read(&mut self, s: &RobotState) -> Vector3<f64> {
        let w = match self {
            ForceSource::TcpForce => s.tcp_force,
            ForceSource::FtRawWrench => s.ft_raw_wrench.unwrap_or([f64::NAN; 6]),
            ForceSource::External(sensor) => sensor.wrench().unwrap_or([f64::NAN; 6]),
        };
        Vector3::new(w[0], w[1], w[2])
    }
}

/// One logged cycle: the loop's own fields and the controller's output.
///
/// A record reads as its [`StepOutput`] too (it dereferences to [`Record::out`]), so
/// `record.tank` is the tank energy after the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record {
    /// Cycle index from 0.
    pub cycle: u64,
    /// Run time `cycle · T_s`, s.
    pub t: f64,
    /// Robot timestamp, s.
    pub timestamp: f64,
    /// Phase index.
    pub phase: usize,
    /// Desired force magnitude ‖F_d‖, N.
    pub f_d: f64,
    /// Measured force along the F_d direction (the task's contact axis), N.
    pub f: f64,
    /// Measured F_ext, N.
    pub f_ext: [f64; 3],
    /// Measured position x, m.
    pub x: [f64; 3],
    /// Reference x_r, m.
    pub x_r: [f64; 3],
    /// The controller's output: command x_c, the applied λ_M,3, λ_D,3, λ_K,3, r_MD and λ_s,
    /// the tank energy, contact (‖F'_ext,3‖ > F_contact) and the diagnostics.
    pub out: StepOutput,
    /// Missed cycles so far (timestamp gaps).
    pub missed: u64,
    /// Wall time since the previous package, s (0 on the first cycle).
    pub period: f64,
    /// Wall time of the controller step, s.
    pub compute: f64,
}

impl std::ops::Deref for Record {
    type Target = StepOutput;

    fn deref(&self) -> &StepOutput {
        &self.out
    }
}

const CSV_HEADER: &str = "cycle,t,timestamp,phase,f_d,f,f_x,f_y,f_z,x,y,z,x_r,y_r,z_r,x_c,y_c,z_c,lambda_m3,lambda_d3,lambda_k3,r_md,lambda_s,tank,in_contact,missed,period_s,compute_s";

fn write_csv(w: &mut impl Write, r: &Record) -> std::io::Result<()> {
    writeln!(
        w,
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        r.cycle,
        r.t,
        r.timestamp,
        r.phase,
        r.f_d,
        r.f,
        r.f_ext[0],
        r.f_ext[1],
        r.f_ext[2],
        r.x[0],
        r.x[1],
        r.x[2],
        r.x_r[0],
        r.x_r[1],
        r.x_r[2],
        r.out.x_c[0],
        r.out.x_c[1],
        r.out.x_c[2],
        r.out.lambda_m3,
        r.out.lambda_d3,
        r.out.lambda_k3,
        r.out.r_md,
        r.out.lambda_s,
        r.out.tank,
        u8::from(r.out.in_contact),
        r.missed,
        r.period,
        r.compute
    )
}

/// How the log is written.
#[derive(Debug, Clone)]
pub struct LogConfig {
    /// CSV file to write; `None` keeps the records in memory only.
    pub csv: Option<PathBuf>,
    /// Queue capacity in records; `None` for the whole run.
    pub capacity: Option<usize>,
    /// Refresh the status line every this many records (0: no status line).
    pub status_every: u64,
    /// Phase names, for the status line.
    pub phase_names: Vec<String>,
}

/// What the writer thread did.
#[derive(Debug, Default)]
pub struct LogSummary {
    /// Records written (and kept).
    pub written: u64,
    /// The records, in cycle order.
    pub records: Vec<Record>,
}

/// Errors of a task run.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// The robot or the safety layer stopped the run.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// The log queue stayed full for a whole period; the robot was stopped.
    #[error("log queue full for a whole control period at cycle {cycle}: the log writer has stalled, robot stopped")]
    LogQueueFull {
        /// The cycle whose record could not be queued.
        cycle: u64,
    },
    /// The log writer died (its thread ended early); the robot was stopped.
    #[error("log writer ended early at cycle {cycle}")]
    LogWriterGone {
        /// The cycle whose record could not be queued.
        cycle: u64,
    },
    /// Writing the log failed.
    #[error("cannot write the log")]
    LogIo(#[from] std::io::Error),
    /// Fewer records were written than sent.
    #[error("log lost records: {sent} sent, {written} written")]
    LogLost {
        /// Records queued.
        sent: u64,
        /// Records written.
        written: u64,
    },
}

/// Drains the log queue every `poll` (records are never waited for one by one, so the control
/// loop's `try_send` never has to wake this thread: no futex call in the loop, and one wake-up
/// here per `poll` instead of one per cycle).
fn writer(
    rx: Receiver<Record>,
    config: LogConfig,
    capacity: usize,
    poll: Duration,
) -> std::io::Result<LogSummary> {
    let mut out = match &config.csv {
        Some(p) => {
            let mut w = std::io::BufWriter::new(std::fs::File::create(p)?);
            writeln!(w, "{CSV_HEADER}")?;
            Some(w)
        }
        None => None,
    };
    let mut summary = LogSummary { written: 0, records: Vec::with_capacity(capacity) };
    let mut err = std::io::stderr();
    loop {
        let r = match rx.try_recv() {
            Ok(r) => r,
            Err(TryRecvError::Empty) => {
                std::thread::sleep(poll);
                continue;
            }
            Err(TryRecvError::Disconnected) => break,
        };
        if let Some(w) = out.as_mut() {
            write_csv(w, &r)?;
        }
        summary.records.push(r);
        summary.written += 1;
        if config.status_every > 0 && r.cycle % config.status_every == 0 {
            let phase = config.phase_names.get(r.phase).map_or("?", String::as_str);
            let _ = write!(
                err,
                "\r{phase:<10} F {:7.2} N  F_d {:6.2} N  λ_M3 {:6.3} kg  tank {:6.3} J  cycle {:7}  missed {:4} ",
                r.f, r.f_d, r.out.lambda_m3, r.out.tank, r.cycle, r.missed
            );
            let _ = err.flush();
        }
    }
    if config.status_every > 0 {
        let _ = writeln!(err);
    }
    if let Some(mut w) = out {
        w.flush()?;
    }
    Ok(summary)
}

/// How long [`run_task`] waits for a stalled log writer after stopping the robot.
pub const STALLED_WRITER_WAIT: Duration = Duration::from_secs(1);

/// The result of [`run_task`]: how the loop ended and the complete log.
#[derive(Debug)]
pub struct TaskRun {
    /// The loop's report (cycles, last state).
    pub report: LoopReport,
    /// Records queued by the loop.
    pub sent: u64,
    /// The writer's summary.
    pub log: LogSummary,
    /// How the run ended: `Ok` when every phase ran, otherwise why it stopped early.
    pub outcome: Result<(), TaskError>,
}

/// Rotation matrix of a rotation vector.
pub fn rotation_matrix(rv: [f64; 3]) -> Matrix3<f64> {
    Rotation3::from_scaled_axis(Vector3::new(rv[0], rv[1], rv[2])).into_inner()
}

/// Runs `task` with controller `cfg` on `robot` (normally a `SafeRobot`), one cycle per data
/// package, then stops the robot. The log is always collected, also when the run stops early.
pub fn run_task<R: Robot>(
    robot: &mut R,
    cfg: &ControllerConfig,
    task: &Task,
    force: ForceSource,
    log: LogConfig,
) -> Result<TaskRun, TaskError> {
    let total = task.cycles();
    let period = robot.period();
    let (tx, handle) = spawn_writer(log, total, period)?;
    let mut cycle = TaskLoop {
        cfg,
        task,
        force,
        n: task.f_d.try_normalize(1e-12).unwrap_or_else(Vector3::z),
        f_d_norm: task.f_d.norm(),
        start: None,
        clock: Clock { period, missed: 0, last_ts: None, last_wall: None },
        queue: LogQueue { tx, wait: Duration::from_secs_f64(period), sent: 0, error: None },
    };
    let result = run_loop(robot, total, |s| cycle.step(s));
    let LogQueue { tx, sent, error, .. } = cycle.queue;
    drop(tx);
    collect(result, handle, sent, error)
}

/// The log writer's thread.
type WriterHandle = JoinHandle<std::io::Result<LogSummary>>;

/// Starts the log writer with a queue of [`LogConfig::capacity`] records (the whole run of
/// `total` cycles by default).
fn spawn_writer(log: LogConfig, total: u64, period: f64) -> std::io::Result<(Sender<Record>, WriterHandle)> {
    let capacity = log.capacity.unwrap_or(usize::try_from(total).unwrap_or(usize::MAX)).max(1);
    let (tx, rx): (Sender<Record>, Receiver<Record>) = bounded(capacity);
    // The writer drains the queue at least four times while it could fill, and every 10 ms at most.
    #[allow(clippy::cast_precision_loss, reason = "a queue capacity")]
    let poll = Duration::from_secs_f64((capacity as f64 * period / 4.0).min(0.01));
    let handle =
        std::thread::Builder::new().name("faac-log".into()).spawn(move || writer(rx, log, capacity, poll))?;
    Ok((tx, handle))
}

/// What the first state fixes: the controller (started at the robot's position), the
/// segments of the reference trajectory, and the tool orientation commanded throughout.
struct Start {
    ctl: Controller,
    segments: Vec<Segment>,
    r_ee: Matrix3<f64>,
    rot: [f64; 3],
}

impl Start {
    fn new(cfg: &ControllerConfig, task: &Task, s: &RobotState) -> Self {
        let x0 = Vector3::new(s.tcp_pose[0], s.tcp_pose[1], s.tcp_pose[2]);
        let rot = task.rotation.unwrap_or([s.tcp_pose[3], s.tcp_pose[4], s.tcp_pose[5]]);
        let r_ee = rotation_matrix(rot);
        let segments = task.segments(x0);
        Self { ctl: Controller::new(cfg.clone(), x0, r_ee), segments, r_ee, rot }
    }
}

/// The robot's clock as the loop sees it: missed cycles and the wall time between packages.
struct Clock {
    period: f64,
    missed: u64,
    last_ts: Option<f64>,
    last_wall: Option<Instant>,
}

impl Clock {
    /// Counts the cycles a gap in the robot's timestamp skipped.
    fn count_missed(&mut self, timestamp: f64) {
        if let Some(t0) = self.last_ts {
            let gap = ((timestamp - t0) / self.period).round();
            if gap > 1.0 {
                #[allow(
                    clippy::cast_possible_truncation,
                    clippy::cast_sign_loss,
                    reason = "gap > 1 and small"
                )]
                let g = gap as u64;
                self.missed += g - 1;
            }
        }
        self.last_ts = Some(timestamp);
    }

    /// Wall time since the previous package (0 on the first), and `now` becomes the previous.
    fn period_since_last(&mut self, now: Instant) -> f64 {
        let period = self.last_wall.map_or(0.0, |w| now.duration_since(w).as_secs_f64());
        self.last_wall = Some(now);
        period
    }
}

/// The loop's side of the log queue.
struct LogQueue {
    tx: Sender<Record>,
    /// The longest wait for room in a full queue: one control period.
    wait: Duration,
    /// Records queued.
    sent: u64,
    /// Why the last record could not be queued.
    error: Option<TaskError>,
}

impl LogQueue {
    /// Queues `record`; `false` (and the reason kept) when the queue stayed full for
    /// [`LogQueue::wait`] or the writer is gone.
    fn push(&mut self, record: Record) -> bool {
        let cycle = record.cycle;
        let queued = match self.tx.try_send(record) {
            Ok(()) => Ok(()),
            Err(TrySendError::Full(r)) => match self.tx.send_timeout(r, self.wait) {
                Ok(()) => Ok(()),
                Err(SendTimeoutError::Timeout(_)) => Err(TaskError::LogQueueFull { cycle }),
                Err(SendTimeoutError::Disconnected(_)) => Err(TaskError::LogWriterGone { cycle }),
            },
            Err(TrySendError::Disconnected(_)) => Err(TaskError::LogWriterGone { cycle }),
        };
        match queued {
            Ok(()) => {
                self.sent += 1;
                true
            }
            Err(e) => {
                self.error = Some(e);
                false
            }
        }
    }
}

/// The control loop's state between cycles; nothing in it allocates after the first cycle.
struct TaskLoop<'a> {
    cfg: &'a ControllerConfig,
    task: &'a Task,
    force: ForceSource,
    /// Direction of F_d (z when F_d = 0): the axis the measured force is logged along.
    n: Vector3<f64>,
    f_d_norm: f64,
    start: Option<Start>,
    clock: Clock,
    queue: LogQueue,
}

impl TaskLoop<'_> {
    /// One cycle: the reference at this cycle, the force, the controller step, the record;
    /// the target pose to send, or `None` to end the loop (the record could not be queued).
    fn step(&mut self, s: &RobotState) -> Option<Pose> {
        let now = Instant::now();
        let k = self.queue.sent;
        let (cfg, task) = (self.cfg, self.task);
        let start = self.start.get_or_insert_with(|| Start::new(cfg, task, s));
        self.clock.count_missed(s.timestamp);
        let (phase, x_r, f_d) = reference(&start.segments, task.f_d, k);
        let f_ext = self.force.read(s);
        let x = Vector3::new(s.tcp_pose[0], s.tcp_pose[1], s.tcp_pose[2]);
        let t_step = Instant::now();
        let out = start.ctl.step(&StepInput { f_ext, x, r_ee: start.r_ee, f_d, x_r });
        let compute = t_step.elapsed().as_secs_f64();
        #[allow(clippy::cast_precision_loss, reason = "cycle counts are far below 2^52")]
        let t = k as f64 * cfg.params.sample_time;
        let record = Record {
            cycle: k,
            t,
            timestamp: s.timestamp,
            phase,
            f_d: if f_d == Vector3::zeros() { 0.0 } else { self.f_d_norm },
            f: f_ext.dot(&self.n),
            f_ext: f_ext.into(),
            x: x.into(),
            x_r: x_r.into(),
            out,
            missed: self.clock.missed,
            period: self.clock.period_since_last(now),
            compute,
        };
        if !self.queue.push(record) {
            return None;
        }
        let rot = start.rot;
        Some([out.x_c.x, out.x_c.y, out.x_c.z, rot[0], rot[1], rot[2]])
    }
}

/// After the loop: waits for the writer (a bounded time when it has stalled), joins it and
/// says how the run ended.
fn collect(
    result: Result<LoopReport, RobotError>,
    handle: WriterHandle,
    sent: u64,
    log_error: Option<TaskError>,
) -> Result<TaskRun, TaskError> {
    if matches!(log_error, Some(TaskError::LogQueueFull { .. })) {
        // The writer has stalled: the robot is already stopped; wait a bounded time for it,
        // then give up on the log rather than hang.
        let deadline = Instant::now() + STALLED_WRITER_WAIT;
        while !handle.is_finished() && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(10));
        }
        if !handle.is_finished() {
            let report = result.unwrap_or(LoopReport { cycles: sent, last_state: None });
            return Ok(TaskRun {
                report,
                sent,
                log: LogSummary::default(),
                outcome: Err(log_error.unwrap_or(TaskError::LogQueueFull { cycle: sent })),
            });
        }
    }
    let log = handle.join().unwrap_or_else(|_| Err(std::io::Error::other("log writer panicked")))?;
    let (report, mut outcome) = match result {
        Ok(r) => (r, Ok(())),
        Err(e) => (LoopReport { cycles: sent, last_state: None }, Err(TaskError::Robot(e))),
    };
    if let Some(e) = log_error {
        outcome = Err(e);
    }
    if outcome.is_ok() && log.written != sent {
        outcome = Err(TaskError::LogLost { sent, written: log.written });
    }
    Ok(TaskRun { report, sent, log, outcome })
}

/// Percentile `p` (0..=100) of `xs` by nearest rank; NaN for an empty slice.
pub fn percentile(xs: &mut [f64], p: f64) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    xs.sort_by(f64::total_cmp);
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        clippy::cast_precision_loss,
        reason = "a rank inside the slice"
    )]
    let i = ((p * xs.len() as f64 / 100.0).ceil() as usize).clamp(1, xs.len()) - 1;
    xs[i]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_interpolates_and_schedules_f_d() {
        let task = Task {
            phases: vec![
                Phase {
                    name: "a".into(),
                    cycles: 10,
                    contact: true,
                    from: None,
                    to: Some(Vector3::new(1.0, 0.0, 0.0)),
                },
                Phase { name: "b".into(), cycles: 4, contact: false, from: None, to: None },
            ],
            f_d: Vector3::new(0.0, 0.0, 5.0),
            rotation: None,
        };
        let seg = task.segments(Vector3::zeros());
        let (p, x, f) = reference(&seg, task.f_d, 5);
        assert_eq!((p, x, f), (0, Vector3::new(0.5, 0.0, 0.0), Vector3::new(0.0, 0.0, 5.0)));
        let (p, x, f) = reference(&seg, task.f_d, 12);
        assert_eq!((p, x, f), (1, Vector3::new(1.0, 0.0, 0.0), Vector3::zeros()));
        assert_eq!(task.cycles(), 14);
        assert_eq!(task.boundaries(), vec![(0, 10), (10, 4)]);
    }

    #[test]
    fn percentiles_by_nearest_rank() {
        let mut v: Vec<f64> = (1..=1000).map(f64::from).collect();
        assert_eq!(percentile(&mut v, 50.0), 500.0);
        assert_eq!(percentile(&mut v, 99.9), 999.0);
        assert_eq!(percentile(&mut v, 100.0), 1000.0);
        assert!(percentile(&mut [], 50.0).is_nan());
    }
}
