//! The `faac run` configuration: the TOML file ([`RunConfig`], example
//! `runtime/examples/polishing.toml`) parsed and checked, and what it resolves to (the task,
//! the safety limits, the robot connection, the controller variant). It lives in the library so
//! that the dry run, the real run, the tests and the fuzz target read it through one parser.

use std::net::{SocketAddr, ToSocketAddrs};
use std::time::Duration;

use anyhow::{anyhow, bail, Context};
use serde::Deserialize;

use faac_control::config::ControllerConfig;
use faac_ur::robot::netft::{range as netft_range, NetFtConfig, DEFAULT_PORT as NETFT_PORT};
use faac_ur::robot::rtde_robot::RtdeRobotConfig;
use faac_ur::robot::safety::{Limits, LimitsError};
use faac_ur::robot::script::ServoParams;
use faac_ur::robot::task::{Phase as TaskPhase, Task};
use faac_ur::robot::{Pose, Registers};
use nalgebra::Vector3;

/// The longest `robot.stale_after_ms` accepted (ms): a stale-data window beyond a second would
/// let the robot move on data that old; ur_rtde itself drops a connection after about 2.5 s of
/// silence (docs/rtde.md §3).
const MAX_STALE_AFTER_MS: f64 = 1000.0;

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
    pub fn netft_at(&self, addr: SocketAddr) -> anyhow::Result<NetFtConfig> {
        let d = NetFtConfig::new(addr);
        let timeout = match self.timeout_ms {
            None => d.timeout,
            Some(ms) => {
                let (lo, hi) = netft_range::TIMEOUT_MS;
                if !(lo..=hi).contains(&ms) {
                    bail!("force.timeout_ms = {ms} must be in [{lo}, {hi}] ms");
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
        c.validate().map_err(|e| anyhow!("force.{e}"))?;
        Ok(c)
    }

    /// The Net F/T settings, the host resolved; `None` unless `source = "netft"`.
    pub fn netft(&self) -> anyhow::Result<Option<NetFtConfig>> {
        if self.source != ForceSourceName::Netft {
            return Ok(None);
        }
        let host = self.host.as_deref().context("force.host is required with source = \"netft\"")?;
        let port = self.port.unwrap_or(NETFT_PORT);
        let addr = (host, port)
            .to_socket_addrs()
            .with_context(|| format!("force.host: cannot resolve {host}"))?
            .next()
            .with_context(|| format!("force.host: {host} resolves to no address"))?;
        self.netft_at(addr).map(Some)
    }

    /// Checks the section without resolving the host: the Net F/T keys only with `netft`, a
    /// host and every value in range.
    fn validate(&self) -> anyhow::Result<()> {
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
                bail!("force.{key} is a Net F/T setting: it needs source = \"netft\"");
            }
            return Ok(());
        }
        match self.host.as_deref() {
            None => bail!("force.host is required with source = \"netft\""),
            Some("") => bail!("force.host is empty"),
            Some(_) => {}
        }
        let port = self.port.unwrap_or(NETFT_PORT);
        if port == 0 {
            bail!("force.port = 0 must be in [1, 65535]");
        }
        self.netft_at(SocketAddr::from(([127, 0, 0, 1], port))).map(|_| ())
    }
}

/// `[robot]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// `ur10` or `ur10e`.
    pub model: String,
    /// RTDE port.
    #[serde(default = "default_rtde_port")]
    pub rtde_port: u16,
    /// Script port.
    #[serde(default = "default_script_port")]
    pub script_port: u16,
    /// Output frequency, Hz.
    pub frequency: Option<f64>,
    /// Stale-data threshold, ms (default two periods).
    pub stale_after_ms: Option<f64>,
}

fn default_rtde_port() -> u16 {
    30004
}

