//! Where `Sampling::Exact` applies: the one check that the front ends' diagnostics, the
//! evaluator and the generator share.
//!
//! The aggregate of an output is piecewise linear, and its integral defuzzifiers exact, when
//! - the output's range is finite, with `lo < hi`;
//! - every term of the output is piecewise linear ([`super::shapes::is_piecewise_linear`]);
//! - every block concluding on the output implies with `Minimum` (clipping), `AlgebraicProduct`
//!   (scaling) or `BoundedDifference` (`max(0, μ + d − 1)`), each of which maps a linear piece to
//!   at most two;
//! - the aggregation is `Maximum`, `UnboundedSum`, `BoundedSum` or `NormalizedSum` (which equals
//!   `BoundedSum` on degrees in [0, 1]).
//!
//! Every other s-norm or t-norm is either non-linear (AlgebraicSum, Einstein, Hamacher) or has
//! ε-guarded jumps (Drastic, Nilpotent). All five integral defuzzifiers are then exact: centroid
//! and bisector as integrals, smallest, mean and largest of maximum as extrema.

use super::shapes::is_piecewise_linear;

/// The midpoint resolution the evaluator and the generator use where `Exact` is asked of an
/// output it does not apply to (a system built by hand; the front ends refuse it there).
pub const EXACT_FALLBACK: u32 = 10_000;
use crate::ir::{SNorm, System, TNorm};

/// `Ok` if the integral defuzzifiers of output `o` of `system` can be exact, else why not (one
/// lowercase clause, for a diagnostic's message).
pub fn support(system: &System, o: usize) -> Result<(), String> {
    let out = &system.outputs[o];
    if !(out.lo.is_finite() && out.hi.is_finite() && out.lo < out.hi) {
        return Err("its range is not finite with lo < hi".to_string());
    }
    if let Some(t) = out.terms.iter().find(|t| !is_piecewise_linear(&t.shape)) {
        return Err(format!("term `{}` is not piecewise linear", t.name));
    }
    if !matches!(
        out.aggregation,
        Some(SNorm::Maximum | SNorm::UnboundedSum | SNorm::BoundedSum | SNorm::NormalizedSum)
    ) {
        return Err(
            "only aggregation max, sum, bounded_sum or normalized_sum keeps the aggregate piecewise linear"
                .to_string(),
        );
    }
    let concludes =
        |b: &&crate::ir::RuleBlock| b.rules.iter().any(|r| r.conclusions.iter().any(|c| c.output == o));
    let linear = |t: Option<TNorm>| {
        matches!(t, Some(TNorm::Minimum | TNorm::AlgebraicProduct | TNorm::BoundedDifference))
    };
    if system.blocks.iter().filter(concludes).any(|b| !linear(b.implication)) {
        return Err("only implication min, prod or bounded_difference keeps the aggregate piecewise linear"
            .to_string());
    }
    Ok(())
}

/// Whether the integral defuzzifiers of output `o` can be exact ([`support`] is `Ok`).
pub fn supported(system: &System, o: usize) -> bool {
    support(system, o).is_ok()
}
