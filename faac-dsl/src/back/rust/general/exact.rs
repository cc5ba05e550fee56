//! `Sampling::Exact` in generated code: the exact centroid and bisector of a piecewise-linear
//! aggregate, branch-free.
//!
//! The specification is the reference evaluator's exact method (`fuzzy::eval::exact`): ideal
//! (ε-free) term shapes, integrated strip by strip. Compiled here:
//! - aggregation `Maximum`, implications `Minimum` / `AlgebraicProduct`, output terms
//!   `Triangle`, `Trapezoid`, `Rectangle`, `Ramp`, `Discrete`; Centroid and Bisector.
//!   Entries of one term and implication combine exactly into one strength `w = max d` (min and
//!   the product by μ ≥ 0 are monotone in d).
//! - **Uniform partition** (triangles, height 1, peaks `lo + k·h`, feet on the neighbours' peaks,
//!   `Minimum`, Centroid): per strip `[p_k, p_k+1]` with `a = min(w_k, 1)`, `b = min(w_k+1, 1)`,
//!   `c = min(a, b, ½)`: area `h·((a − a²/2) + (b − b²/2) − (c − c²))` and first moment
//!   `h·(p_k·A + h·M)` with `M = (1 − (1 − a)³)/6 + (b/2 − b³/6) − (c − c²)/2` (the first term
//!   evaluated as `a(½ − a(½ − a/6))`, stable for small `a`) (the clipped
//!   falling and rising halves, minus their overlap `min(t, 1 − t, c)`).
//! - **General**: the static knots (all term breakpoints in the range) cut it into intervals on
//!   which every term is one line. On an interval the aggregate `max_g I(l_g(x), w_g)` kinks only
//!   where a clipped line meets its level (`l_g = w_g`) or two pieces of different groups cross;
//!   those candidate points (clamped into the interval) are sorted by a Batcher odd–even merge
//!   network of `min`/`max` (no jumps), the aggregate is evaluated at each and integrated by
//!   trapezoids, which is exact on a piecewise-linear function. The bisector then scans the
//!   strips from both ends with selects (the mean of the smallest and largest half-area points,
//!   as the evaluator defines it).
//! - Anything else the evaluator integrates exactly (sum aggregations, bounded difference,
//!   Constant/Linear output terms, exact SOM/MOM/LOM) is not compiled yet: the generated module
//!   contains a `compile_error!` naming the output. Outputs the evaluator does not support
//!   exactly use its fallback, `Midpoint(10000)`, in both.

use quote::quote;

use super::expr::*;
use super::{fired_b, Entry, Gen};
use crate::analysis::exact::supported as evaluator_supports;
use crate::analysis::shapes::knots;
use crate::ir::{IntegralKind, SNorm, Sampling, Shape, TNorm, Term};

/// The midpoint resolution the evaluator uses where `Exact` does not apply.
pub use crate::analysis::exact::EXACT_FALLBACK;

/// The value at `x` of the linear piece of `term` containing `m`: the evaluator's ideal shape
/// ([`crate::analysis::shapes::piece`]; the exact path compiles shaped terms only).
fn piece(term: &Term, m: f64, x: f64) -> f64 {
    crate::analysis::shapes::piece(term, term.height, f64::NAN, m, x)
}

/// One (term, implication) group and its strength local.
struct Group {
    term: usize,
    imp: TNorm,
    w: E,
}

