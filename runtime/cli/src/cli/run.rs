//! `faac run`: drive a UR (or the virtual robot) from a TOML config.
//!
//! The config ([`RunConfig`], example `runtime/examples/polishing.toml`) names the robot
//! model, rate, registers, servo parameters, limits, F_d, teaching points, phases and the
//! controller variant. `--dry-run` connects, checks modes and limits over a few cycles and
//! moves nothing. Otherwise the servo program is uploaded and the controller variant named
//! by `controller` runs the task ([`faac_ur::robot::task::run_task`]) inside the safety
//! layer, one cycle per data package; the log, metrics, timing and figures go to a new folder
//! `out/runs/<UTC timestamp>` or to `--out` ([`faac_cli::out_dir`]: a folder that holds
//! results is refused unless `--force`). `controller = "hold"` keeps the start pose (a link
//! and limits test).
//!
//! SIGINT (Ctrl+C), SIGTERM and SIGHUP all request the same controlled stop
//! ([`on_stop_signals`]); a second one exits at once. A closed stderr pipe never stops the
//! robot: the run goes on under the safety layer, writes its files, and the command then ends
//! with status 141 ([`faac_cli::console`]).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::Context;

use faac_cli::engine::Engine;
use faac_cli::metrics::{segment_stream, SegmentMetrics, SegmentSpec};
use faac_cli::out_dir::{check_no_symlink, OutDir, Streaming, Writer};
use faac_cli::plot::{save_as, Marks, Profile, Series};
use faac_cli::run_config::{controller_config, limits_error, RunConfig, TimingProfile};
use faac_cli::run_status::{PhaseRow, StatusSink};
use faac_cli::{force_sensor, stderrln};
use faac_control::config::ControllerConfig;
use faac_ur::robot::log::stats::{Histogram, HISTOGRAM_RELATIVE_ERROR, PROFILE_CHANNELS};
use faac_ur::robot::rtde_robot::{RtdeRobot, RtdeRobotConfig};
use faac_ur::robot::safety::{SafeRobot, StopCause, StopRequest};
use faac_ur::robot::sensed::SensedRobot;
use faac_ur::robot::task::{
    run_task, ForceSensor, LogConfig, LogStats, LogWriter, Task, TaskRun, TraceColumn,
};
use faac_ur::robot::{run_loop, LoopReport, Pose, Robot, RobotState};

use super::run_files::{record_run, RunMcap, RunSources, RECORD_OUTPUTS};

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
    /// Output folder (trace.csv, metrics.json, profile figures, manifest.json) [default: a
    /// new folder out/runs/<UTC time>, never reused]. A folder that already holds a run's
    /// results is refused unless --force.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace the results in --out (never through a symbolic link).
    #[arg(long)]
    force: bool,
    /// No live status line.
    #[arg(long)]
    quiet: bool,
    /// Rules file: run its variant `controller` with the reference evaluator (no rebuild; any
    /// variant the file declares, with the checks of a compiled one).
    #[arg(long)]
    rules: Option<PathBuf>,
    /// Timing profile, overriding the file's `[robot] timing`: `simulator` (loose timeouts
    /// for the virtual robot on this machine; loopback hosts only) or `robot`.
    #[arg(long, value_parser = ["robot", "simulator"])]
    timing: Option<String>,
    /// RTDE port, overriding the file's `[robot] rtde_port` (as `faac virtual-robot --port`).
    #[arg(long)]
    port: Option<u16>,
    /// Script port, overriding the file's `[robot] script_port`.
    #[arg(long)]
    script_port: Option<u16>,
    /// Dashboard port, overriding the file's `[robot] dashboard_port`.
    #[arg(long)]
    dashboard_port: Option<u16>,
    /// Real-time scheduling for the control thread: SCHED_FIFO, mlockall, and with --cpu a CPU
    /// of its own; what the system refuses is named on stderr and the run goes on without it
    /// (docs/deploy.md, "Real time").
    #[arg(long)]
    realtime: bool,
    /// The CPU to pin the control thread to (with --realtime), 0 to nproc − 1.
    #[arg(long, requires = "realtime", value_parser = parse_cpu)]
    cpu: Option<usize>,
}

fn parse_cpu(s: &str) -> Result<usize, String> {
    let cpu: usize = s.parse().map_err(|_| format!("`{s}`: expected a CPU number"))?;
    faac_cli::realtime::check_cpu(cpu)?;
    Ok(cpu)
}

/// The real-time request of `args`, if `--realtime`.
fn realtime_request(args: &Args) -> Option<faac_cli::realtime::Request> {
    args.realtime.then_some(faac_cli::realtime::Request { cpu: args.cpu })
}

/// Applies `request` to the calling (control) thread and names each step on stderr.
fn apply_realtime(request: Option<&faac_cli::realtime::Request>) {
    for outcome in request.map(faac_cli::realtime::apply).unwrap_or_default() {
        let _ = stderrln!("{}", outcome.line());
    }
}

