//! `Controller::step` allocates nothing: a counting global allocator watches a long run of steps
//! for every mechanism combination, after construction.

use std::sync::Arc;

use faac_control::config::{ControllerConfig, MapFn, Mechanisms};
use faac_control::controller::{Controller, StepInput};
use nalgebra::{Matrix3, Vector3};

/// Variant `faac`'s flattened values, as compiled from `rules/faac.fz`.
fn lookup(name: &str) -> Option<f64> {
    faac_control::maps::faac::variants::FAAC.values.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
}

fn compiled(f: fn(f64, f64) -> f64) -> Option<MapFn> {
    Some(Arc::new(f))
}

#[test]
fn step_allocates_nothing() {
    crate::counting_alloc::assert_counter_sees_allocations();
    for (tank, recovery, stiffness_adaptation, eps_measured) in [
        (true, true, false, false),
        (false, true, false, true),
        (true, false, false, true),
        (false, false, true, false),
    ] {
        let cfg = ControllerConfig::new(
            "alloc",
            compiled(faac_control::maps::faac::mafm),
            compiled(faac_control::maps::faac::dmrfm),
            compiled(faac_control::maps::faac::rqsfm),
            Mechanisms { tank, recovery, stiffness_adaptation, eps_measured },
            &|_| None,
            &lookup,
        )
        .expect("valid values");
        let mut c = Controller::new(cfg, Vector3::zeros(), Matrix3::identity());
        let mut sum = 0.0;
        crate::counting_alloc::arm();
        for k in 0..20_000 {
            let kf = f64::from(k);
            let fd = if (k / 3000) % 2 == 0 { 20.0 } else { 0.0 };
            let input = StepInput {
                f_ext: Vector3::new(0.1 * (kf * 0.01).sin(), 0.0, 15.0 + 5.0 * (kf * 0.003).sin()),
                x: Vector3::new(0.0, 0.0, -1e-4 * (kf * 0.02).cos()),
                r_ee: Matrix3::identity(),
                f_d: Vector3::new(0.0, 0.0, fd),
                x_r: Vector3::zeros(),
            };
            sum += c.step(&input).x_c.z;
        }
        let allocations = crate::counting_alloc::disarm();
        assert!(sum.is_finite());
        assert_eq!(allocations, 0, "tank {tank} recovery {recovery} aac {stiffness_adaptation}");
    }
}
