//! The one reference evaluator: the executable specification of what a [`System`] computes,
//! under its declared [`crate::ir::Semantics`]. Every other implementation (the generated kernels, the
//! engines the writers' target tools run) is tested against it.
//!
//! It follows fuzzylite's C++ engine step by step and is written to be read first: one small
//! function per step, each named in its doc comment. Where fuzzylite 6.0 (Debian's
//! `fuzzylite` package, the C++ this project can run and compares with) and 7.0 differ, it
//! follows 6.0, and docs/import.md lists each difference; pyfuzzylite differs from both in the
//! places docs/import.md lists too. The facts are those of `shared/notes/fuzzy-general.md`,
//! whose sections are cited as (§n).
//!
//! # One call of [`Evaluator::process`] (§6)
//! 1. **Set the inputs** ([`Evaluator::set_inputs`]): lock-range clamps into `[lo, hi]`, NaN passes.
//!    Under [`NanInputs::Propagate`] a NaN in an enabled input makes every enabled output NaN and
//!    the call ends there.
//! 2. **Clear the output fuzzy sets** (crisp and previous values are kept).
//! 3. **Run every enabled rule block** in file order ([`Evaluator::run_block`]) with its
//!    activation method; a rule's degree is `weight × antecedent` ([`Evaluator::rule_degree`]);
//!    propositions on inputs read μ(value), on outputs the term's degree in that output's fuzzy
//!    set so far ([`Evaluator::proposition`]); a rule triggers only if its degree is `≻ 0`
//!    ([`Evaluator::fires`]: `> 1e-6` under tolerant comparisons, `> 0` under exact ones),
//!    appending `(term, degree, implication)` to each enabled concluded output (§4).
//! 4. **Defuzzify every enabled output** in declaration order ([`Evaluator::defuzzify`]): an output
//!    whose fuzzy set is empty takes its lock-previous value (the last finite value it had, if
//!    lock-previous is on) or its default, without calling the defuzzifier; otherwise the
//!    defuzzifier's value, NaN included; then lock-range clamps it (NaN is not clamped).
//!
//! # Where fuzzylite raises an exception
//! A missing operator (`and` without a conjunction, `or` without a disjunction): the degree is
//! NaN and the rule does not fire. An integral defuzzifier whose implication or aggregation is
//! `none` on a non-empty set: as fuzzylite 6.0, the output takes its lock-previous value or its
//! default. No [`System`] satisfying the IR invariants makes anything here panic.
//!
//! # Exact and sampled
//! Integral defuzzifiers follow the output's [`Sampling`] ([`crate::analysis::sampling`]):
//! `Midpoint(n)` is fuzzylite's scheme (`x_i = lo + (i + ½)·dx` computed afresh, sums left to
//! right, no FMA), `Endpoints(n)` MATLAB's `linspace` points. `Exact` integrates the aggregate
//! exactly ([`exact`]) where [`crate::analysis::exact::support`] allows it (the front ends
//! refuse it elsewhere); on a system built by hand that asks for it elsewhere the evaluator
//! falls back to `Midpoint(`[`EXACT_FALLBACK`]`)`.

//!
//! # Row after row
//! An engine evaluates row after row without allocating once its buffers have grown
//! ([`Evaluator::infer`] returns the outputs in place; [`Evaluator::process`] copies them):
//! [`Evaluator::new`] computes once, per output, what depends only on the system (whether
//! `Exact` applies, the sample points, the ideal shapes of the terms that do not depend on the
//! inputs), each exactly as a call would compute it afresh, and the defuzzifiers reuse their
//! buffers. None of it changes a value: `eval::tests::reuse` checks a reused engine against a
//! fresh one bit for bit, and the fixtures hold the values.

pub mod exact;
pub mod integral;
pub mod terms;

