//! Terms, norms and hedges (`shared/notes/fuzzy-general.md` §1–§3), under a system's
//! comparisons ([`Cmp`]): fuzzylite's tolerant ones or exact ones. Where fuzzylite 6.0 and 7.0
//! differ, 6.0 (Debian's package, the C++ this project can run) is followed: a Ramp with equal
//! ends is 0, and the Tsukamoto inverses are 6.0's ([`tsukamoto`]).

use crate::analysis::compare::Cmp;
use crate::analysis::formula;
use crate::ir::{Hedge, SNorm, Shape, TNorm, Term, VarRef};

/// min, NaN if either operand is NaN (fuzzylite 7's `Op::min`; 6.0 drops a NaN operand instead,
/// see docs/import.md).
pub fn nan_min(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

/// max, NaN if either operand is NaN.
pub fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// What a term reads besides its argument: the system's current input values (for `Linear`,
/// in declaration order), every variable's crisp value (for `Function`), and the comparisons.
pub struct Context<'a> {
    /// Current input values.
    pub inputs: &'a [f64],
    /// Every variable's current crisp value.
    pub vars: &'a dyn Fn(VarRef) -> f64,
    /// The system's comparisons.
    pub cmp: Cmp,
}

/// Membership degree of `term` at `x` (§1). Shaped terms and `Discrete` are multiplied by the
/// height and are NaN at `x = NaN`.
pub fn membership(term: &Term, x: f64, cx: &Context<'_>) -> f64 {
    match &term.shape {
        Shape::Constant { value } => *value,
        Shape::Linear { coefficients } => linear(coefficients, cx.inputs),
        Shape::Function { formula } => formula::value(&formula.expr, x, cx.vars, cx.cmp),
        _ if x.is_nan() => f64::NAN,
        shape => shaped(shape, term.height, x, cx.cmp),
    }
}

/// [`membership`] of `term` at every point of `xs`, into `out` (as many as `xs`): the same
/// value at each point, bit for bit. The shape is matched once for the whole slice, so the
/// evaluator's sampled defuzzifiers (1000 points per entry in fuzzylite's default) run a tight
/// loop for the common piecewise-linear shapes.
pub fn memberships(term: &Term, xs: &[f64], cx: &Context<'_>, out: &mut [f64]) {
    let (h, cmp) = (term.height, cx.cmp);
    match term.shape {
        Shape::Triangle { a, b, c } => {
            for (y, &x) in out.iter_mut().zip(xs) {
                *y = if x.is_nan() { f64::NAN } else { triangle(a, b, c, h, x, cmp) };
            }
        }
        Shape::Trapezoid { a, b, c, d } => {
            for (y, &x) in out.iter_mut().zip(xs) {
                *y = if x.is_nan() { f64::NAN } else { trapezoid(a, b, c, d, h, x, cmp) };
            }
        }
        Shape::Gaussian { mean, sd } => {
            for (y, &x) in out.iter_mut().zip(xs) {
                *y = if x.is_nan() { f64::NAN } else { h * gauss(mean, sd, x) };
            }
        }
        _ => {
            for (y, &x) in out.iter_mut().zip(xs) {
                *y = membership(term, x, cx);
            }
        }
    }
}

/// `Linear c1 … cn [c0]`: `Σ_{i < min(n, N)} c_i·v_i`, plus the last coefficient if `n > N`
/// (`N` inputs); missing coefficients count as 0 and extra middle ones are ignored.
pub fn linear(coefficients: &[f64], inputs: &[f64]) -> f64 {
    let mut sum = 0.0;
    for (c, v) in coefficients.iter().zip(inputs) {
        sum += c * v;
    }
    if coefficients.len() > inputs.len() {
        if let Some(c0) = coefficients.last() {
            sum += c0;
        }
    }
    sum
}

