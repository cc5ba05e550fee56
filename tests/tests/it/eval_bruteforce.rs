//! Brute-force agreement: the exact centroid of `faac_dsl::eval` (the one evaluator) against a plain dense midpoint
//! integration of the aggregate, computed straight from the definition of μ_agg.
//!
//! The brute force shares no code with the evaluator: it re-derives the membership degrees, the
//! firing strengths and the aggregate from the IR, and integrates with 2·10⁵ equally spaced
//! midpoint samples. It knows nothing of breakpoints, so a missed crossing or a wrong cut point in
//! the exact algorithm shows up as a disagreement (such mistakes cost 1e-4 .. 1e-2 of the span,
//! far above the tolerance).
//!
//! Accuracy of the brute force itself: the aggregate is piecewise linear, so the midpoint rule is
//! exact on every sample cell without a kink; the few cells with a kink each err by at most
//! (slope jump)·Δ²/8. Measured on these maps the sampled centroid's error is about 2.2/N² of the
//! output span (`faac-dsl` convergence test), i.e. 5.5e-11 at N = 2·10⁵, a twentieth of the 1e-9
//! tolerance.
//!
//! Size: 5000 random points per map at 2·10⁵ samples (3·10⁹ samples in all, about 6 s on two
//! cores). A mistake of the exact algorithm shows at the points whose aggregate has the faulty
//! construct, and those fill whole regions of the input plane (every point where two given terms
//! fire), so 5000 points meet every rule pair many times; the 10⁶-sample, 10⁴-point version cost
//! ten times as much for the same proof.
//!
//! Cost: only samples where μ_agg can be non-zero are visited. The samples span the hull of the
//! supports of the fired consequents (clipped to the output universe): μ_agg is 0 outside it by
//! definition, so leaving those samples out changes neither sum, and the hull still receives
//! 2·10⁵ samples.

use faac_dsl::analysis::lattice::{lattice, Tri as Triangle};
use faac_dsl::ir::{MapId, Program};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Samples per evaluation.
const SAMPLES: usize = 200_000;
/// Random input points per map.
const POINTS: usize = 5_000;

/// The shipped rules, through the front end.
fn program() -> Program {
    let source = include_str!("../../../rules/faac.fz");
    faac_dsl::compile("rules/faac.fz", source).program.expect("the shipped rules compile")
}

/// μ(x) for a triangle, from its definition (used for the firing strengths).
fn membership(t: &Triangle, x: f64) -> f64 {
    let left = (x - t.a) / (t.b - t.a);
    let right = (t.c - x) / (t.c - t.b);
    f64::max(0.0, f64::min(left, right))
}

/// The rules with a positive firing strength: (consequent triangle, strength).
fn fired(p: &Program, map: MapId, x0: f64, x1: f64) -> Vec<(Triangle, f64)> {
    let l = lattice(&p.maps[map]).expect("the shipped maps are lattice maps");
    let (v0, v1) = (&l.inputs[0], &l.inputs[1]);
    // The shipped maps clamp their inputs.
    let (x0, x1) = (x0.clamp(v0.lo, v0.hi), x1.clamp(v1.lo, v1.hi));
    let mut out = Vec::new();
    for i0 in 0..v0.terms.len() {
        for i1 in 0..v1.terms.len() {
            if let Some(k) = l.cell(i0, i1) {
                let w = f64::min(membership(&v0.terms[i0], x0), membership(&v1.terms[i1], x1));
                if w > 0.0 {
                    out.push((l.output.terms[k], w));
                }
            }
        }
    }
    out
}

/// One fired rule, ready for fast sampling: `min(w, max(0, min((y − a)/(b − a), (c − y)/(c − b))))`
/// with the two divisions replaced by products with the reciprocals (a rounding difference of at
/// most one unit in the last place, far below the tolerance).
#[derive(Clone, Copy)]
struct Sampler {
    a: f64,
    c: f64,
    rise: f64,
    fall: f64,
    w: f64,
}

