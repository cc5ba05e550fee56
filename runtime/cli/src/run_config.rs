//! The `faac run` configuration: the TOML file ([`RunConfig`], example
//! `runtime/examples/polishing.toml`) parsed and checked, and what it resolves to (the task,
//! the safety limits, the robot connection, the controller variant). It lives in the library so
//! that the dry run, the real run, the tests and the fuzz target read it through one parser.

use std::net::{SocketAddr, ToSocketAddrs};
use std::time::Duration;

use anyhow::{anyhow, bail, Context};
use serde::Deserialize;

use crate::engine::Engine;
use faac_control::config::ControllerConfig;
use faac_ur::model::Model;
use faac_ur::robot::netft::{range as netft_range, NetFtConfig, DEFAULT_PORT as NETFT_PORT};
use faac_ur::robot::rtde_robot::RtdeRobotConfig;
use faac_ur::robot::safety::{Limits, LimitsError};
use faac_ur::robot::script::ServoParams;
use faac_ur::robot::task::{Phase as TaskPhase, Task};
use faac_ur::robot::{Pose, Registers};
use nalgebra::Vector3;

/// The longest `robot.stale_after_ms` accepted (ms): the robot must never move on data older
/// than a quarter second, and a stop (one stale wait, the ramp, the stop handshake) must end
/// within a second. ur_rtde itself drops a connection after about 2.5 s of silence
/// (docs/rtde.md §3).
pub const MAX_STALE_AFTER_MS: f64 = 250.0;

/// The slowest `robot.frequency` accepted, Hz: below it the program's watchdog (at most half
/// the rate, at least 10 Hz) has no valid value.
pub const MIN_FREQUENCY_HZ: f64 = 20.0;

/// The longest task accepted, s (all phases together): a day.
pub const MAX_TASK_SECONDS: f64 = 86_400.0;

/// The most `[[phases]]` a task has: the log keeps fixed-size accumulators per phase (41 KB each).
pub const MAX_PHASES: usize = 256;

/// The longest phase name, characters.
pub const MAX_PHASE_NAME: usize = 64;

/// The simulator timing profile's stale-data threshold, ms: a loaded 2-core machine running
/// the virtual robot beside the client delays packages by tens of ms.
pub const SIMULATOR_STALE_AFTER_MS: f64 = 200.0;

/// The whole configuration file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// Controller variant name (from the rules file), or `hold`.
    pub controller: String,
    /// Robot and link.
    pub robot: RobotSection,
    /// Register map.
    #[serde(default)]
    pub registers: RegisterSection,
    /// servoj parameters.
    #[serde(default)]
    pub servo: ServoSection,
    /// Safety limits (`require_program` is set by the run, not by the file).
    pub limits: Limits,
    /// The task.
    pub task: TaskSection,
    /// Taught poses.
    #[serde(default)]
    pub teaching_points: Vec<TeachingPoint>,
    /// Task phases, in order.
    #[serde(default)]
    pub phases: Vec<Phase>,
    /// Force input.
    #[serde(default)]
    pub force: ForceSection,
}

/// `[force]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceSection {
    /// `tcp_force` (`actual_TCP_force`, default), `ft_raw_wrench` (e-Series) or `netft` (an
    /// external ATI Net F/T; the keys below).
    #[serde(default)]
    pub source: ForceSourceName,
    /// Net F/T host name or address (required for `netft`).
    pub host: Option<String>,
    /// Net F/T RDT port, default 49152.
    pub port: Option<u16>,
    /// Counts per N, [1, 1e9], default 1e6.
    pub counts_per_force: Option<f64>,
    /// Counts per N·m, [1, 1e9], default 1e6.
    pub counts_per_torque: Option<f64>,
    /// Rotation vector of the sensor frame in the tool frame, rad, norm ≤ 2π, default 0.
    pub sensor_rotation: Option<[f64; 3]>,
    /// Records averaged for the bias, [10, 10000], default 100.
    pub bias_samples: Option<u32>,
    /// Largest peak-to-peak change of a force component while zeroing, N, (0, 100], default 1.
    pub bias_tolerance: Option<f64>,
    /// Largest bias force magnitude accepted, N, (0, 2000], default 50.
    pub max_bias: Option<f64>,
    /// Oldest record accepted (and the wait for the first), ms, [1, 1000], default 10.
    pub timeout_ms: Option<f64>,
}

/// `[force] source`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ForceSourceName {
    /// `actual_TCP_force`.
    #[default]
    TcpForce,
    /// `ft_raw_wrench`.
    FtRawWrench,
    /// An ATI Net F/T (RDT over UDP).
    Netft,
}

impl ForceSection {
    /// The Net F/T settings with the sensor at `addr`, every value range-checked; the error
    /// names the key.
    pub fn netft_at(&self, addr: SocketAddr) -> Result<NetFtConfig, ValueError> {
        let d = NetFtConfig::new(addr);
        let timeout = match self.timeout_ms {
            None => d.timeout,
            Some(ms) => {
                let (lo, hi) = netft_range::TIMEOUT_MS;
                if !(lo..=hi).contains(&ms) {
                    return Err(ValueError::new(
                        "force.timeout_ms",
                        format!("force.timeout_ms = {ms} must be in [{lo}, {hi}] ms"),
                    ));
                }
                Duration::from_secs_f64(ms / 1000.0)
            }
        };
        let c = NetFtConfig {
            addr,
            counts_per_force: self.counts_per_force.unwrap_or(d.counts_per_force),
            counts_per_torque: self.counts_per_torque.unwrap_or(d.counts_per_torque),
            sensor_rotation: self.sensor_rotation.unwrap_or(d.sensor_rotation),
            bias_samples: self.bias_samples.unwrap_or(d.bias_samples),
            bias_tolerance: self.bias_tolerance.unwrap_or(d.bias_tolerance),
            max_bias: self.max_bias.unwrap_or(d.max_bias),
            timeout,
        };
        c.validate().map_err(|e| ValueError::new(&format!("force.{}", e.key), format!("force.{e}")))?;
        Ok(c)
    }

