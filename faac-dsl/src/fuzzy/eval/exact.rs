//! `Sampling::Exact`: the integral defuzzifiers of a piecewise-linear aggregate, computed exactly.
//!
//! # When the aggregate is piecewise linear ([`exact_supported`])
//! - the output's range is finite;
//! - every term of the output is `Triangle`, `Trapezoid`, `Rectangle`, `Ramp`, `Discrete`
//!   (piecewise linear, jumps allowed) or `Constant` / `Linear` (constant in `x`);
//! - every block concluding on the output implies with `Minimum` (clipping), `AlgebraicProduct`
//!   (scaling) or `BoundedDifference` (`max(0, μ + d − 1)`), each of which maps a linear piece to
//!   at most two linear pieces;
//! - the aggregation is `Maximum`, `UnboundedSum`, `BoundedSum` or `NormalizedSum` (which equals
//!   `BoundedSum` on non-negative degrees): the max / sum of two piecewise-linear functions is
//!   piecewise linear, with extra knots where the two cross (max) or the sum crosses 1 (bounded).
//!
//! Every other s-norm or t-norm is either non-linear (AlgebraicSum, Einstein, Hamacher) or has
//! ε-guarded jumps (Drastic, Nilpotent), and is not claimed.
//!
//! # How
//! The aggregate is built as an explicit [`Pl`] function on `[lo, hi]`: each term's ideal shape
//! (without fuzzylite's ε snapping, which changes the integrals by O(ε²)), then implication and
//! aggregation applied strip by strip, inserting a knot wherever the operator switches branch.
//! On each strip the aggregate is linear, so
//! - area `Δx(y0 + y1)/2` and moment `Δx(x0(2y0 + y1) + x1(y0 + 2y1))/6` are exact (Centroid);
//! - the half-area point solves a quadratic on one strip (Bisector): the mean of the smallest and
//!   the largest x at which the cumulative area is half, which is the limit of fuzzylite's
//!   sampled rule when the half falls on a zero-valued gap;
//! - the maximum is attained at a knot or on a plateau (SmallestOfMaximum / LargestOfMaximum the
//!   first / last knot at the maximum, MeanOfMaximum the centre of mass of the plateaus at the
//!   maximum, or the mean of the knots at the maximum if it has no plateau). With nothing fired
//!   these give `lo`, `hi` and `(lo + hi)/2`, the limits of fuzzylite master's sampled results.

use super::{nan_max, snorm, tnorm, Evaluator};
use crate::fuzzy::formula::is_eq;
use crate::fuzzy::{IntegralKind, SNorm, Shape, System, TNorm, Term};

/// Whether `Sampling::Exact` is exact for output `o` of `system` (see the module docs).
pub fn exact_supported(system: &System, o: usize) -> bool {
    let out = &system.outputs[o];
    let range = out.lo.is_finite() && out.hi.is_finite();
    let terms = out.terms.iter().all(is_piecewise_linear);
    let aggregation = matches!(
        out.aggregation,
        Some(SNorm::Maximum | SNorm::UnboundedSum | SNorm::BoundedSum | SNorm::NormalizedSum)
    );
    let implications = system
        .blocks
        .iter()
        .filter(|b| b.rules.iter().any(|r| r.conclusions.iter().any(|c| c.output == o)))
        .all(|b| {
            matches!(b.implication, Some(TNorm::Minimum | TNorm::AlgebraicProduct | TNorm::BoundedDifference))
        });
    range && terms && aggregation && implications
}

/// Whether a term's membership is piecewise linear in `x`.
pub fn is_piecewise_linear(term: &Term) -> bool {
    matches!(
        term.shape,
        Shape::Triangle { .. }
            | Shape::Trapezoid { .. }
            | Shape::Rectangle { .. }
            | Shape::Ramp { .. }
            | Shape::Discrete { .. }
            | Shape::Constant { .. }
            | Shape::Linear { .. }
    )
}

/// A piecewise-linear function on `[knots[0], knots[n]]`, linear on each strip
/// `[knots[i], knots[i+1]]` with end values `ends[i]` (limits from inside the strip, so the
/// function may jump at a knot).
#[derive(Debug, Clone, PartialEq)]
pub struct Pl {
    /// Strictly increasing knots, at least one.
    pub knots: Vec<f64>,
    /// `(value at the left end, value at the right end)` of each strip.
    pub ends: Vec<(f64, f64)>,
}

