//! Hand-built general fuzzy [`System`]s, one per construct family, for the tests of
//! `faac_dsl::back::rust` (generated into `$OUT_DIR/systems.rs` by `build.rs`, compared
//! with the reference evaluator by `tests/tests/it/system_equivalence.rs`) and its benchmarks.

use faac_dsl::ir::formula::{BinaryOp, Builtin, Expr, Formula};
use faac_dsl::ir::*;

fn t(name: &str, shape: Shape) -> Term {
    Term { name: name.into(), shape, height: 1.0 }
}
fn th(name: &str, shape: Shape, height: f64) -> Term {
    Term { name: name.into(), shape, height }
}
fn tri(name: &str, a: f64, b: f64, c: f64) -> Term {
    t(name, Shape::Triangle { a, b, c })
}
fn gauss(name: &str, mean: f64, sd: f64) -> Term {
    t(name, Shape::Gaussian { mean, sd })
}
fn constant(name: &str, value: f64) -> Term {
    t(name, Shape::Constant { value })
}
fn input(name: &str, lo: f64, hi: f64, terms: Vec<Term>) -> Input {
    Input { name: name.into(), lo, hi, terms, ..Input::default() }
}
fn output(name: &str, lo: f64, hi: f64, terms: Vec<Term>, agg: Option<SNorm>, d: Defuzzifier) -> Output {
    Output { name: name.into(), lo, hi, terms, aggregation: agg, defuzzifier: Some(d), ..Output::default() }
}
fn wsum() -> Defuzzifier {
    Defuzzifier::Weighted { kind: WeightedKind::Sum, mode: WeightedMode::TakagiSugeno }
}
fn wavg(mode: WeightedMode) -> Defuzzifier {
    Defuzzifier::Weighted { kind: WeightedKind::Average, mode }
}
fn integral(kind: IntegralKind, sampling: Sampling) -> Defuzzifier {
    Defuzzifier::Integral { kind, sampling }
}
fn p(var: VarRef, term: usize) -> Antecedent {
    Antecedent::Prop(Proposition { var, hedges: Vec::new(), term: Some(term) })
}
fn ph(var: VarRef, hedges: &[Hedge], term: Option<usize>) -> Antecedent {
    Antecedent::Prop(Proposition { var, hedges: hedges.to_vec(), term })
}
fn and(a: Antecedent, b: Antecedent) -> Antecedent {
    Antecedent::And(Box::new(a), Box::new(b))
}
fn or(a: Antecedent, b: Antecedent) -> Antecedent {
    Antecedent::Or(Box::new(a), Box::new(b))
}
fn rule(antecedent: Antecedent, conclusions: &[(usize, usize)]) -> Rule {
    Rule {
        antecedent,
        conclusions: conclusions
            .iter()
            .map(|&(output, term)| Conclusion { output, hedges: Vec::new(), term })
            .collect(),
        weight: 1.0,
    }
}
fn block(conj: Option<TNorm>, disj: Option<SNorm>, imp: Option<TNorm>, rules: Vec<Rule>) -> RuleBlock {
    RuleBlock { conjunction: conj, disjunction: disj, implication: imp, rules, ..RuleBlock::default() }
}
const I0: VarRef = VarRef::Input(0);
const I1: VarRef = VarRef::Input(1);
const I2: VarRef = VarRef::Input(2);

fn num(v: f64) -> Box<Expr> {
    Box::new(Expr::Num(v))
}
fn formula(text: &str, expr: Expr) -> Formula {
    Formula { text: text.into(), expr }
}