    /// The Net F/T settings, the host resolved; `None` unless `source = "netft"`.
    pub fn netft(&self) -> anyhow::Result<Option<NetFtConfig>> {
        if self.source != ForceSourceName::Netft {
            return Ok(None);
        }
        let host = self.host.as_deref().context("force.host is required with source = \"netft\"")?;
        let port = self.port.unwrap_or(NETFT_PORT);
        let addr = resolve(host, port).context("force.host")?;
        Ok(Some(self.netft_at(addr)?))
    }

    /// Checks the section without resolving the host: the Net F/T keys only with `netft`, a
    /// host and every value in range.
    fn validate(&self) -> Result<(), ValueError> {
        if self.source != ForceSourceName::Netft {
            let given = [
                ("host", self.host.is_some()),
                ("port", self.port.is_some()),
                ("counts_per_force", self.counts_per_force.is_some()),
                ("counts_per_torque", self.counts_per_torque.is_some()),
                ("sensor_rotation", self.sensor_rotation.is_some()),
                ("bias_samples", self.bias_samples.is_some()),
                ("bias_tolerance", self.bias_tolerance.is_some()),
                ("max_bias", self.max_bias.is_some()),
                ("timeout_ms", self.timeout_ms.is_some()),
            ];
            if let Some((key, _)) = given.iter().find(|(_, g)| *g) {
                let key = format!("force.{key}");
                return refuse(&key, format!("{key} is a Net F/T setting: it needs source = \"netft\""));
            }
            return Ok(());
        }
        match self.host.as_deref() {
            None => return refuse("force", "force.host is required with source = \"netft\"".into()),
            Some("") => return refuse("force.host", "force.host is empty".into()),
            Some(_) => {}
        }
        let port = self.port.unwrap_or(NETFT_PORT);
        if port == 0 {
            return refuse("force.port", "force.port = 0 must be in [1, 65535]".into());
        }
        self.netft_at(SocketAddr::from(([127, 0, 0, 1], port))).map(|_| ())
    }
}

/// `[robot]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// `ur3`, `ur5`, `ur10` (CB3), `ur3e`, `ur5e`, `ur10e`, `ur16e`, `ur20` or `ur30`
    /// ([`faac_ur::model::Model`]).
    pub model: String,
    /// Mass of everything on the tool flange (tool, sensor, adapter), kg: at most the model's
    /// rated payload. Set the same payload on the pendant.
    pub payload: f64,
    /// RTDE port.
    #[serde(default = "default_rtde_port")]
    pub rtde_port: u16,
    /// Script port.
    #[serde(default = "default_script_port")]
    pub script_port: u16,
    /// Dashboard port (asked for the software version and remote control before connecting).
    #[serde(default = "default_dashboard_port")]
    pub dashboard_port: u16,
    /// Output frequency, Hz.
    pub frequency: Option<f64>,
    /// Stale-data threshold, ms (default: the timing profile's).
    pub stale_after_ms: Option<f64>,
    /// Timing profile: the defaults of `stale_after_ms` and `[servo] watchdog_hz`.
    #[serde(default)]
    pub timing: TimingProfile,
}

/// `[robot] timing`: where the defaults of the link's timeouts come from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimingProfile {
    /// A real robot: stale after two control periods, watchdog after ten.
    #[default]
    Robot,
    /// The virtual robot on this machine: stale after [`SIMULATOR_STALE_AFTER_MS`], watchdog at
    /// the slowest accepted rate (10 Hz). Refused unless the robot host is a loopback address.
    Simulator,
}

fn default_rtde_port() -> u16 {
    30004
}

fn default_script_port() -> u16 {
    30002
}

fn default_dashboard_port() -> u16 {
    29999
}

/// `[registers]`.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegisterSection {
    /// First target double register.
    pub target: u8,
    /// Command int register.
    pub command: u8,
    /// Heartbeat int register.
    pub heartbeat: u8,
    /// Handshake output int register.
    pub handshake: u8,
}

impl Default for RegisterSection {
    fn default() -> Self {
        let r = Registers::default();
        Self { target: r.target, command: r.command, heartbeat: r.heartbeat, handshake: r.handshake }
    }
}

/// `[servo]`; missing values take ur_rtde's defaults.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoSection {
    /// servoj lookahead_time, s.
    pub lookahead: Option<f64>,
    /// servoj gain.
    pub gain: Option<f64>,
    /// Watchdog frequency, Hz.
    pub watchdog_hz: Option<f64>,
    /// stopj deceleration, rad/s².
    pub stop_decel: Option<f64>,
}

/// `[task]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSection {
    /// Desired contact force F_d, N (what the surface exerts on the tool).
    pub f_d: [f64; 3],
}