/// A shaped term or `Discrete` at a non-NaN `x`, times the height `h`, with fuzzylite's order
/// of operations (`h·(x − a)/(b − a)` is `(h·(x − a))/(b − a)`).
fn shaped(shape: &Shape, h: f64, x: f64, cmp: Cmp) -> f64 {
    let on = |b: bool| if b { 1.0 } else { 0.0 };
    match *shape {
        Shape::Triangle { a, b, c } => triangle(a, b, c, h, x, cmp),
        Shape::Trapezoid { a, b, c, d } => trapezoid(a, b, c, d, h, x, cmp),
        Shape::Rectangle { start, end } => h * on(cmp.le(start, x) && cmp.le(x, end)),
        Shape::Gaussian { mean, sd } => h * gauss(mean, sd, x),
        Shape::GaussianProduct { mean_a, sd_a, mean_b, sd_b } => {
            let a = if cmp.lt(x, mean_a) { gauss(mean_a, sd_a, x) } else { 1.0 };
            let b = if cmp.gt(x, mean_b) { gauss(mean_b, sd_b, x) } else { 1.0 };
            h * a * b
        }
        Shape::Bell { center, width, slope } => {
            h * (1.0 / (1.0 + ((x - center) / width).abs().powf(2.0 * slope)))
        }
        Shape::Sigmoid { inflection, slope } => h * sigmoid(slope, inflection, x),
        Shape::SigmoidDifference { left, rising, falling, right } => {
            h * (sigmoid(rising, left, x) - sigmoid(falling, right, x)).abs()
        }
        Shape::SigmoidProduct { left, rising, falling, right } => {
            h * (sigmoid(rising, left, x) * sigmoid(falling, right, x))
        }
        Shape::ZShape { start, end } => h * z_shape(start, end, x, cmp),
        Shape::SShape { start, end } => h * s_shape(start, end, x, cmp),
        Shape::PiShape { bottom_left, top_left, top_right, bottom_right } => {
            h * (s_shape(bottom_left, top_left, x, cmp) * z_shape(top_right, bottom_right, x, cmp))
        }
        Shape::Ramp { start, end } => ramp(start, end, h, x, cmp),
        Shape::Cosine { center, width } => {
            if cmp.lt(x, center - 0.5 * width) || cmp.gt(x, center + 0.5 * width) {
                h * 0.0
            } else {
                let pi = 4.0 * 1.0f64.atan();
                h * (0.5 * (1.0 + (2.0 * pi / width * (x - center)).cos()))
            }
        }
        Shape::Spike { center, width } => h * (-(10.0 / width * (x - center)).abs()).exp(),
        Shape::Concave { inflection, end } => h * concave(inflection, end, x, cmp),
        Shape::Binary { start, direction } => {
            let hit = (direction > start && cmp.ge(x, start)) || (direction < start && cmp.le(x, start));
            h * on(hit)
        }
        Shape::SemiEllipse { start, end } => h * semi_ellipse(start, end, x),
        Shape::Arc { start, end } => h * arc(start, end, x),
        Shape::Discrete { ref points } => h * discrete(points, x, cmp),
        // Not shaped: handled by `membership`.
        Shape::Constant { .. } | Shape::Linear { .. } | Shape::Function { .. } => f64::NAN,
    }
}

/// `Triangle a b c`: 0 outside `[a, c]`, 1 at `b`, linear in between; `a = −∞` is 1 on the left,
/// `c = +∞` 1 on the right.
fn triangle(a: f64, b: f64, c: f64, h: f64, x: f64, cmp: Cmp) -> f64 {
    if cmp.lt(x, a) || cmp.gt(x, c) {
        h * 0.0
    } else if cmp.eq(x, b) {
        h * 1.0
    } else if cmp.lt(x, b) {
        if a == f64::NEG_INFINITY {
            h * 1.0
        } else {
            h * (x - a) / (b - a)
        }
    } else if c == f64::INFINITY {
        h * 1.0
    } else {
        h * (c - x) / (c - b)
    }
}

/// `Trapezoid a b c d`: 0 outside `[a, d]`, rising on `[a, b)` (capped at 1), 1 on `[b, c]`,
/// falling on `(c, d)`, 0 at `d` unless `d = +∞`; infinite ends give 1.
fn trapezoid(a: f64, b: f64, c: f64, d: f64, h: f64, x: f64, cmp: Cmp) -> f64 {
    if cmp.lt(x, a) || cmp.gt(x, d) {
        h * 0.0
    } else if cmp.lt(x, b) {
        if a == f64::NEG_INFINITY {
            h * 1.0
        } else {
            h * nan_min(1.0, (x - a) / (b - a))
        }
    } else if cmp.le(x, c) {
        h * 1.0
    } else if cmp.lt(x, d) {
        if d == f64::INFINITY {
            h * 1.0
        } else {
            h * (d - x) / (d - c)
        }
    } else if d == f64::INFINITY {
        h * 1.0
    } else {
        h * 0.0
    }
}

/// `Ramp start end`: rising from 0 at `start` to 1 at `end` (or falling if `start > end`); 0
/// if `start ≈ end` (fuzzylite 6.0; 7.0 gives NaN).
fn ramp(s: f64, e: f64, h: f64, x: f64, cmp: Cmp) -> f64 {
    if cmp.eq(s, e) {
        h * 0.0
    } else if cmp.lt(s, e) {
        if cmp.le(x, s) {
            h * 0.0
        } else if cmp.ge(x, e) {
            h * 1.0
        } else {
            h * (x - s) / (e - s)
        }
    } else if cmp.ge(x, s) {
        h * 0.0
    } else if cmp.le(x, e) {
        h * 1.0
    } else {
        h * (s - x) / (s - e)
    }
}

