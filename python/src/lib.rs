//! `faac._faac`: the Rust side of the Python package `faac` (PyO3, abi3, CPython ≥ 3.9).
//!
//! Every function here is a thin call into the workspace's crates; nothing is computed twice:
//! files are read by `faac_cli::systems` / `faac_dsl::compile_bytes`, maps are evaluated by the
//! reference evaluator (`faac_cli::evaluate::Reference`), by the compiled engine's cached,
//! verified shared library (`faac_cli::compiled`) or by the shipped generated functions
//! (`faac_control::maps`), the controller is `faac_control::controller::Controller`, the plant
//! `faac_control::sim`, the virtual robot `faac_ur::rtde::server::VirtualRobot`, the study
//! `faac_cli::study`. The Python layer (`python/faac/__init__.py`) adds argument conveniences
//! only (broadcasting, pandas).
//!
//! | module | what |
//! |---|---|
//! | [`error`] | `faac.FzError` with the CLI's rendered diagnostic, `.line`, `.column`, `.code` |
//! | [`program`] | `faac.load`, `faac.shipped`: a file's maps and variants, on one engine |
//! | [`maps`] | a map on the reference evaluator, the compiled engine or the shipped code; arrays in, arrays out, the GIL released |
//! | [`control`] | the FAAC controller's step and a batch simulation of the plant |
//! | [`robot`] | the virtual robot on loopback |
//! | [`study`] | the comparative study, as `faac study` runs it |

#![allow(
    unsafe_code,
    reason = "pyo3's generated glue; the compiled engine's handle is moved between threads (maps.rs)"
)]

use pyo3::prelude::*;

mod control;
mod error;
mod maps;
mod program;
mod robot;
mod study;

#[pymodule]
fn _faac(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("FzError", m.py().get_type::<error::FzError>())?;
    m.add_class::<program::Program>()?;
    m.add_class::<maps::Map>()?;
    m.add_class::<control::Controller>()?;
    m.add_class::<control::Step>()?;
    m.add_class::<robot::VirtualRobot>()?;
    m.add_function(wrap_pyfunction!(program::load, m)?)?;
    m.add_function(wrap_pyfunction!(program::shipped, m)?)?;
    m.add_class::<study::StudyResult>()?;
    m.add_function(wrap_pyfunction!(study::study, m)?)?;
    Ok(())
}
