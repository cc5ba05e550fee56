//! Probe points for comparing two implementations of a map: a regular grid, the universe edges,
//! out-of-range values (beyond both ends, ±∞), every term's vertices and the crossings of every
//! pair of term slopes, and seeded random points.

use faac_dsl::ir::{Input, Shape};
use rand::{Rng, SeedableRng};

/// The triangles `(a, b, c)` of an input's triangle terms.
fn triangles(v: &Input) -> Vec<(f64, f64, f64)> {
    v.terms
        .iter()
        .filter_map(|t| match t.shape {
            Shape::Triangle { a, b, c } => Some((a, b, c)),
            _ => None,
        })
        .collect()
}

/// Special abscissae of one input: edges, beyond both ends, ±∞, term vertices, pairwise crossings
/// of term slopes inside the universe, and the universe midpoint.
pub fn special(v: &Input) -> Vec<f64> {
    let span = v.hi - v.lo;
    let mut out =
        vec![v.lo, v.hi, v.lo - 0.5 * span, v.hi + 0.5 * span, v.lo - 1e-9 * span, v.hi + 1e-9 * span];
    out.extend([f64::INFINITY, f64::NEG_INFINITY, f64::MAX, f64::MIN, 0.5 * (v.lo + v.hi)]);
    let mut lines = Vec::new();
    for (a, b, c) in triangles(v) {
        out.extend([a, b, c]);
        lines.push((1.0 / (b - a), -a / (b - a)));
        lines.push((-1.0 / (c - b), c / (c - b)));
    }
    for i in 0..lines.len() {
        for j in i + 1..lines.len() {
            let ((s1, q1), (s2, q2)) = (lines[i], lines[j]);
            if s1 != s2 {
                let y = (q2 - q1) / (s1 - s2);
                if y > v.lo - span && y < v.hi + span {
                    out.push(y);
                }
            }
        }
    }
    out
}

/// Every probe point for a map with inputs `v0`, `v1`: `grid × grid` regular points, all pairs
/// of special abscissae, each special abscissa against 20 random partners, and `random` seeded
/// random points over the universes widened by 10 % on each side.
pub fn points(v0: &Input, v1: &Input, grid: usize, random: usize, seed: u64) -> Vec<(f64, f64)> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let at = |v: &Input, i: usize| v.lo + (v.hi - v.lo) * i as f64 / (grid - 1) as f64;
    let mut out = Vec::new();
    for i in 0..grid {
        for j in 0..grid {
            out.push((at(v0, i), at(v1, j)));
        }
    }
    let (s0, s1) = (special(v0), special(v1));
    for &a in &s0 {
        for &b in &s1 {
            out.push((a, b));
        }
    }
    let mut draw = |v: &Input| {
        let span = v.hi - v.lo;
        rng.gen_range(v.lo - 0.1 * span..=v.hi + 0.1 * span)
    };
    for &a in &s0 {
        for _ in 0..20 {
            let b = draw(v1);
            out.push((a, b));
        }
    }
    for &b in &s1 {
        for _ in 0..20 {
            let a = draw(v0);
            out.push((a, b));
        }
    }
    for _ in 0..random {
        let a = draw(v0);
        let b = draw(v1);
        out.push((a, b));
    }
    out.extend([(f64::NAN, v1.lo), (v0.lo, f64::NAN), (f64::NAN, f64::NAN)]);
    out
}

/// Points per benchmark input class.
pub const CLASS_POINTS: usize = 16;

/// The three input classes of the map benchmarks, [`CLASS_POINTS`] points each: universe
/// corners and points 1 beyond them (clamped), pairs of term peaks, seeded uniform interior
/// points. Similar timings across classes show constant time.
pub fn bench_classes(v0: &Input, v1: &Input) -> [(&'static str, Vec<(f64, f64)>); 3] {
    let corners: Vec<(f64, f64)> = [v0.lo, v0.hi, v0.lo - 1.0, v0.hi + 1.0]
        .iter()
        .flat_map(|&a| [v1.lo, v1.hi, v1.lo - 1.0, v1.hi + 1.0].map(|b| (a, b)))
        .collect();
    let (t0, t1) = (triangles(v0), triangles(v1));
    let peaks: Vec<(f64, f64)> =
        t0.iter().flat_map(|t| t1.iter().map(move |u| (t.1, u.1))).take(CLASS_POINTS).collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let random: Vec<(f64, f64)> =
        (0..CLASS_POINTS).map(|_| (rng.gen_range(v0.lo..v0.hi), rng.gen_range(v1.lo..v1.hi))).collect();
    [("corners", corners), ("peaks", peaks), ("random", random)]
}
