//! The sampled integral defuzzifiers (§5), as fuzzylite 6.0 computes them (Debian's package, the
//! C++ this project can run; 7.0 changed the bisector and the three maxima, see docs/import.md),
//! with the system's comparisons. `xs` are the sample points ([`crate::analysis::sampling`]),
//! `ys` the aggregate there.

use crate::analysis::compare::Cmp;
use crate::ir::IntegralKind;

/// The defuzzifier `kind` of the samples.
pub fn sampled(kind: IntegralKind, xs: &[f64], ys: &[f64], cmp: Cmp) -> f64 {
    match kind {
        IntegralKind::Centroid => centroid(xs, ys),
        IntegralKind::Bisector => bisector(xs, ys, cmp),
        IntegralKind::SmallestOfMaximum => smallest_of_maximum(xs, ys, cmp),
        IntegralKind::LargestOfMaximum => largest_of_maximum(xs, ys, cmp),
        IntegralKind::MeanOfMaximum => mean_of_maximum(xs, ys, cmp),
    }
}

/// Centroid: `Σ y_i x_i / Σ y_i`, sums left to right; NaN if the area is 0 or a sample is NaN.
pub fn centroid(xs: &[f64], ys: &[f64]) -> f64 {
    let (mut moment, mut area) = (0.0, 0.0);
    for (&x, &y) in xs.iter().zip(ys) {
        moment += y * x;
        area += y;
    }
    moment / area
}

/// Bisector: a sweep from both ends, each step adding the next sample to the side whose area is
/// smaller (the left one on a tie, `≼`), until every sample is taken; then
/// `(L·x_R + R·x_L)/(L + R)` with the last points taken on each side (the range's ends if a
/// side took none).
pub fn bisector(xs: &[f64], ys: &[f64], cmp: Cmp) -> f64 {
    let n = xs.len();
    let (Some(&lo_x), Some(&hi_x)) = (xs.first(), xs.last()) else { return f64::NAN };
    let (mut left, mut right) = (0, 0);
    let (mut left_area, mut right_area) = (0.0, 0.0);
    let (mut x_left, mut x_right) = (lo_x, hi_x);
    for _ in 0..n {
        if cmp.le(left_area, right_area) {
            x_left = xs[left];
            left_area += ys[left];
            left += 1;
        } else {
            x_right = xs[n - 1 - right];
            right_area += ys[n - 1 - right];
            right += 1;
        }
    }
    (left_area * x_right + right_area * x_left) / (left_area + right_area)
}

/// Smallest of maximum: starting from −1, the first `x_i` whose `y_i ≻` the running maximum.
pub fn smallest_of_maximum(xs: &[f64], ys: &[f64], cmp: Cmp) -> f64 {
    let (mut best, mut at) = (-1.0, xs.first().copied().unwrap_or(f64::NAN));
    for (&x, &y) in xs.iter().zip(ys) {
        if cmp.gt(y, best) {
            at = x;
            best = y;
        }
    }
    at
}

/// Largest of maximum: starting from −1, the last `x_i` whose `y_i ≽` the running maximum.
pub fn largest_of_maximum(xs: &[f64], ys: &[f64], cmp: Cmp) -> f64 {
    let (mut best, mut at) = (-1.0, xs.last().copied().unwrap_or(f64::NAN));
    for (&x, &y) in xs.iter().zip(ys) {
        if cmp.ge(y, best) {
            best = y;
            at = x;
        }
    }
    at
}

/// Mean of maximum: the midpoint of the first plateau of the maximum: a sample `≻` the running
/// maximum starts a plateau, samples `≈` it extend the plateau while it lasts, a sample `≺` it
/// ends it.
pub fn mean_of_maximum(xs: &[f64], ys: &[f64], cmp: Cmp) -> f64 {
    let mut best = -1.0;
    let (mut smallest, mut largest) =
        (xs.first().copied().unwrap_or(f64::NAN), xs.last().copied().unwrap_or(f64::NAN));
    let mut same_plateau = false;
    for (&x, &y) in xs.iter().zip(ys) {
        if cmp.gt(y, best) {
            best = y;
            smallest = x;
            largest = x;
            same_plateau = true;
        } else if same_plateau && cmp.eq(y, best) {
            largest = x;
        } else if cmp.lt(y, best) {
            same_plateau = false;
        }
    }
    0.5 * (largest + smallest)
}
