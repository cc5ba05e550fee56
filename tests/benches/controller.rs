//! Controller benchmarks: one full FAAC step, the sliding-window STD at two window lengths, and
//! closed-loop simulation throughput.
//!
//! Run with `cargo bench -p faac-tests --bench controller`.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use faac_runtime::config::{ControllerConfig, MapFn, Mechanisms};
use faac_runtime::controller::{Controller, StepInput};
use faac_runtime::plant::SensingCase;
use faac_runtime::sim::{simulate, Scenario};
use faac_runtime::window::SlidingStd;
use nalgebra::{Matrix3, Vector3};

/// A hard-coded copy of `rules/faac.fz`'s flattened values (bench code only, until the generated
/// maps module lands).
const VALUES: &[(&str, f64)] = &[
    ("lambda_m3_min", 2.0),
    ("lambda_m3_max", 10.0),
    ("r_md_min", 1.0),
    ("r_md_max", 20.0),
    ("lambda_s_min", 2.0),
    ("lambda_s_max", 5.0),
    ("f_contact", 2.0),
    ("n_w", 200.0),
    ("tank_min", 0.2),
    ("tank_max", 10.0),
    ("zeta_min", 1.0),
    ("lambda_k_eps", 1e-6),
    ("tau_base", 1.0),
    ("tau_max", 5.0),
    ("gamma_d", 5.0),
    ("rho", 1e-3),
    ("sample_time", 0.002),
    ("lambda_m3_init", 3.0),
    ("lambda_d3_init", 6000.0),
    ("r_md_init", 1.0),
    ("lambda_s_init", 2.0),
    ("lambda_k3_nom", 5000.0),
    ("lambda_m_trans", 3.0),
    ("lambda_d_trans", 6000.0),
    ("lambda_k_trans", 5000.0),
    ("tank_init", 5.0),
    ("aac_gain", 2000.0),
    ("aac_ref_offset", 0.05),
    ("aac_stiffness_min", 10.0),
    ("aac_stiffness_max", 100000.0),
    ("aac_stiffness_init", 1000.0),
];

fn lookup(name: &str) -> Option<f64> {
    VALUES.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
}

fn standin(scale: f64, a: f64, b: f64) -> MapFn {
    Arc::new(move |x: f64, y: f64| scale * ((x / a).clamp(-1.0, 1.0) * (y / b).clamp(-1.0, 1.0)).tanh())
}

fn faac_config() -> ControllerConfig {
    ControllerConfig::new(
        "faac",
        Some(standin(0.5, 5.5, 1000.0)),
        Some(standin(2.5, 5.5, 1000.0)),
        Some(standin(0.05, 5e6, 2e-3)),
        Mechanisms { tank: true, recovery: true, stiffness_adaptation: false },
        &|_| None,
        &lookup,
    )
    .expect("shipped values are valid")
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
