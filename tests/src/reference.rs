//! A straightforward, loop-and-branch evaluation of the contract's map semantics, independent of
//! the code generator: the oracle of the equivalence tests until `faac_dsl::eval` lands.
//!
//! The exact centroid collects EVERY candidate breakpoint of the aggregate on the output universe
//! (term vertices, cut points, pairwise crossings of all lines and levels), sorts them and
//! integrates the piecewise-linear aggregate strip by strip.

use faac_dsl::ir::{Defuzz, OutOfRange, Program, Triangle};

fn mu(t: &Triangle, x: f64) -> f64 {
    ((x - t.a) / (t.b - t.a)).min((t.c - x) / (t.c - t.b)).max(0.0)
}

/// Output of map `map` at `(x0, x1)` (signature order) with defuzzifier `defuzz`.
pub fn eval_with(p: &Program, map: usize, defuzz: Defuzz, x0: f64, x1: f64) -> f64 {
    let m = &p.maps[map];
    if x0.is_nan() || x1.is_nan() {
        return f64::NAN;
    }
    let n = p.scale.len();
    let v0 = &p.variables[m.inputs[0]];
    let v1 = &p.variables[m.inputs[1]];
    let out = &p.variables[m.output];
    let (x0, x1) = match m.out_of_range {
        OutOfRange::Clamp => (x0.max(v0.lo).min(v0.hi), x1.max(v1.lo).min(v1.hi)),
        OutOfRange::Extend => (x0, x1),
    };
    let mut w = vec![0.0f64; n];
    for i0 in 0..n {
        for i1 in 0..n {
            if let Some(k) = m.rules[i0 * n + i1] {
                w[k] = w[k].max(mu(&v0.terms[i0], x0).min(mu(&v1.terms[i1], x1)));
            }
        }
    }
    let agg = |y: f64| (0..n).map(|k| w[k].min(mu(&out.terms[k], y))).fold(0.0, f64::max);
    let (num, den) = match defuzz {
        Defuzz::Exact => {
            let mut pts = vec![out.lo, out.hi];
            // Lines of every term piece: rising and falling, and levels w_k.
            let mut lines: Vec<(f64, f64)> = Vec::new();
            for (k, t) in out.terms.iter().enumerate() {
                pts.extend([t.a, t.b, t.c]);
                lines.push((1.0 / (t.b - t.a), -t.a / (t.b - t.a)));
                lines.push((-1.0 / (t.c - t.b), t.c / (t.c - t.b)));
                lines.push((0.0, w[k]));
            }
            lines.push((0.0, 0.0));
            for i in 0..lines.len() {
                for j in i + 1..lines.len() {
                    let ((s1, q1), (s2, q2)) = (lines[i], lines[j]);
                    if s1 != s2 {
                        pts.push((q2 - q1) / (s1 - s2));
                    }
                }
            }
            let mut pts: Vec<f64> = pts.into_iter().filter(|y| *y >= out.lo && *y <= out.hi).collect();
            pts.sort_by(f64::total_cmp);
            let (mut num, mut den) = (0.0, 0.0);
            for s in pts.windows(2) {
                let (y0, y1) = (s[0], s[1]);
                let (g0, g1) = (agg(y0), agg(y1));
                den += (y1 - y0) * (g0 + g1) / 2.0;
                num += (y1 - y0) * (y0 * (2.0 * g0 + g1) + y1 * (g0 + 2.0 * g1)) / 6.0;
            }
            (num, den)
        }
        Defuzz::Samples(count) => {
            let step = (out.hi - out.lo) / (count - 1) as f64;
            (0..count)
                .map(|i| out.lo + i as f64 * step)
                .fold((0.0, 0.0), |(a, b), y| (a + y * agg(y), b + agg(y)))
        }
        Defuzz::Midpoint(count) => {
            let step = (out.hi - out.lo) / count as f64;
            (0..count)
                .map(|i| out.lo + (i as f64 + 0.5) * step)
                .fold((0.0, 0.0), |(a, b), y| (a + y * agg(y), b + agg(y)))
        }
    };
    if den == 0.0 {
        m.default.unwrap_or((out.lo + out.hi) / 2.0)
    } else {
        num / den
    }
}
