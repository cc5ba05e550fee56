//! The terms of general variables: each constructor (`gaussian(0, 1.5)`, `discrete((0, 1), ...)`,
//! ...) checked for its arity and parameters and converted to a [`fuzzy::Shape`] in SI units.

use super::error::{FuzzyError, ValueError};
use super::Lowerer;
use crate::front::fz::ast::{self, Arg, ShapeAst};
use crate::ir::names::shape_name;
use crate::ir::{Shape, Term};

/// How a parameter converts to SI units: an abscissa (×factor), an inverse abscissa such as a
/// slope (÷factor), or a plain number.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Dim {
    X,
    Inv,
    One,
}

use Dim::{Inv, One, X};

/// A term constructor: its name, its form as written in hints, its parameters.
struct Ctor {
    name: &'static str,
    form: &'static str,
    params: &'static [Dim],
}

/// Every term constructor, in the order hints list them (fuzzylite's FLL parameter order).
const CTORS: &[Ctor] = &[
    Ctor { name: "triangle", form: "triangle(a, b, c)", params: &[X, X, X] },
    Ctor { name: "trapezoid", form: "trapezoid(a, b, c, d)", params: &[X, X, X, X] },
    Ctor { name: "rectangle", form: "rectangle(start, end)", params: &[X, X] },
    Ctor { name: "gaussian", form: "gaussian(mean, sd)", params: &[X, X] },
    Ctor {
        name: "gaussian_product",
        form: "gaussian_product(mean_a, sd_a, mean_b, sd_b)",
        params: &[X, X, X, X],
    },
    Ctor { name: "bell", form: "bell(center, width, slope)", params: &[X, X, One] },
    Ctor { name: "sigmoid", form: "sigmoid(inflection, slope)", params: &[X, Inv] },
    Ctor {
        name: "sigmoid_difference",
        form: "sigmoid_difference(left, rising, falling, right)",
        params: &[X, Inv, Inv, X],
    },
    Ctor {
        name: "sigmoid_product",
        form: "sigmoid_product(left, rising, falling, right)",
        params: &[X, Inv, Inv, X],
    },
    Ctor { name: "zshape", form: "zshape(start, end)", params: &[X, X] },
    Ctor { name: "sshape", form: "sshape(start, end)", params: &[X, X] },
    Ctor {
        name: "pishape",
        form: "pishape(bottom_left, top_left, top_right, bottom_right)",
        params: &[X, X, X, X],
    },
    Ctor { name: "ramp", form: "ramp(start, end)", params: &[X, X] },
    Ctor { name: "cosine", form: "cosine(center, width)", params: &[X, X] },
    Ctor { name: "spike", form: "spike(center, width)", params: &[X, X] },
    Ctor { name: "concave", form: "concave(inflection, end)", params: &[X, X] },
    Ctor { name: "binary", form: "binary(start, direction)", params: &[X, X] },
    Ctor { name: "semi_ellipse", form: "semi_ellipse(start, end)", params: &[X, X] },
    Ctor { name: "arc", form: "arc(start, end)", params: &[X, X] },
    Ctor { name: "discrete", form: "discrete((x1, y1), (x2, y2), ...)", params: &[] },
    Ctor { name: "constant", form: "constant(value)", params: &[X] },
    Ctor { name: "linear", form: "linear(c1, ..., cn, c0)", params: &[] },
    Ctor { name: "function", form: "function(\"formula\")", params: &[] },
];

/// Names that a rule reads as hedges (or `any`), so no term may have them.
pub const RESERVED_TERM_NAMES: [&str; 6] = ["not", "very", "somewhat", "extremely", "seldom", "any"];

/// A finding on a shape's parameters: the index of the offending argument (or `None` for the
/// whole argument list) and what is wrong.
type Fault = (Option<usize>, String);

