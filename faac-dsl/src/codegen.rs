//! The code generator: a checked [`ir::Program`] in, the Rust tokens of one module out.
//!
//! `faac-macros` calls [`generate`] from `include_fz!`; `faac emit` pretty-prints the same tokens.
//! The generated module is self-contained: it uses only `core` float operations and constants,
//! allocates nothing and references nothing from this crate.
//!
//! Every map becomes a branch-free, constant-time function (no `if`, `match`, `while`, `loop`,
//! `&&`, `||`, `?` or `return`):
//! - clamping and memberships are `f64::max` / `f64::min` arithmetic (never `clamp`, which
//!   asserts), rule strengths are `min`, per-output-term strengths are `max`;
//! - `Exact` centroids are computed in closed form, specialised to the output geometry known at
//!   compile time: the uniform-partition formulas of `fuzzy.md` §3 when the output terms form a
//!   uniform partition of the output universe, otherwise the general breakpoint scheme (see
//!   [`exact_general`]);
//! - `Samples(n)` and `Midpoint(n)` tabulate the sample points and every output term's membership
//!   at them as `const` arrays and accumulate with ONE constant-trip loop
//!   `for i in 0..N { ... }` whose body is straight-line code. It is the only loop the generator
//!   ever emits, and the branch-freedom check (`tests/tests/branch_free.rs`) allows exactly this
//!   form;
//! - the NaN rule and the empty-aggregate fallback are arithmetic, not selects:
//!   `((num + fallback·e)·k) / ((den + e)·k)` with `e = (den == 0) as f64` and
//!   `k = 1 − (an input is NaN) as f64` (0/0 is NaN). A select there would let LLVM branch around
//!   the division (it did, with bit-mask selects); `.ci/steps/branch_free_asm.sh` checks the
//!   machine code.

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::ir::{self, Defuzz, OutOfRange, Program, Triangle, Variable};
use crate::schema;

/// What [`generate`] needs besides the program.
#[derive(Debug, Clone, PartialEq)]
pub struct CodegenOptions {
    /// Name of the generated module (`faac` for `rules/faac.fz`).
    pub module_name: String,
    /// The source path as written by the user, emitted as `SOURCE`.
    pub source_path: String,
    /// Absolute path of the source file; when set, the module contains
    /// `const _: &str = include_str!(PATH);` so that editing the file rebuilds the crate.
    pub include_path: Option<String>,
    /// Replaces the defuzzifier of every map when set.
    pub defuzz: Option<Defuzz>,
}

/// Why a defuzzifier override string was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DefuzzParseError {
    /// Not one of the accepted forms.
    #[error("unknown defuzzifier `{0}`; expected `exact`, `samples:N` (N >= 2) or `midpoint:N` (N >= 1)")]
    Unknown(String),
    /// The sample count is missing, not a number or too small.
    #[error("bad sample count in `{0}`; expected `samples:N` with N >= 2 or `midpoint:N` with N >= 1")]
    BadCount(String),
}

/// Parses a defuzzifier override: `exact`, `samples:N` (N ≥ 2) or `midpoint:N` (N ≥ 1).
pub fn parse_defuzz(text: &str) -> Result<Defuzz, DefuzzParseError> {
    let text = text.trim();
    if text == "exact" {
        return Ok(Defuzz::Exact);
    }
    let (kind, count) = text.split_once(':').ok_or_else(|| DefuzzParseError::Unknown(text.to_string()))?;
    let n: u32 = count.trim().parse().map_err(|_| DefuzzParseError::BadCount(text.to_string()))?;
    match kind.trim() {
        "samples" if n >= 2 => Ok(Defuzz::Samples(n)),
        "midpoint" if n >= 1 => Ok(Defuzz::Midpoint(n)),
        "samples" | "midpoint" => Err(DefuzzParseError::BadCount(text.to_string())),
        _ => Err(DefuzzParseError::Unknown(text.to_string())),
    }
}

