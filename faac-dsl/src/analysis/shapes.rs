//! The one classifier of shapes, and the ideal linear pieces of the piecewise-linear ones.
//!
//! - [`is_piecewise_linear`]: membership piecewise linear in `x` (what the exact integral
//!   handles): Triangle, Trapezoid, Rectangle, Ramp, Discrete, and Constant / Linear (constant
//!   in `x`).
//! - [`class`]: what a weighted defuzzifier makes of a term: Takagi–Sugeno (Constant, Linear,
//!   Function), Tsukamoto (the monotonic Ramp, Sigmoid, SShape, ZShape, Concave) or other.
//! - [`knots`] and [`piece`]: the breakpoints of a piecewise-linear term and the value of its
//!   linear piece containing a point, with exact comparisons and without fuzzylite's ε
//!   snapping (the exact integral's ideal shape, shared by the evaluator and the generator).

use crate::ir::{Shape, Term};

/// What a weighted defuzzifier makes of a term.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// Constant, Linear, Function: z is the term's value.
    TakagiSugeno,
    /// Concave, Ramp, Sigmoid, SShape, ZShape: z is the term's inverse at the degree.
    Tsukamoto,
    /// Any other shape.
    Other,
}

/// The weighted-defuzzifier class of a shape.
pub fn class(shape: &Shape) -> Class {
    match shape {
        Shape::Constant { .. } | Shape::Linear { .. } | Shape::Function { .. } => Class::TakagiSugeno,
        Shape::Concave { .. }
        | Shape::Ramp { .. }
        | Shape::Sigmoid { .. }
        | Shape::SShape { .. }
        | Shape::ZShape { .. } => Class::Tsukamoto,
        _ => Class::Other,
    }
}

/// True for the Takagi–Sugeno consequents (Constant, Linear, Function).
pub fn is_takagi_sugeno(shape: &Shape) -> bool {
    class(shape) == Class::TakagiSugeno
}

/// True for the monotonic shapes that Tsukamoto inference inverts.
pub fn is_monotonic(shape: &Shape) -> bool {
    class(shape) == Class::Tsukamoto
}

/// True for the shapes whose membership is piecewise linear in `x` (Constant and Linear are
/// constant in `x`).
pub fn is_piecewise_linear(shape: &Shape) -> bool {
    matches!(
        shape,
        Shape::Triangle { .. }
            | Shape::Trapezoid { .. }
            | Shape::Rectangle { .. }
            | Shape::Ramp { .. }
            | Shape::Discrete { .. }
            | Shape::Constant { .. }
            | Shape::Linear { .. }
    )
}

/// True for Constant and Linear, whose value does not depend on `x`.
pub fn is_constant_in_x(shape: &Shape) -> bool {
    matches!(shape, Shape::Constant { .. } | Shape::Linear { .. })
}

/// The breakpoints of a piecewise-linear term (its vertices, ends or points), in order; none
/// for the others.
pub fn knots(term: &Term) -> Vec<f64> {
    match &term.shape {
        Shape::Triangle { a, b, c } => vec![*a, *b, *c],
        Shape::Trapezoid { a, b, c, d } => vec![*a, *b, *c, *d],
        Shape::Rectangle { start, end } | Shape::Ramp { start, end } => vec![*start, *end],
        Shape::Discrete { points } => points.iter().map(|p| p.0).collect(),
        _ => Vec::new(),
    }
}

/// The value at `x` of the linear piece of `term` that contains `m` (exact comparisons); `h` is
/// the height, `v` the value of a term constant in `x` (Constant, Linear), which is returned
/// for every other shape too.
pub fn piece(term: &Term, h: f64, v: f64, m: f64, x: f64) -> f64 {
    match term.shape {
        Shape::Triangle { a, b, c } => {
            if m < a || m > c {
                0.0
            } else if m < b {
                if a == f64::NEG_INFINITY {
                    h
                } else {
                    h * (x - a) / (b - a)
                }
            } else if c == f64::INFINITY {
                h
            } else {
                h * (c - x) / (c - b)
            }
        }
        Shape::Trapezoid { a, b, c, d } => {
            if m < a || m > d {
                0.0
            } else if m < b {
                if a == f64::NEG_INFINITY {
                    h
                } else {
                    h * (x - a) / (b - a)
                }
            } else if m <= c || d == f64::INFINITY {
                h
            } else {
                h * (d - x) / (d - c)
            }
        }
        Shape::Rectangle { start, end } => {
            if start <= m && m <= end {
                h
            } else {
                0.0
            }
        }
        Shape::Ramp { start, end } => ramp_piece(start, end, h, m, x),
        Shape::Discrete { ref points } => {
            let (Some(&(x1, y1)), Some(&(xn, yn))) = (points.first(), points.last()) else {
                return f64::NAN;
            };
            if m <= x1 {
                h * y1
            } else if m >= xn {
                h * yn
            } else {
                let k = points.partition_point(|p| p.0 <= m).clamp(1, points.len() - 1);
                let ((xa, ya), (xb, yb)) = (points[k - 1], points[k]);
                h * ((yb - ya) / (xb - xa) * (x - xa) + ya)
            }
        }
        _ => v,
    }
}

/// A Ramp's linear piece containing `m` at `x`; 0 when `start == end` (fuzzylite 6.0's value of
/// a ramp with equal ends).
fn ramp_piece(start: f64, end: f64, h: f64, m: f64, x: f64) -> f64 {
    if start == end {
        0.0
    } else if start < end {
        if m <= start {
            0.0
        } else if m >= end {
            h
        } else {
            h * (x - start) / (end - start)
        }
    } else if m >= start {
        0.0
    } else if m <= end {
        h
    } else {
        h * (start - x) / (start - end)
    }
}
