//! `Sampling::Exact` in generated code: the exact integral defuzzifiers of a piecewise-linear
//! aggregate, branch-free, for every output [`crate::analysis::exact::support`] accepts.
//!
//! The specification is the reference evaluator's exact method (`eval::exact`): ideal (ε-free)
//! term shapes, integrated strip by strip. Compiled here:
//! - aggregations `Maximum`, `UnboundedSum`, `BoundedSum`, `NormalizedSum` (= `BoundedSum` on
//!   degrees ≥ 0); implications `Minimum`, `AlgebraicProduct`, `BoundedDifference`; output terms
//!   `Triangle`, `Trapezoid`, `Rectangle`, `Ramp`, `Discrete` and the flat `Constant`/`Linear`
//!   (their current value, a run-time line); Centroid, Bisector, SmallestOf-, MeanOf- and
//!   LargestOfMaximum. Under `Maximum` the entries of one term and implication combine exactly
//!   into one strength `w = max d` (each implication is monotone in d); under a sum every entry
//!   counts, masked by its fired flag.
//! - **Uniform partition** (`Maximum`, triangles, height 1, peaks `lo + k·h`, feet on the
//!   neighbours' peaks, `Minimum`, Centroid): per strip `[p_k, p_k+1]` with `a = min(w_k, 1)`,
//!   `b = min(w_k+1, 1)`, `c = min(a, b, ½)`: area `h·((a − a²/2) + (b − b²/2) − (c − c²))` and
//!   first moment `h·(p_k·A + h·M)` with `M = (1 − (1 − a)³)/6 + (b/2 − b³/6) − (c − c²)/2` (the
//!   first term evaluated as `a(½ − a(½ − a/6))`, stable for small `a`) (the clipped
//!   falling and rising halves, minus their overlap `min(t, 1 − t, c)`).
//! - **General**: the static knots (all term breakpoints in the range) cut it into intervals on
//!   which every term is one line. On an interval the aggregate kinks only where a clipped line
//!   meets its level (`l_g = w_g`), a bounded-difference line meets 0 (`l_g = 1 − w_g`), two
//!   pieces of different groups cross (`Maximum`), or the sum crosses 1 (`BoundedSum`); those
//!   candidate points (clamped into the interval) are sorted by a Batcher odd–even merge network
//!   of `min`/`max` (no jumps), the aggregate is evaluated at each and integrated by trapezoids,
//!   which is exact on a piecewise-linear function; the crossings of the bounded sum with 1 are
//!   found between the sorted points. The bisector then scans the strips from both ends with
//!   selects (the mean of the smallest and largest half-area points, as the evaluator defines
//!   it); the maxima scan every strip end (the whole range, zero strips included) with found
//!   flags and, for MeanOfMaximum, the evaluator's first-stretch rule as a flag state machine.
//! - A fired Constant/Linear term whose value is NaN gives NaN (the evaluator's `has_nan`).
//!   Outputs the evaluator does not integrate exactly (a hand-built system: the front ends refuse
//!   `exact` there) use its fallback, `Midpoint(10000)`, in both.

use super::expr::*;
use super::shapes::membership;
use super::{fired_b, Entry, Gen};
use crate::analysis::exact::supported as evaluator_supports;
use crate::analysis::shapes::{is_constant_in_x, knots};
use crate::ir::{IntegralKind, SNorm, Sampling, Shape, TNorm, Term};

/// The midpoint resolution the evaluator uses where `Exact` does not apply.
pub use crate::analysis::exact::EXACT_FALLBACK;

/// The value at `x` of the linear piece of `term` containing `m`: the evaluator's ideal shape
/// ([`crate::analysis::shapes::piece`]; the exact path compiles shaped terms only).
fn piece(term: &Term, m: f64, x: f64) -> f64 {
    crate::analysis::shapes::piece(term, term.height, f64::NAN, m, x)
}