/// The tokens of the whole module for `program` (see the generated-code contract in
/// `CONTRACT.md`): map functions, `VARIABLES`, `MAPS`, `params`, `Variant`, `VARIANTS`,
/// `variant(name)` and `variants`.
pub fn generate(program: &Program, opts: &CodegenOptions) -> TokenStream {
    let header = header(&opts.module_name, &opts.source_path, opts.include_path.as_deref(), &program.scale);
    let variables = program.variables.iter().map(variable_entry);
    let maps_meta = program.maps.iter().map(|m| map_entry(program, m));
    let map_fns = program.maps.iter().map(|m| map_fn(program, m, opts.defuzz.unwrap_or(m.defuzz)));
    let params = params_module(program);
    let variants = variants_items(program);
    let module = format_ident!("{}", opts.module_name);
    quote! {
        #[doc = "Fuzzy maps, parameters and controller variants compiled from the `.fz` file."]
        #[allow(clippy::all, reason = "generated code")]
        pub mod #module {
            #header
            /// Every variable (inputs and outputs), in declaration order.
            pub const VARIABLES: &[Variable] = &[#(#variables),*];
            /// Every map, in declaration order.
            pub const MAPS: &[Map] = &[#(#maps_meta),*];
            #(#map_fns)*
            #params
            #variants
        }
    }
}

/// A module with the same items as [`generate`]'s but no content: every named map returns NaN and
/// every table is empty. `faac-macros` emits it next to a `compile_error!` so that the user sees
/// one error instead of a cascade. `maps` lists `(name, [input0, input1])` as far as they are known.
pub fn stub(opts: &CodegenOptions, maps: &[(String, [String; 2])]) -> TokenStream {
    let header = header(&opts.module_name, &opts.source_path, opts.include_path.as_deref(), &[]);
    // The parameters get fixed names: the scanned ones may repeat or clash in a broken file, and
    // a caller only relies on the function's name and arity.
    let fns = maps.iter().map(|(name, _)| {
        let name = format_ident!("{}", name);
        quote! {
            /// Stub: the `.fz` file did not compile.
            pub fn #name(x0: f64, x1: f64) -> f64 {
                let _ = (x0, x1);
                f64::NAN
            }
        }
    });
    let module = format_ident!("{}", opts.module_name);
    let variants = variants_items_with(&[], &[]);
    quote! {
        #[doc = "Stub: the `.fz` file did not compile (see the error above)."]
        #[allow(dead_code, clippy::all, reason = "stub emitted next to a compile error")]
        pub mod #module {
            #header
            /// Empty: the file did not compile.
            pub const VARIABLES: &[Variable] = &[];
            /// Empty: the file did not compile.
            pub const MAPS: &[Map] = &[];
            #(#fns)*
            /// Empty: the file did not compile.
            pub mod params {}
            #variants
        }
    }
}