/// `exp(−(x − μ)²/(2σ²))`.
fn gauss(mean: f64, sd: f64, x: f64) -> f64 {
    (-((x - mean) * (x - mean)) / (2.0 * sd * sd)).exp()
}

/// `1/(1 + exp(−k(x − c)))`.
fn sigmoid(slope: f64, inflection: f64, x: f64) -> f64 {
    1.0 / (1.0 + (-slope * (x - inflection)).exp())
}

/// `ZShape s e` with height 1.
fn z_shape(s: f64, e: f64, x: f64, cmp: Cmp) -> f64 {
    if cmp.le(x, s) {
        1.0
    } else if cmp.le(x, 0.5 * (s + e)) {
        1.0 - 2.0 * ((x - s) / (e - s)).powi(2)
    } else if cmp.lt(x, e) {
        2.0 * ((x - e) / (e - s)).powi(2)
    } else {
        0.0
    }
}

/// `SShape s e` with height 1.
fn s_shape(s: f64, e: f64, x: f64, cmp: Cmp) -> f64 {
    if cmp.le(x, s) {
        0.0
    } else if cmp.le(x, 0.5 * (s + e)) {
        2.0 * ((x - s) / (e - s)).powi(2)
    } else if cmp.lt(x, e) {
        1.0 - 2.0 * ((x - e) / (e - s)).powi(2)
    } else {
        1.0
    }
}

/// `Concave i e` with height 1.
fn concave(i: f64, e: f64, x: f64, cmp: Cmp) -> f64 {
    if cmp.le(i, e) {
        if cmp.lt(x, e) {
            (e - i) / (2.0 * e - i - x)
        } else {
            1.0
        }
    } else if cmp.gt(x, e) {
        (i - e) / (i - 2.0 * e + x)
    } else {
        1.0
    }
}

/// `SemiEllipse start end` with height 1: `√(r² − (x − c)²)/r` on `[min, max]` of the ends
/// (plain comparisons, so that the root never sees a negative argument; fuzzylite 7 only).
fn semi_ellipse(start: f64, end: f64, x: f64) -> f64 {
    let (s, e) = (start.min(end), start.max(end));
    let r = (e - s) / 2.0;
    let c = s + r;
    if x >= s && x <= e {
        (r * r - (x - c) * (x - c)).sqrt() / r
    } else {
        0.0
    }
}

/// `Arc start end` with height 1: a quarter circle from 0 at `start` to 1 at `end`, 1 beyond
/// `end` (plain comparisons; fuzzylite 7 only).
fn arc(start: f64, end: f64, x: f64) -> f64 {
    let r = end - start;
    let c = start + r;
    let on_arc = (start > end && c <= x && x <= start) || (start < end && start <= x && x <= c);
    if on_arc {
        (r * r - (x - c) * (x - c)).sqrt() / r.abs()
    } else if (start > end && x < end) || (start < end && x > end) {
        1.0
    } else {
        0.0
    }
}

/// `Discrete`: the first value at or left of the first point, the last at or right of the last,
/// the point's value at a point, else linear interpolation between the neighbours.
fn discrete(points: &[(f64, f64)], x: f64, cmp: Cmp) -> f64 {
    let (Some(&(x1, y1)), Some(&(xn, yn))) = (points.first(), points.last()) else {
        return f64::NAN;
    };
    if cmp.le(x, x1) {
        return y1;
    }
    if cmp.ge(x, xn) {
        return yn;
    }
    if let Some(&(_, y)) = points.iter().find(|p| cmp.eq(x, p.0)) {
        return y;
    }
    // x1 < x < xn and at no point: the segment [xk, xk+1] containing x.
    let k = points.partition_point(|p| p.0 < x).clamp(1, points.len() - 1);
    let ((xa, ya), (xb, yb)) = (points[k - 1], points[k]);
    (yb - ya) / (xb - xa) * (x - xa) + ya
}

