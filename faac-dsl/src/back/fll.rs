//! fuzzylite's FLL text format, written: [`write`] gives every key explicitly (numbers in Rust's
//! shortest round-trip form, so that they read back exactly; `nan`, `inf`, `-inf`; the
//! resolution always written, so that the file means the same to fuzzylite 6 and 7). Two things
//! of the IR have no FLL spelling: [`Sampling::Endpoints`] and [`Sampling::Exact`]; they are
//! written as fuzzylite's nearest (`Centroid n` resp. `Centroid 1000`) followed by a comment
//! pragma `# faac-sampling: endpoints` / `# faac-sampling: exact`, which fuzzylite ignores and
//! `crate::front::fll::read` honours. Names are written as they are: `read(write(s)) == s` holds
//! for systems whose variable and term names are already FLL names (`[A-Za-z0-9_.]+`, not a rule
//! keyword or hedge) and whose engine and block names hold no `#` or line end.

use crate::ir::names::{
    self, number as fmt_number, COMPARISONS, FLL_DEFAULT_RESOLUTION as DEFAULT_RESOLUTION, HEDGES, INTEGRALS,
    SNORMS, TNORMS,
};
use crate::ir::{
    Activation, Antecedent, Defuzzifier, Hedge, Rule, SNorm, Sampling, Shape, System, TNorm, Term, VarRef,
    WeightedKind, WeightedMode,
};

fn tnorm_name(t: TNorm) -> &'static str {
    names::long(&TNORMS, t)
}

fn snorm_name(s: SNorm) -> &'static str {
    names::long(&SNORMS, s)
}

fn hedge_name(h: Hedge) -> &'static str {
    names::long(&HEDGES, h)
}

/// Writes `system` as FLL (see the module docs for what round-trips).
pub fn write(system: &System) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let b = |v: bool| if v { "true" } else { "false" };
    if system.semantics == crate::ir::Semantics::FUZZYLITE {
        let _ = writeln!(s, "Engine: {}", system.name);
    } else {
        let _ = writeln!(s, "Engine: {} # faac-semantics: {}", system.name, system.semantics.name());
    }
    for v in &system.inputs {
        let _ = writeln!(s, "InputVariable: {}", v.name);
        let _ = writeln!(s, "  enabled: {}", b(v.enabled));
        let _ = writeln!(s, "  range: {} {}", fmt_number(v.lo), fmt_number(v.hi));
        let _ = writeln!(s, "  lock-range: {}", b(v.lock_range));
        for t in &v.terms {
            term_line(&mut s, t);
        }
    }
    for v in &system.outputs {
        let _ = writeln!(s, "OutputVariable: {}", v.name);
        let _ = writeln!(s, "  enabled: {}", b(v.enabled));
        let _ = writeln!(s, "  range: {} {}", fmt_number(v.lo), fmt_number(v.hi));
        let _ = writeln!(s, "  lock-range: {}", b(v.lock_range));
        let _ = writeln!(s, "  aggregation: {}", v.aggregation.map_or("none", snorm_name));
        let _ = writeln!(s, "  defuzzifier: {}", defuzzifier_text(v.defuzzifier));
        let _ = writeln!(s, "  default: {}", fmt_number(v.default));
        let _ = writeln!(s, "  lock-previous: {}", b(v.lock_previous));
        for t in &v.terms {
            term_line(&mut s, t);
        }
    }
    for blk in &system.blocks {
        let _ = writeln!(s, "RuleBlock: {}", blk.name);
        let _ = writeln!(s, "  enabled: {}", b(blk.enabled));
        let _ = writeln!(s, "  conjunction: {}", blk.conjunction.map_or("none", tnorm_name));
        let _ = writeln!(s, "  disjunction: {}", blk.disjunction.map_or("none", snorm_name));
        let _ = writeln!(s, "  implication: {}", blk.implication.map_or("none", tnorm_name));
        let _ = writeln!(s, "  activation: {}", activation_text(blk.activation));
        for r in &blk.rules {
            let _ = writeln!(s, "  rule: {}", rule_text(system, r));
        }
    }
    s
}

/// One `term:` line: the class, its parameters and, where it is not 1, the height.
fn term_line(s: &mut String, t: &Term) {
    use std::fmt::Write as _;
    let _ = write!(s, "  term: {} ", t.name);
    match &t.shape {
        Shape::Function { formula } => {
            let _ = write!(s, "Function {}", formula.text);
        }
        shape => {
            let (class, params) = (names::shape_names(shape).1, names::shape_params(shape));
            s.push_str(class);
            for p in params {
                s.push(' ');
                s.push_str(&fmt_number(p));
            }
            let heighted = !matches!(shape, Shape::Constant { .. } | Shape::Linear { .. });
            if heighted && t.height.to_bits() != 1.0f64.to_bits() {
                s.push(' ');
                s.push_str(&fmt_number(t.height));
            }
        }
    }
    s.push('\n');
}

