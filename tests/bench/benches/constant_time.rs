//! Constant time, measured side by side: for every shipped map compiled in the exact mode, the
//! three input classes of `maps.rs` (corners, peaks, random; 16 points each) are timed in
//! round-robin, one block of evaluations per class per round, so that the machine's drift and
//! noise bursts fall on all classes alike. Prints, per map, the median ns per evaluation of each
//! class over the rounds and the spread max/min − 1 of those medians.
//!
//! `cargo bench -p faac-tests --bench constant_time`
//!
//! (The criterion benchmarks in `maps.rs` measure the classes one after the other; on this shared
//! machine their medians can differ by more than the code does.)

use std::hint::black_box;
use std::time::Instant;

use faac_tests::probes::bench_classes;
use faac_tests::{exact, shipped_program};

/// Rounds of the round-robin.
const ROUNDS: usize = 101;
/// Evaluations of one class's 16 points per block.
const REPEATS: usize = 2000;

fn block(f: fn(f64, f64) -> f64, points: &[(f64, f64)]) -> f64 {
    let start = Instant::now();
    for _ in 0..REPEATS {
        for &(x0, x1) in points {
            black_box(f(black_box(x0), black_box(x1)));
        }
    }
    #[allow(clippy::cast_precision_loss, reason = "small counts")]
    let evaluations = (REPEATS * points.len()) as f64;
    start.elapsed().as_secs_f64() * 1e9 / evaluations
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` passes nothing: run one short round.
    let rounds = if std::env::args().any(|a| a == "--bench") { ROUNDS } else { 1 };
    let program = shipped_program();
    println!("map    corners  peaks  random (median ns/evaluation over {rounds} interleaved rounds)  spread");
    for (id, m) in program.maps.iter().enumerate() {
        let (v0, v1) = (&m.inputs[0], &m.inputs[1]);
        let classes = bench_classes(v0, v1);
        let f = exact::faac::MAPS[id].eval;
        assert_eq!(exact::faac::MAPS[id].name, m.name);
        let mut times: [Vec<f64>; 3] = Default::default();
        for round in 0..rounds {
            // Rotate the order too, so that no class always runs first in a round.
            for k in 0..3 {
                let c = (round + k) % 3;
                times[c].push(block(f, &classes[c].1));
            }
        }
        let medians = times.map(median);
        let (lo, hi) = medians.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &t| (lo.min(t), hi.max(t)));
        println!(
            "{:<6} {:7.2} {:6.2} {:7.2}  {:5.1} %",
            m.name,
            medians[0],
            medians[1],
            medians[2],
            (hi / lo - 1.0) * 100.0
        );
    }
}
