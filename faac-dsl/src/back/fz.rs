//! The `.fz` writer: a readable `.fz` file for a [`System`] (what `faac import FILE.fll|FILE.fis`
//! prints), such that lowering the file gives the system back.
//!
//! Layout: the variables with their terms, then one map with per-input (`outside`) and
//! per-output (`aggregation`, `defuzzify`, `default`, `lock`) settings written out in full, the
//! first rule block's operators and rules at map level (if it is unnamed) and every other block
//! as `block NAME { ... }`. A block whose rules form a two-input grid (each rule `in0 is A and
//! in1 is B` without hedges, weight 1, one conclusion on the one output, in row-major order)
//! is written as a labelled matrix, other blocks as rule lines.
//!
//! Names are never changed when they are made of ASCII letters, digits, `_` and `.` (every
//! name fuzzylite's sanitising leaves, and every name the FLL and FIS readers produce): a name
//! that is not a plain identifier (a keyword of the language, a hedge, `any`, a rule word
//! `if then and or with`, a name starting with a digit or containing `.`) is written as a raw
//! name `r#NAME`, which means NAME exactly. Only other names are renamed, and the file says so
//! in a `// renamed: OLD -> NEW` comment: their other characters become `_` (an empty name
//! becomes `_`), and a name that then collides with another gets `_2`, `_3`, ... (variables
//! share one namespace, each variable's terms another). An unnamed rule block after the first
//! is named `block_K` (K its index). Numbers are written in the shortest form that reads back
//! exactly; `function` formulas verbatim (they name the variables by their real names, never
//! `r#`).
//!
//! Round trip: for every system the readers build that lowers (see the tests), lowering the
//! written file gives an equal system, up to the renamings listed in the file.

use crate::ir::names::{self, COMPARISONS, INTEGRALS, SNORMS, TNORMS};
use crate::ir::{Activation, Antecedent, Defuzzifier, Hedge, Rule, RuleBlock, Sampling};
use crate::ir::{SNorm, Shape, System, TNorm, Term, VarRef, WeightedKind, WeightedMode};
use std::fmt::Write as _;

/// What `.fz` cannot express.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum WriteError {
    /// fuzzylite semantics without a `.fz` form; the text names them.
    Inexpressible(String),
}

impl std::fmt::Display for WriteError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WriteError::Inexpressible(what) => write!(f, "not expressible in .fz: {what}"),
        }
    }
}

impl std::error::Error for WriteError {}

/// Words that cannot be names in `.fz` (keywords, hedges, `any`, rule words).
const RESERVED: &[&str] = &[
    "scale",
    "input",
    "output",
    "map",
    "params",
    "variant",
    "rules",
    "rule",
    "uniform",
    "in",
    "is",
    "use",
    "fixed",
    "set",
    "off",
    "on",
    "if",
    "then",
    "and",
    "or",
    "with",
    "not",
    "very",
    "somewhat",
    "extremely",
    "seldom",
    "any",
];

/// True if `name` can be written as it is: a letter or `_`, then letters, digits and `_`, and
/// not a reserved word.
fn plain(name: &str) -> bool {
    name.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !RESERVED.contains(&name)
}

/// True for a character of a raw name `r#NAME`.
fn raw_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_' || c == '.'
}

/// How `name` (a name `.fz` can hold, see [`legal`]) is written: as it is if [`plain`], else
/// as a raw name `r#NAME`.
pub fn spelled(name: &str) -> String {
    if plain(name) {
        name.to_string()
    } else {
        format!("r#{name}")
    }
}

/// A name as `.fz` can hold it (before collisions are resolved): every name made of ASCII
/// letters, digits, `_` and `.` is kept (written raw if need be); otherwise the other
/// characters become `_` (and an empty name becomes `_`).
fn legal(name: &str) -> String {
    if !name.is_empty() && name.chars().all(raw_char) {
        return name.to_string();
    }
    let s: String = name.chars().map(|c| if raw_char(c) { c } else { '_' }).collect();
    if s.is_empty() {
        "_".to_string()
    } else {
        s
    }
}