use crate::analysis::compare::Cmp;
use crate::analysis::{sampling, shapes};
use crate::ir::{
    Activation, Antecedent, Comparison, Defuzzifier, IntegralKind, NanInputs, Proposition, Rule, RuleBlock,
    SNorm, Sampling, System, TNorm, Term, TermId, VarRef, WeightedKind, WeightedMode,
};

pub use terms::{apply_hedges, hedge, membership, memberships, snorm, tnorm, tsukamoto, Context};

pub use crate::analysis::exact::EXACT_FALLBACK;

/// One entry of an output's fuzzy set: a term activated to a degree (fuzzylite's `Activated`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Activated {
    /// The output's term.
    pub term: TermId,
    /// The activation degree (after the conclusion's hedges).
    pub degree: f64,
    /// The implication of the block that triggered it (`None` in Takagi–Sugeno blocks).
    pub implication: Option<TNorm>,
}

/// A stateful engine: current input values, every output's fuzzy set, current crisp values and
/// the last finite value of each output (for lock-previous).
#[derive(Debug, Clone)]
pub struct Evaluator<'s> {
    system: &'s System,
    cmp: Cmp,
    inputs: Vec<f64>,
    values: Vec<f64>,
    previous: Vec<f64>,
    sets: Vec<Vec<Activated>>,
    /// Every rule's degree as the last [`Evaluator::process`] computed it, per block (NaN: not
    /// computed, as in a disabled block).
    degrees: Vec<Vec<f64>>,
    /// What does not change from call to call, per output ([`Prepared`]).
    prepared: Vec<Prepared>,
    /// Buffers the defuzzifiers reuse from call to call ([`Scratch`]).
    scratch: Scratch,
}

/// What the integral defuzzifiers of one output need that depends only on the system, computed
/// once by [`Evaluator::new`] (each value is what a call would compute afresh, bit for bit).
#[derive(Debug, Clone)]
struct Prepared {
    /// Whether `Sampling::Exact` applies to the output ([`crate::analysis::exact::supported`]).
    exact: bool,
    /// The sampling the declared integral defuzzifier runs (`Exact` when exact or not integral).
    sampling: Sampling,
    /// Its sample points ([`sampling::points`]).
    points: Vec<f64>,
    /// The fixed ideal shapes of the output's terms ([`exact::fixed_term_pls`]; empty unless
    /// the declared defuzzifier is exact).
    term_pls: Vec<Option<exact::Pl>>,
}

impl Prepared {
    fn new(system: &System, o: usize) -> Prepared {
        let out = &system.outputs[o];
        let exact = crate::analysis::exact::supported(system, o);
        let declared = match out.defuzzifier {
            Some(Defuzzifier::Integral { sampling, .. }) => Some(sampling),
            _ => None,
        };
        let sampling = declared.map_or(Sampling::Exact, |s| effective_sampling(s, exact));
        let term_pls = if declared.is_some() && sampling == Sampling::Exact {
            exact::fixed_term_pls(out)
        } else {
            Vec::new()
        };
        Prepared { exact, sampling, points: sampling::points(out.lo, out.hi, sampling), term_pls }
    }
}

/// The sampling an integral defuzzifier asking for `sampling` runs: `Exact` falls back to
/// `Midpoint(`[`EXACT_FALLBACK`]`)` where it does not apply (`exact` false).
fn effective_sampling(sampling: Sampling, exact: bool) -> Sampling {
    match sampling {
        Sampling::Exact if !exact => Sampling::Midpoint(EXACT_FALLBACK),
        s => s,
    }
}

/// The buffers of one evaluator's defuzzifiers, kept between calls: once grown to the system's
/// size, a call allocates nothing.
#[derive(Debug, Clone, Default)]
struct Scratch {
    /// The exact defuzzifiers' aggregates.
    pl: exact::PlScratch,
    /// The sampled aggregate.
    acc: Vec<f64>,
    /// One term's memberships at the sample points.
    mu: Vec<f64>,
}

