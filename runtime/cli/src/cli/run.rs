//! `faac run`: drive a UR (or the virtual robot) from a TOML config.
//!
//! The config ([`RunConfig`], example `runtime/examples/polishing.toml`) names the robot
//! model, rate, registers, servo parameters, limits, F_d, teaching points, phases and the
//! controller variant. `--dry-run` connects, checks modes and limits over a few cycles and
//! moves nothing. Otherwise the servo program is uploaded and the controller variant named
//! by `controller` runs the task ([`faac_ur::robot::task::run_task`]) inside the safety
//! layer, one cycle per data package; the log, metrics, timing and figures go to `--out`.
//! `controller = "hold"` keeps the start pose (a link and limits test).

use std::io::Write;
use std::net::{SocketAddr, ToSocketAddrs};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

use anyhow::{anyhow, bail, Context};
use serde::Deserialize;

use faac_cli::study::metrics::{segment, SegmentSpec};
use faac_cli::study::plot::{save, Profile, Series};
use faac_control::config::ControllerConfig;
use faac_ur::robot::rtde_robot::{RtdeRobot, RtdeRobotConfig};
use faac_ur::robot::safety::{Limits, LimitsError, SafeRobot};
use faac_ur::robot::script::ServoParams;
use faac_ur::robot::task::{
    percentile, run_task, ForceSource, LogConfig, Phase as TaskPhase, Record, Task, TaskRun,
};
use faac_ur::robot::{run_loop, LoopReport, Pose, Registers, Robot, RobotState};
use nalgebra::Vector3;

/// The longest `robot.stale_after_ms` accepted (ms): a stale-data window beyond a second would
/// let the robot move on data that old; ur_rtde itself drops a connection after about 2.5 s of
/// silence (docs/rtde.md §3).
const MAX_STALE_AFTER_MS: f64 = 1000.0;

/// Arguments of `faac run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Robot host name or IP address.
    #[arg(long)]
    robot: String,
    /// The run configuration (TOML).
    #[arg(long)]
    config: PathBuf,
    /// Connect, check modes and limits, move nothing.
    #[arg(long)]
    dry_run: bool,
    /// Output directory (trace.csv, metrics.json, timing, figures).
    #[arg(long, default_value = "out/run")]
    out: PathBuf,
    /// No live status line.
    #[arg(long)]
    quiet: bool,
}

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
    /// `tcp_force` (`actual_TCP_force`, default) or `ft_raw_wrench` (e-Series).
    #[serde(default)]
    pub source: ForceSourceName,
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

    fn validate(&self) -> anyhow::Result<()> {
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
fn limits_error(e: LimitsError) -> anyhow::Error {
    anyhow!("limits: {e}")
}

/// The servo values and registers as the uploaded program will have them, checked whether or
/// not this run uploads it, so that a dry run refuses what the real run refuses: every number
/// in its range ([`faac_ur::robot::script::render`]) and the command and heartbeat in two
/// different input registers.
fn check_program_values(servo: &ServoParams, registers: &Registers) -> anyhow::Result<()> {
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
fn controller_config(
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

/// Connects to the robot (uploading the servo program when `robot` names a script port)
/// behind the safety layer with the file's limits, the program required unless `dry_run`.
fn connect(
    config: &RunConfig,
    robot: RtdeRobotConfig,
    dry_run: bool,
    stop: Arc<AtomicBool>,
    log: Box<dyn Write + Send>,
) -> anyhow::Result<SafeRobot<RtdeRobot>> {
    let inner = RtdeRobot::connect(robot).context("cannot connect to the robot")?;
    SafeRobot::try_new(inner, config.limits(dry_run), stop, log).map_err(limits_error)
}

/// Connects through the safety layer and checks `cycles` states without moving.
pub fn dry_run(
    config: &RunConfig,
    robot: RtdeRobotConfig,
    cycles: u64,
    stop: Arc<AtomicBool>,
    log: Box<dyn Write + Send>,
) -> anyhow::Result<LoopReport> {
    let mut robot = connect(config, robot, true, stop, log)?;
    let version = robot.inner().controller_version();
    let mut report = LoopReport { cycles: 0, last_state: None };
    let result = (|| -> anyhow::Result<()> {
        while report.cycles < cycles {
            let s = robot.read_state()?;
            report.cycles += 1;
            report.last_state = Some(s);
            robot.send_hold()?;
        }
        Ok(())
    })();
    let stopped = robot.stop();
    result?;
    stopped?;
    eprintln!("dry run: controller {version}, {} cycles, modes and limits ok", report.cycles);
    Ok(report)
}

/// Runs `law` through the safety layer for at most `cycles` cycles (the servo program is
/// uploaded by the connect). This is where the FAAC controller plugs in.
pub fn control(
    config: &RunConfig,
    robot: RtdeRobotConfig,
    cycles: u64,
    stop: Arc<AtomicBool>,
    log: Box<dyn Write + Send>,
    law: impl FnMut(&RobotState) -> Option<Pose>,
) -> anyhow::Result<LoopReport> {
    let mut robot = connect(config, robot, false, stop, log)?;
    Ok(run_loop(&mut robot, cycles, law)?)
}

/// Runs `faac run`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let text = std::fs::read_to_string(&args.config)
        .with_context(|| format!("cannot read {}", args.config.display()))?;
    let config = RunConfig::parse(&text).with_context(|| format!("in {}", args.config.display()))?;
    let robot = config.robot_config(&args.robot, args.dry_run)?;
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::SeqCst))
        .context("cannot install the ctrl+c handler")?;
    let variant = controller_config(&config, &robot)?;
    let rate = 1.0 / robot.servo.map_or(0.002, |s| s.t);
    if args.dry_run {
        dry_run(&config, robot, (rate * 0.5).ceil() as u64, stop, Box::new(std::io::stderr()))?;
        return Ok(ExitCode::SUCCESS);
    }
    let Some(cfg) = variant else {
        let cycles = (config.duration().max(1.0) * rate).ceil() as u64;
        let mut hold: Option<Pose> = None;
        let report = control(&config, robot, cycles, stop, Box::new(std::io::stderr()), |s| {
            Some(*hold.get_or_insert(s.tcp_pose))
        })?;
        eprintln!("held for {} cycles", report.cycles);
        return Ok(ExitCode::SUCCESS);
    };
    let run = execute(&config, &cfg, robot, stop, Box::new(std::io::stderr()), Some(&args.out), !args.quiet)?;
    let summary = write_results(&config, &run, &args.out)?;
    eprintln!("{summary}");
    match run.outcome {
        Ok(()) => Ok(ExitCode::SUCCESS),
        Err(e) => {
            eprintln!("run stopped early: {e}");
            Ok(ExitCode::FAILURE)
        }
    }
}

