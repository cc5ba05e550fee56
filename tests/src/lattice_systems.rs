//! Seeded random systems that the lattice kernel accepts, as `.fz` source: the cases of the
//! kernel-selection property (`tests/tests/it/kernel_selection.rs`). Shared by `build.rs`, which
//! compiles each through both kernels, and the test, which compiles the same text for the
//! evaluator, so that the three see one system.
//!
//! Each system has two inputs of 2–5 triangle terms and one output of 2–5: half the variables a
//! partition (each peak the feet of its neighbours, the two ends reaching past the universe), half
//! free triangles (random feet and peak, overlapping anyhow), so both of the lattice kernel's
//! forms (the uniform-partition one and the general breakpoint one) are drawn; every cell of the
//! rule matrix has a consequent with probability 4/5, the others none (the default); the centroid
//! is exact in 3 of 4 systems, else sampled (`samples 101` or `midpoint 100`).

/// How many systems the property draws.
pub const COUNT: usize = 12;

/// A small deterministic generator (SplitMix64): the cases must be the same in `build.rs` and in
/// the test, with no dependency of the build script.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `lo..=hi`.
    fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next() % (hi - lo + 1) as u64) as usize
    }
}

/// A number as `.fz` reads it back exactly.
fn num(v: f64) -> String {
    format!("{v:?}")
}

/// `n` triangle terms `(a, b, c)` over `[lo, hi]`: a partition or free triangles, each with
/// `a < b < c`, every one meeting the universe.
fn terms(rng: &mut Rng, lo: f64, hi: f64, n: usize) -> Vec<(f64, f64, f64)> {
    let span = hi - lo;
    if rng.unit() < 0.5 {
        let mut peaks: Vec<f64> =
            (0..n).map(|i| lo + span * (i as f64 + 0.2 + 0.6 * rng.unit()) / n as f64).collect();
        peaks.sort_by(f64::total_cmp);
        (0..n)
            .map(|k| {
                let a = if k == 0 { lo - 0.1 * span } else { peaks[k - 1] };
                let c = if k + 1 == n { hi + 0.1 * span } else { peaks[k + 1] };
                (a, peaks[k], c)
            })
            .collect()
    } else {
        (0..n)
            .map(|_| {
                let b = lo + span * (0.05 + 0.9 * rng.unit());
                let a = b - span * (0.02 + 0.5 * rng.unit());
                let c = b + span * (0.02 + 0.5 * rng.unit());
                (a, b, c)
            })
            .collect()
    }
}

/// One variable's declaration with terms `t0, t1, …`.
fn variable(kind: &str, name: &str, lo: f64, hi: f64, tris: &[(f64, f64, f64)]) -> String {
    let body: Vec<String> = tris
        .iter()
        .enumerate()
        .map(|(k, (a, b, c))| format!("t{k} = ({}, {}, {})", num(*a), num(*b), num(*c)))
        .collect();
    format!("{kind} {name} in [{}, {}] {{ {} }}\n", num(lo), num(hi), body.join("  "))
}

/// The `.fz` source of case `i`; its one map is named `m{i}`.
pub fn source(i: usize) -> String {
    let mut rng = Rng(0x5eed_0000 + i as u64);
    let mut text = String::new();
    let (mut counts, mut mid) = (Vec::new(), 0.0);
    for (kind, name) in [("input", "x"), ("input", "y"), ("output", "z")] {
        let lo = -10.0 + 20.0 * rng.unit();
        let hi = lo + 0.5 + 30.0 * rng.unit();
        let n = rng.int(2, 5);
        text.push_str(&variable(kind, name, lo, hi, &terms(&mut rng, lo, hi, n)));
        counts.push(n);
        mid = 0.5 * (lo + hi);
    }
    let defuzz = match rng.int(0, 7) {
        0 => "samples 101",
        1 => "midpoint 100",
        _ => "exact",
    };
    text.push_str(&format!(
        "map m{i}(x, y) -> z {{\n  semantics exact\n  and min\n  implication min\n  aggregation max\n  \
         defuzzify centroid {defuzz}\n  outside clamp\n  default {}\n",
        num(mid)
    ));
    for a in 0..counts[0] {
        for b in 0..counts[1] {
            if rng.unit() < 0.8 {
                let k = rng.int(0, counts[2] - 1);
                text.push_str(&format!("  if x is t{a} and y is t{b} then z is t{k}\n"));
            }
        }
    }
    text.push_str("}\n");
    text
}
