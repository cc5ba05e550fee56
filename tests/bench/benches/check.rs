//! Criterion benchmark of the whole front end of `faac check` on large generated files: parse,
//! lower (every check), and render the diagnostics, as `faac check` does, without the I/O.
//!
//! Three families (`faac_tests::large`), each at 20 000, 40 000 and 80 000 declarations, measured
//! side by side in one run so that the ratios between sizes show whether the time is linear
//! (a doubling of the file doubles the time): variants (`variant vK : v { tank off }`, 40 000 of
//! them make 1.2 MB), empty parameter blocks, and blocks with an unknown parameter (one error
//! each, rendered).
//!
//! `cargo bench -p faac-bench --bench check`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use faac_tests::large;

/// A generator of a large file with N declarations.
type Generate = fn(usize) -> String;

/// `faac check` without the file: compile, then render every diagnostic.
fn check(source: &str) -> usize {
    let compiled = faac_dsl::compile("bench.fz", source);
    let rendered = faac_dsl::diag::render("bench.fz", source, &compiled.diagnostics);
    compiled.diagnostics.len() + rendered.len() + compiled.program.map_or(0, |p| p.variants.len())
}

fn bench_check(c: &mut Criterion) {
    let families: [(&str, Generate); 3] = [
        ("variants", large::variants),
        ("empty_params", large::empty_params),
        ("bad_params", large::bad_params),
    ];
    for (family, generate) in families {
        let mut group = c.benchmark_group(format!("check/{family}"));
        group.sample_size(10);
        for n in [20_000, 40_000, 80_000] {
            let source = generate(n);
            group.throughput(Throughput::Bytes(source.len() as u64));
            group.bench_with_input(BenchmarkId::from_parameter(n), &source, |b, s| {
                b.iter(|| check(black_box(s)))
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench_check);
criterion_main!(benches);
