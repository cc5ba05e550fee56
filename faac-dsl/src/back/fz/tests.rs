//! Round trips: `lower(parse(write(S)))` gives back `S` (compared through `Debug`, so that NaN
//! defaults compare equal), for systems covering every construct.

use super::{write, WriteError};
use crate::ir::*;

/// Lowers a `.fz` text and returns its one system, or panics with the diagnostics.
fn lower_one(text: &str) -> System {
    let c = crate::compile("written.fz", text);
    let rendered = crate::diag::render("written.fz", text, &c.diagnostics);
    let mut p = c.program.unwrap_or_else(|| panic!("{rendered}\n{text}"));
    assert_eq!(p.maps.len(), 1, "{text}");
    p.maps.remove(0)
}

fn round_trip(s: &System) -> String {
    let text = write(s).expect("expressible");
    let back = lower_one(&text);
    assert_eq!(format!("{back:?}"), format!("{s:?}"), "\n{text}");
    text
}

fn term(name: &str, shape: Shape) -> Term {
    Term { name: name.into(), shape, height: 1.0 }
}

fn prop(var: VarRef, hedges: Vec<Hedge>, term: Option<usize>) -> Antecedent {
    Antecedent::Prop(Proposition { var, hedges, term })
}

fn rule(antecedent: Antecedent, output: usize, t: usize, weight: f64) -> Rule {
    Rule { antecedent, conclusions: vec![Conclusion { output, hedges: Vec::new(), term: t }], weight }
}

