//! The FLL and FIS readers and writers: a fixture per diagnostic code (rendered diagnostics as
//! snapshots), the hand-written FIS fixtures, round trips of generated systems, and no panic on
//! any input.

use faac_dsl::diag::render;
use faac_dsl::front::formula;

/// The FLL reader and writer.
mod fll {
    pub use faac_dsl::back::fll::*;
    pub use faac_dsl::front::fll::*;
}

/// The FIS reader and writer.
mod fis {
    pub use faac_dsl::back::fis::*;
    pub use faac_dsl::front::fis::*;
}
use faac_dsl::ir::*;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn fixtures(dir: &str, ext: &str) -> Vec<(String, String)> {
    let path = format!("{}/tests/fixtures/{dir}", env!("CARGO_MANIFEST_DIR"));
    let mut out: Vec<(String, String)> = std::fs::read_dir(&path)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .map(|p| {
            (p.file_stem().unwrap().to_string_lossy().into_owned(), std::fs::read_to_string(&p).unwrap())
        })
        .collect();
    out.sort();
    out
}

/// NaN-aware structural equality (Debug prints NaN as `NaN` and keeps -0).
fn same(a: &System, b: &System) -> bool {
    format!("{a:?}") == format!("{b:?}")
}

#[test]
fn every_fll_diagnostic_has_a_fixture() {
    let all = fixtures("fll_err", "fll");
    assert!(all.len() >= 37);
    for (code, text) in all {
        let diags = match fll::read_with_warnings(&text) {
            Ok((_, w)) => w,
            Err(e) => e,
        };
        assert!(diags.iter().any(|d| d.code == code), "{code}: {diags:?}");
        insta::assert_snapshot!(format!("fll_err__{code}"), render(&format!("{code}.fll"), &text, &diags));
    }
}

#[test]
fn every_fis_diagnostic_has_a_fixture() {
    let all = fixtures("fis_err", "fis");
    assert!(all.len() >= 31);
    for (code, text) in all {
        let diags = match fis::read_with_warnings(&text) {
            Ok((_, w)) => w,
            Err(e) => e,
        };
        assert!(diags.iter().any(|d| d.code == code), "{code}: {diags:?}");
        insta::assert_snapshot!(format!("fis_err__{code}"), render(&format!("{code}.fis"), &text, &diags));
    }
}

#[test]
fn the_tipper_reads_as_matlab_means_it() {
    let text = fixtures("fis", "fis").into_iter().find(|(n, _)| n == "tipper").unwrap().1;
    let s = fis::read(&text).unwrap();
    assert_eq!(s.name, "tipper");
    assert_eq!(s.inputs[0].terms[0].shape, Shape::Gaussian { mean: 0.0, sd: 1.5 });
    assert_eq!(s.inputs[1].terms[1].shape, Shape::Trapezoid { a: 7.0, b: 9.0, c: 10.0, d: 10.0 });
    let out = &s.outputs[0];
    assert_eq!(out.default, 15.0);
    assert_eq!(
        out.defuzzifier,
        Some(Defuzzifier::Integral { kind: IntegralKind::Centroid, sampling: Sampling::Endpoints(101) })
    );
    assert_eq!(out.aggregation, Some(SNorm::Maximum));
    let b = &s.blocks[0];
    assert_eq!(
        (b.conjunction, b.disjunction, b.implication),
        (Some(TNorm::Minimum), Some(SNorm::Maximum), Some(TNorm::Minimum))
    );
    let rules: Vec<String> = b.rules.iter().map(|r| fll::rule_text(&s, r)).collect();
    assert_eq!(
        rules,
        [
            "if service is poor or food is rancid then tip is cheap",
            "if service is good then tip is average",
            "if service is excellent or food is delicious then tip is generous",
        ]
    );
    // The FLL of the same system reads back to it.
    assert!(same(&fll::read(&fll::write(&s)).unwrap(), &s));
}

