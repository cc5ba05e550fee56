//! MATLAB's `.fis` text format, written: [`write`] gives `Version=2.0` files; it refuses
//! ([`WriteError`]) what FIS cannot say (see the function's docs).

use crate::ir::names::{self, number as fmt_number, FIS_SAMPLES as MATLAB_SAMPLES};
use crate::ir::{
    Activation, Antecedent, Defuzzifier, Hedge, IntegralKind, Proposition, Rule, RuleBlock, SNorm, Sampling,
    Shape, System, TNorm, Term, VarRef, WeightedKind, WeightedMode,
};

/// What a [`System`] uses that the FIS format cannot express.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WriteError {
    /// One line per problem.
    pub problems: Vec<String>,
}

impl std::fmt::Display for WriteError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the system cannot be written as FIS: {}", self.problems.join("; "))
    }
}

impl std::error::Error for WriteError {}

fn hedge_code(hedges: &[Hedge]) -> Option<(bool, f64)> {
    let (not, rest) = match hedges.split_first() {
        Some((Hedge::Not, rest)) => (true, rest),
        _ => (false, hedges),
    };
    if rest.is_empty() {
        return Some((not, 0.0));
    }
    names::FIS_HEDGE_CODES.iter().find(|(_, h)| *h == rest).map(|(f, _)| (not, *f))
}

fn code_text(not: bool, k: usize, frac: f64) -> String {
    let v = k as f64 + frac;
    let s = fmt_number(v);
    if not {
        format!("-{s}")
    } else {
        s
    }
}

/// Writes `system` as a `Version=2.0` FIS file, or says what FIS cannot express.
pub fn write(system: &System) -> Result<String, WriteError> {
    use std::fmt::Write as _;
    let mut problems = Vec::new();
    let block = match system.blocks.as_slice() {
        [b] => Some(b),
        [] => {
            problems.push("a FIS system has exactly one rule block; this one has none".to_string());
            None
        }
        bs => {
            problems.push(format!("a FIS system has exactly one rule block; this one has {}", bs.len()));
            None
        }
    };
    let defuzz = system.outputs.first().and_then(|o| o.defuzzifier);
    let agg = system.outputs.first().and_then(|o| o.aggregation);
    for o in &system.outputs {
        if o.defuzzifier != defuzz || o.aggregation != agg {
            problems.push(format!(
                "output `{}`: every output of a FIS shares one aggregation and defuzzifier",
                o.name
            ));
        }
        if !system.outputs.is_empty() && o.defuzzifier.is_none() {
            problems.push(format!("output `{}` has no defuzzifier", o.name));
        }
    }
    let (weighted, defuzz_name) = defuzzifier_fis(defuzz, &mut problems);
    if weighted && agg.is_some() {
        problems.push("a Sugeno FIS sums its rules: the outputs' aggregation must be none".to_string());
    }
    check_block(system, block, weighted, &mut problems);
    let mut s = String::new();
    let _ = writeln!(s, "[System]");
    let _ = writeln!(s, "Name='{}'", system.name);
    let _ = writeln!(s, "Type='{}'", if weighted { "sugeno" } else { "mamdani" });
    let _ = writeln!(s, "Version=2.0");
    let _ = writeln!(s, "NumInputs={}", system.inputs.len());
    let _ = writeln!(s, "NumOutputs={}", system.outputs.len());
    let _ = writeln!(s, "NumRules={}", block.map_or(0, |b| b.rules.len()));
    if let Some(b) = block {
        if let Some(t) = b.conjunction {
            let _ = writeln!(s, "AndMethod='{}'", tnorm_fis(t));
        }
        if let Some(o) = b.disjunction {
            let _ = writeln!(s, "OrMethod='{}'", snorm_fis(o));
        }
        if weighted {
            let _ = writeln!(s, "ImpMethod='prod'");
        } else if let Some(t) = b.implication {
            let _ = writeln!(s, "ImpMethod='{}'", tnorm_fis(t));
        }
    }
    if weighted {
        let _ = writeln!(s, "AggMethod='sum'");
    } else if let Some(a) = agg {
        let _ = writeln!(s, "AggMethod='{}'", snorm_fis(a));
    }
    if let Some(d) = defuzz_name {
        let _ = writeln!(s, "DefuzzMethod='{d}'");
    }
    variable_sections(&mut s, system, &mut problems);
    let _ = writeln!(s, "\n[Rules]");
    if let Some(b) = block {
        for (ri, r) in b.rules.iter().enumerate() {
            match rule_line(system, r) {
                Ok(line) => {
                    let _ = writeln!(s, "{line}");
                }
                Err(p) => problems.push(format!("rule {}: {p}", ri + 1)),
            }
        }
    }
    if problems.is_empty() {
        Ok(s)
    } else {
        Err(WriteError { problems })
    }
}

