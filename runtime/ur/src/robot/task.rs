//! A force-controlled task on a [`Robot`]: phases with an F_d schedule and a reference
//! trajectory interpolated between teaching points, the controller stepped once per data
//! package, and a log written by a background thread.
//!
//! One package, one cycle: [`run_task`] reads a state, takes the force from the configured
//! [`ForceSource`], steps the [`Controller`] and writes the command back, through
//! [`run_loop`]. Nothing is allocated per cycle, on the RTDE path included: the loop's state is
//! fixed-size, the client reads and writes packages in buffers it keeps, and the compiled maps
//! allocate nothing (`runtime/ur/tests/it/rtde_no_alloc.rs` counts the loop thread's allocations
//! against the virtual robot). The first cycle builds the controller and the segments.
//!
//! The log: every cycle sends one [`Record`] (a `Copy` struct) into the bounded queue of a
//! [`LogWriter`] (started, and everything allocated, before the robot is connected), which
//! streams it to `trace.csv` and folds it into fixed-size accumulators ([`super::log`]). If
//! the queue is full the loop waits at most one control period ([`Robot::log_wait`]: a
//! simulator link, a quarter of its stale timeout), then ends the loop, which stops
//! the robot as at the end of a run (the servo program's stop command, `stopj`), and reports
//! [`TaskError::LogQueueFull`]; a writer that fails (a full disk) ends the run the same way
//! with the cause ([`TaskError::LogWrite`]). It never blocks indefinitely and never drops a
//! record silently: after the loop the writer is given at most [`WRITER_WAIT`] to finish, and
//! the records sent and written are counted and must match.

use std::time::{Duration, Instant};

use nalgebra::{Matrix3, Rotation3, Vector3};

pub use super::log::stats::LogStats;
pub use super::log::trace::{
    column_index, phase_label, write_csv, RowError, TraceColumn, TraceRow, TraceRows, COLUMNS, CSV_HEADER,
    MAX_LINE,
};
pub use super::log::{LogConfig, LogSummary, LogWriter, RecordSink, QUEUE_SECONDS, WRITER_WAIT};
use super::log::{LogQueue, PendingLog, WriterEnd};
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

/// An external force/torque sensor, read once per cycle by a [`SensedRobot`](super::sensed::SensedRobot) (below the safety
/// layer, so that a sensor fault is a safety stop and its reading is checked like the robot's).
///
/// [`super::netft::NetFt`] implements it for the ATI Net F/T; other sensors can too.
pub trait ForceSensor: Send {
    /// The wrench the environment exerts on the tool, in the robot's **base frame** (as
    /// `actual_TCP_force`), N and N·m, for the cycle whose robot state is `state`: a sensor on
    /// the tool flange rotates its reading with `state.tcp_pose`'s orientation. An `Err` (no
    /// fresh reading, a sensor fault) stops the run; it must not return NaN instead.
    fn wrench(&mut self, state: &RobotState) -> std::io::Result<Pose>;

    /// One cycle of bias zeroing while the robot holds still before the task (`state` is that
    /// cycle's): `Ok(true)` once zeroed, `Ok(false)` while it needs more cycles, `Err` when the
    /// sensor cannot be zeroed (noisy, loaded, silent). Default: nothing to zero.
    fn zero(&mut self, state: &RobotState) -> std::io::Result<bool> {
        let _ = state;
        Ok(true)
    }

    /// The bias subtracted from every reading (sensor frame), once zeroed; `None` if none.
    fn bias(&self) -> Option<Pose> {
        None
    }
}

/// Where the controller's F_ext comes from; every source is a field of the [`RobotState`] the
/// safety layer has checked, in the base frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForceSource {
    /// `actual_TCP_force` (the controller's estimate, base frame).
    TcpForce,
    /// `ft_raw_wrench` (e-Series only; the robot must subscribe to it).
    FtRawWrench,
    /// An external [`ForceSensor`]: the robot is a [`SensedRobot`](super::sensed::SensedRobot), which puts the sensor's
    /// base-frame wrench in `ft_raw_wrench` every cycle.
    External,
}

