//! The sample points of an integral defuzzifier: the one definition that the evaluator, the
//! generated tables and the lattice kernel all use.

use crate::ir::Sampling;

/// The points at which `sampling` evaluates an aggregate over `[lo, hi]`:
/// - `Midpoint(n)`: fuzzylite's `lo + (i + ½)·dx`, `dx = (hi − lo)/n`, each computed afresh;
/// - `Endpoints(n)`: MATLAB's `linspace`, `lo + i·(hi − lo)/(n − 1)`; one point `lo` if n = 1;
/// - `Exact` and a count of 0: none.
pub fn points(lo: f64, hi: f64, sampling: Sampling) -> Vec<f64> {
    match sampling {
        Sampling::Midpoint(n) => {
            let dx = (hi - lo) / f64::from(n);
            (0..n).map(|i| lo + (f64::from(i) + 0.5) * dx).collect()
        }
        Sampling::Endpoints(1) => vec![lo],
        Sampling::Endpoints(n) => {
            let last = f64::from(n) - 1.0;
            (0..n).map(|i| lo + f64::from(i) * (hi - lo) / last).collect()
        }
        Sampling::Exact => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn midpoints_and_endpoints() {
        assert_eq!(points(0.0, 1.0, Sampling::Midpoint(4)), vec![0.125, 0.375, 0.625, 0.875]);
        assert_eq!(points(0.0, 1.0, Sampling::Endpoints(3)), vec![0.0, 0.5, 1.0]);
        assert_eq!(points(2.0, 3.0, Sampling::Endpoints(1)), vec![2.0]);
        assert!(points(0.0, 1.0, Sampling::Endpoints(0)).is_empty());
        assert!(points(0.0, 1.0, Sampling::Exact).is_empty());
    }
}
