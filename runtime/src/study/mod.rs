//! The comparative study (paper §4.8 and §5): scenarios, metrics, figures and the report.
//!
//! Tooling only (feature `tooling`): it uses plotting and serialisation crates that the
//! controller library must not link.

pub mod metrics;
pub mod plot;
pub mod report;