/// Whether the defuzzifier is weighted (a Sugeno FIS), and its FIS `DefuzzMethod` name.
fn defuzzifier_fis(defuzz: Option<Defuzzifier>, problems: &mut Vec<String>) -> (bool, Option<&'static str>) {
    match defuzz {
        None => (false, None),
        Some(Defuzzifier::Integral { kind, sampling }) => {
            if sampling != Sampling::Endpoints(MATLAB_SAMPLES) {
                problems.push(format!(
                    "integral defuzzifiers in FIS sample {MATLAB_SAMPLES} points including the ends; this one is {sampling:?}"
                ));
            }
            let n = match kind {
                IntegralKind::Centroid => "centroid",
                IntegralKind::Bisector => "bisector",
                IntegralKind::MeanOfMaximum => "mom",
                IntegralKind::SmallestOfMaximum => "som",
                IntegralKind::LargestOfMaximum => "lom",
            };
            (false, Some(n))
        }
        Some(Defuzzifier::Weighted { kind, mode }) => {
            if mode != WeightedMode::TakagiSugeno {
                problems.push(format!("FIS weighted defuzzifiers are Takagi–Sugeno; this one is {mode:?}"));
            }
            (true, Some(if kind == WeightedKind::Average { "wtaver" } else { "wtsum" }))
        }
    }
}

/// The FIS-expressibility checks of the rule block and the inputs.
fn check_block(system: &System, block: Option<&RuleBlock>, weighted: bool, problems: &mut Vec<String>) {
    if let Some(b) = block {
        if !b.enabled {
            problems.push("the rule block is disabled".to_string());
        }
        if b.activation != Activation::General {
            problems.push(format!("FIS has no activation method {:?}", b.activation));
        }
        if weighted && b.implication.is_some() {
            problems.push("a Sugeno FIS has no implication: the block's must be none".to_string());
        }
    }
    for v in &system.inputs {
        if v.lock_range {
            problems.push(format!("input `{}`: FIS cannot lock an input's range", v.name));
        }
    }
}

/// One variable's `NumMFs` and `MF<k>` lines.
fn mf_lines(s: &mut String, var: &str, terms: &[Term], problems: &mut Vec<String>) {
    use std::fmt::Write as _;
    let _ = writeln!(s, "NumMFs={}", terms.len());
    for (k, t) in terms.iter().enumerate() {
        let Some((ty, params)) = names::fis_shape(&t.shape) else {
            problems.push(format!("`{var}`'s term `{}`: FIS has no Function terms", t.name));
            continue;
        };
        let mut p: Vec<String> = params.iter().map(|v| fmt_number(*v)).collect();
        let heighted = !matches!(t.shape, Shape::Constant { .. } | Shape::Linear { .. });
        if heighted && t.height.to_bits() != 1.0f64.to_bits() {
            p.push(fmt_number(t.height));
        }
        let _ = writeln!(s, "MF{}='{}':'{}',[{}]", k + 1, t.name, ty, p.join(" "));
    }
}

