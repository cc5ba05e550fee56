//! `faac eval --explain`: what the reference evaluator did with each row, as MATLAB's rule viewer
//! and fuzzylite's Qt tool show it.
//!
//! For each row, in this order:
//! - the row's line and every input's value, then for each input the membership degree of
//!   each of its terms at that value (after lock-range clamping, as the evaluator uses it);
//! - for each rule block, its operators and activation method, then each rule's degree
//!   (`weight × antecedent`, as the block computed it: [`Evaluator::rule_degrees`]) and its text;
//!   `-` for a rule of a disabled block;
//! - for each output, its crisp value (the defuzzified value after lock-previous, default and
//!   lock-range), how it was defuzzified, the aggregated fuzzy set as the list of the terms the
//!   rules activated with their degrees (a term activated by several rules is listed once per
//!   activation, in the order they fired), and for an integral defuzzifier the aggregate at the
//!   points the defuzzifier samples, drawn as [`SPARK_POINTS`] bars (each the highest point of its
//!   stretch of the range) with its maximum.
//!
//! Degrees are printed to 4 decimals, values in the shortest form that reads back exactly.

use std::fmt::Write as _;
use std::io::{BufRead, Write};

use faac_dsl::analysis::sampling::points;
use faac_dsl::eval::Evaluator;
use faac_dsl::ir::{Defuzzifier, Sampling, System};

use crate::evaluate::{EvalError, Layout};
use crate::table::{format_number, Row, TableReader};

/// Bars of the aggregate's sparkline.
pub const SPARK_POINTS: usize = 60;

/// Points the sparkline samples for an output defuzzified exactly.
pub const EXACT_POINTS: u32 = 1200;