/// `SOURCE`, `SCALE`, the rebuild trigger and the `Variable` / `Map` types.
fn header(module: &str, source: &str, include: Option<&str>, scale: &[String]) -> TokenStream {
    let include = include.map(|p| quote! { const _: &str = include_str!(#p); });
    let doc = format!("Compiled from `{source}` (module `{module}`).");
    quote! {
        #![doc = #doc]
        #include
        /// The source file as written in the `include_fz!` invocation.
        pub const SOURCE: &str = #source;
        /// The linguistic scale, in declaration order.
        pub const SCALE: &[&str] = &[#(#scale),*];

        /// A linguistic variable: universe `[lo, hi]` (SI), unit as written, one triangle
        /// `(a, b, c)` per scale term.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Variable {
            /// Name as written.
            pub name: &'static str,
            /// Lower end of the universe.
            pub lo: f64,
            /// Upper end of the universe.
            pub hi: f64,
            /// Unit as written (empty if dimensionless).
            pub unit: &'static str,
            /// Triangles `(a, b, c)`, one per scale term.
            pub terms: &'static [(f64, f64, f64)],
        }

        /// A compiled map and its metadata.
        #[derive(Debug, Clone, Copy)]
        pub struct Map {
            /// Name as written.
            pub name: &'static str,
            /// Input variable names in signature order.
            pub inputs: [&'static str; 2],
            /// Output variable name.
            pub output: &'static str,
            /// Consequent term index per rule cell, row-major in signature order (`None`: no rule).
            pub rules: &'static [Option<usize>],
            /// The compiled, branch-free map function.
            pub eval: fn(f64, f64) -> f64,
        }
    }
}

/// A float literal (a negative value is `-` and a literal, valid wherever an operand is; never
/// the receiver of a method call), non-finite values use the `f64` constants.
fn lit(v: f64) -> TokenStream {
    if v.is_nan() {
        quote!(f64::NAN)
    } else if v == f64::INFINITY {
        quote!(f64::INFINITY)
    } else if v == f64::NEG_INFINITY {
        quote!(f64::NEG_INFINITY)
    } else if v.is_sign_negative() {
        let l = Literal::f64_suffixed(-v);
        quote!(-#l)
    } else {
        let l = Literal::f64_suffixed(v);
        quote!(#l)
    }
}

fn variable_entry(v: &Variable) -> TokenStream {
    let name = &v.name;
    let (lo, hi) = (lit(v.lo), lit(v.hi));
    let unit = v.unit.clone().unwrap_or_default();
    let terms = v.terms.iter().map(|t| {
        let (a, b, c) = (lit(t.a), lit(t.b), lit(t.c));
        quote!((#a, #b, #c))
    });
    quote! { Variable { name: #name, lo: #lo, hi: #hi, unit: #unit, terms: &[#(#terms),*] } }
}

fn map_entry(p: &Program, m: &ir::Map) -> TokenStream {
    let name = &m.name;
    let f = format_ident!("{}", m.name);
    let i0 = &p.variables[m.inputs[0]].name;
    let i1 = &p.variables[m.inputs[1]].name;
    let out = &p.variables[m.output].name;
    let rules = m.rules.iter().map(|r| match r {
        Some(k) => quote!(Some(#k)),
        None => quote!(None),
    });
    quote! { Map { name: #name, inputs: [#i0, #i1], output: #out, rules: &[#(#rules),*], eval: #f } }
}

/// Membership of `x` (an identifier) in triangle `t`, as a branch-free expression. When the
/// input is clamped to `[lo, hi]`, slopes that cannot be the minimum there and `max(0, ·)` that
/// cannot bite are left out.
fn membership(t: &Triangle, x: &Ident, lo: f64, hi: f64, clamped: bool) -> TokenStream {
    let (a, c) = (lit(t.a), lit(t.c));
    let (ra, rc) = (lit(1.0 / (t.b - t.a)), lit(1.0 / (t.c - t.b)));
    let left = quote!((#x - #a) * #ra);
    let right = quote!((#c - #x) * #rc);
    let use_left = !(clamped && t.b <= lo);
    let use_right = !(clamped && t.b >= hi);
    let left_nonneg = clamped && t.a <= lo;
    let right_nonneg = clamped && t.c >= hi;
    let (expr, nonneg) = match (use_left, use_right) {
        (true, true) => (quote!((#left).min(#right)), left_nonneg && right_nonneg),
        (true, false) if left_nonneg => return left,
        (false, true) if right_nonneg => return right,
        (true, false) => (quote!((#left)), false),
        (false, true) => (quote!((#right)), false),
        (false, false) => (quote!(1.0f64), true),
    };
    if nonneg {
        expr
    } else {
        quote!(#expr.max(0.0f64))
    }
}

/// The function of one map with defuzzifier `defuzz`.
fn map_fn(p: &Program, m: &ir::Map, defuzz: Defuzz) -> TokenStream {
    let n = p.scale.len();
    let vars = [&p.variables[m.inputs[0]], &p.variables[m.inputs[1]]];
    let out = &p.variables[m.output];
    let clamped = m.out_of_range == OutOfRange::Clamp;
    let args = [format_ident!("{}", vars[0].name), format_ident!("{}", vars[1].name)];
    let xs = [format_ident!("x0"), format_ident!("x1")];
    let mut body = Vec::new();
    for j in 0..2 {
        let (arg, x) = (&args[j], &xs[j]);
        let (lo, hi) = (lit(vars[j].lo), lit(vars[j].hi));
        body.push(if clamped { quote!(let #x = #arg.max(#lo).min(#hi);) } else { quote!(let #x = #arg;) });
        for (k, t) in vars[j].terms.iter().enumerate() {
            let used = (0..n * n).any(|cell| m.rules[cell].is_some() && [cell / n, cell % n][j] == k);
            if !used {
                continue;
            }
            let mu = format_ident!("m{}_{}", j, k);
            let e = membership(t, x, vars[j].lo, vars[j].hi, clamped);
            body.push(quote!(let #mu = #e;));
        }
    }
    // Per-output-term strength: max over the rules with that consequent of min(μ0, μ1).
    let mut active = vec![false; n];
    for (k, is_active) in active.iter_mut().enumerate() {
        let w = format_ident!("w{}", k);
        let terms: Vec<TokenStream> = (0..n * n)
            .filter(|&cell| m.rules[cell] == Some(k))
            .map(|cell| {
                let (a, b) = (format_ident!("m0_{}", cell / n), format_ident!("m1_{}", cell % n));
                quote!(#a.min(#b))
            })
            .collect();
        *is_active = !terms.is_empty();
        let e = terms.into_iter().reduce(|acc, t| quote!(#acc.max(#t))).unwrap_or_else(|| quote!(0.0f64));
        body.push(quote!(let #w = #e;));
    }
    body.push(match defuzz {
        Defuzz::Exact if uniform_partition(out) => exact_uniform(out, &active),
        Defuzz::Exact => exact_general(out, &active),
        Defuzz::Samples(count) => {
            let count = count.max(2) as usize;
            let step = (out.hi - out.lo) / (count - 1) as f64;
            sampled(out, &active, (0..count).map(|i| out.lo + i as f64 * step).collect())
        }
        Defuzz::Midpoint(count) => {
            let count = count.max(1) as usize;
            let step = (out.hi - out.lo) / count as f64;
            sampled(out, &active, (0..count).map(|i| out.lo + (i as f64 + 0.5) * step).collect())
        }
    });
    let fallback = lit(m.default.unwrap_or((out.lo + out.hi) / 2.0));
    let name = format_ident!("{}", m.name);
    let (a0, a1) = (&args[0], &args[1]);
    let doc = format!(
        "Map `{}({}, {}) -> {}`, defuzzifier `{:?}`; branch-free and constant-time. NaN in, NaN out.",
        m.name, vars[0].name, vars[1].name, out.name, defuzz
    );
    quote! {
        #[doc = #doc]
        #[allow(unused_variables, reason = "generated: an input may feed no rule")]
        pub fn #name(#a0: f64, #a1: f64) -> f64 {
            // 1 if an input is NaN, else 0; read before clamping, which would swallow a NaN.
            let nan = ((#a0.is_nan() | #a1.is_nan()) as u8) as f64;
            #(#body)*
            // Both fallbacks are arithmetic, not selects, so that the compiler cannot turn them
            // into branches around the division. Nothing fired iff den == 0 (then num == 0 too):
            // (0 + fallback) / (0 + 1) is the fallback, otherwise (num + 0) / (den + 0) the
            // centroid. A NaN input scales both by 0, and 0 / 0 is NaN.
            let empty = ((den == 0.0f64) as u8) as f64;
            let fallback: f64 = #fallback;
            let keep = 1.0f64 - nan;
            ((num + fallback * empty) * keep) / ((den + empty) * keep)
        }
    }
}

/// True if the output terms form a uniform partition of the output universe: peaks at
/// `lo + k·h`, feet at the neighbouring peaks, `h = (hi − lo)/(n − 1)`.
fn uniform_partition(v: &Variable) -> bool {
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

/// `num` and `den` of the exact centroid over a uniform partition (`fuzzy.md` §3): on
/// `[p_k, p_k+1]` only terms k and k+1 are non-zero; with `a = w_k`, `b = w_k+1`,
/// `c = min(a, b, ½)` the normalised area is `A = (a − a²/2) + (b − b²/2) − (c − c²)` and the
/// normalised first moment `M = (1 − (1 − a)³)/6 + (b/2 − b³/6) − (c − c²)/2`; the centroid is
/// `Σ (p_k·A_k + h·M_k) / Σ A_k` (the common factor h cancels).
fn exact_uniform(v: &Variable, active: &[bool]) -> TokenStream {
    let n = v.terms.len();
    let h = (v.hi - v.lo) / (n - 1) as f64;
    let mut stmts = Vec::new();
    let mut nums = Vec::new();
    let mut dens = Vec::new();
    for k in 0..n - 1 {
        if !active[k] && !active[k + 1] {
            continue;
        }
        let wa = if active[k] { format_ident!("w{}", k).into_token_stream() } else { quote!(0.0f64) };
        let wb = if active[k + 1] { format_ident!("w{}", k + 1).into_token_stream() } else { quote!(0.0f64) };
        let (ak, mk) = (format_ident!("area{}", k), format_ident!("moment{}", k));
        let (pk, hl) = (lit(v.terms[k].b), lit(h));
        stmts.push(quote! {
            let #ak = {
                let (a, b) = (#wa, #wb);
                let c = a.min(b).min(0.5f64);
                let overlap = c - c * c;
                let fall = 1.0f64 - a;
                let area = (a - 0.5f64 * a * a) + (b - 0.5f64 * b * b) - overlap;
                let moment = (1.0f64 - fall * fall * fall) * (1.0f64 / 6.0f64)
                    + (0.5f64 * b - b * b * b * (1.0f64 / 6.0f64))
                    - 0.5f64 * overlap;
                (area, #pk * area + #hl * moment)
            };
            let (#ak, #mk) = #ak;
        });
        nums.push(mk);
        dens.push(ak);
    }
    centroid_sums(&stmts, &nums, &dens)
}

/// The strip statements followed by `let num = Σ moments; let den = Σ areas;`.
fn centroid_sums(
    stmts: &[TokenStream],
    nums: &[proc_macro2::Ident],
    dens: &[proc_macro2::Ident],
) -> TokenStream {
    let num = sum(nums.iter().map(|i| quote!(#i)));
    let den = sum(dens.iter().map(|i| quote!(#i)));
    quote! {
        #(#stmts)*
        let num = #num;
        let den = #den;
    }
}

fn sum(terms: impl Iterator<Item = TokenStream>) -> TokenStream {
    terms.reduce(|acc, t| quote!(#acc + #t)).unwrap_or_else(|| quote!(0.0f64))
}

use quote::ToTokens;

/// The linear piece of a term on an elementary interval.
#[derive(Debug, Clone, Copy)]
enum Piece {
    /// μ = (y − a)/(b − a).
    Rising(Triangle),
    /// μ = (c − y)/(c − b).
    Falling(Triangle),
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
fn exact_general(v: &Variable, active: &[bool]) -> TokenStream {
    let mut cuts: Vec<f64> = vec![v.lo, v.hi];
    for (k, t) in v.terms.iter().enumerate() {
        if active[k] {
            cuts.extend([t.a, t.b, t.c].into_iter().filter(|&y| y > v.lo && y < v.hi));
        }
    }
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let mut stmts = Vec::new();
    let mut nums = Vec::new();
    let mut dens = Vec::new();
    let mut counter = 0usize;
    let mut fresh = |prefix: &str| {
        counter += 1;
        format_ident!("{}{}", prefix, counter)
    };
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
        if pieces.is_empty() {
            continue;
        }
        let (ul, vl) = (lit(u), lit(w_end));
        // μ of every piece at a runtime point, except piece `skip`.
        let others_at = |y: &Ident, skip: Option<usize>| {
            pieces
                .iter()
                .enumerate()
                .filter(|&(i, _)| Some(i) != skip)
                .map(|(_, &(k, piece))| {
                    let w = format_ident!("w{}", k);
                    let l = piece.at_tokens(y);
                    quote!(#w.min(#l))
                })
                .collect::<Vec<_>>()
        };
        let agg_const = |y: f64| {
            sum_max(pieces.iter().map(|&(k, piece)| {
                let w = format_ident!("w{}", k);
                let l = lit(piece.at(y).clamp(0.0, 1.0));
                quote!(#w.min(#l))
            }))
        };
        // Candidate breakpoints with the aggregate there. At the point where piece k meets level
        // w_m the value of L_k is w_m itself (clamped to L_k's range on [u, v] when the point is
        // clamped), used instead of re-evaluating L_k at the rounded point, which would lose all
        // relative precision for tiny strengths.
        let mut points: Vec<(Ident, Ident)> = Vec::new();
        for (pi, &(k, piece)) in pieces.iter().enumerate() {
            let wk = format_ident!("w{}", k);
            let (at_u, at_v) = (piece.at(u).clamp(0.0, 1.0), piece.at(w_end).clamp(0.0, 1.0));
            let (lmin, lmax) = (lit(at_u.min(at_v)), lit(at_u.max(at_v)));
            for &(m, _) in &pieces {
                let wm = format_ident!("w{}", m).into_token_stream();
                let (y, g) = (fresh("y"), fresh("g"));
                let inv = piece.inverse_tokens(&wm);
                let own = quote!(#wk.min(#wm.max(#lmin).min(#lmax)));
                let agg = sum_max(std::iter::once(own).chain(others_at(&y, Some(pi))));
                stmts.push(quote!(let #y = #inv.max(#ul).min(#vl); let #g = #agg;));
                points.push((y, g));
            }
        }
        for (i, &(_, p)) in pieces.iter().enumerate() {
            for &(_, q) in &pieces[i + 1..] {
                let ((s1, q1), (s2, q2)) = (p.line(), q.line());
                if s1 != s2 {
                    let y = (q2 - q1) / (s1 - s2);
                    if y > u && y < w_end {
                        let (id, g) = (fresh("y"), fresh("g"));
                        let (yl, agg) = (lit(y), agg_const(y));
                        stmts.push(quote!(let #id = #yl; let #g = #agg;));
                        points.push((id, g));
                    }
                }
            }
        }
        // Sorting network on y (Batcher's odd-even merge sort), carrying each point's aggregate
        // with a bit-mask select.
        for (i, j) in sorting_network(points.len()) {
            let (ylo, yhi, glo, ghi, swap) = (fresh("s"), fresh("s"), fresh("h"), fresh("h"), fresh("swap"));
            let ((yi, gi), (yj, gj)) = (&points[i], &points[j]);
            stmts.push(quote! {
                let #swap = ((#yi > #yj) as u64).wrapping_neg();
                let #ylo = #yi.min(#yj);
                let #yhi = #yi.max(#yj);
                let #glo = f64::from_bits((#gj.to_bits() & #swap) | (#gi.to_bits() & !#swap));
                let #ghi = f64::from_bits((#gi.to_bits() & #swap) | (#gj.to_bits() & !#swap));
            });
            points[i] = (ylo, glo);
            points[j] = (yhi, ghi);
        }
        let mut xs: Vec<Ident> = Vec::new();
        let mut gs: Vec<Ident> = Vec::new();
        let (y_u, g_u) = (fresh("y"), fresh("g"));
        let gu = agg_const(u);
        stmts.push(quote!(let #y_u = #ul; let #g_u = #gu;));
        xs.push(y_u);
        gs.push(g_u);
        for (y, g) in points {
            xs.push(y);
            gs.push(g);
        }
        let (y_v, g_v) = (fresh("y"), fresh("g"));
        let gv = agg_const(w_end);
        stmts.push(quote!(let #y_v = #vl; let #g_v = #gv;));
        xs.push(y_v);
        gs.push(g_v);
        for s in 0..xs.len() - 1 {
            let (x0, x1, g0, g1) = (&xs[s], &xs[s + 1], &gs[s], &gs[s + 1]);
            let (a, mo) = (fresh("a"), fresh("mo"));
            stmts.push(quote! {
                let #a = (#x1 - #x0) * (#g0 + #g1) * 0.5f64;
                let #mo = (#x1 - #x0) * (#x0 * (2.0f64 * #g0 + #g1) + #x1 * (#g0 + 2.0f64 * #g1)) * (1.0f64 / 6.0f64);
            });
            dens.push(a);
            nums.push(mo);
        }
    }
    centroid_sums(&stmts, &nums, &dens)
}

fn sum_max(terms: impl Iterator<Item = TokenStream>) -> TokenStream {
    terms.reduce(|acc, t| quote!(#acc.max(#t))).unwrap_or_else(|| quote!(0.0f64))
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
fn sampled(v: &Variable, active: &[bool], ys: Vec<f64>) -> TokenStream {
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
        aggs.push(quote!(#w.min(#table[i])));
    }
    let agg = sum_max(aggs.into_iter());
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
    }
}

/// `pub mod params`: one module per parameter block, one constant per entry (scalars `f64`,
/// ranges `(f64, f64)`, sample counts `usize`).
fn params_module(p: &Program) -> TokenStream {
    let blocks = p.param_blocks.iter().map(|block| {
        let name = format_ident!("{}", block.name);
        let entries = block.entries.iter().map(|e| {
            let c = format_ident!("{}", e.name.to_uppercase());
            let samples = schema::param(&e.name).is_some_and(|s| s.dim.samples);
            let doc = format!("`{}` (SI).", e.name);
            match e.value {
                ir::ParamValue::Scalar(v) if samples => {
                    let n = v.max(0.0).round() as usize;
                    quote!(#[doc = #doc] pub const #c: usize = #n;)
                }
                ir::ParamValue::Scalar(v) => {
                    let v = lit(v);
                    quote!(#[doc = #doc] pub const #c: f64 = #v;)
                }
                ir::ParamValue::Range(a, b) => {
                    let (a, b) = (lit(a), lit(b));
                    quote!(#[doc = #doc] pub const #c: (f64, f64) = (#a, #b);)
                }
            }
        });
        let doc = format!("Parameter block `{}`.", block.name);
        quote!(#[doc = #doc] pub mod #name { #(#entries)* })
    });
    quote! {
        /// Every parameter block as written, values in SI.
        pub mod params { #(#blocks)* }
    }
}

fn variants_items(p: &Program) -> TokenStream {
    let names: Vec<&str> = p.maps.iter().map(|m| m.name.as_str()).collect();
    variants_items_with(&p.variants, &names)
}

/// `Variant`, `VARIANTS`, `variant(name)` and `variants`.
fn variants_items_with(variants: &[ir::Variant], map_names: &[&str]) -> TokenStream {
    let slot = |id: Option<ir::MapId>| match id.and_then(|i| map_names.get(i)) {
        Some(name) => {
            let f = format_ident!("{}", name);
            quote!(Some(super::#f))
        }
        None => quote!(None),
    };
    let pairs = |list: &[(String, f64)]| {
        let items = list.iter().map(|(n, v)| {
            let v = lit(*v);
            quote!((#n, #v))
        });
        quote!(&[#(#items),*])
    };
    let consts = variants.iter().map(|v| {
        let c = format_ident!("{}", v.name.to_uppercase());
        let name = &v.name;
        let parent = match &v.parent {
            Some(p) => quote!(Some(#p)),
            None => quote!(None),
        };
        let (mafm, dmrfm, rqsfm) = (slot(v.mafm), slot(v.dmrfm), slot(v.rqsfm));
        let (tank, recovery, stiff) =
            (v.mechanisms.tank, v.mechanisms.recovery, v.mechanisms.stiffness_adaptation);
        let (fixed, values) = (pairs(&v.fixed), pairs(&v.values));
        let doc = format!("Variant `{}`.", v.name);
        quote! {
            #[doc = #doc]
            pub const #c: super::Variant = super::Variant {
                name: #name, parent: #parent, mafm: #mafm, dmrfm: #dmrfm, rqsfm: #rqsfm,
                tank: #tank, recovery: #recovery, stiffness_adaptation: #stiff,
                fixed: #fixed, values: #values,
            };
        }
    });
    let list = variants.iter().map(|v| {
        let c = format_ident!("{}", v.name.to_uppercase());
        quote!(variants::#c)
    });
    quote! {
        /// A fully resolved controller variant.
        #[derive(Debug, Clone, Copy)]
        pub struct Variant {
            /// Name as written.
            pub name: &'static str,
            /// The variant it derives from.
            pub parent: Option<&'static str>,
            /// Active mass-adaptation map.
            pub mafm: Option<fn(f64, f64) -> f64>,
            /// Active damper–mass-ratio map.
            pub dmrfm: Option<fn(f64, f64) -> f64>,
            /// Active lower-bound map.
            pub rqsfm: Option<fn(f64, f64) -> f64>,
            /// Energy tank on.
            pub tank: bool,
            /// Contact recovery on.
            pub recovery: bool,
            /// AAC stiffness adaptation on.
            pub stiffness_adaptation: bool,
            /// Fixed values replacing adapted ones (SI).
            pub fixed: &'static [(&'static str, f64)],
            /// Every schema parameter, flattened, SI, schema order.
            pub values: &'static [(&'static str, f64)],
        }

        /// One constant per variant, named after it in upper case.
        pub mod variants { #(#consts)* }

        /// Every variant, in declaration order.
        pub const VARIANTS: &[Variant] = &[#(#list),*];

        /// The variant named `name`.
        pub fn variant(name: &str) -> Option<&'static Variant> {
            VARIANTS.iter().find(|v| v.name == name)
        }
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

    #[test]
    fn defuzz_overrides_parse_and_refuse() {
        assert_eq!(parse_defuzz("exact"), Ok(Defuzz::Exact));
        assert_eq!(parse_defuzz("samples:101"), Ok(Defuzz::Samples(101)));
        assert_eq!(parse_defuzz("midpoint:100"), Ok(Defuzz::Midpoint(100)));
        assert!(matches!(parse_defuzz("samples:1"), Err(DefuzzParseError::BadCount(_))));
        assert!(matches!(parse_defuzz("midpoint:x"), Err(DefuzzParseError::BadCount(_))));
        assert!(matches!(parse_defuzz("mean"), Err(DefuzzParseError::Unknown(_))));
    }
}
