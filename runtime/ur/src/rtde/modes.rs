//! The UR controller's mode and state codes, as RTDE reports them: `robot_mode` and
//! `safety_mode` are INT32, `safety_status_bits` and `runtime_state` UINT32 (docs/rtde.md §3).
//!
//! One definition for both sides: the robot side checks them ([`crate::robot`]), the virtual
//! robot reports them ([`crate::rtde::server`]).

/// `robot_mode` POWER_OFF.
pub const ROBOT_MODE_POWER_OFF: i32 = 3;
/// `robot_mode` POWER_ON.
pub const ROBOT_MODE_POWER_ON: i32 = 4;
/// `robot_mode` IDLE.
pub const ROBOT_MODE_IDLE: i32 = 5;
/// `robot_mode` RUNNING.
pub const ROBOT_MODE_RUNNING: i32 = 7;

/// `safety_mode` NORMAL.
pub const SAFETY_MODE_NORMAL: i32 = 1;
/// `safety_mode` PROTECTIVE_STOP.
pub const SAFETY_MODE_PROTECTIVE_STOP: i32 = 3;

/// `safety_status_bits` bit 0: normal.
pub const SAFETY_BIT_NORMAL: u32 = 1 << 0;
/// `safety_status_bits` bit 2: protective stopped.
pub const SAFETY_BIT_PROTECTIVE_STOP: u32 = 1 << 2;
/// `safety_status_bits` bit 7: emergency stopped.
pub const SAFETY_BIT_EMERGENCY_STOP: u32 = 1 << 7;

/// `runtime_state` values.
pub mod runtime_state {
    /// STOPPING.
    pub const STOPPING: u32 = 0;
    /// STOPPED.
    pub const STOPPED: u32 = 1;
    /// PLAYING.
    pub const PLAYING: u32 = 2;
}