/// Every shape as an input term (with heights, infinite feet and degenerate cases); one
/// Takagi–Sugeno output per term, `y_k = μ_k(x)` whenever the rule fires.
pub fn shapes() -> System {
    let sin = Expr::Binary(
        BinaryOp::Add,
        num(0.5),
        Box::new(Expr::Binary(BinaryOp::Mul, num(0.4), Box::new(Expr::Call(Builtin::Sin, vec![Expr::X])))),
    );
    let gt = Expr::Call(Builtin::Gt, vec![Expr::X, Expr::Num(5.0)]);
    let terms = vec![
        tri("tri", 0.0, 2.0, 5.0),
        tri("tri_left_inf", f64::NEG_INFINITY, 1.0, 3.0),
        tri("tri_right_inf", 7.0, 9.0, f64::INFINITY),
        tri("tri_vertical", 4.0, 4.0, 6.0),
        th("tri_h", Shape::Triangle { a: 1.0, b: 3.0, c: 8.0 }, 0.6),
        t("trap", Shape::Trapezoid { a: 1.0, b: 3.0, c: 5.0, d: 9.0 }),
        t("trap_inf", Shape::Trapezoid { a: f64::NEG_INFINITY, b: 2.0, c: 6.0, d: f64::INFINITY }),
        t("trap_vertical", Shape::Trapezoid { a: 3.0, b: 3.0, c: 7.0, d: 7.0 }),
        t("rect", Shape::Rectangle { start: 2.0, end: 6.5 }),
        gauss("gauss", 5.0, 1.5),
        th("gauss_h", Shape::Gaussian { mean: 1.0, sd: 3.0 }, 0.8),
        t("gauss2", Shape::GaussianProduct { mean_a: 3.0, sd_a: 1.0, mean_b: 6.0, sd_b: 2.0 }),
        t("gauss2_inv", Shape::GaussianProduct { mean_a: 6.0, sd_a: 1.0, mean_b: 3.0, sd_b: 2.0 }),
        t("bell", Shape::Bell { center: 5.0, width: 2.0, slope: 3.0 }),
        t("sigmoid", Shape::Sigmoid { inflection: 5.0, slope: 2.0 }),
        t("sigmoid_neg", Shape::Sigmoid { inflection: 3.0, slope: -1.5 }),
        t("sigdiff", Shape::SigmoidDifference { left: 2.0, rising: 3.0, falling: 2.0, right: 7.0 }),
        t("sigprod", Shape::SigmoidProduct { left: 2.0, rising: 3.0, falling: -2.0, right: 7.0 }),
        t("zshape", Shape::ZShape { start: 2.0, end: 6.0 }),
        t("sshape", Shape::SShape { start: 3.0, end: 8.0 }),
        t("pi", Shape::PiShape { bottom_left: 1.0, top_left: 3.0, top_right: 6.0, bottom_right: 9.0 }),
        t("ramp_up", Shape::Ramp { start: 2.0, end: 8.0 }),
        t("ramp_down", Shape::Ramp { start: 9.0, end: 4.0 }),
        t("ramp_flat", Shape::Ramp { start: 4.0, end: 4.0 }),
        t("cosine", Shape::Cosine { center: 5.0, width: 6.0 }),
        t("spike", Shape::Spike { center: 5.0, width: 4.0 }),
        t("concave_up", Shape::Concave { inflection: 3.0, end: 7.0 }),
        t("concave_down", Shape::Concave { inflection: 7.0, end: 3.0 }),
        t("binary_up", Shape::Binary { start: 5.0, direction: f64::INFINITY }),
        t("binary_down", Shape::Binary { start: 5.0, direction: f64::NEG_INFINITY }),
        t("semiellipse", Shape::SemiEllipse { start: 2.0, end: 8.0 }),
        t("arc_up", Shape::Arc { start: 2.0, end: 6.0 }),
        t("arc_down", Shape::Arc { start: 9.0, end: 5.0 }),
        th("discrete", Shape::Discrete { points: vec![(1.0, 0.2), (3.0, 1.0), (4.0, 0.5), (8.0, 0.9)] }, 0.9),
        t("discrete_one", Shape::Discrete { points: vec![(5.0, 0.7)] }),
        t("function", Shape::Function { formula: formula("0.5+0.4*sin(x)", sin) }),
        t("function_cmp", Shape::Function { formula: formula("gt(x,5)", gt) }),
    ];
    let n = terms.len();
    let outputs = (0..n)
        .map(|k| output(&format!("y{k}"), 0.0, 1.0, vec![constant("one", 1.0)], None, wsum()))
        .collect();
    let rules = (0..n).map(|k| rule(p(I0, k), &[(k, 0)])).collect();
    System {
        semantics: Semantics::FUZZYLITE,
        name: "shapes".into(),
        inputs: vec![input("x", -2.0, 12.0, terms)],
        outputs,
        blocks: vec![block(None, None, None, rules)],
    }
}

const TNORMS: [TNorm; 7] = [
    TNorm::Minimum,
    TNorm::AlgebraicProduct,
    TNorm::BoundedDifference,
    TNorm::DrasticProduct,
    TNorm::EinsteinProduct,
    TNorm::HamacherProduct,
    TNorm::NilpotentMinimum,
];
const SNORMS: [SNorm; 9] = [
    SNorm::Maximum,
    SNorm::AlgebraicSum,
    SNorm::BoundedSum,
    SNorm::DrasticSum,
    SNorm::EinsteinSum,
    SNorm::HamacherSum,
    SNorm::NilpotentMaximum,
    SNorm::NormalizedSum,
    SNorm::UnboundedSum,
];

fn unit_terms() -> Vec<Term> {
    vec![
        t("lo", Shape::Ramp { start: 1.0, end: 0.0 }),
        tri("mid", 0.0, 0.5, 1.0),
        t("hi", Shape::Ramp { start: 0.0, end: 1.0 }),
    ]
}

/// Every t-norm as a conjunction, every s-norm as a disjunction and as the aggregation of a
/// weighted output (two rules on one term).
pub fn norms() -> System {
    let mut outputs = Vec::new();
    let mut blocks = Vec::new();
    for (k, tn) in TNORMS.iter().enumerate() {
        outputs.push(output(&format!("t{k}"), 0.0, 1.0, vec![constant("one", 1.0)], None, wsum()));
        let o = outputs.len() - 1;
        blocks.push(block(Some(*tn), None, None, vec![rule(and(p(I0, 2), p(I1, 1)), &[(o, 0)])]));
    }
    for (k, sn) in SNORMS.iter().enumerate() {
        outputs.push(output(&format!("s{k}"), 0.0, 1.0, vec![constant("one", 1.0)], None, wsum()));
        let o = outputs.len() - 1;
        blocks.push(block(None, Some(*sn), None, vec![rule(or(p(I0, 2), p(I1, 1)), &[(o, 0)])]));
    }
    for (k, sn) in SNORMS.iter().enumerate() {
        outputs.push(output(&format!("a{k}"), 0.0, 1.0, vec![constant("one", 1.0)], Some(*sn), wsum()));
        let o = outputs.len() - 1;
        blocks.push(block(
            None,
            None,
            None,
            vec![rule(p(I0, 2), &[(o, 0)]), rule(p(I1, 1), &[(o, 0)]), rule(p(I1, 0), &[(o, 0)])],
        ));
    }
    System {
        semantics: Semantics::FUZZYLITE,
        name: "norms".into(),
        inputs: vec![input("a", 0.0, 1.0, unit_terms()), input("b", 0.0, 1.0, unit_terms())],
        outputs,
        blocks,
    }
}

