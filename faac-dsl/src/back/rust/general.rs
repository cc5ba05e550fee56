//! The general kernel: a [`System`] in, the Rust tokens of its engine module out
//! (`docs/codegen.md`, "General systems"), for any system the front ends accept.
//!
//! [`module`] gives the module `super::shell` frames: `NAME`, `INPUTS`, `OUTPUTS`, `pub struct
//! Engine` (`new`, `restart`, `process`, `values`; the state is every output's crisp value and
//! its last finite value, read by lock-previous and by `Function` terms that read outputs) and
//! `pub fn evaluate(inputs) -> outputs` on a fresh engine. It computes what the reference
//! evaluator (`crate::eval`) computes, step for step, under the system's semantics.
//!
//! The generated code is straight-line except for constant-trip `for i in 0..N` loops over
//! `const` tables of sample points (integral defuzzifiers). Every data-dependent choice is the
//! module's `sel(c, a, b)` (both sides computed, no jump) or `f64::min`/`max`; booleans combine
//! with the non-short-circuit `&`, `|`. Nothing in the generated code can panic: array indices
//! are loop counters below the array's length or clamped below it, and every operation is
//! float arithmetic.
//!
//! Every shape, hedge, norm and formula is written once as an [`expr::E`]; the generator
//! evaluates the same `E` at generation time for the tables and emits it for the run-time
//! parts, so the two cannot disagree.

pub mod exact;
pub mod expr;
pub mod integral;
pub mod shapes;
pub mod weighted;

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use self::expr::*;
use crate::analysis::compare::Cmp as Semantic;
use crate::ir::{
    Activation, Antecedent, Comparison, Defuzzifier, Hedge, NanInputs, Output, SNorm, Sampling, System,
    TNorm, TermId, VarRef,
};

