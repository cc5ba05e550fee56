//! `faac-ur`: the Universal Robots side of FAAC.
//!
//! | module | what |
//! |---|---|
//! | [`rtde`] | the sans-IO RTDE codec, a blocking client, and a virtual robot (its world and session logic pure, its socket layer thin) |
//! | [`robot`] | the [`robot::Robot`] trait, its RTDE implementation, the safety decorator, the servo script and the control loop ([`robot::task`]) |
//!
//! It depends on the controller library (`faac-control`) and not on the compiler: any
//! [`faac_control::config::ControllerConfig`] runs through the same loop. Network I/O uses
//! `std::net` only and stays out of the control laws.

pub mod robot;
pub mod rtde;
