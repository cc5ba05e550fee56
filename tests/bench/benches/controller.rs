//! Controller benchmarks: one full FAAC step, the sliding-window STD at two window lengths, and
//! closed-loop simulation throughput.
//!
//! Run with `cargo bench -p faac-tests --bench controller`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use faac_control::config::ControllerConfig;
use faac_control::controller::{Controller, StepInput};
use faac_control::plant::SensingCase;
use faac_control::sim::{simulate, Scenario};
use faac_control::window::SlidingStd;
use nalgebra::{Matrix3, Vector3};

/// The shipped `faac` variant with its compiled, branch-free maps.
fn faac_config() -> ControllerConfig {
    faac_control::variants::config("faac").expect("rules/faac.fz has a valid variant faac")
}

fn inputs() -> Vec<StepInput> {
    (0..4096)
        .map(|k| {
            let t = f64::from(k) * 0.002;
            StepInput {
                f_ext: Vector3::new(
                    0.3 * (7.0 * t).sin(),
                    0.2 * (5.0 * t).cos(),
                    20.0 + 4.0 * (11.0 * t).sin(),
                ),
                x: Vector3::new(0.0, 0.0, -2e-3 + 1e-5 * (13.0 * t).sin()),
                r_ee: Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)),
                f_d: Vector3::new(0.0, 0.0, 20.0),
                x_r: Vector3::zeros(),
            }
        })
        .collect()
}

fn bench_step(c: &mut Criterion) {
    let inputs = inputs();
    let mut ctl = Controller::new(
        faac_config(),
        Vector3::new(0.0, 0.0, -2e-3),
        Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)),
    );
    let mut k = 0usize;
    c.bench_function("faac_step", |b| {
        b.iter(|| {
            k = (k + 1) & 4095;
            black_box(ctl.step(black_box(&inputs[k])))
        })
    });
}

fn bench_window(c: &mut Criterion) {
    let mut g = c.benchmark_group("window_std");
    for n_w in [200usize, 20_000] {
        let mut w = SlidingStd::new(n_w);
        for i in 0..(3 * n_w) {
            w.push((i as f64 * 0.37).sin() * 1e-4);
        }
        let mut i = 0u32;
        g.bench_function(format!("n_w={n_w}"), |b| {
            b.iter(|| {
                i = i.wrapping_add(1);
                black_box(w.push(black_box((f64::from(i) * 0.37).sin() * 1e-4)))
            })
        });
    }
    g.finish();
}

fn bench_sim(c: &mut Criterion) {
    let cfg = faac_config();
    let steps = 20_000;
    let sc = Scenario::flat(
        steps,
        1e5,
        2e-3,
        vec![(0.0, 20.0), (20.0, 0.0), (25.0, 30.0)],
        SensingCase::Filtered,
        7,
    );
    let mut g = c.benchmark_group("closed_loop");
    g.throughput(Throughput::Elements(steps as u64));
    g.sample_size(20);
    g.bench_function("simulate_20k_steps", |b| {
        b.iter_batched(|| sc.clone(), |sc| black_box(simulate(&cfg, &sc)), BatchSize::SmallInput)
    });
    g.finish();
}

criterion_group!(benches, bench_step, bench_window, bench_sim);
criterion_main!(benches);
