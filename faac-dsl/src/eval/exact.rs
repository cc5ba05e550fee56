//! `Sampling::Exact`: the integral defuzzifiers of a piecewise-linear aggregate, computed exactly,
//! where [`crate::analysis::exact::support`] allows it.
//!
//! # How
//! The aggregate is built as an explicit [`Pl`] function on `[lo, hi]`: each term's ideal shape
//! ([`crate::analysis::shapes::piece`]: exact comparisons, no ε snapping, which changes the
//! integrals by O(ε²)), then implication and aggregation applied strip by strip, inserting a knot
//! wherever the operator switches branch. On each strip the aggregate is linear, so
//! - area `Δx(y0 + y1)/2` and moment `Δx(x0(2y0 + y1) + x1(y0 + 2y1))/6` are exact (Centroid);
//! - the half-area point solves a quadratic on one strip (Bisector): the mean of the smallest and
//!   the largest x at which the cumulative area is half;
//! - the maximum is attained at a knot or on a plateau: SmallestOfMaximum is the first point at the
//!   maximum, LargestOfMaximum the last, MeanOfMaximum the middle of the first stretch at the
//!   maximum (a plateau, or one point): the limits of fuzzylite 6.0's sampled rules as the
//!   resolution grows. A fuzzy set whose aggregate is 0 everywhere gives `lo`, `hi` and the middle
//!   of the range, as the sampled rules do; its centroid and bisector are NaN.

use super::terms::{nan_max, snorm, tnorm};
use super::Evaluator;
use crate::analysis::compare::Cmp;
use crate::analysis::shapes::{is_constant_in_x, knots, piece};
use crate::ir::{IntegralKind, SNorm, TNorm, Term};

/// A piecewise-linear function on `[knots[0], knots[n]]`, linear on each strip
/// `[knots[i], knots[i+1]]` with end values `ends[i]` (limits from inside the strip, so the
/// function may jump at a knot).
#[derive(Debug, Clone, Default, PartialEq)]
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
        let mut pl = Pl::default();
        pl.set_constant(lo, hi, v);
        pl
    }

    /// Makes `self` [`Pl::constant`]`(lo, hi, v)`, reusing its buffers.
    fn set_constant(&mut self, lo: f64, hi: f64, v: f64) {
        self.knots.clear();
        self.ends.clear();
        self.knots.push(lo);
        if lo < hi {
            self.knots.push(hi);
            self.ends.push((v, v));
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

    /// Pointwise `op(self, other)`, both on the same range, into `out` (its buffers reused;
    /// `merged` is scratch for the union of the knots); a knot is added wherever `switch`
    /// changes sign inside a strip, and the operands are made to satisfy the switch relation
    /// exactly there (so a clipped plateau starts exactly at the clipping level).
    fn combine_into(
        &self,
        other: &Pl,
        switch: Switch,
        op: impl Fn(f64, f64) -> f64,
        merged: &mut Vec<f64>,
        out: &mut Pl,
    ) {
        merge_knots(&self.knots, &other.knots, merged);
        out.knots.clear();
        out.ends.clear();
        out.knots.push(merged[0]);
        let (mut i, mut j) = (0, 0);
        for w in merged.windows(2) {
            let (x0, x1) = (w[0], w[1]);
            while i + 2 < self.knots.len() && self.knots[i + 1] <= x0 {
                i += 1;
            }
            while j + 2 < other.knots.len() && other.knots[j + 1] <= x0 {
                j += 1;
            }
            let (a0, a1, b0, b1) = (self.at(i, x0), self.at(i, x1), other.at(j, x0), other.at(j, x1));
            // The strip's points `(x, a, b)`: its ends, and the switch point between them if any.
            let mut points = [(x0, a0, b0); 3];
            let mut n = 1;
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
                    points[n] = (xc, ac, bc);
                    n += 1;
                }
            }
            points[n] = (x1, a1, b1);
            for p in points[..=n].windows(2) {
                out.knots.push(p[1].0);
                out.ends.push((op(p[0].1, p[0].2), op(p[1].1, p[1].2)));
            }
        }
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

/// The sorted union of two knot lists, each sorted by [`f64::total_cmp`], into `out`: what
/// concatenating them, sorting by `total_cmp` and removing consecutive `==` duplicates gives (the
/// first of each run kept), element for element, by one merge.
pub(crate) fn merge_knots(a: &[f64], b: &[f64], out: &mut Vec<f64>) {
    out.clear();
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        let x = if j == b.len() || (i < a.len() && a[i].total_cmp(&b[j]).is_le()) {
            i += 1;
            a[i - 1]
        } else {
            j += 1;
            b[j - 1]
        };
        if out.last() != Some(&x) {
            out.push(x);
        }
    }
}

/// The ideal (ε-free) shape of `term` on `[lo, hi]` as a [`Pl`]; `Constant` and `Linear` take
/// their current value `v`.
pub fn term_pl(term: &Term, lo: f64, hi: f64, v: f64) -> Pl {
    let mut pl = Pl::default();
    term_pl_into(term, lo, hi, v, &mut pl);
    pl
}

/// [`term_pl`] into `out`, its buffers reused.
fn term_pl_into(term: &Term, lo: f64, hi: f64, v: f64, out: &mut Pl) {
    let h = term.height;
    let ks = &mut out.knots;
    ks.clear();
    ks.extend(knots(term).into_iter().filter(|&x| x > lo && x < hi));
    ks.push(lo);
    ks.push(hi);
    ks.sort_by(f64::total_cmp);
    ks.dedup();
    out.ends.clear();
    out.ends.extend(ks.windows(2).map(|k| {
        let m = 0.5 * (k[0] + k[1]);
        (piece(term, h, v, m, k[0]), piece(term, h, v, m, k[1]))
    }));
}

