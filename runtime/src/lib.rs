//! `faac-runtime`: the FAAC controller and everything that runs it.
//!
//! The controller library (everything but `main.rs` and the `tooling` feature) is pure and
//! deterministic, links no compiler, and allocates nothing per control step.
//! The exceptions are `rtde` (the UR RTDE codec, client and virtual robot) and `robot` (the
//! `Robot` trait, its RTDE implementation, the safety layer and the control loop), which do
//! network I/O with `std::net` and are kept out of the control laws.

pub mod robot;
pub mod rtde;