/// The file's config with the command line's overrides (timing profile, ports).
fn with_overrides(mut config: RunConfig, args: &Args) -> RunConfig {
    if let Some(t) = &args.timing {
        config.robot.timing = if t == "simulator" { TimingProfile::Simulator } else { TimingProfile::Robot };
    }
    if let Some(p) = args.port {
        config.robot.rtde_port = p;
    }
    if let Some(p) = args.script_port {
        config.robot.script_port = p;
    }
    if let Some(p) = args.dashboard_port {
        config.robot.dashboard_port = p;
    }
    config
}

/// The arguments of `args` that shaped the run beside its configuration file, as `faac run`
/// takes them ([`faac_cli::run_record::RunRecord::command_line`]); `--out`, `--force`,
/// `--quiet` and `--dry-run` change where and how it reports, not what it did, and are left out.
fn command_line(args: &Args) -> Vec<String> {
    let valued = [
        ("--robot", Some(args.robot.clone())),
        ("--rules", args.rules.as_ref().map(|p| p.display().to_string())),
        ("--timing", args.timing.clone()),
        ("--port", args.port.map(|p| p.to_string())),
        ("--script-port", args.script_port.map(|p| p.to_string())),
        ("--dashboard-port", args.dashboard_port.map(|p| p.to_string())),
    ];
    let mut line: Vec<String> =
        valued.into_iter().filter_map(|(f, v)| Some([f.to_string(), v?])).flatten().collect();
    if args.realtime {
        line.push("--realtime".into());
    }
    if let Some(cpu) = args.cpu {
        line.extend(["--cpu".into(), cpu.to_string()]);
    }
    line
}

/// Connects to the robot (uploading the servo program when `robot` names a script port)
/// behind the safety layer with the file's limits, the program required unless `dry_run`;
/// the external force `sensor`, if any (opened before, [`force_sensor::open`]), goes below the
/// safety layer.
fn connect(
    config: &RunConfig,
    robot: RtdeRobotConfig,
    dry_run: bool,
    stop: Arc<StopRequest>,
    log: Box<dyn Write + Send>,
    sensor: Option<Box<dyn ForceSensor>>,
) -> anyhow::Result<SafeRobot<SensedRobot<RtdeRobot>>> {
    let inner = RtdeRobot::connect(robot).context("cannot connect to the robot")?;
    let inner = force_sensor::sensed(inner, sensor);
    SafeRobot::try_new(inner, config.limits(dry_run), stop, log).map_err(limits_error)
}

/// Connects through the safety layer and checks `cycles` states without moving: modes,
/// limits and data as the run checks them, the task's start orientation against the robot's
/// ([`RunConfig::check_start`]), and that `script` (the port the run uploads the servo
/// program to, already rendered and checked by `robot_config`) accepts a connection.
pub fn dry_run(
    config: &RunConfig,
    robot: RtdeRobotConfig,
    script: Option<std::net::SocketAddr>,
    cycles: u64,
    stop: Arc<StopRequest>,
    log: Box<dyn Write + Send>,
) -> anyhow::Result<LoopReport> {
    if let Some(addr) = script {
        let timeout = robot.client.connect_timeout;
        std::net::TcpStream::connect_timeout(&addr, timeout).with_context(|| {
            format!(
                "the script port {addr} (robot.script_port, where the run uploads the servo program) refuses"
            )
        })?;
    }
    let sensor = force_sensor::open(config)?;
    let mut robot = connect(config, robot, true, stop, log, sensor)?;
    let version = robot.inner().inner().controller_version();
    let mut report = LoopReport { cycles: 0, last_state: None };
    let result = (|| -> anyhow::Result<()> {
        force_sensor::zero(&mut robot, config, &mut std::io::stderr(), None)?;
        while report.cycles < cycles {
            let s = robot.read_state()?;
            if report.cycles == 0 {
                config.check_start(&s)?;
            }
            report.cycles += 1;
            report.last_state = Some(s);
            robot.send_hold()?;
        }
        Ok(())
    })();
    let stopped = robot.stop();
    result?;
    stopped?;
    stderrln!("dry run: controller {version}, {} cycles, modes, limits and start pose ok", report.cycles)?;
    Ok(report)
}

/// Runs `law` through the safety layer for at most `cycles` cycles (the servo program is
/// uploaded by the connect). This is where the FAAC controller plugs in.
pub fn control(
    config: &RunConfig,
    robot: RtdeRobotConfig,
    cycles: u64,
    stop: Arc<StopRequest>,
    log: Box<dyn Write + Send>,
    law: impl FnMut(&RobotState) -> Option<Pose>,
) -> anyhow::Result<LoopReport> {
    let mut robot = connect(config, robot, false, stop, log, None)?;
    Ok(run_loop(&mut robot, cycles, law)?)
}

