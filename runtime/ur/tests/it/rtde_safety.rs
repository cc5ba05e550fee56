//! Every injected fault and every limit of the safety layer ends in a controlled stop within
//! two cycles, with a message naming the limit and the values, the log flushed, no panic.
//!
//! The virtual robot runs in lockstep (one package per input package), so the tests count
//! packages, never sleep, and every loop is bounded.

use std::io::{BufRead, BufReader, Write};
use std::net::TcpStream;

use crate::rtde_common::{lockstep, safe_robot, SharedLog};
use faac_ur::robot::safety::{Limit, Limits, StopCause, StopReport};
use faac_ur::robot::{run_loop, Pose, RobotError};
use faac_ur::rtde::server::{Fault, FaultKind, Model, VirtualRobot};

/// Fault time: 2 s of controller time, well after connect (at most 800 cycles = 1.6 s).
const FAULT_AT: f64 = 2.0;
const RATE: f64 = 500.0;

fn expect_stop(result: Result<impl std::fmt::Debug, RobotError>) -> StopReport {
    match result {
        Err(RobotError::SafetyStop(report)) => report,
        other => panic!("expected a safety stop, got {other:?}"),
    }
}

/// Holds the start pose until the fault, returns the report and the log.
fn run_fault(kind: FaultKind) -> (StopReport, SharedLog, VirtualRobot) {
    let vr = lockstep(Model::Ur10e, vec![Fault { kind, at: FAULT_AT }], 0.0);
    let (mut robot, _flag, log) = safe_robot(&vr, Limits::default());
    let mut hold: Option<Pose> = None;
    let result = run_loop(&mut robot, 5000, |s| Some(*hold.get_or_insert(s.tcp_pose)));
    let report = expect_stop(result);
    (report, log, vr)
}

fn cycles_after_fault(report: &StopReport, vr: &VirtualRobot, kind: FaultKind) -> f64 {
    let fired = vr.fault_fired_at(kind).expect("fault never fired");
    (report.time - fired) * RATE
}

fn assert_within_two_cycles(report: &StopReport, vr: &VirtualRobot, kind: FaultKind) {
    let n = cycles_after_fault(report, vr, kind);
    eprintln!("{kind:?}: stopped {n:.0} cycles after the fault: {report}");
    assert!((-1e-6..=2.0 + 1e-6).contains(&n), "{kind:?}: stopped {n} cycles after the fault ({report})");
}

#[test]
fn drop_stops_at_the_missing_package() {
    let (report, log, vr) = run_fault(FaultKind::Drop);
    assert_eq!(report.limit, Limit::Stale);
    assert!(
        report.message.starts_with("no data from the robot: rtde: connection closed by the controller"),
        "{report}"
    );
    assert_within_two_cycles(&report, &vr, FaultKind::Drop);
    assert!(log.text().contains(&report.to_string()));
}

#[test]
fn stall_stops_at_the_missing_package() {
    let (report, log, vr) = run_fault(FaultKind::Stall);
    assert_eq!(report.limit, Limit::Stale);
    assert!(
        report
            .message
            .starts_with("no data from the robot: rtde: timed out after 300ms waiting for a data package"),
        "{report}"
    );
    assert_within_two_cycles(&report, &vr, FaultKind::Stall);
    assert!(log.text().contains("safety stop at cycle"));
}

#[test]
fn protective_stop() {
    let (report, log, vr) = run_fault(FaultKind::ProtectiveStop);
    assert_eq!(report.limit, Limit::SafetyMode);
    assert_eq!(report.message, "protective stop: safety_mode 3 (expected 1), safety_status_bits 0x4");
    assert_within_two_cycles(&report, &vr, FaultKind::ProtectiveStop);
    assert!(log.text().contains("protective stop"));
    assert_eq!(vr.runtime_state(), 1);
}

#[test]
fn nan_force() {
    let (report, _log, vr) = run_fault(FaultKind::NanForce);
    assert_eq!(report.limit, Limit::NonFinite);
    assert_eq!(report.message, "non-finite reading actual_TCP_force = [NaN, NaN, NaN, NaN, NaN, NaN]");
    assert_within_two_cycles(&report, &vr, FaultKind::NanForce);
    assert_eq!(vr.runtime_state(), 1, "program still running after the stop");
}