/// Every hedge on propositions and conclusions, `any`, weights, and a disabled input.
pub fn hedges() -> System {
    use Hedge::*;
    let props: Vec<Antecedent> = vec![
        ph(I0, &[Not], Some(1)),
        ph(I0, &[Very], Some(1)),
        ph(I0, &[Somewhat], Some(1)),
        ph(I0, &[Extremely], Some(1)),
        ph(I0, &[Seldom], Some(1)),
        ph(I0, &[Very, Not], Some(2)),
        ph(I0, &[Seldom, Extremely, Somewhat], Some(2)),
        ph(I0, &[], None),
        ph(I0, &[Not], None),
        ph(I1, &[], Some(1)),
        ph(I1, &[Not], Some(1)),
    ];
    let n = props.len();
    let mut outputs: Vec<Output> = (0..n)
        .map(|k| output(&format!("h{k}"), 0.0, 1.0, vec![constant("one", 1.0)], None, wsum()))
        .collect();
    let mut rules: Vec<Rule> = props.into_iter().enumerate().map(|(k, a)| rule(a, &[(k, 0)])).collect();
    // Conclusion hedges (carried into the following conclusions) and weights.
    for (name, w) in [("cw", 0.7), ("cw2", 1.8)] {
        outputs.push(output(name, 0.0, 1.0, vec![constant("one", 1.0)], None, wsum()));
        outputs.push(output(&format!("{name}b"), 0.0, 1.0, vec![constant("one", 1.0)], None, wsum()));
        let o = outputs.len() - 2;
        let mut r = rule(p(I0, 1), &[(o, 0), (o + 1, 0)]);
        r.conclusions[0].hedges = vec![Very];
        r.conclusions[1].hedges = vec![Somewhat];
        r.weight = w;
        rules.push(r);
    }
    let mut disabled = input("b", 0.0, 1.0, unit_terms());
    disabled.enabled = false;
    System {
        semantics: Semantics::FUZZYLITE,
        name: "hedges".into(),
        inputs: vec![input("a", 0.0, 1.0, unit_terms()), disabled],
        outputs,
        blocks: vec![block(Some(TNorm::Minimum), None, None, rules)],
    }
}

/// Every activation method, one block and one output each (rule k concludes constant k).
pub fn activations() -> System {
    let acts = [
        Activation::General,
        Activation::First { n: 2, threshold: 0.1 },
        Activation::Last { n: 2, threshold: 0.1 },
        Activation::Highest { n: 2 },
        Activation::Lowest { n: 2 },
        Activation::Highest { n: 1 },
        Activation::Proportional,
        Activation::Threshold { op: Comparison::Less, value: 0.5 },
        Activation::Threshold { op: Comparison::LessOrEqual, value: 0.5 },
        Activation::Threshold { op: Comparison::Equal, value: 0.5 },
        Activation::Threshold { op: Comparison::NotEqual, value: 0.5 },
        Activation::Threshold { op: Comparison::GreaterOrEqual, value: 0.5 },
        Activation::Threshold { op: Comparison::Greater, value: 0.5 },
    ];
    let consts: Vec<Term> = (0..6).map(|k| constant(&format!("c{k}"), 10.0 * k as f64 + 1.0)).collect();
    let mut outputs = Vec::new();
    let mut blocks = Vec::new();
    for (k, act) in acts.iter().enumerate() {
        outputs.push(output(
            &format!("o{k}"),
            0.0,
            60.0,
            consts.clone(),
            None,
            wavg(WeightedMode::Automatic),
        ));
        let ants = [
            p(I0, 0),
            p(I0, 1),
            p(I0, 2),
            and(p(I0, 1), p(I1, 1)),
            p(I1, 2),
            p(I1, 1), // ties with rule 1 when a = b
        ];
        let rules = ants.into_iter().enumerate().map(|(r, a)| rule(a, &[(k, r)])).collect();
        let mut b = block(Some(TNorm::Minimum), None, None, rules);
        b.activation = *act;
        blocks.push(b);
    }
    System {
        semantics: Semantics::FUZZYLITE,
        name: "activations".into(),
        inputs: vec![input("a", 0.0, 1.0, unit_terms()), input("b", 0.0, 1.0, unit_terms())],
        outputs,
        blocks,
    }
}

fn mamdani_out_terms() -> Vec<Term> {
    vec![
        tri("neg", -1.4, -0.8, -0.1),
        gauss("zero", 0.0, 0.25),
        t("pos", Shape::Trapezoid { a: 0.1, b: 0.5, c: 0.8, d: 1.2 }),
        t("bell", Shape::Bell { center: 0.6, width: 0.2, slope: 2.0 }),
    ]
}