/// Where a binary operator switches branch, as a relation between its operands.
#[derive(Debug, Clone, Copy)]
enum Switch {
    /// Linear everywhere (products by a constant, plain sums).
    None,
    /// Switches where `a = b` (min, max).
    Equal,
    /// Switches where `a + b = 1` (bounded sum, bounded difference).
    SumOne,
}

impl Pl {
    /// The constant `v` on `[lo, hi]`.
    pub fn constant(lo: f64, hi: f64, v: f64) -> Pl {
        if lo < hi {
            Pl { knots: vec![lo, hi], ends: vec![(v, v)] }
        } else {
            Pl { knots: vec![lo], ends: Vec::new() }
        }
    }

    /// The strips as `(x0, x1, y0, y1)`.
    fn strips(&self) -> impl DoubleEndedIterator<Item = (f64, f64, f64, f64)> + '_ {
        self.knots.windows(2).zip(&self.ends).map(|(k, &(y0, y1))| (k[0], k[1], y0, y1))
    }

    /// The value of strip `i`'s line at `x` (exact at the strip's ends).
    fn at(&self, i: usize, x: f64) -> f64 {
        let (x0, x1) = (self.knots[i], self.knots[i + 1]);
        let (y0, y1) = self.ends[i];
        if x == x0 {
            y0
        } else if x == x1 {
            y1
        } else {
            y0 + (y1 - y0) * ((x - x0) / (x1 - x0))
        }
    }

    /// Pointwise `op(self, other)`, both on the same range; a knot is added wherever `switch`
    /// changes sign inside a strip, and the operands are made to satisfy the switch relation
    /// exactly there (so a clipped plateau starts exactly at the clipping level).
    fn combine(&self, other: &Pl, switch: Switch, op: impl Fn(f64, f64) -> f64) -> Pl {
        let mut knots: Vec<f64> = self.knots.iter().chain(&other.knots).copied().collect();
        knots.sort_by(f64::total_cmp);
        knots.dedup();
        let mut out = Pl { knots: vec![knots[0]], ends: Vec::new() };
        let (mut i, mut j) = (0, 0);
        for w in knots.windows(2) {
            let (x0, x1) = (w[0], w[1]);
            while i + 2 < self.knots.len() && self.knots[i + 1] <= x0 {
                i += 1;
            }
            while j + 2 < other.knots.len() && other.knots[j + 1] <= x0 {
                j += 1;
            }
            let (a0, a1, b0, b1) = (self.at(i, x0), self.at(i, x1), other.at(j, x0), other.at(j, x1));
            let mut points = vec![(x0, a0, b0)];
            let g = |a: f64, b: f64| match switch {
                Switch::None => 1.0,
                Switch::Equal => a - b,
                Switch::SumOne => a + b - 1.0,
            };
            let (g0, g1) = (g(a0, b0), g(a1, b1));
            if (g0 < 0.0 && g1 > 0.0) || (g0 > 0.0 && g1 < 0.0) {
                let t = g0 / (g0 - g1);
                let xc = x0 + t * (x1 - x0);
                if xc > x0 && xc < x1 {
                    let bc = b0 + t * (b1 - b0);
                    let ac = match switch {
                        Switch::SumOne => 1.0 - bc,
                        _ => bc,
                    };
                    points.push((xc, ac, bc));
                }
            }
            points.push((x1, a1, b1));
            for p in points.windows(2) {
                out.knots.push(p[1].0);
                out.ends.push((op(p[0].1, p[0].2), op(p[1].1, p[1].2)));
            }
        }
        out
    }

    /// `∫ f` and `∫ x·f` over the range.
    pub fn area_moment(&self) -> (f64, f64) {
        let (mut area, mut moment) = (0.0, 0.0);
        for (x0, x1, y0, y1) in self.strips() {
            let dx = x1 - x0;
            area += dx * (y0 + y1) / 2.0;
            moment += dx * (x0 * (2.0 * y0 + y1) + x1 * (y0 + 2.0 * y1)) / 6.0;
        }
        (area, moment)
    }

    /// Whether any value is NaN.
    fn has_nan(&self) -> bool {
        self.ends.iter().any(|&(a, b)| a.is_nan() || b.is_nan())
    }
}