/// `[[teaching_points]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeachingPoint {
    /// Name.
    pub name: String,
    /// Pose (x, y, z, rx, ry, rz).
    pub pose: Pose,
}

/// `[[phases]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Phase {
    /// Name.
    pub name: String,
    /// Duration, s.
    pub duration: f64,
    /// Apply `task.f_d` during the phase (otherwise F_d = 0).
    #[serde(default)]
    pub contact: bool,
    /// Teaching point x_r starts at (default: where the previous phase ended, or the start pose).
    pub from: Option<String>,
    /// Teaching point x_r reaches at the phase's end, linearly (default: `from`).
    pub to: Option<String>,
}

impl RunConfig {
    /// Parses and validates a config file's text.
    pub fn parse(text: &str) -> anyhow::Result<Self> {
        let c: Self = toml::from_str(text).context("invalid run config")?;
        c.validate().map_err(|e| {
            let at = position(text, &e.key)
                .map_or(String::new(), |(line, col)| format!("line {line}, column {col}: "));
            anyhow!("{at}{}", e.message)
        })?;
        Ok(c)
    }

    pub fn validate(&self) -> Result<(), ValueError> {
        self.validate_model()?;
        if let Err(e) = self.limits.validate() {
            let key = format!("limits.{}", e.key());
            return refuse(&key, limits_error(e).to_string());
        }
        if let Some(f) = self.robot.frequency {
            let max = self.model().rate();
            if !(MIN_FREQUENCY_HZ..=max).contains(&f) {
                return refuse(
                    "robot.frequency",
                    format!(
                        "robot.frequency = {f:?} must be a number in [{MIN_FREQUENCY_HZ}, {max}] Hz (a {} sends at most {max} Hz)",
                        self.robot.model
                    ),
                );
            }
        }
        let total = self.duration();
        if total.is_nan() || total > MAX_TASK_SECONDS {
            return refuse(
                "phases",
                format!(
                    "the phases last {total:?} s together; a task lasts at most {MAX_TASK_SECONDS} s (a day)"
                ),
            );
        }
        if let Some(ms) = self.robot.stale_after_ms {
            if !(ms.is_finite() && ms > 0.0 && ms <= MAX_STALE_AFTER_MS) {
                return refuse(
                    "robot.stale_after_ms",
                    format!("robot.stale_after_ms = {ms:?} must be a number in (0, {MAX_STALE_AFTER_MS}]"),
                );
            }
        }
        if !self.task.f_d.iter().all(|f| f.is_finite()) {
            return refuse("task.f_d", "task.f_d must be finite".into());
        }
        let f_d = Vector3::from(self.task.f_d).norm();
        if f_d > self.limits.max_force {
            return refuse(
                "task.f_d",
                format!(
                    "task.f_d has magnitude {f_d:?} N, above limits.max_force = {} N",
                    self.limits.max_force
                ),
            );
        }
        if self.phases.is_empty() && self.controller != "hold" {
            return refuse("", "no [[phases]]: a task needs at least one phase".into());
        }
        for (i, p) in self.teaching_points.iter().enumerate() {
            if !p.pose.iter().all(|x| x.is_finite()) || !self.limits.in_workspace(&p.pose) {
                return refuse(
                    &format!("teaching_points.{i}.pose"),
                    format!("teaching point `{}` {:?} is not inside the workspace box", p.name, p.pose),
                );
            }
        }
        self.validate_phase_names()?;
        for (i, p) in self.phases.iter().enumerate() {
            if !(p.duration.is_finite() && p.duration > 0.0) {
                return refuse(
                    &format!("phases.{i}.duration"),
                    format!("phase `{}`: duration {:?} must be > 0", p.name, p.duration),
                );
            }
            for (key, point) in [("from", &p.from), ("to", &p.to)] {
                let Some(point) = point else { continue };
                if !self.teaching_points.iter().any(|t| &t.name == point) {
                    return refuse(
                        &format!("phases.{i}.{key}"),
                        format!("phase `{}`: no teaching point `{point}`", p.name),
                    );
                }
            }
        }
        self.force.validate()?;
        if self.force.source == ForceSourceName::FtRawWrench && !self.model().spec().e_series {
            return refuse(
                "force.source",
                format!(
                    "force.source = \"ft_raw_wrench\" needs an e-Series robot; robot.model = `{}` is a CB3",
                    self.robot.model
                ),
            );
        }
        Ok(())
    }

    /// At most [`MAX_PHASES`] phases, each named by 1 to [`MAX_PHASE_NAME`] characters the
    /// trace's `phase_name` column can hold.
    fn validate_phase_names(&self) -> Result<(), ValueError> {
        if self.phases.len() > MAX_PHASES {
            return refuse(
                "phases",
                format!("{} [[phases]]: a task has at most {MAX_PHASES}", self.phases.len()),
            );
        }
        for (i, p) in self.phases.iter().enumerate() {
            let bad = p.name.chars().any(|c| c == ',' || c == '"' || c.is_control());
            if p.name.trim().is_empty() || p.name.chars().count() > MAX_PHASE_NAME || bad {
                return refuse(
                    &format!("phases.{i}.name"),
                    format!(
                        "phase name {:?}: a name is 1 to {MAX_PHASE_NAME} characters without commas, quotes or control characters (the trace's phase_name column)",
                        p.name
                    ),
                );
            }
        }
        Ok(())
    }