fn every_construct() -> System {
    let shapes = vec![
        term("tri", Shape::Triangle { a: f64::NEG_INFINITY, b: 0.0, c: 1.0 }),
        term("trap", Shape::Trapezoid { a: 0.0, b: 1.0, c: 2.0, d: f64::INFINITY }),
        term("rect", Shape::Rectangle { start: 0.1, end: 0.30000000000000004 }),
        Term { name: "gauss".into(), shape: Shape::Gaussian { mean: 5.0, sd: 1.5 }, height: 0.8 },
        term("gprod", Shape::GaussianProduct { mean_a: 1.0, sd_a: 0.5, mean_b: 2.0, sd_b: 0.25 }),
        term("bell", Shape::Bell { center: 3.0, width: 2.0, slope: 4.0 }),
        term("sig", Shape::Sigmoid { inflection: 5.0, slope: -2.0 }),
        term("sdiff", Shape::SigmoidDifference { left: 1.0, rising: 2.0, falling: 3.0, right: 4.0 }),
        term("sprod", Shape::SigmoidProduct { left: 1.0, rising: 2.0, falling: -3.0, right: 4.0 }),
        term("z", Shape::ZShape { start: 1.0, end: 2.0 }),
        term("s", Shape::SShape { start: 1.0, end: 2.0 }),
        term("pi", Shape::PiShape { bottom_left: 1.0, top_left: 2.0, top_right: 3.0, bottom_right: 4.0 }),
        term("ramp", Shape::Ramp { start: 3.0, end: 1.0 }),
        term("cos", Shape::Cosine { center: 5.0, width: 2.0 }),
        term("spike", Shape::Spike { center: 5.0, width: 1e-9 }),
        term("concave", Shape::Concave { inflection: 1.0, end: 2.0 }),
        term("bin", Shape::Binary { start: 0.0, direction: f64::INFINITY }),
        term("ellipse", Shape::SemiEllipse { start: 1.0, end: 2.0 }),
        term("arc", Shape::Arc { start: 1.0, end: 2.0 }),
        Term {
            name: "disc".into(),
            shape: Shape::Discrete { points: vec![(0.0, 0.0), (1.0, 1.0), (2.0, 0.5)] },
            height: 0.5,
        },
    ];
    let x =
        Input { name: "x".into(), lo: 0.0, hi: 10.0, enabled: true, lock_range: true, terms: shapes.clone() };
    let y = Input {
        name: "y".into(),
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
        enabled: true,
        lock_range: false,
        terms: vec![
            term("lo", Shape::Ramp { start: 1.0, end: 0.0 }),
            term("hi", Shape::Ramp { start: 0.0, end: 1.0 }),
        ],
    };
    let sampled = Output {
        name: "sampled".into(),
        lo: 0.0,
        hi: 10.0,
        default: f64::NAN,
        aggregation: Some(SNorm::AlgebraicSum),
        defuzzifier: Some(Defuzzifier::Integral {
            kind: IntegralKind::MeanOfMaximum,
            sampling: Sampling::Midpoint(1000),
        }),
        terms: shapes[..4].to_vec(),
        lock_previous: true,
        ..Output::default()
    };
    let exact = Output {
        name: "exact".into(),
        lo: -1.0,
        hi: 1.0,
        default: 0.25,
        lock_range: true,
        aggregation: Some(SNorm::Maximum),
        defuzzifier: Some(Defuzzifier::Integral { kind: IntegralKind::Bisector, sampling: Sampling::Exact }),
        terms: vec![
            term("neg", Shape::Triangle { a: -1.0, b: -1.0, c: 0.0 }),
            term("pos", Shape::Ramp { start: 0.0, end: 1.0 }),
        ],
        ..Output::default()
    };
    let ts = Output {
        name: "ts".into(),
        lo: 0.0,
        hi: 1.0,
        aggregation: None,
        defuzzifier: Some(Defuzzifier::Weighted {
            kind: WeightedKind::Sum,
            mode: WeightedMode::TakagiSugeno,
        }),
        terms: vec![
            term("c", Shape::Constant { value: 0.5 }),
            term("l", Shape::Linear { coefficients: vec![1.0, -2.0, 0.1] }),
        ],
        ..Output::default()
    };
    let tsuka = Output {
        name: "tsuka".into(),
        lo: 0.0,
        hi: 1.0,
        aggregation: Some(SNorm::UnboundedSum),
        defuzzifier: Some(Defuzzifier::Weighted {
            kind: WeightedKind::Average,
            mode: WeightedMode::Tsukamoto,
        }),
        terms: vec![
            term("up", Shape::Ramp { start: 0.0, end: 1.0 }),
            term("sig", Shape::Sigmoid { inflection: 0.5, slope: 10.0 }),
        ],
        ..Output::default()
    };
    let none = Output {
        name: "none".into(),
        lo: 0.0,
        hi: 1.0,
        aggregation: None,
        defuzzifier: None,
        terms: vec![term("k", Shape::Constant { value: 1.0 })],
        ..Output::default()
    };
    let (x0, y0) = (VarRef::Input(0), VarRef::Input(1));
    let main = RuleBlock {
        name: String::new(),
        conjunction: Some(TNorm::Minimum),
        disjunction: Some(SNorm::Maximum),
        implication: Some(TNorm::AlgebraicProduct),
        activation: Activation::General,
        rules: vec![
            rule(prop(x0, vec![Hedge::Very], Some(3)), 0, 3, 1.0),
            rule(prop(x0, vec![Hedge::Not, Hedge::Seldom], Some(19)), 1, 0, 0.5),
            Rule {
                antecedent: Antecedent::And(
                    Box::new(Antecedent::Or(
                        Box::new(prop(x0, vec![], Some(0))),
                        Box::new(prop(y0, vec![], None)),
                    )),
                    Box::new(Antecedent::And(
                        Box::new(prop(y0, vec![Hedge::Extremely, Hedge::Somewhat], Some(1))),
                        Box::new(prop(VarRef::Output(1), vec![Hedge::Not], None)),
                    )),
                ),
                conclusions: vec![
                    Conclusion { output: 2, hedges: vec![Hedge::Very], term: 1 },
                    Conclusion { output: 3, hedges: vec![], term: 0 },
                ],
                weight: 0.125,
            },
            rule(
                Antecedent::Or(
                    Box::new(prop(x0, vec![], Some(5))),
                    Box::new(Antecedent::Or(
                        Box::new(prop(x0, vec![], Some(6))),
                        Box::new(prop(y0, vec![], Some(0))),
                    )),
                ),
                4,
                0,
                1.0,
            ),
        ],
        ..RuleBlock::default()
    };
    let tnorms = [
        TNorm::BoundedDifference,
        TNorm::DrasticProduct,
        TNorm::EinsteinProduct,
        TNorm::HamacherProduct,
        TNorm::NilpotentMinimum,
    ];
    let snorms = [
        SNorm::BoundedSum,
        SNorm::DrasticSum,
        SNorm::EinsteinSum,
        SNorm::HamacherSum,
        SNorm::NilpotentMaximum,
        SNorm::NormalizedSum,
        SNorm::UnboundedSum,
    ];
    let activations = [
        Activation::First { n: 2, threshold: 0.1 },
        Activation::Last { n: 1, threshold: 0.0 },
        Activation::Highest { n: 3 },
        Activation::Lowest { n: 1 },
        Activation::Proportional,
        Activation::Threshold { op: Comparison::Less, value: 0.5 },
        Activation::Threshold { op: Comparison::LessOrEqual, value: 0.5 },
        Activation::Threshold { op: Comparison::Equal, value: 0.5 },
        Activation::Threshold { op: Comparison::NotEqual, value: 0.5 },
        Activation::Threshold { op: Comparison::GreaterOrEqual, value: 0.5 },
        Activation::Threshold { op: Comparison::Greater, value: 0.5 },
    ];
    let mut blocks = vec![main];
    for (k, a) in activations.iter().enumerate() {
        blocks.push(RuleBlock {
            name: format!("b{k}"),
            conjunction: Some(tnorms[k % tnorms.len()]),
            disjunction: if k == 0 { None } else { Some(snorms[k % snorms.len()]) },
            implication: Some(TNorm::Minimum),
            activation: *a,
            rules: vec![rule(
                Antecedent::And(Box::new(prop(x0, vec![], Some(k))), Box::new(prop(y0, vec![], Some(k % 2)))),
                2,
                k % 2,
                1.0,
            )],
            ..RuleBlock::default()
        });
    }
    System {
        name: "every".into(),
        inputs: vec![x, y],
        outputs: vec![sampled, exact, ts, tsuka, none],
        blocks,
        semantics: Semantics::FUZZYLITE,
    }
}