/// Connects (uploading the servo program), runs the controller variant `cfg` (from
/// [`controller_config`]) over the task through the safety layer and collects the log (also
/// written to `out/trace.csv`).
pub fn execute(
    config: &RunConfig,
    cfg: &ControllerConfig,
    robot: RtdeRobotConfig,
    stop: Arc<AtomicBool>,
    log: Box<dyn Write + Send>,
    out: Option<&std::path::Path>,
    status: bool,
) -> anyhow::Result<TaskRun> {
    let period = robot.servo.map_or(cfg.params.sample_time, |s| s.t);
    let task = config.task(period);
    let csv = match out {
        Some(dir) => {
            std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
            Some(dir.join("trace.csv"))
        }
        None => None,
    };
    let mut robot = connect(config, robot, false, stop, log)?;
    let force = match config.force.source {
        ForceSourceName::TcpForce => ForceSource::TcpForce,
        ForceSourceName::FtRawWrench => ForceSource::FtRawWrench,
    };
    let log = LogConfig {
        csv,
        capacity: None,
        status_every: if status { ((0.2 / period).round() as u64).max(1) } else { 0 },
        phase_names: task.phases.iter().map(|p| p.name.clone()).collect(),
    };
    Ok(run_task(&mut robot, cfg, &task, force, log)?)
}

/// Cycle-timing figures of a run, µs.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Timing {
    /// Cycles.
    pub cycles: u64,
    /// Period between packages p50, p99, p99.9, max (µs).
    pub period_us: [f64; 4],
    /// Controller step p50, p99.9, max (µs).
    pub compute_us: [f64; 3],
    /// Missed cycles (timestamp gaps).
    pub missed: u64,
}

/// Timing of the records.
pub fn timing(records: &[Record]) -> Timing {
    let mut p: Vec<f64> = records.iter().skip(1).map(|r| r.period * 1e6).collect();
    let mut c: Vec<f64> = records.iter().map(|r| r.compute * 1e6).collect();
    Timing {
        cycles: records.len() as u64,
        period_us: [
            percentile(&mut p, 50.0),
            percentile(&mut p, 99.0),
            percentile(&mut p, 99.9),
            percentile(&mut p, 100.0),
        ],
        compute_us: [percentile(&mut c, 50.0), percentile(&mut c, 99.9), percentile(&mut c, 100.0)],
        missed: records.last().map_or(0, |r| r.missed),
    }
}

