//! The one table of names: what each operator, defuzzifier, hedge, comparison and shape of the IR
//! is called in `.fz`, in FLL and in FIS. The readers look names up here and the writers write
//! them from here, so that a name is spelled in one place.
//!
//! `.fz` and FIS share their short names for the norms and integral defuzzifiers (`min`,
//! `probor`, `centroid`); FLL uses fuzzylite's class names (`Minimum`, `AlgebraicSum`,
//! `Centroid`), which the FIS reader also accepts, as fuzzylite's does.

use super::{Comparison, Hedge, IntegralKind, SNorm, Shape, TNorm};

/// The resolution of an FLL integral defuzzifier written without one (`defuzzifier:
/// Centroid`): fuzzylite 7 and pyfuzzylite 8 use 1000 (fuzzylite 6 used 100).
pub const FLL_DEFAULT_RESOLUTION: u32 = 1000;

/// The number of points MATLAB's evalfis samples an output range with (`NumSamplePoints`).
pub const FIS_SAMPLES: u32 = 101;

/// An IR value and its names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Named<T: 'static> {
    /// The value.
    pub value: T,
    /// Its name in `.fz` and in FIS files.
    pub short: &'static str,
    /// Its name in FLL files (fuzzylite's class name).
    pub long: &'static str,
}

const fn n<T>(value: T, short: &'static str, long: &'static str) -> Named<T> {
    Named { value, short, long }
}

/// The t-norms.
pub const TNORMS: [Named<TNorm>; 7] = [
    n(TNorm::Minimum, "min", "Minimum"),
    n(TNorm::AlgebraicProduct, "prod", "AlgebraicProduct"),
    n(TNorm::BoundedDifference, "bounded_difference", "BoundedDifference"),
    n(TNorm::DrasticProduct, "drastic_product", "DrasticProduct"),
    n(TNorm::EinsteinProduct, "einstein_product", "EinsteinProduct"),
    n(TNorm::HamacherProduct, "hamacher_product", "HamacherProduct"),
    n(TNorm::NilpotentMinimum, "nilpotent_minimum", "NilpotentMinimum"),
];

/// The s-norms.
pub const SNORMS: [Named<SNorm>; 9] = [
    n(SNorm::Maximum, "max", "Maximum"),
    n(SNorm::AlgebraicSum, "probor", "AlgebraicSum"),
    n(SNorm::BoundedSum, "bounded_sum", "BoundedSum"),
    n(SNorm::DrasticSum, "drastic_sum", "DrasticSum"),
    n(SNorm::EinsteinSum, "einstein_sum", "EinsteinSum"),
    n(SNorm::HamacherSum, "hamacher_sum", "HamacherSum"),
    n(SNorm::NilpotentMaximum, "nilpotent_maximum", "NilpotentMaximum"),
    n(SNorm::NormalizedSum, "normalized_sum", "NormalizedSum"),
    n(SNorm::UnboundedSum, "sum", "UnboundedSum"),
];

/// The integral defuzzifiers.
pub const INTEGRALS: [Named<IntegralKind>; 5] = [
    n(IntegralKind::Centroid, "centroid", "Centroid"),
    n(IntegralKind::Bisector, "bisector", "Bisector"),
    n(IntegralKind::SmallestOfMaximum, "som", "SmallestOfMaximum"),
    n(IntegralKind::MeanOfMaximum, "mom", "MeanOfMaximum"),
    n(IntegralKind::LargestOfMaximum, "lom", "LargestOfMaximum"),
];

/// The hedges (the same in every format).
pub const HEDGES: [Named<Hedge>; 5] = [
    n(Hedge::Not, "not", "not"),
    n(Hedge::Very, "very", "very"),
    n(Hedge::Somewhat, "somewhat", "somewhat"),
    n(Hedge::Extremely, "extremely", "extremely"),
    n(Hedge::Seldom, "seldom", "seldom"),
];

/// The comparisons of the `threshold` activation (the same symbols in every format).
pub const COMPARISONS: [Named<Comparison>; 6] = [
    n(Comparison::Less, "<", "<"),
    n(Comparison::LessOrEqual, "<=", "<="),
    n(Comparison::Equal, "==", "=="),
    n(Comparison::NotEqual, "!=", "!="),
    n(Comparison::GreaterOrEqual, ">=", ">="),
    n(Comparison::Greater, ">", ">"),
];

/// The value named `name` by its short (`.fz`, FIS) name.
pub fn by_short<T: Copy>(table: &[Named<T>], name: &str) -> Option<T> {
    table.iter().find(|e| e.short == name).map(|e| e.value)
}

/// The value named `name` by its long (FLL) name.
pub fn by_long<T: Copy>(table: &[Named<T>], name: &str) -> Option<T> {
    table.iter().find(|e| e.long == name).map(|e| e.value)
}

/// The short (`.fz`, FIS) name of `value`.
pub fn short<T: Copy + PartialEq>(table: &[Named<T>], value: T) -> &'static str {
    table.iter().find(|e| e.value == value).map_or("?", |e| e.short)
}