impl<'s> Evaluator<'s> {
    /// A fresh engine: every value NaN, every fuzzy set empty.
    pub fn new(system: &'s System) -> Self {
        Evaluator {
            system,
            cmp: Cmp::of(system.semantics),
            inputs: vec![f64::NAN; system.inputs.len()],
            values: vec![f64::NAN; system.outputs.len()],
            previous: vec![f64::NAN; system.outputs.len()],
            sets: vec![Vec::new(); system.outputs.len()],
            degrees: system.blocks.iter().map(|b| vec![f64::NAN; b.rules.len()]).collect(),
            prepared: (0..system.outputs.len()).map(|o| Prepared::new(system, o)).collect(),
            scratch: Scratch::default(),
        }
    }

    /// The system evaluated.
    pub fn system(&self) -> &'s System {
        self.system
    }

    /// fuzzylite's `restart()`: inputs, outputs and previous values NaN, fuzzy sets emptied.
    pub fn restart(&mut self) {
        *self = Evaluator::new(self.system);
    }

    /// One inference (§6): sets the inputs (missing ones are NaN, extra ones ignored), runs every
    /// enabled block, defuzzifies every enabled output; returns the crisp outputs in declaration
    /// order (a disabled output keeps its value). [`Evaluator::infer`] without the copy.
    pub fn process(&mut self, inputs: &[f64]) -> Vec<f64> {
        self.infer(inputs).to_vec()
    }

    /// [`Evaluator::process`], returning the crisp outputs as [`Evaluator::outputs`] holds
    /// them: what a caller evaluating row after row uses, as it allocates nothing per row.
    pub fn infer(&mut self, inputs: &[f64]) -> &[f64] {
        self.set_inputs(inputs);
        for set in &mut self.sets {
            set.clear();
        }
        for degrees in &mut self.degrees {
            degrees.fill(f64::NAN);
        }
        if self.propagates_nan() {
            for (o, out) in self.system.outputs.iter().enumerate() {
                if out.enabled {
                    self.values[o] = f64::NAN;
                }
            }
            return &self.values;
        }
        for block in self.system.blocks.iter().filter(|b| b.enabled) {
            self.run_block(block);
        }
        for o in 0..self.system.outputs.len() {
            if self.system.outputs[o].enabled {
                self.defuzzify(o);
            }
        }
        &self.values
    }

    /// Whether this call ends at step 1: [`NanInputs::Propagate`] and an enabled input is NaN.
    fn propagates_nan(&self) -> bool {
        self.system.semantics.nan == NanInputs::Propagate
            && self.system.inputs.iter().zip(&self.inputs).any(|(v, x)| v.enabled && x.is_nan())
    }

    /// Step 1: stores the input values; lock-range clamps into `[lo, hi]` (NaN passes).
    pub fn set_inputs(&mut self, inputs: &[f64]) {
        for (i, var) in self.system.inputs.iter().enumerate() {
            let x = inputs.get(i).copied().unwrap_or(f64::NAN);
            self.inputs[i] = if var.lock_range { clamp(x, var.lo, var.hi) } else { x };
        }
    }

    /// The current crisp input values.
    pub fn inputs(&self) -> &[f64] {
        &self.inputs
    }

    /// The current crisp output values.
    pub fn outputs(&self) -> &[f64] {
        &self.values
    }

    /// The fuzzy set of output `o` as the last call left it.
    pub fn fuzzy_set(&self, o: usize) -> &[Activated] {
        &self.sets[o]
    }

    /// A variable's current crisp value (what `Function` terms read).
    pub fn var_value(&self, v: VarRef) -> f64 {
        match v {
            VarRef::Input(i) => self.inputs[i],
            VarRef::Output(i) => self.values[i],
        }
    }

    /// μ of `term` at `x` with this engine's current variable values and comparisons.
    pub fn membership(&self, term: &Term, x: f64) -> f64 {
        let vars = |v: VarRef| self.var_value(v);
        membership(term, x, &Context { inputs: &self.inputs, vars: &vars, cmp: self.cmp })
    }

    /// Whether a degree triggers its rule: `d ≻ 0` (NaN never).
    pub fn fires(&self, d: f64) -> bool {
        self.cmp.gt(d, 0.0)
    }

    /// Step 3: one rule block with its activation method (§4). General, First, Last and Threshold
    /// compute and trigger rule by rule (a rule reads the outputs' fuzzy sets including earlier
    /// rules of the block); Highest, Lowest and Proportional compute every degree first.
    pub fn run_block(&mut self, block: &RuleBlock) {
        let rules = &block.rules;
        let b = self.block_index(block);
        match block.activation {
            Activation::General => {
                for (r, rule) in rules.iter().enumerate() {
                    let d = self.degree_of(block, b, r);
                    self.trigger(block, rule, d);
                }
            }
            Activation::First { n, threshold } => self.first(block, b, 0..rules.len(), n, threshold),
            Activation::Last { n, threshold } => self.first(block, b, (0..rules.len()).rev(), n, threshold),
            Activation::Highest { n } => self.ranked(block, b, n, true),
            Activation::Lowest { n } => self.ranked(block, b, n, false),
            // fuzzylite 6.0 sums every rule's degree (7.0 only those that fire).
            Activation::Proportional => {
                let degrees: Vec<f64> = (0..rules.len()).map(|r| self.degree_of(block, b, r)).collect();
                let mut sum = 0.0;
                for &d in &degrees {
                    sum += d;
                }
                for (rule, d) in rules.iter().zip(degrees) {
                    self.trigger(block, rule, d / sum);
                }
            }
            Activation::Threshold { op, value } => {
                for (r, rule) in rules.iter().enumerate() {
                    let d = self.degree_of(block, b, r);
                    if self.compare(op, d, value) {
                        self.trigger(block, rule, d);
                    }
                }
            }
        }
    }

    /// `d op value` with the system's comparisons (the `Threshold` activation).
    pub fn compare(&self, op: Comparison, d: f64, value: f64) -> bool {
        let c = self.cmp;
        match op {
            Comparison::Less => c.lt(d, value),
            Comparison::LessOrEqual => c.le(d, value),
            Comparison::Equal => c.eq(d, value),
            Comparison::NotEqual => !c.eq(d, value),
            Comparison::GreaterOrEqual => c.ge(d, value),
            Comparison::Greater => c.gt(d, value),
        }
    }

    /// `First` (rules in order) and `Last` (rules reversed): trigger at most `n` rules whose
    /// degree is ≻ 0 and ≽ `threshold`.
    fn first(
        &mut self,
        block: &RuleBlock,
        b: Option<usize>,
        rules: impl Iterator<Item = usize>,
        n: u32,
        threshold: f64,
    ) {
        let mut count = 0;
        for r in rules {
            let d = self.degree_of(block, b, r);
            if count < n && self.fires(d) && self.cmp.ge(d, threshold) {
                self.trigger(block, &block.rules[r], d);
                count += 1;
            }
        }
    }

    /// `Highest` / `Lowest`: compute every degree, then trigger the `n` largest (smallest) among
    /// those ≻ 0, in that order; ties go to the earlier rule (fuzzylite leaves ties to its heap).
    fn ranked(&mut self, block: &RuleBlock, b: Option<usize>, n: u32, highest: bool) {
        let degrees: Vec<(usize, f64)> =
            (0..block.rules.len()).map(|r| (r, self.degree_of(block, b, r))).collect();
        let mut fired: Vec<(usize, f64)> = degrees.into_iter().filter(|&(_, d)| self.fires(d)).collect();
        fired.sort_by(|a, b| if highest { b.1.total_cmp(&a.1) } else { a.1.total_cmp(&b.1) });
        for &(i, d) in fired.iter().take(n as usize) {
            self.trigger(block, &block.rules[i], d);
        }
    }

    /// The degree of every rule of block `b` (`weight × antecedent`, before the activation
    /// method chose which rules trigger) as the last [`Evaluator::process`] computed it, in rule
    /// order; NaN for a rule it did not compute (a disabled block, or a NaN input that the
    /// system's semantics propagates). What `faac eval --explain` shows: the degrees are recorded
    /// where the block computes them, so a rule that reads an output's fuzzy set sees it as it
    /// was at that point.
    pub fn rule_degrees(&self, b: usize) -> &[f64] {
        &self.degrees[b]
    }

    /// The index of `block` among the system's blocks (`None` for a block from elsewhere).
    fn block_index(&self, block: &RuleBlock) -> Option<usize> {
        self.system.blocks.iter().position(|x| std::ptr::eq(x, block))
    }

    /// Rule `r`'s degree in `block`, recorded for [`Evaluator::rule_degrees`] when `block` is
    /// the system's block `b` ([`Evaluator::block_index`]).
    fn degree_of(&mut self, block: &RuleBlock, b: Option<usize>, r: usize) -> f64 {
        let d = self.rule_degree(block, &block.rules[r]);
        if let Some(b) = b {
            self.degrees[b][r] = d;
        }
        d
    }

    /// A rule's activation degree: `weight × antecedent` (§4 step 3).
    pub fn rule_degree(&self, block: &RuleBlock, rule: &Rule) -> f64 {
        rule.weight * self.antecedent(block, &rule.antecedent)
    }

    /// An antecedent's degree: `and` is the block's conjunction, `or` its disjunction (NaN if
    /// the operator is not declared).
    pub fn antecedent(&self, block: &RuleBlock, a: &Antecedent) -> f64 {
        match a {
            Antecedent::Prop(p) => self.proposition(p),
            Antecedent::And(l, r) => match block.conjunction {
                Some(t) => tnorm(t, self.antecedent(block, l), self.antecedent(block, r), self.cmp),
                None => f64::NAN,
            },
            Antecedent::Or(l, r) => match block.disjunction {
                Some(s) => snorm(s, self.antecedent(block, l), self.antecedent(block, r), self.cmp),
                None => f64::NAN,
            },
        }
    }

    /// A proposition's degree (§4 step 1): 0 on a disabled variable (no hedges); `any` starts at
    /// 1; an input gives μ(value); an output gives the term's degree in its fuzzy set so far
    /// ([`Evaluator::output_degree`]); then the hedges right to left.
    pub fn proposition(&self, p: &Proposition) -> f64 {
        let enabled = match p.var {
            VarRef::Input(i) => self.system.inputs[i].enabled,
            VarRef::Output(o) => self.system.outputs[o].enabled,
        };
        if !enabled {
            return 0.0;
        }
        let degree = match (p.term, p.var) {
            (None, _) => 1.0,
            (Some(t), VarRef::Input(i)) => self.membership(&self.system.inputs[i].terms[t], self.inputs[i]),
            (Some(t), VarRef::Output(o)) => self.output_degree(o, t),
        };
        apply_hedges(&p.hedges, degree, self.cmp)
    }

    /// Chaining: the degree of term `t` in output `o`'s fuzzy set so far: the aggregation
    /// S-norm folded from 0 over that term's entries (plain sum if the aggregation is `none`).
    pub fn output_degree(&self, o: usize, t: TermId) -> f64 {
        let agg = self.system.outputs[o].aggregation;
        self.sets[o].iter().filter(|e| e.term == t).fold(0.0, |acc, e| self.accumulate(agg, acc, e.degree))
    }

    /// Fold of an aggregation operator (`None` = plain sum), as fuzzylite accumulates degrees.
    fn accumulate(&self, aggregation: Option<SNorm>, acc: f64, d: f64) -> f64 {
        match aggregation {
            Some(s) => snorm(s, acc, d, self.cmp),
            None => acc + d,
        }
    }

    /// Triggering (§4 step 4): if the degree fires, for each conclusion on an enabled output,
    /// apply its hedges to the degree (the hedged degree carries into the following conclusions,
    /// as in fuzzylite) and append `(term, degree, implication)` to that output's fuzzy set.
    pub fn trigger(&mut self, block: &RuleBlock, rule: &Rule, d: f64) {
        if !self.fires(d) {
            return;
        }
        let mut degree = d;
        for c in &rule.conclusions {
            if !self.system.outputs[c.output].enabled {
                continue;
            }
            degree = apply_hedges(&c.hedges, degree, self.cmp);
            self.sets[c.output].push(Activated { term: c.term, degree, implication: block.implication });
        }
    }

    /// Step 4 for output `o` (fuzzylite 6.0's `OutputVariable::defuzzify`): the last value is kept
    /// as the lock-previous value if it is finite; an empty fuzzy set, or a defuzzifier that
    /// cannot run, gives the lock-previous value (if on and known) or the default; otherwise the
    /// defuzzifier's value. Lock-range then clamps it (NaN is not clamped).
    pub fn defuzzify(&mut self, o: usize) {
        let out = &self.system.outputs[o];
        if self.values[o].is_finite() {
            self.previous[o] = self.values[o];
        }
        let computed = if self.sets[o].is_empty() {
            None
        } else {
            match out.defuzzifier {
                None => None,
                Some(Defuzzifier::Integral { kind, sampling }) => {
                    let mut scratch = std::mem::take(&mut self.scratch);
                    let v = self.integral_in(o, kind, sampling, &mut scratch);
                    self.scratch = scratch;
                    v
                }
                Some(Defuzzifier::Weighted { kind, mode }) => Some(self.weighted(o, kind, mode)),
            }
        };
        let v = match computed {
            Some(v) => v,
            None if out.lock_previous && !self.previous[o].is_nan() => self.previous[o],
            None => out.default,
        };
        self.values[o] = if out.lock_range { clamp(v, out.lo, out.hi) } else { v };
    }

    /// The aggregate of output `o` at `x` (§4): `S(…S(S(0, I(μ_1(x), d_1)), I(μ_2(x), d_2))…)`
    /// in trigger order; 0 when empty; `None` if an entry has no implication or the output no
    /// aggregation (fuzzylite raises an error there).
    pub fn aggregate(&self, o: usize, x: f64) -> Option<f64> {
        let out = &self.system.outputs[o];
        let mut acc = 0.0;
        for e in &self.sets[o] {
            let (imp, agg) = (e.implication?, out.aggregation?);
            acc = snorm(
                agg,
                acc,
                tnorm(imp, self.membership(&out.terms[e.term], x), e.degree, self.cmp),
                self.cmp,
            );
        }
        Some(acc)
    }

    /// Integral defuzzifiers (§5): NaN unless `lo + hi` is finite; then the sampled or exact
    /// computation the sampling names; `None` if the aggregate cannot be formed.
    pub fn integral(&self, o: usize, kind: IntegralKind, sampling: Sampling) -> Option<f64> {
        self.integral_in(o, kind, sampling, &mut Scratch::default())
    }

    /// [`Evaluator::integral`] in `scratch`'s buffers, with the sample points and the fixed
    /// term shapes [`Evaluator::new`] prepared when `sampling` is the output's declared one.
    fn integral_in(
        &self,
        o: usize,
        kind: IntegralKind,
        sampling: Sampling,
        scratch: &mut Scratch,
    ) -> Option<f64> {
        let out = &self.system.outputs[o];
        if !(out.lo + out.hi).is_finite() {
            return Some(f64::NAN);
        }
        let prepared = &self.prepared[o];
        let sampling = effective_sampling(sampling, prepared.exact);
        if sampling == Sampling::Exact {
            return exact::defuzzify(self, o, kind, &mut scratch.pl);
        }
        let fresh;
        let points = if sampling == prepared.sampling {
            &prepared.points
        } else {
            fresh = sampling::points(out.lo, out.hi, sampling);
            &fresh
        };
        self.aggregate_into(o, points, &mut scratch.acc, &mut scratch.mu)?;
        Some(integral::sampled(kind, points, &scratch.acc, self.cmp))
    }

    /// The ideal shape of term `t` of output `o` when it does not depend on the inputs and
    /// [`Evaluator::new`] prepared it (an output whose declared defuzzifier is exact).
    pub(crate) fn fixed_term_pl(&self, o: usize, t: TermId) -> Option<&exact::Pl> {
        self.prepared[o].term_pls.get(t)?.as_ref()
    }

    /// [`Evaluator::aggregate`] at every point of `xs`, bit for bit (each point sees the same
    /// operations in the same order), computed entry by entry over all the points: the term's
    /// shape, the implication and the aggregation are matched once per entry, not per point.
    pub fn aggregate_at(&self, o: usize, xs: &[f64]) -> Option<Vec<f64>> {
        let mut acc = Vec::new();
        self.aggregate_into(o, xs, &mut acc, &mut Vec::new())?;
        Some(acc)
    }

    /// [`Evaluator::aggregate_at`] into `acc`, with `mu` as scratch (both resized to `xs`).
    fn aggregate_into(&self, o: usize, xs: &[f64], acc: &mut Vec<f64>, mu: &mut Vec<f64>) -> Option<()> {
        let out = &self.system.outputs[o];
        acc.clear();
        acc.resize(xs.len(), 0.0);
        if self.sets[o].is_empty() {
            return Some(());
        }
        let agg = out.aggregation?;
        let vars = |v: VarRef| self.var_value(v);
        let cx = Context { inputs: &self.inputs, vars: &vars, cmp: self.cmp };
        mu.clear();
        mu.resize(xs.len(), 0.0);
        for e in &self.sets[o] {
            let imp = e.implication?;
            memberships(&out.terms[e.term], xs, &cx, mu);
            for (a, &m) in acc.iter_mut().zip(mu.iter()) {
                *a = snorm(agg, *a, tnorm(imp, m, e.degree, self.cmp), self.cmp);
            }
        }
        Some(())
    }

    /// Weighted defuzzifiers (§5, fuzzylite 6.0 and MATLAB): one term per activation, no grouping;
    /// `Automatic` reads the kind of the first activated term (Constant, Linear, Function:
    /// Takagi–Sugeno; any other: Tsukamoto); `z` = μ_T(d) or the Tsukamoto value at `d`;
    /// `Σ d z / Σ d` or `Σ d z`.
    pub fn weighted(&self, o: usize, kind: WeightedKind, mode: WeightedMode) -> f64 {
        let out = &self.system.outputs[o];
        let set = &self.sets[o];
        let tsukamoto_mode = match mode {
            WeightedMode::TakagiSugeno => false,
            WeightedMode::Tsukamoto => true,
            WeightedMode::Automatic => {
                set.first().is_some_and(|e| !shapes::is_takagi_sugeno(&out.terms[e.term].shape))
            }
        };
        let vars = |v: VarRef| self.var_value(v);
        let cx = Context { inputs: &self.inputs, vars: &vars, cmp: self.cmp };
        let (mut sum, mut weights) = (0.0, 0.0);
        for e in set {
            let term = &out.terms[e.term];
            let z = if tsukamoto_mode {
                tsukamoto(term, e.degree, out.lo, out.hi, &cx)
            } else {
                membership(term, e.degree, &cx)
            };
            sum += e.degree * z;
            weights += e.degree;
        }
        match kind {
            WeightedKind::Average => sum / weights,
            WeightedKind::Sum => sum,
        }
    }
}

/// `x` clamped into `[lo, hi]` (±∞ are clamped); NaN passes through.
pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x.is_nan() {
        x
    } else {
        x.max(lo).min(hi)
    }
}

/// One evaluation on a fresh evaluator.
pub fn eval(system: &System, inputs: &[f64]) -> Vec<f64> {
    Evaluator::new(system).process(inputs)
}

#[cfg(test)]
mod tests;
