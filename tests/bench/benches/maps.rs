//! Criterion benchmarks of the compiled maps against the reference evaluator.
//!
//! For every shipped map (compiled by `include_fz!` in each mode) and every defuzzifier mode (exact, samples:101, midpoint:100), three
//! input classes of 16 points each — universe corners (and beyond), term peaks, seeded random
//! interior points — are evaluated by the compiled function and by `faac_dsl::eval::eval` (the map's system with the mode's sampling).
//! Criterion reports time per iteration; one iteration evaluates the 16 points of a class, so
//! ns per evaluation = median / 16 (the throughput line gives the same in elements/s). Similar
//! medians across classes show constant time.
//!
//! `cargo bench -p faac-tests --bench maps -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use faac_dsl::eval::eval;
use faac_dsl::ir::{Program, Sampling};
use faac_tests::probes::{bench_classes, CLASS_POINTS};
use faac_tests::{exact, midpoint100, samples101, shipped_program};

/// A compiled map.
type MapFn = fn(f64, f64) -> f64;

const POINTS: usize = CLASS_POINTS;

fn bench_maps(c: &mut Criterion) {
    let program: Program = shipped_program();
    let modes: [(&str, Sampling, Vec<MapFn>); 3] = [
        ("exact", Sampling::Exact, exact::faac::MAPS.iter().map(|m| m.eval).collect()),
        ("samples101", Sampling::Endpoints(101), samples101::faac::MAPS.iter().map(|m| m.eval).collect()),
        ("midpoint100", Sampling::Midpoint(100), midpoint100::faac::MAPS.iter().map(|m| m.eval).collect()),
    ];
    for (mode, sampling, fns) in &modes {
        for (id, m) in program.maps.iter().enumerate() {
            let mut system = m.clone();
            system.set_sampling(*sampling);
            let (v0, v1) = (&system.inputs[0], &system.inputs[1]);
            let mut group = c.benchmark_group(format!("{}/{mode}", m.name));
            group.throughput(Throughput::Elements(POINTS as u64));
            for (class, points) in bench_classes(v0, v1) {
                assert_eq!(points.len(), POINTS);
                let f = fns[id];
                group.bench_with_input(BenchmarkId::new("compiled", class), &points, |b, pts| {
                    b.iter(|| {
                        for &(x0, x1) in pts {
                            black_box(f(black_box(x0), black_box(x1)));
                        }
                    })
                });
                group.bench_with_input(BenchmarkId::new("eval", class), &points, |b, pts| {
                    b.iter(|| {
                        for &(x0, x1) in pts {
                            black_box(eval(&system, &[black_box(x0), black_box(x1)]));
                        }
                    })
                });
            }
            group.finish();
        }
    }
}

criterion_group!(benches, bench_maps);
criterion_main!(benches);