#[test]
fn force_spike() {
    let (report, _log, vr) = run_fault(FaultKind::ForceSpike);
    assert_eq!(report.limit, Limit::Force);
    assert_eq!(
        report.message,
        "force 1000.0 N exceeds the limit 150 N (actual_TCP_force [0.0000, 0.0000, 1000.0000])"
    );
    assert_within_two_cycles(&report, &vr, FaultKind::ForceSpike);
    assert_eq!(vr.runtime_state(), 1);
}

#[test]
fn frozen_timestamp() {
    let (report, _log, vr) = run_fault(FaultKind::FrozenTimestamp);
    assert_eq!(report.limit, Limit::FrozenTimestamp);
    assert!(report.message.starts_with("timestamp frozen at 1.998 s for 2 packages (limit 2)"), "{report}");
    assert_within_two_cycles(&report, &vr, FaultKind::FrozenTimestamp);
    assert_eq!(vr.runtime_state(), 1);
}

/// Runs `law` (given the cycle index and the start pose) under `limits`.
fn run_law(
    limits: Limits,
    surface_z: f64,
    mut law: impl FnMut(u64, &Pose, &faac_ur::robot::RobotState) -> Pose,
) -> (StopReport, Vec<faac_ur::robot::RobotState>, VirtualRobot, SharedLog) {
    let vr = lockstep(Model::Ur10e, Vec::new(), surface_z);
    let (mut robot, _flag, log) = safe_robot(&vr, limits);
    let mut start: Option<Pose> = None;
    let mut states = Vec::new();
    let mut cycle = 0;
    let result = run_loop(&mut robot, 5000, |s| {
        let p0 = *start.get_or_insert(s.tcp_pose);
        states.push(*s);
        let t = law(cycle, &p0, s);
        cycle += 1;
        Some(t)
    });
    (expect_stop(result), states, vr, log)
}

#[test]
fn workspace_box_stops_before_the_target_leaves_it() {
    // 1 mm per cycle is 0.5 m/s, above the default speed limit.
    let limits = Limits { workspace_min: [-1.0, -1.0, 0.15], max_tcp_speed: 1.0, ..Limits::default() };
    // Descend 1 mm per cycle from z = 0.2: the commanded z reaches 0.149 at cycle 50.
    let (report, _, vr, _) = run_law(limits, -1.0, |k, p0, _| {
        let mut t = *p0;
        t[2] -= 0.001 * (k + 1) as f64;
        t
    });
    assert_eq!(report.limit, Limit::Workspace);
    assert_eq!(report.cycle, 50);
    assert_eq!(
        report.message,
        "commanded position [0.5000, 0.0000, 0.1490] outside the workspace box [-1.0000, -1.0000, 0.1500] .. [1.3000, 1.3000, 1.3000]"
    );
    assert_eq!(vr.runtime_state(), 1);
    assert!(vr.pose()[2] >= 0.15 - 1e-9, "robot went {} below the box", 0.15 - vr.pose()[2]);
}

#[test]
fn step_limit_refuses_a_jump() {
    let (report, states, _, _) = run_law(Limits::default(), -1.0, |k, p0, _| {
        let mut t = *p0;
        if k >= 20 {
            t[1] += 0.005;
        }
        t
    });
    assert_eq!(report.limit, Limit::Step);
    assert_eq!(states.len(), 21);
    assert_eq!(report.cycle, 20);
    assert!(
        report.message.starts_with("commanded step 0.00500 m exceeds the per-cycle limit 0.002 m"),
        "{report}"
    );
}

#[test]
fn tcp_speed_limit() {
    let limits = Limits { max_tcp_speed: 0.1, ..Limits::default() };
    // 1.5 mm per cycle = 0.75 m/s commanded.
    let (report, states, _, _) = run_law(limits, -1.0, |k, p0, _| {
        let mut t = *p0;
        t[0] += 0.0015 * (k + 1) as f64;
        t
    });
    assert_eq!(report.limit, Limit::Speed);
    assert!(report.message.ends_with("m/s exceeds the limit 0.1 m/s"), "{report}");
    let last_ok = states.last().unwrap();
    assert!(last_ok.tcp_speed[0] <= 0.1, "a state over the limit passed: {}", last_ok.tcp_speed[0]);
    assert_eq!(report.cycle, states.len() as u64);
}