/// Checks the parameters of a fixed-arity shape (in the author's unit) and builds it.
///
/// The checks are the FLL reader's (`fll::read`), so that every term it accepts is writable as
/// `.fz`: every parameter finite, except a triangle's and trapezoid's outer ends (`-inf` on the
/// left, `inf` on the right) and a binary's direction; a triangle's and trapezoid's vertices in
/// ascending order. Everything else is accepted in either order, as fuzzylite does, and gives
/// what fuzzylite's formulas give (the reference evaluator never panics): decreasing
/// `ramp`/`arc`/`concave`/`sigmoid` shapes, `semi_ellipse` and `rectangle` with their ends
/// swapped (a swapped `rectangle` is 0 everywhere), `zshape`/`sshape`/`pishape` with any ends,
/// negative widths and standard deviations (squared or taken absolute by the formulas), and the
/// degenerate cases: `gaussian` with sd = 0 (0, NaN at the mean), `ramp` with start = end
/// (NaN), `bell`/`cosine`/`spike` with width 0, `binary` with direction = start (0).
fn build(name: &str, p: &[f64]) -> Result<Shape, Fault> {
    let need = |ok: bool, at: usize, why: &str| if ok { Ok(()) } else { Err((Some(at), why.to_string())) };
    let finite = |at: &[usize]| -> Result<(), Fault> {
        for &i in at {
            need(p[i].is_finite(), i, "must be finite")?;
        }
        Ok(())
    };
    let shape = match name {
        "triangle" => {
            need(p[0] < f64::INFINITY, 0, "must be below +inf")?;
            finite(&[1])?;
            need(p[2] > f64::NEG_INFINITY, 2, "must be above -inf")?;
            need(p[0] <= p[1], 1, "needs a <= b")?;
            need(p[1] <= p[2], 2, "needs b <= c")?;
            Shape::Triangle { a: p[0], b: p[1], c: p[2] }
        }
        "trapezoid" => {
            need(p[0] < f64::INFINITY, 0, "must be below +inf")?;
            need(p[1] < f64::INFINITY, 1, "must be below +inf")?;
            need(p[2] > f64::NEG_INFINITY, 2, "must be above -inf")?;
            need(p[3] > f64::NEG_INFINITY, 3, "must be above -inf")?;
            need(p[0] <= p[1], 1, "needs a <= b")?;
            need(p[1] <= p[2], 2, "needs b <= c")?;
            need(p[2] <= p[3], 3, "needs c <= d")?;
            Shape::Trapezoid { a: p[0], b: p[1], c: p[2], d: p[3] }
        }
        "binary" => {
            finite(&[0])?;
            need(!p[1].is_nan(), 1, "must be a number")?;
            Shape::Binary { start: p[0], direction: p[1] }
        }
        _ => {
            finite(&(0..p.len()).collect::<Vec<_>>())?;
            match name {
                "rectangle" => Shape::Rectangle { start: p[0], end: p[1] },
                "gaussian" => Shape::Gaussian { mean: p[0], sd: p[1] },
                "gaussian_product" => {
                    Shape::GaussianProduct { mean_a: p[0], sd_a: p[1], mean_b: p[2], sd_b: p[3] }
                }
                "bell" => Shape::Bell { center: p[0], width: p[1], slope: p[2] },
                "sigmoid" => Shape::Sigmoid { inflection: p[0], slope: p[1] },
                "sigmoid_difference" => {
                    Shape::SigmoidDifference { left: p[0], rising: p[1], falling: p[2], right: p[3] }
                }
                "sigmoid_product" => {
                    Shape::SigmoidProduct { left: p[0], rising: p[1], falling: p[2], right: p[3] }
                }
                "zshape" => Shape::ZShape { start: p[0], end: p[1] },
                "sshape" => Shape::SShape { start: p[0], end: p[1] },
                "pishape" => {
                    Shape::PiShape { bottom_left: p[0], top_left: p[1], top_right: p[2], bottom_right: p[3] }
                }
                "ramp" => Shape::Ramp { start: p[0], end: p[1] },
                "cosine" => Shape::Cosine { center: p[0], width: p[1] },
                "spike" => Shape::Spike { center: p[0], width: p[1] },
                "concave" => Shape::Concave { inflection: p[0], end: p[1] },
                "semi_ellipse" => Shape::SemiEllipse { start: p[0], end: p[1] },
                "arc" => Shape::Arc { start: p[0], end: p[1] },
                _ => Shape::Constant { value: p[0] },
            }
        }
    };
    Ok(shape)
}

impl Lowerer {
    /// Lowers one term of a general variable whose unit has the SI factor `factor`; reports
    /// and returns `None` on any fault.
    pub(super) fn general_term(&mut self, def: &ast::TermDef, factor: f64) -> Option<Term> {
        let height = match &def.height {
            None => 1.0,
            Some(h) => self.finite(h)?,
        };
        let shape = match &def.shape {
            ShapeAst::Short(abc) => {
                let span = abc[0].span.start..abc[2].span.end;
                let p = abc.iter().map(|n| n.value).collect::<Vec<_>>();
                let nums: Vec<&ast::Number> = abc.iter().collect();
                self.fixed_shape(&CTORS[0], &nums, &p, factor, span)?
            }
            ShapeAst::Ctor { name, args, args_span } => {
                let Some(ctor) = CTORS.iter().find(|c| c.name == name.name) else {
                    let known = CTORS.iter().map(|c| c.name.to_string()).collect();
                    self.report(FuzzyError::UnknownShape {
                        name: name.name.clone(),
                        span: name.span.clone(),
                        known,
                    });
                    return None;
                };
                self.ctor_shape(ctor, args, args_span.clone(), factor)?
            }
        };
        if def.height.is_some() && crate::analysis::shapes::is_takagi_sugeno(&shape) {
            let (shape_name, span) =
                (shape_name(&shape), def.height.as_ref().map(|h| h.span.clone()).unwrap_or_default());
            let form = CTORS.iter().find(|c| c.name == shape_name).map_or("", |c| c.form);
            let why = "has no height".to_string();
            self.report(FuzzyError::BadParameter { shape: shape_name, why, form, span });
            return None;
        }
        Some(Term { name: def.name.name.clone(), shape, height })
    }