/// Writes `metrics.json` (per contact phase, study::metrics), `timing.json` and the profile
/// figure into `out`; returns a human summary.
pub fn write_results(config: &RunConfig, run: &TaskRun, out: &std::path::Path) -> anyhow::Result<String> {
    let recs = &run.log.records;
    let cfg = faac_control::variants::config(&config.controller)?;
    let dt = cfg.params.sample_time;
    let task = config.task(dt);
    let mut phases = Vec::new();
    for ((start, len), p) in task.boundaries().into_iter().zip(&task.phases) {
        if !p.contact {
            continue;
        }
        let (a, b) = (start as usize, ((start + len) as usize).min(recs.len()));
        if a >= b {
            continue;
        }
        let force: Vec<f64> = recs[a..b].iter().map(|r| r.f).collect();
        let spec = SegmentSpec {
            f_d: task.f_d.norm(),
            f_contact: cfg.params.f_contact,
            steady_fraction: 0.25,
            diverge_force: config.limits.max_force,
        };
        phases.push(serde_json::json!({ "phase": p.name, "metrics": segment(&force, dt, &spec) }));
    }
    let t = timing(recs);
    std::fs::create_dir_all(out)?;
    let json = serde_json::json!({
        "controller": config.controller,
        "cycles": run.report.cycles,
        "records_sent": run.sent,
        "records_written": run.log.written,
        "phases": phases,
        "timing": t,
        "outcome": run.outcome.as_ref().map_or_else(|e| e.to_string(), |()| "completed".into()),
    });
    std::fs::write(out.join("metrics.json"), serde_json::to_string_pretty(&json)?)?;
    let time: Vec<f64> = recs.iter().map(|r| r.t).collect();
    let col = |f: fn(&Record) -> f64| recs.iter().map(f).collect::<Vec<f64>>();
    let profile = Profile {
        title: format!("faac run: {}", config.controller),
        t: time,
        series: vec![
            Series { label: "force F (N)".into(), values: col(|r| r.f), reference: Some(col(|r| r.f_d)) },
            Series { label: "mass λ_M,3 (kg)".into(), values: col(|r| r.out.lambda_m3), reference: None },
            Series {
                label: "damping λ_D,3 (N·s/m)".into(),
                values: col(|r| r.out.lambda_d3),
                reference: None,
            },
            Series { label: "tank T (J)".into(), values: col(|r| r.out.tank), reference: None },
            Series {
                label: "z, z_c (m)".into(),
                values: col(|r| r.x[2]),
                reference: Some(col(|r| r.out.x_c[2])),
            },
        ],
    };
    save(&profile, &out.join("profile"))?;
    Ok(format!(
        "{} cycles, {} records sent, {} written; period p50 {:.1} p99 {:.1} p99.9 {:.1} max {:.1} µs; compute p50 {:.2} p99.9 {:.2} max {:.2} µs; missed {}; results in {}",
        run.report.cycles,
        run.sent,
        run.log.written,
        t.period_us[0],
        t.period_us[1],
        t.period_us[2],
        t.period_us[3],
        t.compute_us[0],
        t.compute_us[1],
        t.compute_us[2],
        t.missed,
        out.display()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faac_ur::rtde::server::{Listen, Model, ServerConfig, VirtualRobot};

    const EXAMPLE: &str = include_str!("../../../examples/polishing.toml");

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

    #[test]
    fn dry_run_checks_without_moving() {
        let mut sc = ServerConfig::new(Model::Ur10e);
        sc.lockstep = true;
        let vr = VirtualRobot::start(sc, Listen::any_port("127.0.0.1".parse().unwrap())).unwrap();
        // The virtual robot's home pose is inside the example's box.
        let c = RunConfig::parse(EXAMPLE).unwrap();
        let mut rc = c.robot_config("127.0.0.1", true).unwrap();
        rc.rtde = vr.rtde_addr;
        rc.stale_after = Some(Duration::from_millis(300));
        let before = vr.pose();
        let report =
            dry_run(&c, rc, 50, Arc::new(AtomicBool::new(false)), Box::new(std::io::sink())).unwrap();
        assert_eq!(report.cycles, 50);
        assert_eq!(vr.pose(), before);
        assert_eq!(vr.program(), None);
    }

    #[test]
    fn dry_run_reports_a_pose_outside_the_box() {
        let mut sc = ServerConfig::new(Model::Ur10e);
        sc.lockstep = true;
        let vr = VirtualRobot::start(sc, Listen::any_port("127.0.0.1".parse().unwrap())).unwrap();
        let text =
            EXAMPLE.replace("workspace_min = [0.2, -0.4, -0.01]", "workspace_min = [0.52, -0.4, -0.01]");
        let c = RunConfig::parse(&text).unwrap();
        let mut rc = c.robot_config("127.0.0.1", true).unwrap();
        rc.rtde = vr.rtde_addr;
        rc.stale_after = Some(Duration::from_millis(300));
        let err =
            dry_run(&c, rc, 50, Arc::new(AtomicBool::new(false)), Box::new(std::io::sink())).unwrap_err();
        assert_eq!(
            err.to_string(),
            "safety stop at cycle 0 (t = 0.0020 s): actual position [0.5000, 0.0000, 0.2000] outside the workspace box [0.5200, -0.4000, -0.0100] .. [0.9000, 0.4000, 0.5000]"
        );
    }
}
