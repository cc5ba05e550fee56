//! Configuring the controller from a checked program with the reference evaluator as maps
//! (`faac_dsl::eval`), for tooling and tests; behind the `tooling` feature because it links the
//! compiler. The robot-side path is the generated `maps` module.

use std::sync::Arc;

use faac_dsl::ir::{MapId, Program};

use crate::config::{ConfigError, ControllerConfig, MapFn, Mechanisms};

/// Why a program cannot configure a controller.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReferenceError {
    /// No variant of that name.
    #[error("no variant named `{0}`")]
    UnknownVariant(String),
    /// The variant's values are not acceptable.
    #[error(transparent)]
    Config(#[from] ConfigError),
}

/// The configuration of variant `name` of `program`, its maps evaluated by `faac_dsl::eval::eval`.
pub fn config_from_program(program: &Arc<Program>, name: &str) -> Result<ControllerConfig, ReferenceError> {
    let v = program
        .variants
        .iter()
        .find(|v| v.name == name)
        .ok_or_else(|| ReferenceError::UnknownVariant(name.to_string()))?;
    let map = |id: Option<MapId>| -> Option<MapFn> {
        id.map(|id| {
            let p = Arc::clone(program);
            Arc::new(move |a: f64, b: f64| faac_dsl::eval::eval(&p, id, a, b)) as MapFn
        })
    };
    let m = v.mechanisms;
    let find = |table: &[(String, f64)], n: &str| table.iter().find(|(k, _)| k == n).map(|(_, x)| *x);
    Ok(ControllerConfig::new(
        &v.name,
        map(v.mafm),
        map(v.dmrfm),
        map(v.rqsfm),
        Mechanisms { tank: m.tank, recovery: m.recovery, stiffness_adaptation: m.stiffness_adaptation },
        &|n| find(&v.fixed, n),
        &|n| find(&v.values, n),
    )?)
}

/// The shipped rules, compiled (test support).
#[cfg(test)]
pub(crate) fn shipped() -> Arc<Program> {
    let (name, src) = (crate::study::SHIPPED_RULES_NAME, crate::study::SHIPPED_RULES);
    Arc::new(faac_dsl::compile(name, src).program.expect("the shipped rules compile"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::test_values;

    #[test]
    fn shipped_values_match_the_test_copy_and_maps_are_sign_correct() {
        let p = shipped();
        for name in p.variants.iter().map(|v| v.name.as_str()) {
            let c = config_from_program(&p, name).unwrap();
            let mut want = test_values::config("faac").params;
            if name == "faac_cb3" {
                // The CB3 variant: 8 ms steps, the window kept at 0.4 s.
                (want.sample_time, want.n_w) = (0.008, 50);
            }
            assert_eq!(c.params, want, "{name}");
        }
        let c = config_from_program(&p, "faac").unwrap();
        let mafm = c.mafm.unwrap();
        // Table 4: (f_e ZE, Δf_e ZE) → ZE; (f_e PB, Δf_e ZE) → NB; (f_e ZE, Δf_e PB) → PB.
        assert!(mafm(0.0, 0.0).abs() < 1e-12);
        assert!(mafm(5.5, 0.0) < -0.3);
        assert!(mafm(0.0, 1000.0) > 0.3);
        assert_eq!(config_from_program(&p, "aac1").unwrap().fixed.lambda_m3, Some(0.5));
        assert!(matches!(config_from_program(&p, "nope"), Err(ReferenceError::UnknownVariant(_))));
    }
}