/// The `defuzzifier:` value, with the sampling pragma where FLL has no spelling for it.
fn defuzzifier_text(defuzzifier: Option<Defuzzifier>) -> String {
    match defuzzifier {
        None => "none".to_string(),
        Some(Defuzzifier::Integral { kind, sampling }) => {
            let name = names::long(&INTEGRALS, kind);
            match sampling {
                Sampling::Midpoint(n) => format!("{name} {n}"),
                Sampling::Endpoints(n) => format!("{name} {n} # faac-sampling: endpoints"),
                Sampling::Exact => format!("{name} {DEFAULT_RESOLUTION} # faac-sampling: exact"),
            }
        }
        Some(Defuzzifier::Weighted { kind, mode }) => format!(
            "{} {}",
            match kind {
                WeightedKind::Average => "WeightedAverage",
                WeightedKind::Sum => "WeightedSum",
            },
            match mode {
                WeightedMode::Automatic => "Automatic",
                WeightedMode::TakagiSugeno => "TakagiSugeno",
                WeightedMode::Tsukamoto => "Tsukamoto",
            }
        ),
    }
}

/// The `activation:` value.
fn activation_text(activation: Activation) -> String {
    match activation {
        Activation::General => "General".to_string(),
        Activation::Proportional => "Proportional".to_string(),
        Activation::First { n, threshold } => format!("First {n} {}", fmt_number(threshold)),
        Activation::Last { n, threshold } => format!("Last {n} {}", fmt_number(threshold)),
        Activation::Highest { n } => format!("Highest {n}"),
        Activation::Lowest { n } => format!("Lowest {n}"),
        Activation::Threshold { op, value } => {
            let op = names::long(&COMPARISONS, op);
            format!("Threshold {op} {}", fmt_number(value))
        }
    }
}

/// A rule in FLL syntax (`if … then … [with w]`); parentheses wherever the tree needs them.
pub fn rule_text(system: &System, rule: &Rule) -> String {
    let mut s = String::from("if ");
    antecedent_text(system, &rule.antecedent, &mut s, 0);
    s.push_str(" then ");
    for (i, c) in rule.conclusions.iter().enumerate() {
        if i > 0 {
            s.push_str(" and ");
        }
        s.push_str(system.outputs.get(c.output).map_or("?", |o| o.name.as_str()));
        s.push_str(" is ");
        for h in &c.hedges {
            s.push_str(hedge_name(*h));
            s.push(' ');
        }
        let term = system.outputs.get(c.output).and_then(|o| o.terms.get(c.term));
        s.push_str(term.map_or("?", |t| t.name.as_str()));
    }
    if rule.weight.to_bits() != 1.0f64.to_bits() {
        s.push_str(" with ");
        s.push_str(&fmt_number(rule.weight));
    }
    s
}

/// `level`: 0 = any, 1 = inside an `and` (an `or` needs parentheses), 2 = right operand of the
/// same operator (needs parentheses to keep the tree's left association).
fn antecedent_text(system: &System, a: &Antecedent, s: &mut String, ctx: u8) {
    match a {
        Antecedent::Prop(p) => {
            s.push_str(system.var_name_checked(p.var));
            s.push_str(" is ");
            for h in &p.hedges {
                s.push_str(hedge_name(*h));
                s.push(' ');
            }
            match p.term {
                None => s.push_str("any"),
                Some(t) => {
                    let term = system.var_terms_checked(p.var).get(t);
                    s.push_str(term.map_or("?", |t| t.name.as_str()));
                }
            }
        }
        Antecedent::And(l, r) => {
            let paren = ctx >= 2;
            if paren {
                s.push('(');
            }
            antecedent_text(system, l, s, 1);
            s.push_str(" and ");
            antecedent_text(system, r, s, 2);
            if paren {
                s.push(')');
            }
        }
        Antecedent::Or(l, r) => {
            let paren = ctx >= 1;
            if paren {
                s.push('(');
            }
            antecedent_text(system, l, s, 0);
            s.push_str(" or ");
            antecedent_text(system, r, s, 1);
            if paren {
                s.push(')');
            }
        }
    }
}

impl System {
    fn var_name_checked(&self, v: VarRef) -> &str {
        match v {
            VarRef::Input(i) => self.inputs.get(i).map_or("?", |x| x.name.as_str()),
            VarRef::Output(i) => self.outputs.get(i).map_or("?", |x| x.name.as_str()),
        }
    }

    fn var_terms_checked(&self, v: VarRef) -> &[Term] {
        match v {
            VarRef::Input(i) => self.inputs.get(i).map_or(&[], |x| x.terms.as_slice()),
            VarRef::Output(i) => self.outputs.get(i).map_or(&[], |x| x.terms.as_slice()),
        }
    }
}
