//! The compiled fuzzy maps, parameters and variants of `rules/faac.fz`.
//!
//! This is the ONE place in the runtime where the rules file is compiled: `include_fz!` expands,
//! at build time, to the module [`faac`] (named after the file stem) holding one branch-free,
//! constant-time, allocation-free function per map (`faac::mafm(fe, dfe)`,
//! `faac::dmrfm(fe, dfe)`, `faac::rqsfm(eps, std_pos_err)`), the tables `VARIABLES` and `MAPS`,
//! every parameter block as typed constants (`faac::params::table7::LAMBDA_M3`), and the
//! controller variants (`faac::VARIANTS`, `faac::variant("faac_m")`, `faac::variants::FAAC`).
//! Editing `rules/faac.fz` rebuilds this crate; an error in it is reported as one compile error
//! pointing at `file:line:col`. `faac emit rules/faac.fz` prints the generated code.

faac_macros::include_fz!("../../rules/faac.fz");

pub use faac::{MAPS, VARIABLES, VARIANTS};
