//! A readable dump of a lowered [`Program`]: variables with their triangles, maps with their
//! rule tables as matrices in the orientation the author wrote, parameter blocks, and variants
//! with their flattened values.

use std::fmt::Write as _;

use crate::ir::names::{self, SNORMS, TNORMS};
use crate::ir::schema;
use crate::ir::schema::si_symbol;
use crate::ir::{Antecedent, Defuzzifier, ParamValue, Program, Role, Shape, System, Term, VarRef};

/// The SI unit of a parameter (flattened `_min` / `_max` names included), with a leading space.
fn unit_of(name: &str) -> String {
    let base = name
        .strip_suffix("_min")
        .or_else(|| name.strip_suffix("_max"))
        .filter(|b| schema::param(b).is_some_and(|p| p.kind == schema::Kind::Range));
    let dim = schema::param(base.unwrap_or(name))
        .map(|p| p.dim)
        .or_else(|| schema::FIXABLE.iter().find(|f| f.0 == name).map(|f| f.1));
    match dim.map(si_symbol) {
        Some(s) if !s.is_empty() => format!(" {s}"),
        _ => String::new(),
    }
}

/// Prints a program.
pub fn program(p: &Program) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "scale {}", p.scale.join(" "));
    out.push_str("\nvariables\n");
    for v in &p.variables {
        let role = match v.role {
            Role::Input => "input",
            Role::Output => "output",
        };
        let unit = v.unit.as_deref().map(|u| format!(" ({u})")).unwrap_or_default();
        let how = if v.uniform { "uniform" } else { "explicit" };
        let _ = writeln!(out, "  {role} {} in [{}, {}] SI{unit}, {how}", v.name, v.lo, v.hi);
        for t in &v.terms {
            let _ = writeln!(out, "    {:<4} {}", t.name, term_text(t));
        }
    }
    out.push_str("\nmaps\n");
    for m in &p.maps {
        map(&mut out, m);
    }
    out.push_str("\nparams\n");
    for b in &p.param_blocks {
        let _ = writeln!(out, "  {}", b.name);
        for e in &b.entries {
            match e.value {
                ParamValue::Scalar(v) => {
                    let choice = p.choices.iter().find(|c| c.block == b.name && c.name == e.name);
                    let choice = choice.map_or(String::new(), |c| {
                        format!(" choice [{}, {}] {}", c.lo, c.hi, if c.log { "log" } else { "lin" })
                    });
                    let _ = writeln!(out, "    {} = {v}{}{choice}", e.name, unit_of(&e.name));
                }
                ParamValue::Range(lo, hi) => {
                    let _ = writeln!(out, "    {} = [{lo}, {hi}]{}", e.name, unit_of(&e.name));
                }
            }
        }
    }
    out.push_str("\nvariants\n");
    for v in &p.variants {
        let parent = v.parent.as_deref().map(|x| format!(" : {x}")).unwrap_or_default();
        let _ = writeln!(out, "  variant {}{parent}", v.name);
        let slot = |s: Option<usize>| s.and_then(|m| p.maps.get(m)).map_or("off", |m| m.name.as_str());
        let _ = writeln!(out, "    mafm {}, dmrfm {}, rqsfm {}", slot(v.mafm), slot(v.dmrfm), slot(v.rqsfm));
        let onoff = |b: bool| if b { "on" } else { "off" };
        let _ = writeln!(
            out,
            "    tank {}, recovery {}, stiffness_adaptation {}, eps_measured {}",
            onoff(v.mechanisms.tank),
            onoff(v.mechanisms.recovery),
            onoff(v.mechanisms.stiffness_adaptation),
            onoff(v.mechanisms.eps_measured)
        );
        for (k, x) in &v.fixed {
            let _ = writeln!(out, "    fixed {k} = {x}{}", unit_of(k));
        }
        for (k, x) in &v.values {
            let _ = writeln!(out, "    {k} = {x}{}", unit_of(k));
        }
    }
    out
}

/// A term as `(a, b, c)` for a triangle, else its constructor and parameters.
fn term_text(t: &Term) -> String {
    let height = if t.height == 1.0 { String::new() } else { format!(" height {}", t.height) };
    match t.shape {
        Shape::Triangle { a, b, c } => format!("({a}, {b}, {c}){height}"),
        ref s => {
            let params: Vec<String> = names::shape_params(s).iter().map(|v| v.to_string()).collect();
            format!("{}({}){height}", names::shape_name(s), params.join(", "))
        }
    }
}

