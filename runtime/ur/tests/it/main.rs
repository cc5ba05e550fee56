//! Integration tests of `faac-ur`: the RTDE client and virtual robot over loopback, the safety layer, stops, the Net F/T sensor.
//!
//! One integration-test binary for the package (ARCHITECTURE.md, "Tests"): every former
//! `tests/*.rs` file is a module here, so the package's tests link once.

// The counting allocator of the no-allocation tests (it counts only the armed thread).
#[path = "../../../control/tests/it/counting_alloc/mod.rs"]
mod counting_alloc;
mod fuzz_regressions;
mod netft;
mod rtde_client;
mod rtde_common;
mod rtde_no_alloc;
mod rtde_safety;
mod rtde_server;
mod rtde_task;
mod stop_property;
