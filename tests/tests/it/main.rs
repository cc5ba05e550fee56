//! End-to-end tests of the workspace: diagnostics, equivalence of compiled and reference maps, branch freedom, snapshots.
//!
//! One integration-test binary for the package (ARCHITECTURE.md, "Tests"): every former
//! `tests/*.rs` file is a module here, so the package's tests link once.

mod branch_free;
mod diagnostics;
mod equivalence;
mod eval_bruteforce;
mod include_general;
mod kernel_selection;
mod large_file;
mod semantics_equivalence;
mod snapshots;
mod system_branch_free;
mod system_equivalence;
mod system_snapshots;