/// One group of entries and its strength local: under `Maximum` aggregation every entry of one
/// (term, implication) pair (min, the product by μ ≥ 0 and the bounded difference are monotone in
/// the degree, so `I(μ, max d) = max I(μ, d)`); under the sums one entry, masked by its fired flag
/// (`fired`), since a sum counts every entry. `value` is the current value of a Constant or
/// Linear term (flat in `x`), `None` for the shaped terms.
struct Group {
    term: usize,
    imp: TNorm,
    w: E,
    fired: Option<String>,
    value: Option<E>,
}

pub(super) fn exact(g: &mut Gen, o: usize, entries: &[Entry], kind: IntegralKind) -> (E, B) {
    let sys = g.sys;
    if !evaluator_supports(sys, o) {
        return super::integral::integral(g, o, entries, kind, Sampling::Midpoint(EXACT_FALLBACK));
    }
    let maximum = sys.outputs[o].aggregation == Some(SNorm::Maximum);
    let groups = groups(g, o, entries, maximum);
    if kind == IntegralKind::Centroid && maximum {
        if let Some(r) = uniform(g, o, &groups) {
            return (r, B::Lit(false));
        }
    }
    let r = general(g, o, &groups, kind);
    // A fired Constant/Linear term whose value is NaN makes the aggregate NaN (the evaluator's
    // `has_nan`); min/max would drop it.
    let mut bad = B::Lit(false);
    for e in entries.iter().filter(|e| is_constant_in_x(&sys.outputs[o].terms[e.term].shape)) {
        let v = term_value(g, o, e.term);
        bad = or(bad, and(fired_b(&e.fired), is_nan(v)));
    }
    (sel(bad, c(f64::NAN), r), B::Lit(false))
}

/// The current value of output `o`'s Constant or Linear term `t` (what the evaluator's
/// `membership(term, NaN)` gives).
fn term_value(g: &mut Gen, o: usize, t: usize) -> E {
    let m = membership(&g.sys.outputs[o].terms[t], g.sys.inputs.len(), g.sem);
    g.bind("tv", m)
}

/// The groups of output `o`'s entries ([`Group`]).
fn groups(g: &mut Gen, o: usize, entries: &[Entry], maximum: bool) -> Vec<Group> {
    let mut groups: Vec<Group> = Vec::new();
    for e in entries {
        let imp = e.implication.unwrap_or(TNorm::Minimum);
        let value = is_constant_in_x(&g.sys.outputs[o].terms[e.term].shape).then(|| term_value(g, o, e.term));
        if !maximum {
            let w = local(&e.degree);
            groups.push(Group { term: e.term, imp, w, fired: Some(e.fired.clone()), value });
            continue;
        }
        // The strength of a group none of whose entries fired: 0 (min and product give 0), or
        // -inf for the bounded difference (max(0, μ + 0 - 1) is not 0 for a term of height > 1).
        let none = if imp == TNorm::BoundedDifference { c(f64::NEG_INFINITY) } else { c(0.0) };
        let masked = sel(fired_b(&e.fired), local(&e.degree), none);
        match groups.iter_mut().find(|gr| gr.term == e.term && gr.imp == imp) {
            Some(gr) => gr.w = fmax(gr.w.clone(), masked),
            None => groups.push(Group { term: e.term, imp, w: masked, fired: None, value }),
        }
    }
    for gr in &mut groups {
        gr.w = g.bind("w", gr.w.clone());
    }
    groups
}

