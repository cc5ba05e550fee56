//! Reference values: terms, norms and hedges from pyfuzzylite 8 (`tests/scripts/
//! gen_general_fixtures.py`; it compares exactly, as our exact semantics do), and whole engines
//! of our own run by fuzzylite's C++ (Debian's package, 6.0; `tests/scripts/gen_cpp_fixtures.py`
//! writes `<engine>.cpp.txt` beside each engine), read back with a minimal FLL reader that knows
//! only the subset those fixtures use (the real reader is `front::fll`, written separately).

use crate::eval::{hedge, membership, snorm, tnorm, Evaluator};
use crate::ir::formula::{BinaryOp, Expr, Formula};
use crate::ir::*;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/general");

fn num(s: &str) -> f64 {
    s.trim().parse().unwrap_or_else(|_| panic!("not a number: {s:?}"))
}

/// `1 + x * 2 + p / 10`, the one formula the fixtures use.
fn formula(text: &str) -> Formula {
    assert_eq!(text, "1 + x * 2 + p / 10", "formula not known to the test reader");
    let bin = |op, a, b| Expr::Binary(op, Box::new(a), Box::new(b));
    let expr = bin(
        BinaryOp::Add,
        bin(BinaryOp::Add, Expr::Num(1.0), bin(BinaryOp::Mul, Expr::X, Expr::Num(2.0))),
        bin(BinaryOp::Div, Expr::Var(VarRef::Input(0)), Expr::Num(10.0)),
    );
    Formula { text: text.into(), expr }
}

/// `Class p1 p2 …` → a term (the last extra parameter is the height).
pub fn term(name: &str, spec: &str) -> Term {
    let (class, rest) = spec.split_once(' ').unwrap_or((spec, ""));
    if class == "Function" {
        return Term {
            name: name.into(),
            shape: Shape::Function { formula: formula(rest.trim()) },
            height: 1.0,
        };
    }
    let p: Vec<f64> = rest.split_whitespace().map(num).collect();
    let arity = match class {
        "Triangle" | "Bell" => 3,
        "Trapezoid" | "GaussianProduct" | "SigmoidDifference" | "SigmoidProduct" | "PiShape" => 4,
        "Constant" => 1,
        "Linear" => p.len(),
        "Discrete" => p.len() / 2 * 2,
        _ => 2,
    };
    let height = if p.len() > arity { p[arity] } else { 1.0 };
    let shape = match class {
        "Triangle" => Shape::Triangle { a: p[0], b: p[1], c: p[2] },
        "Trapezoid" => Shape::Trapezoid { a: p[0], b: p[1], c: p[2], d: p[3] },
        "Rectangle" => Shape::Rectangle { start: p[0], end: p[1] },
        "Gaussian" => Shape::Gaussian { mean: p[0], sd: p[1] },
        "GaussianProduct" => Shape::GaussianProduct { mean_a: p[0], sd_a: p[1], mean_b: p[2], sd_b: p[3] },
        "Bell" => Shape::Bell { center: p[0], width: p[1], slope: p[2] },
        "Sigmoid" => Shape::Sigmoid { inflection: p[0], slope: p[1] },
        "SigmoidDifference" => {
            Shape::SigmoidDifference { left: p[0], rising: p[1], falling: p[2], right: p[3] }
        }
        "SigmoidProduct" => Shape::SigmoidProduct { left: p[0], rising: p[1], falling: p[2], right: p[3] },
        "ZShape" => Shape::ZShape { start: p[0], end: p[1] },
        "SShape" => Shape::SShape { start: p[0], end: p[1] },
        "PiShape" => {
            Shape::PiShape { bottom_left: p[0], top_left: p[1], top_right: p[2], bottom_right: p[3] }
        }
        "Ramp" => Shape::Ramp { start: p[0], end: p[1] },
        "Cosine" => Shape::Cosine { center: p[0], width: p[1] },
        "Spike" => Shape::Spike { center: p[0], width: p[1] },
        "Concave" => Shape::Concave { inflection: p[0], end: p[1] },
        "Binary" => Shape::Binary { start: p[0], direction: p[1] },
        "SemiEllipse" => Shape::SemiEllipse { start: p[0], end: p[1] },
        "Arc" => Shape::Arc { start: p[0], end: p[1] },
        "Discrete" => Shape::Discrete { points: p[..arity].chunks(2).map(|c| (c[0], c[1])).collect() },
        "Constant" => Shape::Constant { value: p[0] },
        "Linear" => Shape::Linear { coefficients: p.clone() },
        _ => panic!("unknown class {class}"),
    };
    Term { name: name.into(), shape, height }
}