/// The engine module of `system`, named `module_name`, from the general kernel.
pub fn module(system: &System, module_name: &str) -> TokenStream {
    let sem = Semantic::of(system.semantics);
    let mut gen = Gen {
        sys: system,
        sem,
        stmts: Vec::new(),
        entries: Vec::new(),
        next: 0,
        items: Vec::new(),
        memo: Memo::default(),
    };
    gen.body();
    let stmts = &gen.stmts;
    let items = &gen.items;
    let helpers = helpers();
    super::shell(system, module_name, quote!(#helpers #(#items)*), quote!(#(#stmts)*))
}

/// The module's private helpers: the bit-mask select, fuzzylite's tolerant comparisons and
/// NaN-propagating min/max.
fn helpers() -> TokenStream {
    quote! {
        /// fuzzylite's ε (the tolerant comparisons' tolerance).
        const EPS: f64 = 1e-6;
        /// `c ? a : b` of two already computed values, as LLVM's `select` marked unpredictable,
        /// which the x86-64 backend keeps as a compare mask and a blend (or `cmov`) instead of
        /// turning it into a jump (a plain `if` or a bit-mask select were turned into jumps;
        /// `tests/tests/it/system_branch_free.rs` counts the conditional jumps of the machine code).
        #[inline(always)]
        fn sel(c: bool, a: f64, b: f64) -> f64 {
            ::core::hint::select_unpredictable(c, a, b)
        }
        /// `a ≈ b`.
        #[inline(always)]
        fn feq(a: f64, b: f64) -> bool {
            (a == b) | ((a - b).abs() < EPS) | (a.is_nan() & b.is_nan())
        }
        /// `a ≺ b`.
        #[inline(always)]
        fn flt(a: f64, b: f64) -> bool {
            !feq(a, b) & (a < b)
        }
        /// `a ≻ b`.
        #[inline(always)]
        fn fgt(a: f64, b: f64) -> bool {
            !feq(a, b) & (a > b)
        }
        /// `a ≼ b`.
        #[inline(always)]
        fn fle(a: f64, b: f64) -> bool {
            feq(a, b) | (a < b)
        }
        /// `a ≽ b`.
        #[inline(always)]
        fn fge(a: f64, b: f64) -> bool {
            feq(a, b) | (a > b)
        }
        /// min, NaN if either is NaN.
        #[inline(always)]
        fn nmin(a: f64, b: f64) -> f64 {
            sel(a.is_nan() | b.is_nan(), f64::NAN, f64::min(a, b))
        }
        /// max, NaN if either is NaN.
        #[inline(always)]
        fn nmax(a: f64, b: f64) -> f64 {
            sel(a.is_nan() | b.is_nan(), f64::NAN, f64::max(a, b))
        }
        /// Into `[lo, hi]`; NaN stays NaN.
        #[inline(always)]
        fn bound(v: f64, lo: f64, hi: f64) -> f64 {
            sel(v.is_nan(), v, f64::min(f64::max(v, lo), hi))
        }
    }
}

/// A t-norm of two expressions.
pub fn tnorm(t: Option<TNorm>, a: E, b: E) -> E {
    let Some(t) = t else { return c(f64::NAN) };
    match t {
        TNorm::Minimum => nmin_e(a, b),
        TNorm::AlgebraicProduct => mul(a, b),
        TNorm::BoundedDifference => nmax_e(c(0.0), sub(add(a, b), c(1.0))),
        TNorm::DrasticProduct => {
            sel(cmp(Cmp::TEq, nmax_e(a.clone(), b.clone()), c(1.0)), nmin_e(a, b), c(0.0))
        }
        TNorm::EinsteinProduct => {
            div(mul(a.clone(), b.clone()), sub(c(2.0), sub(add(a.clone(), b.clone()), mul(a, b))))
        }
        TNorm::HamacherProduct => sel(
            cmp(Cmp::TEq, add(a.clone(), b.clone()), c(0.0)),
            c(0.0),
            div(mul(a.clone(), b.clone()), sub(add(a.clone(), b.clone()), mul(a, b))),
        ),
        TNorm::NilpotentMinimum => {
            sel(cmp(Cmp::TGt, add(a.clone(), b.clone()), c(1.0)), nmin_e(a, b), c(0.0))
        }
    }
}

/// An s-norm of two expressions.
pub fn snorm(s: Option<SNorm>, a: E, b: E) -> E {
    let Some(s) = s else { return c(f64::NAN) };
    match s {
        SNorm::Maximum => nmax_e(a, b),
        SNorm::AlgebraicSum => sub(add(a.clone(), b.clone()), mul(a, b)),
        SNorm::BoundedSum => nmin_e(c(1.0), add(a, b)),
        SNorm::DrasticSum => sel(cmp(Cmp::TEq, nmin_e(a.clone(), b.clone()), c(0.0)), nmax_e(a, b), c(1.0)),
        SNorm::EinsteinSum => div(add(a.clone(), b.clone()), add(c(1.0), mul(a, b))),
        SNorm::HamacherSum => sel(
            cmp(Cmp::TEq, mul(a.clone(), b.clone()), c(1.0)),
            c(1.0),
            div(
                sub(add(a.clone(), b.clone()), mul(mul(c(2.0), a.clone()), b.clone())),
                sub(c(1.0), mul(a, b)),
            ),
        ),
        SNorm::NilpotentMaximum => {
            sel(cmp(Cmp::TLt, add(a.clone(), b.clone()), c(1.0)), nmax_e(a, b), c(1.0))
        }
        SNorm::NormalizedSum => div(add(a.clone(), b.clone()), nmax_e(c(1.0), add(a, b))),
        SNorm::UnboundedSum => add(a, b),
    }
}

/// Hedges as written (left to right), applied right to left to `v`.
pub fn hedged(hedges: &[Hedge], mut v: E) -> E {
    for h in hedges.iter().rev() {
        v = match h {
            Hedge::Not => sub(c(1.0), v),
            Hedge::Very => mul(v.clone(), v),
            Hedge::Somewhat => call(Fun::Sqrt, v),
            Hedge::Extremely => sel(
                cmp(Cmp::TLe, v.clone(), c(0.5)),
                mul(mul(c(2.0), v.clone()), v.clone()),
                sub(c(1.0), mul(mul(c(2.0), sub(c(1.0), v.clone())), sub(c(1.0), v))),
            ),
            Hedge::Seldom => sel(
                cmp(Cmp::TLe, v.clone(), c(0.5)),
                call(Fun::Sqrt, mul(c(0.5), v.clone())),
                sub(c(1.0), call(Fun::Sqrt, mul(c(0.5), sub(c(1.0), v)))),
            ),
        };
    }
    v
}

/// One appended entry of an output's fuzzy set: `term` activated with degree local `degree`
/// if local bool `fired`.
#[derive(Debug, Clone)]
pub struct Entry {
    pub output: usize,
    pub term: TermId,
    pub degree: String,
    pub fired: String,
    pub implication: Option<TNorm>,
}

pub(crate) struct Gen<'a> {
    sys: &'a System,
    /// The system's comparisons.
    sem: Semantic,
    stmts: Vec<TokenStream>,
    entries: Vec<Entry>,
    next: usize,
    /// Module-level items (tables).
    items: Vec<TokenStream>,
    /// Memberships of input terms already bound.
    memo: Memo,
}

/// `Evaluator::fires`: a degree ≻ 0 fires (the system's comparison).
fn positive(d: &E) -> B {
    cmp(Cmp::TGt, d.clone(), c(0.0))
}

fn id(name: &str) -> Ident {
    format_ident!("{}", name)
}

impl Gen<'_> {
    fn fresh(&mut self, prefix: &str) -> String {
        self.next += 1;
        format!("{prefix}{}", self.next)
    }

    /// The tokens of an expression under the system's comparisons.
    fn emit(&self, e: &E) -> TokenStream {
        e.tokens(&Ctx { x: &quote!(x), tolerant: self.sem.tolerant })
    }

    /// The tokens of a condition under the system's comparisons.
    fn emit_b(&self, b: &B) -> TokenStream {
        b.tokens(&Ctx { x: &quote!(x), tolerant: self.sem.tolerant })
    }

    /// `let name: f64 = e;`, returning the local.
    fn bind(&mut self, prefix: &str, e: E) -> E {
        if let E::C(_) | E::Local(_) = e {
            return e;
        }
        let name = self.fresh(prefix);
        let (ident, t) = (id(&name), self.emit(&e));
        self.stmts.push(quote!(let #ident: f64 = #t;));
        local(&name)
    }

    fn bind_bool(&mut self, prefix: &str, b: &B) -> String {
        let name = self.fresh(prefix);
        let (ident, t) = (id(&name), self.emit_b(b));
        self.stmts.push(quote!(let #ident: bool = #t;));
        name
    }

    /// The inputs (clamped where locked), `poison` (a NaN input under NaN propagation), every
    /// enabled block, every enabled output.
    fn body(&mut self) {
        let sys = self.sys;
        let mut nan = Vec::new();
        for (i, v) in sys.inputs.iter().enumerate() {
            let ident = format_ident!("v{}", i);
            let i = Literal::usize_unsuffixed(i);
            let value = if v.lock_range {
                let (lo, hi) = (lit(v.lo), lit(v.hi));
                quote!(bound(inputs[#i], #lo, #hi))
            } else {
                quote!(inputs[#i])
            };
            self.stmts.push(quote!(let #ident: f64 = #value;));
            if v.enabled {
                nan.push(quote!(#ident.is_nan()));
            }
        }
        let poison = if sys.semantics.nan == NanInputs::Propagate && !nan.is_empty() {
            quote!(#(#nan)|*)
        } else {
            quote!(false)
        };
        self.stmts.push(quote!(let poison: bool = #poison;));
        for (bi, block) in sys.blocks.iter().enumerate() {
            if block.enabled {
                self.block(bi);
            }
        }
        for o in 0..sys.outputs.len() {
            if sys.outputs[o].enabled {
                self.output(o);
            }
        }
    }

    /// The degree of `output`'s term `term` in its fuzzy set so far.
    fn output_degree(&mut self, output: usize, term: TermId) -> E {
        let agg = self.sys.outputs[output].aggregation;
        let mut acc = c(0.0);
        let entries: Vec<Entry> =
            self.entries.iter().filter(|e| e.output == output && e.term == term).cloned().collect();
        for e in entries {
            let d = local(&e.degree);
            let next = match agg {
                Some(s) => snorm(Some(s), acc.clone(), d),
                None => add(acc.clone(), d),
            };
            acc = self.bind("o", sel(fired_b(&e.fired), next, acc));
        }
        acc
    }

    fn antecedent(&mut self, a: &Antecedent, conj: Option<TNorm>, disj: Option<SNorm>, memo: &mut Memo) -> E {
        match a {
            Antecedent::Prop(p) => {
                let enabled = match p.var {
                    VarRef::Input(i) => self.sys.inputs[i].enabled,
                    VarRef::Output(o) => self.sys.outputs[o].enabled,
                };
                if !enabled {
                    return c(0.0);
                }
                let base = match (p.term, p.var) {
                    (None, _) => c(1.0),
                    (Some(t), VarRef::Input(i)) => memo.input(self, i, t),
                    (Some(t), VarRef::Output(o)) => self.output_degree(o, t),
                };
                self.bind("p", hedged(&p.hedges, base))
            }
            Antecedent::And(l, r) => {
                let (l, r) = (self.antecedent(l, conj, disj, memo), self.antecedent(r, conj, disj, memo));
                self.bind("a", tnorm(conj, l, r))
            }
            Antecedent::Or(l, r) => {
                let (l, r) = (self.antecedent(l, conj, disj, memo), self.antecedent(r, conj, disj, memo));
                self.bind("a", snorm(disj, l, r))
            }
        }
    }

    /// Appends the entries of rule `rule` of block `bi`, triggered with degree `d` if `fired`.
    fn trigger(&mut self, bi: usize, rule: usize, d: E, fired: &str) {
        let block = &self.sys.blocks[bi];
        let r = &block.rules[rule];
        let mut cur = d;
        for concl in &r.conclusions {
            if !self.sys.outputs[concl.output].enabled {
                continue;
            }
            cur = self.bind("e", hedged(&concl.hedges, cur));
            let degree = match &cur {
                E::Local(name) => name.clone(),
                other => {
                    let name = self.fresh("e");
                    let (ident, t) = (id(&name), self.emit(other));
                    self.stmts.push(quote!(let #ident: f64 = #t;));
                    cur = local(&name);
                    name
                }
            };
            self.entries.push(Entry {
                output: concl.output,
                term: concl.term,
                degree,
                fired: fired.to_string(),
                implication: block.implication,
            });
        }
    }

    fn block(&mut self, bi: usize) {
        let block = &self.sys.blocks[bi];
        let (conj, disj) = (block.conjunction, block.disjunction);
        let mut memo = std::mem::take(&mut self.memo);
        let nr = block.rules.len();
        let degree = |g: &mut Self, r: usize, memo: &mut Memo| -> E {
            let rule = &g.sys.blocks[bi].rules[r];
            let a = g.antecedent(&rule.antecedent, conj, disj, memo);
            g.bind("d", mul(c(rule.weight), a))
        };
        match block.activation {
            Activation::General => {
                for r in 0..nr {
                    let d = degree(self, r, &mut memo);
                    let f = self.bind_bool("f", &positive(&d));
                    self.trigger(bi, r, d, &f);
                }
            }
            Activation::Threshold { op, value } => {
                for r in 0..nr {
                    let d = degree(self, r, &mut memo);
                    let v = c(value);
                    let meets = match op {
                        Comparison::Less => cmp(Cmp::TLt, d.clone(), v),
                        Comparison::LessOrEqual => cmp(Cmp::TLe, d.clone(), v),
                        Comparison::Equal => cmp(Cmp::TEq, d.clone(), v),
                        Comparison::NotEqual => not(cmp(Cmp::TEq, d.clone(), v)),
                        Comparison::GreaterOrEqual => cmp(Cmp::TGe, d.clone(), v),
                        Comparison::Greater => cmp(Cmp::TGt, d.clone(), v),
                    };
                    let f = self.bind_bool("f", &and(positive(&d), meets));
                    self.trigger(bi, r, d, &f);
                }
            }
            Activation::First { n, threshold } | Activation::Last { n, threshold } => {
                let order: Vec<usize> = if matches!(block.activation, Activation::First { .. }) {
                    (0..nr).collect()
                } else {
                    (0..nr).rev().collect()
                };
                let count = self.fresh("count");
                let count_id = id(&count);
                self.stmts.push(quote!(let mut #count_id: u32 = 0;));
                let n = Literal::u32_unsuffixed(n);
                for r in order {
                    let d = degree(self, r, &mut memo);
                    let cond = and(positive(&d), cmp(Cmp::TGe, d.clone(), c(threshold)));
                    let f = self.fresh("f");
                    let (fi, ct) = (id(&f), self.emit_b(&cond));
                    self.stmts.push(quote! {
                        let #fi: bool = #ct & (#count_id < #n);
                        #count_id += #fi as u32;
                    });
                    self.trigger(bi, r, d, &f);
                }
            }
            Activation::Highest { n } | Activation::Lowest { n } => {
                let highest = matches!(block.activation, Activation::Highest { .. });
                let ds: Vec<E> = (0..nr).map(|r| degree(self, r, &mut memo)).collect();
                self.ranked(bi, highest, n, &ds);
            }
            Activation::Proportional => {
                let ds: Vec<E> = (0..nr).map(|r| degree(self, r, &mut memo)).collect();
                // The sum of every degree (fuzzylite 6.0); every rule is then triggered with
                // d / sum (and fires if that is ≻ 0).
                let mut sum = c(0.0);
                for d in &ds {
                    sum = add(sum, d.clone());
                }
                let sum = self.bind("sum", sum);
                for (r, d) in ds.into_iter().enumerate() {
                    let q = self.bind("q", div(d, sum.clone()));
                    let f = self.bind_bool("f", &positive(&q));
                    self.trigger(bi, r, q, &f);
                }
            }
        }
        self.memo = memo;
    }

    /// `Highest`/`Lowest n`: rule `r` fires if it is eligible (degree ≻ 0) and fewer than `n`
    /// eligible rules come before it in the trigger order.
    fn ranked(&mut self, bi: usize, highest: bool, n: u32, ds: &[E]) {
        let nr = ds.len();
        let el: Vec<String> = ds.iter().map(|d| self.bind_bool("el", &positive(d))).collect();
        let n = Literal::u32_unsuffixed(n);
        for r in 0..nr {
            // rank = how many eligible rules come before r in the trigger order
            // (larger degree first for Highest, smaller for Lowest; ties by rule index).
            let mut terms = Vec::new();
            let dr = self.emit(&ds[r]);
            for s in 0..nr {
                if s == r {
                    continue;
                }
                let (ds_, es) = (self.emit(&ds[s]), id(&el[s]));
                let before = if highest { quote!((#ds_ > #dr)) } else { quote!((#ds_ < #dr)) };
                let tie = if s < r { quote!(| (#ds_ == #dr)) } else { quote!() };
                terms.push(quote!(((#es & (#before #tie)) as u32)));
            }
            let f = self.fresh("f");
            let (fi, er) = (id(&f), id(&el[r]));
            let rank = if terms.is_empty() { quote!(0u32) } else { quote!(#(#terms)+*) };
            self.stmts.push(quote!(let #fi: bool = #er & ((#rank) < #n);));
            self.trigger(bi, r, ds[r].clone(), &f);
        }
    }

    /// Output `o` (`Evaluator::defuzzify`): the last finite value is kept for lock-previous; an
    /// empty fuzzy set, or a defuzzifier that cannot run, gives the lock-previous value (if on
    /// and known) or the default; else the defuzzifier's value; lock-range clamps. Under NaN
    /// propagation a poisoned call sets NaN and leaves the kept value as it was.
    fn output(&mut self, o: usize) {
        let out: &Output = &self.sys.outputs[o];
        let entries: Vec<Entry> = self.entries.iter().filter(|e| e.output == o).cloned().collect();
        let idx = Literal::usize_unsuffixed(o);
        let prev = self.fresh("prev");
        let prev_id = id(&prev);
        self.stmts.push(quote! {
            let #prev_id: f64 = sel(self.value[#idx].is_finite(), self.value[#idx], self.previous[#idx]);
        });
        let mut nonempty = B::Lit(false);
        for e in &entries {
            nonempty = or(nonempty, fired_b(&e.fired));
        }
        let (result, fails) = match out.defuzzifier {
            None => (c(f64::NAN), B::Lit(true)),
            Some(Defuzzifier::Weighted { kind, mode }) => {
                (weighted::weighted(self, o, &entries, kind, mode), B::Lit(false))
            }
            Some(Defuzzifier::Integral { kind, sampling }) => {
                if !(out.lo + out.hi).is_finite() {
                    (c(f64::NAN), B::Lit(false))
                } else if sampling == Sampling::Exact {
                    exact::exact(self, o, &entries, kind)
                } else {
                    integral::integral(self, o, &entries, kind, sampling)
                }
            }
        };
        let out = &self.sys.outputs[o];
        let result = self.bind("r", result);
        let valid = and(nonempty, not(fails));
        let fallback = if out.lock_previous {
            sel(is_nan(local(&prev)), c(out.default), local(&prev))
        } else {
            c(out.default)
        };
        let v = self.bind("r", sel(valid, result, fallback));
        let vt = self.emit(&v);
        let value = if out.lock_range {
            let (lo, hi) = (lit(out.lo), lit(out.hi));
            quote!(bound(#vt, #lo, #hi))
        } else {
            vt
        };
        self.stmts.push(quote! {
            self.previous[#idx] = sel(poison, self.previous[#idx], #prev_id);
            self.value[#idx] = sel(poison, f64::NAN, #value);
        });
    }

    /// A module-level `const NAME: [f64; N]`.
    fn table(&mut self, prefix: &str, values: &[f64]) -> Ident {
        let name = self.fresh(prefix).to_uppercase();
        let ident = id(&name);
        let n = values.len();
        let vals = values.iter().map(|&v| lit(v));
        self.items.push(quote!(const #ident: [f64; #n] = [#(#vals),*];));
        ident
    }
}

/// `fired` local as a condition.
fn fired_b(name: &str) -> B {
    B::Flag(name.to_string())
}

/// Memberships of input terms, computed once per block on first use.
#[derive(Default)]
struct Memo {
    seen: Vec<((usize, TermId), E)>,
}

impl Memo {
    fn input(&mut self, g: &mut Gen, i: usize, t: TermId) -> E {
        if let Some((_, e)) = self.seen.iter().find(|(k, _)| *k == (i, t)) {
            return e.clone();
        }
        let m = shapes::membership(&g.sys.inputs[i].terms[t], g.sys.inputs.len(), g.sem).subst_x(&E::In(i));
        let e = g.bind("m", m);
        self.seen.push(((i, t), e.clone()));
        e
    }
}
