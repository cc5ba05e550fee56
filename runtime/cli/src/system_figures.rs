//! `faac plot` without the files: a fuzzy system's figures, drawn by [`crate::plot`].
//!
//! - **Terms** ([`terms`]): one panel per input and per output, every term's membership over the
//!   variable's range (the grid's span for an input on it), sampled at [`CURVE_POINTS`] points
//!   plus every breakpoint of a piecewise-linear term, so that peaks and corners are drawn
//!   exactly. A held input's value is marked. Takagi–Sugeno consequents are not membership
//!   functions: a `Constant` is drawn as a dashed line at its value, and `Linear` and `Function`
//!   consequents are named in the panel's note, not drawn.
//! - **Surface** ([`surfaces`]): for each output, a heat map over the two inputs of the
//!   [`Plane`] (the others held, as the title says), evaluated at the centre of each of N × N
//!   cells by the evaluator given; cells where the output is NaN are grey. A map of one input
//!   gets a line per output instead.

use faac_dsl::analysis::compare::Cmp;
use faac_dsl::eval::{membership, Context};
use faac_dsl::ir::{Shape, System, Term, VarRef};

use crate::evaluate::Batch;
use crate::plot::{CurvePanel, Curves, Heatmap};
use crate::surface::Plane;
use crate::table::format_number;

/// Uniform points per term curve (breakpoints come on top).
pub const CURVE_POINTS: usize = 600;

/// The breakpoints of a piecewise-linear shape (none for a smooth one).
fn breakpoints(shape: &Shape) -> Vec<f64> {
    match *shape {
        Shape::Triangle { a, b, c } => vec![a, b, c],
        Shape::Trapezoid { a, b, c, d } => vec![a, b, c, d],
        Shape::Rectangle { start, end } | Shape::Ramp { start, end } => vec![start, end],
        Shape::Discrete { ref points } => points.iter().map(|p| p.0).collect(),
        _ => Vec::new(),
    }
}

/// `term`'s membership over `[lo, hi]`: uniform points and its breakpoints inside the range
/// (each breakpoint twice, approached from both sides, so that a vertical side is drawn).
fn curve(term: &Term, (lo, hi): (f64, f64), cx: &Context<'_>) -> Vec<(f64, f64)> {
    let mut xs: Vec<f64> =
        (0..=CURVE_POINTS).map(|i| lo + (hi - lo) * i as f64 / CURVE_POINTS as f64).collect();
    let eps = (hi - lo) * 1e-9;
    for b in breakpoints(&term.shape).into_iter().filter(|b| *b > lo && *b < hi) {
        xs.extend([b - eps, b, b + eps]);
    }
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    xs.into_iter().map(|x| (x, membership(term, x, cx))).collect()
}

/// The terms figure of `system`, its inputs spanning `plane`'s axes and ranges.
pub fn terms(system: &System, plane: &Plane) -> Result<Curves, String> {
    let inputs = plane.base.clone();
    let vars = |v: VarRef| match v {
        VarRef::Input(i) => inputs.get(i).copied().unwrap_or(f64::NAN),
        VarRef::Output(_) => f64::NAN,
    };
    let cx = Context { inputs: &inputs, vars: &vars, cmp: Cmp::of(system.semantics) };
    let mut panels = Vec::new();
    for (i, v) in system.inputs.iter().enumerate() {
        let span = if i == plane.x.0 {
            plane.x.1
        } else if let Some((yi, s)) = plane.y.filter(|(yi, _)| *yi == i) {
            let _ = yi;
            s
        } else {
            finite_span(&v.name, v.lo, v.hi)?
        };
        let curves = v.terms.iter().map(|t| (t.name.clone(), curve(t, span, &cx))).collect();
        let held = plane.base.get(i).copied().filter(|x| x.is_finite());
        let marks = held.map(|x| (format!("held at {}", format_number(x)), x)).into_iter().collect();
        panels.push(CurvePanel {
            caption: format!("input {} on [{}, {}]", v.name, format_number(v.lo), format_number(v.hi)),
            x_label: v.name.clone(),
            x_range: span,
            curves,
            marks,
            y_range: Some((0.0, heights(&v.terms))),
            note: None,
        });
    }
    for o in &system.outputs {
        panels.push(output_panel(o, &cx)?);
    }
    Ok(Curves { title: format!("{}: terms", system.name), y_label: "membership".into(), panels })
}

/// The plot's top: 1, or the largest term height above it, with a margin.
fn heights(terms: &[Term]) -> f64 {
    terms.iter().map(|t| t.height).filter(|h| h.is_finite()).fold(1.0, f64::max) * 1.05
}

