//! The comparative study (paper §4.8 and §5): scenarios, experiments, the paper's claims tested
//! on the results, and the report.
//!
//! It lives in `faac-cli`, not in the controller library: it uses plotting and serialisation
//! crates that `faac-control` must not link.
//!
//! The study is a pipeline of stages that depend only downward (`study::stages::STAGES`, checked by
//! `cargo test -p faac-cli --lib study::stages`): [`setup`] (scenarios, options, the
//! controllers) → [`experiments`] (the runs, into one `Results`) → [`analysis`] (claims,
//! fairness, sensitivity, scenario map, demands, mechanism activity) → [`report`] (sections,
//! figures, files) → [`run`] (the driver that calls them in order) → [`merge`] (`--shard` and
//! `faac study merge`). Figures are drawn with `crate::plot` and the report is rendered with
//! `crate::report`, which know nothing of the study.

pub mod analysis;
pub mod experiments;
pub mod merge;
pub mod report;
pub mod run;
pub mod setup;
#[cfg(test)]
mod stages;