/// Installs the handlers of SIGINT, SIGTERM and SIGHUP: the first of them requests the
/// controlled stop on `stop` and says so on stderr (the line a supervisor can wait for); a
/// second exits at once with status 128 + the signal, leaving the arm to the servo program's
/// watchdog (at least 10 Hz), which stops it once the heartbeat ends.
pub fn on_stop_signals(stop: Arc<StopRequest>) -> anyhow::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])
        .context("cannot install the handlers of SIGINT, SIGTERM and SIGHUP")?;
    std::thread::Builder::new()
        .name("faac-signals".into())
        .spawn(move || {
            for signal in signals.forever() {
                let cause = match signal {
                    SIGINT => StopCause::Interrupt,
                    SIGTERM => StopCause::Terminate,
                    _ => StopCause::HangUp,
                };
                // A closed stderr must not keep the stop from happening: write errors are ignored.
                if stop.request(cause) {
                    let _ = stderrln!("\n{}: controlled stop (send it again to exit at once)", cause.name());
                } else {
                    let _ = stderrln!(
                        "\nsecond stop signal ({}): exiting at once; the robot program's watchdog stops the arm",
                        cause.name()
                    );
                    std::process::exit(128 + signal);
                }
            }
        })
        .context("cannot start the signal thread")?;
    Ok(())
}

/// The largest run configuration read, bytes.
const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// Reads the run configuration `path`: at most [`MAX_CONFIG_BYTES`], UTF-8, a leading
/// byte-order mark dropped; the configuration and its text.
fn read_config(path: &Path) -> anyhow::Result<(RunConfig, String)> {
    use std::io::Read as _;
    let file = std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut bytes = Vec::new();
    file.take(MAX_CONFIG_BYTES + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("cannot read {}", path.display()))?;
    anyhow::ensure!(
        bytes.len() as u64 <= MAX_CONFIG_BYTES,
        "{} is larger than {MAX_CONFIG_BYTES} bytes: not a run configuration",
        path.display()
    );
    let text = std::str::from_utf8(faac_cli::out_dir::strip_bom(&bytes))
        .map_err(|e| anyhow::anyhow!("{} is not UTF-8 text (byte {})", path.display(), e.valid_up_to()))?;
    let config = RunConfig::parse(text).with_context(|| format!("in {}", path.display()))?;
    Ok((config, text.to_string()))
}

/// Where the run's files go: `--out` if given (checked now, created later), otherwise a new
/// folder under `out/runs/` (its parents checked now).
enum OutChoice {
    Given(faac_cli::out_dir::Plan),
    NewRun,
}

fn out_choice(args: &Args) -> anyhow::Result<OutChoice> {
    Ok(match &args.out {
        Some(dir) => OutChoice::Given(OutDir::check(dir, Writer::Run, args.force)?),
        None => {
            check_no_symlink(&Path::new("out").join(faac_cli::out_dir::RUNS))?;
            OutChoice::NewRun
        }
    })
}

/// Runs `faac run`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let (config, config_text) = read_config(&args.config)?;
    let config = with_overrides(config, &args);
    let robot = config.robot_config(&args.robot, args.dry_run)?;
    let stop = Arc::new(StopRequest::new());
    on_stop_signals(Arc::clone(&stop))?;
    stderrln!("{}", config.timing_line())?;
    let engine = match &args.rules {
        Some(path) => super::study::reference_engine(Some(path))?,
        None => Engine::Compiled,
    };
    let variant = controller_config(&config, &robot, &engine)?;
    let rate = 1.0 / robot.servo.map_or(0.002, |s| s.t);
    // The output folder is checked by the dry run too, and created by neither check.
    let choice = out_choice(&args)?;
    stderrln!("{}", config.check_dashboard(&args.robot)?)?;
    if args.dry_run {
        if let Some(r) = realtime_request(&args) {
            stderrln!("{}", faac_cli::realtime::plan(&r))?;
        }
        let script = config.script_addr(&args.robot)?;
        let cycles = (rate * 0.5).ceil() as u64;
        dry_run(&config, robot, Some(script), cycles, stop, Box::new(std::io::stderr()))?;
        return Ok(ExitCode::SUCCESS);
    }
    let Some(cfg) = variant else {
        let cycles = (config.duration().max(1.0) * rate).ceil() as u64;
        let mut hold: Option<Pose> = None;
        let report = control(&config, robot, cycles, stop, Box::new(std::io::stderr()), |s| {
            Some(*hold.get_or_insert(s.tcp_pose))
        })?;
        stderrln!("held for {} cycles", report.cycles)?;
        return Ok(ExitCode::SUCCESS);
    };
    let dir = match choice {
        OutChoice::Given(plan) => plan.create()?,
        OutChoice::NewRun => OutDir::new_run(Path::new("out"))?,
    };
    let out = dir.root().to_path_buf();
    let mut files = RunFiles::new(dir);
    files.sources = RunSources::new(config_text, &engine);
    files.sources.command_line = command_line(&args);
    let view = if args.quiet { View::Warnings } else { View::Status };
    let rt = realtime_request(&args);
    let run = execute(
        &config,
        &cfg,
        robot,
        stop,
        Box::new(std::io::stderr()),
        Some(&mut files),
        view,
        rt.as_ref(),
    )?;
    let (summary, table) = write_results(&config, &cfg, &run, files)?;
    stderrln!("{}", faac_cli::run_status::phase_table(&table))?;
    stderrln!("{summary}")?;
    faac_cli::run_report::after_run(&out, args.force)?;
    match run.outcome {
        Ok(()) => Ok(ExitCode::SUCCESS),
        Err(e) => {
            stderrln!("run stopped early: {}", faac_ur::error_chain(&e))?;
            Ok(ExitCode::FAILURE)
        }
    }
}

