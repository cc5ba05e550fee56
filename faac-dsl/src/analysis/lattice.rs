//! Whether a system fits the lattice kernel (the FAAC maps' closed-form code), and the data it
//! needs: [`lattice`] is the guard of the generator's first kernel rule.
//!
//! A system qualifies when it computes exactly what the lattice kernel computes:
//! - [`Semantics::EXACT`] (exact comparisons, NaN propagates);
//! - two enabled inputs, locked into finite universes `lo < hi` (clamped), and one enabled output
//!   with a finite universe, no lock-range or lock-previous, a finite default, `max` aggregation
//!   and a centroid (exact, or sampled at points that each output term's support contains, so
//!   that a fired term always has area);
//! - every term a triangle `a < b < c`, finite, height 1, and every output term meeting the
//!   output universe;
//! - one enabled block, `min` conjunction and implication, general activation, every rule
//!   `A is T and B is U then out is V` with no hedges, weight 1, at most one rule per pair of
//!   terms.

use super::sampling;
use crate::ir::{
    Activation, Antecedent, Defuzzifier, IntegralKind, Proposition, Rule, SNorm, Sampling, Semantics, Shape,
    System, TNorm, VarRef,
};

/// A triangle `(a, b, c)`: feet `a`, `c`, peak `b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tri {
    /// Left foot.
    pub a: f64,
    /// Peak.
    pub b: f64,
    /// Right foot.
    pub c: f64,
}

/// An input or the output of a lattice map.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis<'s> {
    /// The variable's name.
    pub name: &'s str,
    /// Lower end of its universe.
    pub lo: f64,
    /// Upper end of its universe.
    pub hi: f64,
    /// Its terms.
    pub terms: Vec<Tri>,
}

/// A map in the shape of the lattice kernel.
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice<'s> {
    /// The system.
    pub system: &'s System,
    /// The two inputs, in the system's order.
    pub inputs: [Axis<'s>; 2],
    /// The output.
    pub output: Axis<'s>,
    /// The consequent of each pair of input terms, row-major: `cells[i0 * n1 + i1]`.
    pub cells: Vec<Option<usize>>,
    /// The centroid's sampling.
    pub sampling: Sampling,
    /// The output when nothing fires.
    pub default: f64,
}

impl Lattice<'_> {
    /// The consequent of the rule on terms `(i0, i1)`.
    pub fn cell(&self, i0: usize, i1: usize) -> Option<usize> {
        self.cells[i0 * self.inputs[1].terms.len() + i1]
    }
}

/// The triangles of a variable's terms, if every term is a finite triangle `a < b < c` of height 1.
fn triangles(terms: &[crate::ir::Term]) -> Result<Vec<Tri>, String> {
    terms
        .iter()
        .map(|t| match t.shape {
            Shape::Triangle { a, b, c }
                if a < b && b < c && a.is_finite() && c.is_finite() && t.height == 1.0 =>
            {
                Ok(Tri { a, b, c })
            }
            _ => Err(format!("term `{}` is not a finite triangle a < b < c of height 1", t.name)),
        })
        .collect()
}

/// The input index and term of a plain proposition (`X is T`, no hedges).
fn plain(a: &Antecedent) -> Option<(usize, usize)> {
    match a {
        Antecedent::Prop(Proposition { var: VarRef::Input(i), hedges, term: Some(t) })
            if hedges.is_empty() =>
        {
            Some((*i, *t))
        }
        _ => None,
    }
}

/// The cell and consequent of a rule `A is T and B is U then out is V`.
fn cell_of(rule: &Rule) -> Option<((usize, usize), usize)> {
    let Antecedent::And(l, r) = &rule.antecedent else { return None };
    let ((il, tl), (ir, tr)) = (plain(l)?, plain(r)?);
    let cell = match (il, ir) {
        (0, 1) => (tl, tr),
        (1, 0) => (tr, tl),
        _ => return None,
    };
    match rule.conclusions.as_slice() {
        [c] if c.output == 0 && c.hedges.is_empty() && rule.weight == 1.0 => Some((cell, c.term)),
        _ => None,
    }
}