#[test]
fn every_construct_round_trips() {
    round_trip(&every_construct());
}

#[test]
fn the_general_example_round_trips() {
    let s = lower_one(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/tipper.fz")));
    round_trip(&s);
}

#[test]
fn faac_maps_are_written_as_matrices_and_round_trip() {
    let c = crate::compile(
        "rules/faac.fz",
        include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../rules/faac.fz")),
    );
    let p = c.program.expect("the shipped rules compile");
    for s in &p.maps {
        let text = round_trip(s);
        assert!(text.contains("rules fe \\ dfe {") || text.contains("rules eps \\ std_pos_err {"), "{text}");
        assert!(!text.contains("if "), "{text}");
    }
}

#[test]
fn fuzzylite_names_are_written_raw_and_kept() {
    let mut s = every_construct();
    s.name = "1engine".into();
    s.inputs[0].name = "in".into();
    s.inputs[1].name = "a.b".into();
    s.outputs[0].name = "rules".into();
    s.inputs[0].terms[0].name = "not".into();
    s.inputs[0].terms[1].name = "any".into();
    s.inputs[0].terms[2].name = "2x".into();
    s.outputs[0].terms[0].name = "then".into();
    s.blocks[1].name = "if".into();
    let text = write(&s).expect("expressible");
    assert!(!text.contains("// renamed"), "{text}");
    for part in
        ["input r#in in", "r#not = ", "r#any = ", "r#2x = ", "map r#1engine(r#in, r#a.b)", "block r#if {"]
    {
        assert!(text.contains(part), "{part}\n{text}");
    }
    round_trip(&s);
}

#[test]
fn names_outside_raw_names_are_renamed_without_collisions() {
    let mut s = every_construct();
    s.name = "1 engine".into();
    s.inputs[0].name = "in put".into();
    s.inputs[1].name = "a-b".into();
    s.outputs[0].name = "a_b".into();
    s.inputs[0].terms[0].name = "no t".into();
    s.inputs[0].terms[1].name = "no_t".into();
    s.blocks[1].name = "i f".into();
    let text = write(&s).expect("expressible");
    for line in [
        "// renamed: in put -> in_put",
        "// renamed: a-b -> a_b_2",
        "// renamed: in_put.no t -> in_put.no_t_2",
        "// renamed: map 1 engine -> map r#1_engine",
        "// renamed: block i f -> block i_f",
    ] {
        assert!(text.contains(line), "{line}\n{text}");
    }
    let back = lower_one(&text);
    let mut want = s.clone();
    want.name = "1_engine".into();
    want.inputs[0].name = "in_put".into();
    want.inputs[1].name = "a_b_2".into();
    want.inputs[0].terms[0].name = "no_t_2".into();
    want.blocks[1].name = "i_f".into();
    assert_eq!(format!("{back:?}"), format!("{want:?}"), "\n{text}");
}

/// fuzzylite's example engines (a local copy of its `examples/` folder, not part of this
/// repository) read, written as `.fz` and compiled back give the same systems. Run with
/// `FAAC_FUZZYLITE_EXAMPLES=DIR cargo test -p faac-dsl -- --ignored fuzzylite_examples`.
#[test]
#[ignore = "needs FAAC_FUZZYLITE_EXAMPLES (a folder of fuzzylite's .fll examples)"]
fn fuzzylite_examples_round_trip_through_fz() {
    let Ok(dir) = std::env::var("FAAC_FUZZYLITE_EXAMPLES") else {
        eprintln!("FAAC_FUZZYLITE_EXAMPLES is not set: skipped");
        return;
    };
    fn files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir).expect("readable folder").flatten().collect();
        entries.sort_by_key(|e| e.path());
        for e in entries {
            let p = e.path();
            if p.is_dir() {
                files(&p, out);
            } else if p.extension().is_some_and(|x| x == "fll") {
                out.push(p);
            }
        }
    }
    let mut paths = Vec::new();
    files(std::path::Path::new(&dir), &mut paths);
    let mut failures = Vec::new();
    for p in &paths {
        let text = std::fs::read_to_string(p).expect("readable file");
        let why = match crate::front::fll::read(&text) {
            Err(d) => Some(format!("fll::read: {}", d[0].message)),
            Ok(s) => match write(&s) {
                Err(e) => Some(e.to_string()),
                Ok(fz) => {
                    let c = crate::compile("written.fz", &fz);
                    match c.program {
                        None => Some(crate::diag::render("written.fz", &fz, &c.diagnostics)),
                        Some(prog) if prog.maps.len() != 1 => Some("not one system".to_string()),
                        Some(prog) if format!("{:?}", prog.maps[0]) != format!("{s:?}") => {
                            Some("a different system".to_string())
                        }
                        Some(_) => None,
                    }
                }
            },
        };
        if let Some(why) = why {
            failures.push(format!("{}: {why}", p.display()));
        }
    }
    eprintln!("{} of {} round-trip", paths.len() - failures.len(), paths.len());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn what_fz_cannot_express_is_an_error() {
    let mut s = every_construct();
    s.inputs[1].enabled = false;
    assert_eq!(write(&s), Err(WriteError::Inexpressible("the disabled input `y`".into())));
    let mut s = every_construct();
    s.blocks[2].enabled = false;
    assert!(matches!(write(&s), Err(WriteError::Inexpressible(m)) if m.contains("b1")));
}