impl ForceSource {
    fn read(&mut self, s: &RobotState) -> Vector3<f64> {
        let w = match self {
            ForceSource::TcpForce => s.tcp_force,
            ForceSource::FtRawWrench | ForceSource::External => s.ft_raw_wrench.unwrap_or([f64::NAN; 6]),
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
    /// The desired force vector F_d the controller was given (zero outside contact phases), N.
    pub f_d_vector: [f64; 3],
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

impl Record {
    /// Every measured and reference value is finite, and so are the controller's command and
    /// state ([`StepOutput::finite`]).
    pub fn finite(&self) -> bool {
        self.out.finite()
            && [self.f_d, self.f]
                .iter()
                .chain(&self.f_d_vector)
                .chain(&self.f_ext)
                .chain(&self.x)
                .chain(&self.x_r)
                .all(|v| v.is_finite())
    }
}

impl std::ops::Deref for Record {
    type Target = StepOutput;

    fn deref(&self) -> &StepOutput {
        &self.out
    }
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
    /// Writing the log failed (a full disk, say); the robot was stopped.
    #[error("robot stopped: cannot write the log after {written} records")]
    LogWrite {
        /// Records written before the failure.
        written: u64,
        /// The cause.
        source: std::io::Error,
    },
    /// The writer had not finished `wait` after the loop ended (blocked in a write); it was
    /// abandoned.
    #[error("log writer still busy {wait:?} after the loop ended, abandoned: {sent} records sent, {written} written, {} lost", sent - written)]
    LogStalled {
        /// Records queued.
        sent: u64,
        /// Records written by then.
        written: u64,
        /// How long the end of the run waited.
        wait: Duration,
    },
    /// Fewer records were written than sent.
    #[error("log lost records: {sent} sent, {written} written, {} lost", sent - written)]
    LogLost {
        /// Records queued.
        sent: u64,
        /// Records written.
        written: u64,
    },
}

/// The result of [`run_task`]: how the loop ended and what the log did.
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
    /// What the first cycle fixed (`None` when no cycle ran): what a replay of the run needs
    /// besides the trace's per-cycle inputs.
    pub start: Option<StartPose>,
}

/// What the first cycle of a run fixes for the whole run: the controller is built at `x0`
/// with the tool orientation `rotation` (R_EE, constant over the run) and never reset after.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartPose {
    /// The measured position the controller started at (the first record's `x`), m.
    pub x0: [f64; 3],
    /// The tool orientation commanded throughout (rotation vector): the task's, or the
    /// robot's start orientation.
    pub rotation: [f64; 3],
    /// R_EE, the rotation matrix of `rotation` the controller was given (rows).
    pub r_ee: [[f64; 3]; 3],
}

/// Rotation matrix of a rotation vector.
pub fn rotation_matrix(rv: [f64; 3]) -> Matrix3<f64> {
    Rotation3::from_scaled_axis(Vector3::new(rv[0], rv[1], rv[2])).into_inner()
}

/// Runs `task` with controller `cfg` on `robot` (normally a `SafeRobot`), one cycle per data
/// package, then stops the robot; the log goes to `log` (started before connecting, so that
/// nothing is allocated after the program is uploaded). Returns within [`WRITER_WAIT`] of the
/// loop's end, with the log's summary, also when the run stops early.
pub fn run_task<R: Robot>(
    robot: &mut R,
    cfg: &ControllerConfig,
    task: &Task,
    force: ForceSource,
    log: LogWriter,
) -> TaskRun {
    let total = task.cycles();
    let period = robot.period();
    let wait = Duration::try_from_secs_f64(robot.log_wait()).unwrap_or(Duration::from_millis(2));
    let (queue, pending) = log.split(wait);
    let mut cycle = TaskLoop {
        cfg,
        task,
        force,
        n: task.f_d.try_normalize(1e-12).unwrap_or_else(Vector3::z),
        f_d_norm: task.f_d.norm(),
        start: None,
        clock: Clock { period, missed: 0, last_ts: None, last_wall: None },
        queue,
    };
    let result = run_loop(robot, total, |s| cycle.step(s));
    let (sent, error) = cycle.queue.close();
    let start = cycle.start.as_ref().map(|s| StartPose {
        x0: s.x0.into(),
        rotation: s.rot,
        r_ee: [0, 1, 2].map(|i| [0, 1, 2].map(|j| s.r_ee[(i, j)])),
    });
    TaskRun { start, ..collect(result, pending, sent, error) }
}

/// What the first state fixes: the controller (started at the robot's position), the
/// segments of the reference trajectory, and the tool orientation commanded throughout.
struct Start {
    ctl: Controller,
    x0: Vector3<f64>,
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
        Self { ctl: Controller::new(cfg.clone(), x0, r_ee), x0, segments, r_ee, rot }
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
            f_d_vector: f_d.into(),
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

/// After the loop: waits for the writer until [`WRITER_WAIT`] after the loop's end at most,
/// and says how the run ended. The first cause wins: the robot's error, then the log queue's
/// (with the writer's own error in place of "writer gone" when it had one), then the writer's,
/// then a count of records written below the count sent.
fn collect(
    result: Result<LoopReport, RobotError>,
    pending: PendingLog,
    sent: u64,
    log_error: Option<TaskError>,
) -> TaskRun {
    let (log, end) = pending.finish(Instant::now() + WRITER_WAIT);
    let written = log.written;
    let (report, mut outcome) = match result {
        Ok(r) => (r, Ok(())),
        Err(e) => (LoopReport { cycles: sent, last_state: None }, Err(TaskError::Robot(e))),
    };
    let writer_error = match end {
        WriterEnd::Done => None,
        WriterEnd::Failed(source) => Some(TaskError::LogWrite { written, source }),
        WriterEnd::Panicked => Some(TaskError::LogWriterGone { cycle: sent }),
        WriterEnd::Stalled => Some(TaskError::LogStalled { sent, written, wait: WRITER_WAIT }),
    };
    if outcome.is_ok() {
        outcome = match (log_error, writer_error) {
            (Some(TaskError::LogWriterGone { .. }), Some(w)) => Err(w),
            (Some(e), _) | (None, Some(e)) => Err(e),
            (None, None) => Ok(()),
        };
    }
    if outcome.is_ok() && written != sent {
        outcome = Err(TaskError::LogLost { sent, written });
    }
    TaskRun { report, sent, log, outcome, start: None }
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
}

#[cfg(test)]
mod log_tests {
    use super::*;
    use std::io::Write;

