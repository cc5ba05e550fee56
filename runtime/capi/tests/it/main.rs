//! The integration tests of faac-capi, one module per concern, all through the C entry points
//! (called from Rust through the rlib, as C calls them).
#![allow(
    unsafe_code,
    reason = "the tests call the C API's unsafe extern \"C\" functions and count allocations"
)]

#[path = "../../../control/tests/it/counting_alloc/mod.rs"]
mod counting_alloc;

mod api;
mod fixture;
mod header;
mod no_alloc;