    /// The model is known, the payload within its rating and every teaching point within its
    /// reach (measured from the base frame's origin to the TCP: conservative for a tool that
    /// sticks out of the flange).
    fn validate_model(&self) -> Result<(), ValueError> {
        let Some(model) = Model::from_name(&self.robot.model) else {
            return refuse(
                "robot.model",
                format!("robot.model `{}` is not one of {}", self.robot.model, Model::names()),
            );
        };
        let spec = model.spec();
        let payload = self.robot.payload;
        if !(payload.is_finite() && (0.0..=spec.payload).contains(&payload)) {
            return refuse(
                "robot.payload",
                format!(
                    "robot.payload = {payload:?} kg must be in [0, {}] kg, the rated payload of a {} (docs/deploy.md, Robot models)",
                    spec.payload,
                    model.name()
                ),
            );
        }
        for (i, p) in self.teaching_points.iter().enumerate() {
            let r = (p.pose[0] * p.pose[0] + p.pose[1] * p.pose[1] + p.pose[2] * p.pose[2]).sqrt();
            if r.is_nan() || r > spec.reach {
                return refuse(
                    &format!("teaching_points.{i}.pose"),
                    format!(
                        "teaching point `{}` is {r:.3} m from the robot's base, beyond the {} m reach of a {}",
                        p.name,
                        spec.reach,
                        model.name()
                    ),
                );
            }
        }
        Ok(())
    }

    /// The safety limits: the file's, with the program required unless `dry_run`.
    pub fn limits(&self, dry_run: bool) -> Limits {
        Limits { require_program: !dry_run, ..self.limits.clone() }
    }

    /// The robot model (checked by `validate`).
    pub fn model(&self) -> Model {
        Model::from_name(&self.robot.model).unwrap_or(Model::Ur10e)
    }

    /// The control period, s: 1 / `robot.frequency`, by default the model's rate.
    pub fn period(&self) -> f64 {
        1.0 / self.robot.frequency.unwrap_or(self.model().rate())
    }

    /// The dashboard server's address on `host`.
    pub fn dashboard_addr(&self, host: &str) -> anyhow::Result<SocketAddr> {
        resolve(host, self.robot.dashboard_port)
    }

    /// Asks the dashboard on `host` for the software version, the robot mode and (e-Series)
    /// remote control, and refuses a robot that is not in remote control (a program sent to
    /// the script port would not run) or whose software is not the model's generation (a CB3
    /// runs 3.x, an e-Series 5.x or later). The dry run and the run both ask; returns one line
    /// saying what it found.
    pub fn check_dashboard(&self, host: &str) -> anyhow::Result<String> {
        let addr = self.dashboard_addr(host)?;
        let d = faac_ur::robot::dashboard::query(addr).with_context(|| {
            format!("the dashboard at {addr} (robot.dashboard_port, --dashboard-port) does not answer")
        })?;
        let e_series = self.model().spec().e_series;
        match d.major() {
            Some(m) if (m >= 5) != e_series => bail!(
                "the dashboard at {addr} reports `{}`, but robot.model = `{}` is {}",
                d.version,
                self.robot.model,
                if e_series { "an e-Series (software 5 or later)" } else { "a CB3 (software 3)" }
            ),
            _ => {}
        }
        if let Some(rc) = &d.remote_control {
            if !rc.to_ascii_lowercase().contains("true") {
                bail!(
                    "the robot is not in remote control (the dashboard at {addr} answers `{rc}`): switch the pendant to Remote Control (docs/deploy.md §1), or a program sent to the script port does not run"
                );
            }
        }
        Ok(format!(
            "dashboard {addr}: {}, {}{}",
            d.version,
            d.robot_mode,
            d.remote_control.map_or(String::new(), |r| format!(", remote control {r}"))
        ))
    }

    /// The script port the servo program is uploaded to, on `host`.
    pub fn script_addr(&self, host: &str) -> anyhow::Result<SocketAddr> {
        resolve(host, self.robot.script_port)
    }

    /// The robot connection settings for `host` (with the script port to upload to unless
    /// `dry_run`).
    pub fn robot_config(&self, host: &str, dry_run: bool) -> anyhow::Result<RtdeRobotConfig> {
        let rtde = resolve(host, self.robot.rtde_port)?;
        if self.robot.timing == TimingProfile::Simulator && !rtde.ip().is_loopback() {
            bail!(
                "robot.timing = \"simulator\" is for the virtual robot on this machine, but {host} is {}, not a \
                 loopback address; a real robot takes the default timing = \"robot\"",
                rtde.ip()
            );
        }
        let mut c = RtdeRobotConfig::new(rtde, None);
        if !dry_run {
            c.script = Some(self.script_addr(host)?);
        }
        c.frequency = self.robot.frequency;
        c.ft_raw_wrench = self.force.source == ForceSourceName::FtRawWrench;
        let period = self.period();
        let (stale_after_ms, watchdog_hz) = self.timeouts();
        // `validate` bounds the value, so the conversion cannot overflow.
        c.stale_after = Some(Duration::from_secs_f64(stale_after_ms / 1000.0));
        let r = self.registers;
        c.registers = Registers {
            target: r.target,
            command: r.command,
            heartbeat: r.heartbeat,
            handshake: r.handshake,
        };
        let d = ServoParams::for_period(period);
        let s = self.servo;
        let servo = ServoParams {
            t: period,
            lookahead: s.lookahead.unwrap_or(d.lookahead),
            gain: s.gain.unwrap_or(d.gain),
            watchdog_hz,
            stop_decel: s.stop_decel.unwrap_or(d.stop_decel),
        };
        check_program_values(&servo, &c.registers)?;
        c.servo = Some(servo);
        Ok(c)
    }