/// Assigns legal, distinct names to `names` (in order), recording each renaming.
fn assign(names: &[&str], renamed: &mut Vec<(String, String)>, prefix: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for name in names {
        let base = legal(name);
        let mut candidate = base.clone();
        let mut k = 2;
        while out.contains(&candidate) || (candidate != *name && names.contains(&candidate.as_str())) {
            candidate = format!("{base}_{k}");
            k += 1;
        }
        if candidate != *name {
            renamed.push((format!("{prefix}{name}"), format!("{prefix}{}", spelled(&candidate))));
        }
        out.push(candidate);
    }
    out
}

/// A number in the shortest form that reads back exactly.
pub fn number(v: f64) -> String {
    if v.is_nan() {
        "nan".to_string()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.to_string()
    } else if v != 0.0 && (v.abs() >= 1e16 || v.abs() < 1e-5) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn tnorm(t: Option<TNorm>) -> &'static str {
    match t {
        None => "none",
        Some(t) => names::short(&TNORMS, t),
    }
}

fn snorm(s: Option<SNorm>) -> &'static str {
    match s {
        None => "none",
        Some(s) => names::short(&SNORMS, s),
    }
}

fn hedge(h: Hedge) -> &'static str {
    match h {
        Hedge::Not => "not",
        Hedge::Very => "very",
        Hedge::Somewhat => "somewhat",
        Hedge::Extremely => "extremely",
        Hedge::Seldom => "seldom",
    }
}

/// A term's definition: `name = shape(args) [height h]`.
fn term(t: &Term, name: &str) -> String {
    let args = match &t.shape {
        Shape::Discrete { points } => points
            .iter()
            .map(|&(x, y)| format!("({}, {})", number(x), number(y)))
            .collect::<Vec<_>>()
            .join(", "),
        Shape::Linear { coefficients } => {
            coefficients.iter().map(|&c| number(c)).collect::<Vec<_>>().join(", ")
        }
        Shape::Function { formula } => format!("\"{}\"", formula.text),
        s => names::shape_params(s).into_iter().map(number).collect::<Vec<_>>().join(", "),
    };
    let mut out = format!("{name} = {}({args})", names::shape_name(&t.shape));
    if t.height != 1.0 && !crate::analysis::shapes::is_takagi_sugeno(&t.shape) {
        let _ = write!(out, " height {}", number(t.height));
    }
    out
}

/// The names of one system's declarations after renaming.
struct Names {
    map: String,
    inputs: Vec<String>,
    outputs: Vec<String>,
    in_terms: Vec<Vec<String>>,
    out_terms: Vec<Vec<String>>,
}

impl Names {
    fn var(&self, v: VarRef) -> &str {
        match v {
            VarRef::Input(i) => &self.inputs[i],
            VarRef::Output(i) => &self.outputs[i],
        }
    }

    fn term(&self, v: VarRef, t: usize) -> &str {
        match v {
            VarRef::Input(i) => &self.in_terms[i][t],
            VarRef::Output(i) => &self.out_terms[i][t],
        }
    }
}

/// Writes one system as a `.fz` file.
pub fn write(system: &System) -> Result<String, WriteError> {
    write_all(std::slice::from_ref(system))
}

