//! Memberships and Tsukamoto values of every [`Shape`] as [`E`] expressions in `x`: the
//! evaluator's definitions (`crate::eval::terms`), written once more as expressions that the
//! generator both evaluates (tables) and emits. The `T*` comparisons are the system's
//! (tolerant or exact, resolved when evaluated or emitted).

use super::expr::*;
use crate::analysis::compare::Cmp as Semantic;
use crate::ir::{Shape, Term};

fn tlt(a: E, b: E) -> B {
    cmp(Cmp::TLt, a, b)
}
fn tgt(a: E, b: E) -> B {
    cmp(Cmp::TGt, a, b)
}
fn tle(a: E, b: E) -> B {
    cmp(Cmp::TLe, a, b)
}
fn tge(a: E, b: E) -> B {
    cmp(Cmp::TGe, a, b)
}
fn teq(a: E, b: E) -> B {
    cmp(Cmp::TEq, a, b)
}
fn sq(a: E) -> E {
    mul(a.clone(), a)
}
fn recip_logistic(k: f64, c0: f64) -> E {
    // 1 / (1 + exp(-k (x - c)))
    div(c(1.0), add(c(1.0), call(Fun::Exp, mul(c(-k), sub(x(), c(c0))))))
}
fn sshape(s: f64, e: f64) -> E {
    let mid = (s + e) / 2.0;
    let w = e - s;
    sel(
        tle(x(), c(s)),
        c(0.0),
        sel(
            tle(x(), c(mid)),
            mul(c(2.0), sq(div(sub(x(), c(s)), c(w)))),
            sel(tlt(x(), c(e)), sub(c(1.0), mul(c(2.0), sq(div(sub(x(), c(e)), c(w))))), c(1.0)),
        ),
    )
}
fn zshape(s: f64, e: f64) -> E {
    let mid = (s + e) / 2.0;
    let w = e - s;
    sel(
        tle(x(), c(s)),
        c(1.0),
        sel(
            tle(x(), c(mid)),
            sub(c(1.0), mul(c(2.0), sq(div(sub(x(), c(s)), c(w))))),
            sel(tlt(x(), c(e)), mul(c(2.0), sq(div(sub(x(), c(e)), c(w)))), c(0.0)),
        ),
    )
}

/// `μ(x)` of a term (height included; NaN for NaN `x` on every shaped term). `n_inputs` is the
/// number of the system's inputs (for `Linear`).
pub fn membership(term: &Term, n_inputs: usize, sem: Semantic) -> E {
    let h = term.height;
    let shaped = |v: E| sel(is_nan(x()), c(f64::NAN), mul(c(h), v));
    match &term.shape {
        Shape::Triangle { a, b, c: cc } => shaped(triangle(*a, *b, *cc)),
        Shape::Trapezoid { a, b, c: cc, d } => shaped(trapezoid(*a, *b, *cc, *d)),
        Shape::Rectangle { start, end } => shaped(truth(and(tle(c(*start), x()), tle(x(), c(*end))))),
        Shape::Gaussian { mean, sd } => shaped(gauss(*mean, *sd)),
        Shape::GaussianProduct { mean_a, sd_a, mean_b, sd_b } => {
            let a = sel(tlt(x(), c(*mean_a)), gauss(*mean_a, *sd_a), c(1.0));
            let b = sel(tgt(x(), c(*mean_b)), gauss(*mean_b, *sd_b), c(1.0));
            shaped(mul(a, b))
        }
        Shape::Bell { center, width, slope } => shaped(div(
            c(1.0),
            add(c(1.0), pow(call(Fun::Abs, div(sub(x(), c(*center)), c(*width))), c(2.0 * slope))),
        )),
        Shape::Sigmoid { inflection, slope } => shaped(recip_logistic(*slope, *inflection)),
        Shape::SigmoidDifference { left, rising, falling, right } => {
            shaped(call(Fun::Abs, sub(recip_logistic(*rising, *left), recip_logistic(*falling, *right))))
        }
        Shape::SigmoidProduct { left, rising, falling, right } => {
            shaped(mul(recip_logistic(*rising, *left), recip_logistic(*falling, *right)))
        }
        Shape::ZShape { start, end } => shaped(zshape(*start, *end)),
        Shape::SShape { start, end } => shaped(sshape(*start, *end)),
        Shape::PiShape { bottom_left, top_left, top_right, bottom_right } => {
            shaped(mul(sshape(*bottom_left, *top_left), zshape(*top_right, *bottom_right)))
        }
        Shape::Ramp { start, end } => shaped(ramp(*start, *end, sem)),
        Shape::Cosine { center, width } => shaped(cosine(*center, *width)),
        Shape::Spike { center, width } => {
            shaped(call(Fun::Exp, neg(call(Fun::Abs, mul(c(10.0 / width), sub(x(), c(*center)))))))
        }
        Shape::Concave { inflection, end } => {
            let (i, e) = (*inflection, *end);
            if i <= e {
                shaped(sel(tlt(x(), c(e)), div(c(e - i), sub(c(2.0 * e - i), x())), c(1.0)))
            } else {
                shaped(sel(tgt(x(), c(e)), div(c(i - e), add(c(i - 2.0 * e), x())), c(1.0)))
            }
        }
        Shape::Binary { start, direction } => {
            let (s, d) = (*start, *direction);
            if d > s {
                shaped(truth(tge(x(), c(s))))
            } else if d < s {
                shaped(truth(tle(x(), c(s))))
            } else {
                shaped(c(0.0))
            }
        }
        Shape::SemiEllipse { start, end } => shaped(semi_ellipse(*start, *end)),
        Shape::Arc { start, end } => shaped(arc(*start, *end)),
        Shape::Discrete { points } if points.is_empty() => c(f64::NAN),
        Shape::Discrete { points } => shaped(discrete(points)),
        Shape::Constant { value } => c(*value),
        Shape::Linear { coefficients } => linear(coefficients, n_inputs),
        Shape::Function { formula } => from_formula(&formula.expr),
    }
}