pub fn tnorm_named(s: &str) -> Option<TNorm> {
    Some(match s {
        "Minimum" => TNorm::Minimum,
        "AlgebraicProduct" => TNorm::AlgebraicProduct,
        "BoundedDifference" => TNorm::BoundedDifference,
        "DrasticProduct" => TNorm::DrasticProduct,
        "EinsteinProduct" => TNorm::EinsteinProduct,
        "HamacherProduct" => TNorm::HamacherProduct,
        "NilpotentMinimum" => TNorm::NilpotentMinimum,
        "none" => return None,
        _ => panic!("t-norm {s}"),
    })
}

pub fn snorm_named(s: &str) -> Option<SNorm> {
    Some(match s {
        "Maximum" => SNorm::Maximum,
        "AlgebraicSum" => SNorm::AlgebraicSum,
        "BoundedSum" => SNorm::BoundedSum,
        "DrasticSum" => SNorm::DrasticSum,
        "EinsteinSum" => SNorm::EinsteinSum,
        "HamacherSum" => SNorm::HamacherSum,
        "NilpotentMaximum" => SNorm::NilpotentMaximum,
        "NormalizedSum" => SNorm::NormalizedSum,
        "UnboundedSum" => SNorm::UnboundedSum,
        "none" => return None,
        _ => panic!("s-norm {s}"),
    })
}

fn hedge_named(s: &str) -> Option<Hedge> {
    Some(match s {
        "not" => Hedge::Not,
        "very" => Hedge::Very,
        "somewhat" => Hedge::Somewhat,
        "extremely" => Hedge::Extremely,
        "seldom" => Hedge::Seldom,
        _ => return None,
    })
}

fn defuzzifier(s: &str) -> Option<Defuzzifier> {
    let w: Vec<&str> = s.split_whitespace().collect();
    let n = || w.get(1).map_or(1000, |n| n.parse().expect("resolution"));
    let integral = |kind| Some(Defuzzifier::Integral { kind, sampling: Sampling::Midpoint(n()) });
    let mode = || match w.get(1).copied() {
        Some("TakagiSugeno") => WeightedMode::TakagiSugeno,
        Some("Tsukamoto") => WeightedMode::Tsukamoto,
        _ => WeightedMode::Automatic,
    };
    match w[0] {
        "Centroid" => integral(IntegralKind::Centroid),
        "Bisector" => integral(IntegralKind::Bisector),
        "SmallestOfMaximum" => integral(IntegralKind::SmallestOfMaximum),
        "MeanOfMaximum" => integral(IntegralKind::MeanOfMaximum),
        "LargestOfMaximum" => integral(IntegralKind::LargestOfMaximum),
        "WeightedAverage" => Some(Defuzzifier::Weighted { kind: WeightedKind::Average, mode: mode() }),
        "WeightedSum" => Some(Defuzzifier::Weighted { kind: WeightedKind::Sum, mode: mode() }),
        "none" => None,
        _ => panic!("defuzzifier {s}"),
    }
}

fn activation(s: &str) -> Activation {
    let w: Vec<&str> = s.split_whitespace().collect();
    let int = |i: usize| w.get(i).map_or(1, |n| num(n) as u32);
    let real = |i: usize| w.get(i).map_or(0.0, |n| num(n));
    match w[0] {
        "General" => Activation::General,
        "First" => Activation::First { n: int(1), threshold: real(2) },
        "Last" => Activation::Last { n: int(1), threshold: real(2) },
        "Highest" => Activation::Highest { n: int(1) },
        "Lowest" => Activation::Lowest { n: int(1) },
        "Proportional" => Activation::Proportional,
        "Threshold" => {
            let op = match w[1] {
                "<" => Comparison::Less,
                "<=" => Comparison::LessOrEqual,
                "==" => Comparison::Equal,
                "!=" => Comparison::NotEqual,
                ">=" => Comparison::GreaterOrEqual,
                ">" => Comparison::Greater,
                o => panic!("comparison {o}"),
            };
            Activation::Threshold { op, value: real(2) }
        }
        _ => panic!("activation {s}"),
    }
}

/// The rule grammar: `or` of `and` of propositions or parenthesised antecedents.
struct RuleParser<'a> {
    toks: Vec<&'a str>,
    pos: usize,
    system: &'a System,
}

