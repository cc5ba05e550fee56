//! End to end: the RTDE client + the FAAC controller (`robot::task::run_task`) against the
//! virtual robot in lockstep mode on the paper plant, compared with the in-process simulation
//! (`sim::simulate`) of the same scenario; and the log's record count. (The log writer's own
//! failures, a blocked or failing sink, are tested against an in-process robot in
//! `robot::task`'s tests; a FIFO `trace.csv` is refused before connecting by `faac run`.)

use faac_control::plant::{Plane, PlantParams, SensingCase, SensorParams};
use faac_control::sim::{simulate, Scenario};
use faac_ur::robot::safety::{Limits, SafeRobot};
use faac_ur::robot::sensed::SensedRobot;
use faac_ur::robot::task::{
    rotation_matrix, run_task, ForceSource, LogConfig, LogWriter, Phase, Task, TraceColumn,
};
use faac_ur::rtde::plant::PaperPlant;
use faac_ur::rtde::server::{Model, ServerConfig, VirtualRobot};
use nalgebra::Vector3;

const START: [f64; 6] = [0.5, 0.0, 0.2, 0.0, std::f64::consts::PI, 0.0];
const GAP: f64 = 1e-3;
const K_E: f64 = 1e4;
const F_D: f64 = 20.0;

fn phase(name: &str, cycles: u64, contact: bool) -> Phase {
    Phase { name: name.into(), cycles, contact, from: None, to: None }
}

/// Approach and contact at F_d (0.8 s), hold (2 s), retract with F_d = 0 (0.8 s); x_r stays at
/// the start, 1 mm above a 10 kN/m plane: on a UR10e (500 Hz, variant `faac`) and on a CB3 UR10
/// (125 Hz, variant `faac_cb3`).
#[test]
fn lockstep_run_matches_the_simulation() {
    lockstep_run(Model::Ur10e, "faac");
}

#[test]
fn lockstep_run_matches_the_simulation_on_a_cb3_at_125_hz() {
    lockstep_run(Model::Ur10, "faac_cb3");
}