fn two_inputs() -> Vec<Input> {
    let terms = || vec![tri("n", -2.0, -1.0, 0.2), gauss("z", 0.0, 0.4), tri("p", -0.2, 1.0, 2.0)];
    vec![input("e", -1.0, 1.0, terms()), input("de", -1.0, 1.0, terms())]
}

fn mamdani_rules(outs: &[usize]) -> Vec<Rule> {
    let table = [[0, 0, 1], [0, 1, 2], [1, 3, 2]];
    let mut rules = Vec::new();
    for (i, row) in table.iter().enumerate() {
        for (j, &k) in row.iter().enumerate() {
            let cs: Vec<(usize, usize)> = outs.iter().map(|&o| (o, k)).collect();
            rules.push(rule(and(p(I0, i), p(I1, j)), &cs));
        }
    }
    rules
}

const KINDS: [IntegralKind; 5] = [
    IntegralKind::Centroid,
    IntegralKind::Bisector,
    IntegralKind::SmallestOfMaximum,
    IntegralKind::MeanOfMaximum,
    IntegralKind::LargestOfMaximum,
];

/// Mamdani: every integral defuzzifier × Midpoint(200) / Endpoints(101) × Minimum /
/// AlgebraicProduct implication (Maximum aggregation: the lattice fast path), plus the general
/// fold (AlgebraicSum, BoundedSum, EinsteinSum aggregations; Einstein implication).
pub fn mamdani() -> System {
    let mut outputs = Vec::new();
    let mut blocks = Vec::new();
    for imp in [TNorm::Minimum, TNorm::AlgebraicProduct] {
        let mut outs = Vec::new();
        for kind in KINDS {
            for sampling in [Sampling::Midpoint(200), Sampling::Endpoints(101)] {
                let name = format!("u{}", outputs.len());
                outputs.push(output(
                    &name,
                    -1.0,
                    1.0,
                    mamdani_out_terms(),
                    Some(SNorm::Maximum),
                    integral(kind, sampling),
                ));
                outs.push(outputs.len() - 1);
            }
        }
        blocks.push(block(Some(TNorm::Minimum), None, Some(imp), mamdani_rules(&outs)));
    }
    let mut outs = Vec::new();
    for agg in [SNorm::AlgebraicSum, SNorm::BoundedSum, SNorm::EinsteinSum] {
        for kind in [IntegralKind::Centroid, IntegralKind::MeanOfMaximum] {
            let name = format!("u{}", outputs.len());
            outputs.push(output(
                &name,
                -1.0,
                1.0,
                mamdani_out_terms(),
                Some(agg),
                integral(kind, Sampling::Midpoint(150)),
            ));
            outs.push(outputs.len() - 1);
        }
    }
    blocks.push(block(
        Some(TNorm::AlgebraicProduct),
        None,
        Some(TNorm::EinsteinProduct),
        mamdani_rules(&outs),
    ));
    // No aggregation: NaN once something fires.
    outputs.push(output(
        "none",
        -1.0,
        1.0,
        mamdani_out_terms(),
        None,
        integral(IntegralKind::Centroid, Sampling::Midpoint(50)),
    ));
    let o = outputs.len() - 1;
    blocks.push(block(Some(TNorm::Minimum), None, Some(TNorm::Minimum), mamdani_rules(&[o])));
    System { semantics: Semantics::FUZZYLITE, name: "mamdani".into(), inputs: two_inputs(), outputs, blocks }
}

/// Exact centroid and bisector: the uniform closed form, the general scheme (irregular
/// triangles, trapezoid, rectangle, ramp, discrete; Minimum and AlgebraicProduct), and an
/// output the evaluator does not integrate exactly (Gaussian terms: Midpoint(10000) fallback).
pub fn exact() -> System {
    let uniform = || {
        (0..5)
            .map(|k| {
                let p = -1.0 + 0.5 * k as f64;
                tri(&format!("t{k}"), p - 0.5, p, p + 0.5)
            })
            .collect::<Vec<_>>()
    };
    let irregular = || {
        vec![
            tri("a", -1.3, -0.9, -0.2),
            t("b", Shape::Trapezoid { a: -0.6, b: -0.3, c: 0.1, d: 0.35 }),
            t("c", Shape::Rectangle { start: 0.2, end: 0.45 }),
            th("d", Shape::Ramp { start: 0.3, end: 0.9 }, 0.8),
            t("e", Shape::Discrete { points: vec![(0.5, 0.0), (0.7, 1.0), (0.8, 0.4), (1.0, 0.6)] }),
        ]
    };
    let mut outputs = vec![
        output(
            "uc",
            -1.0,
            1.0,
            uniform(),
            Some(SNorm::Maximum),
            integral(IntegralKind::Centroid, Sampling::Exact),
        ),
        output(
            "ub",
            -1.0,
            1.0,
            uniform(),
            Some(SNorm::Maximum),
            integral(IntegralKind::Bisector, Sampling::Exact),
        ),
        output(
            "ic",
            -1.0,
            1.0,
            irregular(),
            Some(SNorm::Maximum),
            integral(IntegralKind::Centroid, Sampling::Exact),
        ),
        output(
            "ib",
            -1.0,
            1.0,
            irregular(),
            Some(SNorm::Maximum),
            integral(IntegralKind::Bisector, Sampling::Exact),
        ),
    ];
    let table = [[0, 1, 2], [1, 2, 3], [2, 3, 4]];
    let mut rules_min = Vec::new();
    for (i, row) in table.iter().enumerate() {
        for (j, &k) in row.iter().enumerate() {
            rules_min.push(rule(and(p(I0, i), p(I1, j)), &[(0, k), (1, k), (2, k), (3, k)]));
        }
    }
    let mut blocks = vec![block(Some(TNorm::Minimum), None, Some(TNorm::Minimum), rules_min)];
    outputs.push(output(
        "pc",
        -1.0,
        1.0,
        irregular(),
        Some(SNorm::Maximum),
        integral(IntegralKind::Centroid, Sampling::Exact),
    ));
    outputs.push(output(
        "pb",
        -1.0,
        1.0,
        irregular(),
        Some(SNorm::Maximum),
        integral(IntegralKind::Bisector, Sampling::Exact),
    ));
    outputs.push(output(
        "gc",
        -1.0,
        1.0,
        mamdani_out_terms(),
        Some(SNorm::Maximum),
        integral(IntegralKind::Centroid, Sampling::Exact),
    ));
    let mut rules_prod = Vec::new();
    for (i, row) in table.iter().enumerate() {
        for (j, &k) in row.iter().enumerate() {
            rules_prod.push(rule(and(p(I0, i), p(I1, j)), &[(4, k), (5, k), (6, k.min(3))]));
        }
    }
    blocks.push(block(Some(TNorm::Minimum), None, Some(TNorm::AlgebraicProduct), rules_prod));
    System { semantics: Semantics::FUZZYLITE, name: "exact".into(), inputs: two_inputs(), outputs, blocks }
}

