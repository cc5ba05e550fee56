//! The shipped rules' (`rules/faac.fz`) controller variants by name, for `faac run` and tests.
//!
//! Stand-in until the compiled maps (`crate::maps`, `include_fz!`) land: the embedded rules are
//! compiled at run time and configured by [`crate::reference::config_from_program`] (the maps
//! are the reference evaluator, bit-identical semantics to the generated code by contract).
//! The evaluator's exact centroid allocates a small buffer per call, so a control cycle that
//! evaluates maps allocates; the compiled maps will not.

use std::sync::Arc;

use crate::config::ControllerConfig;
use crate::reference::{config_from_program, ReferenceError};

/// The shipped rules file, embedded at build time.
pub const RULES: &str = include_str!("../../rules/faac.fz");

/// Why a variant cannot be configured.
#[derive(Debug, thiserror::Error)]
pub enum VariantError {
    /// The shipped rules do not compile (a build defect).
    #[error("rules/faac.fz does not compile:\n{0}")]
    Rules(String),
    /// No variant of that name.
    #[error("no controller variant `{name}` in rules/faac.fz (known: {known})")]
    Unknown {
        /// Name asked for.
        name: String,
        /// Known names, comma-separated.
        known: String,
    },
    /// The variant's values are refused by the controller.
    #[error(transparent)]
    Reference(#[from] ReferenceError),
}

fn program() -> Result<Arc<faac_dsl::ir::Program>, VariantError> {
    let c = faac_dsl::compile("rules/faac.fz", RULES);
    match c.program {
        Some(p) => Ok(Arc::new(p)),
        None => Err(VariantError::Rules(faac_dsl::diag::render("rules/faac.fz", RULES, &c.diagnostics))),
    }
}

/// Names of the variants of the shipped rules.
pub fn names() -> Result<Vec<String>, VariantError> {
    Ok(program()?.variants.iter().map(|v| v.name.clone()).collect())
}

/// The controller configuration of variant `name` of the shipped rules.
pub fn config(name: &str) -> Result<ControllerConfig, VariantError> {
    let program = program()?;
    if program.variant(name).is_none() {
        let known = program.variants.iter().map(|v| v.name.as_str()).collect::<Vec<_>>().join(", ");
        return Err(VariantError::Unknown { name: name.to_owned(), known });
    }
    Ok(config_from_program(&program, name)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_variant_configures_and_unknown_names_are_listed() {
        let names = names().unwrap();
        assert!(names.iter().any(|n| n == "faac") && names.iter().any(|n| n == "aac1"), "{names:?}");
        for n in &names {
            assert_eq!(&config(n).unwrap().name, n);
        }
        let e = config("nope").unwrap_err().to_string();
        assert!(e.starts_with("no controller variant `nope`") && e.contains("faac_m"), "{e}");
    }
}