impl<'a> RuleParser<'a> {
    fn peek(&self) -> Option<&'a str> {
        self.toks.get(self.pos).copied()
    }
    fn next(&mut self) -> &'a str {
        self.pos += 1;
        self.toks[self.pos - 1]
    }
    fn or(&mut self) -> Antecedent {
        let mut a = self.and();
        while self.peek() == Some("or") {
            self.next();
            a = Antecedent::Or(Box::new(a), Box::new(self.and()));
        }
        a
    }
    fn and(&mut self) -> Antecedent {
        let mut a = self.atom();
        while self.peek() == Some("and") {
            self.next();
            a = Antecedent::And(Box::new(a), Box::new(self.atom()));
        }
        a
    }
    fn atom(&mut self) -> Antecedent {
        if self.peek() == Some("(") {
            self.next();
            let a = self.or();
            assert_eq!(self.next(), ")");
            return a;
        }
        let (var, hedges, term) = self.prop();
        Antecedent::Prop(Proposition { var, hedges, term })
    }
    fn prop(&mut self) -> (VarRef, Vec<Hedge>, Option<TermId>) {
        let var = self.system.var(self.next()).expect("variable");
        assert_eq!(self.next(), "is");
        let mut hedges = Vec::new();
        while let Some(h) = self.peek().and_then(hedge_named) {
            hedges.push(h);
            self.next();
        }
        let name = self.next();
        let term = (name != "any")
            .then(|| self.system.var_terms(var).iter().position(|t| t.name == name).expect("term"));
        (var, hedges, term)
    }
}

fn rule(text: &str, system: &System) -> Rule {
    let spaced = text.replace('(', " ( ").replace(')', " ) ");
    let toks: Vec<&str> = spaced.split_whitespace().collect();
    assert_eq!(toks[0], "if");
    let mut p = RuleParser { toks, pos: 1, system };
    let antecedent = p.or();
    assert_eq!(p.next(), "then");
    let mut conclusions = Vec::new();
    let mut weight = 1.0;
    loop {
        let (var, hedges, term) = p.prop();
        let VarRef::Output(output) = var else { panic!("conclusion on an input") };
        conclusions.push(Conclusion { output, hedges, term: term.expect("term") });
        match p.peek() {
            Some("and") => {
                p.next();
            }
            Some("with") => {
                p.next();
                weight = num(p.next());
                break;
            }
            _ => break,
        }
    }
    Rule { antecedent, conclusions, weight }
}

/// The FLL subset of the fixtures.
pub fn read_fll(text: &str) -> System {
    let mut system = System {
        name: String::new(),
        inputs: vec![],
        outputs: vec![],
        blocks: vec![],
        semantics: Semantics::FUZZYLITE,
    };
    #[derive(PartialEq)]
    enum At {
        None,
        In,
        Out,
        Block,
    }
    let mut at = At::None;
    for line in text.lines() {
        let Some((key, value)) = line.split_once(':') else { continue };
        let (key, value) = (key.trim(), value.trim());
        let bool_ = || value == "true";
        match key {
            "Engine" => system.name = value.into(),
            "InputVariable" => {
                system.inputs.push(Input { name: value.into(), ..Input::default() });
                at = At::In;
            }
            "OutputVariable" => {
                system.outputs.push(Output { name: value.into(), ..Output::default() });
                at = At::Out;
            }
            "RuleBlock" => {
                system.blocks.push(RuleBlock { name: value.into(), ..RuleBlock::default() });
                at = At::Block;
            }
            "rule" => {
                let r = rule(value, &system);
                system.blocks.last_mut().unwrap().rules.push(r);
            }
            _ if at == At::Block => {
                let b = system.blocks.last_mut().unwrap();
                match key {
                    "enabled" => b.enabled = bool_(),
                    "conjunction" => b.conjunction = tnorm_named(value),
                    "disjunction" => b.disjunction = snorm_named(value),
                    "implication" => b.implication = tnorm_named(value),
                    "activation" => b.activation = activation(value),
                    _ => panic!("key {key}"),
                }
            }
            _ => {
                let (enabled, lo, hi, lock, terms) = if at == At::In {
                    let v = system.inputs.last_mut().unwrap();
                    (&mut v.enabled, &mut v.lo, &mut v.hi, &mut v.lock_range, &mut v.terms)
                } else {
                    let v = system.outputs.last_mut().unwrap();
                    match key {
                        "aggregation" => v.aggregation = snorm_named(value),
                        "defuzzifier" => v.defuzzifier = defuzzifier(value),
                        "default" => v.default = num(value),
                        "lock-previous" => v.lock_previous = bool_(),
                        _ => {}
                    }
                    (&mut v.enabled, &mut v.lo, &mut v.hi, &mut v.lock_range, &mut v.terms)
                };
                match key {
                    "enabled" => *enabled = bool_(),
                    "range" => {
                        let r: Vec<f64> = value.split_whitespace().map(num).collect();
                        (*lo, *hi) = (r[0], r[1]);
                    }
                    "lock-range" => *lock = bool_(),
                    "term" => {
                        let (name, spec) = value.split_once(' ').unwrap();
                        terms.push(term(name, spec.trim()));
                    }
                    _ => {}
                }
            }
        }
    }
    system
}

