//! Controller variants by name: the one name-to-configuration path.
//!
//! [`by_name`] finds a variant in a list and builds its [`ControllerConfig`], with one error
//! type, [`VariantError`]. [`config`] applies it to the shipped rules as compiled by
//! `include_fz!` ([`crate::maps::faac::VARIANTS`]): the maps are the generated branch-free
//! functions, so a control step allocates nothing. The reference engine of `faac-cli` applies
//! the same function to the variants of a `.fz` file read at run time.

use crate::config::{ConfigError, ControllerConfig};
use crate::maps::faac;

/// Why a variant cannot be configured.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VariantError {
    /// No variant of that name.
    #[error("no controller variant `{name}` in the rules (known: {known})")]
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

/// Finds the variant called `name` among `variants` (each named by `name_of`) and builds its
/// configuration with `build`; an unknown name lists the known ones.
pub fn by_name<V>(
    variants: &[V],
    name_of: impl Fn(&V) -> &str,
    name: &str,
    build: impl FnOnce(&V) -> Result<ControllerConfig, ConfigError>,
) -> Result<ControllerConfig, VariantError> {
    match variants.iter().find(|v| name_of(v) == name) {
        Some(v) => Ok(build(v)?),
        None => Err(VariantError::Unknown {
            name: name.to_owned(),
            known: variants.iter().map(&name_of).collect::<Vec<_>>().join(", "),
        }),
    }
}

/// Names of the variants of the shipped rules.
pub fn names() -> Vec<&'static str> {
    faac::VARIANTS.iter().map(|v| v.name).collect()
}

/// The controller configuration of variant `name` of the shipped rules, with the compiled maps.
pub fn config(name: &str) -> Result<ControllerConfig, VariantError> {
    config_with(name, &[])
}

/// [`config`] with some flattened schema values replaced
/// ([`ControllerConfig::from_generated_with`]).
pub fn config_with(name: &str, overrides: &[(String, f64)]) -> Result<ControllerConfig, VariantError> {
    by_name(faac::VARIANTS, |v| v.name, name, |v| ControllerConfig::from_generated_with(v, overrides))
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
