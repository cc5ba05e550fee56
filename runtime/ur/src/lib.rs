//! `faac-ur`: the Universal Robots side of FAAC.
//!
//! | module | what |
//! |---|---|
//! | [`model`] | the UR arms known (CB3 and e-Series): reach, payload, joint speeds, control rate |
//! | [`rtde`] | the sans-IO RTDE codec, a blocking client, and a virtual robot (its world and session logic pure, its socket layer thin) |
//! | [`robot`] | the [`robot::Robot`] trait, its RTDE implementation, the safety decorator, the servo script and the control loop ([`robot::task`]) |
//!
//! It depends on the controller library (`faac-control`) and not on the compiler: any
//! [`faac_control::config::ControllerConfig`] runs through the same loop. Network I/O uses
//! `std::net` only and stays out of the control laws.

pub mod model;
pub mod robot;
pub mod rtde;

/// An error and its causes, `outer: cause: root cause`, as `anyhow` prints `{:#}`.
///
/// The convention of the error types of this workspace: an error's `Display` says what failed at
/// its own level and never repeats its cause (a field marked `#[source]` or `#[from]`, or named
/// `source`); a variant that only wraps another error names its layer (`rtde`) or is
/// `#[error(transparent)]`. The cause is reached through `source()`, so each is printed once, by
/// this function or by `{:#}`.
pub fn error_chain(err: &(dyn std::error::Error + 'static)) -> String {
    let mut out = err.to_string();
    let mut cause = err.source();
    while let Some(c) = cause {
        out.push_str(": ");
        out.push_str(&c.to_string());
        cause = c.source();
    }
    out
}
