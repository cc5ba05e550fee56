//! Hand-computed cases: ε snapping and exact comparisons, infinities, NaN, fuzzylite 6.0's C++
//! where pyfuzzylite 8 or fuzzylite 7 differ (lock-previous, firing above ε, the maxima, the
//! Tsukamoto values), and the exact integrals against fine sampling.

use super::fixtures::read_fll;
use crate::analysis::compare::Cmp;
use crate::analysis::exact::supported as exact_supported;
use crate::eval::integral::{largest_of_maximum, mean_of_maximum, smallest_of_maximum};
use crate::eval::terms::linear;
use crate::eval::*;
use crate::ir::*;

const T: Cmp = Cmp::TOLERANT;
const X: Cmp = Cmp::EXACT;

fn t(shape: Shape) -> Term {
    Term { name: "t".into(), shape, height: 1.0 }
}

fn mu_with(shape: Shape, x: f64, cmp: Cmp) -> f64 {
    membership(&t(shape), x, &Context { inputs: &[], vars: &|_| f64::NAN, cmp })
}

fn mu(shape: Shape, x: f64) -> f64 {
    mu_with(shape, x, T)
}

#[test]
fn triangle_snaps_within_eps_and_handles_infinite_feet() {
    let tri = Shape::Triangle { a: 0.0, b: 1.0, c: 2.0 };
    assert_eq!(mu(tri.clone(), 1.0 + 5e-7), 1.0); // C++ snaps to the peak; [py8] 0.9999995
    assert!(mu(tri.clone(), -5e-7) < 0.0); // within ε outside a: the linear branch runs
    assert_eq!(mu(tri.clone(), -2e-6), 0.0);
    assert!(mu(tri.clone(), f64::NAN).is_nan());
    assert_eq!(mu(Shape::Triangle { a: f64::NEG_INFINITY, b: 1.0, c: 2.0 }, -1e300), 1.0);
    assert_eq!(mu(Shape::Triangle { a: 0.0, b: 1.0, c: f64::INFINITY }, f64::INFINITY), 1.0);
    assert_eq!(mu(Shape::Trapezoid { a: 0.0, b: 1.0, c: 2.0, d: f64::INFINITY }, f64::INFINITY), 1.0);
    assert_eq!(mu(Shape::Trapezoid { a: 0.0, b: 1.0, c: 2.0, d: 3.0 }, 3.0 - 5e-7), 0.0);
    // A ramp with ends within ε is 0 (fuzzylite 6.0; 7.0 gives NaN).
    assert_eq!(mu(Shape::Ramp { start: 1.0, end: 1.0 + 1e-7 }, 0.5), 0.0);
    assert_eq!(mu(Shape::Rectangle { start: 1.0, end: 2.0 }, 2.0 + 5e-7), 1.0);
}

#[test]
fn exact_comparisons_do_not_snap() {
    let tri = Shape::Triangle { a: 0.0, b: 1.0, c: 2.0 };
    assert_eq!(mu_with(tri.clone(), 1.0 + 5e-7, X), (2.0 - (1.0 + 5e-7)) / 1.0);
    assert_eq!(mu_with(tri.clone(), -5e-7, X), 0.0);
    assert_eq!(mu_with(Shape::Rectangle { start: 1.0, end: 2.0 }, 2.0 + 5e-7, X), 0.0);
    assert_eq!(mu_with(Shape::Ramp { start: 0.0, end: 1.0 }, 1e-7, X), 1e-7);
    assert_eq!(mu_with(Shape::Ramp { start: 0.0, end: 1.0 }, 1e-7, T), 0.0);
}

#[test]
fn linear_follows_fuzzylites_coefficient_rule() {
    let inputs = [2.0, 3.0];
    assert_eq!(linear(&[1.0, 1.0, 10.0], &inputs), 15.0);
    assert_eq!(linear(&[1.0], &inputs), 2.0); // missing coefficients are 0
    assert_eq!(linear(&[1.0, 1.0, 7.0, 10.0], &inputs), 15.0); // extra middle ones ignored
    assert!(linear(&[0.0, 1.0], &[f64::NAN, 1.0]).is_nan()); // 0·NaN
}