/// The Tsukamoto value of `term` at degree `w` over the output range `[lo, hi]`, as fuzzylite
/// 6.0 computes it (7.0 changed every formula, see docs/import.md):
/// - Ramp: `start + (end − start)·w` (the height is not used);
/// - Sigmoid: `hi` (`lo` for a negative slope) at `w ≈ 1`, `lo` (`hi`) at `w ≈ 0`, else
///   `inflection + ln(1/w − 1)/−slope`;
/// - SShape / ZShape: of the two candidates `start + √(…)` and `end + √(…)`, the one whose
///   membership is closer to `w`;
/// - Concave: `(inflection − end)/μ(w) + 2·end − inflection`;
/// - any other term: its membership at `w`.
pub fn tsukamoto(term: &Term, w: f64, lo: f64, hi: f64, cx: &Context<'_>) -> f64 {
    let cmp = cx.cmp;
    let mu = |x: f64| membership(term, x, cx);
    match term.shape {
        Shape::Ramp { start, end } => (end - start) / (1.0 - 0.0) * (w - 0.0) + start,
        Shape::Sigmoid { inflection, slope } => {
            let rising = cmp.ge(slope, 0.0);
            if cmp.eq(w, 1.0) {
                if rising {
                    hi
                } else {
                    lo
                }
            } else if cmp.eq(w, 0.0) {
                if rising {
                    lo
                } else {
                    hi
                }
            } else {
                inflection + ((1.0 / w - 1.0).ln() / -slope)
            }
        }
        Shape::SShape { start, end } => {
            let d = end - start;
            let a = start + (0.5 * w * d * d).sqrt();
            let b = end + (-0.5 * (w - 1.0) * d * d).sqrt();
            if (w - mu(a)).abs() < (w - mu(b)).abs() {
                a
            } else {
                b
            }
        }
        Shape::ZShape { start, end } => {
            let d = end - start;
            let a = start + (-0.5 * (w - 1.0) * d * d).sqrt();
            let b = end + (0.5 * w * d * d).sqrt();
            if (w - mu(a)).abs() < (w - mu(b)).abs() {
                a
            } else {
                b
            }
        }
        Shape::Concave { inflection, end } => (inflection - end) / mu(w) + 2.0 * end - inflection,
        _ => mu(w),
    }
}

/// A t-norm (§3). Minimum and the products propagate NaN; DrasticProduct and NilpotentMinimum
/// give 0 on NaN (their guards are false).
pub fn tnorm(op: TNorm, a: f64, b: f64, cmp: Cmp) -> f64 {
    match op {
        TNorm::Minimum => nan_min(a, b),
        TNorm::AlgebraicProduct => a * b,
        TNorm::BoundedDifference => nan_max(0.0, a + b - 1.0),
        TNorm::DrasticProduct => {
            if cmp.eq(nan_max(a, b), 1.0) {
                nan_min(a, b)
            } else {
                0.0
            }
        }
        TNorm::EinsteinProduct => (a * b) / (2.0 - (a + b - a * b)),
        TNorm::HamacherProduct => {
            if cmp.eq(a + b, 0.0) {
                0.0
            } else {
                (a * b) / (a + b - a * b)
            }
        }
        TNorm::NilpotentMinimum => {
            if cmp.gt(a + b, 1.0) {
                nan_min(a, b)
            } else {
                0.0
            }
        }
    }
}

/// An s-norm (§3). Maximum and the sums propagate NaN; DrasticSum and NilpotentMaximum give 1
/// on NaN (their guards are false).
pub fn snorm(op: SNorm, a: f64, b: f64, cmp: Cmp) -> f64 {
    match op {
        SNorm::Maximum => nan_max(a, b),
        SNorm::AlgebraicSum => a + b - a * b,
        SNorm::BoundedSum => nan_min(1.0, a + b),
        SNorm::DrasticSum => {
            if cmp.eq(nan_min(a, b), 0.0) {
                nan_max(a, b)
            } else {
                1.0
            }
        }
        SNorm::EinsteinSum => (a + b) / (1.0 + a * b),
        SNorm::HamacherSum => {
            if cmp.eq(a * b, 1.0) {
                1.0
            } else {
                (a + b - 2.0 * a * b) / (1.0 - a * b)
            }
        }
        SNorm::NilpotentMaximum => {
            if cmp.lt(a + b, 1.0) {
                nan_max(a, b)
            } else {
                1.0
            }
        }
        SNorm::NormalizedSum => (a + b) / nan_max(1.0, a + b),
        SNorm::UnboundedSum => a + b,
    }
}

/// A hedge (§2); NaN stays NaN.
pub fn hedge(h: Hedge, x: f64, cmp: Cmp) -> f64 {
    match h {
        Hedge::Not => 1.0 - x,
        Hedge::Very => x * x,
        Hedge::Somewhat => x.sqrt(),
        Hedge::Extremely => {
            if cmp.le(x, 0.5) {
                2.0 * x * x
            } else {
                1.0 - 2.0 * (1.0 - x) * (1.0 - x)
            }
        }
        Hedge::Seldom => {
            if cmp.le(x, 0.5) {
                (0.5 * x).sqrt()
            } else {
                1.0 - (0.5 * (1.0 - x)).sqrt()
            }
        }
    }
}

/// Hedges as written left to right, applied right to left (the one next to the term first).
pub fn apply_hedges(hedges: &[Hedge], x: f64, cmp: Cmp) -> f64 {
    hedges.iter().rev().fold(x, |v, &h| hedge(h, v, cmp))
}