/// The rest of `exact`: SmallestOf-, MeanOf- and LargestOfMaximum; the sums (`UnboundedSum`,
/// `BoundedSum`, `NormalizedSum`) under every integral defuzzifier; `BoundedDifference`
/// implication; Constant and Linear output terms (flat in `x`, valued at run time) beside the
/// shaped ones. Every output over the irregular terms of [`exact`] (heights below 1 included).
pub fn exact_rest() -> System {
    let irregular = || {
        vec![
            tri("a", -1.3, -0.9, -0.2),
            t("b", Shape::Trapezoid { a: -0.6, b: -0.3, c: 0.1, d: 0.35 }),
            t("c", Shape::Rectangle { start: 0.2, end: 0.45 }),
            th("d", Shape::Ramp { start: 0.3, end: 0.9 }, 0.8),
            t("e", Shape::Discrete { points: vec![(0.5, 0.0), (0.7, 1.0), (0.8, 0.4), (1.0, 0.6)] }),
        ]
    };
    let with_flat = |linear: bool| {
        let mut terms = irregular();
        terms.push(constant("k", 0.35));
        if linear {
            terms.push(t("l", Shape::Linear { coefficients: vec![0.25, 0.2, 0.5] }));
        }
        terms
    };
    let exact = |kind| integral(kind, Sampling::Exact);
    let outputs = vec![
        output("som", -1.0, 1.0, irregular(), Some(SNorm::Maximum), exact(IntegralKind::SmallestOfMaximum)),
        output("mom", -1.0, 1.0, irregular(), Some(SNorm::Maximum), exact(IntegralKind::MeanOfMaximum)),
        output("lom", -1.0, 1.0, irregular(), Some(SNorm::Maximum), exact(IntegralKind::LargestOfMaximum)),
        output("sum_c", -1.0, 1.0, irregular(), Some(SNorm::UnboundedSum), exact(IntegralKind::Centroid)),
        output("bsum_b", -1.0, 1.0, irregular(), Some(SNorm::BoundedSum), exact(IntegralKind::Bisector)),
        output(
            "nsum_m",
            -1.0,
            1.0,
            irregular(),
            Some(SNorm::NormalizedSum),
            exact(IntegralKind::MeanOfMaximum),
        ),
        output(
            "sum_s",
            -1.0,
            1.0,
            irregular(),
            Some(SNorm::UnboundedSum),
            exact(IntegralKind::SmallestOfMaximum),
        ),
        output("bd_c", -1.0, 1.0, irregular(), Some(SNorm::Maximum), exact(IntegralKind::Centroid)),
        output(
            "bd_sum_l",
            -1.0,
            1.0,
            irregular(),
            Some(SNorm::UnboundedSum),
            exact(IntegralKind::LargestOfMaximum),
        ),
        output("bd_bsum_c", -1.0, 1.0, irregular(), Some(SNorm::BoundedSum), exact(IntegralKind::Centroid)),
        output("kl_c", -1.0, 1.0, with_flat(true), Some(SNorm::Maximum), exact(IntegralKind::Centroid)),
        output(
            "k_sum_b",
            -1.0,
            1.0,
            with_flat(false),
            Some(SNorm::UnboundedSum),
            exact(IntegralKind::Bisector),
        ),
        output(
            "kl_mom",
            -1.0,
            1.0,
            with_flat(true),
            Some(SNorm::Maximum),
            exact(IntegralKind::MeanOfMaximum),
        ),
        output(
            "k_bsum_l",
            -1.0,
            1.0,
            with_flat(false),
            Some(SNorm::BoundedSum),
            exact(IntegralKind::LargestOfMaximum),
        ),
    ];
    let rules = |table: [[usize; 3]; 3], outs: &[usize]| {
        let mut rules = Vec::new();
        for (i, row) in table.iter().enumerate() {
            for (j, &k) in row.iter().enumerate() {
                let cs: Vec<(usize, usize)> = outs.iter().map(|&o| (o, k)).collect();
                rules.push(rule(and(p(I0, i), p(I1, j)), &cs));
            }
        }
        rules
    };
    let shaped = [[0, 1, 2], [1, 2, 3], [2, 3, 4]];
    let flat = [[0, 5, 2], [6, 2, 3], [2, 5, 6]];
    let flat_k = [[0, 5, 2], [1, 2, 3], [5, 3, 4]];
    let blocks = vec![
        block(Some(TNorm::Minimum), None, Some(TNorm::Minimum), rules(shaped, &[0, 1, 2, 3, 4, 5, 6])),
        block(Some(TNorm::Minimum), None, Some(TNorm::BoundedDifference), rules(shaped, &[7, 8, 9])),
        block(Some(TNorm::Minimum), None, Some(TNorm::Minimum), rules(flat, &[10])),
        block(Some(TNorm::AlgebraicProduct), None, Some(TNorm::AlgebraicProduct), rules(flat_k, &[11, 13])),
        block(Some(TNorm::Minimum), None, Some(TNorm::AlgebraicProduct), rules(flat, &[12])),
    ];
    System {
        semantics: Semantics::FUZZYLITE,
        name: "exact_rest".into(),
        inputs: two_inputs(),
        outputs,
        blocks,
    }
}