    /// A robot with no dynamics that answers at once (far faster than 500 Hz): the force
    /// along z is `fz(cycle)`. It reports a 50 ms period, so that the loop waits up to 50 ms
    /// for room in a full queue, which paces it to the writer.
    struct Mock {
        cycle: u64,
        fz: fn(u64) -> f64,
        stops: u32,
    }

    impl Robot for Mock {
        fn read_state(&mut self) -> Result<RobotState, RobotError> {
            self.cycle += 1;
            let pose = [0.5, 0.0, 0.2, 0.0, std::f64::consts::PI, 0.0];
            let fz = (self.fz)(self.cycle - 1);
            Ok(RobotState::running(self.cycle as f64 * 0.002, pose, [0.0, 0.0, fz, 0.0, 0.0, 0.0]))
        }
        fn send_target(&mut self, _: &Pose) -> Result<(), RobotError> {
            Ok(())
        }
        fn send_hold(&mut self) -> Result<(), RobotError> {
            Ok(())
        }
        fn stop(&mut self) -> Result<(), RobotError> {
            self.stops += 1;
            Ok(())
        }
        fn period(&self) -> f64 {
            0.05
        }
    }

    fn force(k: u64) -> f64 {
        (k as f64 * 0.37).sin() * 7.3 + 1.0 / 3.0
    }

    fn task(cycles: u64) -> Task {
        Task {
            phases: vec![Phase { name: "p".into(), cycles, contact: true, from: None, to: None }],
            f_d: Vector3::new(0.0, 0.0, 5.0),
            rotation: None,
        }
    }

    fn log(csv: Option<Box<dyn Write + Send>>, capacity: Option<usize>) -> LogWriter {
        LogWriter::start(LogConfig { csv, capacity, phase_names: vec![], sinks: Vec::new() }, 0.002).unwrap()
    }

    fn run(cycles: u64, csv: Option<Box<dyn Write + Send>>, capacity: Option<usize>) -> (TaskRun, Mock) {
        let cfg = faac_control::variants::config("faac").unwrap();
        let mut robot = Mock { cycle: 0, fz: force, stops: 0 };
        let run = run_task(&mut robot, &cfg, &task(cycles), ForceSource::TcpForce, log(csv, capacity));
        (run, robot)
    }