#[test]
fn fis_fixtures_read_and_round_trip() {
    for (name, text) in fixtures("fis", "fis") {
        let s = fis::read(&text).unwrap_or_else(|e| panic!("{name}: {}", render(&name, &text, &e)));
        let w = fis::write(&s).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(same(&fis::read(&w).unwrap(), &s), "{name}");
    }
    let sg =
        fis::read(&fixtures("fis", "fis").into_iter().find(|(n, _)| n == "tipper_sugeno_old").unwrap().1)
            .unwrap();
    assert_eq!(sg.outputs[0].aggregation, None);
    assert_eq!(sg.blocks[0].implication, None);
    assert_eq!(sg.blocks[0].rules[1].weight, 0.5);
    assert_eq!(sg.outputs[0].terms[1].shape, Shape::Linear { coefficients: vec![0.5, 0.5, 10.0] });
}

#[test]
fn fis_write_names_what_it_cannot_express() {
    let text = fixtures("fis", "fis").into_iter().find(|(n, _)| n == "tipper").unwrap().1;
    let mut s = fis::read(&text).unwrap();
    s.blocks.push(s.blocks[0].clone());
    s.inputs[0].lock_range = true;
    s.outputs[0].defuzzifier =
        Some(Defuzzifier::Integral { kind: IntegralKind::Centroid, sampling: Sampling::Midpoint(1000) });
    let p = fis::write(&s).unwrap_err().problems;
    assert_eq!(p.len(), 3, "{p:?}");
}

#[test]
fn fll_reads_every_feature() {
    let text = "\
Engine: all # comment
  description: ignored
InputVariable: in-1
  range: -inf inf
  lock-range: true
  term: f Function  sin(in1) + out ^ 2 \n\
  term: d Discrete 0 0 1 1 0.5
  term: b Binary 0 inf 0.7
OutputVariable: out
  enabled: false
  range: 0 1
  accumulation: AlgebraicSum
  defuzzifier: Bisector
  default: -inf
  lock-valid: true
  term: t Trapezoid -inf -inf 0.5 1
  term: c Constant 2
RuleBlock: rb
  conjunction: AlgebraicProduct
  disjunction: NormalizedSum
  activation: Minimum
  rule: if (in1 is f or in1 is very not d) and out is any then out is somewhat t and out is c with 0.25
  rule: if in1 is f or in1 is d and in1 is b then out is t
RuleBlock:
  activation: Threshold != 0.5
";
    let s = fll::read(text).unwrap_or_else(|e| panic!("{}", render("all.fll", text, &e)));
    assert_eq!(s.name, "all");
    assert_eq!(s.inputs[0].name, "in1");
    assert!(s.inputs[0].lock_range && s.inputs[0].lo == f64::NEG_INFINITY);
    let Shape::Function { formula: f } = &s.inputs[0].terms[0].shape else { panic!() };
    assert_eq!(f.text, "sin(in1) + out ^ 2");
    assert_eq!(
        faac_dsl::analysis::formula::value(
            &f.expr,
            0.0,
            &|v| if v == VarRef::Output(0) { 3.0 } else { 0.0 },
            faac_dsl::analysis::compare::Cmp::TOLERANT
        ),
        9.0
    );
    assert_eq!(s.inputs[0].terms[1].height, 0.5);
    assert_eq!(s.inputs[0].terms[2].shape, Shape::Binary { start: 0.0, direction: f64::INFINITY });
    let o = &s.outputs[0];
    assert!(!o.enabled && o.lock_previous && o.default == f64::NEG_INFINITY);
    assert_eq!(o.aggregation, Some(SNorm::AlgebraicSum));
    assert_eq!(
        o.defuzzifier,
        Some(Defuzzifier::Integral {
            kind: IntegralKind::Bisector,
            sampling: Sampling::Midpoint(fll::DEFAULT_RESOLUTION)
        })
    );
    let b = &s.blocks[0];
    assert_eq!(b.implication, Some(TNorm::Minimum));
    assert_eq!(b.activation, Activation::General);
    let r = &b.rules[0];
    assert_eq!(r.weight, 0.25);
    assert_eq!(r.conclusions[0].hedges, [Hedge::Somewhat]);
    let Antecedent::And(l, any) = &r.antecedent else { panic!("{:?}", r.antecedent) };
    assert!(matches!(**l, Antecedent::Or(..)));
    assert_eq!(**any, Antecedent::Prop(Proposition { var: VarRef::Output(0), hedges: vec![], term: None }));
    let Antecedent::Or(_, rhs) = &b.rules[1].antecedent else { panic!() };
    assert!(matches!(**rhs, Antecedent::And(..)), "and binds tighter than or");
    assert_eq!(s.blocks[1].activation, Activation::Threshold { op: Comparison::NotEqual, value: 0.5 });
    assert!(same(&fll::read(&fll::write(&s)).unwrap(), &s));
}