/// The uniform-partition closed form, if the groups' terms form one.
fn uniform(g: &mut Gen, o: usize, groups: &[Group]) -> Option<E> {
    let out = &g.sys.outputs[o];
    let (lo, hi) = (out.lo, out.hi);
    let n = out.terms.len();
    if n < 2 || groups.iter().any(|gr| gr.imp != TNorm::Minimum) {
        return None;
    }
    let h = (hi - lo) / (n - 1) as f64;
    let tol = 1e-12 * (hi - lo);
    let mut order: Vec<usize> = (0..n).collect();
    let peak = |t: usize| match out.terms[t].shape {
        Shape::Triangle { b, .. } => b,
        _ => f64::NAN,
    };
    if order.iter().any(|&t| peak(t).is_nan()) {
        return None;
    }
    order.sort_by(|&a, &b| peak(a).total_cmp(&peak(b)));
    for (k, &t) in order.iter().enumerate() {
        let Shape::Triangle { a, b, c } = out.terms[t].shape else { return None };
        let p = lo + k as f64 * h;
        let near = |u: f64, v: f64| (u - v).abs() <= tol;
        let left_ok = if k == 0 { a <= lo } else { near(a, p - h) };
        let right_ok = if k == n - 1 { c >= hi } else { near(c, p + h) };
        if out.terms[t].height != 1.0 || !near(b, p) || !left_ok || !right_ok {
            return None;
        }
    }
    // Strength of each term in peak order (0 if no group).
    let w: Vec<E> = order
        .iter()
        .map(|&t| match groups.iter().find(|gr| gr.term == t) {
            Some(gr) => g.bind("u", fmin(gr.w.clone(), c(1.0))),
            None => c(0.0),
        })
        .collect();
    let (mut area, mut moment) = (c(0.0), c(0.0));
    for k in 0..n - 1 {
        let (a, b) = (w[k].clone(), w[k + 1].clone());
        if a == c(0.0) && b == c(0.0) {
            continue;
        }
        let cc = g.bind("cc", fmin(fmin(a.clone(), b.clone()), c(0.5)));
        let over = g.bind("ov", sub(cc.clone(), mul(cc.clone(), cc.clone())));
        let half = |v: E| sub(v.clone(), mul(mul(c(0.5), v.clone()), v));
        let ar = g.bind("ar", sub(add(half(a.clone()), half(b.clone())), over.clone()));
        // (1 − (1 − a)³)/6 = a(½ − a(½ − a/6)), without the cancellation at small a.
        let ma = mul(a.clone(), sub(c(0.5), mul(a.clone(), sub(c(0.5), div(a, c(6.0))))));
        let mb = sub(mul(c(0.5), b.clone()), div(mul(mul(b.clone(), b.clone()), b), c(6.0)));
        let mm = sub(add(ma, mb), mul(c(0.5), over));
        let p = lo + k as f64 * h;
        let mo = g.bind("mo", add(mul(c(p), ar.clone()), mul(c(h), mm)));
        area = add(area, ar);
        moment = add(moment, mo);
    }
    let area = g.bind("area", area);
    let moment = g.bind("moment", moment);
    Some(sel(cmp(Cmp::Eq, area.clone(), c(0.0)), c(f64::NAN), div(moment, area)))
}

/// A line on an interval by its end values.
#[derive(Clone)]
struct Line {
    y0: E,
    y1: E,
}

/// The interior crossing of two lines on `[p, q]`, clamped into it (`p` if parallel).
fn crossing(p: f64, q: f64, u: &Line, v: &Line) -> E {
    let g0 = sub(u.y0.clone(), v.y0.clone());
    let g1 = sub(u.y1.clone(), v.y1.clone());
    let t = div(g0.clone(), sub(g0, g1));
    let t = sel(is_nan(t.clone()), c(0.0), fmin(fmax(t, c(0.0)), c(1.0)));
    add(c(p), mul(t, c(q - p)))
}

/// The line at `x` (clamped interpolation).
fn line_at(p: f64, q: f64, l: &Line, x: &E) -> E {
    if l.y0 == l.y1 {
        return l.y0.clone();
    }
    add(l.y0.clone(), mul(sub(l.y1.clone(), l.y0.clone()), div(sub(x.clone(), c(p)), c(q - p))))
}

