//! The shipped rules' (`rules/faac.fz`) controller variants by name, for `faac run` and tests.
//!
//! Built from the compiled variants ([`crate::maps::faac::VARIANTS`], `include_fz!`): the maps
//! are the generated branch-free functions, so a control step allocates nothing.

use crate::config::{ConfigError, ControllerConfig};
use crate::maps::faac;

/// Why a variant cannot be configured.
#[derive(Debug, thiserror::Error)]
pub enum VariantError {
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
pub fn names() -> Vec<&'static str> {
    faac::VARIANTS.iter().map(|v| v.name).collect()
}

/// The controller configuration of variant `name` of the shipped rules.
pub fn config(name: &str) -> Result<ControllerConfig, VariantError> {
    match ControllerConfig::compiled(name) {
        Some(config) => Ok(config?),
        None => Err(VariantError::Unknown { name: name.to_owned(), known: names().join(", ") }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_variant_configures_and_unknown_names_are_listed() {
        let names = names();
        assert!(names.contains(&"faac") && names.contains(&"aac1"), "{names:?}");
        for n in &names {
            assert_eq!(config(n).unwrap().name, *n);
        }
        assert!(config("faac").unwrap().mafm.is_some());
        assert!(config("aac1").unwrap().mafm.is_none());
        let e = config("nope").unwrap_err().to_string();
        assert!(e.starts_with("no controller variant `nope`") && e.contains("faac_m"), "{e}");
    }
}
