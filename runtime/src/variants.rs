//! Controller variants of the shipped rules (`rules/faac.fz`) as [`ControllerConfig`]s.
//!
//! Stand-in until the compiled maps (`crate::maps`, `include_fz!`) land: the rules are compiled
//! at run time with `faac_dsl` and the maps are evaluated by the reference evaluator
//! (`faac_dsl::eval`, the executable specification, bit-identical semantics to the generated
//! code by contract). The evaluator's exact centroid allocates a small buffer per call, so a
//! control cycle that evaluates maps allocates; the compiled maps will not.

use std::sync::Arc;

use crate::config::{ConfigError, ControllerConfig, MapFn, Mechanisms};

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
    Config(#[from] ConfigError),
}

/// Names of the variants of the shipped rules.
pub fn names() -> Result<Vec<String>, VariantError> {
    Ok(program()?.variants.iter().map(|v| v.name.clone()).collect())
}

fn program() -> Result<Arc<faac_dsl::ir::Program>, VariantError> {
    let c = faac_dsl::compile("rules/faac.fz", RULES);
    match c.program {
        Some(p) => Ok(Arc::new(p)),
        None => Err(VariantError::Rules(faac_dsl::diag::render("rules/faac.fz", RULES, &c.diagnostics))),
    }
}

/// The controller configuration of variant `name` of the shipped rules.
pub fn config(name: &str) -> Result<ControllerConfig, VariantError> {
    let program = program()?;
    let Some(v) = program.variant(name) else {
        let known = program.variants.iter().map(|v| v.name.as_str()).collect::<Vec<_>>().join(", ");
        return Err(VariantError::Unknown { name: name.to_owned(), known });
    };
    let map = |id: Option<faac_dsl::ir::MapId>| {
        id.map(|id| {
            let p = Arc::clone(&program);
            Arc::new(move |x0: f64, x1: f64| faac_dsl::eval::eval(&p, id, x0, x1)) as MapFn
        })
    };
    let m = v.mechanisms;
    Ok(ControllerConfig::new(
        &v.name,
        map(v.mafm),
        map(v.dmrfm),
        map(v.rqsfm),
        Mechanisms { tank: m.tank, recovery: m.recovery, stiffness_adaptation: m.stiffness_adaptation },
        &|n| v.fixed(n),
        &|n| v.value(n),
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_variant_configures_and_unknown_names_are_listed() {
        let names = names().unwrap();
        assert!(names.iter().any(|n| n == "faac") && names.iter().any(|n| n == "aac1"), "{names:?}");
        for n in &names {
            let c = config(n).unwrap();
            assert_eq!(&c.name, n);
        }
        assert!(config("faac").unwrap().mafm.is_some());
        assert!(config("aac1").unwrap().mafm.is_none());
        let e = config("nope").unwrap_err().to_string();
        assert!(e.starts_with("no controller variant `nope`") && e.contains("faac_m"), "{e}");
    }
}
