//! `faac run` with `[force] source = "netft"` against the lockstep virtual robot and a virtual
//! Net F/T fed by its plant: the dry run checks (and refuses) the sensor as the run does, and a
//! sensor fault mid-run ends in the safety layer's controlled stop, naming the sensor.

use std::io::Write;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use faac_cli::run_config::RunConfig;
use faac_ur::robot::task::TraceColumn;
use faac_ur::rtde::netft_server::{NetFtServerConfig, SensorFault, VirtualNetFt};
use faac_ur::rtde::plant::TrackingContactPlant;
use faac_ur::rtde::server::{runtime_state, Listen, Model, ServerConfig, VirtualRobot, HOME_POSE};

use super::run::{dry_run, execute, RunFiles, View};

const EXAMPLE: &str = include_str!("../../../examples/polishing.toml");
const BIAS: [f64; 3] = [0.3, -0.2, 1.0];

#[derive(Clone, Default)]
struct SharedLog(Arc<Mutex<Vec<u8>>>);

impl Write for SharedLog {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// A lockstep UR10e whose plane (z = 0) the task never reaches, and a virtual Net F/T on its
/// plant with `bias` (N, sensor frame).
fn setup(bias: [f64; 3]) -> (VirtualRobot, VirtualNetFt) {
    let mut sc = ServerConfig::new(Model::Ur10e);
    sc.lockstep = true;
    sc.plant = Box::new(TrackingContactPlant::new(HOME_POSE, 20.0, 0.0, 1.0e4));
    let vr = VirtualRobot::start(sc, Listen::any_port("127.0.0.1".parse().unwrap())).unwrap();
    let config = NetFtServerConfig {
        bias: [bias[0], bias[1], bias[2], 0.0, 0.0, 0.0],
        noise: 0.01,
        ..NetFtServerConfig::default()
    };
    let vs = VirtualNetFt::start("127.0.0.1:0".parse().unwrap(), config, Box::new(vr.contact())).unwrap();
    (vr, vs)
}

/// The example with the Net F/T at `vs` (a generous timeout: the test machine is shared).
fn config(vs: &VirtualNetFt) -> RunConfig {
    config_with(vs, EXAMPLE)
}

fn config_with(vs: &VirtualNetFt, example: &str) -> RunConfig {
    let force = format!(
        "source = \"netft\"\nhost = \"127.0.0.1\"\nport = {}\nbias_samples = 50\nbias_tolerance = 0.5\nmax_bias = 20.0\ntimeout_ms = 300.0\n",
        vs.addr.port()
    );
    let text = example.replacen("source = \"tcp_force\"", &force, 1);
    assert_ne!(text, example);
    RunConfig::parse(&text).unwrap()
}

fn robot_config(c: &RunConfig, vr: &VirtualRobot, dry: bool) -> faac_ur::robot::rtde_robot::RtdeRobotConfig {
    let mut rc = c.robot_config("127.0.0.1", dry).unwrap();
    rc.rtde = vr.rtde_addr;
    if !dry {
        rc.script = Some(vr.script_addr);
    }
    rc.stale_after = Some(Duration::from_millis(300));
    rc
}

#[test]
fn dry_run_zeroes_the_sensor_and_refuses_a_loaded_one() {
    let (vr, vs) = setup(BIAS);
    let c = config(&vs);
    let report = dry_run(
        &c,
        robot_config(&c, &vr, true),
        Some(vr.script_addr),
        50,
        Arc::new(faac_ur::robot::safety::StopRequest::new()),
        Box::new(std::io::sink()),
    )
    .unwrap();
    assert_eq!(report.cycles, 50);
    let raw = report.last_state.unwrap().ft_raw_wrench.expect("the sensor's wrench in the state");
    assert!(raw[..3].iter().all(|f| f.abs() < 0.1), "zeroed: {raw:?}");

    let (vr, vs) = setup([0.0, 0.0, 30.0]);
    let c = config(&vs);
    let log = SharedLog::default();
    let err = dry_run(
        &c,
        robot_config(&c, &vr, true),
        None,
        50,
        Arc::new(faac_ur::robot::safety::StopRequest::new()),
        Box::new(log.clone()),
    )
    .unwrap_err();
    let msg = format!("{err:#}");
    assert!(msg.contains("max_bias = 20 N") && msg.contains("force sensor"), "{msg}");
}

#[test]
fn a_sensor_fault_mid_run_is_a_safety_stop_naming_the_sensor() {
    let (vr, vs) = setup(BIAS);
    let long = EXAMPLE.replacen("duration = 8.0", "duration = 2000.0", 1);
    let c = config_with(&vs, &long);
    let cfg = faac_control::variants::config(&c.controller).unwrap();
    let out = std::env::temp_dir().join(format!("faac-run-netft-{}", std::process::id()));
    let vs = Arc::new(vs);
    let (watch_vs, time) = (Arc::clone(&vs), vr.contact());
    // The fault comes mid-run: 20 ms after the task has moved the tool (zeroing is over). The
    // lockstep run is fast (about 10 µs a cycle here) and the sensor streams on its own wall
    // clock, so the approach lasts 2000 s (1 000 000 cycles, seconds of wall time even idle):
    // the run ends at the fault, and only a watcher or sensor thread starved for that long
    // could let it finish first. With 40 s (20 000 cycles, 0.2 s of wall) it once did under load.
    let watcher = std::thread::spawn(move || {
        let mut time = time;
        let start = time().0;
        let t0 = Instant::now();
        while time().0 == start && t0.elapsed() < Duration::from_secs(20) {
            std::thread::sleep(Duration::from_micros(200));
        }
        std::thread::sleep(Duration::from_millis(20));
        watch_vs.set_fault(Some(SensorFault::Status(0x8000_0000)));
    });
    let log = SharedLog::default();
    let dir = faac_cli::out_dir::OutDir::check(&out, faac_cli::out_dir::Writer::Run, true).unwrap();
    let mut files = RunFiles::new(dir.create().unwrap());
    let run = execute(
        &c,
        &cfg,
        robot_config(&c, &vr, false),
        Arc::new(faac_ur::robot::safety::StopRequest::new()),
        Box::new(log.clone()),
        Some(&mut files),
        View::Silent,
        None,
    )
    .unwrap();
    files.commit_trace().unwrap();
    watcher.join().unwrap();
    let err = run.outcome.unwrap_err().to_string();
    eprintln!("after {} cycles: {err}", run.sent);
    assert!(err.starts_with("safety stop at cycle"), "{err}");
    let named = format!("force sensor: Net F/T sensor at {}: status 0x80000000", vs.addr);
    assert!(err.contains(&named), "{err}");
    assert_eq!(err.matches("Net F/T sensor at").count(), 1, "the sensor named once: {err}");
    assert!(!err.contains("no data from the robot"), "a sensor fault is not the robot's link: {err}");
    let safety_log = String::from_utf8_lossy(&log.0.lock().unwrap()).into_owned();
    assert!(safety_log.contains("status 0x80000000"), "the safety layer's report: {safety_log}");
    assert!(run.sent > 10 && run.sent < c.task(0.002).cycles(), "stopped mid-run after {} cycles", run.sent);
    assert_eq!(run.log.written, run.sent);
    assert_eq!(vr.runtime_state(), runtime_state::STOPPED);
    // Before the fault the controller saw the zeroed sensor: no contact, so about 0 N.
    for axis in ["f_x", "f_y", "f_z"] {
        let column = TraceColumn::new(out.join("trace.csv"), axis, 0..run.log.written).unwrap();
        assert!(column.clone().into_iter().all(|f| f.abs() < 0.1), "bias not removed from {axis}");
        assert!(column.take_error().is_none());
    }
    let bias: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("force_bias.json")).unwrap()).unwrap();
    for (i, want) in BIAS.iter().enumerate() {
        let got = bias["bias_force_n"][i].as_f64().unwrap();
        assert!((got - want).abs() < 0.02, "bias[{i}] = {got}, want {want}");
    }
    let _ = std::fs::remove_dir_all(&out);
}
