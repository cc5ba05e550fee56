//! `faac-control`: the FAAC controller library.
//!
//! Everything here is pure and deterministic, does no I/O, links no compiler crate, and
//! allocates nothing per control step. The fuzzy maps are the ones `include_fz!` compiles from
//! `rules/faac.fz` at build time ([`maps`]); a controller can equally be configured with any
//! other map functions ([`config::ControllerConfig::new`]). The UR driver (`faac-ur`) and the
//! `faac` command (`faac-cli`) are separate packages built on this one.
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
//! | [`variants`] | the shipped rules' compiled variants by name, as configurations |

pub mod audit;
pub mod config;
pub mod controller;
pub mod eigenbasis;
pub mod maps;
pub mod plant;
pub mod sim;
pub mod tank;
pub mod variants;
pub mod window;

#[cfg(test)]
mod property_tests;