fn finite_span(name: &str, lo: f64, hi: f64) -> Result<(f64, f64), String> {
    if lo.is_finite() && hi.is_finite() && lo < hi {
        Ok((lo, hi))
    } else {
        Err(format!(
            "variable `{name}` has the range [{}, {}]: its terms cannot be drawn over it (an input on the grid takes --range {name}=LO:HI)",
            format_number(lo),
            format_number(hi)
        ))
    }
}

/// One output's panel: shaped terms as curves, constants as marks, the rest named.
fn output_panel(o: &faac_dsl::ir::Output, cx: &Context<'_>) -> Result<CurvePanel, String> {
    let span = finite_span(&o.name, o.lo, o.hi)?;
    let mut curves = Vec::new();
    let mut marks = Vec::new();
    let mut not_drawn = Vec::new();
    for t in &o.terms {
        match &t.shape {
            Shape::Constant { value } => {
                marks.push((format!("{} = {}", t.name, format_number(*value)), *value))
            }
            Shape::Linear { .. } | Shape::Function { .. } => not_drawn.push(t.name.as_str()),
            _ => curves.push((t.name.clone(), curve(t, span, cx))),
        }
    }
    let note = (!not_drawn.is_empty())
        .then(|| format!("not drawn (consequents that depend on the inputs): {}", not_drawn.join(", ")));
    let kind =
        if curves.is_empty() { " (Takagi–Sugeno consequents: constants at their value)" } else { "" };
    Ok(CurvePanel {
        caption: format!("output {} on [{}, {}]{kind}", o.name, format_number(o.lo), format_number(o.hi)),
        x_label: o.name.clone(),
        x_range: span,
        curves,
        marks,
        y_range: Some((0.0, heights(&o.terms))),
        note,
    })
}

/// What a surface figure is: a heat map over two inputs, or curves over one.
pub enum SurfaceFigure {
    /// Two inputs on the grid.
    Heatmap(Heatmap),
    /// One input.
    Curves(Curves),
}

/// The surface figures of `system` over `plane`, `n` cells (or points) per axis, evaluated by
/// `engine`: one per output.
pub fn surfaces(
    system: &System,
    plane: &Plane,
    n: usize,
    engine: &mut dyn Batch,
) -> Result<Vec<(String, SurfaceFigure)>, String> {
    let centres = |(lo, hi): (f64, f64)| -> Vec<f64> {
        (0..n).map(|i| lo + (i as f64 + 0.5) * (hi - lo) / n as f64).collect()
    };
    let xs = centres(plane.x.1);
    let ys = plane.y.map_or(vec![f64::NAN], |(_, s)| centres(s));
    let (ni, m) = (system.inputs.len(), system.outputs.len());
    let mut inputs = Vec::with_capacity(xs.len() * ys.len() * ni);
    for &y in &ys {
        for &x in &xs {
            let at = inputs.len();
            inputs.extend_from_slice(&plane.base);
            inputs[at + plane.x.0] = x;
            if let Some((yi, _)) = plane.y {
                inputs[at + yi] = y;
            }
        }
    }
    let rows = xs.len() * ys.len();
    let mut out = vec![0.0; rows * m];
    for start in (0..rows).step_by(crate::evaluate::CHUNK) {
        let k = crate::evaluate::CHUNK.min(rows - start);
        engine.process(&inputs[start * ni..(start + k) * ni], &mut out[start * m..(start + k) * m], k)?;
    }
    let held = if plane.notes.is_empty() { String::new() } else { format!(" ({})", plane.notes.join("; ")) };
    let x_name = &system.inputs[plane.x.0].name;
    let figures = system
        .outputs
        .iter()
        .enumerate()
        .map(|(k, o)| {
            let z: Vec<Vec<f64>> = (0..ys.len())
                .map(|j| (0..xs.len()).map(|i| out[(j * xs.len() + i) * m + k]).collect())
                .collect();
            let fig = match plane.y {
                Some((yi, y_range)) => SurfaceFigure::Heatmap(Heatmap {
                    title: format!(
                        "{}: {} over {x_name} and {}{held}",
                        system.name, o.name, system.inputs[yi].name
                    ),
                    x_label: x_name.clone(),
                    y_label: system.inputs[yi].name.clone(),
                    x_range: plane.x.1,
                    y_range,
                    z,
                    z_label: o.name.clone(),
                }),
                None => SurfaceFigure::Curves(Curves {
                    title: format!("{}: {} over {x_name}{held}", system.name, o.name),
                    y_label: o.name.clone(),
                    panels: vec![CurvePanel {
                        caption: String::new(),
                        x_label: x_name.clone(),
                        x_range: plane.x.1,
                        curves: vec![(
                            o.name.clone(),
                            xs.iter().copied().zip(z[0].iter().copied()).collect(),
                        )],
                        marks: Vec::new(),
                        y_range: None,
                        note: None,
                    }],
                }),
            };
            (o.name.clone(), fig)
        })
        .collect();
    Ok(figures)
}