/// The long (FLL) name of `value`.
pub fn long<T: Copy + PartialEq>(table: &[Named<T>], value: T) -> &'static str {
    table.iter().find(|e| e.value == value).map_or("?", |e| e.long)
}

/// The short names of a table, for a hint (`` `min`, `prod`, … ``).
pub fn list_short<T>(table: &[Named<T>]) -> String {
    table.iter().map(|e| format!("`{}`", e.short)).collect::<Vec<_>>().join(", ")
}

/// The long names of a table, for a hint.
pub fn list_long<T>(table: &[Named<T>]) -> String {
    table.iter().map(|e| format!("`{}`", e.long)).collect::<Vec<_>>().join(", ")
}

/// A shape's `.fz` constructor name and its FLL class name.
pub fn shape_names(shape: &Shape) -> (&'static str, &'static str) {
    match shape {
        Shape::Triangle { .. } => ("triangle", "Triangle"),
        Shape::Trapezoid { .. } => ("trapezoid", "Trapezoid"),
        Shape::Rectangle { .. } => ("rectangle", "Rectangle"),
        Shape::Gaussian { .. } => ("gaussian", "Gaussian"),
        Shape::GaussianProduct { .. } => ("gaussian_product", "GaussianProduct"),
        Shape::Bell { .. } => ("bell", "Bell"),
        Shape::Sigmoid { .. } => ("sigmoid", "Sigmoid"),
        Shape::SigmoidDifference { .. } => ("sigmoid_difference", "SigmoidDifference"),
        Shape::SigmoidProduct { .. } => ("sigmoid_product", "SigmoidProduct"),
        Shape::ZShape { .. } => ("zshape", "ZShape"),
        Shape::SShape { .. } => ("sshape", "SShape"),
        Shape::PiShape { .. } => ("pishape", "PiShape"),
        Shape::Ramp { .. } => ("ramp", "Ramp"),
        Shape::Cosine { .. } => ("cosine", "Cosine"),
        Shape::Spike { .. } => ("spike", "Spike"),
        Shape::Concave { .. } => ("concave", "Concave"),
        Shape::Binary { .. } => ("binary", "Binary"),
        Shape::SemiEllipse { .. } => ("semi_ellipse", "SemiEllipse"),
        Shape::Arc { .. } => ("arc", "Arc"),
        Shape::Discrete { .. } => ("discrete", "Discrete"),
        Shape::Constant { .. } => ("constant", "Constant"),
        Shape::Linear { .. } => ("linear", "Linear"),
        Shape::Function { .. } => ("function", "Function"),
    }
}

/// The `.fz` constructor name of a shape.
pub fn shape_name(shape: &Shape) -> &'static str {
    shape_names(shape).0
}

/// The parameters of a shape in constructor (= FLL) order, without the height: `discrete` as
/// `x1, y1, x2, y2, …`, `linear` its coefficients, `function` none.
pub fn shape_params(shape: &Shape) -> Vec<f64> {
    match shape {
        Shape::Triangle { a, b, c } => vec![*a, *b, *c],
        Shape::Trapezoid { a, b, c, d } => vec![*a, *b, *c, *d],
        Shape::Rectangle { start, end }
        | Shape::ZShape { start, end }
        | Shape::SShape { start, end }
        | Shape::Ramp { start, end }
        | Shape::SemiEllipse { start, end }
        | Shape::Arc { start, end } => vec![*start, *end],
        Shape::Gaussian { mean, sd } => vec![*mean, *sd],
        Shape::GaussianProduct { mean_a, sd_a, mean_b, sd_b } => vec![*mean_a, *sd_a, *mean_b, *sd_b],
        Shape::Bell { center, width, slope } => vec![*center, *width, *slope],
        Shape::Sigmoid { inflection, slope } => vec![*inflection, *slope],
        Shape::SigmoidDifference { left, rising, falling, right }
        | Shape::SigmoidProduct { left, rising, falling, right } => vec![*left, *rising, *falling, *right],
        Shape::PiShape { bottom_left, top_left, top_right, bottom_right } => {
            vec![*bottom_left, *top_left, *top_right, *bottom_right]
        }
        Shape::Cosine { center, width } | Shape::Spike { center, width } => vec![*center, *width],
        Shape::Concave { inflection, end } => vec![*inflection, *end],
        Shape::Binary { start, direction } => vec![*start, *direction],
        Shape::Discrete { points } => points.iter().flat_map(|&(x, y)| [x, y]).collect(),
        Shape::Constant { value } => vec![*value],
        Shape::Linear { coefficients } => coefficients.clone(),
        Shape::Function { .. } => Vec::new(),
    }
}

/// A number written so that it reads back exactly in every format (`nan`, `inf`, `-inf`, else
/// Rust's shortest round-trip decimal form).
pub fn number(v: f64) -> String {
    if v.is_nan() {
        "nan".to_string()
    } else if v == f64::INFINITY {
        "inf".to_string()
    } else if v == f64::NEG_INFINITY {
        "-inf".to_string()
    } else {
        format!("{v}")
    }
}

// ---------------------------------------------------------------------------------------------
// FIS: MF types and the hedge codes of rules.
// ---------------------------------------------------------------------------------------------