/// The files `faac run` writes into its folder; trace.csv is streamed by the log writer (to a
/// temporary file, renamed when the run ends), the others are written at the end.
pub const OUTPUTS: [&str; 4] = ["trace.csv", "metrics.json", "profile.svg", "profile.png"];

/// A run's output folder while the run writes it: the folder, trace.csv and trace.mcap being
/// streamed, and what the run records for a replay.
#[derive(Debug)]
pub struct RunFiles {
    dir: OutDir,
    trace: Option<Streaming>,
    mcap: Option<RunMcap>,
    /// The run configuration's text and the rules file, for the replay record.
    pub sources: RunSources,
}

impl RunFiles {
    /// The run's files in `dir`.
    pub fn new(dir: OutDir) -> Self {
        Self { dir, trace: None, mcap: None, sources: RunSources::default() }
    }

    /// Renames the streamed trace to `trace.csv` (once; later calls do nothing); returns its
    /// path.
    pub fn commit_trace(&mut self) -> anyhow::Result<PathBuf> {
        if let Some(t) = self.trace.take() {
            t.commit(&mut self.dir)?;
        }
        Ok(self.dir.root().join(OUTPUTS[0]))
    }
}

/// What a run shows on stderr while it runs ([`faac_cli::run_status`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// Nothing (tests).
    Silent,
    /// The missed-cycle warnings only (`--quiet`).
    Warnings,
    /// The status line and the warnings.
    Status,
}

/// Everything allocated before connecting: the task, the output files (every name refused
/// unless absent or a regular file; trace.csv opened as a temporary file beside its name, for
/// the log writer), and the log writer with its queue, its accumulators and its sinks (the
/// live view), for a robot of period `period`.
pub fn prepare(
    config: &RunConfig,
    period: f64,
    out: Option<&mut RunFiles>,
    view: View,
) -> anyhow::Result<(Task, LogWriter)> {
    let task = config.task(period);
    let csv = match out {
        Some(files) => {
            files.dir.check_names(&OUTPUTS)?;
            files.dir.check_names(&[force_sensor::BIAS_FILE])?;
            files.dir.check_names(&RECORD_OUTPUTS)?;
            let trace = files.dir.stream(OUTPUTS[0])?;
            let file = trace.file()?;
            files.trace = Some(trace);
            Some((Box::new(file) as Box<dyn Write + Send>, files))
        }
        None => None,
    };
    let phase_names: Vec<String> = task.phases.iter().map(|p| p.name.clone()).collect();
    let mut sinks: Vec<Box<dyn faac_ur::robot::task::RecordSink>> = Vec::new();
    let csv = csv.map(|(csv, files)| {
        files.mcap = RunMcap::start(&mut files.dir, phase_names.clone(), &mut sinks);
        csv
    });
    if view != View::Silent {
        #[allow(clippy::cast_precision_loss, reason = "cycle counts are far below 2^52")]
        let total = task.cycles() as f64 * period;
        sinks.push(Box::new(StatusSink::stderr(view == View::Status, phase_names.clone(), total)));
    }
    let log = LogConfig { csv, capacity: None, phase_names, sinks };
    let log = LogWriter::start(log, period).context("cannot start the log writer")?;
    Ok((task, log))
}

/// Opens the outputs and starts the log ([`prepare`]), then connects (uploading the servo
/// program), runs the controller variant `cfg` (from [`controller_config`]) over the task
/// through the safety layer and returns what the loop and the log did (the records are in the
/// streamed trace: [`RunFiles::commit_trace`] names it `trace.csv`). Says on stderr when
/// control starts.
#[allow(
    clippy::too_many_arguments,
    reason = "the run's parts, each used once; no bundle of them is a concept"
)]
pub fn execute(
    config: &RunConfig,
    cfg: &ControllerConfig,
    robot: RtdeRobotConfig,
    stop: Arc<StopRequest>,
    log: Box<dyn Write + Send>,
    mut out: Option<&mut RunFiles>,
    view: View,
    realtime: Option<&faac_cli::realtime::Request>,
) -> anyhow::Result<TaskRun> {
    let period = robot.servo.map_or(cfg.params.sample_time, |s| s.t);
    let (task, writer) = prepare(config, period, out.as_deref_mut(), view)?;
    // After the log writer started (it stays an ordinary thread), before the connection.
    apply_realtime(realtime);
    let sensor = force_sensor::open(config)?;
    let mut robot = connect(config, robot, false, stop, log, sensor)?;
    force_sensor::zero(&mut robot, config, &mut std::io::stderr(), out.map(|f| &mut f.dir))?;
    let force = force_sensor::force_source(config);
    let _ = stderrln!(
        "control started: `{}`, {} cycles at {} Hz (ctrl+c, SIGTERM or SIGHUP: controlled stop)",
        config.controller,
        task.cycles(),
        faac_ur::robot::safety::fixed(1.0 / period, 0)
    );
    Ok(run_task(&mut robot, cfg, &task, force, writer))
}