#[test]
fn force_limit_aborts_on_contact() {
    let limits = Limits { max_force: 20.0, ..Limits::default() };
    // The plane is 1 mm below the start; descend 0.2 mm per cycle; 10 kN/m.
    let (report, states, vr, log) = run_law(limits, 0.199, |k, p0, _| {
        let mut t = *p0;
        t[2] -= 0.0002 * (k + 1) as f64;
        t
    });
    assert_eq!(report.limit, Limit::Force);
    assert!(report.message.contains("exceeds the limit 20 N"), "{report}");
    assert!(states.last().unwrap().tcp_force[2] <= 20.0);
    assert!(states.iter().any(|s| s.tcp_force[2] > 0.0), "never touched the plane");
    assert_eq!(vr.runtime_state(), 1);
    assert!(log.text().ends_with(&format!("{report}\n")));
}

#[test]
fn non_finite_target_is_never_sent() {
    let (report, states, _, _) = run_law(Limits::default(), -1.0, |k, p0, _| {
        let mut t = *p0;
        if k == 10 {
            t[0] = f64::NAN;
        }
        t
    });
    assert_eq!(report.limit, Limit::NonFinite);
    assert_eq!(states.len(), 11);
    assert_eq!(report.cycle, 10);
    assert!(report.message.starts_with("non-finite target pose [NaN"), "{report}");
}

fn dashboard(vr: &VirtualRobot, command: &str) -> String {
    let s = TcpStream::connect(vr.dashboard_addr).unwrap();
    s.set_read_timeout(Some(std::time::Duration::from_secs(5))).unwrap();
    let mut w = s.try_clone().unwrap();
    let mut r = BufReader::new(s);
    let mut line = String::new();
    r.read_line(&mut line).unwrap();
    w.write_all(format!("{command}\n").as_bytes()).unwrap();
    line.clear();
    r.read_line(&mut line).unwrap();
    line
}

/// Runs a hold loop that issues a dashboard `command` at cycle 30.
fn run_with_dashboard(command: &'static str) -> (StopReport, usize) {
    let vr = lockstep(Model::Ur10e, Vec::new(), 0.0);
    let (mut robot, _flag, _log) = safe_robot(&vr, Limits::default());
    let mut states = 0usize;
    let mut hold: Option<Pose> = None;
    let result = run_loop(&mut robot, 5000, |s| {
        states += 1;
        if states == 30 {
            dashboard(&vr, command);
        }
        Some(*hold.get_or_insert(s.tcp_pose))
    });
    (expect_stop(result), states)
}

#[test]
fn robot_mode_not_running() {
    let (report, states) = run_with_dashboard("power on");
    assert_eq!(report.limit, Limit::RobotMode);
    assert_eq!(report.message, "robot_mode is 5 (expected 7, RUNNING)");
    assert!(report.cycle as usize - 29 <= 2, "stopped at cycle {}", report.cycle);
    assert_eq!(states, 30);
}

#[test]
fn program_not_running() {
    let (report, states) = run_with_dashboard("stop");
    assert_eq!(report.limit, Limit::ProgramNotRunning);
    assert_eq!(report.message, "robot program not running: runtime_state 1 (expected 2, PLAYING)");
    assert!(report.cycle as usize - 29 <= 2);
    assert_eq!(states, 30);
}

#[test]
fn external_stop_flag() {
    let vr = lockstep(Model::Ur10e, Vec::new(), 0.0);
    let (mut robot, flag, log) = safe_robot(&vr, Limits::default());
    let mut n = 0u64;
    let mut hold: Option<Pose> = None;
    let result = run_loop(&mut robot, 5000, |s| {
        n += 1;
        if n == 40 {
            flag.request(StopCause::Interrupt);
        }
        Some(*hold.get_or_insert(s.tcp_pose))
    });
    let report = expect_stop(result);
    assert_eq!(report.limit, Limit::ExternalStop);
    // Raised while answering state 39: that target is not sent.
    assert_eq!(report.cycle, 39);
    assert_eq!(report.message, "external stop requested (ctrl+c (SIGINT))");
    assert!(log.text().contains("external stop requested"));
    assert_eq!(vr.runtime_state(), 1);
    assert!(matches!(robot_after_stop(&mut robot), Err(RobotError::Stopped)));
}

fn robot_after_stop(
    robot: &mut impl faac_ur::robot::Robot,
) -> Result<faac_ur::robot::RobotState, RobotError> {
    robot.read_state()
}