// ---- generated systems ----

fn num(rng: &mut ChaCha8Rng) -> f64 {
    match rng.gen_range(0..4) {
        0 => rng.gen_range(-10..10) as f64,
        1 => rng.gen_range(-1.0..1.0),
        2 => f64::from_bits(rng.gen::<u64>()),
        _ => rng.gen_range(-1e6..1e6),
    }
}

fn finite(rng: &mut ChaCha8Rng) -> f64 {
    loop {
        let v = num(rng);
        if v.is_finite() {
            return v;
        }
    }
}

fn sorted<const N: usize>(rng: &mut ChaCha8Rng) -> [f64; N] {
    let mut a = [0.0; N];
    for v in &mut a {
        *v = finite(rng);
    }
    a.sort_by(f64::total_cmp);
    a
}

fn shape(rng: &mut ChaCha8Rng, inputs: usize, fis_only: bool) -> Shape {
    let f = |r: &mut ChaCha8Rng| finite(r);
    loop {
        let s = match rng.gen_range(0..23) {
            0 => {
                let [a, b, c] = sorted(rng);
                Shape::Triangle { a: if rng.gen_bool(0.2) { f64::NEG_INFINITY } else { a }, b, c }
            }
            1 => {
                let [a, b, c, d] = sorted(rng);
                Shape::Trapezoid { a, b, c, d: if rng.gen_bool(0.2) { f64::INFINITY } else { d } }
            }
            2 => Shape::Rectangle { start: f(rng), end: f(rng) },
            3 => Shape::Gaussian { mean: f(rng), sd: f(rng) },
            4 => Shape::GaussianProduct { mean_a: f(rng), sd_a: f(rng), mean_b: f(rng), sd_b: f(rng) },
            5 => Shape::Bell { center: f(rng), width: f(rng), slope: f(rng) },
            6 => Shape::Sigmoid { inflection: f(rng), slope: f(rng) },
            7 => Shape::SigmoidDifference { left: f(rng), rising: f(rng), falling: f(rng), right: f(rng) },
            8 => Shape::SigmoidProduct { left: f(rng), rising: f(rng), falling: f(rng), right: f(rng) },
            9 => Shape::ZShape { start: f(rng), end: f(rng) },
            10 => Shape::SShape { start: f(rng), end: f(rng) },
            11 => Shape::PiShape {
                bottom_left: f(rng),
                top_left: f(rng),
                top_right: f(rng),
                bottom_right: f(rng),
            },
            12 => Shape::Ramp { start: f(rng), end: f(rng) },
            13 => Shape::Cosine { center: f(rng), width: f(rng) },
            14 => Shape::Spike { center: f(rng), width: f(rng) },
            15 => Shape::Concave { inflection: f(rng), end: f(rng) },
            16 => Shape::Binary {
                start: f(rng),
                direction: if rng.gen_bool(0.5) { f64::INFINITY } else { f(rng) },
            },
            17 => Shape::SemiEllipse { start: f(rng), end: f(rng) },
            18 => Shape::Arc { start: f(rng), end: f(rng) },
            19 => {
                let n = rng.gen_range(1..5);
                let mut xs: Vec<f64> = (0..n).map(|_| f(rng)).collect();
                xs.sort_by(f64::total_cmp);
                Shape::Discrete { points: xs.into_iter().map(|x| (x, f(rng))).collect() }
            }
            20 => Shape::Constant { value: f(rng) },
            21 => {
                Shape::Linear { coefficients: (0..rng.gen_range(0..=inputs + 1)).map(|_| f(rng)).collect() }
            }
            _ if fis_only => continue,
            _ => {
                let texts = [
                    "x",
                    "1 - x ^ 2 ^ 0.5",
                    "max(x, in0) * ~out0",
                    "!(x and 1) or lt(x, 0.5)",
                    "sin(x)/(x+1e-3)",
                ];
                let text = texts[rng.gen_range(0..texts.len())];
                let formula = formula::parse(text, &|n| match n {
                    "in0" if inputs > 0 => Some(VarRef::Input(0)),
                    "out0" => Some(VarRef::Output(0)),
                    _ => None,
                });
                match formula {
                    Ok(formula) => Shape::Function { formula },
                    Err(_) => continue,
                }
            }
        };
        return s;
    }
}