fn lockstep_run(model: Model, variant: &str) {
    let cfg = faac_control::variants::config(variant).unwrap();
    let ts = cfg.params.sample_time;
    assert_eq!(ts, 1.0 / model.rate(), "one package per control step");
    let mut sc = ServerConfig::new(model);
    sc.lockstep = true;
    let surface_z = START[2] - GAP;
    sc.plant = Box::new(PaperPlant::new(START, ts, PlantParams::paper(), surface_z, K_E));
    let vr = VirtualRobot::start(sc, crate::rtde_common::loopback()).unwrap();
    let limits = Limits { max_force: 100.0, ..Limits::default() };
    let (mut robot, _stop, safety_log) = crate::rtde_common::safe_robot(&vr, limits);

    let cycles = |seconds: f64| (seconds / ts).round() as u64;
    let (approach, hold, retract) = (cycles(0.8), cycles(2.0), cycles(0.8));
    let task = Task {
        phases: vec![
            phase("approach", approach, true),
            phase("hold", hold, true),
            phase("retract", retract, false),
        ],
        f_d: Vector3::new(0.0, 0.0, F_D),
        rotation: None,
    };
    let dir = std::env::temp_dir().join(format!("faac-rtde-task-{variant}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("trace.csv");
    let sink = Box::new(std::fs::File::create(&csv).unwrap());
    let log = LogConfig { csv: Some(sink), capacity: None, phase_names: vec![], sinks: Vec::new() };
    let log = LogWriter::start(log, ts).unwrap();
    let run = run_task(&mut robot, &cfg, &task, ForceSource::TcpForce, log);
    assert!(run.outcome.is_ok(), "{:?}\n{}", run.outcome, safety_log.text());

    // The log: one record per cycle, none lost, the CSV has them all, in cycle order.
    assert_eq!(run.report.cycles, task.cycles());
    assert_eq!(run.sent, task.cycles());
    assert_eq!(run.log.written, run.sent);
    assert_eq!(run.log.stats.records, run.sent);
    let lines = std::fs::read_to_string(&csv).unwrap().lines().count() as u64;
    assert_eq!(lines, run.sent + 1, "header + one line per record");
    let column = |name: &str| -> Vec<f64> {
        let c = TraceColumn::new(&csv, name, 0..run.sent).unwrap();
        let v = c.clone().into_iter().collect();
        assert!(c.take_error().is_none());
        v
    };
    assert!(column("cycle").iter().enumerate().all(|(i, &c)| c == i as f64));
    let run_f = column("f");
    let (x, y, z) = (column("x"), column("y"), column("z"));
    let in_contact = column("in_contact");
    std::fs::remove_dir_all(&dir).unwrap();

    // The same scenario in process: same start (the pose the loop first saw), same plane, same
    // F_d schedule at the same step indices, ideal sensing.
    let start = Vector3::new(x[0], y[0], z[0]);
    let scenario = Scenario {
        steps: task.cycles() as usize,
        f_d_schedule: vec![(0.0, F_D), ((approach + hold) as f64 * ts, 0.0)],
        surface: Plane {
            point: Vector3::new(0.0, 0.0, surface_z),
            normal: Vector3::z(),
            stiffness: K_E,
            damping: 0.0,
            profile: None,
        },
        start,
        x_r: start,
        path: Vec::new(),
        r_ee: rotation_matrix([START[3], START[4], START[5]]),
        sensing: SensingCase::Ideal,
        sensor: SensorParams::paper(),
        plant: PlantParams::paper(),
        seed: 0,
        // The robot task states no teaching depth: the rules' aac_ref_offset on both sides.
        teach_depth: None,
    };
    let tr = simulate(&cfg, &scenario);
    let max_diff = run_f.iter().zip(&tr.f_true).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let identical = run_f == tr.f_true;
    eprintln!(
        "{variant} at {} Hz: rtde vs sim over {} cycles: max |ΔF| = {max_diff:e} N, bit-identical {identical}; start offset from the home pose {:e} m",
        model.rate(),
        run_f.len(),
        (start.z - START[2]).abs()
    );
    assert!(max_diff <= 1e-9, "max |ΔF| = {max_diff} N");
    // The scenario does what it says: contact at F_d during the hold, lift-off after the retract.
    let hold_end = (approach + hold) as usize;
    let hold = &run_f[hold_end - cycles(0.2) as usize..hold_end];
    let mean = hold.iter().sum::<f64>() / hold.len() as f64;
    // The shipped-rules closed-loop test (faac-cli, `reference::tests`) allows 1 N on this surface.
    assert!((mean - F_D).abs() < 1.0, "hold mean {mean} N");
    // Retract: F_d = 0 releases the contact below the variant's F_contact within 0.8 s.
    let last = *run_f.last().unwrap();
    assert!(last < cfg.params.f_contact && in_contact.last() == Some(&0.0), "still in contact: {last} N");
}

/// An external sensor that reads zero force and raises the stop flag (as Ctrl+C does) at its
/// `at`-th reading.
struct StopAfter {
    calls: u64,
    at: u64,
    flag: std::sync::Arc<faac_ur::robot::safety::StopRequest>,
}

impl faac_ur::robot::task::ForceSensor for StopAfter {
    fn wrench(&mut self, _state: &faac_ur::robot::RobotState) -> std::io::Result<[f64; 6]> {
        self.calls += 1;
        if self.calls == self.at {
            self.flag.request(faac_ur::robot::safety::StopCause::Requested);
        }
        Ok([0.0; 6])
    }
}

/// Ctrl+C mid-run: the safety layer stops the robot, the run reports why, and every record
/// sent before the stop is in the log.
#[test]
fn stop_flag_mid_run_stops_safely_and_keeps_the_log() {
    let cfg = faac_control::variants::config("faac_m").unwrap();
    let mut sc = ServerConfig::new(Model::Ur10e);
    sc.lockstep = true;
    sc.plant = Box::new(PaperPlant::new(START, 0.002, PlantParams::paper(), 0.0, K_E));
    let vr = VirtualRobot::start(sc, crate::rtde_common::loopback()).unwrap();
    let flag = std::sync::Arc::new(faac_ur::robot::safety::StopRequest::new());
    let sensor = StopAfter { calls: 0, at: 100, flag: std::sync::Arc::clone(&flag) };
    let sensed = SensedRobot::new(crate::rtde_common::rtde_robot(&vr), Box::new(sensor));
    let mut robot = SafeRobot::new(sensed, Limits::default(), flag, Box::new(std::io::sink()));
    let task =
        Task { phases: vec![phase("free", 1000, true)], f_d: Vector3::new(0.0, 0.0, 5.0), rotation: None };
    let log = LogConfig { csv: None, capacity: None, phase_names: vec![], sinks: Vec::new() };
    let log = LogWriter::start(log, 0.002).unwrap();
    let run = run_task(&mut robot, &cfg, &task, ForceSource::External, log);
    let err = run.outcome.unwrap_err().to_string();
    assert!(err.starts_with("safety stop at cycle 99"), "{err}");
    // 100 cycles logged (0..=99); the target computed in cycle 99 was refused by the safety layer.
    assert_eq!(run.sent, 100);
    assert_eq!(run.log.written, run.sent);
    assert_eq!(vr.runtime_state(), faac_ur::rtde::server::runtime_state::STOPPED);
}