/// The hedge fractions of FIS rule codes (`2.2` = term 2, `very`).
pub const FIS_HEDGE_CODES: [(f64, &[Hedge]); 5] = [
    (0.01, &[Hedge::Seldom]),
    (0.05, &[Hedge::Somewhat]),
    (0.2, &[Hedge::Very]),
    (0.3, &[Hedge::Extremely]),
    (0.4, &[Hedge::Very, Hedge::Very]),
];

/// MATLAB / fuzzylite MF type → (FLL class, permutation: FLL parameter i = FIS parameter p[i]).
pub fn fis_mf_type(t: &str) -> Option<(&'static str, &'static [usize])> {
    Some(match t {
        "trimf" => ("Triangle", &[0, 1, 2]),
        "trapmf" => ("Trapezoid", &[0, 1, 2, 3]),
        "gaussmf" => ("Gaussian", &[1, 0]),
        "gauss2mf" => ("GaussianProduct", &[1, 0, 3, 2]),
        "gbellmf" => ("Bell", &[2, 0, 1]),
        "sigmf" => ("Sigmoid", &[1, 0]),
        "dsigmf" => ("SigmoidDifference", &[1, 0, 2, 3]),
        "psigmf" => ("SigmoidProduct", &[1, 0, 2, 3]),
        "zmf" => ("ZShape", &[0, 1]),
        "smf" => ("SShape", &[0, 1]),
        "pimf" => ("PiShape", &[0, 1, 2, 3]),
        "linsmf" => ("Ramp", &[0, 1]),
        "linzmf" => ("Ramp", &[1, 0]),
        "rectmf" => ("Rectangle", &[0, 1]),
        "rampmf" => ("Ramp", &[0, 1]),
        "cosinemf" => ("Cosine", &[0, 1]),
        "spikemf" => ("Spike", &[0, 1]),
        "concavemf" => ("Concave", &[0, 1]),
        "binarymf" => ("Binary", &[0, 1]),
        "Triangle" => ("Triangle", &[0, 1, 2]),
        "Trapezoid" => ("Trapezoid", &[0, 1, 2, 3]),
        "Rectangle" => ("Rectangle", &[0, 1]),
        "Gaussian" => ("Gaussian", &[0, 1]),
        "GaussianProduct" => ("GaussianProduct", &[0, 1, 2, 3]),
        "Bell" => ("Bell", &[0, 1, 2]),
        "Sigmoid" => ("Sigmoid", &[0, 1]),
        "SigmoidDifference" => ("SigmoidDifference", &[0, 1, 2, 3]),
        "SigmoidProduct" => ("SigmoidProduct", &[0, 1, 2, 3]),
        "ZShape" => ("ZShape", &[0, 1]),
        "SShape" => ("SShape", &[0, 1]),
        "PiShape" => ("PiShape", &[0, 1, 2, 3]),
        "Ramp" => ("Ramp", &[0, 1]),
        "Cosine" => ("Cosine", &[0, 1]),
        "Spike" => ("Spike", &[0, 1]),
        "Concave" => ("Concave", &[0, 1]),
        "Binary" => ("Binary", &[0, 1]),
        "SemiEllipse" => ("SemiEllipse", &[0, 1]),
        "Arc" => ("Arc", &[0, 1]),
        _ => return None,
    })
}

/// The FIS type and parameters (FIS order, without height) of a shape; `None` for `Function`.
pub fn fis_shape(shape: &Shape) -> Option<(&'static str, Vec<f64>)> {
    let (class, p) = (shape_names(shape).1, shape_params(shape));
    let t = match shape {
        Shape::Function { .. } => return None,
        Shape::Discrete { .. } => return Some(("discretemf", p)),
        Shape::Constant { .. } => return Some(("constant", p)),
        Shape::Linear { .. } => return Some(("linear", p)),
        Shape::Ramp { start, end } if start > end => return Some(("linzmf", vec![*end, *start])),
        Shape::Ramp { .. } => "linsmf",
        Shape::Triangle { .. } => "trimf",
        Shape::Trapezoid { .. } => "trapmf",
        Shape::Gaussian { .. } => "gaussmf",
        Shape::GaussianProduct { .. } => "gauss2mf",
        Shape::Bell { .. } => "gbellmf",
        Shape::Sigmoid { .. } => "sigmf",
        Shape::SigmoidDifference { .. } => "dsigmf",
        Shape::SigmoidProduct { .. } => "psigmf",
        Shape::ZShape { .. } => "zmf",
        Shape::SShape { .. } => "smf",
        Shape::PiShape { .. } => "pimf",
        Shape::Rectangle { .. } => "rectmf",
        Shape::Cosine { .. } => "cosinemf",
        Shape::Spike { .. } => "spikemf",
        Shape::Concave { .. } => "concavemf",
        Shape::Binary { .. } => "binarymf",
        Shape::SemiEllipse { .. } | Shape::Arc { .. } => class,
    };
    let (_, perm) = fis_mf_type(t)?;
    let mut out = vec![0.0; perm.len()];
    for (fll_i, &fis_i) in perm.iter().enumerate() {
        out[fis_i] = p[fll_i];
    }
    Some((t, out))
}