    /// The link's stale-data threshold (ms) and the program's watchdog rate (Hz): the file's
    /// values, or the timing profile's defaults.
    pub fn timeouts(&self) -> (f64, f64) {
        let period = self.period();
        let (stale, watchdog) = match self.robot.timing {
            TimingProfile::Robot => (2.0 * period * 1e3, ServoParams::for_period(period).watchdog_hz),
            TimingProfile::Simulator => (SIMULATOR_STALE_AFTER_MS, faac_ur::robot::script::MIN_WATCHDOG_HZ),
        };
        (self.robot.stale_after_ms.unwrap_or(stale), self.servo.watchdog_hz.unwrap_or(watchdog))
    }

    /// One line saying which timing applies, for the run's output.
    pub fn timing_line(&self) -> String {
        let (stale, watchdog) = self.timeouts();
        let which = match self.robot.timing {
            TimingProfile::Robot => "robot (tight: for a real arm)",
            TimingProfile::Simulator => {
                "simulator (loose: for the virtual robot on this machine, loopback only)"
            }
        };
        format!("timing profile {which}: stale after {stale} ms, watchdog {watchdog} Hz")
    }

    /// Checks the robot's first state against the task: the orientation the task commands
    /// from the first cycle (the first teaching point's) must be within one cycle's
    /// `max_rotation_step` of the robot's, or the safety layer would stop the run at its first
    /// command. The dry run calls it, so that it refuses what the run would stop on.
    pub fn check_start(&self, state: &faac_ur::robot::RobotState) -> anyhow::Result<()> {
        let Some(first) = self.teaching_points.first() else { return Ok(()) };
        let turn = faac_ur::robot::safety::rotation_angle(&state.tcp_pose, &first.pose);
        if turn.is_nan() || turn > self.limits.max_rotation_step {
            bail!(
                "the task commands teaching point `{}`'s orientation {:?} from the first cycle, {turn:.4} rad \
                 from the robot's {:?}, above limits.max_rotation_step = {} rad per cycle: jog the tool to \
                 that orientation first",
                first.name,
                &first.pose[3..],
                &state.tcp_pose[3..],
                self.limits.max_rotation_step
            );
        }
        Ok(())
    }

    /// Total duration of the phases, s.
    pub fn duration(&self) -> f64 {
        self.phases.iter().map(|p| p.duration).sum()
    }

    /// The task for control period `period`: phase lengths rounded to whole cycles, teaching
    /// points resolved, the orientation of the first teaching point (if any).
    pub fn task(&self, period: f64) -> Task {
        let point = |name: &Option<String>| {
            name.as_ref()
                .and_then(|n| self.teaching_points.iter().find(|t| &t.name == n))
                .map(|t| Vector3::new(t.pose[0], t.pose[1], t.pose[2]))
        };
        let phases = self
            .phases
            .iter()
            .map(|p| TaskPhase {
                name: p.name.clone(),
                cycles: ((p.duration / period).round() as u64).max(1),
                contact: p.contact,
                from: point(&p.from),
                to: point(&p.to),
            })
            .collect();
        Task {
            phases,
            f_d: Vector3::from(self.task.f_d),
            rotation: self.teaching_points.first().map(|t| [t.pose[3], t.pose[4], t.pose[5]]),
        }
    }
}

/// The address of `host`'s port `port`: the robot's ports and the F/T sensor's.
fn resolve(host: &str, port: u16) -> anyhow::Result<SocketAddr> {
    (host, port)
        .to_socket_addrs()
        .with_context(|| format!("cannot resolve {host}"))?
        .next()
        .with_context(|| format!("{host} resolves to no address"))
}

/// A value the file gives that is out of its range, with the dotted path of its key
/// (`robot.stale_after_ms`, `phases.2.duration`; empty for the file as a whole).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ValueError {
    /// The key's path: table names, array indices and the key, dot-separated.
    pub key: String,
    /// What is wrong, naming the key and its range.
    pub message: String,
}

impl ValueError {
    fn new(key: &str, message: String) -> Self {
        Self { key: key.to_owned(), message }
    }
}

fn refuse(key: &str, message: String) -> Result<(), ValueError> {
    Err(ValueError::new(key, message))
}

