//! Round trips: `lower(parse(write(S)))` gives back `S` (compared through `Debug`, so that NaN
//! defaults compare equal), for systems covering every construct.

use super::{write, WriteError};
use crate::fuzzy::*;

/// Lowers a `.fz` text and returns its one system, or panics with the diagnostics.
fn lower_one(text: &str) -> System {
    let c = crate::compile("written.fz", text);
    let rendered = crate::diag::render("written.fz", text, &c.diagnostics);
    let mut p = c.program.unwrap_or_else(|| panic!("{rendered}\n{text}"));
    assert_eq!(p.systems.len(), 1, "{text}");
    p.systems.remove(0)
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
    }
}

#[test]
fn every_construct_round_trips() {
    round_trip(&every_construct());
}

#[test]
fn the_general_example_round_trips() {
    let s = lower_one(include_str!("../../../tests/data/tipper.fz"));
    round_trip(&s);
}

#[test]
fn faac_maps_are_written_as_matrices_and_round_trip() {
    let c = crate::compile("rules/faac.fz", include_str!("../../../../rules/faac.fz"));
    let p = c.program.expect("the shipped rules compile");
    for s in &p.systems {
        let text = round_trip(s);
        assert!(text.contains("rules fe \\ dfe {") || text.contains("rules eps \\ std_pos_err {"), "{text}");
        assert!(!text.contains("if "), "{text}");
    }
}

#[test]
fn names_the_language_cannot_take_are_renamed_without_collisions() {
    let mut s = every_construct();
    s.name = "1 engine".into();
    s.inputs[0].name = "in".into();
    s.inputs[1].name = "a.b".into();
    s.outputs[0].name = "a_b".into();
    s.inputs[0].terms[0].name = "not".into();
    s.inputs[0].terms[1].name = "not_".into();
    s.blocks[1].name = "if".into();
    let text = write(&s).expect("expressible");
    for line in [
        "// renamed: in -> in_",
        "// renamed: a.b -> a_b_2",
        "// renamed: in_.not -> in_.not__2",
        "// renamed: map 1 engine -> map _1_engine",
    ] {
        assert!(text.contains(line), "{line}\n{text}");
    }
    let back = lower_one(&text);
    let mut want = s.clone();
    want.name = "_1_engine".into();
    want.inputs[0].name = "in_".into();
    want.inputs[1].name = "a_b_2".into();
    want.inputs[0].terms[0].name = "not__2".into();
    want.blocks[1].name = "if_".into();
    assert_eq!(format!("{back:?}"), format!("{want:?}"), "\n{text}");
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
