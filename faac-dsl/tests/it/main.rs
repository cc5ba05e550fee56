//! Integration tests of `faac-dsl`: the shipped rules, the readers and writers, no-panic properties.
//!
//! One integration-test binary for the package (ARCHITECTURE.md, "Tests"): every former
//! `tests/*.rs` file is a module here, so the package's tests link once.

mod fuzzy_io;
mod fuzzylite_cpp;
mod layout;
mod limits;
mod no_panic;
mod rust_names;
mod shipped;