/// The system's data for the lattice kernel, or why it does not qualify.
pub fn lattice(system: &System) -> Result<Lattice<'_>, String> {
    if system.semantics != Semantics::EXACT {
        return Err(format!("its semantics are {}, not exact", system.semantics));
    }
    let ([i0, i1], [out]) = (system.inputs.as_slice(), system.outputs.as_slice()) else {
        return Err("it does not have two inputs and one output".to_string());
    };
    fn axis<'a>(name: &'a str, lo: f64, hi: f64, terms: &[crate::ir::Term]) -> Result<Axis<'a>, String> {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(format!("the universe of `{name}` is not finite with lo < hi"));
        }
        Ok(Axis { name, lo, hi, terms: triangles(terms)? })
    }
    for i in [i0, i1] {
        if !i.enabled || !i.lock_range {
            return Err(format!("input `{}` is not enabled and clamped", i.name));
        }
    }
    let inputs = [axis(&i0.name, i0.lo, i0.hi, &i0.terms)?, axis(&i1.name, i1.lo, i1.hi, &i1.terms)?];
    let output = axis(&out.name, out.lo, out.hi, &out.terms)?;
    let Some(Defuzzifier::Integral { kind: IntegralKind::Centroid, sampling }) = out.defuzzifier else {
        return Err("its output's defuzzifier is not a centroid".to_string());
    };
    if !out.enabled || out.lock_range || out.lock_previous || !out.default.is_finite() {
        return Err("its output is disabled, locked or has no finite default".to_string());
    }
    if out.aggregation != Some(SNorm::Maximum) {
        return Err("its aggregation is not max".to_string());
    }
    if let Some(t) = output.terms.iter().find(|t| !(t.a < output.hi && t.c > output.lo)) {
        return Err(format!("output term ({}, {}, {}) lies outside the output universe", t.a, t.b, t.c));
    }
    let cells = rules(system, &inputs)?;
    if !sampled_terms_have_area(&output, sampling) {
        return Err("a sample-free output term would fire with no area".to_string());
    }
    Ok(Lattice { system, inputs, output, cells, sampling, default: out.default })
}

/// The cells of the one block's rules, checked.
fn rules(system: &System, inputs: &[Axis<'_>; 2]) -> Result<Vec<Option<usize>>, String> {
    let [block] = system.blocks.as_slice() else {
        return Err("it does not have exactly one rule block".to_string());
    };
    if !block.enabled
        || block.conjunction != Some(TNorm::Minimum)
        || block.implication != Some(TNorm::Minimum)
        || block.activation != Activation::General
    {
        return Err("its block is not min/min with general activation".to_string());
    }
    let (n0, n1) = (inputs[0].terms.len(), inputs[1].terms.len());
    let mut cells = vec![None; n0 * n1];
    for rule in &block.rules {
        let Some(((t0, t1), k)) = cell_of(rule) else {
            return Err("a rule is not `A is T and B is U then out is V` with weight 1".to_string());
        };
        let slot = &mut cells[t0 * n1 + t1];
        if slot.is_some() {
            return Err("two rules share a pair of input terms".to_string());
        }
        *slot = Some(k);
    }
    Ok(cells)
}

/// Under a sampled centroid, whether every output term's support holds a sample point (so that
/// a term that fires always adds area, as the evaluator requires for a non-empty set).
fn sampled_terms_have_area(output: &Axis<'_>, s: Sampling) -> bool {
    match s {
        Sampling::Exact => true,
        Sampling::Endpoints(n) if n < 2 => false,
        Sampling::Midpoint(0) => false,
        _ => {
            let xs = sampling::points(output.lo, output.hi, s);
            output.terms.iter().all(|t| xs.iter().any(|&x| x > t.a && x < t.c))
        }
    }
}