/// The ideal (ε-free) shape of `term` on `[lo, hi]` as a [`Pl`]; `Constant` and `Linear` take
/// their current value `v`.
pub fn term_pl(term: &Term, lo: f64, hi: f64, v: f64) -> Pl {
    let h = term.height;
    let mut knots: Vec<f64> = match &term.shape {
        Shape::Triangle { a, b, c } => vec![*a, *b, *c],
        Shape::Trapezoid { a, b, c, d } => vec![*a, *b, *c, *d],
        Shape::Rectangle { start, end } | Shape::Ramp { start, end } => vec![*start, *end],
        Shape::Discrete { points } => points.iter().map(|p| p.0).collect(),
        _ => Vec::new(),
    };
    knots.retain(|&x| x > lo && x < hi);
    knots.push(lo);
    knots.push(hi);
    knots.sort_by(f64::total_cmp);
    knots.dedup();
    let ends = knots
        .windows(2)
        .map(|k| {
            let m = 0.5 * (k[0] + k[1]);
            (piece(term, h, v, m, k[0]), piece(term, h, v, m, k[1]))
        })
        .collect();
    Pl { knots, ends }
}

/// The value at `x` of the linear piece of `term` that contains `m` (exact comparisons); `h`
/// is the height, `v` the value of a term that is not shaped (Constant, Linear). The code
/// generator's exact path uses it too, so that both integrate the same pieces.
pub fn piece(term: &Term, h: f64, v: f64, m: f64, x: f64) -> f64 {
    match term.shape {
        Shape::Triangle { a, b, c } => {
            if m < a || m > c {
                0.0
            } else if m < b {
                if a == f64::NEG_INFINITY {
                    h
                } else {
                    h * (x - a) / (b - a)
                }
            } else if c == f64::INFINITY {
                h
            } else {
                h * (c - x) / (c - b)
            }
        }
        Shape::Trapezoid { a, b, c, d } => {
            if m < a || m > d {
                0.0
            } else if m < b {
                if a == f64::NEG_INFINITY {
                    h
                } else {
                    h * (x - a) / (b - a)
                }
            } else if m <= c || d == f64::INFINITY {
                h
            } else {
                h * (d - x) / (d - c)
            }
        }
        Shape::Rectangle { start, end } => {
            if start <= m && m <= end {
                h
            } else {
                0.0
            }
        }
        Shape::Ramp { start, end } => {
            if is_eq(start, end) {
                f64::NAN
            } else if start < end {
                if m <= start {
                    0.0
                } else if m >= end {
                    h
                } else {
                    h * (x - start) / (end - start)
                }
            } else if m >= start {
                0.0
            } else if m <= end {
                h
            } else {
                h * (start - x) / (start - end)
            }
        }
        Shape::Discrete { ref points } => {
            let (Some(&(x1, y1)), Some(&(xn, yn))) = (points.first(), points.last()) else {
                return f64::NAN;
            };
            if m <= x1 {
                h * y1
            } else if m >= xn {
                h * yn
            } else {
                let k = points.partition_point(|p| p.0 <= m).clamp(1, points.len() - 1);
                let ((xa, ya), (xb, yb)) = (points[k - 1], points[k]);
                h * ((yb - ya) / (xb - xa) * (x - xa) + ya)
            }
        }
        _ => v,
    }
}

/// The aggregate of output `o` as a [`Pl`]; `None` if an entry lacks its implication or the
/// output its aggregation (fuzzylite raises an error there).
pub fn aggregate_pl(ev: &Evaluator<'_>, o: usize) -> Option<Pl> {
    let out = &ev.system.outputs[o];
    let (lo, hi) = (out.lo, out.hi);
    let mut acc = Pl::constant(lo, hi, 0.0);
    for e in &ev.sets[o] {
        let term = &out.terms[e.term];
        let v = ev.mu(term, f64::NAN);
        let shape = term_pl(term, lo, hi, v);
        let level = Pl::constant(lo, hi, e.degree);
        let imp = e.implication?;
        let switch = match imp {
            TNorm::Minimum => Switch::Equal,
            TNorm::BoundedDifference => Switch::SumOne,
            _ => Switch::None,
        };
        let activated = shape.combine(&level, switch, |a, b| tnorm(imp, a, b));
        let agg = out.aggregation?;
        let switch = match agg {
            SNorm::Maximum => Switch::Equal,
            SNorm::BoundedSum | SNorm::NormalizedSum => Switch::SumOne,
            _ => Switch::None,
        };
        acc = acc.combine(&activated, switch, |a, b| snorm(agg, a, b));
    }
    Some(acc)
}

