//! The lattice kernel: the closed-form code of a map that fits it
//! ([`crate::analysis::lattice`]: two clamped triangle inputs, one triangle output, exact
//! semantics, min/min/max, a centroid): today's FAAC map functions, unchanged.
//!
//! The map becomes a branch-free, constant-time function (no `if`, `match`, `while`, `loop`,
//! `&&`, `||`, `?` or `return`):
//! - clamping and memberships are `f64::max` / `f64::min` arithmetic (never `clamp`, which
//!   asserts), rule strengths are `min`, per-output-term strengths are `max`;
//! - `Exact` centroids are computed in closed form, specialised to the output geometry known at
//!   compile time: a closed form per term when the output terms form a uniform partition of the
//!   output universe (derived in the documentation of `exact_uniform`), otherwise the general
//!   breakpoint scheme (see `exact_general`);
//! - `Samples(n)` and `Midpoint(n)` tabulate the sample points and every output term's membership
//!   at them as `const` arrays and accumulate with ONE constant-trip loop
//!   `for i in 0..N { ... }` whose body is straight-line code. It is the only loop the generator
//!   ever emits, and the branch-freedom check (`tests/tests/it/branch_free.rs`) allows exactly this
//!   form;
//! - the NaN rule and the empty-aggregate fallback are arithmetic:
//!   `(num + poison + fallback·e) / (den + e)` with `e` = 1 if nothing fired (`den == 0`; the
//!   uniform closed form tests `max_k w_k == 0`, equivalent and off the path to the division)
//!   and `poison` NaN (a bit mask of the inputs' `is_nan`) or +0.0. A select of the fallback would let LLVM branch
//!   around the division (it did, with bit-mask selects); `.ci/steps/branch_free_asm.sh` checks
//!   the machine code.

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

use super::lit;
use crate::analysis::lattice::{Axis, Lattice, Tri};
use crate::analysis::sampling;
use crate::ir::{Program, Sampling};

