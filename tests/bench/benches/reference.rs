//! Criterion benchmark of the reference evaluator one point at a time, as the Python binding
//! (`program.map("mafm")`) and `faac eval` call it: one [`Evaluator`] for all the rows, one
//! `process` per row. Systems: MAFM of `rules/faac.fz` with its declared exact centroid
//! (what `faac.load("rules/faac.fz").map("mafm")` evaluates), and MATLAB's tipper
//! (`tests/fixtures/import/tipper.fll`) as its file declares it (`Centroid 1000`, fuzzylite's
//! midpoint rule: what `faac eval` runs) and with the exact centroid.
//!
//! One iteration evaluates [`POINTS`] seeded uniform points of the input universes, in order;
//! ns per point = median / [`POINTS`] (the throughput line gives the same). BENCHMARKS.md §11d.
//! It needs only faac-dsl (not the shared fixtures of `faac-tests`, whose release build is
//! long), so it builds without the default features:
//!
//! `cargo bench -p faac-bench --no-default-features --bench reference -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use faac_dsl::eval::Evaluator;
use faac_dsl::ir::{Defuzzifier, IntegralKind, Sampling, System};

/// Points per iteration.
const POINTS: usize = 256;

/// [`POINTS`] uniform points of `system`'s input universes, from a fixed linear congruential
/// sequence.
fn uniform(system: &System) -> Vec<Vec<f64>> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..POINTS).map(|_| system.inputs.iter().map(|v| v.lo + (v.hi - v.lo) * next()).collect()).collect()
}

fn bench_one(c: &mut Criterion, name: &str, system: &System) {
    let pts = uniform(system);
    let mut group = c.benchmark_group(format!("reference/{name}"));
    group.throughput(Throughput::Elements(POINTS as u64));
    let mut ev = Evaluator::new(system);
    group.bench_function("process", |b| {
        b.iter(|| {
            for p in &pts {
                black_box(ev.process(black_box(p)));
            }
        })
    });
    group.finish();
}

fn bench_reference(c: &mut Criterion) {
    let source = include_str!("../../../rules/faac.fz");
    let program = faac_dsl::compile("rules/faac.fz", source).program.expect("the shipped rules compile");
    let mafm = program.maps.iter().find(|m| m.name == "mafm").expect("rules/faac.fz has mafm");
    bench_one(c, "mafm_exact", mafm);
    let tipper = faac_dsl::front::fll::read(include_str!("../../fixtures/import/tipper.fll"))
        .expect("the tipper fixture reads");
    bench_one(c, "tipper_midpoint1000", &tipper);
    let mut exact = tipper;
    exact.outputs[0].defuzzifier =
        Some(Defuzzifier::Integral { kind: IntegralKind::Centroid, sampling: Sampling::Exact });
    bench_one(c, "tipper_exact", &exact);
}

criterion_group!(benches, bench_reference);
criterion_main!(benches);