/// Takagi–Sugeno: Constant, Linear (short, full and long coefficient lists) and Function
/// consequents; WeightedAverage and WeightedSum; grouping with Maximum and with none.
pub fn takagi_sugeno() -> System {
    let f = Expr::Binary(
        BinaryOp::Add,
        Box::new(Expr::Binary(BinaryOp::Mul, Box::new(Expr::Var(VarRef::Input(0))), Box::new(Expr::X))),
        Box::new(Expr::Call(Builtin::Cos, vec![Expr::Var(VarRef::Input(1))])),
    );
    let terms = || {
        vec![
            constant("c", -2.0),
            t("l1", Shape::Linear { coefficients: vec![1.5] }),
            t("l2", Shape::Linear { coefficients: vec![0.5, -1.0] }),
            t("l3", Shape::Linear { coefficients: vec![2.0, 1.0, 0.25] }),
            t("f", Shape::Function { formula: formula("e*x+cos(de)", f.clone()) }),
        ]
    };
    let outputs = vec![
        output("avg", -10.0, 10.0, terms(), None, wavg(WeightedMode::Automatic)),
        output("sum", -10.0, 10.0, terms(), None, wsum()),
        output("max", -10.0, 10.0, terms(), Some(SNorm::Maximum), wavg(WeightedMode::TakagiSugeno)),
    ];
    let table = [[0, 1, 2], [1, 2, 3], [4, 3, 0]];
    let mut rules = Vec::new();
    for (i, row) in table.iter().enumerate() {
        for (j, &k) in row.iter().enumerate() {
            rules.push(rule(and(p(I0, i), p(I1, j)), &[(0, k), (1, k), (2, k)]));
        }
    }
    System {
        semantics: Semantics::FUZZYLITE,
        name: "takagi_sugeno".into(),
        inputs: two_inputs(),
        outputs,
        blocks: vec![block(Some(TNorm::Minimum), None, None, rules)],
    }
}

/// Tsukamoto: monotonic consequents (Ramp, Sigmoid, SShape, ZShape, Concave), explicit and
/// Automatic modes; and an Automatic output whose fired terms mix kinds (NaN → default).
pub fn tsukamoto() -> System {
    let terms = || {
        vec![
            t("ramp", Shape::Ramp { start: -1.0, end: 1.0 }),
            t("sig", Shape::Sigmoid { inflection: 0.2, slope: 6.0 }),
            t("s", Shape::SShape { start: -0.5, end: 0.9 }),
            th("z", Shape::ZShape { start: -0.8, end: 0.6 }, 0.9),
            t("conc", Shape::Concave { inflection: 0.5, end: 0.9 }),
            constant("k", 0.3),
        ]
    };
    let mut mixed = output("mixed", -1.0, 1.0, terms(), None, wavg(WeightedMode::Automatic));
    mixed.default = 0.125;
    let outputs = vec![
        output("tsu", -1.0, 1.0, terms(), None, wavg(WeightedMode::Tsukamoto)),
        output("auto", -1.0, 1.0, terms(), Some(SNorm::Maximum), wavg(WeightedMode::Automatic)),
        output(
            "tsum",
            -1.0,
            1.0,
            terms(),
            None,
            Defuzzifier::Weighted { kind: WeightedKind::Sum, mode: WeightedMode::Tsukamoto },
        ),
        mixed,
    ];
    let table = [[0, 1, 2], [3, 4, 0], [1, 2, 3]];
    let mut rules = Vec::new();
    for (i, row) in table.iter().enumerate() {
        for (j, &k) in row.iter().enumerate() {
            let m = if i == 2 && j == 2 { 5 } else { k };
            rules.push(rule(and(p(I0, i), p(I1, j)), &[(0, k), (1, k), (2, k), (3, m)]));
        }
    }
    System {
        semantics: Semantics::FUZZYLITE,
        name: "tsukamoto".into(),
        inputs: two_inputs(),
        outputs,
        blocks: vec![block(Some(TNorm::Minimum), None, None, rules)],
    }
}