#[test]
fn numbers_are_written_shortest_and_exact() {
    for v in [0.1, 0.30000000000000004, 1e-7, 1e300, -2.5, 5.0, f64::MIN_POSITIVE, 123456.789] {
        let text = super::number(v);
        assert_eq!(text.parse::<f64>().ok(), Some(v), "{text}");
    }
    assert_eq!(super::number(5.0), "5");
    assert_eq!(super::number(1e-7), "1e-7");
}

#[test]
fn raw_names_are_accepted_in_rule_lines_and_matrices() {
    let text = "input r#in in [0, 1] { r#very = ramp(1, 0)  r#1.5 = ramp(0, 1) }\n\
                input r#is in [0, 1] { r#any = ramp(1, 0)  b = ramp(0, 1) }\n\
                output r#rules in [0, 1] { r#then = triangle(0, 0, 1)  r#with = triangle(0, 1, 1) }\n\
                map r#map(r#in, r#is) -> r#rules {\n\
                    rules r#in \\ r#is {\n\
                                 r#any   b\n\
                        r#very | r#then  r#with\n\
                        r#1.5  | -       r#then\n\
                    }\n\
                    block r#block.1 { if r#in is not r#very and r#is is r#any then r#rules is very r#with }\n\
                }\n";
    let s = lower_one(text);
    assert_eq!(s.name, "map");
    assert_eq!(s.inputs[0].name, "in");
    assert_eq!(s.inputs[0].terms[1].name, "1.5");
    assert_eq!(s.outputs[0].name, "rules");
    assert_eq!(s.blocks[0].rules.len(), 3);
    assert_eq!(s.blocks[1].name, "block.1");
    let r = &s.blocks[1].rules[0];
    assert_eq!(r.conclusions[0].hedges, vec![Hedge::Very]);
    round_trip(&s);
}