#[test]
fn guarded_norms_and_hedges_on_nan() {
    let nan = f64::NAN;
    assert!(tnorm(TNorm::Minimum, nan, 0.5, T).is_nan());
    assert_eq!(tnorm(TNorm::DrasticProduct, nan, 1.0, T), 0.0);
    assert_eq!(tnorm(TNorm::NilpotentMinimum, nan, 1.0, T), 0.0);
    assert_eq!(snorm(SNorm::DrasticSum, nan, 0.0, T), 1.0);
    assert_eq!(snorm(SNorm::NilpotentMaximum, nan, 0.0, T), 1.0);
    assert!(snorm(SNorm::Maximum, 0.2, nan, T).is_nan());
    assert_eq!(tnorm(TNorm::DrasticProduct, 1.0 - 5e-7, 0.3, T), 0.3); // ε, where [py8] gives 0
    assert_eq!(tnorm(TNorm::DrasticProduct, 1.0 - 5e-7, 0.3, X), 0.0);
    assert!(hedge(Hedge::Seldom, nan, T).is_nan());
    assert_eq!(apply_hedges(&[Hedge::Very, Hedge::Not], 0.25, T), 0.5625); // very(not(x))
}

#[test]
fn tsukamoto_values_are_fuzzylite_6s() {
    let cx = Context { inputs: &[], vars: &|_| f64::NAN, cmp: T };
    let z = |shape: Shape, w: f64| tsukamoto(&t(shape), w, 0.0, 10.0, &cx);
    // Ramp and Sigmoid: the inverse of the membership (height 1).
    for w in [0.1, 0.3, 0.5, 0.7] {
        for shape in [Shape::Ramp { start: 1.0, end: 4.0 }, Shape::Sigmoid { inflection: 2.0, slope: 3.0 }] {
            let x = z(shape.clone(), w);
            assert!((mu(shape.clone(), x) - w).abs() < 1e-12, "{shape:?} at {w}: {x}");
        }
    }
    // A Ramp's value ignores its height (fuzzylite 6.0 scales the degree to [start, end]).
    let high = Term { name: "t".into(), shape: Shape::Ramp { start: 1.0, end: 4.0 }, height: 0.5 };
    assert_eq!(tsukamoto(&high, 0.5, 0.0, 10.0, &cx), 2.5);
    // Sigmoid at w ≈ 1 and ≈ 0: the range's ends.
    assert_eq!(z(Shape::Sigmoid { inflection: 2.0, slope: 3.0 }, 1.0 - 5e-7), 10.0);
    assert_eq!(z(Shape::Sigmoid { inflection: 2.0, slope: -3.0 }, 1e-7), 10.0);
    // SShape below the middle: the inverse of the rising half.
    let s = Shape::SShape { start: 1.0, end: 3.0 };
    assert!((z(s.clone(), 0.3) - (1.0 + (0.5 * 0.3 * 4.0f64).sqrt())).abs() < 1e-15);
    // Concave: (i − e)/μ(w) + 2e − i, with μ the term's own membership at w.
    let c = Shape::Concave { inflection: 1.0, end: 3.0 };
    let want = (1.0 - 3.0) / mu(c.clone(), 0.4) + 2.0 * 3.0 - 1.0;
    assert_eq!(z(c, 0.4), want);
    // Any other term: its membership at the degree.
    assert_eq!(z(Shape::Triangle { a: 0.0, b: 1.0, c: 2.0 }, 0.25), 0.25);
}

const BASE: &str = "Engine: e
InputVariable: p
  range: 0 10
  term: low Triangle 0 0 5
  term: high Triangle 5 10 10