/// Writes several systems into one `.fz` file (their variables' names must not clash: each
/// system's are renamed apart from the previous ones').
pub fn write_all(systems: &[System]) -> Result<String, WriteError> {
    let mut renamed = Vec::new();
    let mut body = String::new();
    let mut taken_vars: Vec<String> = Vec::new();
    let mut taken_maps: Vec<String> = Vec::new();
    for s in systems {
        check(s)?;
        let var_names: Vec<&str> = s
            .inputs
            .iter()
            .map(|v| v.name.as_str())
            .chain(s.outputs.iter().map(|v| v.name.as_str()))
            .collect();
        let mut vars = assign(&var_names, &mut renamed, "");
        for (k, v) in vars.iter_mut().enumerate() {
            let mut n = 2;
            let base = v.clone();
            while taken_vars.contains(v) {
                *v = format!("{base}_{n}");
                n += 1;
            }
            if *v != base && var_names[k] == base {
                renamed.push((base.clone(), v.clone()));
            }
        }
        taken_vars.extend(vars.iter().cloned());
        let outputs = vars.split_off(s.inputs.len());
        let terms = |ts: &[Term], var: &str, renamed: &mut Vec<(String, String)>| {
            let names: Vec<&str> = ts.iter().map(|t| t.name.as_str()).collect();
            assign(&names, renamed, &format!("{var}."))
        };
        let in_terms: Vec<Vec<String>> =
            s.inputs.iter().zip(&vars).map(|(v, n)| terms(&v.terms, n, &mut renamed)).collect();
        let out_terms: Vec<Vec<String>> =
            s.outputs.iter().zip(&outputs).map(|(v, n)| terms(&v.terms, n, &mut renamed)).collect();
        let mut map = assign(&[s.name.as_str()], &mut renamed, "map ").remove(0);
        while taken_maps.contains(&map) {
            map.push('_');
        }
        taken_maps.push(map.clone());
        let sp = |v: Vec<String>| v.iter().map(|n| spelled(n)).collect::<Vec<_>>();
        let names = Names {
            map: spelled(&map),
            inputs: sp(vars),
            outputs: sp(outputs),
            in_terms: in_terms.into_iter().map(sp).collect(),
            out_terms: out_terms.into_iter().map(sp).collect(),
        };
        system(&mut body, s, &names, &mut renamed);
    }
    let mut out = String::new();
    for (from, to) in &renamed {
        let _ = writeln!(out, "// renamed: {from} -> {to}");
    }
    if !renamed.is_empty() {
        out.push('\n');
    }
    out.push_str(&body);
    Ok(out)
}

/// What `.fz` cannot express, as an error.
fn check(s: &System) -> Result<(), WriteError> {
    let fail = |what: String| Err(WriteError::Inexpressible(what));
    if let Some(v) = s.inputs.iter().find(|v| !v.enabled) {
        return fail(format!("the disabled input `{}`", v.name));
    }
    if let Some(v) = s.outputs.iter().find(|v| !v.enabled) {
        return fail(format!("the disabled output `{}`", v.name));
    }
    if let Some(b) = s.blocks.iter().find(|b| !b.enabled) {
        return fail(format!("the disabled rule block `{}`", b.name));
    }
    if s.inputs.is_empty() || s.outputs.is_empty() {
        return fail("a system without inputs or without outputs".to_string());
    }
    if s.blocks.iter().all(|b| b.rules.is_empty()) {
        return fail("a system without rules".to_string());
    }
    if s.blocks.first().is_some_and(|b| b.name.is_empty() && b.rules.is_empty()) {
        return fail("an unnamed first rule block without rules".to_string());
    }
    for b in &s.blocks {
        if let Some(r) = b.rules.iter().find(|r| !(0.0..=1.0).contains(&r.weight)) {
            return fail(format!("the rule weight {} (outside [0, 1])", number(r.weight)));
        }
    }
    Ok(())
}