/// A degree to 4 decimals, trailing zeros dropped (`0.5`, `0.1353`, `1`, `nan`).
fn degree(d: f64) -> String {
    if !d.is_finite() {
        return format_number(d);
    }
    let s = format!("{d:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Streams the explanation of every row of `reader` to `out`.
pub fn stream<R: BufRead, W: Write>(
    system: &System,
    reader: &mut TableReader<R>,
    out: &mut W,
) -> Result<(), EvalError> {
    let layout = Layout::new(system, reader.header(), |n| reader.column(n))?;
    let mut engine = Evaluator::new(system);
    let mut row = Row::default();
    let mut inputs = vec![0.0; system.inputs.len()];
    let mut data_row = 0;
    while reader.next_row(&mut row)? {
        data_row += 1;
        for (x, &c) in inputs.iter_mut().zip(&layout.inputs) {
            *x = reader.value(&row, c)?;
        }
        engine.process(&inputs);
        let text = explain(system, &engine, data_row, row.line);
        out.write_all(text.as_bytes()).map_err(EvalError::Write)?;
    }
    out.flush().map_err(EvalError::Write)
}

/// The explanation of the last row `engine` processed.
pub fn explain(system: &System, engine: &Evaluator, data_row: usize, line: usize) -> String {
    let mut s = String::new();
    let values: Vec<String> = system
        .inputs
        .iter()
        .zip(engine.inputs())
        .map(|(i, &x)| format!("{} = {}", i.name, format_number(x)))
        .collect();
    let _ = writeln!(s, "row {data_row} (line {line}): {}", values.join(", "));
    memberships(system, engine, &mut s);
    rules(system, engine, &mut s);
    outputs(system, engine, &mut s);
    s.push('\n');
    s
}

/// Each input's terms at its value.
fn memberships(system: &System, engine: &Evaluator, s: &mut String) {
    for (i, input) in system.inputs.iter().enumerate() {
        let x = engine.inputs()[i];
        let terms: Vec<String> =
            input.terms.iter().map(|t| format!("{} {}", t.name, degree(engine.membership(t, x)))).collect();
        let off = if input.enabled { "" } else { " (disabled: every proposition on it is 0)" };
        let _ = writeln!(s, "  {} = {}{off}: {}", input.name, format_number(x), terms.join(", "));
    }
}

/// Each block's rules with their degrees.
fn rules(system: &System, engine: &Evaluator, s: &mut String) {
    for (b, block) in system.blocks.iter().enumerate() {
        let name = if block.name.is_empty() { String::new() } else { format!(" {}", block.name) };
        let op = |o: Option<String>| o.unwrap_or_else(|| "none".into());
        let _ = writeln!(
            s,
            "  block{name}{}: and {}, or {}, implication {}, activation {:?}",
            if block.enabled { "" } else { " (disabled)" },
            op(block.conjunction.map(|t| format!("{t:?}"))),
            op(block.disjunction.map(|t| format!("{t:?}"))),
            op(block.implication.map(|t| format!("{t:?}"))),
            block.activation
        );
        let degrees = engine.rule_degrees(b);
        for (r, rule) in block.rules.iter().enumerate() {
            let d = degrees.get(r).copied().unwrap_or(f64::NAN);
            let shown = if block.enabled { degree(d) } else { "-".to_string() };
            let _ = writeln!(
                s,
                "    rule {:>2}: {shown:>6}  {}",
                r + 1,
                faac_dsl::back::fll::rule_text(system, rule)
            );
        }
    }
}

/// Each output: value, defuzzifier, fuzzy set, aggregate.
fn outputs(system: &System, engine: &Evaluator, s: &mut String) {
    for (o, out) in system.outputs.iter().enumerate() {
        let how = faac_dsl::back::fz::defuzzifier(out.defuzzifier);
        let _ = writeln!(s, "  {} = {} ({how})", out.name, format_number(engine.outputs()[o]));
        let set = engine.fuzzy_set(o);
        if set.is_empty() {
            let _ = writeln!(s, "    fuzzy set: empty (no rule fired)");
            continue;
        }
        let entries: Vec<String> =
            set.iter().map(|e| format!("{} {}", out.terms[e.term].name, degree(e.degree))).collect();
        let _ = writeln!(s, "    fuzzy set: {}", entries.join(", "));
        if matches!(out.defuzzifier, Some(Defuzzifier::Integral { .. })) && (out.lo + out.hi).is_finite() {
            let _ = writeln!(s, "    {}", sparkline(engine, o, out));
        }
    }
}

/// The aggregate of output `o` over `[lo, hi]` as [`SPARK_POINTS`] bars scaled to its maximum,
/// each bar the highest of the points in its stretch of the range: the points the defuzzifier
/// samples (or [`EXACT_POINTS`] midpoints for an exact one), so that the maximum shown is the
/// one the defuzzifier sees.
fn sparkline(engine: &Evaluator, o: usize, out: &faac_dsl::ir::Output) -> String {
    const BARS: [char; 9] = [' ', '▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];
    let (lo, hi) = (out.lo, out.hi);
    let xs = match out.defuzzifier {
        Some(Defuzzifier::Integral {
            sampling: s @ (Sampling::Midpoint(_) | Sampling::Endpoints(_)),
            ..
        }) => points(lo, hi, s),
        _ => points(lo, hi, Sampling::Midpoint(EXACT_POINTS)),
    };
    let mut bins = [f64::NEG_INFINITY; SPARK_POINTS];
    let mut nan = [false; SPARK_POINTS];
    for &x in &xs {
        let b = (((x - lo) / (hi - lo)) * SPARK_POINTS as f64).floor().clamp(0.0, SPARK_POINTS as f64 - 1.0)
            as usize;
        let y = engine.aggregate(o, x).unwrap_or(f64::NAN);
        if y.is_nan() {
            nan[b] = true;
        } else {
            bins[b] = bins[b].max(y);
        }
    }
    let max = bins.iter().copied().filter(|y| y.is_finite()).fold(0.0, f64::max);
    let bars: String = bins
        .iter()
        .zip(nan)
        .map(|(&y, nan)| match y {
            _ if nan => '?',
            y if !y.is_finite() || max <= 0.0 => BARS[0],
            y => BARS[((y / max).clamp(0.0, 1.0) * 8.0).round() as usize],
        })
        .collect();
    format!(
        "aggregate on [{}, {}] ({} points): |{bars}| max {}",
        format_number(lo),
        format_number(hi),
        xs.len(),
        degree(max)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tipper_row_is_explained() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../tests/fixtures/import/tipper.fll"
        ))
        .unwrap();
        let system = faac_dsl::front::fll::read(&text).unwrap();
        let mut reader = TableReader::new("service food\n5 9\n".as_bytes(), None).unwrap();
        let mut out = Vec::new();
        stream(&system, &mut reader, &mut out).unwrap();
        let out = String::from_utf8(out).unwrap();
        let y = faac_dsl::eval::eval(&system, &[5.0, 9.0])[0];
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines[0], "row 1 (line 2): service = 5, food = 9");
        assert_eq!(lines[1], "  service = 5: poor 0.0039, good 1, excellent 0.0039");
        assert_eq!(lines[2], "  food = 9: rancid 0, delicious 1");
        assert!(lines[3].starts_with("  block rules: and Minimum, or Maximum, implication Minimum"), "{out}");
        assert_eq!(lines[4], "    rule  1: 0.0039  if service is poor or food is rancid then tip is cheap");
        assert_eq!(lines[5], "    rule  2:      1  if service is good then tip is average");
        assert_eq!(
            lines[6],
            "    rule  3:      1  if service is excellent or food is delicious then tip is generous"
        );
        assert_eq!(lines[7], format!("  tip = {} (defuzzify centroid midpoint 1000)", format_number(y)));
        assert_eq!(lines[8], "    fuzzy set: cheap 0.0039, average 1, generous 1");
        assert!(
            lines[9].starts_with("    aggregate on [0, 30] (1000 points): |")
                && lines[9].ends_with("| max 0.999"),
            "{out}"
        );
    }
}