fn terms(rng: &mut ChaCha8Rng, inputs: usize, fis_only: bool) -> Vec<Term> {
    (0..rng.gen_range(1..4))
        .map(|j| {
            let shape = shape(rng, inputs, fis_only);
            let height = if rng.gen_bool(0.3)
                && !matches!(shape, Shape::Constant { .. } | Shape::Linear { .. } | Shape::Function { .. })
            {
                finite(rng)
            } else {
                1.0
            };
            Term { name: format!("t{j}"), shape, height }
        })
        .collect()
}

const HEDGES: [Hedge; 5] = [Hedge::Not, Hedge::Very, Hedge::Somewhat, Hedge::Extremely, Hedge::Seldom];

fn prop_of(rng: &mut ChaCha8Rng, s: &System, any_var: bool) -> Proposition {
    let n_in = s.inputs.len();
    let var = if !any_var || rng.gen_bool(0.7) {
        VarRef::Input(rng.gen_range(0..n_in))
    } else {
        VarRef::Output(rng.gen_range(0..s.outputs.len()))
    };
    let hedges = (0..rng.gen_range(0..3)).map(|_| HEDGES[rng.gen_range(0..5)]).collect();
    let term = if rng.gen_bool(0.15) { None } else { Some(rng.gen_range(0..s.var_terms(var).len())) };
    Proposition { var, hedges, term }
}

fn antecedent(rng: &mut ChaCha8Rng, s: &System, depth: u32) -> Antecedent {
    if depth == 0 || rng.gen_bool(0.4) {
        return Antecedent::Prop(prop_of(rng, s, true));
    }
    let (l, r) = (Box::new(antecedent(rng, s, depth - 1)), Box::new(antecedent(rng, s, depth - 1)));
    if rng.gen_bool(0.5) {
        Antecedent::And(l, r)
    } else {
        Antecedent::Or(l, r)
    }
}

/// A weighted defuzzifier's output gets terms it is defined for (`analysis::checks::weighted_terms`):
/// Constant terms under Takagi–Sugeno and Automatic, Ramp terms under Tsukamoto.
fn fit_weighted(rng: &mut ChaCha8Rng, out: &mut Output) {
    if faac_dsl::analysis::checks::weighted_terms(out).is_none() {
        return;
    }
    let tsukamoto =
        matches!(out.defuzzifier, Some(Defuzzifier::Weighted { mode: WeightedMode::Tsukamoto, .. }));
    for t in &mut out.terms {
        let (a, b) = (finite(rng), finite(rng));
        t.shape = if tsukamoto { Shape::Ramp { start: a, end: b } } else { Shape::Constant { value: a } };
        if !tsukamoto {
            t.height = 1.0;
        }
    }
}