/// Line and column (from 1; the column in characters) where the value of `key` (a
/// [`ValueError::key`] path) starts in `text`; for a missing key, the table that lacks it.
pub fn position(text: &str, key: &str) -> Option<(usize, usize)> {
    use toml::de::{DeTable, DeValue};
    let root = DeTable::parse(text).ok()?;
    let mut span = root.span();
    let mut table = Some(root.get_ref());
    let mut array: Option<&[toml::Spanned<DeValue<'_>>]> = None;
    for segment in key.split('.').filter(|s| !s.is_empty()) {
        let value = match (table, array) {
            (Some(t), _) => t.iter().find(|(k, _)| k.get_ref().as_ref() == segment).map(|(_, v)| v),
            (None, Some(a)) => segment.parse::<usize>().ok().and_then(|i| a.get(i)),
            (None, None) => None,
        };
        let Some(value) = value else { break };
        span = value.span();
        (table, array) = match value.get_ref() {
            DeValue::Table(t) => (Some(t), None),
            DeValue::Array(a) => (None, Some(&a[..])),
            _ => (None, None),
        };
    }
    let before = &text[..span.start.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Some((line, col))
}

/// A `[limits]` error, named as the file names it.
pub fn limits_error(e: LimitsError) -> anyhow::Error {
    anyhow!("limits: {e}")
}

/// The servo values and registers as the uploaded program will have them, checked whether or
/// not this run uploads it, so that a dry run refuses what the real run refuses: every number
/// in its range ([`faac_ur::robot::script::render`]) and the command and heartbeat in two
/// different input registers.
pub fn check_program_values(servo: &ServoParams, registers: &Registers) -> anyhow::Result<()> {
    faac_ur::robot::script::render(servo, registers).context("[servo] or [registers]")?;
    if registers.command == registers.heartbeat {
        bail!(
            "registers: command and heartbeat are both input_int_register_{}; they must differ",
            registers.command
        );
    }
    Ok(())
}

/// The file's controller variant (`None` for `hold`) from `engine` (the compiled variants, or
/// the reference evaluator over `faac run --rules FILE`: any variant the file declares),
/// checked against the robot's control period: one controller step per data package. The dry
/// run and the real run both call it.
pub fn controller_config(
    config: &RunConfig,
    robot: &RtdeRobotConfig,
    engine: &Engine,
) -> anyhow::Result<Option<ControllerConfig>> {
    if config.controller == "hold" {
        return Ok(None);
    }
    let cfg = engine.config(&config.controller)?;
    let period = robot.servo.map_or(cfg.params.sample_time, |s| s.t);
    if (period - cfg.params.sample_time).abs() > 1e-12 {
        bail!(
            "the robot's period {period} s differs from variant `{}`'s sample_time {} s (one control step \
             per data package); use a variant whose sample_time is {} ms (shipped: `faac`, 2 ms, for a \
             UR10e at 500 Hz; `faac_cb3`, 8 ms, for a CB3 UR10 at 125 Hz)",
            config.controller,
            cfg.params.sample_time,
            period * 1e3
        );
    }
    Ok(Some(cfg))
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = include_str!("../../examples/polishing.toml");

    #[test]
    fn example_config_parses() {
        let c = RunConfig::parse(EXAMPLE).unwrap();
        assert_eq!(c.controller, "faac");
        assert_eq!(c.teaching_points.len(), 3);
        let task = c.task(0.002);
        assert_eq!(task.cycles(), 9000);
        assert_eq!(task.phases[1].to, Some(Vector3::new(0.55, 0.2, 0.2)));
        assert!(task.phases[1].contact && !task.phases[2].contact);
        assert_eq!(c.duration(), 18.0);
        assert_eq!(c.task.f_d, [0.0, 0.0, 10.0]);
        let rc = c.robot_config("127.0.0.1", false).unwrap();
        assert_eq!(rc.rtde.port(), 30004);
        assert_eq!(rc.servo.unwrap().watchdog_hz, 50.0);
        assert!(rc.script.is_some());
        assert!(c.robot_config("127.0.0.1", true).unwrap().script.is_none());
    }

    /// What the real run refuses, the config check and the dry run refuse too.
    #[test]
    fn run_and_dry_run_refuse_the_same_configs() {
        let refused = |from: &str, to: &str, why: &str| {
            let text = EXAMPLE.replacen(from, to, 1);
            assert_ne!(text, EXAMPLE, "the edit `{from}` did not apply");
            let checked = RunConfig::parse(&text).and_then(|c| {
                let robot = c.robot_config("127.0.0.1", true)?;
                controller_config(&c, &robot, &Engine::Compiled).map(|_| ())
            });
            let err = format!("{:#}", checked.expect_err(why));
            assert!(err.contains(why), "{from} -> {to}: {err}");
        };
        refused("controller = \"faac\"", "controller = \"nope\"", "no controller variant `nope`");
        refused("controller = \"faac\"", "controller = \"\"", "no controller variant ``");
        refused("controller = \"faac\"", "controller = \"faac_cb3\"", "differs from variant `faac_cb3`");
        refused("lookahead = 0.1", "lookahead = 5.0", "outside [0.03, 0.2] s");
        refused("gain = 300.0", "gain = 0.0", "outside [100, 2000]");
        refused("heartbeat = 25", "heartbeat = 24", "command and heartbeat are both input_int_register_24");
        refused("f_d = [0.0, 0.0, 10.0]", "f_d = [0.0, 0.0, 1e6]", "above limits.max_force");
    }

    #[test]
    fn netft_example_parses() {
        let c = RunConfig::parse(include_str!("../../examples/polishing_netft.toml")).unwrap();
        assert_eq!(c.force.source, ForceSourceName::Netft);
        assert_eq!(c.force.netft().unwrap().unwrap().addr.port(), 49152);
    }

    #[test]
    fn a_task_needs_a_phase() {
        let start = EXAMPLE.find("[[phases]]").expect("the example has phases");
        let err = RunConfig::parse(&EXAMPLE[..start]).unwrap_err().to_string();
        assert!(err.contains("no [[phases]]"), "{err}");
    }

    #[test]
    fn stale_after_is_bounded() {
        let set = |v: &str| EXAMPLE.replace("# stale_after_ms = 4.0", &format!("stale_after_ms = {v}"));
        assert!(RunConfig::parse(&set("200.0")).is_ok());
        for v in ["1e300", "1e9", "1000.0", "250.5", "0.0", "-1.0", "nan"] {
            let err = RunConfig::parse(&set(v)).unwrap_err().to_string();
            assert!(err.contains("robot.stale_after_ms") && err.contains("(0, 250]"), "{v}: {err}");
        }
    }

    #[test]
    fn frequency_and_duration_are_bounded() {
        let freq = |v: &str| EXAMPLE.replace("# frequency = 500.0", &format!("frequency = {v}"));
        assert_eq!(RunConfig::parse(&freq("250.0")).unwrap().period(), 0.004);
        for v in ["1e-300", "0.0", "19.9", "500.1", "nan", "inf"] {
            let err = RunConfig::parse(&freq(v)).unwrap_err().to_string();
            assert!(err.contains("robot.frequency") && err.contains("[20, 500] Hz"), "{v}: {err}");
        }
        let cb3 = freq("200.0").replace("model = \"ur10e\"", "model = \"ur10\"");
        assert!(RunConfig::parse(&cb3).unwrap_err().to_string().contains("[20, 125] Hz"));
        let long = EXAMPLE.replace("duration = 8.0", "duration = 1e12");
        assert!(RunConfig::parse(&long).unwrap_err().to_string().contains("at most 86400 s"));
    }

    #[test]
    fn timing_profiles() {
        let real = RunConfig::parse(EXAMPLE).unwrap();
        assert_eq!(real.timeouts(), (4.0, 50.0));
        assert!(real.timing_line().starts_with("timing profile robot"), "{}", real.timing_line());
        let sim_text = EXAMPLE.replace("rtde_port = 30004", "rtde_port = 30004\ntiming = \"simulator\"");
        let sim = RunConfig::parse(&sim_text).unwrap();
        assert_eq!(sim.timeouts(), (SIMULATOR_STALE_AFTER_MS, 10.0));
        let rc = sim.robot_config("127.0.0.1", false).unwrap();
        assert_eq!(rc.stale_after, Some(Duration::from_millis(200)));
        assert_eq!(rc.servo.unwrap().watchdog_hz, 10.0);
        // Never against a robot elsewhere on the network.
        let err = sim.robot_config("192.0.2.7", false).unwrap_err().to_string();
        assert!(err.contains("not a loopback address"), "{err}");
        // A value in the file wins over the profile.
        let own = sim_text.replace("[servo]", "[servo]\nwatchdog_hz = 25.0");
        assert_eq!(RunConfig::parse(&own).unwrap().timeouts(), (SIMULATOR_STALE_AFTER_MS, 25.0));
    }

    #[test]
    fn netft_keys_are_checked_at_load_with_their_name() {
        let with = |keys: &str| EXAMPLE.replacen("source = \"tcp_force\"", keys, 1);
        let ok = RunConfig::parse(&with("source = \"netft\"\nhost = \"127.0.0.1\"")).unwrap();
        let c = ok.force.netft().unwrap().unwrap();
        assert_eq!((c.addr.port(), c.bias_samples, c.timeout), (49152, 100, Duration::from_millis(10)));
        assert!(RunConfig::parse(EXAMPLE).unwrap().force.netft().unwrap().is_none());
        let refused = |keys: &str, why: &str| {
            let err = format!("{:#}", RunConfig::parse(&with(keys)).unwrap_err());
            assert!(err.contains(why), "{keys}: {err}");
        };
        refused("source = \"netft\"", "force.host is required");
        refused("source = \"tcp_force\"\nhost = \"x\"", "force.host is a Net F/T setting");
        refused("source = \"netft\"\nhost = \"h\"\nport = 0", "force.port = 0 must be in [1, 65535]");
        refused(
            "source = \"netft\"\nhost = \"h\"\ncounts_per_force = 0.0",
            "force.counts_per_force = 0 must be in",
        );
        refused("source = \"netft\"\nhost = \"h\"\ncounts_per_torque = 1e12", "force.counts_per_torque");
        refused(
            "source = \"netft\"\nhost = \"h\"\nsensor_rotation = [7.0, 0.0, 0.0]",
            "force.sensor_rotation",
        );
        refused(
            "source = \"netft\"\nhost = \"h\"\nbias_samples = 5",
            "force.bias_samples = 5 must be in [10, 10000]",
        );
        refused("source = \"netft\"\nhost = \"h\"\nbias_tolerance = -1.0", "force.bias_tolerance");
        refused("source = \"netft\"\nhost = \"h\"\nmax_bias = 1e9", "force.max_bias");
        for ms in ["0.0", "1e300", "nan", "2000.0"] {
            refused(&format!("source = \"netft\"\nhost = \"h\"\ntimeout_ms = {ms}"), "force.timeout_ms");
        }
        refused("source = \"netft\"\nhost = \"h\"\ngain = 3", "unknown field `gain`");
    }

    #[test]
    fn bad_configs_are_refused() {
        // Where `needle` starts in `text`, as "line L, column C" (from 1).
        let at = |text: &str, needle: &str| {
            let start = text.find(needle).expect("the edit applied");
            let line = text[..start].matches('\n').count() + 1;
            let col = start - text[..start].rfind('\n').map_or(0, |i| i + 1) + 1;
            format!("line {line}, column {col}")
        };
        let swap = EXAMPLE.replace("workspace_min = [0.2, -0.4, -0.01]", "workspace_min = [0.2, 0.5, -0.01]");
        assert_eq!(
            RunConfig::parse(&swap).unwrap_err().to_string(),
            format!(
                "{}: limits: workspace_min[1] = 0.5 must be below workspace_max[1] = 0.4, both within ±2 m",
                at(&swap, "[0.2, 0.5, -0.01]")
            )
        );
        let unknown = EXAMPLE.replace("max_step = 0.002", "max_stp = 0.002");
        assert!(format!("{:#}", RunConfig::parse(&unknown).unwrap_err()).contains("unknown field `max_stp`"));
        let model = EXAMPLE.replace("model = \"ur10e\"", "model = \"ur6\"");
        assert_eq!(
            RunConfig::parse(&model).unwrap_err().to_string(),
            format!(
                "{}: robot.model `ur6` is not one of ur3, ur5, ur10, ur3e, ur5e, ur10e, ur16e, ur20, ur30",
                at(&model, "\"ur6\"")
            )
        );
        let outside = EXAMPLE.replace("pose = [0.55, 0.2, 0.2", "pose = [0.55, 0.6, 0.2");
        let err = RunConfig::parse(&outside).unwrap_err().to_string();
        assert!(
            err.starts_with(&format!("{}: teaching point `end`", at(&outside, "[0.55, 0.6, 0.2"))),
            "{err}"
        );
        let missing = EXAMPLE.replace("to = \"above\"", "to = \"nowhere\"");
        assert_eq!(
            RunConfig::parse(&missing).unwrap_err().to_string(),
            format!("{}: phase `retract`: no teaching point `nowhere`", at(&missing, "\"nowhere\""))
        );
        let ramp = EXAMPLE.replace("ramp_cycles = 5", "ramp_cycles = 4294967295");
        assert_eq!(
            RunConfig::parse(&ramp).unwrap_err().to_string(),
            format!("{}: limits: ramp_cycles = 4294967295 must be in 0..=25", at(&ramp, "4294967295"))
        );
    }

    /// Every model: the example's task (teaching points 0.62-0.64 m from the base) fits every
    /// arm but the UR3 and UR3e (0.5 m reach); a payload up to the rating passes, one above it,
    /// negative or NaN is refused, naming the key's line.
    #[test]
    fn the_model_bounds_reach_and_payload() {
        let with = |model: &str, payload: &str| {
            EXAMPLE
                .replace("model = \"ur10e\"", &format!("model = \"{model}\""))
                .replace("payload = 2.0 ", &format!("payload = {payload} "))
        };
        for m in Model::ALL {
            let rating = m.spec().payload;
            let text = with(m.name(), &format!("{rating:?}"));
            let parsed = RunConfig::parse(&text);
            if m.spec().reach < 0.62 {
                let err = parsed.unwrap_err().to_string();
                assert!(
                    err.contains(&format!(
                        "teaching point `start` is 0.618 m from the robot's base, beyond the 0.5 m reach of a {}",
                        m.name()
                    )),
                    "{err}"
                );
                continue;
            }
            let c = parsed.unwrap_or_else(|e| panic!("{m:?}: {e}"));
            assert_eq!(c.model(), m);
            for bad in [format!("{:?}", rating + 0.1), "-1.0".into(), "nan".into()] {
                let err = RunConfig::parse(&with(m.name(), &bad)).unwrap_err().to_string();
                assert!(
                    err.contains(&format!(
                        "robot.payload = {} kg must be in [0, {rating}] kg",
                        bad.replace("nan", "NaN")
                    )),
                    "{m:?}: {err}"
                );
                assert!(err.starts_with("line 11, column 11: "), "{err}");
            }
        }
        let missing = EXAMPLE.replace("payload = 2.0 ", "# payload = 2.0 ");
        assert!(format!("{:#}", RunConfig::parse(&missing).unwrap_err()).contains("missing field `payload`"));
    }

    /// A phase name the trace's `phase_name` column cannot hold is refused, as is a task of
    /// more phases than the log keeps accumulators for.
    #[test]
    fn phase_names_fit_the_trace() {
        for bad in ["pol,ish", "pol\\\"ish", "", "   ", "pol\\nish"] {
            let text = EXAMPLE.replace("name = \"polish\"", &format!("name = \"{bad}\""));
            let err = RunConfig::parse(&text).unwrap_err().to_string();
            assert!(
                err.contains("phase name") && err.contains("without commas, quotes or control characters"),
                "{bad:?}: {err}"
            );
        }
        let long =
            EXAMPLE.replace("name = \"polish\"", &format!("name = \"{}\"", "p".repeat(MAX_PHASE_NAME + 1)));
        assert!(RunConfig::parse(&long).unwrap_err().to_string().contains("phase name"));
        let start = EXAMPLE.find("[[phases]]").unwrap();
        let phase = "[[phases]]\nname = \"hold\"\nduration = 0.01\n";
        let many = format!("{}{}", &EXAMPLE[..start], phase.repeat(MAX_PHASES + 1));
        assert!(RunConfig::parse(&many).unwrap_err().to_string().contains("a task has at most 256"));
        assert!(RunConfig::parse(&format!("{}{}", &EXAMPLE[..start], phase.repeat(MAX_PHASES))).is_ok());
    }
}
