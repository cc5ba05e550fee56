//! Export to the fuzzylite language (FLL).
//!
//! One `Engine` per map (fuzzylite's importer reads one engine per file; see [`crate::export`]).
//! Mapping of the IR:
//! - inputs: `range: lo hi`, `lock-range: true` for `outside clamp` (fuzzylite then clamps the
//!   input to the range), `false` for `outside extend`;
//! - terms: `Triangle a b c`;
//! - output: `aggregation: Maximum`, `defuzzifier: Centroid N`, `default` = our fallback (the
//!   map's `default`, else the midpoint of the universe), `lock-range: false`;
//! - the centroid resolution: `midpoint N` → `N` (fuzzylite's centroid is exactly our midpoint
//!   rule); `samples N` → `N` (fuzzylite has no inclusive-ends sum; the midpoint rule on the same
//!   number of points is the nearest it offers); `exact` → [`EXACT_RESOLUTION`];
//! - rule block: `conjunction: Minimum`, `implication: Minimum`, `activation: General`, one
//!   `rule: if x0 is A and x1 is B then y is C` per table cell that has a rule, signature order.
//!
//! Numbers are written with Rust's shortest round-trip formatting, so reading them back gives the
//! same `f64`.

use std::fmt::Write as _;

use crate::eval::fallback;
use crate::ir::{Defuzz, MapId, OutOfRange, Program, Variable};

/// Centroid resolution written for `centroid exact`: the midpoint rule with this many points
/// errs by about 2e-8 of the output span on the shipped maps.
pub const EXACT_RESOLUTION: u32 = 10_000;

/// The fuzzylite centroid resolution that stands for a defuzzifier.
pub fn resolution(defuzz: Defuzz) -> u32 {
    match defuzz {
        Defuzz::Exact => EXACT_RESOLUTION,
        Defuzz::Samples(n) | Defuzz::Midpoint(n) => n,
    }
}

/// Every map of the program as FLL, one `Engine` after the other, separated by a blank line.
pub fn to_fll(program: &Program) -> String {
    let engines: Vec<String> = (0..program.maps.len()).map(|m| to_fll_map(program, m)).collect();
    engines.join("\n")
}

/// One map as a complete FLL engine.
pub fn to_fll_map(program: &Program, map: MapId) -> String {
    let m = &program.maps[map];
    let output = &program.variables[m.output];
    let mut out = String::new();
    let _ = writeln!(out, "Engine: {}", m.name);
    let _ = writeln!(out, "description: exported from a .fz map");
    for &input in &m.inputs {
        let v = &program.variables[input];
        let _ = writeln!(out, "InputVariable: {}", v.name);
        let _ = writeln!(out, "  enabled: true");
        let _ = writeln!(out, "  range: {} {}", v.lo, v.hi);
        let _ = writeln!(out, "  lock-range: {}", m.out_of_range == OutOfRange::Clamp);
        write_terms(&mut out, program, v);
    }
    let _ = writeln!(out, "OutputVariable: {}", output.name);
    let _ = writeln!(out, "  enabled: true");
    let _ = writeln!(out, "  range: {} {}", output.lo, output.hi);
    let _ = writeln!(out, "  lock-range: false");
    let _ = writeln!(out, "  aggregation: Maximum");
    let _ = writeln!(out, "  defuzzifier: Centroid {}", resolution(m.defuzz));
    let _ = writeln!(out, "  default: {}", fallback(m, output));
    let _ = writeln!(out, "  lock-previous: false");
    write_terms(&mut out, program, output);
    let _ = writeln!(out, "RuleBlock: rules");
    let _ = writeln!(out, "  enabled: true");
    let _ = writeln!(out, "  conjunction: Minimum");
    let _ = writeln!(out, "  disjunction: Maximum");
    let _ = writeln!(out, "  implication: Minimum");
    let _ = writeln!(out, "  activation: General");
    let n = program.scale.len();
    let [in0, in1] = m.inputs.map(|v| program.variables[v].name.as_str());
    for i0 in 0..n {
        for i1 in 0..n {
            if let Some(k) = m.rule(i0, i1, n) {
                let _ = writeln!(
                    out,
                    "  rule: if {in0} is {} and {in1} is {} then {} is {}",
                    program.scale[i0], program.scale[i1], output.name, program.scale[k]
                );
            }
        }
    }
    out
}

fn write_terms(out: &mut String, program: &Program, v: &Variable) {
    for (name, t) in program.scale.iter().zip(&v.terms) {
        let _ = writeln!(out, "  term: {name} Triangle {} {} {}", t.a, t.b, t.c);
    }
}
