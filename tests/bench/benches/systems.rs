//! Criterion benchmarks of general systems compiled by `faac_dsl::back::rust` against the
//! reference evaluator `faac_dsl::eval`, side by side in one run: the 2-input 5×5
//! piecewise-linear map with the exact centroid (`pl5x5`), the 3-input Gaussian Mamdani map at
//! resolution 100 (`gauss3`) and the Takagi–Sugeno map (`ts_bench`) of `faac_tests::systems`;
//! and issue 20 item 9's per-point systems: `pl5x5` under exact semantics (`pl5x5_exact`, the
//! lattice kernel), MATLAB's tipper at fuzzylite's resolution 200 (`tipper_r200`) and with the
//! exact centroid (`tipper_exact`). `tests/scripts/bench_per_point.sh` runs this beside
//! fuzzylite's own `benchmark` command and writes BENCHMARKS.md rows.
//!
//! One iteration evaluates 16 seeded points inside the input ranges; ns per evaluation =
//! median / 16 (the throughput line gives the same).
//!
//! `cargo bench -p faac-bench --bench systems -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use faac_dsl::eval::eval;
use faac_dsl::ir::System;
use faac_tests::compiled_systems::{gauss3, pl5x5, pl5x5_exact, tipper_exact, tipper_r200, ts_bench};
use faac_tests::systems;

const POINTS: usize = 16;

/// 16 points inside the ranges, from a fixed linear congruential sequence.
fn probes<const N: usize>(system: &System) -> Vec<[f64; N]> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..POINTS)
        .map(|_| {
            std::array::from_fn(|i| {
                system.inputs[i].lo + (system.inputs[i].hi - system.inputs[i].lo) * next()
            })
        })
        .collect()
}

fn bench_one<const N: usize, const M: usize>(
    c: &mut Criterion,
    system: &System,
    f: fn([f64; N]) -> [f64; M],
) {
    let pts = probes::<N>(system);
    let mut group = c.benchmark_group(system.name.as_str());
    group.throughput(Throughput::Elements(POINTS as u64));
    group.bench_function("compiled", |b| {
        b.iter(|| {
            for p in &pts {
                black_box(f(black_box(*p)));
            }
        })
    });
    group.bench_function("eval", |b| {
        b.iter(|| {
            for p in &pts {
                black_box(eval(system, black_box(p)));
            }
        })
    });
    group.finish();
}

fn bench_systems(c: &mut Criterion) {
    bench_one(c, &systems::pl5x5(), pl5x5::evaluate);
    bench_one(c, &systems::gauss3(), gauss3::evaluate);
    bench_one(c, &systems::ts_bench(), ts_bench::evaluate);
    bench_one(c, &systems::pl5x5_exact(), pl5x5_exact::evaluate);
    bench_one(c, &systems::tipper_r200(), tipper_r200::evaluate);
    bench_one(c, &systems::tipper_exact(), tipper_exact::evaluate);
}

criterion_group!(benches, bench_systems);
criterion_main!(benches);
