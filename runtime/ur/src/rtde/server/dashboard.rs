//! The dashboard's line protocol without the socket: a greeting, then one answer line per
//! command (docs/rtde.md §4).

use super::program::servo_program_name;
use super::world::World;
use crate::rtde::modes::{
    runtime_state, ROBOT_MODE_IDLE, ROBOT_MODE_POWER_OFF, ROBOT_MODE_POWER_ON, ROBOT_MODE_RUNNING,
};

/// The line sent on connect.
pub(super) const GREETING: &[u8] = b"Connected: Universal Robots Dashboard Server\n";

/// The answer line to `command` (without its newline), after its effect on the world.
pub(super) fn answer(w: &mut World, command: &str) -> String {
    let v = w.model.version();
    match command {
        "PolyscopeVersion" => {
            format!("URSoftware {}.{}.{}.{} (faac virtual robot)", v.major, v.minor, v.bugfix, v.build)
        }
        "get serial number" => "20250000001".into(),
        "is in remote control" => "true".into(),
        "stop" => {
            w.stop_program("dashboard stop");
            "Stopped".into()
        }
        "power on" => {
            w.robot_mode = ROBOT_MODE_IDLE;
            "Powering on".into()
        }
        "brake release" => {
            w.robot_mode = ROBOT_MODE_RUNNING;
            "Brake releasing".into()
        }
        "robotmode" => {
            let name = match w.robot_mode {
                ROBOT_MODE_POWER_OFF => "POWER_OFF",
                ROBOT_MODE_POWER_ON => "POWER_ON",
                ROBOT_MODE_IDLE => "IDLE",
                ROBOT_MODE_RUNNING => "RUNNING",
                _ => "BOOTING",
            };
            format!("Robotmode: {name}")
        }
        "programState" => {
            if let Some(refused) = &w.refused_program {
                return format!(
                    "STOPPED {refused} (refused: the virtual robot runs only {})",
                    servo_program_name()
                );
            }
            let name = w.program.as_ref().map_or("<unnamed>", |p| p.name.as_str()).to_owned();
            let state = if w.runtime_state == runtime_state::PLAYING { "PLAYING" } else { "STOPPED" };
            format!("{state} {name}")
        }
        other => format!("could not understand: '{other}'"),
    }
}
