//! Integration tests of `faac-control`: the step allocates nothing.
//!
//! One integration-test binary for the package (ARCHITECTURE.md, "Tests"): every former
//! `tests/*.rs` file is a module here, so the package's tests link once.

mod counting_alloc;
mod no_alloc;