pub(super) fn exact(g: &mut Gen, o: usize, entries: &[Entry], kind: IntegralKind) -> (E, B) {
    let sys = g.sys;
    let out = &sys.outputs[o];
    if !evaluator_supports(sys, o) {
        return super::integral::integral(g, o, entries, kind, Sampling::Midpoint(EXACT_FALLBACK));
    }
    let compiled = out.aggregation == Some(SNorm::Maximum)
        && matches!(kind, IntegralKind::Centroid | IntegralKind::Bisector)
        && entries.iter().all(|e| matches!(e.implication, Some(TNorm::Minimum | TNorm::AlgebraicProduct)))
        && entries.iter().all(|e| {
            !matches!(out.terms[e.term].shape, Shape::Constant { .. } | Shape::Linear { .. })
                && out.terms[e.term].height >= 0.0
        });
    if !compiled {
        let msg = format!(
            "faac-dsl: the exact {kind:?} of output `{}` of `{}` is not compiled yet (supported: \
             Centroid/Bisector, Maximum aggregation, Minimum/AlgebraicProduct implication); use a \
             sampled defuzzifier",
            out.name, sys.name
        );
        g.items.push(quote!(compile_error!(#msg);));
        return (c(f64::NAN), B::Lit(false));
    }
    // Strength per (term, implication): max of the fired degrees, 0 if none fired.
    let mut groups: Vec<Group> = Vec::new();
    for e in entries {
        let imp = e.implication.unwrap_or(TNorm::Minimum);
        let masked = sel(fired_b(&e.fired), local(&e.degree), c(0.0));
        match groups.iter_mut().find(|gr| gr.term == e.term && gr.imp == imp) {
            Some(gr) => gr.w = fmax(gr.w.clone(), masked),
            None => groups.push(Group { term: e.term, imp, w: masked }),
        }
    }
    for gr in &mut groups {
        gr.w = g.bind("w", gr.w.clone());
    }
    if kind == IntegralKind::Centroid {
        if let Some(r) = uniform(g, o, &groups) {
            return (r, B::Lit(false));
        }
    }
    (general(g, o, &groups, kind), B::Lit(false))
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

fn general(g: &mut Gen, o: usize, groups: &[Group], kind: IntegralKind) -> E {
    let out = &g.sys.outputs[o];
    let (lo, hi) = (out.lo, out.hi);
    let mut ks: Vec<f64> = groups.iter().flat_map(|gr| knots(&out.terms[gr.term])).collect();
    ks.retain(|&x| x > lo && x < hi);
    ks.push(lo);
    ks.push(hi);
    ks.sort_by(f64::total_cmp);
    ks.dedup();
    // Strips (x0, x1, y0, y1) in order.
    let mut strips: Vec<(E, E, E, E)> = Vec::new();
    for win in ks.windows(2) {
        let (p, q) = (win[0], win[1]);
        let m = 0.5 * (p + q);
        // Active groups and their pieces on [p, q].
        let mut pieces: Vec<(usize, Line)> = Vec::new(); // (group index, piece)
        let mut acts: Vec<(usize, Line)> = Vec::new(); // static line per active group
        for (gi, gr) in groups.iter().enumerate() {
            let term = &out.terms[gr.term];
            let (y0, y1) = (piece(term, m, p), piece(term, m, q));
            if y0 == 0.0 && y1 == 0.0 {
                continue;
            }
            let l = Line { y0: c(y0), y1: c(y1) };
            match gr.imp {
                TNorm::AlgebraicProduct => {
                    pieces.push((gi, Line { y0: mul(gr.w.clone(), c(y0)), y1: mul(gr.w.clone(), c(y1)) }))
                }
                _ => {
                    pieces.push((gi, l.clone()));
                    pieces.push((gi, Line { y0: gr.w.clone(), y1: gr.w.clone() }));
                }
            }
            acts.push((gi, l));
        }
        if acts.is_empty() {
            continue;
        }
        // Candidate interior points, each with the aggregate there. Where a line meets a level
        // w, its value there is w (clamped into the line's range on the strip when the point is
        // clamped): used instead of re-evaluating the line at the rounded point, which would lose
        // all relative precision for tiny strengths (the evaluator's `Pl::combine` does the same).
        let mut cand: Vec<(E, Vec<(usize, E)>)> = Vec::new();
        let range = |l: &Line| match (&l.y0, &l.y1) {
            (E::C(a), E::C(b)) => Some((a.min(*b), a.max(*b))),
            _ => None,
        };
        let known_at_level = |l: &Line, w: &E| match range(l) {
            Some((lo, hi)) => fmin(fmax(w.clone(), c(lo)), c(hi)),
            None => w.clone(),
        };
        for (gi, l) in &acts {
            if groups[*gi].imp == TNorm::Minimum && l.y0 != l.y1 {
                let w = groups[*gi].w.clone();
                let x = crossing(p, q, l, &Line { y0: w.clone(), y1: w.clone() });
                cand.push((x, vec![(*gi, known_at_level(l, &w))]));
            }
        }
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
        let aggregate_at = |g: &mut Gen, x: &E, known: &[(usize, E)]| {
            let mut y = c(0.0);
            for (gi, l) in &acts {
                let gr = &groups[*gi];
                let v = match known.iter().find(|(k, _)| k == gi) {
                    Some((_, value)) => value.clone(),
                    None => line_at(p, q, l, x),
                };
                let v = match gr.imp {
                    TNorm::AlgebraicProduct => mul(v, gr.w.clone()),
                    _ => fmin(v, gr.w.clone()),
                };
                y = fmax(y, v);
            }
            g.bind("y", y)
        };
        let mut points: Vec<(E, E)> = Vec::new();
        for (x, known) in &cand {
            let x = g.bind("k", x.clone());
            let y = aggregate_at(g, &x, known);
            points.push((x, y));
        }
        // Sorted on x by a min/max network, each point's aggregate carried with a select.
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
        let mut xs = vec![c(p)];
        let mut ys = vec![aggregate_at(g, &c(p), &[])];
        for (x, y) in points {
            xs.push(x);
            ys.push(y);
        }
        xs.push(c(q));
        ys.push(aggregate_at(g, &c(q), &[]));
        for j in 0..xs.len() - 1 {
            strips.push((xs[j].clone(), xs[j + 1].clone(), ys[j].clone(), ys[j + 1].clone()));
        }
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
