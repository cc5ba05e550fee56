//! The control loop allocates nothing per cycle: `run_task` (controller step, safety checks, log
//! queue) over the RTDE client (receive, decode, encode, send) against the virtual robot, with
//! the loop thread's allocations counted between two cycles well after start-up. The virtual
//! robot and the log writer run on other threads and are not counted.

// The counting allocator is shared with the controller library's no-allocation test.

use faac_ur::robot::safety::Limits;
use faac_ur::robot::task::{run_task, ForceSource, LogConfig, LogWriter, Phase, Task};
use faac_ur::robot::{Pose, Robot, RobotError, RobotState};
use faac_ur::rtde::server::{Model, HOME_POSE};
use nalgebra::Vector3;

/// Counts the allocations of every cycle from read `from` to read `to` (exclusive).
struct Counted<R> {
    inner: R,
    reads: u64,
    from: u64,
    to: u64,
    allocations: Option<usize>,
}

impl<R: Robot> Robot for Counted<R> {
    fn read_state(&mut self) -> Result<RobotState, RobotError> {
        if self.reads == self.from {
            crate::counting_alloc::arm();
        }
        if self.reads == self.to {
            self.allocations = Some(crate::counting_alloc::disarm());
        }
        self.reads += 1;
        self.inner.read_state()
    }

    fn send_target(&mut self, pose: &Pose) -> Result<(), RobotError> {
        self.inner.send_target(pose)
    }

    fn send_hold(&mut self) -> Result<(), RobotError> {
        self.inner.send_hold()
    }

    fn stop(&mut self) -> Result<(), RobotError> {
        self.inner.stop()
    }

    fn period(&self) -> f64 {
        self.inner.period()
    }
}

#[test]
fn the_rtde_control_loop_allocates_nothing_per_cycle() {
    crate::counting_alloc::assert_counter_sees_allocations();
    let cfg = faac_control::variants::config("faac").unwrap();
    // A surface 2 mm below the start: approach, contact at 10 N, then release.
    let vr = crate::rtde_common::lockstep(Model::Ur10e, Vec::new(), HOME_POSE[2] - 2e-3);
    let (robot, _stop, safety_log) = crate::rtde_common::safe_robot(&vr, Limits::default());
    let phase =
        |name: &str, cycles, contact| Phase { name: name.into(), cycles, contact, from: None, to: None };
    let task = Task {
        phases: vec![phase("contact", 1500, true), phase("release", 500, false)],
        f_d: Vector3::new(0.0, 0.0, 10.0),
        rotation: None,
    };
    let mut robot = Counted { inner: robot, reads: 0, from: 100, to: 1900, allocations: None };
    // With a CSV sink, so that the writer formats lines too (on its own thread, not counted).
    let log = LogConfig {
        csv: Some(Box::new(std::io::sink())),
        capacity: None,
        phase_names: vec![],
        sinks: Vec::new(),
    };
    let log = LogWriter::start(log, 0.002).unwrap();
    let run = run_task(&mut robot, &cfg, &task, ForceSource::TcpForce, log);
    assert!(run.outcome.is_ok(), "{:?}\n{}", run.outcome, safety_log.text());
    assert_eq!(run.sent, task.cycles());
    assert!(run.log.stats.in_contact > 0, "the run made contact");
    let allocations = robot.allocations.expect("the counted window closed");
    eprintln!("allocations in cycles 100..1900 of the RTDE loop: {allocations}");
    assert_eq!(allocations, 0, "the loop allocated {allocations} times in 1800 cycles");
}
