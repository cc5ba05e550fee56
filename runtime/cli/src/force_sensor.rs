//! The `[force]` source of a run, set up: the external sensor opened before the robot is
//! connected (so that waiting for its first record cannot starve the servo program's
//! watchdog), put below the safety layer ([`SensedRobot`]), and zeroed while the robot holds
//! ([`zero`]). The dry run and the run both go through here, so the dry run refuses a sensor
//! the run would refuse (silent, faulty, noisy or loaded).

use std::io::Write;

use anyhow::Context;

use crate::out_dir::OutDir;
use crate::run_config::{ForceSourceName, RunConfig};
use faac_ur::robot::netft::{zeroing_time, NetFt};
use faac_ur::robot::safety::SafeRobot;
use faac_ur::robot::sensed::{zero_bias, SensedRobot, Zeroed};
use faac_ur::robot::task::{ForceSensor, ForceSource};
use faac_ur::robot::Robot;

/// Where the controller reads its force for the file's `[force] source`.
pub fn force_source(config: &RunConfig) -> ForceSource {
    match config.force.source {
        ForceSourceName::TcpForce => ForceSource::TcpForce,
        ForceSourceName::FtRawWrench => ForceSource::FtRawWrench,
        ForceSourceName::Netft => ForceSource::External,
    }
}

/// The file's external sensor, streaming (its first record received within `timeout_ms`), or
/// `None` when the force comes from the robot.
pub fn open(config: &RunConfig) -> anyhow::Result<Option<Box<dyn ForceSensor>>> {
    let Some(c) = config.force.netft()? else {
        return Ok(None);
    };
    let ft = NetFt::open(c).context("[force] source = \"netft\"")?;
    Ok(Some(Box::new(ft)))
}

/// `inner` with the sensor (if any) below the safety layer.
pub fn sensed<R: Robot>(inner: R, sensor: Option<Box<dyn ForceSensor>>) -> SensedRobot<R> {
    match sensor {
        Some(s) => SensedRobot::new(inner, s),
        None => SensedRobot::plain(inner),
    }
}

/// The file the bias goes to in a run's folder.
pub const BIAS_FILE: &str = "force_bias.json";

/// Zeroes the sensor's bias while the robot holds at its start pose, through the safety layer,
/// within [`zeroing_time`] (1 s + 10 ms per sample); prints the bias on `log` and, with
/// `out`, writes it to [`BIAS_FILE`] there. Nothing to do without a sensor.
pub fn zero<R: Robot>(
    robot: &mut SafeRobot<SensedRobot<R>>,
    config: &RunConfig,
    log: &mut dyn Write,
    out: Option<&mut OutDir>,
) -> anyhow::Result<Option<Zeroed>> {
    let Some(c) = config.force.netft()? else {
        return Ok(None);
    };
    let zeroed = zero_bias(robot, zeroing_time(c.bias_samples), log)
        .context("force sensor: bias zeroing before the task")?;
    if let (Some(dir), Some(Zeroed { cycles, bias: Some(b) })) = (out, zeroed) {
        let json = serde_json::json!({
            "source": "netft",
            "sensor": c.addr.to_string(),
            "frame": "sensor",
            "bias_force_n": &b[..3],
            "bias_torque_nm": &b[3..],
            "samples": c.bias_samples,
            "cycles": cycles,
        });
        dir.write_bytes(BIAS_FILE, serde_json::to_string_pretty(&json)?.as_bytes())?;
    }
    Ok(zeroed)
}
