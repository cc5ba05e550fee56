//! `faac-runtime`: the FAAC controller and everything that runs it.
//!
//! The controller library (everything but `main.rs` and the `tooling` feature) is pure and
//! deterministic, links no compiler, and allocates nothing per control step.

#[cfg(feature = "tooling")]
pub mod study;