/// The `[InputK]` and `[OutputK]` sections.
fn variable_sections(s: &mut String, system: &System, problems: &mut Vec<String>) {
    use std::fmt::Write as _;
    for (i, v) in system.inputs.iter().enumerate() {
        let _ = writeln!(s, "\n[Input{}]", i + 1);
        let _ = writeln!(s, "Name='{}'", v.name);
        let _ = writeln!(s, "Range=[{} {}]", fmt_number(v.lo), fmt_number(v.hi));
        if !v.enabled {
            let _ = writeln!(s, "Enabled=0");
        }
        mf_lines(s, &v.name, &v.terms, problems);
    }
    for (i, v) in system.outputs.iter().enumerate() {
        let _ = writeln!(s, "\n[Output{}]", i + 1);
        let _ = writeln!(s, "Name='{}'", v.name);
        let _ = writeln!(s, "Range=[{} {}]", fmt_number(v.lo), fmt_number(v.hi));
        if !v.enabled {
            let _ = writeln!(s, "Enabled=0");
        }
        let mid = 0.5 * (v.lo + v.hi);
        if !(v.default.to_bits() == mid.to_bits() || (v.default.is_nan() && mid.is_nan())) {
            let _ = writeln!(s, "Default={}", fmt_number(v.default));
        }
        if v.lock_previous {
            let _ = writeln!(s, "LockPrevious=1");
        }
        if v.lock_range {
            let _ = writeln!(s, "LockRange=1");
        }
        mf_lines(s, &v.name, &v.terms, problems);
    }
}

fn rule_line(system: &System, r: &Rule) -> Result<String, String> {
    let mut props = Vec::new();
    let mut connector = None;
    fn flatten<'r>(
        a: &'r Antecedent,
        props: &mut Vec<&'r Proposition>,
        conn: &mut Option<bool>,
    ) -> Result<(), String> {
        match a {
            Antecedent::Prop(p) => {
                props.push(p);
                Ok(())
            }
            Antecedent::And(l, rr) | Antecedent::Or(l, rr) => {
                let or = matches!(a, Antecedent::Or(..));
                if conn.is_some_and(|c| c != or) {
                    return Err("FIS rules cannot mix `and` and `or`".to_string());
                }
                *conn = Some(or);
                flatten(l, props, conn)?;
                flatten(rr, props, conn)
            }
        }
    }
    flatten(&r.antecedent, &mut props, &mut connector)?;
    let mut codes = vec!["0".to_string(); system.inputs.len()];
    let mut used = vec![false; system.inputs.len()];
    for p in props {
        let VarRef::Input(i) = p.var else {
            return Err("FIS rules cannot read outputs (chaining)".to_string());
        };
        if i >= codes.len() || std::mem::replace(&mut used[i], true) {
            return Err(format!("input {} appears twice (FIS has one code per input)", i + 1));
        }
        let (not, frac) = match p.term {
            None => {
                if !p.hedges.is_empty() && p.hedges != [Hedge::Not] {
                    return Err("FIS codes `any` only alone or with `not`".to_string());
                }
                (p.hedges == [Hedge::Not], 0.99)
            }
            Some(_) => hedge_code(&p.hedges)
                .ok_or_else(|| format!("FIS has no code for the hedges {:?}", p.hedges))?,
        };
        codes[i] = code_text(not, p.term.map_or(0, |t| t + 1), frac);
    }
    let mut out = vec!["0".to_string(); system.outputs.len()];
    let mut used = vec![false; system.outputs.len()];
    for c in &r.conclusions {
        if c.output >= out.len() || std::mem::replace(&mut used[c.output], true) {
            return Err(format!("output {} is concluded twice", c.output + 1));
        }
        let (not, frac) =
            hedge_code(&c.hedges).ok_or_else(|| format!("FIS has no code for the hedges {:?}", c.hedges))?;
        out[c.output] = code_text(not, c.term + 1, frac);
    }
    Ok(format!(
        "{}, {} ({}) : {}",
        codes.join(" "),
        out.join(" "),
        fmt_number(r.weight),
        if connector == Some(true) { 2 } else { 1 }
    ))
}

fn tnorm_fis(t: TNorm) -> &'static str {
    names::short(&names::TNORMS, t)
}

fn snorm_fis(s: SNorm) -> &'static str {
    names::short(&names::SNORMS, s)
}
