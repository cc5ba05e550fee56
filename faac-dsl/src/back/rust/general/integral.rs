//! Sampled integral defuzzifiers in generated code (`crate::eval::integral`, fuzzylite 6.0's):
//! the aggregate at `const` tables of sample points in one constant-trip loop, then the
//! defuzzifier's sums or search as selects.

use proc_macro2::{Literal, TokenStream};
use quote::quote;

use super::expr::*;
use super::{fired_b, id, shapes, snorm, tnorm, Entry, Gen};
use crate::analysis::sampling;
use crate::ir::{IntegralKind, SNorm, Sampling, TNorm, TermId};

/// The defuzzified value of output `o` from its `entries`, and when it cannot be computed (an
/// entry that fired without implication, or no aggregation: fuzzylite raises there).
pub(super) fn integral(
    g: &mut Gen,
    o: usize,
    entries: &[Entry],
    kind: IntegralKind,
    sampling: Sampling,
) -> (E, B) {
    let out = &g.sys.outputs[o];
    let xs = sampling::points(out.lo, out.hi, sampling);
    let n = xs.len();
    if n == 0 {
        return (c(f64::NAN), B::Lit(false));
    }
    let agg = out.aggregation;
    let mut fails = B::Lit(false);
    for e in entries {
        if agg.is_none() || e.implication.is_none() {
            fails = or(fails, fired_b(&e.fired));
        }
    }
    let live: Vec<&Entry> = entries.iter().filter(|e| agg.is_some() && e.implication.is_some()).collect();
    let xt = g.table("X", &xs);
    let (loop_stmts, y) = aggregate(g, o, &live, &xs);
    let yt = g.emit(&y);
    let x = quote!(#xt[i]);
    let nl = Literal::usize_unsuffixed(n);
    let ends = (xs[0], xs[n - 1]);
    let body = defuzzifier(g, kind, &loop_stmts, &yt, &x, &nl, ends);
    let res = g.fresh("res");
    let res_id = id(&res);
    g.stmts.push(quote!(let #res_id: f64 = { #body };));
    (local(&res), fails)
}

/// The loop statements that bind the memberships at sample `i` (tables when static) and the
/// aggregate at sample `i`.
fn aggregate(g: &mut Gen, o: usize, live: &[&Entry], xs: &[f64]) -> (Vec<TokenStream>, E) {
    let n_inputs = g.sys.inputs.len();
    let agg = g.sys.outputs[o].aggregation;
    let mut terms: Vec<TermId> = Vec::new();
    for e in live {
        if !terms.contains(&e.term) {
            terms.push(e.term);
        }
    }
    let mut mu: Vec<(TermId, E)> = Vec::new();
    let mut loop_stmts: Vec<TokenStream> = Vec::new();
    let mut all_static = true;
    for &t in &terms {
        let m = shapes::membership(&g.sys.outputs[o].terms[t], n_inputs, g.sem);
        let name = g.fresh("mu");
        let ident = id(&name);
        if m.is_static() {
            let vals: Vec<f64> = xs.iter().map(|&x| m.eval(x, g.sem.tolerant)).collect();
            all_static &= vals.iter().all(|v| !v.is_nan());
            let tab = g.table("MU", &vals);
            loop_stmts.push(quote!(let #ident: f64 = #tab[i];));
        } else {
            all_static = false;
            let t = g.emit(&m);
            loop_stmts.push(quote!(let #ident: f64 = #t;));
        }
        mu.push((t, local(&name)));
    }
    let mu_of = |t: TermId| mu.iter().find(|(u, _)| *u == t).map(|(_, e)| e.clone()).unwrap_or(c(0.0));
    let fast = agg == Some(SNorm::Maximum)
        && all_static
        && live.iter().all(|e| matches!(e.implication, Some(TNorm::Minimum | TNorm::AlgebraicProduct)));
    let y = if fast {
        // max over (term, implication) groups of I(μ, w), w = max of the fired degrees (masked
        // to 0, which cannot raise the max from its start at 0).
        let mut groups: Vec<(TermId, TNorm, E)> = Vec::new();
        for e in live {
            let imp = e.implication.unwrap_or(TNorm::Minimum);
            let masked = sel(fired_b(&e.fired), local(&e.degree), c(0.0));
            match groups.iter_mut().find(|(t, i, _)| *t == e.term && *i == imp) {
                Some(gr) => gr.2 = fmax(gr.2.clone(), masked),
                None => groups.push((e.term, imp, masked)),
            }
        }
        let mut y = c(0.0);
        for (t, imp, w) in groups {
            let w = g.bind("w", w);
            let v = match imp {
                TNorm::AlgebraicProduct => mul(mu_of(t), w),
                _ => fmin(mu_of(t), w),
            };
            y = fmax(y, v);
        }
        y
    } else {
        // The fold of the aggregation over the fired entries, in trigger order.
        let mut y = c(0.0);
        for e in live {
            let v = tnorm(e.implication, mu_of(e.term), local(&e.degree));
            y = sel(fired_b(&e.fired), snorm(agg, y.clone(), v), y);
        }
        y
    };
    (loop_stmts, y)
}

/// The block computing defuzzifier `kind` over the samples: the loop over `i` binds the
/// memberships (`loop_stmts`) and the aggregate `y` (tokens `yt`) at the sample `x`; `x_first`
/// and `x_last` are the first and last sample points.
fn defuzzifier(
    g: &Gen,
    kind: IntegralKind,
    loop_stmts: &[TokenStream],
    yt: &TokenStream,
    x: &TokenStream,
    nl: &Literal,
    ends: (f64, f64),
) -> TokenStream {
    let c2 = |op: Cmp, a: &str, b: &str| g.emit_b(&cmp(op, local(a), local(b)));
    let (x_first, x_last) = (lit(ends.0), lit(ends.1));
    match kind {
        IntegralKind::Centroid => quote! {
            let mut num = 0.0f64;
            let mut den = 0.0f64;
            for i in 0..#nl {
                #(#loop_stmts)*
                let y: f64 = #yt;
                num += y * #x;
                den += y;
            }
            num / den
        },
        // fuzzylite 6.0's sweep from both ends: each step adds the next sample to the side with
        // the smaller area (the left one when `≼`); the sides' counters index the samples,
        // clamped below N so that no index can fail.
        IntegralKind::Bisector => {
            bisector(&c2(Cmp::TLe, "la", "ra"), loop_stmts, yt, x, nl, (&x_first, &x_last))
        }
        // From a running maximum of −1: the first sample `≻` it (smallest) or the last `≽` it
        // (largest).
        IntegralKind::SmallestOfMaximum | IntegralKind::LargestOfMaximum => {
            let (better, start) = if kind == IntegralKind::SmallestOfMaximum {
                (c2(Cmp::TGt, "y", "m"), x_first)
            } else {
                (c2(Cmp::TGe, "y", "m"), x_last)
            };
            quote! {
                let mut m = -1.0f64;
                let mut best: f64 = #start;
                for i in 0..#nl {
                    #(#loop_stmts)*
                    let y: f64 = #yt;
                    let b: bool = #better;
                    m = sel(b, y, m);
                    best = sel(b, #x, best);
                }
                best
            }
        }
        // The midpoint of the first plateau of the maximum (fuzzylite 6.0).
        IntegralKind::MeanOfMaximum => {
            let (gt, eq, lt) = (c2(Cmp::TGt, "y", "m"), c2(Cmp::TEq, "y", "m"), c2(Cmp::TLt, "y", "m"));
            quote! {
                let mut m = -1.0f64;
                let mut smallest: f64 = #x_first;
                let mut largest: f64 = #x_last;
                let mut same = false;
                for i in 0..#nl {
                    #(#loop_stmts)*
                    let y: f64 = #yt;
                    let x: f64 = #x;
                    let up: bool = #gt;
                    let flat = !up & same & #eq;
                    let down = !up & !flat & #lt;
                    smallest = sel(up, x, smallest);
                    largest = sel(up | flat, x, largest);
                    m = sel(up, y, m);
                    same = up | (same & !down);
                }
                0.5 * (largest + smallest)
            }
        }
    }
}

/// The bisector's sweep over the sampled aggregate (see `defuzzifier`).
fn bisector(
    take_left: &TokenStream,
    loop_stmts: &[TokenStream],
    yt: &TokenStream,
    x: &TokenStream,
    nl: &Literal,
    (x_first, x_last): (&TokenStream, &TokenStream),
) -> TokenStream {
    quote! {
        let mut ys = [0.0f64; #nl];
        let mut xs = [0.0f64; #nl];
        for i in 0..#nl {
            #(#loop_stmts)*
            ys[i] = #yt;
            xs[i] = #x;
        }
        let last = #nl - 1;
        let (mut left, mut right) = (0usize, 0usize);
        let (mut la, mut ra) = (0.0f64, 0.0f64);
        let (mut xl, mut xr) = (#x_first, #x_last);
        for step in 0..#nl {
            let _ = step;
            let take_left: bool = #take_left;
            let li = left.min(last);
            let ri = last - right.min(last);
            xl = sel(take_left, xs[li], xl);
            la = sel(take_left, la + ys[li], la);
            xr = sel(take_left, xr, xs[ri]);
            ra = sel(take_left, ra, ra + ys[ri]);
            left += take_left as usize;
            right += (!take_left) as usize;
        }
        (la * xr + ra * xl) / (la + ra)
    }
}
