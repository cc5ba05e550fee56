//! The FAAC form while it is lowered: scale-ordered triangle variables and two-input maps with a
//! rule table, the shape the FAAC checks (coverage, terms outside the universe, derived maps'
//! overrides) read; [`FaacMap::system`] turns a checked map into the [`System`] it computes,
//! with [`Semantics::EXACT`] unless it declares other semantics.

use crate::ir::{
    self, Activation, Antecedent, Conclusion, Defuzzifier, Input, IntegralKind, Output, Proposition, Role,
    Rule, RuleBlock, SNorm, Sampling, Semantics, Shape, System, TNorm, Term, TermId, VarId, VarRef,
};

/// A triangular membership function with feet `a`, `c` and peak `b`.
///
/// Invariant: `a < b < c`, all finite. μ(x) = max(0, min((x − a)/(b − a), (c − x)/(c − b))).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Triangle {
    /// Left foot (μ = 0).
    pub(super) a: f64,
    /// Peak (μ = 1).
    pub(super) b: f64,
    /// Right foot (μ = 0).
    pub(super) c: f64,
}

/// A FAAC-form variable: one triangle per scale term.
///
/// Invariants: `lo < hi`, both finite; `terms.len() == scale.len()`; every term is a valid
/// [`Triangle`] whose support `(a, c)` meets `(lo, hi)`, except that the terms of an input read
/// by some `outside extend` map may lie outside the universe.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct FaacVar {
    pub(super) name: String,
    pub(super) role: Role,
    pub(super) lo: f64,
    pub(super) hi: f64,
    /// The unit as written, for display.
    pub(super) unit: Option<String>,
    /// One triangle per scale term.
    pub(super) terms: Vec<Triangle>,
    /// Declared with the `uniform` shorthand.
    pub(super) uniform: bool,
}

/// What happens to an input outside its universe.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum OutOfRange {
    /// Clamp the input to `[lo, hi]` before fuzzification (the default).
    Clamp,
    /// Fuzzify the raw value; lowering requires a `default` for such maps.
    Extend,
}

/// A two-input, one-output Mamdani map of the FAAC form (min/min/max, a centroid).
///
/// Invariants: `inputs` name two distinct input variables and `output` an output variable;
/// `rules.len() == n * n` with `n = scale.len()`; when `default` is `None`, at least one rule
/// fires at every point of the (clamped) input domain.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct FaacMap {
    pub(super) name: String,
    /// The inputs in the order of the map's signature.
    pub(super) inputs: [VarId; 2],
    pub(super) output: VarId,
    /// Consequent of each rule, row-major over the signature order: `rules[i0 * n + i1]`.
    pub(super) rules: Vec<Option<TermId>>,
    /// Which signature input labels the rows of the table as written (0 or 1).
    pub(super) rows_input: usize,
    /// The centroid's sampling.
    pub(super) sampling: Sampling,
    pub(super) out_of_range: OutOfRange,
    /// Output where no rule fires (SI), if declared.
    pub(super) default: Option<f64>,
    /// The declared semantics (exact unless the map says otherwise).
    pub(super) semantics: Semantics,
}

impl FaacMap {
    /// A map with the given signature, no rules (`n_terms²` empty cells) and the default
    /// settings: `centroid exact`, `outside clamp`, no default, exact semantics.
    pub(super) fn with_defaults(name: String, inputs: [VarId; 2], output: VarId, n_terms: usize) -> Self {
        FaacMap {
            name,
            inputs,
            output,
            rules: vec![None; n_terms * n_terms],
            rows_input: 0,
            sampling: Sampling::Exact,
            out_of_range: OutOfRange::Clamp,
            default: None,
            semantics: Semantics::EXACT,
        }
    }

    /// The consequent of the rule for input terms `(i0, i1)` in signature order.
    pub(super) fn rule(&self, i0: TermId, i1: TermId, n_terms: usize) -> Option<TermId> {
        self.rules[i0 * n_terms + i1]
    }

    /// The [`System`] this map computes: both inputs locked into their universes under `outside
    /// clamp`, the output's default the map's or, when none is declared, the middle of the output
    /// universe (what a FAAC map returns when nothing fires); one rule per table cell, in
    /// row-major signature order, `min` conjunction and implication, `max` aggregation.
    pub(super) fn system(&self, vars: &[FaacVar], scale: &[String]) -> System {
        let input = |v: VarId| {
            let var = &vars[v];
            Input {
                name: var.name.clone(),
                lo: var.lo,
                hi: var.hi,
                enabled: true,
                lock_range: self.out_of_range == OutOfRange::Clamp,
                terms: terms(var, scale),
            }
        };
        let out = &vars[self.output];
        let output = Output {
            name: out.name.clone(),
            lo: out.lo,
            hi: out.hi,
            enabled: true,
            lock_range: false,
            lock_previous: false,
            default: self.default.unwrap_or(0.5 * (out.lo + out.hi)),
            aggregation: Some(SNorm::Maximum),
            defuzzifier: Some(Defuzzifier::Integral {
                kind: IntegralKind::Centroid,
                sampling: self.sampling,
            }),
            terms: terms(out, scale),
        };
        let n = scale.len();
        let prop = |input: usize, term: TermId| {
            Antecedent::Prop(Proposition { var: VarRef::Input(input), hedges: Vec::new(), term: Some(term) })
        };
        let rules = (0..n)
            .flat_map(|i0| (0..n).map(move |i1| (i0, i1)))
            .filter_map(|(i0, i1)| {
                self.rule(i0, i1, n).map(|k| Rule {
                    antecedent: Antecedent::And(Box::new(prop(0, i0)), Box::new(prop(1, i1))),
                    conclusions: vec![Conclusion { output: 0, hedges: Vec::new(), term: k }],
                    weight: 1.0,
                })
            })
            .collect();
        System {
            name: self.name.clone(),
            inputs: vec![input(self.inputs[0]), input(self.inputs[1])],
            outputs: vec![output],
            blocks: vec![RuleBlock {
                name: String::new(),
                enabled: true,
                conjunction: Some(TNorm::Minimum),
                disjunction: None,
                implication: Some(TNorm::Minimum),
                activation: Activation::General,
                rules,
            }],
            semantics: self.semantics,
        }
    }
}

/// The scale's triangles of a FAAC-form variable as terms.
fn terms(v: &FaacVar, scale: &[String]) -> Vec<Term> {
    scale
        .iter()
        .zip(&v.terms)
        .map(|(name, t)| Term {
            name: name.clone(),
            shape: Shape::Triangle { a: t.a, b: t.b, c: t.c },
            height: 1.0,
        })
        .collect()
}

impl FaacVar {
    /// The declaration as the IR records it.
    pub(super) fn declared(&self, scale: &[String]) -> ir::Variable {
        ir::Variable {
            name: self.name.clone(),
            role: self.role,
            lo: self.lo,
            hi: self.hi,
            unit: self.unit.clone(),
            terms: terms(self, scale),
            uniform: self.uniform,
        }
    }
}