/// Membership of `x` (an identifier) in triangle `t`, as a branch-free expression. When the
/// input is clamped to `[lo, hi]`, slopes that cannot be the minimum there and `max(0, ·)` that
/// cannot bite are left out.
fn membership(t: &Tri, x: &Ident, lo: f64, hi: f64, clamped: bool) -> TokenStream {
    let (a, c) = (lit(t.a), lit(t.c));
    let (ra, rc) = (lit(1.0 / (t.b - t.a)), lit(1.0 / (t.c - t.b)));
    let left = quote!((#x - #a) * #ra);
    let right = quote!((#c - #x) * #rc);
    let use_left = !(clamped && t.b <= lo);
    let use_right = !(clamped && t.b >= hi);
    let left_nonneg = clamped && t.a <= lo;
    let right_nonneg = clamped && t.c >= hi;
    let (expr, nonneg) = match (use_left, use_right) {
        (true, true) => (quote!((#left).fmin(#right)), left_nonneg && right_nonneg),
        (true, false) if left_nonneg => return left,
        (false, true) if right_nonneg => return right,
        (true, false) => (quote!((#left)), false),
        (false, true) => (quote!((#right)), false),
        (false, false) => (quote!(1.0f64), true),
    };
    if nonneg {
        expr
    } else {
        quote!(#expr.fmax(0.0f64))
    }
}

/// The hat membership of term `k` of a uniform partition of `n` terms at the normalised input
/// `t`, whose peaks lie at `t = offset + k`: the `min` of the two slopes `t − (offset + k − 1)`
/// and `(offset + k + 1) − t` (two independent subtractions, then one `min`: a short dependency
/// chain); it is negative outside the triangle and clamped later. On a clamped input
/// `t ∈ [offset, offset + n − 1]`, so the end terms need no `abs`.
fn hat(t: &Ident, k: usize, n: usize, offset: f64, clamped: bool) -> TokenStream {
    match (clamped, k) {
        (true, 0) => {
            let one_above = lit(1.0 + offset);
            quote!(#one_above - #t)
        }
        (true, k) if k == n - 1 => {
            let one_below = lit(offset + (n - 2) as f64);
            quote!(#t - #one_below)
        }
        _ => {
            let (left_foot, right_foot) = (lit(offset + k as f64 - 1.0), lit(offset + k as f64 + 1.0));
            quote!((#t - #left_foot).fmin(#right_foot - #t))
        }
    }
}

/// The strength of one output term: `max` over its rule cells `(i, j)` of `min(m0_i, m1_j)`, or
/// `None` if no rule has that consequent.
///
/// Rules are factored by the distributive law `max(min(a, b), min(a, c)) = min(a, max(b, c))`:
/// the cells are grouped by row (and, separately, by column), groups with the same set of
/// partners are merged, and each group costs one `min` of two `max` chains. The cheaper of the
/// two groupings is emitted. Min and max return one of their operands, so the factored form is
/// bit-for-bit equal to the flat one.
fn strength(cells: &[(usize, usize)]) -> Option<TokenStream> {
    if cells.is_empty() {
        return None;
    }
    // Groups `(own indices, partner indices)` when grouping on coordinate `axis`.
    let groups = |axis: usize| {
        let mut by_own: Vec<(usize, Vec<usize>)> = Vec::new();
        for &(i, j) in cells {
            let (own, other) = if axis == 0 { (i, j) } else { (j, i) };
            match by_own.iter_mut().find(|(o, _)| *o == own) {
                Some((_, partners)) => partners.push(other),
                None => by_own.push((own, vec![other])),
            }
        }
        let mut merged: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
        for (own, partners) in by_own {
            match merged.iter_mut().find(|(_, p)| *p == partners) {
                Some((owns, _)) => owns.push(own),
                None => merged.push((vec![own], partners)),
            }
        }
        merged
    };
    let cost = |g: &[(Vec<usize>, Vec<usize>)]| -> usize {
        g.iter().map(|(o, p)| o.len() + p.len() - 1).sum::<usize>() + g.len() - 1
    };
    let (by_row, by_col) = (groups(0), groups(1));
    let (axis, chosen) = if cost(&by_col) < cost(&by_row) { (1, by_col) } else { (0, by_row) };
    let ident = |input: usize, k: usize| format_ident!("m{}_{}", input, k);
    let terms = chosen.iter().map(|(owns, partners)| {
        let own = max_chain(owns.iter().map(|&o| ident(axis, o)));
        let other = max_chain(partners.iter().map(|&p| ident(1 - axis, p)));
        quote!(#own.fmin(#other))
    });
    Some(sum_max(terms))
}

/// `a.fmax(b).fmax(c)…` of identifiers (a method chain: valid as receiver and as argument).
fn max_chain(ids: impl Iterator<Item = Ident>) -> TokenStream {
    sum_max(ids.map(|id| quote!(#id)))
}

/// The function of the lattice map `l` with the centroid's sampling `sampling`.
pub fn map_fn(l: &Lattice<'_>, sampling: Sampling) -> TokenStream {
    let vars = [&l.inputs[0], &l.inputs[1]];
    let out = &l.output;
    // The parameters keep the inputs' names; the body reads them once, into `input0` and
    // `input1`, before any local is bound, so that no input name can shadow a local of the
    // kernel (`x0`, `poison`, …) or be shadowed by one.
    let [a0, a1] = arg_idents(vars[0].name, vars[1].name);
    let args = [format_ident!("input0"), format_ident!("input1")];
    let mut body = Vec::new();
    // With a uniform input partition the memberships are the hats `1 − |t − k|` on the
    // normalised input `t`, left unclamped below zero; `max(0, ·)` is then applied once per output
    // strength instead of once per membership, which is exact because `max(0, ·)` commutes with
    // min and max (see `strength`).
    let mut raw = false;
    for j in 0..2 {
        raw |= input_memberships(l, j, vars[j], &args[j], &mut body);
    }
    let (strengths, active) = output_strengths(l, raw);
    body.extend(strengths);
    body.push(defuzz_sums(out, &active, sampling));
    let result = result_expr(l.default);
    let name = format_ident!("{}", crate::analysis::names::ident(&l.system.name));
    let (i0, i1) = (&args[0], &args[1]);
    let doc = format!(
        "Map `{}`, defuzzifier `{:?}`; branch-free and constant-time. NaN in, NaN out.",
        Program::signature(l.system),
        sampling
    );
    quote! {
        #[doc = #doc]
        #[allow(unused_variables, reason = "generated: an input may feed no rule")]
        pub fn #name(#a0: f64, #a1: f64) -> f64 {
            let (#i0, #i1) = (#a0, #a1);
            // NaN if an input is NaN, else +0.0 (a bit mask, read before clamping, which would
            // swallow a NaN); added to the numerator, so NaN in, NaN out.
            let poison = f64::from_bits(
                ((#i0.is_nan() | #i1.is_nan()) as u64).wrapping_neg() & f64::NAN.to_bits(),
            );
            #(#body)*
            // The empty-aggregate fallback is arithmetic, not a select, so that the compiler cannot
            // turn it into a branch around the division. Nothing fired iff den == 0 (then num == 0
            // too): (0 + fallback) / (0 + 1) is the fallback, otherwise (num + 0) / (den + 0) the
            // centroid.
            #result
        }
    }
}

/// The parameters of a two-input map's function: the inputs' names through the one sanitiser
/// ([`crate::analysis::names::ident`]), the second with `_2` appended if both give one name.
pub(crate) fn arg_idents(a: &str, b: &str) -> [Ident; 2] {
    let (a, b) = (crate::analysis::names::ident(a), crate::analysis::names::ident(b));
    let b = if a == b { format!("{b}_2") } else { b };
    [format_ident!("{}", a), format_ident!("{}", b)]
}

/// The statements of input `j` (variable `v`, argument `arg`): `x{j}` clamped to the universe,
/// the normalised `t{j}` of a uniform partition, and the membership `m{j}_{k}` of every term
/// some rule reads. True if they are raw hats (see [`map_fn`]).
fn input_memberships(
    l: &Lattice<'_>,
    j: usize,
    v: &Axis<'_>,
    arg: &Ident,
    body: &mut Vec<TokenStream>,
) -> bool {
    let clamped = true;
    let x = format_ident!("x{}", j);
    let (lo, hi) = (lit(v.lo), lit(v.hi));
    body.push(if clamped { quote!(let #x = #arg.fmax(#lo).fmin(#hi);) } else { quote!(let #x = #arg;) });
    let uniform = uniform_partition(v);
    // The normalised input t has its peaks at `offset + k`: `t = x·(1/h)` (offset lo/h)
    // when the universe lies within 16 spacings of zero (one operation less, and
    // the rounding of x/h stays below 16 ulp of a membership), else `(x − lo)·(1/h)` (offset 0).
    let inv_h_value = (v.terms.len() - 1) as f64 / (v.hi - v.lo);
    let near_zero = v.lo.abs().max(v.hi.abs()) * inv_h_value <= 16.0;
    let offset = if near_zero { v.lo * inv_h_value } else { 0.0 };
    if uniform {
        let t = format_ident!("t{}", j);
        let inv_h = lit(inv_h_value);
        body.push(if near_zero {
            quote!(let #t = #x * #inv_h;)
        } else {
            quote!(let #t = (#x - #lo) * #inv_h;)
        });
    }
    let mut raw = false;
    for (k, tri) in v.terms.iter().enumerate() {
        let (n0, n1) = (l.inputs[0].terms.len(), l.inputs[1].terms.len());
        let used = (0..n0 * n1).any(|cell| l.cells[cell].is_some() && [cell / n1, cell % n1][j] == k);
        if !used {
            continue;
        }
        let mu = format_ident!("m{}_{}", j, k);
        let e = if uniform {
            raw = true;
            hat(&format_ident!("t{}", j), k, v.terms.len(), offset, clamped)
        } else {
            membership(tri, &x, v.lo, v.hi, clamped)
        };
        body.push(quote!(let #mu = #e;));
    }
    raw
}

/// The statements `w{k}` of every output term's strength (the max over the rules with that
/// consequent of min(μ0, μ1), floored at zero if the memberships are `raw` hats), and which
/// terms some rule has as consequent.
fn output_strengths(l: &Lattice<'_>, raw: bool) -> (Vec<TokenStream>, Vec<bool>) {
    let mut stmts = Vec::new();
    let mut active = vec![false; l.output.terms.len()];
    let (n0, n1) = (l.inputs[0].terms.len(), l.inputs[1].terms.len());
    for (k, is_active) in active.iter_mut().enumerate() {
        let w = format_ident!("w{}", k);
        let cells: Vec<(usize, usize)> = (0..n0 * n1)
            .filter(|&cell| l.cells[cell] == Some(k))
            .map(|cell| (cell / n1, cell % n1))
            .collect();
        *is_active = !cells.is_empty();
        let e = match strength(&cells) {
            Some(e) if raw => quote!(#e.fmax(0.0f64)),
            Some(e) => e,
            None => quote!(0.0f64),
        };
        stmts.push(quote!(let #w = #e;));
    }
    (stmts, active)
}

/// The defuzzifier's statements. Every defuzzifier body defines `num`, `empty` (1 if nothing
/// fired, else 0) and `divisor = den + empty`; the uniform closed form computes `empty` from the
/// strengths and folds it into its sum of areas, which keeps the compare off the path to the
/// division.
fn defuzz_sums(out: &Axis<'_>, active: &[bool], sampling: Sampling) -> TokenStream {
    match sampling {
        Sampling::Exact if uniform_partition(out) => exact_uniform(out, active),
        Sampling::Exact => exact_general(out, active),
        s => sampled(out, active, sampling::points(out.lo, out.hi, s)),
    }
}

/// The map's result: the centroid, or `fallback` if nothing fired, NaN if an input is NaN.
fn result_expr(fallback_value: f64) -> TokenStream {
    if fallback_value == 0.0 {
        quote!((num + poison) / divisor)
    } else {
        let fallback = lit(fallback_value);
        quote!(((num + poison) + #fallback * empty) / divisor)
    }
}

/// True if the output terms form a uniform partition of the output universe: peaks at
/// `lo + k·h`, feet at the neighbouring peaks, `h = (hi − lo)/(n − 1)`.
fn uniform_partition(v: &Axis<'_>) -> bool {
    let n = v.terms.len();
    if n < 2 {
        return false;
    }
    let h = (v.hi - v.lo) / (n - 1) as f64;
    let tol = 1e-12 * (v.hi - v.lo);
    v.terms.iter().enumerate().all(|(k, t)| {
        let p = v.lo + k as f64 * h;
        (t.b - p).abs() <= tol && (t.a - (p - h)).abs() <= tol && (t.c - (p + h)).abs() <= tol
    })
}

/// `num` and `den` of the exact centroid over a uniform partition, in closed form per term.
///
/// Strip by strip: on `[p_k, p_k+1]` only terms k and k+1 are non-zero; with
/// `a = w_k`, `b = w_k+1`, `c = min(a, b, ½)` the area in units of h is
/// `(a − a²/2) + (b − b²/2) − (c − c²)` and the first moment `p_k·area + h·M` with
/// `M = (1 − (1 − a)³)/6 + (b/2 − b³/6) − (c − c²)/2`. Summing the strips and collecting the
/// terms of each w_k (with `q = w − w²/2`, `r = w/2 − w²/2 + w³/6`, `o_k = c_k − c_k²`):
/// - an interior term contributes area `2q` and moment `2·p_k·q` (its clipped triangle is
///   symmetric about p_k);
/// - the first term area `q` and moment `p_0·q + h·r`, the last area `q` and moment
///   `p_n−1·q − h·r` (the half triangles inside the universe);
/// - each pair of neighbours removes its overlap: area `o_k`, moment `(p_k + h/2)·o_k`.
///
/// The common factor h cancels in the centroid.
fn exact_uniform(v: &Axis<'_>, active: &[bool]) -> TokenStream {
    let n = v.terms.len();
    let h = (v.hi - v.lo) / (n - 1) as f64;
    let mut stmts = Vec::new();
    let mut nums: Vec<TokenStream> = Vec::new();
    let mut dens: Vec<TokenStream> = Vec::new();
    // Every term is folded into one polynomial in w (or c) with compile-time coefficients, so
    // that no leaf of the two sums needs a further multiplication.
    for k in (0..n).filter(|&k| active[k]) {
        let w = format_ident!("w{}", k);
        let (area, moment) = (format_ident!("area{}", k), format_ident!("moment{}", k));
        let p = v.terms[k].b;
        if k == 0 || k == n - 1 {
            // area q = (w/2)(2 − w); moment p·q ± h·r = A·w + w²·(B + C·w) (Estrin's scheme: the
            // two leaves are 1 and 3 multiplications deep instead of 5 in Horner's).
            let s = if k == 0 { 1.0 } else { -1.0 };
            let (a, b, c) = (lit(p + s * h / 2.0), lit(-(p + s * h) / 2.0), lit(s * h / 6.0));
            let linear = format_ident!("moment{}_linear", k);
            stmts.push(quote! {
                let #area = (0.5f64 * #w) * (2.0f64 - #w);
                let #linear = #a * #w;
                let #moment = (#w * #w) * (#b + #c * #w);
            });
            nums.push(quote!(#linear));
            nums.push(quote!(#moment));
        } else {
            // area 2q = w(2 − w); moment 2p·q = (p·w)(2 − w).
            stmts.push(quote!(let #area = #w * (2.0f64 - #w);));
            if p != 0.0 {
                let pl = lit(p);
                stmts.push(quote!(let #moment = (#pl * #w) * (2.0f64 - #w);));
                nums.push(quote!(#moment));
            }
        }
        dens.push(quote!(#area));
    }
    for k in (0..n - 1).filter(|&k| active[k] && active[k + 1]) {
        let (a, b) = (format_ident!("w{}", k), format_ident!("w{}", k + 1));
        let (c, area, moment) =
            (format_ident!("c{}", k), format_ident!("cut{}", k), format_ident!("cut_moment{}", k));
        // The overlap removes area c − c² = −c(c − 1) and moment (p_k + h/2)(c − c²).
        let kl = lit(v.terms[k].b + 0.5 * h);
        stmts.push(quote! {
            let #c = #a.fmin(#b).fmin(0.5f64);
            let #area = #c * (#c - 1.0f64);
            let #moment = (#kl * #c) * (#c - 1.0f64);
        });
        dens.push(quote!(#area));
        nums.push(quote!(#moment));
    }
    // Nothing fired iff every strength is 0 (then every area is 0); the maximum is known long
    // before the sum of areas, and `empty` joins that sum as one more leaf.
    let strongest = sum_max((0..n).filter(|&k| active[k]).map(|k| {
        let w = format_ident!("w{}", k);
        quote!(#w)
    }));
    dens.push(quote!(empty));
    let num = sum(nums.into_iter());
    let divisor = sum(dens.into_iter());
    quote! {
        #(#stmts)*
        let empty = ((#strongest == 0.0f64) as u8) as f64;
        let num = #num;
        let divisor = #divisor;
    }
}

/// The strip statements followed by `let num = Σ moments; let den = Σ areas;`.
fn centroid_sums(
    stmts: &[TokenStream],
    nums: &[proc_macro2::Ident],
    dens: &[proc_macro2::Ident],
) -> TokenStream {
    let num = sum(nums.iter().map(|i| quote!(#i)));
    let den = sum(dens.iter().map(|i| quote!(#i)));
    let empty = empty_from_den();
    quote! {
        #(#stmts)*
        let num = #num;
        let den = #den;
        #empty
    }
}

/// `empty` and `divisor` from a computed `den` (see `map_fn`).
fn empty_from_den() -> TokenStream {
    quote! {
        let empty = ((den == 0.0f64) as u8) as f64;
        let divisor = den + empty;
    }
}

/// `t1 + t2 + …` as a balanced tree `(t1 + t2) + (t3 + t4)`, so that the dependency chain is
/// log₂ n additions deep instead of n − 1 (the compiler may not reassociate float additions).
fn sum(terms: impl Iterator<Item = TokenStream>) -> TokenStream {
    let terms: Vec<TokenStream> = terms.collect();
    balanced(&terms, &|l, r| quote!((#l + #r))).map_or_else(|| quote!(0.0f64), strip_parens)
}

/// Removes one pair of enclosing parentheses, if the tokens are exactly one parenthesised group.
fn strip_parens(tokens: TokenStream) -> TokenStream {
    let mut it = tokens.clone().into_iter();
    match (it.next(), it.next()) {
        (Some(proc_macro2::TokenTree::Group(g)), None)
            if g.delimiter() == proc_macro2::Delimiter::Parenthesis =>
        {
            g.stream()
        }
        _ => tokens,
    }
}

/// `join` applied as a balanced binary tree over `items` (`None` if empty).
fn balanced(
    items: &[TokenStream],
    join: &dyn Fn(TokenStream, TokenStream) -> TokenStream,
) -> Option<TokenStream> {
    match items.len() {
        0 => None,
        1 => Some(items[0].clone()),
        n => {
            let (left, right) = items.split_at(n / 2);
            Some(join(balanced(left, join)?, balanced(right, join)?))
        }
    }
}

use quote::ToTokens;

/// The linear piece of a term on an elementary interval.
#[derive(Debug, Clone, Copy)]
enum Piece {
    /// μ = (y − a)/(b − a).
    Rising(Tri),
    /// μ = (c − y)/(c − b).
    Falling(Tri),
}

impl Piece {
    /// μ at a compile-time point.
    fn at(self, y: f64) -> f64 {
        match self {
            Piece::Rising(t) => (y - t.a) / (t.b - t.a),
            Piece::Falling(t) => (t.c - y) / (t.c - t.b),
        }
    }

    /// Tokens of μ at a runtime point `y` (an operand, not a method receiver).
    fn at_tokens(self, y: &Ident) -> TokenStream {
        match self {
            Piece::Rising(t) => {
                let (a, r) = (lit(t.a), lit(1.0 / (t.b - t.a)));
                quote!((#y - #a) * #r)
            }
            Piece::Falling(t) => {
                let (c, r) = (lit(t.c), lit(1.0 / (t.c - t.b)));
                quote!((#c - #y) * #r)
            }
        }
    }

    /// Tokens of the point where μ equals the runtime level `w`.
    fn inverse_tokens(self, w: &TokenStream) -> TokenStream {
        match self {
            Piece::Rising(t) => {
                let (a, d) = (lit(t.a), lit(t.b - t.a));
                quote!((#a + #w * #d))
            }
            Piece::Falling(t) => {
                let (c, d) = (lit(t.c), lit(t.c - t.b));
                quote!((#c - #w * #d))
            }
        }
    }

    /// Slope and intercept: μ = s·y + q.
    fn line(self) -> (f64, f64) {
        match self {
            Piece::Rising(t) => (1.0 / (t.b - t.a), -t.a / (t.b - t.a)),
            Piece::Falling(t) => (-1.0 / (t.c - t.b), t.c / (t.c - t.b)),
        }
    }
}

/// `num` and `den` of the exact centroid for any triangle geometry.
///
/// The output universe is split at the term vertices into elementary intervals `[u, v]`; on each,
/// every term is zero or one line L_k, and the aggregate is `max_k min(w_k, L_k(y))`. Its
/// breakpoints inside `[u, v]` are among: the points where a line L_k meets a level w_m (its own
/// cut point for m = k), clamped into `[u, v]` with min/max, and the fixed crossings of two lines.
/// They are sorted by a fixed min/max sorting network, the aggregate is evaluated at each, and
/// since it is linear between consecutive sorted breakpoints the trapezoid area and moment
/// formulas are exact strip by strip.
fn exact_general(v: &Axis<'_>, active: &[bool]) -> TokenStream {
    let mut cuts: Vec<f64> = vec![v.lo, v.hi];
    for (k, t) in v.terms.iter().enumerate() {
        if active[k] {
            cuts.extend([t.a, t.b, t.c].into_iter().filter(|&y| y > v.lo && y < v.hi));
        }
    }
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let mut sums = Strips::default();
    for pair in cuts.windows(2) {
        let (u, w_end) = (pair[0], pair[1]);
        let mid = 0.5 * (u + w_end);
        let pieces: Vec<(usize, Piece)> = v
            .terms
            .iter()
            .enumerate()
            .filter(|&(k, t)| active[k] && mid > t.a && mid < t.c)
            .map(|(k, t)| (k, if mid < t.b { Piece::Rising(*t) } else { Piece::Falling(*t) }))
            .collect();
        if !pieces.is_empty() {
            sums.strip(&pieces, u, w_end);
        }
    }
    centroid_sums(&sums.stmts, &sums.nums, &sums.dens)
}

/// The statements of [`exact_general`] and the identifiers of its strips' moments and areas,
/// with the counter that numbers its fresh identifiers (`y1`, `g2`, ...) in order of creation.
#[derive(Default)]
struct Strips {
    stmts: Vec<TokenStream>,
    nums: Vec<Ident>,
    dens: Vec<Ident>,
    counter: usize,
}

impl Strips {
    /// A fresh identifier `{prefix}{n}`.
    fn fresh(&mut self, prefix: &str) -> Ident {
        self.counter += 1;
        format_ident!("{}{}", prefix, self.counter)
    }

    /// Area and moment of the aggregate on one elementary interval `[u, w_end]`, on which the
    /// active terms are the lines `pieces`: the candidate breakpoints, sorted, then one
    /// trapezoid between each two consecutive ones (the ends included).
    fn strip(&mut self, pieces: &[(usize, Piece)], u: f64, w_end: f64) {
        let (ul, vl) = (lit(u), lit(w_end));
        let mut points = self.level_points(pieces, u, w_end);
        self.crossing_points(pieces, u, w_end, &mut points);
        self.sort_points(&mut points);
        let mut xs: Vec<Ident> = Vec::new();
        let mut gs: Vec<Ident> = Vec::new();
        let (y_u, g_u) = (self.fresh("y"), self.fresh("g"));
        let gu = aggregate_at(pieces, u);
        self.stmts.push(quote!(let #y_u = #ul; let #g_u = #gu;));
        xs.push(y_u);
        gs.push(g_u);
        for (y, g) in points {
            xs.push(y);
            gs.push(g);
        }
        let (y_v, g_v) = (self.fresh("y"), self.fresh("g"));
        let gv = aggregate_at(pieces, w_end);
        self.stmts.push(quote!(let #y_v = #vl; let #g_v = #gv;));
        xs.push(y_v);
        gs.push(g_v);
        self.trapezoids(&xs, &gs);
    }

    /// The points where a piece meets a strength level (its own cut point for its own strength),
    /// clamped into `[u, w_end]`, each with the aggregate there. At the point where piece k
    /// meets level w_m the value of L_k is w_m itself (clamped to L_k's range on [u, v] when the
    /// point is clamped), used instead of re-evaluating L_k at the rounded point, which would
    /// lose all relative precision for tiny strengths.
    fn level_points(&mut self, pieces: &[(usize, Piece)], u: f64, w_end: f64) -> Vec<(Ident, Ident)> {
        let (ul, vl) = (lit(u), lit(w_end));
        let mut points = Vec::new();
        for (pi, &(k, piece)) in pieces.iter().enumerate() {
            let wk = format_ident!("w{}", k);
            let (at_u, at_v) = (piece.at(u).clamp(0.0, 1.0), piece.at(w_end).clamp(0.0, 1.0));
            let (lmin, lmax) = (lit(at_u.min(at_v)), lit(at_u.max(at_v)));
            for &(m, _) in pieces {
                let wm = format_ident!("w{}", m).into_token_stream();
                let (y, g) = (self.fresh("y"), self.fresh("g"));
                let inv = piece.inverse_tokens(&wm);
                let own = quote!(#wk.fmin(#wm.fmax(#lmin).fmin(#lmax)));
                let agg = sum_max(std::iter::once(own).chain(capped_at(pieces, &y, pi)));
                self.stmts.push(quote!(let #y = #inv.fmax(#ul).fmin(#vl); let #g = #agg;));
                points.push((y, g));
            }
        }
        points
    }

    /// The fixed crossings of two pieces inside `(u, w_end)`, each with the aggregate there.
    fn crossing_points(
        &mut self,
        pieces: &[(usize, Piece)],
        u: f64,
        w_end: f64,
        points: &mut Vec<(Ident, Ident)>,
    ) {
        for (i, &(_, p)) in pieces.iter().enumerate() {
            for &(_, q) in &pieces[i + 1..] {
                let ((s1, q1), (s2, q2)) = (p.line(), q.line());
                if s1 != s2 {
                    let y = (q2 - q1) / (s1 - s2);
                    if y > u && y < w_end {
                        let (id, g) = (self.fresh("y"), self.fresh("g"));
                        let (yl, agg) = (lit(y), aggregate_at(pieces, y));
                        self.stmts.push(quote!(let #id = #yl; let #g = #agg;));
                        points.push((id, g));
                    }
                }
            }
        }
    }

    /// Sorts the points on y with a sorting network (Batcher's odd-even merge sort), carrying
    /// each point's aggregate with a bit-mask select.
    fn sort_points(&mut self, points: &mut [(Ident, Ident)]) {
        for (i, j) in sorting_network(points.len()) {
            let (ylo, yhi, glo, ghi, swap) =
                (self.fresh("s"), self.fresh("s"), self.fresh("h"), self.fresh("h"), self.fresh("swap"));
            let ((yi, gi), (yj, gj)) = (&points[i], &points[j]);
            self.stmts.push(quote! {
                let #swap = ((#yi > #yj) as u64).wrapping_neg();
                let #ylo = #yi.fmin(#yj);
                let #yhi = #yi.fmax(#yj);
                let #glo = f64::from_bits((#gj.to_bits() & #swap) | (#gi.to_bits() & !#swap));
                let #ghi = f64::from_bits((#gi.to_bits() & #swap) | (#gj.to_bits() & !#swap));
            });
            points[i] = (ylo, glo);
            points[j] = (yhi, ghi);
        }
    }

    /// Area and moment of the trapezoid between each two consecutive sorted breakpoints `xs`
    /// (the aggregate is linear between them, with the values `gs` at them).
    fn trapezoids(&mut self, xs: &[Ident], gs: &[Ident]) {
        for s in 0..xs.len() - 1 {
            let (x0, x1, g0, g1) = (&xs[s], &xs[s + 1], &gs[s], &gs[s + 1]);
            let (a, mo) = (self.fresh("a"), self.fresh("mo"));
            self.stmts.push(quote! {
                let #a = (#x1 - #x0) * (#g0 + #g1) * 0.5f64;
                let #mo = (#x1 - #x0) * (#x0 * (2.0f64 * #g0 + #g1) + #x1 * (#g0 + 2.0f64 * #g1)) * (1.0f64 / 6.0f64);
            });
            self.dens.push(a);
            self.nums.push(mo);
        }
    }
}

/// min(w_k, L_k(y)) of every piece but `skip`, at a runtime point `y`.
fn capped_at(pieces: &[(usize, Piece)], y: &Ident, skip: usize) -> Vec<TokenStream> {
    pieces
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != skip)
        .map(|(_, &(k, piece))| {
            let w = format_ident!("w{}", k);
            let l = piece.at_tokens(y);
            quote!(#w.fmin(#l))
        })
        .collect()
}

/// The aggregate max_k min(w_k, L_k(y)) at a compile-time point `y`.
fn aggregate_at(pieces: &[(usize, Piece)], y: f64) -> TokenStream {
    sum_max(pieces.iter().map(|&(k, piece)| {
        let w = format_ident!("w{}", k);
        let l = lit(piece.at(y).clamp(0.0, 1.0));
        quote!(#w.fmin(#l))
    }))
}

/// `max` of the terms as a balanced tree of `fmax` calls (exact in any order; the tree keeps the
/// dependency chain short). Every term must be valid as a method receiver.
fn sum_max(terms: impl Iterator<Item = TokenStream>) -> TokenStream {
    let terms: Vec<TokenStream> = terms.collect();
    balanced(&terms, &|l, r| quote!(#l.fmax(#r))).unwrap_or_else(|| quote!(0.0f64))
}

/// Comparators `(i, j)`, `i < j`, of a sorting network for `n` elements: Batcher's odd–even
/// merge sort for the next power of two, keeping only comparators within `0..n` (valid because
/// the missing elements can be taken as +∞, which no comparator moves).
fn sorting_network(n: usize) -> Vec<(usize, usize)> {
    let size = n.next_power_of_two();
    let mut out = Vec::new();
    let mut p = 1;
    while p < size {
        let mut k = p;
        while k >= 1 {
            let mut j = k % p;
            while j + k < size {
                for i in 0..k.min(size - j - k) {
                    let (a, b) = (i + j, i + j + k);
                    if a / (2 * p) == b / (2 * p) && a < n && b < n {
                        out.push((a, b));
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

/// `num` and `den` of a sampled centroid at the compile-time points `ys`: const tables of the
/// points and of every active term's membership there, one constant-trip loop.
fn sampled(v: &Axis<'_>, active: &[bool], ys: Vec<f64>) -> TokenStream {
    let count = ys.len();
    let y_lits = ys.iter().map(|&y| lit(y));
    let mut tables = Vec::new();
    let mut aggs = Vec::new();
    for (k, t) in v.terms.iter().enumerate() {
        if !active[k] {
            continue;
        }
        let table = format_ident!("MU{}", k);
        let values = ys.iter().map(|&y| lit(((y - t.a) / (t.b - t.a)).min((t.c - y) / (t.c - t.b)).max(0.0)));
        tables.push(quote!(const #table: [f64; #count] = [#(#values),*];));
        let w = format_ident!("w{}", k);
        aggs.push(quote!(#w.fmin(#table[i])));
    }
    let agg = sum_max(aggs.into_iter());
    let empty = empty_from_den();
    quote! {
        const YS: [f64; #count] = [#(#y_lits),*];
        #(#tables)*
        let mut num = 0.0f64;
        let mut den = 0.0f64;
        for i in 0..#count {
            let g = #agg;
            num += YS[i] * g;
            den += g;
        }
        #empty
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sorting_network_sorts_every_permutation_pattern() {
        // 0-1 principle: a comparator network sorts everything iff it sorts every 0-1 input.
        for n in 0..=9 {
            let net = sorting_network(n);
            for bits in 0u32..(1 << n) {
                let mut v: Vec<u32> = (0..n).map(|i| (bits >> i) & 1).collect();
                for &(i, j) in &net {
                    let (a, b) = (v[i].min(v[j]), v[i].max(v[j]));
                    v[i] = a;
                    v[j] = b;
                }
                assert!(v.windows(2).all(|w| w[0] <= w[1]), "n = {n}, bits = {bits:b}");
            }
        }
    }
}