/// Percentiles of a cycle-timing histogram, µs (within [`HISTOGRAM_RELATIVE_ERROR`]; `max` is
/// exact).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Percentiles {
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
    /// 99.9th percentile.
    pub p99_9: f64,
    /// Maximum.
    pub max: f64,
}

impl Percentiles {
    fn of(h: &Histogram) -> Self {
        let us = |p| h.percentile(p) * 1e6;
        Self { p50: us(50.0), p99: us(99.0), p99_9: us(99.9), max: us(100.0) }
    }
}

/// Cycle-timing figures of a run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Timing {
    /// Records the writer received.
    pub cycles: u64,
    /// Wall time between packages (from the second record on), µs.
    pub period_us: Percentiles,
    /// Wall time of the controller step, µs.
    pub compute_us: Percentiles,
    /// Relative error bound of the percentiles below the maximum (log-bucket histogram).
    pub percentile_relative_error: f64,
    /// Missed cycles (timestamp gaps).
    pub missed: u64,
}

/// Timing of a run, from the log's accumulators.
pub fn timing(stats: &LogStats) -> Timing {
    Timing {
        cycles: stats.records,
        period_us: Percentiles::of(&stats.period),
        compute_us: Percentiles::of(&stats.compute),
        percentile_relative_error: HISTOGRAM_RELATIVE_ERROR,
        missed: stats.missed,
    }
}

/// The study metrics of each contact phase, by phase name.
type ContactMetrics = Vec<(String, SegmentMetrics)>;

/// Per phase: the study metrics of each contact phase, over the records written (`trace.csv`,
/// read back one phase at a time, two passes each, in constant memory, through the one metric
/// implementation), and the end-of-run table's row of every phase from one more pass
/// ([`faac_cli::run_report::phase_rows`], the function `faac report` shows it with).
fn phase_metrics(
    config: &RunConfig,
    cfg: &ControllerConfig,
    written: u64,
    stats: &LogStats,
    trace: &Path,
) -> anyhow::Result<(ContactMetrics, Vec<PhaseRow>)> {
    let dt = cfg.params.sample_time;
    let task = config.task(dt);
    let spec = SegmentSpec {
        f_d: task.f_d.norm(),
        f_contact: cfg.params.f_contact,
        steady_fraction: 0.25,
        diverge_force: config.limits.max_force,
    };
    let mut phases = Vec::new();
    for (i, ((start, len), p)) in task.boundaries().into_iter().zip(&task.phases).enumerate() {
        let rows = start..(start + len).min(written);
        if rows.is_empty() || !p.contact {
            continue;
        }
        let force =
            TraceColumn::new(trace, "f", rows).with_context(|| format!("cannot read {}", trace.display()))?;
        let finite = stats.non_finite_by_phase.get(i).is_none_or(|&n| n == 0);
        let m = segment_stream(force.clone(), dt, &spec).with_state(finite);
        if let Some(e) = force.take_error() {
            return Err(e).with_context(|| format!("cannot read {} back", trace.display()));
        }
        phases.push((p.name.clone(), m));
    }
    let table = faac_cli::run_report::phase_rows(trace, cfg.params.f_contact)?;
    Ok((phases, table))
}

/// The profile figure, from the log's min/max envelope (at most two points per bucket).
fn profile(config: &RunConfig, stats: &LogStats) -> Profile {
    let (t, [f, f_d, m, d, tank, z, z_c]) = stats.profile.points();
    let series = |i: usize, values| Series::new(PROFILE_CHANNELS[i], values);
    Profile {
        title: format!("faac run: {}", config.controller),
        t,
        series: vec![
            series(0, f).with_reference("F_d", f_d),
            series(2, m),
            series(3, d).log_when_spanning(),
            series(4, tank),
            Series::new("z, z_c (m)", z).with_reference("z_c", z_c),
        ],
        marks: Marks::default(),
    }
}

/// How the run stopped, as metrics.json records it: the stop report's limit and message and
/// the wall time of each bounded step of the stop (the ramp, the robot's stop handshake), or
/// null when no safety stop ended the run.
fn stop_json(run: &TaskRun) -> serde_json::Value {
    use faac_ur::robot::task::TaskError;
    use faac_ur::robot::RobotError;
    match &run.outcome {
        Err(TaskError::Robot(RobotError::SafetyStop(r))) => serde_json::json!({
            "limit": format!("{:?}", r.limit),
            "message": r.message,
            "cycle": r.cycle,
            "ramp_ms": r.ramp.as_secs_f64() * 1e3,
            "handshake_ms": r.handshake.as_secs_f64() * 1e3,
        }),
        _ => serde_json::Value::Null,
    }
}