/// Batcher's odd–even merge sort comparators for `n` elements (those touching padding dropped).
fn network(n: usize) -> Vec<(usize, usize)> {
    let mut size = 1;
    while size < n {
        size *= 2;
    }
    let mut out = Vec::new();
    let mut p = 1;
    while p < size {
        let mut k = p;
        while k >= 1 {
            let mut j = k % p;
            while j + k < size {
                for i in 0..k.min(size - j - k) {
                    if (i + j) / (2 * p) == (i + j + k) / (2 * p) && i + j + k < n {
                        out.push((i + j, i + j + k));
                    }
                }
                j += 2 * k;
            }
            k /= 2;
        }
        p *= 2;
    }
    out
}

/// How the aggregate combines the groups' activated values.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Fold {
    /// `Maximum`.
    Max,
    /// `UnboundedSum`.
    Sum,
    /// `BoundedSum`, and `NormalizedSum` (equal on degrees ≥ 0): `min(1, Σ)`.
    Bounded,
}

impl Fold {
    fn of(s: Option<SNorm>) -> Fold {
        match s {
            Some(SNorm::UnboundedSum) => Fold::Sum,
            Some(SNorm::BoundedSum | SNorm::NormalizedSum) => Fold::Bounded,
            _ => Fold::Max,
        }
    }
}

/// A strip of the aggregate: `(x0, x1, y0, y1)`.
type Strip = (E, E, E, E);

fn general(g: &mut Gen, o: usize, groups: &[Group], kind: IntegralKind) -> E {
    let out = &g.sys.outputs[o];
    let (lo, hi) = (out.lo, out.hi);
    let fold = Fold::of(out.aggregation);
    let mut ks: Vec<f64> = groups.iter().flat_map(|gr| knots(&out.terms[gr.term])).collect();
    ks.retain(|&x| x > lo && x < hi);
    ks.push(lo);
    ks.push(hi);
    ks.sort_by(f64::total_cmp);
    ks.dedup();
    // The maxima need the whole range, the integrals only where the aggregate can be non-zero.
    let extremum = !matches!(kind, IntegralKind::Centroid | IntegralKind::Bisector);
    let mut strips: Vec<Strip> = Vec::new();
    for win in ks.windows(2) {
        let (p, q) = (win[0], win[1]);
        match interval(g, o, groups, fold, p, q) {
            Some((xs, ys)) => {
                for j in 0..xs.len() - 1 {
                    strips.push((xs[j].clone(), xs[j + 1].clone(), ys[j].clone(), ys[j + 1].clone()));
                }
            }
            None if extremum => strips.push((c(p), c(q), c(0.0), c(0.0))),
            None => {}
        }
    }
    if extremum {
        return maximum(g, &strips, kind);
    }
    let areas: Vec<E> = strips
        .iter()
        .map(|(x0, x1, y0, y1)| {
            g.bind("sa", div(mul(sub(x1.clone(), x0.clone()), add(y0.clone(), y1.clone())), c(2.0)))
        })
        .collect();
    let mut area = c(0.0);
    for a in &areas {
        area = add(area, a.clone());
    }
    let area = g.bind("area", area);
    match kind {
        IntegralKind::Bisector => bisector(g, &strips, &areas, area),
        _ => {
            let mut moment = c(0.0);
            for (x0, x1, y0, y1) in &strips {
                let dx = sub(x1.clone(), x0.clone());
                let inner = add(
                    mul(x0.clone(), add(mul(c(2.0), y0.clone()), y1.clone())),
                    mul(x1.clone(), add(y0.clone(), mul(c(2.0), y1.clone()))),
                );
                moment = add(moment, g.bind("sm", div(mul(dx, inner), c(6.0))));
            }
            let moment = g.bind("moment", moment);
            sel(cmp(Cmp::Eq, area.clone(), c(0.0)), c(f64::NAN), div(moment, area))
        }
    }
}

/// A group's activated value where its term's line has the value `v`: the implication, then the
/// fired mask of a sum's group.
fn activated(gr: &Group, v: E) -> E {
    let v = match gr.imp {
        TNorm::AlgebraicProduct => mul(v, gr.w.clone()),
        TNorm::BoundedDifference => fmax(c(0.0), sub(add(v, gr.w.clone()), c(1.0))),
        _ => fmin(v, gr.w.clone()),
    };
    match &gr.fired {
        Some(f) => sel(fired_b(f), v, c(0.0)),
        None => v,
    }
}

