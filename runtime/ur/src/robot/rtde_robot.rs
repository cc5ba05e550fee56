//! [`Robot`] over RTDE: a UR (or the virtual robot) running `faac_servo.script`.
//!
//! Connect sequence: RTDE handshake (V, v), outputs at 125 Hz below controller major 5 and
//! 500 Hz from 5 (overridable), one input recipe (six target doubles, command, heartbeat),
//! start, first state, then — unless told not to — render and upload the servo program and
//! wait, cycle by cycle and bounded, for `runtime_state == PLAYING` and the handshake.

use std::net::SocketAddr;
use std::time::{Duration, Instant};

/// The longest [`RtdeRobot::stop`] waits for the program to confirm the stop, wall time. The
/// program runs `stopj` on the command whether or not the confirmation arrives, and its watchdog
/// stops it if the link is gone.
pub const STOP_WAIT: Duration = Duration::from_millis(250);

use super::script::{self, ServoParams};
use super::{command, Pose, Registers, Robot, RobotError, RobotState, RUNTIME_PLAYING};
use crate::rtde::client::{Client, ClientConfig, ClientError};
use crate::rtde::codec::{ControllerVersion, Value};

/// How to reach and set up the robot.
#[derive(Debug, Clone)]
pub struct RtdeRobotConfig {
    /// RTDE address (port 30004 on a real robot).
    pub rtde: SocketAddr,
    /// Script port (30002/30003) to upload the program to; `None` to leave the program alone
    /// (dry run, or a program started on the pendant).
    pub script: Option<SocketAddr>,
    /// Output frequency, Hz; `None` for the controller's maximum.
    pub frequency: Option<f64>,
    /// Register map.
    pub registers: Registers,
    /// Servo parameters; `None` for [`ServoParams::for_period`] of the control period.
    pub servo: Option<ServoParams>,
    /// Client timeouts and protocol versions.
    pub client: ClientConfig,
    /// A missing data package after this long is an error; `None` for two periods.
    pub stale_after: Option<Duration>,
    /// Also subscribe to `ft_raw_wrench`.
    pub ft_raw_wrench: bool,
    /// Cycles to wait for the program to run.
    pub start_cycles: u32,
}

impl RtdeRobotConfig {
    /// Defaults for a robot at `rtde`, uploading to `script`.
    pub fn new(rtde: SocketAddr, script: Option<SocketAddr>) -> Self {
        Self {
            rtde,
            script,
            frequency: None,
            registers: Registers::default(),
            servo: None,
            client: ClientConfig::default(),
            stale_after: None,
            ft_raw_wrench: false,
            start_cycles: 1000,
        }
    }
}

struct Fields {
    timestamp: usize,
    pose: usize,
    speed: usize,
    force: usize,
    robot_mode: usize,
    safety_mode: usize,
    safety_bits: usize,
    runtime_state: usize,
    handshake: usize,
    raw: Option<usize>,
}

/// A UR robot over RTDE.
pub struct RtdeRobot {
    client: Option<Client>,
    input_id: u8,
    fields: Fields,
    period: f64,
    stale_after: Duration,
    heartbeat: i32,
    last_target: Pose,
    controller: ControllerVersion,
    /// The last data package's values (reused every cycle).
    values: Vec<Value>,
}

impl std::fmt::Debug for RtdeRobot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RtdeRobot")
            .field("controller", &self.controller)
            .field("period", &self.period)
            .finish_non_exhaustive()
    }
}

fn vec6(v: &Value) -> Pose {
    match v {
        Value::Vector6d(x) => *x,
        _ => [f64::NAN; 6],
    }
}

fn int(v: &Value) -> i64 {
    match v {
        Value::Int32(x) => i64::from(*x),
        Value::Uint32(x) => i64::from(*x),
        _ => -1,
    }
}

impl RtdeRobot {
    /// Connects, sets up the recipes, starts streaming and (if a script port is given)
    /// uploads and starts the servo program.
    pub fn connect(config: RtdeRobotConfig) -> Result<Self, RobotError> {
        let mut client = Client::connect(config.rtde, config.client.clone())?;
        let regs = config.registers;
        let frequency = config.frequency.unwrap_or(client.max_frequency());
        let handshake = format!("output_int_register_{}", regs.handshake);
        let mut names = vec![
            "timestamp",
            "actual_TCP_pose",
            "actual_TCP_speed",
            "actual_TCP_force",
            "robot_mode",
            "safety_mode",
            "safety_status_bits",
            "runtime_state",
            handshake.as_str(),
        ];
        if config.ft_raw_wrench {
            names.push("ft_raw_wrench");
        }
        let recipe = client.setup_outputs(Some(frequency), &names)?;
        let at = |n: &str| {
            recipe.index_of(n).ok_or(ClientError::UnknownField { direction: "output", field: n.to_owned() })
        };
        let fields = Fields {
            timestamp: at("timestamp")?,
            pose: at("actual_TCP_pose")?,
            speed: at("actual_TCP_speed")?,
            force: at("actual_TCP_force")?,
            robot_mode: at("robot_mode")?,
            safety_mode: at("safety_mode")?,
            safety_bits: at("safety_status_bits")?,
            runtime_state: at("runtime_state")?,
            handshake: at(&handshake)?,
            raw: if config.ft_raw_wrench { Some(at("ft_raw_wrench")?) } else { None },
        };
        let mut inputs: Vec<String> =
            (0..6).map(|i| format!("input_double_register_{}", u16::from(regs.target) + i)).collect();
        inputs.push(format!("input_int_register_{}", regs.command));
        inputs.push(format!("input_int_register_{}", regs.heartbeat));
        let input_names: Vec<&str> = inputs.iter().map(String::as_str).collect();
        let input_id = client.setup_inputs(&input_names)?.id;
        client.start()?;
        let period = 1.0 / frequency;
        let stale_after = config.stale_after.unwrap_or(Duration::from_secs_f64(2.0 * period));
        let controller = client.controller_version();
        let mut robot = Self {
            client: Some(client),
            input_id,
            fields,
            period,
            stale_after,
            heartbeat: 0,
            last_target: [0.0; 6],
            controller,
            values: Vec::with_capacity(names.len()),
        };
        // The first package may take longer than a cycle (setup just finished).
        let first = robot.read_with(config.client.reply_timeout)?;
        robot.last_target = first.tcp_pose;
        robot.send_hold()?;
        if let Some(addr) = config.script {
            let servo = config.servo.unwrap_or(ServoParams::for_period(period));
            let text = script::render(&servo, &regs)?;
            script::upload(addr, &text, config.client.connect_timeout)?;
            let mut last = first;
            for _ in 0..config.start_cycles {
                last = robot.read_with(config.client.reply_timeout)?;
                if last.runtime_state == RUNTIME_PLAYING && last.handshake == 1 {
                    robot.send_hold()?;
                    return Ok(robot);
                }
                robot.send_hold()?;
            }
            return Err(RobotError::ProgramNotStarted {
                cycles: config.start_cycles,
                runtime_state: last.runtime_state,
                handshake: last.handshake,
            });
        }
        Ok(robot)
    }