OutputVariable: o
  range: 0 1
  aggregation: {agg}
  defuzzifier: {defuzz}
  default: {default}
  lock-previous: {lock}
  term: a Trapezoid 0 0.1 0.3 0.45
  term: b Rectangle 0.4 0.6
  term: c Triangle 0.5 0.9 1
  term: d Discrete 0 0.2 0.5 0.9 1 0.1
RuleBlock: r
  conjunction: Minimum
  disjunction: Maximum
  implication: {imp}
  activation: General
  rule: if p is low then o is a
  rule: if p is high then o is c
  rule: if p is very low or p is high then o is b with 0.7
  rule: if p is somewhat high then o is d with 0.4
";

fn base(agg: &str, imp: &str, defuzz: &str, default: &str, lock: &str) -> System {
    let text = BASE
        .replace("{agg}", agg)
        .replace("{imp}", imp)
        .replace("{defuzz}", defuzz)
        .replace("{default}", default)
        .replace("{lock}", lock);
    read_fll(&text)
}

fn set_sampling(s: &mut System, kind: IntegralKind, sampling: Sampling) {
    s.outputs[0].defuzzifier = Some(Defuzzifier::Integral { kind, sampling });
}

#[test]
fn exact_integrals_are_the_limit_of_fine_sampling() {
    for agg in ["Maximum", "UnboundedSum", "BoundedSum", "NormalizedSum"] {
        for imp in ["Minimum", "AlgebraicProduct", "BoundedDifference"] {
            let mut s = base(agg, imp, "Centroid", "nan", "false");
            assert!(exact_supported(&s, 0));
            for kind in [IntegralKind::Centroid, IntegralKind::Bisector] {
                for p in [0.5, 2.0, 4.9, 6.3, 8.0, 9.7] {
                    set_sampling(&mut s, kind, Sampling::Exact);
                    let exact = eval(&s, &[p])[0];
                    set_sampling(&mut s, kind, Sampling::Midpoint(200_000));
                    let fine = eval(&s, &[p])[0];
                    // Midpoint error ~ 1/N² for smooth parts, ~ 1/N at jumps (Rectangle).
                    assert!((exact - fine).abs() < 2e-5, "{agg} {imp} {kind:?} p={p}: {exact} vs {fine}");
                }
            }
        }
    }
    let mut s = base("AlgebraicSum", "Minimum", "Centroid", "nan", "false");
    assert!(!exact_supported(&s, 0));
    set_sampling(&mut s, IntegralKind::Centroid, Sampling::Exact);
    let fallback = eval(&s, &[3.0])[0];
    set_sampling(&mut s, IntegralKind::Centroid, Sampling::Midpoint(EXACT_FALLBACK));
    assert_eq!(fallback, eval(&s, &[3.0])[0]);
}

#[test]
fn exact_maxima() {
    let mut s = base("Maximum", "Minimum", "Centroid", "nan", "false");
    // p = 2: low = 0.6 → a clipped at 0.6 on [0.06, 0.36]; very low = 0.36 → b at 0.252.
    set_sampling(&mut s, IntegralKind::SmallestOfMaximum, Sampling::Exact);
    assert!((eval(&s, &[2.0])[0] - 0.06).abs() < 1e-14);
    set_sampling(&mut s, IntegralKind::LargestOfMaximum, Sampling::Exact);
    assert!((eval(&s, &[2.0])[0] - 0.36).abs() < 1e-14);
    set_sampling(&mut s, IntegralKind::MeanOfMaximum, Sampling::Exact);
    assert!((eval(&s, &[2.0])[0] - 0.21).abs() < 1e-14);
    // Nothing fires at NaN: no maximum, NaN, and the output's default (NaN here; 0.25 below).
    assert!(eval(&s, &[f64::NAN])[0].is_nan());
    s.outputs[0].default = 0.25;
    assert_eq!(eval(&s, &[f64::NAN])[0], 0.25);
}