/// Chaining: block 2 reads output `mid`'s fuzzy degrees (and a rule of its own block under
/// General); a Function consequent reads `mid`'s crisp value; a disabled block, a disabled
/// output, and a disabled output read by a proposition.
pub fn chaining() -> System {
    let mid_terms = vec![tri("lo", -1.0, -0.5, 0.2), tri("hi", -0.2, 0.5, 1.0)];
    let fx = Expr::Binary(BinaryOp::Mul, Box::new(Expr::Var(VarRef::Output(0))), num(2.0));
    let mut off = output("off", -1.0, 1.0, vec![constant("one", 1.0)], None, wsum());
    off.enabled = false;
    let outputs = vec![
        output(
            "mid",
            -1.0,
            1.0,
            mid_terms,
            Some(SNorm::Maximum),
            integral(IntegralKind::Centroid, Sampling::Midpoint(100)),
        ),
        output(
            "end",
            -1.0,
            1.0,
            vec![
                constant("a", -0.5),
                constant("b", 0.5),
                t("f", Shape::Function { formula: formula("mid*2", fx) }),
            ],
            Some(SNorm::AlgebraicSum),
            wavg(WeightedMode::TakagiSugeno),
        ),
        off,
    ];
    let b1 = block(
        Some(TNorm::Minimum),
        None,
        Some(TNorm::Minimum),
        vec![rule(p(I0, 0), &[(0, 0), (2, 0)]), rule(p(I0, 2), &[(0, 1)]), rule(p(I1, 1), &[(0, 1)])],
    );
    let b2 = block(
        Some(TNorm::AlgebraicProduct),
        Some(SNorm::Maximum),
        None,
        vec![
            rule(p(VarRef::Output(0), 0), &[(1, 0)]),
            rule(or(p(VarRef::Output(0), 1), p(VarRef::Output(1), 0)), &[(1, 1)]),
            rule(and(p(VarRef::Output(1), 1), p(I1, 2)), &[(1, 2)]),
            rule(p(VarRef::Output(2), 0), &[(1, 0)]),
        ],
    );
    let mut b3 = block(Some(TNorm::Minimum), None, Some(TNorm::Minimum), vec![rule(p(I0, 1), &[(0, 0)])]);
    b3.enabled = false;
    System {
        semantics: Semantics::FUZZYLITE,
        name: "chaining".into(),
        inputs: two_inputs(),
        outputs,
        blocks: vec![b1, b2, b3],
    }
}

/// Lock-previous (fuzzylite's value from two calls back), default, lock-range on inputs and
/// outputs, a disabled output, an output without defuzzifier.
pub fn locks() -> System {
    let mut inputs = two_inputs();
    inputs[0].lock_range = true;
    let mut lp = output(
        "lp",
        -1.0,
        1.0,
        mamdani_out_terms(),
        Some(SNorm::Maximum),
        integral(IntegralKind::Centroid, Sampling::Midpoint(64)),
    );
    lp.lock_previous = true;
    let mut lpd = output(
        "lpd",
        -0.5,
        0.5,
        vec![constant("a", -2.0), constant("b", 0.3)],
        None,
        wavg(WeightedMode::TakagiSugeno),
    );
    lpd.lock_previous = true;
    lpd.lock_range = true;
    lpd.default = 0.75;
    let mut nodef = output("nodef", -1.0, 1.0, vec![constant("a", 1.0)], None, wsum());
    nodef.defuzzifier = None;
    nodef.default = -0.25;
    let outputs = vec![lp, lpd, nodef];
    let rules = vec![
        rule(and(p(I0, 0), p(I1, 0)), &[(0, 0), (1, 0), (2, 0)]),
        rule(and(p(I0, 2), p(I1, 2)), &[(0, 2), (1, 1)]),
    ];
    System {
        semantics: Semantics::FUZZYLITE,
        name: "locks".into(),
        inputs,
        outputs,
        blocks: vec![block(Some(TNorm::Minimum), None, Some(TNorm::Minimum), rules)],
    }
}

/// Benchmark: a 2-input 5×5 piecewise-linear Mamdani map (uniform triangles, min/min/max) with
/// the exact centroid.
pub fn pl5x5() -> System {
    let terms = |lo: f64, hi: f64| {
        let h = (hi - lo) / 4.0;
        (0..5)
            .map(|k| {
                let p = lo + h * k as f64;
                tri(["NB", "NS", "ZE", "PS", "PB"][k], p - h, p, p + h)
            })
            .collect::<Vec<_>>()
    };
    let table = [[0, 0, 1, 1, 2], [0, 1, 1, 2, 3], [1, 1, 2, 3, 3], [1, 2, 3, 3, 4], [2, 3, 3, 4, 4]];
    let mut rules = Vec::new();
    for (i, row) in table.iter().enumerate() {
        for (j, &k) in row.iter().enumerate() {
            rules.push(rule(and(p(I0, i), p(I1, j)), &[(0, k)]));
        }
    }
    let mut inputs = vec![input("e", -1.0, 1.0, terms(-1.0, 1.0)), input("de", -2.0, 2.0, terms(-2.0, 2.0))];
    for i in &mut inputs {
        i.lock_range = true;
    }
    System {
        semantics: Semantics::FUZZYLITE,
        name: "pl5x5".into(),
        inputs,
        outputs: vec![output(
            "u",
            -0.5,
            0.5,
            terms(-0.5, 0.5),
            Some(SNorm::Maximum),
            integral(IntegralKind::Centroid, Sampling::Exact),
        )],
        blocks: vec![block(Some(TNorm::Minimum), None, Some(TNorm::Minimum), rules)],
    }
}