/// A candidate kink: its abscissa and the known line values of some groups there.
type Candidate = (E, Vec<(usize, E)>);

/// The aggregate on the static interval `[p, q]` as sorted abscissae and values (linear between
/// them), `None` if no group's term is non-zero there.
fn interval(g: &mut Gen, o: usize, groups: &[Group], fold: Fold, p: f64, q: f64) -> Option<(Vec<E>, Vec<E>)> {
    let out = &g.sys.outputs[o];
    let m = 0.5 * (p + q);
    // Active groups and their pieces on [p, q].
    let mut pieces: Vec<(usize, Line)> = Vec::new(); // (group index, piece)
    let mut acts: Vec<(usize, Line)> = Vec::new(); // line per active group
    for (gi, gr) in groups.iter().enumerate() {
        let l = match &gr.value {
            Some(v) => Line { y0: v.clone(), y1: v.clone() },
            None => {
                let term = &out.terms[gr.term];
                let (y0, y1) = (piece(term, m, p), piece(term, m, q));
                if y0 == 0.0 && y1 == 0.0 {
                    continue;
                }
                Line { y0: c(y0), y1: c(y1) }
            }
        };
        match gr.imp {
            TNorm::AlgebraicProduct => pieces.push((
                gi,
                Line { y0: mul(gr.w.clone(), l.y0.clone()), y1: mul(gr.w.clone(), l.y1.clone()) },
            )),
            TNorm::BoundedDifference => {
                let shift = |y: &E| sub(add(y.clone(), gr.w.clone()), c(1.0));
                pieces.push((gi, Line { y0: shift(&l.y0), y1: shift(&l.y1) }));
            }
            _ => {
                pieces.push((gi, l.clone()));
                pieces.push((gi, Line { y0: gr.w.clone(), y1: gr.w.clone() }));
            }
        }
        acts.push((gi, l));
    }
    if acts.is_empty() {
        return None;
    }
    let mut cand = own_kinks(p, q, groups, &acts);
    if fold == Fold::Max {
        cand.extend(crossings(p, q, groups, &pieces));
    }
    let aggregate_at = |g: &mut Gen, x: &E, known: &[(usize, E)]| {
        let mut y = c(0.0);
        for (gi, l) in &acts {
            let v = match known.iter().find(|(k, _)| k == gi) {
                Some((_, value)) => value.clone(),
                None => line_at(p, q, l, x),
            };
            let v = activated(&groups[*gi], v);
            y = match fold {
                Fold::Max => fmax(y, v),
                Fold::Sum | Fold::Bounded => add(y, v),
            };
        }
        g.bind("y", y)
    };
    let mut points: Vec<(E, E)> = Vec::new();
    for (x, known) in &cand {
        let x = g.bind("k", x.clone());
        let y = aggregate_at(g, &x, known);
        points.push((x, y));
    }
    sort_points(g, &mut points);
    let mut xs = vec![c(p)];
    let mut ys = vec![aggregate_at(g, &c(p), &[])];
    for (x, y) in points {
        xs.push(x);
        ys.push(y);
    }
    xs.push(c(q));
    ys.push(aggregate_at(g, &c(q), &[]));
    if fold == Fold::Bounded {
        (xs, ys) = bounded(g, &xs, &ys);
    }
    Some((xs, ys))
}