fn triangle(a: f64, b: f64, cc: f64) -> E {
    let left = if a == f64::NEG_INFINITY { c(1.0) } else { div(sub(x(), c(a)), c(b - a)) };
    let right = if cc == f64::INFINITY { c(1.0) } else { div(sub(c(cc), x()), c(cc - b)) };
    sel(
        or(tlt(x(), c(a)), tgt(x(), c(cc))),
        c(0.0),
        sel(teq(x(), c(b)), c(1.0), sel(tlt(x(), c(b)), left, right)),
    )
}

fn trapezoid(a: f64, b: f64, cc: f64, d: f64) -> E {
    let left = if a == f64::NEG_INFINITY { c(1.0) } else { fmin(c(1.0), div(sub(x(), c(a)), c(b - a))) };
    let right = if d == f64::INFINITY { c(1.0) } else { div(sub(c(d), x()), c(d - cc)) };
    let beyond = if d == f64::INFINITY { c(1.0) } else { c(0.0) };
    sel(
        or(tlt(x(), c(a)), tgt(x(), c(d))),
        c(0.0),
        sel(tlt(x(), c(b)), left, sel(tle(x(), c(cc)), c(1.0), sel(tlt(x(), c(d)), right, beyond))),
    )
}

fn ramp(s: f64, e: f64, sem: Semantic) -> E {
    if sem.eq(s, e) {
        c(0.0)
    } else if sem.lt(s, e) {
        sel(tle(x(), c(s)), c(0.0), sel(tge(x(), c(e)), c(1.0), div(sub(x(), c(s)), c(e - s))))
    } else {
        sel(tge(x(), c(s)), c(0.0), sel(tle(x(), c(e)), c(1.0), div(sub(c(s), x()), c(s - e))))
    }
}

fn cosine(cc: f64, w: f64) -> E {
    let pi = 4.0 * 1f64.atan();
    sel(
        or(tlt(x(), c(cc - 0.5 * w)), tgt(x(), c(cc + 0.5 * w))),
        c(0.0),
        mul(c(0.5), add(c(1.0), call(Fun::Cos, mul(c(2.0 * pi / w), sub(x(), c(cc)))))),
    )
}

fn semi_ellipse(start: f64, end: f64) -> E {
    let (s, e) = (start.min(end), start.max(end));
    let r = (e - s) / 2.0;
    let m = s + r;
    let on = and(cmp(Cmp::Ge, x(), c(s)), cmp(Cmp::Le, x(), c(e)));
    let v = div(call(Fun::Sqrt, sub(c(r * r), sq(sub(x(), c(m))))), c(r));
    sel(on, v, c(0.0))
}

fn arc(s: f64, e: f64) -> E {
    let r = e - s;
    let m = s + r;
    let (on, beyond) = if s > e {
        (and(cmp(Cmp::Le, c(m), x()), cmp(Cmp::Le, x(), c(s))), cmp(Cmp::Lt, x(), c(e)))
    } else if s < e {
        (and(cmp(Cmp::Le, c(s), x()), cmp(Cmp::Le, x(), c(m))), cmp(Cmp::Gt, x(), c(e)))
    } else {
        (B::Lit(false), B::Lit(false))
    };
    let v = div(call(Fun::Sqrt, sub(c(r * r), sq(sub(x(), c(m))))), c(r.abs()));
    sel(on, v, sel(beyond, c(1.0), c(0.0)))
}

/// Piecewise-linear through `points` (non-empty), held flat beyond its ends.
fn discrete(points: &[(f64, f64)]) -> E {
    let n = points.len();
    let (x1, y1) = points[0];
    let (xn, yn) = points[n - 1];
    // The lowest segment whose upper end is above x.
    let mut v = c(yn);
    for k in (0..n - 1).rev() {
        let (xa, ya) = points[k];
        let (xb, yb) = points[k + 1];
        let interp = add(mul(c((yb - ya) / (xb - xa)), sub(x(), c(xa))), c(ya));
        v = sel(cmp(Cmp::Lt, x(), c(xb)), interp, v);
    }
    for &(xk, yk) in points.iter().rev() {
        v = sel(teq(x(), c(xk)), c(yk), v);
    }
    sel(tle(x(), c(x1)), c(y1), sel(tge(x(), c(xn)), c(yn), v))
}