/// The exact integral defuzzifier `kind` of output `o` (the caller has checked
/// [`exact_supported`]).
pub(super) fn defuzzify(ev: &Evaluator<'_>, o: usize, kind: IntegralKind) -> f64 {
    match aggregate_pl(ev, o) {
        Some(pl) if !pl.has_nan() => of_pl(&pl, kind),
        _ => f64::NAN,
    }
}

/// The integral defuzzifier `kind` of a piecewise-linear function.
pub fn of_pl(pl: &Pl, kind: IntegralKind) -> f64 {
    match kind {
        IntegralKind::Centroid => {
            let (area, moment) = pl.area_moment();
            if area == 0.0 {
                f64::NAN
            } else {
                moment / area
            }
        }
        IntegralKind::Bisector => bisector(pl),
        IntegralKind::SmallestOfMaximum | IntegralKind::LargestOfMaximum | IntegralKind::MeanOfMaximum => {
            maximum(pl, kind)
        }
    }
}

/// Within a strip of width `dx` whose line starts at `y0` and ends at `y1`, the distance `t` from
/// the start at which the area reaches `r` (`0 ≤ r ≤` the strip's area).
fn reach(y0: f64, y1: f64, dx: f64, r: f64) -> f64 {
    let s = (y1 - y0) / dx;
    let t = if s == 0.0 { r / y0 } else { 2.0 * r / (y0 + (y0 * y0 + 2.0 * s * r).max(0.0).sqrt()) };
    if t.is_finite() {
        t.clamp(0.0, dx)
    } else {
        0.0
    }
}

/// Exact bisector: the mean of the smallest and largest x at which the area to the left is half.
fn bisector(pl: &Pl) -> f64 {
    let (area, _) = pl.area_moment();
    if area.is_nan() || area <= 0.0 {
        return f64::NAN;
    }
    let half = area / 2.0;
    let mut left = f64::NAN;
    let mut cum = 0.0;
    for (x0, x1, y0, y1) in pl.strips() {
        let a = (x1 - x0) * (y0 + y1) / 2.0;
        if a > 0.0 && cum + a >= half {
            left = x0 + reach(y0, y1, x1 - x0, half - cum);
            break;
        }
        cum += a;
    }
    let mut right = f64::NAN;
    cum = 0.0;
    for (x0, x1, y0, y1) in pl.strips().rev() {
        let a = (x1 - x0) * (y0 + y1) / 2.0;
        if a > 0.0 && cum + a >= half {
            right = x1 - reach(y1, y0, x1 - x0, half - cum);
            break;
        }
        cum += a;
    }
    0.5 * (left + right)
}

/// Exact SOM / LOM / MOM of a piecewise-linear function.
fn maximum(pl: &Pl, kind: IntegralKind) -> f64 {
    let Some(max) = pl.ends.iter().map(|&(a, b)| nan_max(a, b)).reduce(nan_max) else {
        return f64::NAN;
    };
    // An empty set (maximum 0) has no maximum: NaN, as the sampled maxima (see `eval`).
    if max.is_nan() || max <= 0.0 {
        return f64::NAN;
    }
    let mut at_max: Vec<f64> = Vec::new();
    let (mut length, mut moment) = (0.0, 0.0);
    for (x0, x1, y0, y1) in pl.strips() {
        if y0 == max {
            at_max.push(x0);
        }
        if y1 == max {
            at_max.push(x1);
        }
        if y0 == max && y1 == max {
            length += x1 - x0;
            moment += (x1 - x0) * 0.5 * (x0 + x1);
        }
    }
    at_max.dedup();
    match kind {
        IntegralKind::SmallestOfMaximum => at_max.first().copied().unwrap_or(f64::NAN),
        IntegralKind::LargestOfMaximum => at_max.last().copied().unwrap_or(f64::NAN),
        _ if length > 0.0 => moment / length,
        _ if at_max.is_empty() => f64::NAN,
        _ => at_max.iter().sum::<f64>() / at_max.len() as f64,
    }
}