fn system(out: &mut String, s: &System, n: &Names, renamed: &mut Vec<(String, String)>) {
    for (v, (name, terms)) in s.inputs.iter().zip(n.inputs.iter().zip(&n.in_terms)) {
        variable(out, "input", name, v.lo, v.hi, &v.terms, terms);
    }
    for (v, (name, terms)) in s.outputs.iter().zip(n.outputs.iter().zip(&n.out_terms)) {
        variable(out, "output", name, v.lo, v.hi, &v.terms, terms);
    }
    let outs =
        if n.outputs.len() == 1 { n.outputs[0].clone() } else { format!("({})", n.outputs.join(", ")) };
    let _ = writeln!(out, "map {}({}) -> {outs} {{", n.map, n.inputs.join(", "));
    let _ = writeln!(out, "    semantics {}", s.semantics.name());
    for (v, name) in s.inputs.iter().zip(&n.inputs) {
        let _ =
            writeln!(out, "    input {name} {{ outside {} }}", if v.lock_range { "clamp" } else { "extend" });
    }
    for (v, name) in s.outputs.iter().zip(&n.outputs) {
        let mut settings = vec![format!("aggregation {}", snorm(v.aggregation)), defuzzifier(v.defuzzifier)];
        settings.push(format!("default {}", number(v.default)));
        if v.lock_previous {
            settings.push("lock previous".to_string());
        }
        if v.lock_range {
            settings.push("lock range".to_string());
        }
        let _ = writeln!(out, "    output {name} {{ {} }}", settings.join("  "));
    }
    // Named blocks get legal names distinct from each other (`a b` and `a_b` would both be
    // `a_b`: the second becomes `a_b_2`, and the file says so); an unnamed block but the first
    // is `block_K`, apart from those.
    let named: Vec<&str> = s.blocks.iter().filter(|b| !b.name.is_empty()).map(|b| b.name.as_str()).collect();
    let legal_names = assign(&named, renamed, "block ");
    let mut next_named = legal_names.iter();
    let mut taken: Vec<String> = Vec::new();
    for (k, b) in s.blocks.iter().enumerate() {
        if k == 0 && b.name.is_empty() {
            out.push('\n');
            block_body(out, s, n, b, "    ");
            continue;
        }
        let name = if b.name.is_empty() {
            let mut name = format!("block_{k}");
            while legal_names.contains(&name) || taken.contains(&name) {
                name.push('_');
            }
            renamed.push((format!("map {} block #{k} (unnamed)", n.map), name.clone()));
            name
        } else {
            next_named.next().cloned().unwrap_or_default()
        };
        taken.push(name.clone());
        let _ = writeln!(out, "\n    block {} {{", spelled(&name));
        block_body(out, s, n, b, "        ");
        let _ = writeln!(out, "    }}");
    }
    let _ = writeln!(out, "}}\n");
}

fn variable(out: &mut String, role: &str, name: &str, lo: f64, hi: f64, terms: &[Term], names: &[String]) {
    let _ = writeln!(out, "{role} {name} in [{}, {}] {{", number(lo), number(hi));
    for (t, tn) in terms.iter().zip(names) {
        let _ = writeln!(out, "    {}", term(t, tn));
    }
    let _ = writeln!(out, "}}\n");
}

/// An output's defuzzifier as the `.fz` setting that declares it (`defuzzify centroid exact`).
pub fn defuzzifier(d: Option<Defuzzifier>) -> String {
    match d {
        None => "defuzzify none".to_string(),
        Some(Defuzzifier::Integral { kind, sampling }) => {
            let kind = names::short(&INTEGRALS, kind);
            let sampling = match sampling {
                Sampling::Exact => "exact".to_string(),
                Sampling::Endpoints(n) => format!("samples {n}"),
                Sampling::Midpoint(n) => format!("midpoint {n}"),
            };
            format!("defuzzify {kind} {sampling}")
        }
        Some(Defuzzifier::Weighted { kind, mode }) => {
            let kind = if kind == WeightedKind::Average { "average" } else { "sum" };
            let mode = match mode {
                WeightedMode::Automatic => "",
                WeightedMode::TakagiSugeno => " takagi_sugeno",
                WeightedMode::Tsukamoto => " tsukamoto",
            };
            format!("defuzzify weighted {kind}{mode}")
        }
    }
}

fn activation(a: Activation) -> String {
    match a {
        Activation::General => "general".to_string(),
        Activation::First { n, threshold } => format!("first {n} {}", number(threshold)),
        Activation::Last { n, threshold } => format!("last {n} {}", number(threshold)),
        Activation::Highest { n } => format!("highest {n}"),
        Activation::Lowest { n } => format!("lowest {n}"),
        Activation::Proportional => "proportional".to_string(),
        Activation::Threshold { op, value } => {
            let op = names::short(&COMPARISONS, op);
            format!("threshold {op} {}", number(value))
        }
    }
}

