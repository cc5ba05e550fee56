//! `faac-capi`: the FAAC controller and the shipped fuzzy maps behind a C ABI.
//!
//! The package builds `libfaac.a` and `libfaac.so` (library name `faac`) and ships the header
//! [`include/faac.h`](../include/faac.h), generated from this crate by cbindgen
//! (`cbindgen.toml`; the test `header` fails when the committed header is not what cbindgen
//! generates). It wraps [`faac_control`] and nothing else: the controller of a shipped variant
//! ([`faac_control::variants::config`]), its step, its adapted parameters, and the compiled maps
//! of `rules/faac.fz`. It adds no second implementation of anything: every number comes from
//! the same `Controller::step` and the same generated map functions the Rust runtime uses.
//!
//! | module | what |
//! |---|---|
//! | [`status`] | `FaacStatus` (every function's result), its messages, the ABI version, the panic guard |
//! | [`args`] | reading and writing the caller's pointers: names, fixed-size arrays, out-parameters |
//! | [`controller`] | `FaacController`: create, step, state, reset, free |
//! | [`rules`] | the shipped variants and maps: names, map metadata, map evaluation |
//!
//! The error model, thread-safety, allocation and the ABI promise are in `docs/c-api.md`.
//! In short: every function but `faac_status_message` returns a `FaacStatus`; a null pointer, a
//! name that is not UTF-8, too long or unknown, and a non-finite controller input are codes; a
//! Rust panic is caught at every entry (`FAAC_STATUS_PANIC`) and never crosses into C.
#![allow(
    unsafe_code,
    reason = "a C ABI: #[no_mangle] extern \"C\" entry points that read and write the caller's raw pointers; \
              every unsafe block is one pointer access with a SAFETY comment"
)]
#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]

pub mod args;
pub mod controller;
pub mod rules;
pub mod status;

pub use controller::{FaacController, FaacState};
pub use rules::FaacMapInfo;
pub use status::{FaacStatus, FAAC_ABI_VERSION};