/// Where a group's own activated value kinks on `[p, q]`: a clipped line meets its level `w`
/// (`Minimum`), or a shifted line meets 0 (`BoundedDifference`: `μ = 1 − w`). Where a line meets
/// a level, its value there is that level (clamped into the line's range on the strip when the
/// point is clamped): used instead of re-evaluating the line at the rounded point, which would
/// lose all relative precision for tiny strengths (the evaluator's `Pl::combine` does the same).
fn own_kinks(p: f64, q: f64, groups: &[Group], acts: &[(usize, Line)]) -> Vec<Candidate> {
    let mut cand = Vec::new();
    for (gi, l) in acts {
        if l.y0 == l.y1 {
            continue;
        }
        let level = match groups[*gi].imp {
            TNorm::Minimum => groups[*gi].w.clone(),
            TNorm::BoundedDifference => sub(c(1.0), groups[*gi].w.clone()),
            _ => continue,
        };
        let x = crossing(p, q, l, &Line { y0: level.clone(), y1: level.clone() });
        cand.push((x, vec![(*gi, known_at_level(l, &level))]));
    }
    cand
}

/// The range of a static line's values on its strip.
fn range(l: &Line) -> Option<(f64, f64)> {
    match (&l.y0, &l.y1) {
        (E::C(a), E::C(b)) => Some((a.min(*b), a.max(*b))),
        _ => None,
    }
}

/// The value of line `l` where it meets the level `w`: `w`, clamped into a static line's range.
fn known_at_level(l: &Line, w: &E) -> E {
    match range(l) {
        Some((lo, hi)) => fmin(fmax(w.clone(), c(lo)), c(hi)),
        None => w.clone(),
    }
}

/// Under `Maximum` aggregation, the interior crossings of every two pieces of different groups.
fn crossings(p: f64, q: f64, groups: &[Group], pieces: &[(usize, Line)]) -> Vec<Candidate> {
    let mut cand = Vec::new();
    for (i, (gi, u)) in pieces.iter().enumerate() {
        for (gj, v) in &pieces[i + 1..] {
            if gi == gj {
                continue;
            }
            if u.y0 == u.y1 && v.y0 == v.y1 {
                continue;
            }
            let x = crossing(p, q, u, v);
            if let E::C(xv) = x {
                if xv <= p || xv >= q {
                    continue;
                }
            }
            // A flat piece is a level w: the other (static) line's value there is w.
            let mut known = Vec::new();
            let static_line = |l: &Line| range(l).is_some();
            if u.y0 == u.y1 && static_line(v) && groups[*gj].imp == TNorm::Minimum {
                known.push((*gj, known_at_level(v, &u.y0)));
            } else if v.y0 == v.y1 && static_line(u) && groups[*gi].imp == TNorm::Minimum {
                known.push((*gi, known_at_level(u, &v.y0)));
            }
            cand.push((x, known));
        }
    }
    cand
}

/// Sorts `points` on x by Batcher's min/max network, each point's value carried with a select.
fn sort_points(g: &mut Gen, points: &mut [(E, E)]) {
    for (a, b) in network(points.len()) {
        let ((xa, ya), (xb, yb)) = (points[a].clone(), points[b].clone());
        let swap = g.bind_bool("swap", &cmp(Cmp::Gt, xa.clone(), xb.clone()));
        let (lo_x, hi_x) = (g.bind("k", fmin(xa.clone(), xb.clone())), g.bind("k", fmax(xa, xb)));
        let (lo_y, hi_y) = (
            g.bind("y", sel(fired_b(&swap), yb.clone(), ya.clone())),
            g.bind("y", sel(fired_b(&swap), ya, yb)),
        );
        points[a] = (lo_x, lo_y);
        points[b] = (hi_x, hi_y);
    }
}