fn default_script_port() -> u16 {
    30002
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
        c.validate()?;
        Ok(c)
    }

    pub fn validate(&self) -> anyhow::Result<()> {
        if faac_ur::rtde::server::Model::from_name(&self.robot.model).is_none() {
            bail!("robot.model `{}` is not ur10 or ur10e", self.robot.model);
        }
        self.limits.validate().map_err(limits_error)?;
        if let Some(f) = self.robot.frequency {
            if !(f.is_finite() && f > 0.0) {
                bail!("robot.frequency = {f} must be a finite number > 0");
            }
        }
        if let Some(ms) = self.robot.stale_after_ms {
            if !(ms.is_finite() && ms > 0.0 && ms <= MAX_STALE_AFTER_MS) {
                bail!("robot.stale_after_ms = {ms} must be a number in (0, {MAX_STALE_AFTER_MS}]");
            }
        }
        if !self.task.f_d.iter().all(|f| f.is_finite()) {
            bail!("task.f_d must be finite");
        }
        let f_d = Vector3::from(self.task.f_d).norm();
        if f_d > self.limits.max_force {
            bail!("task.f_d has magnitude {f_d} N, above limits.max_force = {} N", self.limits.max_force);
        }
        if self.phases.is_empty() && self.controller != "hold" {
            bail!("no [[phases]]: a task needs at least one phase");
        }
        for p in &self.teaching_points {
            if !p.pose.iter().all(|x| x.is_finite()) || !self.limits.in_workspace(&p.pose) {
                bail!("teaching point `{}` {:?} is not inside the workspace box", p.name, p.pose);
            }
        }
        for p in &self.phases {
            if !(p.duration.is_finite() && p.duration > 0.0) {
                bail!("phase `{}`: duration {} must be > 0", p.name, p.duration);
            }
            for point in [&p.from, &p.to].into_iter().flatten() {
                if !self.teaching_points.iter().any(|t| &t.name == point) {
                    bail!("phase `{}`: no teaching point `{point}`", p.name);
                }
            }
        }
        self.force.validate()?;
        if self.force.source == ForceSourceName::FtRawWrench && self.robot.model == "ur10" {
            bail!("force.source = \"ft_raw_wrench\" needs an e-Series robot (ur10e)");
        }
        Ok(())
    }

    /// The safety limits: the file's, with the program required unless `dry_run`.
    pub fn limits(&self, dry_run: bool) -> Limits {
        Limits { require_program: !dry_run, ..self.limits.clone() }
    }

    /// The robot connection settings for `host`.
    pub fn robot_config(&self, host: &str, dry_run: bool) -> anyhow::Result<RtdeRobotConfig> {
        let resolve = |port: u16| -> anyhow::Result<SocketAddr> {
            (host, port)
                .to_socket_addrs()
                .with_context(|| format!("cannot resolve {host}"))?
                .next()
                .with_context(|| format!("{host} resolves to no address"))
        };
        let mut c = RtdeRobotConfig::new(resolve(self.robot.rtde_port)?, None);
        if !dry_run {
            c.script = Some(resolve(self.robot.script_port)?);
        }
        c.frequency = self.robot.frequency;
        c.ft_raw_wrench = self.force.source == ForceSourceName::FtRawWrench;
        // `validate` bounds the value, so the conversion cannot overflow.
        c.stale_after = self.robot.stale_after_ms.map(|ms| Duration::from_secs_f64(ms / 1000.0));
        let r = self.registers;
        c.registers = Registers {
            target: r.target,
            command: r.command,
            heartbeat: r.heartbeat,
            handshake: r.handshake,
        };
        let period =
            1.0 / self.robot.frequency.unwrap_or(if self.robot.model == "ur10" { 125.0 } else { 500.0 });
        let d = ServoParams::for_period(period);
        let s = self.servo;
        let servo = ServoParams {
            t: period,
            lookahead: s.lookahead.unwrap_or(d.lookahead),
            gain: s.gain.unwrap_or(d.gain),
            watchdog_hz: s.watchdog_hz.unwrap_or(d.watchdog_hz),
            stop_decel: s.stop_decel.unwrap_or(d.stop_decel),
        };
        check_program_values(&servo, &c.registers)?;
        c.servo = Some(servo);
        Ok(c)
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

/// The file's controller variant (`None` for `hold`), checked against the robot's control
/// period: one controller step per data package. The dry run and the real run both call it.
pub fn controller_config(
    config: &RunConfig,
    robot: &RtdeRobotConfig,
) -> anyhow::Result<Option<ControllerConfig>> {
    if config.controller == "hold" {
        return Ok(None);
    }
    let cfg = faac_control::variants::config(&config.controller)?;
    let period = robot.servo.map_or(cfg.params.sample_time, |s| s.t);
    if (period - cfg.params.sample_time).abs() > 1e-12 {
        bail!(
            "the robot's period {period} s differs from variant `{}`'s sample_time {} s (one control step \
             per data package); use a variant with `set sample_time = {} ms`, such as `faac_cb3` for a \
             CB3 at 125 Hz",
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
                controller_config(&c, &robot).map(|_| ())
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
        assert!(RunConfig::parse(&set("300.0")).is_ok());
        for v in ["1e300", "1e9", "1000.5", "0.0", "-1.0", "nan"] {
            let err = RunConfig::parse(&set(v)).unwrap_err().to_string();
            assert!(err.contains("robot.stale_after_ms") && err.contains("(0, 1000]"), "{v}: {err}");
        }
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
        let swap = EXAMPLE.replace("workspace_min = [0.2, -0.4, -0.01]", "workspace_min = [0.2, 0.5, -0.01]");
        let err = RunConfig::parse(&swap).unwrap_err();
        assert_eq!(err.to_string(), "limits: workspace_min[1] = 0.5 must be below workspace_max[1] = 0.4");
        let unknown = EXAMPLE.replace("max_step = 0.002", "max_stp = 0.002");
        assert!(format!("{:#}", RunConfig::parse(&unknown).unwrap_err()).contains("unknown field `max_stp`"));
        let model = EXAMPLE.replace("model = \"ur10e\"", "model = \"ur5\"");
        assert_eq!(
            RunConfig::parse(&model).unwrap_err().to_string(),
            "robot.model `ur5` is not ur10 or ur10e"
        );
        let outside = EXAMPLE.replace("pose = [0.55, 0.2, 0.2", "pose = [0.55, 0.6, 0.2");
        assert!(RunConfig::parse(&outside).unwrap_err().to_string().starts_with("teaching point `end`"));
        let missing = EXAMPLE.replace("to = \"above\"", "to = \"nowhere\"");
        assert_eq!(
            RunConfig::parse(&missing).unwrap_err().to_string(),
            "phase `retract`: no teaching point `nowhere`"
        );
    }
}
