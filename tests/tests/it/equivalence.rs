//! Compiled maps agree with the reference evaluator `faac_dsl::eval` within 1e-12 × output span on a
//! 101×101 grid, at every universe edge, out-of-range value (beyond both ends, ±∞), term vertex and
//! slope crossing (each against every other and against 20 random partners), and at 2·10⁴ seeded
//! random points, for every map and every defuzzifier mode.
//! NaN inputs give NaN on both sides. The worst error per map and mode is printed
//! (`cargo test -p faac-tests --test it equivalence -- --nocapture`).

use faac_dsl::eval::Evaluator;
use faac_dsl::ir::{Program, Sampling};
use faac_tests::{generated, handbuilt, probes};

type MapFn = fn(f64, f64) -> f64;

/// Compares `compiled` against the reference evaluator for map `map` of `program`; returns the worst error
/// relative to the output span.
fn check(label: &str, program: &Program, map: usize, sampling: Sampling, compiled: MapFn) -> f64 {
    let mut system = program.maps[map].clone();
    system.set_sampling(sampling);
    let (v0, v1) = (&system.inputs[0], &system.inputs[1]);
    let out = &system.outputs[0];
    let span = out.hi - out.lo;
    let mut worst = 0.0f64;
    let mut worst_at = (0.0, 0.0);
    let points = probes::points(v0, v1, 101, 20_000, 0x5eed + map as u64);
    assert!(points.len() > 30_000, "{label}: too few probe points");
    for (x0, x1) in points {
        let want = Evaluator::new(&system).process(&[x0, x1])[0];
        let got = compiled(x0, x1);
        if want.is_nan() || got.is_nan() {
            assert!(want.is_nan() && got.is_nan(), "{label} at ({x0}, {x1}): compiled {got}, eval {want}");
            continue;
        }
        let err = (got - want).abs() / span;
        if err > worst {
            worst = err;
            worst_at = (x0, x1);
        }
    }
    println!("{label:<28} worst |compiled − eval| / span = {worst:.3e} at {worst_at:?}");
    assert!(worst <= 1e-12, "{label}: worst relative error {worst:e} at {worst_at:?}");
    worst
}

fn modes() -> [(&'static str, Sampling); 3] {
    [
        ("exact", Sampling::Exact),
        ("samples:101", Sampling::Endpoints(101)),
        ("midpoint:100", Sampling::Midpoint(100)),
    ]
}

#[test]
fn shipped_maps_compiled_by_include_fz_match_eval_in_every_mode() {
    let program = faac_tests::shipped_program();
    let tables: [Vec<(&str, MapFn)>; 3] = [
        faac_tests::exact::faac::MAPS.iter().map(|m| (m.name, m.eval)).collect(),
        faac_tests::samples101::faac::MAPS.iter().map(|m| (m.name, m.eval)).collect(),
        faac_tests::midpoint100::faac::MAPS.iter().map(|m| (m.name, m.eval)).collect(),
    ];
    for ((mode, defuzz), maps) in modes().into_iter().zip(tables) {
        assert_eq!(maps.len(), program.maps.len());
        for (i, (name, f)) in maps.into_iter().enumerate() {
            assert_eq!(name, program.maps[i].name);
            check(&format!("{name} {mode}"), &program, i, defuzz, f);
        }
    }
}

/// Checks every map of a hand-built `program` against its generated modules, one per mode
/// (name and function of each map, in the order of [`modes`]).
fn check_generated(label: &str, program: &Program, tables: [Vec<(&str, MapFn)>; 3]) {
    for ((mode, defuzz), maps) in modes().into_iter().zip(tables) {
        assert_eq!(maps.len(), program.maps.len());
        for (i, (name, f)) in maps.into_iter().enumerate() {
            assert_eq!(name, program.maps[i].name);
            check(&format!("{label} {name} {mode}"), program, i, defuzz, f);
        }
    }
}

/// The `(name, eval)` lists of three generated modules (each module has its own `Map` type).
macro_rules! tables {
    ($($module:ident),+) => {
        [$(generated::$module::MAPS.iter().map(|m| (m.name, m.eval as MapFn)).collect::<Vec<_>>()),+]
    };
}

#[test]
fn generated_skewed_maps_match_eval_in_every_mode() {
    let tables = tables!(skewed_exact, skewed_samples, skewed_midpoint);
    check_generated("skewed", &handbuilt::skewed(), tables);
}

#[test]
fn generated_uniform_mix_maps_match_eval_in_every_mode() {
    let tables = tables!(uniform_mix_exact, uniform_mix_samples, uniform_mix_midpoint);
    check_generated("uniform_mix", &handbuilt::uniform_mix(), tables);
}

/// The generated code without the SSE2 intrinsics (`intrinsics = false`, for crates that forbid
/// unsafe code) agrees with the reference too.
#[test]
fn generated_portable_maps_match_eval() {
    let exact = [("exact", Sampling::Exact)];
    for (label, program, maps) in [
        ("skewed portable", handbuilt::skewed(), tables!(skewed_portable)),
        ("uniform_mix portable", handbuilt::uniform_mix(), tables!(uniform_mix_portable)),
    ] {
        for ((mode, defuzz), maps) in exact.into_iter().zip(maps) {
            for (i, (name, f)) in maps.into_iter().enumerate() {
                assert_eq!(name, program.maps[i].name);
                check(&format!("{label} {name} {mode}"), &program, i, defuzz, f);
            }
        }
    }
}

/// The general kernel (`kernels = "general"`) on maps the lattice kernel also compiles: the
/// shipped maps and the hand-built ones, exact mode.
#[test]
fn the_general_kernel_matches_eval_on_the_lattice_maps() {
    let shipped: Vec<(&str, MapFn)> =
        faac_tests::general::faac::MAPS.iter().map(|m| (m.name, m.eval as MapFn)).collect();
    for (label, program, maps) in [
        ("shipped general", faac_tests::shipped_program(), shipped),
        ("skewed general", handbuilt::skewed(), {
            let [t] = tables!(skewed_general);
            t
        }),
        ("uniform_mix general", handbuilt::uniform_mix(), {
            let [t] = tables!(uniform_mix_general);
            t
        }),
    ] {
        assert_eq!(maps.len(), program.maps.len());
        for (i, (name, f)) in maps.into_iter().enumerate() {
            assert_eq!(name, program.maps[i].name);
            check(&format!("{label} {name}"), &program, i, Sampling::Exact, f);
        }
    }
}
