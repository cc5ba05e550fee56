//! Shared set-up of the RTDE tests: a virtual robot on 127.0.0.1 with free ports.

#![allow(dead_code, reason = "each test file uses a different subset")]

use std::io::Write;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use faac_ur::robot::rtde_robot::{RtdeRobot, RtdeRobotConfig};
use faac_ur::robot::safety::{Limits, SafeRobot, StopRequest};
use faac_ur::rtde::plant::TrackingContactPlant;
use faac_ur::rtde::server::{Fault, Listen, Model, ServerConfig, VirtualRobot, HOME_POSE};

/// A log sink the test can read back.
#[derive(Clone, Default)]
pub struct SharedLog(pub Arc<Mutex<Vec<u8>>>);

impl Write for SharedLog {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl SharedLog {
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.0.lock().unwrap()).into_owned()
    }
}

pub fn loopback() -> Listen {
    Listen::any_port("127.0.0.1".parse().unwrap())
}

/// A lockstep virtual robot (one output package per input package).
pub fn lockstep(model: Model, faults: Vec<Fault>, surface_z: f64) -> VirtualRobot {
    let mut config = ServerConfig::new(model);
    config.lockstep = true;
    config.faults = faults;
    config.plant = Box::new(TrackingContactPlant::new(HOME_POSE, 20.0, surface_z, 1.0e4));
    VirtualRobot::start(config, loopback()).unwrap()
}

/// Stale-data threshold used by the tests. The default is two periods (4 ms at 500 Hz); on
/// this shared two-core machine a server thread can be descheduled that long, so the tests
/// use a wall-clock margin and assert the stop happens at the first missing package.
pub const TEST_STALE_AFTER: Duration = Duration::from_millis(300);

/// The RTDE robot connected to `vr`, program uploaded and running.
pub fn rtde_robot(vr: &VirtualRobot) -> RtdeRobot {
    let mut config = RtdeRobotConfig::new(vr.rtde_addr, Some(vr.script_addr));
    config.stale_after = Some(TEST_STALE_AFTER);
    config.start_cycles = 800;
    RtdeRobot::connect(config).unwrap()
}

/// The safety-wrapped robot, its stop request and its log.
pub fn safe_robot(vr: &VirtualRobot, limits: Limits) -> (SafeRobot<RtdeRobot>, Arc<StopRequest>, SharedLog) {
    let flag = Arc::new(StopRequest::new());
    let log = SharedLog::default();
    let robot = SafeRobot::new(rtde_robot(vr), limits, Arc::clone(&flag), Box::new(log.clone()));
    (robot, flag, log)
}