#[test]
fn nothing_fired_gives_the_default_and_lock_previous_the_last_finite_value() {
    let s = base("Maximum", "Minimum", "Centroid 100", "0.123", "true");
    let mut ev = Evaluator::new(&s);
    let v1 = ev.process(&[1.0])[0];
    let v2 = ev.process(&[9.0])[0];
    assert_ne!(v1, v2);
    // NaN: nothing fires; the last finite value is held over any number of such calls (fuzzylite
    // 6.0 and pyfuzzylite 8; C++ master returns the value from two calls back).
    for _ in 0..3 {
        assert_eq!(ev.process(&[f64::NAN])[0], v2);
    }
    let s = base("Maximum", "Minimum", "Centroid 100", "0.123", "false");
    assert_eq!(eval(&s, &[f64::NAN])[0], 0.123);
    // A NaN input with lock-range still passes as NaN; ±inf are clamped.
    let mut s = s;
    s.inputs[0].lock_range = true;
    assert_eq!(eval(&s, &[f64::INFINITY]), eval(&s, &[10.0]));
    assert_eq!(eval(&s, &[f64::NAN])[0], 0.123);
}

#[test]
fn a_rule_fires_above_epsilon_under_tolerant_comparisons_and_above_zero_under_exact_ones() {
    let mut s = base("Maximum", "Minimum", "Centroid 100", "0.5", "false");
    s.blocks[0].rules.truncate(1);
    // p = 5 − 4e-6: μ_low = 8e-7 ≤ 1e-6: fuzzylite's C++ does not fire it (pyfuzzylite 8 does).
    assert_eq!(eval(&s, &[5.0 - 4e-6])[0], 0.5);
    assert_ne!(eval(&s, &[5.0 - 1e-5])[0], 0.5);
    assert_eq!(eval(&s, &[5.0])[0], 0.5);
    s.semantics = Semantics::EXACT;
    s.inputs[0].lock_range = false;
    assert_ne!(eval(&s, &[5.0 - 4e-6])[0], 0.5);
    assert_eq!(eval(&s, &[5.0])[0], 0.5);
}

#[test]
fn maxima_follow_fuzzylite_6() {
    let xs = [0.0, 1.0, 2.0, 3.0];
    // From a running maximum of −1: all zeros give the first / last point, the middle of the first
    // plateau of zeros (the whole range).
    assert_eq!(smallest_of_maximum(&xs, &[0.0; 4], T), 0.0);
    assert_eq!(largest_of_maximum(&xs, &[0.0; 4], T), 3.0);
    assert_eq!(mean_of_maximum(&xs, &[0.0; 4], T), 1.5);
    assert_eq!(smallest_of_maximum(&xs, &[0.5, 1.0, 1.0, 0.0], T), 1.0);
    assert_eq!(largest_of_maximum(&xs, &[1.0, 1.0, 0.5, 0.0], T), 1.0);
    // The first plateau only: two separate maxima give the first.
    assert_eq!(mean_of_maximum(&xs, &[1.0, 0.5, 1.0, 0.0], T), 0.0);
    assert_eq!(mean_of_maximum(&xs, &[0.2, 1.0, 1.0, 0.5], T), 1.5);
    // Within ε counts as the same maximum under tolerant comparisons only.
    assert_eq!(largest_of_maximum(&xs, &[1.0, 1.0 - 5e-7, 0.0, 0.0], T), 1.0);
    assert_eq!(largest_of_maximum(&xs, &[1.0, 1.0 - 5e-7, 0.0, 0.0], X), 0.0);
}

#[test]
fn nan_propagates_under_exact_semantics() {
    let mut s = base("Maximum", "Minimum", "Centroid 100", "0.123", "true");
    s.semantics = Semantics::EXACT;
    let mut ev = Evaluator::new(&s);
    let v = ev.process(&[2.0])[0];
    assert!(v.is_finite());
    // NaN in, NaN out, whatever the default and lock-previous say.
    assert!(ev.process(&[f64::NAN])[0].is_nan());
    assert_eq!(ev.process(&[2.0])[0], v);
}