/// Names the streamed trace `trace.csv`, writes `metrics.json` (per contact phase,
/// crate::metrics; the per-phase table; timing; records sent, written and lost; divergence;
/// the stop and the log writer's wait, in ms) and the profile figure, then the folder's
/// manifest; returns a human summary and the per-phase table.
pub fn write_results(
    config: &RunConfig,
    cfg: &ControllerConfig,
    run: &TaskRun,
    mut files: RunFiles,
) -> anyhow::Result<(String, Vec<PhaseRow>)> {
    let stats = &run.log.stats;
    let trace = files.commit_trace()?;
    let outcome = run.outcome.as_ref().map_or_else(|e| faac_ur::error_chain(e), |()| "completed".into());
    if let Some(mcap) = files.mcap.take() {
        mcap.commit(&mut files.dir, &outcome);
    }
    let (phases, table) = phase_metrics(config, cfg, run.log.written, stats, &trace)?;
    let t = timing(stats);
    let lost = run.sent.saturating_sub(run.log.written);
    let diverged = stats.non_finite > 0 || phases.iter().any(|(_, m)| m.diverged);
    let stop = stop_json(run);
    let json = serde_json::json!({
        "controller": config.controller,
        faac_cli::run_report::PARAMS_KEY: faac_cli::run_report::params_json(cfg),
        "cycles": run.report.cycles,
        "records_sent": run.sent,
        "records_written": run.log.written,
        "records_lost": lost,
        "log_writer_finished": run.log.finished,
        "log_writer_wait_ms": run.log.wait.as_secs_f64() * 1e3,
        "stop": stop,
        "non_finite_records": stats.non_finite,
        "diverged": diverged,
        "phases": phases.iter().map(|(phase, m)| serde_json::json!({ "phase": phase, "metrics": m })).collect::<Vec<_>>(),
        "phase_table": table,
        "timing": t,
        "outcome": outcome,
    });
    files.dir.write_bytes(OUTPUTS[1], serde_json::to_string_pretty(&json)?.as_bytes())?;
    let figure = profile(config, stats);
    for name in &OUTPUTS[2..] {
        files.dir.write(name, |p| save_as(&figure, p).map_err(anyhow::Error::from))?;
    }
    if let Err(e) = record_run(&mut files.dir, &files.sources, config, cfg, run) {
        stderrln!("the replay record (replay.json) not written: {e:#}; the run's other results are")?;
    }
    let out = files.dir.root().to_path_buf();
    files.dir.finish(Some(serde_json::json!({ "controller": config.controller })))?;
    let stopping = match (&stop["ramp_ms"], &stop["handshake_ms"]) {
        (serde_json::Value::Number(r), serde_json::Value::Number(h)) => format!(
            "; stop: ramp {:.1} ms, handshake {:.1} ms, log writer {:.1} ms",
            r.as_f64().unwrap_or(f64::NAN),
            h.as_f64().unwrap_or(f64::NAN),
            run.log.wait.as_secs_f64() * 1e3
        ),
        _ => String::new(),
    };
    let summary = format!(
        "{} cycles, {} records sent, {} written, {lost} lost{}; period {} µs; compute {} µs; missed {}{stopping}; results in {}",
        run.report.cycles,
        run.sent,
        run.log.written,
        if diverged { "; DIVERGED (non-finite values or force beyond max_force)" } else { "" },
        t.period_us.summary(1),
        t.compute_us.summary(2),
        t.missed,
        out.display()
    );
    Ok((summary, table))
}