#[test]
fn formulas_name_variables_by_their_real_names() {
    let text = "input r#input in [0, 1] { lo = ramp(1, 0)  hi = ramp(0, 1) }\n\
                output r#1out in [0, 0] { f = function(\"  2 * input + fabs(x) \")  c = constant(1) }\n\
                map m(r#input) -> r#1out {\n\
                    defuzzify weighted average\n\
                    if r#input is lo then r#1out is f\n\
                    if r#input is hi then r#1out is c\n\
                }\n";
    let s = lower_one(text);
    let Shape::Function { formula } = &s.outputs[0].terms[0].shape else { panic!("{s:?}") };
    assert_eq!(formula.text, "2 * input + fabs(x)");
    assert_eq!(
        crate::analysis::formula::value(
            &formula.expr,
            3.0,
            &|_| 0.25,
            crate::analysis::compare::Cmp::TOLERANT
        ),
        3.5
    );
    round_trip(&s);
}

#[test]
fn a_bad_formula_is_reported_inside_its_string() {
    for (formula, bad) in [("x + (2", ""), ("2 * y", "y"), ("x + foo(1)", "foo"), ("x $ 2", "$"), ("-x", "-")]
    {
        let text = format!(
            "input a in [0, 1] {{ lo = ramp(1, 0) }}\n\
             output b in [0, 1] {{ f = function(\"{formula}\") }}\n\
             map m(a) -> b {{ defuzzify weighted average  if a is lo then b is f }}\n"
        );
        let c = crate::compile("f.fz", &text);
        assert!(c.program.is_none(), "{formula}");
        let d = &c.diagnostics[0];
        assert_eq!(d.code, "bad-formula", "{formula}");
        let at = text.find(formula).expect("written") + formula.find(bad).unwrap_or(formula.len());
        let at = if bad.is_empty() { text.find(formula).unwrap() + formula.len() } else { at };
        assert_eq!(d.span, at..at + bad.len(), "{formula}: {d:?}");
    }
}

#[test]
fn shapes_take_their_parameters_in_either_order_as_in_fuzzylite() {
    let text = "input x in [0, 0] {\n\
                    a = arc(0.666, 0)  b = semi_ellipse(2, 1)  c = gaussian(0, 0)  d = ramp(1, 1)\n\
                    e = rectangle(2, 1)  f = pishape(4, 3, 2, 1)  g = cosine(0, -1)  h = binary(0, 0)\n\
                    i = zshape(2, 1)  j = sshape(1, 1)  k = spike(0, 0)  l = bell(0, 0, 1)\n\
                    m = triangle(1, 1, 1)  n = trapezoid(-inf, -inf, inf, inf)  o = concave(2, 1)\n\
                }\n\
                output y in [0, 1] { lo = triangle(0, 0, 1) }\n\
                map m(x) -> y { if x is a then y is lo }\n";
    let s = lower_one(text);
    assert_eq!(s.inputs[0].terms.len(), 15);
    round_trip(&s);
}