/// The buffers [`aggregate_pl`] works in, kept by the evaluator between calls so that a row
/// allocates nothing once they have grown to the system's size.
#[derive(Debug, Clone, Default)]
pub struct PlScratch {
    /// A term's shape (for the terms whose shape depends on the inputs).
    shape: Pl,
    /// The activation degree as a constant.
    level: Pl,
    /// One entry's implied shape.
    activated: Pl,
    /// The aggregate so far.
    acc: Pl,
    /// The next aggregate.
    next: Pl,
    /// The union of two knot lists.
    merged: Vec<f64>,
}

/// The ideal shape of each term of `out` that does not depend on the inputs (all but
/// `Constant` and `Linear`), computed once per evaluator: [`term_pl`] with `v` =
/// μ(NaN), which every piecewise-linear shape but those two ignores; `None` for those two.
pub fn fixed_term_pls(out: &crate::ir::Output) -> Vec<Option<Pl>> {
    out.terms
        .iter()
        .map(|t| (!is_constant_in_x(&t.shape)).then(|| term_pl(t, out.lo, out.hi, f64::NAN)))
        .collect()
}

/// The aggregate of output `o` as a [`Pl`]; `None` if an entry lacks its implication or the
/// output its aggregation (fuzzylite raises an error there).
pub fn aggregate_pl(ev: &Evaluator<'_>, o: usize) -> Option<Pl> {
    let mut scratch = PlScratch::default();
    aggregate_into(ev, o, &mut scratch)?;
    Some(scratch.acc)
}

/// [`aggregate_pl`] into `scratch.acc`, in `scratch`'s buffers.
fn aggregate_into(ev: &Evaluator<'_>, o: usize, scratch: &mut PlScratch) -> Option<()> {
    let out = &ev.system.outputs[o];
    let (lo, hi) = (out.lo, out.hi);
    let PlScratch { shape, level, activated, acc, next, merged } = scratch;
    acc.set_constant(lo, hi, 0.0);
    for e in &ev.sets[o] {
        let term = &out.terms[e.term];
        let shape: &Pl = match ev.fixed_term_pl(o, e.term) {
            Some(pl) => pl,
            None => {
                term_pl_into(term, lo, hi, ev.membership(term, f64::NAN), shape);
                shape
            }
        };
        level.set_constant(lo, hi, e.degree);
        let imp = e.implication?;
        let switch = match imp {
            TNorm::Minimum => Switch::Equal,
            TNorm::BoundedDifference => Switch::SumOne,
            _ => Switch::None,
        };
        shape.combine_into(level, switch, |a, b| tnorm(imp, a, b, Cmp::EXACT), merged, activated);
        let agg = out.aggregation?;
        let switch = match agg {
            SNorm::Maximum => Switch::Equal,
            SNorm::BoundedSum | SNorm::NormalizedSum => Switch::SumOne,
            _ => Switch::None,
        };
        acc.combine_into(activated, switch, |a, b| snorm(agg, a, b, Cmp::EXACT), merged, next);
        std::mem::swap(acc, next);
    }
    Some(())
}

/// The exact integral defuzzifier `kind` of output `o` (the caller has checked
/// [`crate::analysis::exact::support`]).
pub(super) fn defuzzify(
    ev: &Evaluator<'_>,
    o: usize,
    kind: IntegralKind,
    scratch: &mut PlScratch,
) -> Option<f64> {
    aggregate_into(ev, o, scratch)?;
    let pl = &scratch.acc;
    Some(if pl.has_nan() { f64::NAN } else { of_pl(pl, kind) })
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

/// Exact SOM / LOM / MOM of a piecewise-linear function (see the module docs).
fn maximum(pl: &Pl, kind: IntegralKind) -> f64 {
    let Some(max) = pl.ends.iter().map(|&(a, b)| nan_max(a, b)).reduce(nan_max) else {
        return f64::NAN;
    };
    if max.is_nan() {
        return f64::NAN;
    }
    let mut ends = pl.strips().flat_map(|(x0, x1, y0, y1)| [(x0, y0), (x1, y1)]);
    match kind {
        IntegralKind::SmallestOfMaximum => ends.find(|p| p.1 == max).map_or(f64::NAN, |p| p.0),
        IntegralKind::LargestOfMaximum => ends.rfind(|p| p.1 == max).map_or(f64::NAN, |p| p.0),
        _ => first_stretch(pl, max).map_or(f64::NAN, |(s, e)| 0.5 * (s + e)),
    }
}

/// The first stretch `[start, end]` on which `pl` equals `max` (one point if the maximum is
/// reached at a point): strips flat at `max` extend it; anything else after its start ends it.
fn first_stretch(pl: &Pl, max: f64) -> Option<(f64, f64)> {
    let mut stretch: Option<(f64, f64)> = None;
    for (x0, x1, y0, y1) in pl.strips() {
        let flat = y0 == max && y1 == max;
        match stretch {
            None if flat => stretch = Some((x0, x1)),
            None if y0 == max => return Some((x0, x0)),
            None if y1 == max => stretch = Some((x1, x1)),
            None => {}
            Some((s, e)) if flat && x0 == e => stretch = Some((s, x1)),
            Some(_) => return stretch,
        }
    }
    stretch
}
