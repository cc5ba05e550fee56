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
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use anyhow::Context;

use faac_cli::run_config::{controller_config, limits_error, ForceSourceName, RunConfig};
use faac_cli::study::metrics::{segment, SegmentSpec};
use faac_cli::study::plot::{save, Profile, Series};
use faac_control::config::ControllerConfig;
use faac_ur::robot::rtde_robot::{RtdeRobot, RtdeRobotConfig};
use faac_ur::robot::safety::SafeRobot;
use faac_ur::robot::task::{percentile, run_task, ForceSource, LogConfig, Record, TaskRun};
use faac_ur::robot::{run_loop, LoopReport, Pose, Robot, RobotState};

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
            eprintln!("run stopped early: {}", faac_ur::error_chain(&e));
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
        "outcome": run.outcome.as_ref().map_or_else(|e| faac_ur::error_chain(e), |()| "completed".into()),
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
    use std::time::Duration;

    const EXAMPLE: &str = include_str!("../../../examples/polishing.toml");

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