/// A bounded sum `min(1, Σ)` from the sums `ys` at `xs`: between every two points, the point
/// where the sum crosses 1 (the first of the two if it does not), then every value bounded.
fn bounded(g: &mut Gen, xs: &[E], ys: &[E]) -> (Vec<E>, Vec<E>) {
    let (mut bx, mut by) = (vec![xs[0].clone()], vec![ys[0].clone()]);
    for j in 0..xs.len() - 1 {
        let (x0, x1, s0, s1) = (&xs[j], &xs[j + 1], &ys[j], &ys[j + 1]);
        let (d0, d1) = (sub(s0.clone(), c(1.0)), sub(s1.clone(), c(1.0)));
        let cross = or(
            and(cmp(Cmp::Lt, d0.clone(), c(0.0)), cmp(Cmp::Gt, d1.clone(), c(0.0))),
            and(cmp(Cmp::Gt, d0.clone(), c(0.0)), cmp(Cmp::Lt, d1.clone(), c(0.0))),
        );
        let cross = fired_b(&g.bind_bool("cross", &cross));
        let t = div(d0.clone(), sub(d0, d1));
        let at = add(x0.clone(), mul(t, sub(x1.clone(), x0.clone())));
        bx.push(g.bind("k", sel(cross.clone(), at, x0.clone())));
        by.push(sel(cross, c(1.0), s0.clone()));
        bx.push(x1.clone());
        by.push(s1.clone());
    }
    let by = by.into_iter().map(|y| g.bind("y", fmin(c(1.0), y))).collect();
    (bx, by)
}

/// Exact SmallestOf-, LargestOf- and MeanOfMaximum of the strips (the evaluator's `maximum`):
/// the maximum of every strip end; the first, the last end at it, or the middle of the first
/// stretch at it (flat strips at the maximum joined end to end, or one point), by selects in
/// one pass each.
fn maximum(g: &mut Gen, strips: &[Strip], kind: IntegralKind) -> E {
    let mut max = strips[0].2.clone();
    for (_, _, y0, y1) in strips {
        max = nmax_e(nmax_e(max, y0.clone()), y1.clone());
    }
    let max = g.bind("max", max);
    let ends: Vec<(E, E)> = strips
        .iter()
        .flat_map(|(x0, x1, y0, y1)| [(x0.clone(), y0.clone()), (x1.clone(), y1.clone())])
        .collect();
    let first_at_max = |g: &mut Gen, ends: &mut dyn Iterator<Item = (E, E)>| {
        let (mut found, mut at) = (B::Lit(false), c(f64::NAN));
        for (x, y) in ends {
            let hit = fired_b(&g.bind_bool("hit", &and(not(found.clone()), cmp(Cmp::Eq, y, max.clone()))));
            at = g.bind("at", sel(hit.clone(), x, at));
            found = fired_b(&g.bind_bool("fd", &or(found, hit)));
        }
        at
    };
    match kind {
        IntegralKind::SmallestOfMaximum => first_at_max(g, &mut ends.into_iter()),
        IntegralKind::LargestOfMaximum => first_at_max(g, &mut ends.into_iter().rev()),
        _ => first_stretch(g, strips, &max),
    }
}

/// The middle of the first stretch at `max` (the evaluator's `first_stretch`), as a state
/// machine of flags: not started, started (extended by flat strips that join), done.
fn first_stretch(g: &mut Gen, strips: &[Strip], max: &E) -> E {
    let (mut s, mut e) = (c(f64::NAN), c(f64::NAN));
    let (mut started, mut done) = (B::Lit(false), B::Lit(false));
    for (x0, x1, y0, y1) in strips {
        let (m0, m1) = (cmp(Cmp::Eq, y0.clone(), max.clone()), cmp(Cmp::Eq, y1.clone(), max.clone()));
        let flat = fired_b(&g.bind_bool("flat", &and(m0.clone(), m1.clone())));
        let idle = and(not(started.clone()), not(done.clone()));
        let open = fired_b(&g.bind_bool("open", &and(idle.clone(), flat.clone())));
        let point0 = fired_b(&g.bind_bool("pt", &and(and(idle.clone(), not(flat.clone())), m0.clone())));
        let point1 = fired_b(&g.bind_bool("pt", &and(and(idle, not(flat.clone())), and(not(m0), m1))));
        let joins = and(flat, cmp(Cmp::Eq, x0.clone(), e.clone()));
        let running = and(started.clone(), not(done.clone()));
        let extend = fired_b(&g.bind_bool("ext", &and(running.clone(), joins.clone())));
        let stop = and(running, not(joins));
        s = g.bind(
            "ss",
            sel(or(open.clone(), point0.clone()), x0.clone(), sel(point1.clone(), x1.clone(), s)),
        );
        e = g.bind(
            "se",
            sel(
                or(open.clone(), extend),
                x1.clone(),
                sel(point0.clone(), x0.clone(), sel(point1.clone(), x1.clone(), e)),
            ),
        );
        let now_done = or(or(done, point0.clone()), stop);
        started = fired_b(&g.bind_bool("st", &or(or(started, open), or(point0, point1))));
        done = fired_b(&g.bind_bool("dn", &now_done));
    }
    mul(c(0.5), add(s, e))
}