    /// A sink that never returns from a write (a FIFO nobody reads, a hung network disk).
    struct Blocks;
    impl Write for Blocks {
        fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
            std::thread::sleep(Duration::from_secs(3600));
            Ok(0)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    /// A sink on a full disk.
    struct Full;
    impl Write for Full {
        fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
            Err(std::io::Error::from_raw_os_error(28))
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn the_queue_holds_a_few_seconds_whatever_the_run_length() {
        assert_eq!(log(None, None).capacity(), 2000);
        let (run, _) = run(3000, None, None);
        assert!(run.outcome.is_ok(), "{:?}", run.outcome);
        assert_eq!((run.sent, run.log.written, run.log.stats.records), (3000, 3000, 3000));
        assert_eq!(run.log.stats.period.count(), 2999);
        assert!(run.log.finished);
    }

    #[test]
    fn trace_csv_reads_back_bit_for_bit() {
        let path = std::env::temp_dir().join(format!("faac-trace-roundtrip-{}.csv", std::process::id()));
        let file = std::fs::File::create(&path).unwrap();
        let (run, _) = run(5000, Some(Box::new(file)), None);
        assert!(run.outcome.is_ok(), "{:?}", run.outcome);
        let f = TraceColumn::new(&path, "f", 1200..4100).unwrap();
        let read: Vec<f64> = f.clone().into_iter().collect();
        assert!(f.take_error().is_none());
        let expected: Vec<f64> = (1200..4100).map(force).collect();
        assert_eq!(read.len(), 2900);
        assert!(read.iter().zip(&expected).all(|(a, b)| a.to_bits() == b.to_bits()));
        // A range past the end reads NaN and says so.
        let past = TraceColumn::new(&path, "cycle", 4990..5010).unwrap();
        let tail: Vec<f64> = past.clone().into_iter().collect();
        assert_eq!(tail[..10], (4990..5000).map(|k| k as f64).collect::<Vec<_>>()[..]);
        assert!(tail[10..].iter().all(|v| v.is_nan()));
        assert!(past.take_error().unwrap().to_string().contains("fewer rows"));
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn a_writer_blocked_at_the_end_does_not_hold_up_the_return() {
        // 100 records fit in the queue and the line buffer: the loop ends normally and the
        // writer blocks in its final write.
        let t0 = Instant::now();
        let (run, robot) = run(100, Some(Box::new(Blocks)), None);
        let took = t0.elapsed();
        assert!(took < WRITER_WAIT + Duration::from_millis(500), "run_task took {took:?}");
        assert_eq!(run.sent, 100);
        assert!(!run.log.finished);
        assert_eq!(run.log.written, 0);
        assert_eq!(run.log.stats.records, 100, "folded before the write");
        let err = run.outcome.unwrap_err().to_string();
        assert_eq!(
            err,
            "log writer still busy 250ms after the loop ended, abandoned: 100 records sent, 0 written, 100 lost"
        );
        assert!(robot.stops >= 1);
    }

    #[test]
    fn a_writer_blocked_mid_run_stops_the_run_within_the_bound() {
        let t0 = Instant::now();
        let (run, robot) = run(1_000_000, Some(Box::new(Blocks)), Some(16));
        let took = t0.elapsed();
        assert!(took < WRITER_WAIT + Duration::from_secs(1), "run_task took {took:?}");
        assert!(run.sent < 1_000_000 && !run.log.finished);
        let err = run.outcome.unwrap_err().to_string();
        assert!(err.starts_with("log queue full for a whole control period"), "{err}");
        assert!(robot.stops >= 1);
    }

    #[test]
    fn a_full_disk_stops_the_run_and_names_the_cause() {
        let (run, robot) = run(1_000_000, Some(Box::new(Full)), None);
        assert!(run.sent < 1_000_000, "stopped early");
        assert!(run.log.finished);
        assert_eq!(run.log.written, 0);
        let err = crate::error_chain(&run.outcome.unwrap_err());
        assert_eq!(
            err,
            "robot stopped: cannot write the log after 0 records: No space left on device (os error 28)"
        );
        assert!(robot.stops >= 1);
    }
}