fn fll_system(seed: u64) -> System {
    let rng = &mut ChaCha8Rng::seed_from_u64(seed);
    let n_in = rng.gen_range(1..4);
    let mut s = System {
        name: ["", "e", "my engine"][rng.gen_range(0..3)].to_string(),
        inputs: vec![],
        outputs: vec![],
        blocks: vec![],
        semantics: Semantics::FUZZYLITE,
    };
    for i in 0..n_in {
        let [lo, hi] = sorted(rng);
        s.inputs.push(Input {
            name: format!("in{i}"),
            lo: if rng.gen_bool(0.2) { f64::NEG_INFINITY } else { lo },
            hi,
            enabled: rng.gen_bool(0.8),
            lock_range: rng.gen_bool(0.5),
            terms: terms(rng, n_in, false),
        });
    }
    for i in 0..rng.gen_range(1..3) {
        let [lo, hi] = sorted(rng);
        let kinds = [
            IntegralKind::Centroid,
            IntegralKind::Bisector,
            IntegralKind::SmallestOfMaximum,
            IntegralKind::MeanOfMaximum,
            IntegralKind::LargestOfMaximum,
        ];
        let defuzzifier = match rng.gen_range(0..5) {
            0 => None,
            1 => Some(Defuzzifier::Weighted {
                kind: if rng.gen_bool(0.5) { WeightedKind::Average } else { WeightedKind::Sum },
                mode: [WeightedMode::Automatic, WeightedMode::TakagiSugeno, WeightedMode::Tsukamoto]
                    [rng.gen_range(0..3)],
            }),
            2 => Some(Defuzzifier::Integral {
                kind: kinds[rng.gen_range(0..5)],
                sampling: Sampling::Endpoints(rng.gen_range(2..5000)),
            }),
            3 => Some(Defuzzifier::Integral { kind: kinds[rng.gen_range(0..2)], sampling: Sampling::Exact }),
            _ => Some(Defuzzifier::Integral {
                kind: kinds[rng.gen_range(0..5)],
                sampling: Sampling::Midpoint(rng.gen_range(1..5000)),
            }),
        };
        // An integral defuzzifier needs lo < hi (`empty-range`).
        let hi = if matches!(defuzzifier, Some(Defuzzifier::Integral { .. })) && lo == hi {
            lo + lo.abs().max(1.0)
        } else {
            hi
        };
        s.outputs.push(Output {
            name: format!("out{i}"),
            lo,
            hi,
            enabled: rng.gen_bool(0.8),
            lock_range: rng.gen_bool(0.5),
            lock_previous: rng.gen_bool(0.5),
            default: if rng.gen_bool(0.5) { f64::NAN } else { num(rng) },
            aggregation: if rng.gen_bool(0.3) { None } else { Some(SNorm::EinsteinSum) },
            defuzzifier,
            terms: terms(rng, n_in, false),
        });
        fit_weighted(rng, s.outputs.last_mut().unwrap());
    }
    for k in 0..rng.gen_range(0..3) {
        let activation = match rng.gen_range(0..7) {
            0 => Activation::General,
            1 => Activation::First { n: rng.gen_range(1..5), threshold: finite(rng) },
            2 => Activation::Last { n: rng.gen_range(1..5), threshold: finite(rng) },
            3 => Activation::Highest { n: rng.gen_range(1..5) },
            4 => Activation::Lowest { n: rng.gen_range(1..5) },
            5 => Activation::Proportional,
            _ => Activation::Threshold { op: Comparison::LessOrEqual, value: finite(rng) },
        };
        let mut b = RuleBlock {
            name: ["", "b", "the block"][k].to_string(),
            enabled: rng.gen_bool(0.8),
            conjunction: Some(TNorm::HamacherProduct),
            disjunction: Some(SNorm::DrasticSum),
            implication: if rng.gen_bool(0.5) { None } else { Some(TNorm::AlgebraicProduct) },
            activation,
            rules: vec![],
        };
        for _ in 0..rng.gen_range(0..4) {
            let antecedent = antecedent(rng, &s, 3);
            let conclusions = (0..rng.gen_range(1..3))
                .map(|_| {
                    let output = rng.gen_range(0..s.outputs.len());
                    Conclusion {
                        output,
                        hedges: (0..rng.gen_range(0..2)).map(|_| HEDGES[rng.gen_range(0..5)]).collect(),
                        term: rng.gen_range(0..s.outputs[output].terms.len()),
                    }
                })
                .collect();
            // Weights lie in [0, 1] (`analysis::checks::weight`).
            let weight = if rng.gen_bool(0.5) { 1.0 } else { rng.gen_range(0.0..=1.0) };
            b.rules.push(Rule { antecedent, conclusions, weight });
        }
        s.blocks.push(b);
    }
    s
}

