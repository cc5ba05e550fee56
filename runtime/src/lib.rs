//! `faac-runtime`: the FAAC controller and everything that runs it.
//!
//! The controller library (everything but `main.rs` and the `tooling` feature) is pure and
//! deterministic, links no compiler, and allocates nothing per control step.
//! The exceptions are `rtde` (the UR RTDE codec, client and virtual robot) and `robot` (the
//! `Robot` trait, its RTDE implementation, the safety layer and the control loop), which do
//! network I/O with `std::net` and are kept out of the control laws.
//!
//! | module | what |
//! |---|---|
//! | [`maps`] | the compiled `rules/faac.fz`: maps, parameters, variants (`include_fz!`) |
//! | [`config`] | variant → validated [`config::ControllerConfig`] |
//! | [`eigenbasis`] | task-aligned basis Q, Eqs. (3)–(6) |
//! | [`window`] | sliding-window STD(x_c − x) |
//! | [`tank`] | energy-tank gates and update, Eqs. (37), (42)–(46) |
//! | [`controller`] | the step: Eqs. (16), (23)–(53) |
//! | [`plant`] | inner loop (Eqs. 17–22, Table 2), contact plane, sensing Cases A–C |
//! | [`sim`] | closed-loop simulation with traces |
//! | [`audit`] | passivity audit, Eqs. (54)–(56) |
//! | `reference` | (feature `tooling`) configuration with the reference evaluator as maps |

pub mod audit;
pub mod config;
pub mod controller;
pub mod eigenbasis;
pub mod maps;
pub mod plant;
#[cfg(feature = "tooling")]
pub mod reference;
pub mod robot;
pub mod rtde;
pub mod sim;
pub mod tank;
pub mod window;

#[cfg(test)]
mod property_tests;

#[cfg(feature = "tooling")]
pub mod study;
