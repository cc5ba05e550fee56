//! Export to MATLAB Fuzzy Logic Toolbox `.fis` text files.
//!
//! One `[System]` per map (a `.fis` file holds one system; see [`crate::export`]): Mamdani with
//! `AndMethod='min'`, `ImpMethod='min'`, `AggMethod='max'`, `DefuzzMethod='centroid'`; the two
//! inputs as `[Input1]`, `[Input2]` in signature order and the output as `[Output1]`, each with
//! its `Range` and one `trimf` per scale term; `[Rules]` lines `i j, k (1) : 1` (1-based term
//! indices, weight 1, AND connection), one per table cell that has a rule.
//!
//! Numbers are written with Rust's shortest round-trip formatting.

use std::fmt::Write as _;

use crate::ir::{MapId, Program, Variable};

/// Every map of the program as `.fis` text, one `[System]` after the other, separated by a
/// blank line.
pub fn to_fis(program: &Program) -> String {
    let systems: Vec<String> = (0..program.maps.len()).map(|m| to_fis_map(program, m)).collect();
    systems.join("\n")
}

/// One map as a complete `.fis` system.
pub fn to_fis_map(program: &Program, map: MapId) -> String {
    let m = &program.maps[map];
    let n = program.scale.len();
    let n_rules = m.rules.iter().filter(|r| r.is_some()).count();
    let mut out = String::new();
    let _ = writeln!(out, "[System]");
    let _ = writeln!(out, "Name='{}'", m.name);
    let _ = writeln!(out, "Type='mamdani'");
    let _ = writeln!(out, "Version=2.0");
    let _ = writeln!(out, "NumInputs=2");
    let _ = writeln!(out, "NumOutputs=1");
    let _ = writeln!(out, "NumRules={n_rules}");
    let _ = writeln!(out, "AndMethod='min'");
    let _ = writeln!(out, "OrMethod='max'");
    let _ = writeln!(out, "ImpMethod='min'");
    let _ = writeln!(out, "AggMethod='max'");
    let _ = writeln!(out, "DefuzzMethod='centroid'");
    for (i, &input) in m.inputs.iter().enumerate() {
        let _ = writeln!(out);
        let _ = writeln!(out, "[Input{}]", i + 1);
        write_variable(&mut out, program, &program.variables[input]);
    }
    let _ = writeln!(out);
    let _ = writeln!(out, "[Output1]");
    write_variable(&mut out, program, &program.variables[m.output]);
    let _ = writeln!(out);
    let _ = writeln!(out, "[Rules]");
    for i0 in 0..n {
        for i1 in 0..n {
            if let Some(k) = m.rule(i0, i1, n) {
                let _ = writeln!(out, "{} {}, {} (1) : 1", i0 + 1, i1 + 1, k + 1);
            }
        }
    }
    out
}

fn write_variable(out: &mut String, program: &Program, v: &Variable) {
    let _ = writeln!(out, "Name='{}'", v.name);
    let _ = writeln!(out, "Range=[{} {}]", v.lo, v.hi);
    let _ = writeln!(out, "NumMFs={}", v.terms.len());
    for (i, (name, t)) in program.scale.iter().zip(&v.terms).enumerate() {
        let _ = writeln!(out, "MF{}='{name}':'trimf',[{} {} {}]", i + 1, t.a, t.b, t.c);
    }
}
