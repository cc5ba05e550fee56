//! The comparisons of a system's [`Semantics`]: exact (`<`, `==`, …) or fuzzylite's tolerant
//! ones (`≈` within [`EPSILON`]). Every comparison of a membership, a degree or a formula in the
//! evaluator and in generated code goes through a [`Cmp`], so that one declared semantics
//! decides all of them.

use crate::ir::{Comparisons, Semantics};

/// fuzzylite's tolerance for `≈` (`fuzzylite::macheps`).
pub const EPSILON: f64 = 1e-6;

/// The comparisons of one semantics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cmp {
    /// True for fuzzylite's tolerant comparisons.
    pub tolerant: bool,
}

impl Cmp {
    /// Exact comparisons.
    pub const EXACT: Cmp = Cmp { tolerant: false };
    /// fuzzylite's tolerant comparisons.
    pub const TOLERANT: Cmp = Cmp { tolerant: true };

    /// The comparisons of `semantics`.
    pub fn of(semantics: Semantics) -> Cmp {
        Cmp { tolerant: semantics.comparisons == Comparisons::Tolerant }
    }

    /// `a ≈ b`: equal; when tolerant also within [`EPSILON`] or both NaN (fuzzylite's
    /// `Op::isEq`).
    pub fn eq(self, a: f64, b: f64) -> bool {
        if self.tolerant {
            a == b || (a - b).abs() < EPSILON || (a.is_nan() && b.is_nan())
        } else {
            a == b
        }
    }

    /// `a ≺ b`: less and not ≈.
    pub fn lt(self, a: f64, b: f64) -> bool {
        !self.eq(a, b) && a < b
    }

    /// `a ≻ b`: greater and not ≈.
    pub fn gt(self, a: f64, b: f64) -> bool {
        !self.eq(a, b) && a > b
    }

    /// `a ≼ b`: ≈ or less.
    pub fn le(self, a: f64, b: f64) -> bool {
        self.eq(a, b) || a < b
    }

    /// `a ≽ b`: ≈ or greater.
    pub fn ge(self, a: f64, b: f64) -> bool {
        self.eq(a, b) || a > b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerant_comparisons_snap_within_epsilon_and_exact_ones_do_not() {
        let (t, e) = (Cmp::TOLERANT, Cmp::EXACT);
        assert!(t.eq(1.0, 1.0 + 0.9e-6) && !e.eq(1.0, 1.0 + 0.9e-6));
        assert!(!t.lt(1.0, 1.0 + 0.9e-6) && e.lt(1.0, 1.0 + 0.9e-6));
        assert!(t.lt(1.0, 1.0 + 1.1e-6));
        assert!(t.le(1.0 + 0.9e-6, 1.0) && !e.le(1.0 + 0.9e-6, 1.0));
        assert!(t.eq(f64::NAN, f64::NAN) && !e.eq(f64::NAN, f64::NAN));
        assert!(!t.gt(f64::NAN, 0.0) && !e.gt(f64::NAN, 0.0));
    }
}