    /// A constructor with its arguments.
    fn ctor_shape(&mut self, ctor: &Ctor, args: &[Arg], args_span: ast::Span, factor: f64) -> Option<Shape> {
        let arity = |this: &mut Self, found: String| {
            let span = args_span.clone();
            this.report(FuzzyError::Arity { shape: ctor.name, found, form: ctor.form, span });
            None
        };
        let describe = |args: &[Arg]| -> String {
            let points = args.iter().filter(|a| matches!(a, Arg::Point(..))).count();
            let strings = args.iter().filter(|a| matches!(a, Arg::Str(..))).count();
            match (args.len(), points, strings) {
                (0, _, _) => "none".to_string(),
                (n, 0, 0) => format!("{n} number(s)"),
                (n, _, _) => format!("{n} argument(s), {points} point(s) and {strings} string(s) among them"),
            }
        };
        match ctor.name {
            "function" => match args {
                [Arg::Str(text, span)] => {
                    // Checked here with every name taken for a variable; each map reading the
                    // variable parses it again with its own variables (`general::resolve_formulas`).
                    match crate::front::formula::parse(text, &|_| Some(crate::ir::VarRef::Input(0))) {
                        Ok(formula) => Some(Shape::Function { formula }),
                        Err(error) => {
                            let start = span.start + 1 + error.offset;
                            let span = start..start + error.len;
                            self.report(FuzzyError::BadFormula { error, span, vars: Vec::new() });
                            None
                        }
                    }
                }
                _ => arity(self, describe(args)),
            },
            "discrete" => {
                let mut points = Vec::new();
                for a in args {
                    let Arg::Point(x, y, _) = a else { return arity(self, describe(args)) };
                    points.push((x, y));
                }
                if points.is_empty() {
                    return arity(self, describe(args));
                }
                let mut out: Vec<(f64, f64)> = Vec::new();
                for (x, y) in points {
                    let (xv, yv) = (self.finite(x)?, self.finite(y)?);
                    if out.last().is_some_and(|&(px, _)| px > xv * factor) {
                        let why = "needs the x of the points in ascending order".to_string();
                        self.report(FuzzyError::BadParameter {
                            shape: ctor.name,
                            why,
                            form: ctor.form,
                            span: x.span.clone(),
                        });
                        return None;
                    }
                    out.push((xv * factor, yv));
                }
                Some(Shape::Discrete { points: out })
            }
            _ => {
                let mut nums = Vec::new();
                for a in args {
                    let Arg::Num(n) = a else { return arity(self, describe(args)) };
                    nums.push(n);
                }
                if ctor.name == "linear" {
                    let mut coefficients = Vec::new();
                    for n in nums {
                        coefficients.push(self.finite(n)?);
                    }
                    return Some(Shape::Linear { coefficients });
                }
                if nums.len() != ctor.params.len() {
                    return arity(self, describe(args));
                }
                for n in &nums {
                    if n.value.is_nan() {
                        self.report(ValueError::NonFinite { text: n.text.clone(), span: n.span.clone() });
                        return None;
                    }
                }
                let p: Vec<f64> = nums.iter().map(|n| n.value).collect();
                self.fixed_shape(ctor, &nums, &p, factor, args_span)
            }
        }
    }

    /// A fixed-arity shape from its numbers as written: checked in the author's unit, then
    /// converted to SI.
    fn fixed_shape(
        &mut self,
        ctor: &Ctor,
        nums: &[&ast::Number],
        p: &[f64],
        factor: f64,
        all: ast::Span,
    ) -> Option<Shape> {
        match build(ctor.name, p) {
            Ok(_) => {}
            Err((at, why)) => {
                let span = at.and_then(|i| nums.get(i)).map_or(all, |n| n.span.clone());
                self.report(FuzzyError::BadParameter { shape: ctor.name, why, form: ctor.form, span });
                return None;
            }
        }
        let si: Vec<f64> = p
            .iter()
            .zip(ctor.params)
            .map(|(&v, d)| match d {
                X => v * factor,
                Inv => v / factor,
                One => v,
            })
            .collect();
        build(ctor.name, &si).ok()
    }
}