fn fis_system(seed: u64) -> System {
    let rng = &mut ChaCha8Rng::seed_from_u64(seed);
    let n_in = rng.gen_range(1..4);
    let weighted = rng.gen_bool(0.5);
    let mut s = System {
        name: "fis".into(),
        inputs: vec![],
        outputs: vec![],
        blocks: vec![],
        semantics: Semantics::MATLAB,
    };
    for i in 0..n_in {
        let [lo, hi] = sorted(rng);
        s.inputs.push(Input {
            name: format!("in{i}"),
            lo,
            hi,
            enabled: rng.gen_bool(0.8),
            lock_range: false,
            terms: terms(rng, n_in, true),
        });
    }
    let defuzzifier = Some(if weighted {
        Defuzzifier::Weighted { kind: WeightedKind::Sum, mode: WeightedMode::TakagiSugeno }
    } else {
        Defuzzifier::Integral { kind: IntegralKind::MeanOfMaximum, sampling: Sampling::Endpoints(101) }
    });
    for i in 0..rng.gen_range(1..3) {
        let [lo, hi] = sorted(rng);
        // An integral defuzzifier needs lo < hi (`empty-range`).
        let hi = if matches!(defuzzifier, Some(Defuzzifier::Integral { .. })) && lo == hi {
            lo + lo.abs().max(1.0)
        } else {
            hi
        };
        s.outputs.push(Output {
            name: format!("out{i}"),
            lo,
            hi,
            enabled: rng.gen_bool(0.8),
            lock_range: rng.gen_bool(0.5),
            lock_previous: rng.gen_bool(0.5),
            default: if rng.gen_bool(0.5) { 0.5 * (lo + hi) } else { num(rng) },
            aggregation: if weighted { None } else { Some(SNorm::AlgebraicSum) },
            defuzzifier,
            terms: terms(rng, n_in, true),
        });
        fit_weighted(rng, s.outputs.last_mut().unwrap());
    }
    let codes: [&[Hedge]; 6] = [
        &[],
        &[Hedge::Seldom],
        &[Hedge::Somewhat],
        &[Hedge::Very],
        &[Hedge::Extremely],
        &[Hedge::Very, Hedge::Very],
    ];
    let mut block = RuleBlock {
        conjunction: Some(TNorm::Minimum),
        disjunction: Some(SNorm::Maximum),
        implication: if weighted { None } else { Some(TNorm::Minimum) },
        ..RuleBlock::default()
    };
    for _ in 0..rng.gen_range(0..5) {
        let or = rng.gen_bool(0.5);
        let mut props = vec![];
        for i in 0..n_in {
            if rng.gen_bool(0.6) || (i == n_in - 1 && props.is_empty()) {
                let mut hedges = if rng.gen_bool(0.3) { vec![Hedge::Not] } else { vec![] };
                let term = if rng.gen_bool(0.1) {
                    None
                } else {
                    hedges.extend_from_slice(codes[rng.gen_range(0..6)]);
                    Some(rng.gen_range(0..s.inputs[i].terms.len()))
                };
                props.push(Antecedent::Prop(Proposition { var: VarRef::Input(i), hedges, term }));
            }
        }
        let antecedent = props
            .into_iter()
            .reduce(|a, b| {
                if or {
                    Antecedent::Or(Box::new(a), Box::new(b))
                } else {
                    Antecedent::And(Box::new(a), Box::new(b))
                }
            })
            .unwrap();
        let mut conclusions = vec![];
        for (o, out) in s.outputs.iter().enumerate() {
            if rng.gen_bool(0.6) || (o == s.outputs.len() - 1 && conclusions.is_empty()) {
                let mut hedges = if rng.gen_bool(0.3) { vec![Hedge::Not] } else { vec![] };
                hedges.extend_from_slice(codes[rng.gen_range(0..6)]);
                conclusions.push(Conclusion { output: o, hedges, term: rng.gen_range(0..out.terms.len()) });
            }
        }
        block.rules.push(Rule {
            antecedent,
            conclusions,
            weight: if rng.gen_bool(0.5) { 1.0 } else { rng.gen_range(0.0..=1.0) },
        });
    }
    s.blocks.push(block);
    s
}

