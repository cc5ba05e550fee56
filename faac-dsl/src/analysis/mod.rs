//! What the evaluator and the generator both need to know about a system, computed once:
//! comparisons under its semantics ([`compare`]), formula values ([`formula`]), the shape
//! classifiers and the ideal linear pieces of piecewise-linear terms ([`shapes`]), the sample
//! points of integral defuzzifiers ([`sampling`]), where the exact integral applies
//! ([`exact`]), whether a map fits the lattice kernel ([`lattice`]) and the names of generated
//! items ([`names`]).
//!
//! Stage 2 (ARCHITECTURE.md): it reads the IR only; the evaluator, the back ends and the front
//! ends' checks read it.

pub mod checks;
pub mod compare;
pub mod exact;
pub mod formula;
pub mod lattice;
pub mod names;
pub mod sampling;
pub mod shapes;
