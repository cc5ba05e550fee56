//! The evaluator under fuzzylite semantics against fuzzylite's C++ (Debian's package, 6.0), at
//! each construct where pyfuzzylite 8 (which recorded the datasets of fuzzylite's example
//! engines) and the C++ disagree. Seven example engines miss their datasets for one of these
//! three reasons, and the C++ tool misses them by the same amounts (docs/import.md, "pyfuzzylite
//! and fuzzylite's C++"); each test names the engines it stands for.
//!
//! Every engine is a small FLL file of ours in `tests/fixtures/fuzzylite_cpp/` with its input
//! rows; `<name>.cpp.fld` is what the C++ tool printed for them (17 decimals), made offline by
//! `tests/scripts/gen_cpp_regressions.py`. The engines are read by the real FLL reader and run
//! in order on one evaluator, as the tool runs a table.

use faac_dsl::diag::render;
use faac_dsl::eval::Evaluator;
use faac_dsl::front::fll;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/fuzzylite_cpp");

/// The bound of issue 20 item 2: within 1e-9 of each output's range.
const TOL: f64 = 1e-9;

fn table(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines.next().expect("a header").split_whitespace().map(String::from).collect();
    let rows = lines
        .map(|l| {
            l.split_whitespace().map(|v| v.parse().unwrap_or_else(|_| panic!("not a number: {v}"))).collect()
        })
        .collect();
    (header, rows)
}

/// Runs `<name>.fll` on the rows of `<name>.in.fld`, in order on one evaluator, and asserts that
/// every output is within [`TOL`] of its range of `<name>.cpp.fld` (NaN where the C++ tool
/// printed `nan`).
fn check(name: &str) {
    let read = |ext: &str| {
        std::fs::read_to_string(format!("{DIR}/{name}.{ext}"))
            .unwrap_or_else(|e| panic!("{name}.{ext}: {e} (run tests/scripts/gen_cpp_regressions.py)"))
    };
    let text = read("fll");
    let system = fll::read(&text).unwrap_or_else(|e| panic!("{}", render(name, &text, &e)));
    let (_, inputs) = table(&read("in.fld"));
    let (header, cpp) = table(&read("cpp.fld"));
    let n_in = system.inputs.len();
    assert_eq!(header.len(), n_in + system.outputs.len(), "{name}: columns");
    assert_eq!(inputs.len(), cpp.len(), "{name}: rows");
    assert!(inputs.len() >= 8, "{name}: too few rows to mean anything");
    let mut ev = Evaluator::new(&system);
    let mut bad = Vec::new();
    for (row, want) in inputs.iter().zip(&cpp) {
        let got = ev.process(row);
        for (o, out) in system.outputs.iter().enumerate() {
            let (ours, theirs) = (got[o], want[n_in + o]);
            let same = (ours.is_nan() && theirs.is_nan()) || (ours - theirs).abs() <= TOL * (out.hi - out.lo);
            if !same {
                bad.push(format!("{name}: {} at {row:?}: ours {ours}, C++ {theirs}", out.name));
            }
        }
    }
    assert!(bad.is_empty(), "{} mismatches:\n{}", bad.len(), bad.join("\n"));
}

/// A rule fires only if its degree is `≻ 0`, i.e. above 1e-6 (C++ `Op::isGt(degree, 0)`;
/// pyfuzzylite fires on any degree `> 0`): the cause for MATLAB's tank, tanksg, tipper1,
/// invkine1 and invkine2, whose datasets include the tiny degrees of far Gaussian or Bell tails
/// (1.2e-6 to 1e-3 of the range). Two Gaussian terms (σ = 0.15) give the far rule degrees from
/// 2e-22 to 1 across the rows, both sides of 1e-6 (x ≈ 0.21 and 0.79), for a Takagi–Sugeno and
/// a Mamdani output. With `d > 0` as the test, 16 values here differ from the C++ tool's.
#[test]
fn firing_needs_a_degree_above_epsilon() {
    check("firing_threshold");
}

/// Smallest, Largest and Mean of Maximum and Bisector as fuzzylite 6.0 computes them: the
/// maximum found with tolerant comparisons, MeanOfMaximum the midpoint of the first plateau of
/// the maximum (pyfuzzylite: the mean of every maximal point, wherever it lies), Bisector by
/// sweeping from both ends. The cause for laundry (0.2 of the range), whose MeanOfMaximum
/// outputs have two separate plateaus at the maximum. Rows put two equal clipped peaks, far
/// apart, within and just beyond 1e-6 of each other, and fire nothing (NaN, the default).
#[test]
fn maxima_and_bisector_follow_fuzzylite_6() {
    check("maxima");
}

/// fuzzylite 6.0's Tsukamoto inverses (Ramp, Sigmoid, SShape, ZShape, Concave), with one entry
/// per triggered rule and no grouping: Sigmoid gives the range end at a degree ≈ 1 (pyfuzzylite:
/// `inf` or NaN), SShape/ZShape take the root whose membership is nearer the degree, Concave
/// inverts through its membership. The cause for tsukamoto, whose dataset holds `inf` where the
/// C++ tool gives a range end.
#[test]
fn tsukamoto_inverses_follow_fuzzylite_6() {
    check("tsukamoto_inverses");
}

/// The sampled defuzzifiers compute the aggregate entry by entry over all points
/// ([`Evaluator::aggregate_at`], for speed); it must equal [`Evaluator::aggregate`] point by
/// point, bit for bit, for every shape it handles on its own (Triangle, Trapezoid, Gaussian) and
/// one it hands back to `membership` (Bell), with NaN and infinite points too.
#[test]
fn aggregate_at_is_aggregate_bit_for_bit() {
    let text = "Engine: shapes
InputVariable: x
  range: 0 1
  term: lo Triangle 0 0 1
  term: hi Triangle 0 1 1
OutputVariable: y
  range: 0 10
  aggregation: AlgebraicSum
  defuzzifier: Centroid 200
  default: nan
  term: t Triangle 1 3 5
  term: z Trapezoid 2 4 6 8 0.8
  term: g Gaussian 6 1.5
  term: b Bell 8 1 2
RuleBlock:
  conjunction: none
  disjunction: none
  implication: AlgebraicProduct
  activation: General
  rule: if x is lo then y is t
  rule: if x is hi then y is z
  rule: if x is lo then y is g
  rule: if x is hi then y is b
";
    let system = fll::read(text).unwrap_or_else(|e| panic!("{}", render("shapes", text, &e)));
    let mut xs: Vec<f64> = (0..=2000).map(|i| -1.0 + f64::from(i) * 0.006).collect();
    xs.extend([3.0 - 5e-7, 3.0 + 5e-7, 8.0 - 2e-6, f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
    let mut ev = Evaluator::new(&system);
    let mut compared = 0;
    for x in [0.0, 0.2, 0.5, 0.7, 1.0] {
        ev.process(&[x]);
        assert!(!ev.fuzzy_set(0).is_empty());
        let all = ev.aggregate_at(0, &xs).expect("an aggregate");
        for (&p, &a) in xs.iter().zip(&all) {
            let one = ev.aggregate(0, p).expect("an aggregate");
            assert!(one.to_bits() == a.to_bits(), "at x = {x}, point {p}: {one} one by one, {a} over all");
            compared += 1;
        }
    }
    assert_eq!(compared, 5 * xs.len());
}