impl Percentiles {
    /// `p50 … p99 … p99.9 … max …` with `digits` decimals, or `n/a` when there were no
    /// samples (a run of one cycle has no period).
    fn summary(&self, digits: usize) -> String {
        if self.p50.is_nan() {
            return "n/a".into();
        }
        format!(
            "p50 {:.d$} p99 {:.d$} p99.9 {:.d$} max {:.d$}",
            self.p50,
            self.p99,
            self.p99_9,
            self.max,
            d = digits
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faac_ur::rtde::server::{Listen, Model, ServerConfig, VirtualRobot};
    use std::time::Duration;

    const EXAMPLE: &str = include_str!("../../../examples/polishing.toml");

    /// A lockstep virtual UR10e on loopback.
    fn lockstep_robot() -> VirtualRobot {
        let mut sc = ServerConfig::new(Model::Ur10e);
        sc.lockstep = true;
        VirtualRobot::start(sc, Listen::any_port("127.0.0.1".parse().unwrap())).unwrap()
    }

    /// `c`'s dry-run connection pointed at `vr`, with a stale threshold for a loaded machine.
    fn dry_robot_config(c: &RunConfig, vr: &VirtualRobot) -> RtdeRobotConfig {
        let mut rc = c.robot_config("127.0.0.1", true).unwrap();
        rc.rtde = vr.rtde_addr;
        rc.stale_after = Some(Duration::from_millis(300));
        rc
    }

    #[test]
    fn dry_run_checks_without_moving() {
        let vr = lockstep_robot();
        // The virtual robot's home pose is inside the example's box.
        let c = RunConfig::parse(EXAMPLE).unwrap();
        let rc = dry_robot_config(&c, &vr);
        let before = vr.pose();
        let report = dry_run(
            &c,
            rc,
            Some(vr.script_addr),
            50,
            Arc::new(StopRequest::new()),
            Box::new(std::io::sink()),
        )
        .unwrap();
        assert_eq!(report.cycles, 50);
        assert_eq!(vr.pose(), before);
        assert_eq!(vr.program(), None);
    }

    #[test]
    fn dry_run_reports_a_pose_outside_the_box() {
        let vr = lockstep_robot();
        let text =
            EXAMPLE.replace("workspace_min = [0.2, -0.4, -0.01]", "workspace_min = [0.52, -0.4, -0.01]");
        let c = RunConfig::parse(&text).unwrap();
        let rc = dry_robot_config(&c, &vr);
        let err =
            dry_run(&c, rc, None, 50, Arc::new(StopRequest::new()), Box::new(std::io::sink())).unwrap_err();
        assert_eq!(
            err.to_string(),
            "safety stop at cycle 0 (0.000 s into the run; robot clock 0.0020 s): actual position [0.5000, 0.0000, 0.2000] outside the workspace box [0.5200, -0.4000, -0.0100] .. [0.9000, 0.4000, 0.5000]"
        );
    }

    /// A task whose orientation is far from the robot's is refused by the dry run (the run's
    /// safety layer would stop at the first command), and so is a script port that refuses.
    #[test]
    fn dry_run_refuses_a_far_orientation_and_a_closed_script_port() {
        let vr = lockstep_robot();
        let dry = |text: &str, script| {
            let c = RunConfig::parse(text).unwrap();
            let rc = dry_robot_config(&c, &vr);
            dry_run(&c, rc, script, 20, Arc::new(StopRequest::new()), Box::new(std::io::sink()))
        };
        // The virtual robot's home orientation is [0, π, 0]; the example's is 7e-6 rad away.
        assert!(dry(EXAMPLE, Some(vr.script_addr)).is_ok());
        let turned = EXAMPLE.replacen("0.2, 0.0, 3.1416, 0.0]", "0.2, 0.0, 0.0, 0.0]", 1);
        let err = format!("{:#}", dry(&turned, Some(vr.script_addr)).unwrap_err());
        assert!(err.contains("teaching point `start`") && err.contains("max_rotation_step"), "{err}");
        // A port nothing listens on.
        let closed = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
        let err = format!("{:#}", dry(EXAMPLE, Some(closed)).unwrap_err());
        assert!(err.contains("script port") && err.contains("refuses"), "{err}");
        assert_eq!(vr.program(), None);
    }

    /// The run's files in `dir`, created with `--force` (the tests reuse their folders).
    fn files_in(dir: &Path) -> RunFiles {
        RunFiles::new(OutDir::check(dir, Writer::Run, true).unwrap().create().unwrap())
    }

    /// A FIFO or a folder where an output goes is refused before anything connects, even with
    /// `--force`, and nothing is created; without `--force` the run's results already there
    /// are refused by name before that.
    #[cfg(unix)]
    #[test]
    fn a_fifo_trace_csv_is_refused_before_connecting() {
        let vr = lockstep_robot();
        let c = RunConfig::parse(EXAMPLE).unwrap();
        let mut rc = c.robot_config("127.0.0.1", false).unwrap();
        rc.rtde = vr.rtde_addr;
        let dir = std::env::temp_dir().join(format!("faac-run-fifo-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // The folder is checked; then a FIFO appears where the trace goes.
        let mut files = files_in(&dir);
        let fifo = dir.join("trace.csv");
        assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
        let cfg = faac_control::variants::config("faac").unwrap();
        let before = vr.pose();
        let t0 = std::time::Instant::now();
        let stop = Arc::new(StopRequest::new());
        let err =
            execute(&c, &cfg, rc, stop, Box::new(std::io::sink()), Some(&mut files), View::Silent, None)
                .unwrap_err();
        assert!(t0.elapsed() < Duration::from_secs(2), "refused at once");
        assert_eq!(
            err.to_string(),
            format!("{} exists and is not a regular file (a FIFO, device or directory): refusing to write output there", fifo.display())
        );
        assert_eq!(vr.program(), None, "no program uploaded");
        assert_eq!(vr.pose(), before);
        // The folder's check refuses it too, with --force or without.
        for force in [false, true] {
            let err = OutDir::check(&dir, Writer::Run, force).unwrap_err();
            assert!(err.to_string().contains("trace.csv exists and is not a regular file"), "{err}");
        }
        drop(files);
        // A directory in place of metrics.json is refused the same way.
        std::fs::remove_file(&fifo).unwrap();
        let mut files = files_in(&dir);
        std::fs::create_dir_all(dir.join("metrics.json")).unwrap();
        let err = prepare(&c, 0.002, Some(&mut files), View::Silent).unwrap_err();
        assert!(err.to_string().contains("metrics.json exists and is not a regular file"), "{err}");
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, ["metrics.json"], "no temporary file left");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The paper's plant in process, answering at once: the loop runs some 100 times faster
    /// than 500 Hz, so the 4 s queue holds only tens of milliseconds of it. The robot reports
    /// a 1 s period, so that the loop waits up to 1 s for room in a full queue (a page-cache
    /// flush, another process on the cores) instead of stopping: it is paced by the writer.
    struct PlantRobot {
        plant: faac_ur::rtde::plant::PaperPlant,
        cycle: u64,
    }

    impl Robot for PlantRobot {
        fn read_state(&mut self) -> Result<RobotState, faac_ur::robot::RobotError> {
            use faac_ur::rtde::plant::VirtualPlant;
            self.cycle += 1;
            let (pose, force) = (self.plant.pose(), self.plant.force());
            let at_rest = RobotState::running(self.cycle as f64 * 0.002, pose, force);
            Ok(RobotState { tcp_speed: self.plant.speed(), ..at_rest })
        }
        fn send_target(&mut self, pose: &Pose) -> Result<(), faac_ur::robot::RobotError> {
            faac_ur::rtde::plant::VirtualPlant::step(&mut self.plant, pose, 0.002);
            Ok(())
        }
        fn send_hold(&mut self) -> Result<(), faac_ur::robot::RobotError> {
            Ok(())
        }
        fn stop(&mut self) -> Result<(), faac_ur::robot::RobotError> {
            Ok(())
        }
        fn period(&self) -> f64 {
            1.0
        }
    }

    /// The size of the MCAP file at `path`, which must be whole: it begins and ends with the
    /// MCAP magic (the end's is written last, after the summary), read without loading it.
    fn mcap_whole(path: &Path) -> u64 {
        use std::io::{Read, Seek, SeekFrom};
        const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";
        let mut f = std::fs::File::open(path).expect("trace.mcap written");
        let (mut head, mut tail) = ([0; 8], [0; 8]);
        f.read_exact(&mut head).unwrap();
        let len = f.seek(SeekFrom::End(-8)).unwrap() + 8;
        f.read_exact(&mut tail).unwrap();
        assert_eq!((&head, &tail), (MAGIC, MAGIC), "trace.mcap is a whole MCAP file");
        len
    }

    /// Peak resident set size of this process, bytes (`VmHWM`).
    fn peak_rss() -> u64 {
        let status = std::fs::read_to_string("/proc/self/status").unwrap();
        let line = status.lines().find(|l| l.starts_with("VmHWM:")).unwrap();
        line.split_whitespace().nth(1).unwrap().parse::<u64>().unwrap() * 1024
    }

    /// `FAAC_LONG_RUN_HOURS` (default 10) of one contact phase at 500 Hz through the run's own
    /// code (prepare, run_task, write_results, trace.csv on disk in the temp folder and read
    /// back for the metrics, trace.mcap beside it) stays under 100 MB peak RSS, and the MCAP
    /// file is whole. `.ci/steps/long_run_memory.sh` runs
    /// it in release.
    #[test]
    #[ignore = "long: 18 M cycles; run by .ci/steps/long_run_memory.sh in release"]
    fn long_run_stays_in_bounded_memory() {
        let hours: f64 = std::env::var("FAAC_LONG_RUN_HOURS").map_or(10.0, |h| h.parse().unwrap());
        let phases = EXAMPLE.find("[[phases]]").unwrap();
        let text = format!(
            "{}[[phases]]\nname = \"polish\"\nduration = {}\ncontact = true\nto = \"start\"\n",
            &EXAMPLE[..phases],
            hours * 3600.0
        );
        let c = RunConfig::parse(&text).unwrap();
        let cfg = faac_control::variants::config(&c.controller).unwrap();
        let dir = std::env::temp_dir().join(format!("faac-long-run-{}", std::process::id()));
        let t0 = std::time::Instant::now();
        let mut files = files_in(&dir);
        let (task, log) = prepare(&c, 0.002, Some(&mut files), View::Silent).unwrap();
        let start = [0.55, -0.2, 0.2, 0.0, std::f64::consts::PI, 0.0];
        let params = faac_control::plant::PlantParams::paper();
        let plant = faac_ur::rtde::plant::PaperPlant::new(start, 0.002, params, 0.199, 1e4);
        let mut robot = PlantRobot { plant, cycle: 0 };
        let run = run_task(&mut robot, &cfg, &task, faac_ur::robot::task::ForceSource::TcpForce, log);
        let ran = t0.elapsed();
        let (summary, _) = write_results(&c, &cfg, &run, files).unwrap();
        let trace_bytes = std::fs::metadata(dir.join("trace.csv")).unwrap().len();
        let mcap_bytes = mcap_whole(&dir.join(faac_cli::run_mcap::MCAP_FILE));
        let metrics = std::fs::read_to_string(dir.join("metrics.json")).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        let peak = peak_rss();
        eprintln!(
            "{hours} h at 500 Hz: {} cycles in {ran:.1?} (+{:.1?} results), trace.csv {:.2} GB, trace.mcap {:.2} GB, peak RSS {:.1} MB\n{summary}",
            run.sent,
            t0.elapsed() - ran,
            trace_bytes as f64 / 1e9,
            mcap_bytes as f64 / 1e9,
            peak as f64 / 1e6
        );
        assert!(run.outcome.is_ok(), "{:?}", run.outcome);
        assert_eq!((run.sent, run.log.written), (task.cycles(), task.cycles()));
        assert!(
            metrics.contains("\"diverged\": false") && metrics.contains("\"first_contact\": 0."),
            "{metrics}"
        );
        assert!(peak < 100_000_000, "peak RSS {peak} bytes");
    }
}
