//! Configuring the controller from a checked program with the reference evaluator as maps
//! (`faac_dsl::eval`, the one evaluator, under each map's declared semantics), for tooling and
//! tests. It lives here, in the tooling package, because it
//! links the compiler; the robot-side path is the generated `faac_control::maps` module. Both
//! go through the one name-to-configuration function, `faac_control::variants::by_name`.

use std::sync::Arc;

use faac_dsl::ir::{MapId, Program};

use faac_control::config::{overridden, ControllerConfig, MapFn, Mechanisms};
use faac_control::variants::{by_name, VariantError};

/// The configuration of variant `name` of `program`, its maps evaluated by `faac_dsl::eval::eval`
/// (a fresh evaluator per call: the maps are stateless functions of their two inputs).
pub fn config_from_program(program: &Arc<Program>, name: &str) -> Result<ControllerConfig, VariantError> {
    config_from_program_with(program, name, &[])
}

/// [`config_from_program`] with some flattened schema values replaced (`(name, SI value)`).
pub fn config_from_program_with(
    program: &Arc<Program>,
    name: &str,
    overrides: &[(String, f64)],
) -> Result<ControllerConfig, VariantError> {
    let reference = |id: MapId| -> MapFn {
        let p = Arc::clone(program);
        Arc::new(move |a: f64, b: f64| faac_dsl::eval::eval(&p.maps[id], &[a, b])[0])
    };
    config_from_program_maps(program, name, overrides, &reference)
}

/// The configuration of variant `name` of `program` with each of its maps evaluated by
/// `map(id)` (the reference evaluator in [`config_from_program_with`], the compiled engine in
/// the Python package's `program.compile().controller(...)`).
pub fn config_from_program_maps(
    program: &Program,
    name: &str,
    overrides: &[(String, f64)],
    map_fn: &dyn Fn(MapId) -> MapFn,
) -> Result<ControllerConfig, VariantError> {
    by_name(
        &program.variants,
        |v| &v.name,
        name,
        |v| {
            let map = |id: Option<MapId>| id.map(map_fn);
            let m = v.mechanisms;
            let find = |table: &[(String, f64)], n: &str| table.iter().find(|(k, _)| k == n).map(|(_, x)| *x);
            ControllerConfig::new(
                &v.name,
                map(v.mafm),
                map(v.dmrfm),
                map(v.rqsfm),
                Mechanisms {
                    tank: m.tank,
                    recovery: m.recovery,
                    stiffness_adaptation: m.stiffness_adaptation,
                    eps_measured: m.eps_measured,
                },
                &|n| find(&v.fixed, n),
                &|n| find(&v.values, n).map(|x| overridden(overrides, n, x)),
            )
        },
    )
}

/// The shipped rules, compiled (test support).
#[cfg(test)]
pub(crate) fn shipped() -> Arc<Program> {
    let (name, src) = (crate::engine::SHIPPED_RULES_NAME, crate::engine::SHIPPED_RULES);
    Arc::new(faac_dsl::compile(name, src).program.expect("the shipped rules compile"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faac_control::plant::SensingCase;
    use faac_control::sim::{simulate, Scenario};

    #[test]
    fn shipped_values_match_the_test_copy_and_maps_are_sign_correct() {
        let p = shipped();
        for name in p.variants.iter().map(|v| v.name.as_str()) {
            let c = config_from_program(&p, name).unwrap();
            let mut want = faac_control::variants::config("faac").unwrap().params;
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
        assert!(matches!(config_from_program(&p, "nope"), Err(VariantError::Unknown { .. })));
    }

    /// Every shipped variant, with the shipped maps, on every sensing case and a soft and a stiff
    /// surface: bounded, passive where the tank is on, and FAAC tracks 20 N on the ideal stiff case.
    #[test]
    fn shipped_variants_closed_loop() {
        let p = shipped();
        for name in p.variants.iter().map(|v| v.name.as_str()) {
            let cfg = config_from_program(&p, name).unwrap();
            for k_e in [1e4, 1e6] {
                for sensing in [SensingCase::Ideal, SensingCase::Noisy, SensingCase::Filtered] {
                    let sc = Scenario::flat(1500, k_e, 1e-3, vec![(0.0, 20.0)], sensing, 3);
                    let tr = simulate(&cfg, &sc);
                    let tail = &tr.f_true[1000..];
                    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
                    let max = tr.f_true.iter().cloned().fold(0.0, f64::max);
                    let last = tr.out.last().unwrap();
                    eprintln!(
                        "{name:16} k_e {k_e:7.0e} {sensing:?}: mean {mean:6.2} max {max:6.2} losses {} λM {:.2} r {:.2} λs {:.2} T {:.2} passive {}",
                        tr.contact_losses, last.lambda_m3, last.r_md, last.lambda_s, last.tank, tr.audit.passive()
                    );
                    assert!(tr.f_true.iter().all(|f| f.is_finite()));
                    if cfg.mechanisms.tank {
                        assert!(tr.audit.passive(), "{name} {k_e} {sensing:?}: {:?}", tr.audit);
                    }
                    if name == "faac" && sensing == SensingCase::Ideal {
                        assert!((mean - 20.0).abs() < 1.0, "{name} {k_e}: {mean}");
                    }
                }
            }
        }
    }
}