#[test]
fn activation_methods_choose_rules() {
    let text = BASE.replace("{agg}", "Maximum").replace("{imp}", "Minimum").replace("{default}", "nan");
    let text = text.replace("{defuzz}", "WeightedSum TakagiSugeno").replace("{lock}", "false");
    let mut s = read_fll(&text);
    s.outputs[0].terms = (1..=4)
        .map(|k| Term { name: format!("k{k}"), shape: Shape::Constant { value: f64::from(k) }, height: 1.0 })
        .collect();
    // p = 7: low 0, high 0.4, very low 0, somewhat high √0.4: degrees 0, 0.4, 0.28, 0.253.
    let sum = |act| {
        let mut s = s.clone();
        s.blocks[0].activation = act;
        eval(&s, &[7.0])[0]
    };
    let w = [0.4, 0.28, 0.4f64.sqrt() * 0.4];
    assert!((sum(Activation::General) - (w[0] * 3.0 + w[1] * 2.0 + w[2] * 4.0)).abs() < 1e-15);
    assert!((sum(Activation::First { n: 1, threshold: 0.0 }) - w[0] * 3.0).abs() < 1e-15);
    assert!((sum(Activation::Last { n: 1, threshold: 0.0 }) - w[2] * 4.0).abs() < 1e-15);
    assert!((sum(Activation::Highest { n: 2 }) - (w[0] * 3.0 + w[1] * 2.0)).abs() < 1e-15);
    assert!((sum(Activation::Lowest { n: 1 }) - w[2] * 4.0).abs() < 1e-15);
    let threshold = Activation::Threshold { op: Comparison::Less, value: 0.3 };
    assert!((sum(threshold) - (w[1] * 2.0 + w[2] * 4.0)).abs() < 1e-15);
    let total: f64 = w.iter().sum();
    let prop = (w[0] * 3.0 + w[1] * 2.0 + w[2] * 4.0) / total;
    assert!((sum(Activation::Proportional) - prop).abs() < 1e-14);
}

#[test]
fn disabled_output_keeps_its_value_and_function_terms_read_crisp_outputs() {
    let mut s = base("Maximum", "Minimum", "Centroid 100", "nan", "false");
    s.outputs[0].enabled = false;
    assert!(eval(&s, &[2.0])[0].is_nan());
    let s = base("Maximum", "Minimum", "Centroid 100", "nan", "false");
    let mut ev = Evaluator::new(&s);
    let out = ev.process(&[2.0]);
    assert_eq!(ev.var_value(VarRef::Output(0)), out[0]);
    ev.restart();
    assert!(ev.outputs()[0].is_nan() && ev.inputs()[0].is_nan());
}

#[test]
fn no_panic_on_odd_inputs_and_degenerate_systems() {
    let s = base("Maximum", "Minimum", "Bisector 10", "nan", "true");
    let mut ev = Evaluator::new(&s);
    for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1e308, 1e308, 0.0, 5.0] {
        ev.process(&[x]);
        ev.process(&[]);
        ev.process(&[x, x, x]);
    }
    let mut s = s;
    for sampling in [Sampling::Exact, Sampling::Midpoint(1), Sampling::Endpoints(1), Sampling::Endpoints(0)] {
        for kind in [
            IntegralKind::Centroid,
            IntegralKind::Bisector,
            IntegralKind::SmallestOfMaximum,
            IntegralKind::MeanOfMaximum,
            IntegralKind::LargestOfMaximum,
        ] {
            set_sampling(&mut s, kind, sampling);
            s.outputs[0].hi = s.outputs[0].lo;
            eval(&s, &[2.0]);
            s.outputs[0].hi = f64::INFINITY;
            assert!(eval(&s, &[2.0])[0].is_nan());
            s.outputs[0].hi = 1.0;
            eval(&s, &[2.0]);
        }
    }
}