/// Takagi–Sugeno `Linear`: `Σ kᵢ·inᵢ`, plus the constant when one more coefficient is given.
fn linear(coefficients: &[f64], n_inputs: usize) -> E {
    let mut v = c(0.0);
    for (i, k) in coefficients.iter().take(n_inputs).enumerate() {
        v = add(v, mul(c(*k), E::In(i)));
    }
    if coefficients.len() > n_inputs {
        v = add(v, c(*coefficients.last().unwrap_or(&0.0)));
    }
    v
}

fn gauss(mean: f64, sd: f64) -> E {
    call(Fun::Exp, div(mul(neg(sub(x(), c(mean))), sub(x(), c(mean))), c(2.0 * sd * sd)))
}

/// The Tsukamoto value `z(w)` at degree `x` over the output range `[lo, hi]`, as fuzzylite 6.0
/// computes it (`crate::eval::terms::tsukamoto`): Ramp `start + (end − start)·w`; Sigmoid the
/// range's end at `w ≈ 1` or `w ≈ 0`, else `inflection + ln(1/w − 1)/−slope`; SShape / ZShape the
/// candidate whose membership is closer to `w`; Concave `(i − e)/μ(w) + 2e − i`; any other term
/// its membership at `w`.
pub fn tsukamoto(term: &Term, n_inputs: usize, lo: f64, hi: f64, sem: Semantic) -> E {
    let w = x;
    let mu = membership(term, n_inputs, sem);
    let closer = |a: E, b: E| {
        let (ma, mb) = (mu.subst_x(&a), mu.subst_x(&b));
        let da = call(Fun::Abs, sub(w(), ma));
        let db = call(Fun::Abs, sub(w(), mb));
        sel(cmp(Cmp::Lt, da, db), a, b)
    };
    match &term.shape {
        Shape::Ramp { start, end } => {
            add(mul(div(c(end - start), c(1.0 - 0.0)), sub(w(), c(0.0))), c(*start))
        }
        Shape::Sigmoid { inflection, slope } => {
            let rising = sem.ge(*slope, 0.0);
            let (at_one, at_zero) = if rising { (hi, lo) } else { (lo, hi) };
            let inner = add(c(*inflection), div(call(Fun::Ln, sub(div(c(1.0), w()), c(1.0))), c(-slope)));
            sel(cmp(Cmp::TEq, w(), c(1.0)), c(at_one), sel(cmp(Cmp::TEq, w(), c(0.0)), c(at_zero), inner))
        }
        Shape::SShape { start, end } => {
            let d = end - start;
            let a = add(c(*start), call(Fun::Sqrt, mul(mul(mul(c(0.5), w()), c(d)), c(d))));
            let b = add(c(*end), call(Fun::Sqrt, mul(mul(mul(c(-0.5), sub(w(), c(1.0))), c(d)), c(d))));
            closer(a, b)
        }
        Shape::ZShape { start, end } => {
            let d = end - start;
            let a = add(c(*start), call(Fun::Sqrt, mul(mul(mul(c(-0.5), sub(w(), c(1.0))), c(d)), c(d))));
            let b = add(c(*end), call(Fun::Sqrt, mul(mul(mul(c(0.5), w()), c(d)), c(d))));
            closer(a, b)
        }
        Shape::Concave { inflection, end } => {
            let (i, e) = (*inflection, *end);
            sub(add(div(c(i - e), mu), c(2.0 * e)), c(i))
        }
        _ => mu,
    }
}

/// Piecewise-linear pieces of a term for the exact integral: breakpoints `(x, y)` of μ (height
/// included, fuzzylite's ε-snapping ignored), or `None` if the shape is not piecewise linear.
/// Beyond the first and last points μ is constant (the first and last `y`).
pub fn polyline(term: &Term) -> Option<Vec<(f64, f64)>> {
    let h = term.height;
    let pts = match &term.shape {
        Shape::Triangle { a, b, c } if a.is_finite() && c.is_finite() => {
            vec![(*a, 0.0), (*b, h), (*c, 0.0)]
        }
        Shape::Trapezoid { a, b, c, d } if a.is_finite() && d.is_finite() => {
            vec![(*a, 0.0), (*b, h), (*c, h), (*d, 0.0)]
        }
        Shape::Ramp { start, end } if start < end => vec![(*start, 0.0), (*end, h)],
        Shape::Ramp { start, end } if start > end => vec![(*end, h), (*start, 0.0)],
        Shape::Discrete { points } if !points.is_empty() => {
            points.iter().map(|&(px, py)| (px, h * py)).collect()
        }
        _ => return None,
    };
    Some(pts)
}
