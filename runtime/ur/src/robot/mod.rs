//! The robot behind a trait: read the state, send a target pose, stop.
//!
//! [`Robot`] is implemented by [`rtde_robot::RtdeRobot`] (a UR over RTDE, real or virtual) and
//! decorated by [`safety::SafeRobot`], which enforces the limits independently of any
//! controller, and, below it, by [`sensed::SensedRobot`], which adds an external force
//! sensor's reading (such as [`netft::NetFt`]) to each state. [`run_loop`] is the control loop the controller plugs into: a
//! `FnMut(&RobotState) -> Option<Pose>` called once per cycle.

pub mod dashboard;
pub mod log;
pub mod netft;
pub mod rtde_robot;
pub mod safety;
pub mod script;
pub mod sensed;
pub mod stop_request;
pub mod task;

use thiserror::Error;

use crate::rtde::client::ClientError;

/// A TCP pose (x, y, z in m; rx, ry, rz rotation vector in rad) or twist or wrench.
pub type Pose = [f64; 6];

/// Register map shared by the client and the robot program (external-client range 24–47).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Registers {
    /// First of six input double registers holding the target pose.
    pub target: u8,
    /// Input int register carrying the command (0 hold, 1 servo, 2 stop).
    pub command: u8,
    /// Input int register rewritten every cycle (the watchdog's variable).
    pub heartbeat: u8,
    /// Output int register the program sets to 1 while it servos.
    pub handshake: u8,
}

impl Default for Registers {
    fn default() -> Self {
        Self { target: 24, command: 24, heartbeat: 25, handshake: 24 }
    }
}

/// Commands written to [`Registers::command`].
pub mod command {
    /// Hold the current pose.
    pub const HOLD: i32 = 0;
    /// Servo to the target pose.
    pub const SERVO: i32 = 1;
    /// Stop the program.
    pub const STOP: i32 = 2;
}

/// One cycle of robot state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotState {
    /// Controller time, s.
    pub timestamp: f64,
    /// `actual_TCP_pose`.
    pub tcp_pose: Pose,
    /// `actual_TCP_speed`.
    pub tcp_speed: Pose,
    /// `actual_TCP_force`: wrench the environment exerts on the tool.
    pub tcp_force: Pose,
    /// `ft_raw_wrench`, if subscribed.
    pub ft_raw_wrench: Option<Pose>,
    /// `robot_mode` (7 = RUNNING).
    pub robot_mode: i32,
    /// `safety_mode` (1 = NORMAL).
    pub safety_mode: i32,
    /// `safety_status_bits` (bit 2 protective stop, bit 7 emergency stop).
    pub safety_status_bits: u32,
    /// `runtime_state` (2 = PLAYING).
    pub runtime_state: u32,
    /// The program's handshake output register.
    pub handshake: i32,
}

impl RobotState {
    /// The state of a robot running the servo program in normal modes, at rest: `timestamp`,
    /// `tcp_pose` and `tcp_force` as given, no speed, no raw wrench, handshake set. The state
    /// that mocks of [`Robot`] start from (`RobotState { tcp_speed, ..RobotState::running(..) }`).
    pub fn running(timestamp: f64, tcp_pose: Pose, tcp_force: Pose) -> Self {
        Self {
            timestamp,
            tcp_pose,
            tcp_speed: [0.0; 6],
            tcp_force,
            ft_raw_wrench: None,
            robot_mode: ROBOT_MODE_RUNNING,
            safety_mode: SAFETY_MODE_NORMAL,
            safety_status_bits: crate::rtde::modes::SAFETY_BIT_NORMAL,
            runtime_state: RUNTIME_PLAYING,
            handshake: 1,
        }
    }
}

pub use crate::rtde::modes::runtime_state::PLAYING as RUNTIME_PLAYING;
pub use crate::rtde::modes::{ROBOT_MODE_RUNNING, SAFETY_MODE_NORMAL};

/// Errors of a robot.
#[derive(Debug, Error)]
pub enum RobotError {
    /// The RTDE link failed or the controller refused a request.
    #[error("rtde")]
    Rtde(#[from] ClientError),
    /// The robot program could not be rendered or uploaded.
    #[error("robot program")]
    Script(#[from] script::ScriptError),
    /// The program did not start.
    #[error("robot program did not start within {cycles} cycles (runtime_state {runtime_state}, handshake {handshake})")]
    ProgramNotStarted {
        /// Cycles waited.
        cycles: u32,
        /// Last runtime_state.
        runtime_state: u32,
        /// Last handshake register value.
        handshake: i32,
    },
    /// The safety layer stopped the robot.
    #[error("{0}")]
    SafetyStop(safety::StopReport),
    /// An operation after the robot was stopped.
    #[error("robot already stopped")]
    Stopped,
    /// The external force sensor failed (`sensed::SensedRobot`): no fresh reading, a fault it
    /// reports, or a bias it cannot zero. The message holds the sensor's error, so it is not
    /// also a `source` (an error chain would name the sensor twice).
    #[error("force sensor: {0}")]
    Sensor(std::io::Error),
}

/// A robot the control loop can drive, one cycle at a time.
pub trait Robot {
    /// Blocks until the next state arrives (one control period).
    fn read_state(&mut self) -> Result<RobotState, RobotError>;
    /// Commands the pose to servo to during this cycle.
    fn send_target(&mut self, pose: &Pose) -> Result<(), RobotError>;
    /// Keeps the link alive without moving (hold the current target).
    fn send_hold(&mut self) -> Result<(), RobotError>;
    /// Stops the program and closes the link. Safe to call more than once.
    fn stop(&mut self) -> Result<(), RobotError>;
    /// Control period, s.
    fn period(&self) -> f64;
    /// The longest the loop waits for room in a full log queue before it stops the run, s:
    /// one control period, unless the link tolerates late data for longer (the RTDE link under
    /// `--timing simulator`, loopback only: a quarter of its stale timeout).
    fn log_wait(&self) -> f64 {
        self.period()
    }
}

/// What [`run_loop`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopReport {
    /// Cycles run.
    pub cycles: u64,
    /// The last state read.
    pub last_state: Option<RobotState>,
}

/// Runs `law` once per cycle until it returns `None` or `max_cycles` pass, then stops the
/// robot. Any error (a safety stop included) ends the loop; the robot has then been stopped by
/// whoever raised it, and `stop` is called again (it is idempotent).
pub fn run_loop<R: Robot>(
    robot: &mut R,
    max_cycles: u64,
    mut law: impl FnMut(&RobotState) -> Option<Pose>,
) -> Result<LoopReport, RobotError> {
    let mut report = LoopReport { cycles: 0, last_state: None };
    let result = (|| -> Result<(), RobotError> {
        while report.cycles < max_cycles {
            let state = robot.read_state()?;
            report.last_state = Some(state);
            report.cycles += 1;
            match law(&state) {
                Some(target) => robot.send_target(&target)?,
                None => break,
            }
        }
        Ok(())
    })();
    let stopped = robot.stop();
    result?;
    stopped?;
    Ok(report)
}