/// Benchmark: a 3-input Gaussian Mamdani map (3 terms each, 27 rules, 5 output Gaussians),
/// centroid at resolution 100.
pub fn gauss3() -> System {
    let terms = || vec![gauss("n", -1.0, 0.5), gauss("z", 0.0, 0.5), gauss("p", 1.0, 0.5)];
    let out_terms = (0..5).map(|k| gauss(&format!("o{k}"), -1.0 + 0.5 * k as f64, 0.3)).collect();
    let mut rules = Vec::new();
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                let o = ((i + j + k) * 4 / 6).min(4);
                rules.push(rule(and(and(p(I0, i), p(I1, j)), p(I2, k)), &[(0, o)]));
            }
        }
    }
    System {
        semantics: Semantics::FUZZYLITE,
        name: "gauss3".into(),
        inputs: vec![
            input("x", -1.5, 1.5, terms()),
            input("y", -1.5, 1.5, terms()),
            input("z", -1.5, 1.5, terms()),
        ],
        outputs: vec![output(
            "u",
            -1.0,
            1.0,
            out_terms,
            Some(SNorm::Maximum),
            integral(IntegralKind::Centroid, Sampling::Midpoint(100)),
        )],
        blocks: vec![block(Some(TNorm::Minimum), None, Some(TNorm::Minimum), rules)],
    }
}

/// Benchmark: a 2-input Takagi–Sugeno map (3 triangles each, 9 rules, Linear consequents),
/// weighted average.
pub fn ts_bench() -> System {
    let terms = || vec![tri("n", -2.0, -1.0, 0.0), tri("z", -1.0, 0.0, 1.0), tri("p", 0.0, 1.0, 2.0)];
    let out_terms = (0..9)
        .map(|k| {
            t(&format!("l{k}"), Shape::Linear { coefficients: vec![0.1 * k as f64, -0.05 * k as f64, 0.2] })
        })
        .collect();
    let mut rules = Vec::new();
    for i in 0..3 {
        for j in 0..3 {
            rules.push(rule(and(p(I0, i), p(I1, j)), &[(0, 3 * i + j)]));
        }
    }
    System {
        semantics: Semantics::FUZZYLITE,
        name: "ts_bench".into(),
        inputs: vec![input("x", -1.0, 1.0, terms()), input("y", -1.0, 1.0, terms())],
        outputs: vec![output("z", -5.0, 5.0, out_terms, None, wavg(WeightedMode::TakagiSugeno))],
        blocks: vec![block(Some(TNorm::Minimum), None, None, rules)],
    }
}

/// Benchmark: [`pl5x5`] under exact semantics (exact comparisons, NaN propagated), which makes
/// it eligible for the lattice kernel (issue 20 item 9: ≤ 20 ns under exact semantics, ≤ 30 ns
/// under fuzzylite's).
/// The lattice kernel needs a finite default (what an input pair that fires nothing gives):
/// 0 here, where `pl5x5` has fuzzylite's NaN (no input pair of this map fires nothing).
pub fn pl5x5_exact() -> System {
    let mut system = System { semantics: Semantics::EXACT, name: "pl5x5_exact".into(), ..pl5x5() };
    system.outputs[0].default = 0.0;
    if let Err(why) = faac_dsl::analysis::lattice::lattice(&system) {
        panic!("pl5x5_exact is meant for the lattice kernel, but {why}");
    }
    system
}

/// MATLAB's tipper (`tests/fixtures/import/tipper.fll`: Gaussian and trapezoid inputs, three
/// triangles out, min/max/min/max) read by the FLL reader, with its centroid's sampling set to
/// `sampling` and the name `name`.
fn tipper_with(name: &str, sampling: Sampling) -> System {
    let text = include_str!("../fixtures/import/tipper.fll");
    let mut system = faac_dsl::front::fll::read(text).expect("the tipper fixture reads");
    system.name = name.into();
    system.outputs[0].defuzzifier = Some(integral(IntegralKind::Centroid, sampling));
    system
}

/// Benchmark: MATLAB's tipper at fuzzylite's resolution 200 (`Centroid 200`, the midpoint rule).
pub fn tipper_r200() -> System {
    tipper_with("tipper_r200", Sampling::Midpoint(200))
}

/// Benchmark: MATLAB's tipper with the exact centroid.
pub fn tipper_exact() -> System {
    tipper_with("tipper_exact", Sampling::Exact)
}

/// Every system of this file with its module name.
pub fn all() -> Vec<System> {
    vec![
        shapes(),
        norms(),
        hedges(),
        activations(),
        mamdani(),
        exact(),
        exact_rest(),
        takagi_sugeno(),
        tsukamoto(),
        chaining(),
        locks(),
        pl5x5(),
        gauss3(),
        ts_bench(),
        pl5x5_exact(),
        tipper_r200(),
        tipper_exact(),
    ]
}