fn block_body(out: &mut String, s: &System, n: &Names, b: &RuleBlock, indent: &str) {
    let _ = writeln!(out, "{indent}and {}", tnorm(b.conjunction));
    let _ = writeln!(out, "{indent}or {}", snorm(b.disjunction));
    let _ = writeln!(out, "{indent}implication {}", tnorm(b.implication));
    let _ = writeln!(out, "{indent}activation {}", activation(b.activation));
    if let Some(grid) = grid(s, b) {
        let _ = writeln!(out, "{indent}rules {} \\ {} {{", n.inputs[0], n.inputs[1]);
        let header = &n.in_terms[1];
        let width = n.in_terms[0].iter().map(String::len).max().unwrap_or(1);
        let cell_w = header.iter().chain(&n.out_terms[0]).map(String::len).max().unwrap_or(1).max(1);
        let _ = writeln!(
            out,
            "{indent}    {:width$}   {}",
            "",
            header.iter().map(|h| format!("{h:cell_w$}")).collect::<Vec<_>>().join(" ").trim_end()
        );
        for (i0, label) in n.in_terms[0].iter().enumerate() {
            let cells: Vec<String> = (0..header.len())
                .map(|i1| {
                    let c = grid[i0 * header.len() + i1].map_or("-", |k| n.out_terms[0][k].as_str());
                    format!("{c:cell_w$}")
                })
                .collect();
            let _ = writeln!(out, "{indent}    {label:width$} | {}", cells.join(" ").trim_end());
        }
        let _ = writeln!(out, "{indent}}}");
        return;
    }
    for r in &b.rules {
        let _ = writeln!(out, "{indent}{}", rule(n, r));
    }
}

/// The cells of a block whose rules are exactly what a matrix gives (see the module docs).
fn grid(s: &System, b: &RuleBlock) -> Option<Vec<Option<usize>>> {
    if s.inputs.len() != 2 || s.outputs.len() != 1 || b.rules.is_empty() {
        return None;
    }
    let (n0, n1) = (s.inputs[0].terms.len(), s.inputs[1].terms.len());
    let mut cells = vec![None; n0 * n1];
    let mut last: Option<usize> = None;
    for r in &b.rules {
        let Antecedent::And(a, c) = &r.antecedent else { return None };
        let (Antecedent::Prop(p0), Antecedent::Prop(p1)) = (a.as_ref(), c.as_ref()) else { return None };
        let [concl] = r.conclusions.as_slice() else { return None };
        let plain =
            p0.hedges.is_empty() && p1.hedges.is_empty() && concl.hedges.is_empty() && r.weight == 1.0;
        let (VarRef::Input(0), VarRef::Input(1), Some(i0), Some(i1)) = (p0.var, p1.var, p0.term, p1.term)
        else {
            return None;
        };
        let k = i0 * n1 + i1;
        if !plain || concl.output != 0 || last.is_some_and(|l| l >= k) {
            return None;
        }
        last = Some(k);
        cells[k] = Some(concl.term);
    }
    Some(cells)
}

fn rule(n: &Names, r: &Rule) -> String {
    let conclusions: Vec<String> = r
        .conclusions
        .iter()
        .map(|c| {
            let v = VarRef::Output(c.output);
            let hs: String = c.hedges.iter().map(|h| format!("{} ", hedge(*h))).collect();
            format!("{} is {hs}{}", n.var(v), n.term(v, c.term))
        })
        .collect();
    let mut out = format!("if {} then {}", antecedent(n, &r.antecedent), conclusions.join(" and "));
    if r.weight != 1.0 {
        let _ = write!(out, " with {}", number(r.weight));
    }
    out
}

fn antecedent(n: &Names, a: &Antecedent) -> String {
    match a {
        Antecedent::Prop(p) => {
            let hs: String = p.hedges.iter().map(|h| format!("{} ", hedge(*h))).collect();
            let t = p.term.map_or("any", |t| n.term(p.var, t));
            format!("{} is {hs}{t}", n.var(p.var))
        }
        Antecedent::And(l, r) => {
            // `and` binds tighter than `or` and both associate to the left.
            let l = match l.as_ref() {
                Antecedent::Or(..) => format!("({})", antecedent(n, l)),
                _ => antecedent(n, l),
            };
            let r = match r.as_ref() {
                Antecedent::Prop(_) => antecedent(n, r),
                _ => format!("({})", antecedent(n, r)),
            };
            format!("{l} and {r}")
        }
        Antecedent::Or(l, r) => {
            let r = match r.as_ref() {
                Antecedent::Or(..) => format!("({})", antecedent(n, r)),
                _ => antecedent(n, r),
            };
            format!("{} or {r}", antecedent(n, l))
        }
    }
}

#[cfg(test)]
mod tests;