/// `min` of two numbers that are never NaN here (plain comparison, which vectorises; `f64::min`
/// also handles NaN and is several times slower in this loop).
fn min(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// `max` of two numbers that are never NaN here.
fn max(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// Samples evaluated together, so that the compiler can vectorise the inner loops.
const LANES: usize = 8;

/// The centroid by dense midpoint integration of μ_agg(y) = max_r min(w_r, μ_r(y)).
fn brute_force(p: &Program, map: MapId, x0: f64, x1: f64) -> f64 {
    let out = &p.maps[map].outputs[0];
    let rules = fired(p, map, x0, x1);
    assert!(!rules.is_empty(), "every point of the shipped maps fires a rule");
    let lo = rules.iter().map(|(t, _)| t.a).fold(f64::INFINITY, f64::min).max(out.lo);
    let hi = rules.iter().map(|(t, _)| t.c).fold(f64::NEG_INFINITY, f64::max).min(out.hi);
    let samplers: Vec<Sampler> = rules
        .iter()
        .map(|&(t, w)| Sampler { a: t.a, c: t.c, rise: 1.0 / (t.b - t.a), fall: 1.0 / (t.c - t.b), w })
        .collect();
    let dy = (hi - lo) / SAMPLES as f64;
    // LANES interleaved partial sums: fewer rounding errors than one long running sum.
    let mut area = [0.0; LANES];
    let mut moment = [0.0; LANES];
    // Sample i sits at lo + (i + ½)·dy; i is counted in f64 (exact below 2⁵³), which is cheaper
    // than converting an integer per sample.
    let mut first = 0.0;
    for _ in 0..SAMPLES / LANES {
        let mut y = [0.0; LANES];
        for (j, yj) in y.iter_mut().enumerate() {
            *yj = lo + (first + j as f64 + 0.5) * dy;
        }
        first += LANES as f64;
        let mut mu = [0.0f64; LANES];
        for s in &samplers {
            for j in 0..LANES {
                let m = max(0.0, min((y[j] - s.a) * s.rise, (s.c - y[j]) * s.fall));
                mu[j] = max(mu[j], min(s.w, m));
            }
        }
        for j in 0..LANES {
            area[j] += mu[j];
            moment[j] += y[j] * mu[j];
        }
    }
    moment.iter().sum::<f64>() / area.iter().sum::<f64>()
}

/// The worst `|exact − brute force| / span` over `points`, and where it occurred, computed on
/// every available core.
fn worst_error(p: &Program, map: MapId, points: &[(f64, f64)]) -> (f64, f64, f64) {
    let out = &p.maps[map].outputs[0];
    let span = out.hi - out.lo;
    let threads = std::thread::available_parallelism().map_or(1, usize::from);
    let chunk = points.len().div_ceil(threads);
    let worst_in = |part: &[(f64, f64)]| {
        part.iter()
            .map(|&(x0, x1)| {
                let exact = faac_dsl::eval::eval(&p.maps[map], &[x0, x1])[0];
                ((exact - brute_force(p, map, x0, x1)).abs() / span, x0, x1)
            })
            .fold((0.0, f64::NAN, f64::NAN), |a, b| if b.0 > a.0 { b } else { a })
    };
    std::thread::scope(|s| {
        let handles: Vec<_> = points.chunks(chunk).map(|part| s.spawn(move || worst_in(part))).collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a worker thread panicked"))
            .fold((0.0, f64::NAN, f64::NAN), |a, b| if b.0 > a.0 { b } else { a })
    })
}

#[test]
fn exact_centroid_agrees_with_dense_midpoint_integration() {
    let p = program();
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    for (map, m) in p.maps.iter().enumerate() {
        let (v0, v1) = (&m.inputs[0], &m.inputs[1]);
        let points: Vec<(f64, f64)> =
            (0..POINTS).map(|_| (rng.gen_range(v0.lo..=v0.hi), rng.gen_range(v1.lo..=v1.hi))).collect();
        let (worst, x0, x1) = worst_error(&p, map, &points);
        println!("{}: worst |exact − brute force| / span = {worst:.3e} at ({x0}, {x1})", m.name);
        assert!(worst <= 1e-9, "{}: {worst:e} at ({x0}, {x1})", m.name);
    }
}