/// One map: its signature and semantics, its inputs' clamping, its outputs' settings, and each
/// block with its operators and its rules (a matrix when they form a two-input grid).
fn map(out: &mut String, m: &System) {
    let _ = writeln!(out, "  map {}", Program::signature(m));
    let _ = writeln!(out, "    semantics {}", m.semantics);
    for i in &m.inputs {
        let _ = writeln!(out, "    input {}: {}", i.name, if i.lock_range { "clamp" } else { "extend" });
    }
    for o in &m.outputs {
        let defuzz = match o.defuzzifier {
            Some(Defuzzifier::Integral { kind, sampling }) => {
                format!("{} {sampling:?}", names::short(&names::INTEGRALS, kind))
            }
            Some(Defuzzifier::Weighted { kind, mode }) => format!("weighted {kind:?} {mode:?}"),
            None => "none".to_string(),
        };
        let agg = o.aggregation.map_or("none", |s| names::short(&SNORMS, s));
        let _ = writeln!(
            out,
            "    output {}: aggregation {agg}, defuzzify {defuzz}, default {}",
            o.name, o.default
        );
    }
    for b in &m.blocks {
        let op = |t: Option<crate::ir::TNorm>| t.map_or("none", |t| names::short(&TNORMS, t));
        let _ = writeln!(
            out,
            "    block `{}`: and {}, or {}, implication {}, activation {:?}",
            b.name,
            op(b.conjunction),
            b.disjunction.map_or("none", |s| names::short(&SNORMS, s)),
            op(b.implication),
            b.activation
        );
        match grid(m, b) {
            Some(cells) => matrix(out, m, &cells),
            None => {
                for r in &b.rules {
                    let _ = writeln!(out, "      {}", crate::back::fll::rule_text(m, r));
                }
            }
        }
    }
}

/// The rules of a block as a grid `cells[i0][i1]` over a two-input, one-output map's terms, if
/// every rule is `A is T and B is U then out is V` and no pair of terms has two rules.
fn grid(m: &System, b: &crate::ir::RuleBlock) -> Option<Vec<Vec<Option<usize>>>> {
    let ([a, bb], [_]) = (m.inputs.as_slice(), m.outputs.as_slice()) else { return None };
    let mut cells = vec![vec![None; bb.terms.len()]; a.terms.len()];
    let prop = |x: &Antecedent| match x {
        Antecedent::Prop(p) if p.hedges.is_empty() => match (p.var, p.term) {
            (VarRef::Input(i), Some(t)) => Some((i, t)),
            _ => None,
        },
        _ => None,
    };
    for r in &b.rules {
        let Antecedent::And(l, rr) = &r.antecedent else { return None };
        let ((0, t0), (1, t1)) = (prop(l)?, prop(rr)?) else { return None };
        let [c] = r.conclusions.as_slice() else { return None };
        if r.weight != 1.0 || !c.hedges.is_empty() || cells[t0][t1].is_some() {
            return None;
        }
        cells[t0][t1] = Some(c.term);
    }
    Some(cells)
}

/// A grid as a matrix: rows the first input's terms, columns the second's.
fn matrix(out: &mut String, m: &System, cells: &[Vec<Option<usize>>]) {
    let (rows, cols, o) = (&m.inputs[0], &m.inputs[1], &m.outputs[0]);
    let _ = writeln!(out, "    rules {} \\ {}", rows.name, cols.name);
    let _ = write!(out, "      {:<4} ", "");
    for t in &cols.terms {
        let _ = write!(out, " {:<3}", t.name);
    }
    out.truncate(out.trim_end().len());
    out.push('\n');
    for (r, row) in cells.iter().enumerate() {
        let _ = write!(out, "      {:<4}|", rows.terms[r].name);
        for cell in row {
            let name = cell.and_then(|k| o.terms.get(k)).map_or("-", |t| t.name.as_str());
            let _ = write!(out, " {name:<3}");
        }
        out.truncate(out.trim_end().len());
        out.push('\n');
    }
}