    /// The controller version.
    pub fn controller_version(&self) -> ControllerVersion {
        self.controller
    }

    fn client(&mut self) -> Result<&mut Client, RobotError> {
        self.client.as_mut().ok_or(RobotError::Stopped)
    }

    fn read_with(&mut self, timeout: Duration) -> Result<RobotState, RobotError> {
        let client = self.client.as_mut().ok_or(RobotError::Stopped)?;
        // The newest package: after a stall the older ones are stale (counted as missed cycles
        // from the timestamp gap by the task loop).
        client.receive_latest_into(timeout, &mut self.values)?;
        let (values, f) = (&self.values, &self.fields);
        let get = |i: usize| values.get(i).copied().unwrap_or(Value::Bool(false));
        let timestamp = match get(f.timestamp) {
            Value::Double(t) => t,
            _ => f64::NAN,
        };
        Ok(RobotState {
            timestamp,
            tcp_pose: vec6(&get(f.pose)),
            tcp_speed: vec6(&get(f.speed)),
            tcp_force: vec6(&get(f.force)),
            ft_raw_wrench: f.raw.map(|i| vec6(&get(i))),
            robot_mode: int(&get(f.robot_mode)) as i32,
            safety_mode: int(&get(f.safety_mode)) as i32,
            safety_status_bits: int(&get(f.safety_bits)) as u32,
            runtime_state: int(&get(f.runtime_state)) as u32,
            handshake: int(&get(f.handshake)) as i32,
        })
    }

    fn send_command(&mut self, pose: Pose, cmd: i32) -> Result<(), RobotError> {
        self.heartbeat = self.heartbeat.wrapping_add(1);
        let [x, y, z, rx, ry, rz] = pose.map(Value::Double);
        let values = [x, y, z, rx, ry, rz, Value::Int32(cmd), Value::Int32(self.heartbeat)];
        let id = self.input_id;
        self.client()?.send(id, &values)?;
        Ok(())
    }
}

impl Robot for RtdeRobot {
    fn read_state(&mut self) -> Result<RobotState, RobotError> {
        let timeout = self.stale_after;
        self.read_with(timeout)
    }

    fn send_target(&mut self, pose: &Pose) -> Result<(), RobotError> {
        self.last_target = *pose;
        self.send_command(*pose, command::SERVO)
    }

    fn send_hold(&mut self) -> Result<(), RobotError> {
        let pose = self.last_target;
        self.send_command(pose, command::HOLD)
    }

    /// Sends the stop command and waits for the program to leave PLAYING, resending the
    /// command each cycle, for at most [`STOP_WAIT`] of wall time; then closes the link.
    fn stop(&mut self) -> Result<(), RobotError> {
        if self.client.is_none() {
            return Ok(());
        }
        let pose = self.last_target;
        let sent = self.send_command(pose, command::STOP);
        if sent.is_ok() {
            let deadline = Instant::now() + STOP_WAIT;
            loop {
                let left = deadline.saturating_duration_since(Instant::now());
                if left.is_zero() {
                    break;
                }
                match self.read_with(left.min(self.stale_after.max(Duration::from_millis(100)))) {
                    Ok(s) if s.runtime_state != RUNTIME_PLAYING => break,
                    Ok(_) => {
                        if self.send_command(pose, command::STOP).is_err() {
                            break;
                        }
                    }
                    Err(_) => break,
                }
            }
        }
        if let Some(c) = self.client.take() {
            c.close();
        }
        sent
    }

    fn period(&self) -> f64 {
        self.period
    }

    /// A quarter of the stale timeout, at least one period: one period with the tight defaults
    /// (stale after two periods), 50 ms under `--timing simulator` (stale after 200 ms), so that
    /// a log writer descheduled on a loaded machine beside a lockstep simulator is waited for.
    fn log_wait(&self) -> f64 {
        self.period.max(self.stale_after.as_secs_f64() / 4.0)
    }
}