/// The distance from a strip's start at which its area reaches `r` (the evaluator's `reach`).
fn reach(y0: E, y1: E, dx: E, r: E) -> E {
    let s = div(sub(y1, y0.clone()), dx.clone());
    let disc = call(
        Fun::Sqrt,
        fmax(add(mul(y0.clone(), y0.clone()), mul(mul(c(2.0), s.clone()), r.clone())), c(0.0)),
    );
    let t = sel(cmp(Cmp::Eq, s, c(0.0)), div(r.clone(), y0.clone()), div(mul(c(2.0), r), add(y0, disc)));
    sel(not(call_finite(t.clone())), c(0.0), fmin(fmax(t, c(0.0)), dx))
}

fn call_finite(t: E) -> B {
    // |t| < inf, false for NaN.
    cmp(Cmp::Lt, call(Fun::Abs, t), c(f64::INFINITY))
}

fn bisector(g: &mut Gen, strips: &[(E, E, E, E)], areas: &[E], area: E) -> E {
    let half = g.bind("half", div(area.clone(), c(2.0)));
    // Forward: the first strip with a > 0 and cum + a >= half.
    let mut cum = c(0.0);
    let mut found = B::Lit(false);
    let mut left = c(f64::NAN);
    for ((x0, x1, y0, y1), a) in strips.iter().zip(areas) {
        let hit = and(
            not(found.clone()),
            and(cmp(Cmp::Gt, a.clone(), c(0.0)), cmp(Cmp::Ge, add(cum.clone(), a.clone()), half.clone())),
        );
        let hit_name = g.bind_bool("hit", &hit);
        let at = add(
            x0.clone(),
            reach(y0.clone(), y1.clone(), sub(x1.clone(), x0.clone()), sub(half.clone(), cum.clone())),
        );
        left = g.bind("lb", sel(B::Flag(hit_name.clone()), at, left));
        let f = g.bind_bool("fd", &or(found, B::Flag(hit_name)));
        found = B::Flag(f);
        cum = g.bind("cum", add(cum, a.clone()));
    }
    let mut cum = c(0.0);
    let mut found = B::Lit(false);
    let mut right = c(f64::NAN);
    for ((x0, x1, y0, y1), a) in strips.iter().zip(areas).rev() {
        let hit = and(
            not(found.clone()),
            and(cmp(Cmp::Gt, a.clone(), c(0.0)), cmp(Cmp::Ge, add(cum.clone(), a.clone()), half.clone())),
        );
        let hit_name = g.bind_bool("hit", &hit);
        let at = sub(
            x1.clone(),
            reach(y1.clone(), y0.clone(), sub(x1.clone(), x0.clone()), sub(half.clone(), cum.clone())),
        );
        right = g.bind("rb", sel(B::Flag(hit_name.clone()), at, right));
        let f = g.bind_bool("fd", &or(found, B::Flag(hit_name)));
        found = B::Flag(f);
        cum = g.bind("cum", add(cum, a.clone()));
    }
    let bad = or(is_nan(area.clone()), cmp(Cmp::Le, area, c(0.0)));
    sel(bad, c(f64::NAN), mul(c(0.5), add(left, right)))
}