const MUTATIONS: &[&str] = &[
    "rule: if ",
    " is ",
    " and ",
    " or ",
    "(",
    ")",
    ":",
    "=",
    "[",
    "]",
    "'",
    "#",
    "%",
    " not ",
    " any ",
    "term: t Function ",
    "inf",
    "nan",
    "\n",
    "\r",
    ",",
    " (1) : 2",
    "[Input1]",
    "RuleBlock:",
    "1e",
    "-",
];

fn mutate(text: &str, seed: u64) -> String {
    let rng = &mut ChaCha8Rng::seed_from_u64(seed);
    let mut b = text.as_bytes().to_vec();
    for _ in 0..rng.gen_range(1..6) {
        let at = rng.gen_range(0..=b.len());
        match rng.gen_range(0..4) {
            0 if at < b.len() => {
                let end = (at + rng.gen_range(1..20)).min(b.len());
                b.drain(at..end);
            }
            1 => {
                let t = MUTATIONS[rng.gen_range(0..MUTATIONS.len())];
                b.splice(at..at, t.bytes());
            }
            2 if at < b.len() => b[at] = rng.gen(),
            _ => {
                let end = (at + rng.gen_range(1..30)).min(b.len());
                let dup = b[at..end].to_vec();
                b.splice(at..at, dup);
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

fn check_no_panic(text: &str) {
    match fll::read_with_warnings(text) {
        Ok((s, w)) => {
            let _ = render("f.fll", text, &w);
            let again = fll::read(&fll::write(&s));
            let _ = fis::write(&s);
            assert!(again.is_ok() || text.contains("Function") || text.contains('\0'), "{text:?}");
        }
        Err(e) => {
            assert!(!e.is_empty());
            let _ = render("f.fll", text, &e);
        }
    }
    match fis::read_with_warnings(text) {
        Ok((s, _)) => {
            let _ = fll::write(&s);
            let _ = fis::write(&s);
        }
        Err(e) => {
            let _ = render("f.fis", text, &e);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn fll_round_trips_every_generated_system(seed in any::<u64>()) {
        let s = fll_system(seed);
        let text = fll::write(&s);
        let back = fll::read(&text).map_err(|e| render("gen.fll", &text, &e));
        prop_assert!(back.is_ok(), "{}\n{}", text, back.unwrap_err());
        prop_assert!(same(&back.unwrap(), &s), "{}", text);
    }

    #[test]
    fn fis_round_trips_every_generated_fis_system(seed in any::<u64>()) {
        let s = fis_system(seed);
        let text = fis::write(&s).map_err(|e| e.to_string());
        prop_assert!(text.is_ok(), "{:?}", text);
        let text = text.unwrap();
        let back = fis::read(&text).map_err(|e| render("gen.fis", &text, &e));
        prop_assert!(back.is_ok(), "{}\n{}", text, back.unwrap_err());
        prop_assert!(same(&back.unwrap(), &s), "{}", text);
    }

    #[test]
    fn no_input_panics(text in "\\PC{0,200}") {
        check_no_panic(&text);
    }

    #[test]
    fn no_mutation_of_a_valid_file_panics(seed in any::<u64>(), which in 0usize..4) {
        let fis_text = fixtures("fis", "fis");
        let base = match which {
            0 => fll::write(&fll_system(seed)),
            1 => fis::write(&fis_system(seed)).unwrap_or_default(),
            2 => fis_text[0].1.clone(),
            _ => fis_text[1].1.clone(),
        };
        check_no_panic(&mutate(&base, seed));
    }
}