fn same(ours: f64, theirs: f64, scale: f64) -> bool {
    (ours.is_nan() && theirs.is_nan()) || ours == theirs || (ours - theirs).abs() <= 1e-12 * scale
}

#[test]
fn every_term_matches_pyfuzzylite() {
    let text = std::fs::read_to_string(format!("{DIR}/terms.txt")).unwrap();
    let mut bad = Vec::new();
    for line in text.lines() {
        let f: Vec<&str> = line.split(" | ").collect();
        let t = term("t", f[0]);
        let (x, expected) = (num(f[1]), num(f[2]));
        // pyfuzzylite 8 compares exactly in terms, norms and hedges.
        let cx = crate::eval::Context {
            inputs: &[],
            vars: &|_| f64::NAN,
            cmp: crate::analysis::compare::Cmp::EXACT,
        };
        let mu = membership(&t, x, &cx);
        if !same(mu, expected, 1.0) {
            bad.push(format!("{line}: ours {mu}"));
        }
    }
    assert!(bad.is_empty(), "{} mismatches:\n{}", bad.len(), bad.join("\n"));
}

#[test]
fn every_norm_and_hedge_matches_pyfuzzylite() {
    let text = std::fs::read_to_string(format!("{DIR}/norms.txt")).unwrap();
    let mut bad = Vec::new();
    for line in text.lines() {
        let f: Vec<&str> = line.split(" | ").collect();
        let (kind, name) = f[0].split_once(' ').unwrap();
        let (a, b, expected) = (num(f[1]), num(f[2]), num(f[3]));
        let v = match kind {
            "tnorm" => tnorm(tnorm_named(name).unwrap(), a, b, crate::analysis::compare::Cmp::EXACT),
            "snorm" => snorm(snorm_named(name).unwrap(), a, b, crate::analysis::compare::Cmp::EXACT),
            _ => hedge(hedge_named(name).unwrap(), a, crate::analysis::compare::Cmp::EXACT),
        };
        if !same(v, expected, 1.0) {
            bad.push(format!("{line}: ours {v}"));
        }
    }
    assert!(bad.is_empty(), "{} mismatches:\n{}", bad.len(), bad.join("\n"));
}

#[test]
fn every_engine_matches_fuzzylite_cpp() {
    let mut files: Vec<_> = std::fs::read_dir(DIR)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".fz.txt"))
        .collect();
    files.sort();
    assert!(files.len() >= 20);
    let mut bad = Vec::new();
    let mut rows = 0;
    for path in &files {
        let text = std::fs::read_to_string(path).unwrap();
        let (fll, data) = text.split_once("#data\n").unwrap();
        let cpp_path = path.to_string_lossy().replace(".fz.txt", ".cpp.txt");
        let cpp = std::fs::read_to_string(&cpp_path)
            .unwrap_or_else(|_| panic!("{cpp_path}: run gen_cpp_fixtures.py"));
        let system = read_fll(fll);
        let n_in = system.inputs.len();
        let mut ev = Evaluator::new(&system);
        for (line, expected) in data.lines().skip(1).zip(cpp.lines().skip(1)) {
            let v: Vec<f64> = line.split_whitespace().map(num).collect();
            let want: Vec<f64> = expected.split_whitespace().map(num).collect();
            let out = ev.process(&v[..n_in]);
            rows += 1;
            // fuzzylite 6.0's min and max drop a NaN operand, so a rule can fire on a NaN input;
            // ours propagate it (fuzzylite 7.0), docs/import.md: rows with a NaN input are not
            // compared here (their semantics are tested by hand in `units`).
            if v[..n_in].iter().any(|x| x.is_nan()) {
                continue;
            }
            for (o, (&ours, &theirs)) in out.iter().zip(&want).enumerate() {
                let var = &system.outputs[o];
                if !same(ours, theirs, 1e3 * (var.hi - var.lo)) {
                    bad.push(format!(
                        "{} {} at {:?}: ours {ours}, C++ {theirs}",
                        system.name,
                        var.name,
                        &v[..n_in]
                    ));
                }
            }
        }
    }
    assert!(rows > 4000, "{rows}");
    assert!(bad.is_empty(), "{} mismatches:\n{}", bad.len(), bad[..bad.len().min(400)].join("\n"));
}
