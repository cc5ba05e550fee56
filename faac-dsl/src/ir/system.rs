//! General fuzzy inference systems: Mamdani, Takagi–Sugeno, Tsukamoto and hybrid engines with
//! any number of inputs, outputs, terms, rule blocks and rules, in the vocabulary of fuzzylite
//! and MATLAB's Fuzzy Logic Toolbox. Every map of a `.fz` file, every FLL and every FIS file is
//! one [`System`].
//!
//! A system declares its [`Semantics`]: whether comparisons are exact or fuzzylite's tolerant
//! ones, and what a NaN input does. Everything else about what it computes is fixed by its data
//! (`crate::eval` is the specification). Integral defuzzifiers carry their sampling
//! ([`Sampling`]), so that fuzzylite's midpoint rule, MATLAB's `linspace` points and the exact
//! integral are all expressible.
//!
//! Invariants of a [`System`] (the front ends check them; consumers rely on them):
//! - every index ([`VarRef`], [`TermId`]) is in range;
//! - names are unique among the inputs and outputs together, and among one variable's terms;
//! - every number that parameterises a term is finite unless the term's docs allow infinities;
//! - a rule's conclusions name outputs only, and each rule has at least one conclusion;
//! - every rule weight is finite and non-negative, every activation parameter and sample count
//!   within its documented limit ([`crate::ir::limits`]);
//! - the system has at least one output.

use super::formula;

/// Index of a term in its variable's `terms`.
pub type TermId = usize;

/// A whole engine: fuzzylite's `Engine`, MATLAB's FIS.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    /// Engine name (`Engine:` in FLL, `Name=` in FIS, the map's name in `.fz`).
    pub name: String,
    /// Input variables, in declaration order (the order of `Linear` coefficients).
    pub inputs: Vec<Input>,
    /// Output variables, in declaration order (the order in which they are defuzzified).
    pub outputs: Vec<Output>,
    /// Rule blocks, in file order; they share the outputs' fuzzy sets.
    pub blocks: Vec<RuleBlock>,
    /// How comparisons and NaN inputs behave.
    pub semantics: Semantics,
}

/// The two choices on which fuzzy tools silently differ, declared by every system.
///
/// - [`Semantics::EXACT`]: exact comparisons, NaN propagates. FAAC-form maps of `.fz` files.
/// - [`Semantics::FUZZYLITE`]: fuzzylite's tolerant comparisons (`a ≈ b` within 1e-6; a rule
///   fires only above 1e-6), and a NaN input flows through the memberships as fuzzylite's C++
///   does (NaN memberships, rules reading them never fire, the output falls to its default).
///   FLL imports and general `.fz` maps.
/// - [`Semantics::MATLAB`]: FIS imports. MATLAB compares exactly; it does not document what a
///   NaN input does (its `min`/`max` skip NaN operands, so the answer depends on the
///   membership functions), and NaN is chosen to propagate: a NaN input gives NaN outputs
///   rather than a plausible number. Its data equal [`Semantics::EXACT`]'s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Semantics {
    /// Exact or tolerant comparisons.
    pub comparisons: Comparisons,
    /// What a NaN input does.
    pub nan: NanInputs,
}

/// How memberships, degrees and formulas compare.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Comparisons {
    /// `<`, `==`, … as written; a rule fires when its degree is `> 0`.
    Exact,
    /// fuzzylite's: `a ≈ b` iff equal, within 1e-6 or both NaN; `≺ ≼ ≻ ≽` derived from it; a
    /// rule fires when its degree is `≻ 0`.
    Tolerant,
}

/// What a NaN input does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NanInputs {
    /// A NaN in any enabled input makes every output NaN (no default, no lock-previous).
    Propagate,
    /// fuzzylite's flow: the NaN reaches the memberships, NaN degrees never fire, and an output
    /// that receives nothing takes its lock-previous value or its default.
    Default,
}

impl Semantics {
    /// Exact comparisons, NaN propagates.
    pub const EXACT: Semantics = Semantics { comparisons: Comparisons::Exact, nan: NanInputs::Propagate };
    /// fuzzylite's tolerant comparisons, NaN to the default.
    pub const FUZZYLITE: Semantics =
        Semantics { comparisons: Comparisons::Tolerant, nan: NanInputs::Default };
    /// MATLAB's exact comparisons; NaN propagates (a documented choice, see the type's docs).
    pub const MATLAB: Semantics = Semantics::EXACT;
    /// The names a `.fz` file and `--semantics` accept, with their semantics.
    pub const NAMED: [(&'static str, Semantics); 3] =
        [("exact", Semantics::EXACT), ("fuzzylite", Semantics::FUZZYLITE), ("matlab", Semantics::MATLAB)];

    /// The semantics named `name` (`exact`, `fuzzylite`, `matlab`).
    pub fn named(name: &str) -> Option<Semantics> {
        Semantics::NAMED.iter().find(|(n, _)| *n == name).map(|&(_, s)| s)
    }

    /// The first name of these semantics in [`Semantics::NAMED`] (`exact` for MATLAB's, which
    /// has the same data).
    pub fn name(self) -> &'static str {
        Semantics::NAMED.iter().find(|(_, s)| *s == self).map_or("custom", |&(n, _)| n)
    }
}

impl std::fmt::Display for Semantics {
    /// `exact (exact comparisons, NaN propagates)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let cmp = match self.comparisons {
            Comparisons::Exact => "exact comparisons",
            Comparisons::Tolerant => "comparisons within 1e-6",
        };
        let nan = match self.nan {
            NanInputs::Propagate => "NaN propagates",
            NanInputs::Default => "NaN to the default",
        };
        write!(f, "{} ({cmp}, {nan})", self.name())
    }
}

/// An input variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// Name.
    pub name: String,
    /// Lower end of the range (may be `-inf` in FLL).
    pub lo: f64,
    /// Upper end of the range (may be `+inf` in FLL).
    pub hi: f64,
    /// A disabled input makes every proposition on it 0.
    pub enabled: bool,
    /// Clamp the value into `[lo, hi]` when it is set (fuzzylite's `lock-range`; `.fz`'s
    /// `outside clamp`). NaN passes through.
    pub lock_range: bool,
    /// Terms, in declaration order.
    pub terms: Vec<Term>,
}

/// An output variable with its per-output inference settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// Name.
    pub name: String,
    /// Lower end of the range; integral defuzzifiers need it finite.
    pub lo: f64,
    /// Upper end of the range; integral defuzzifiers need it finite.
    pub hi: f64,
    /// A disabled output receives nothing and keeps its value.
    pub enabled: bool,
    /// Clamp the crisp value into `[lo, hi]` (NaN is not clamped).
    pub lock_range: bool,
    /// When the defuzzified value is NaN, use the previous value instead (fuzzylite semantics).
    pub lock_previous: bool,
    /// The value when the defuzzifier gives NaN (nothing fired); NaN if none.
    pub default: f64,
    /// Aggregation S-norm of the activated terms; `None` = fuzzylite's `none` (plain sum in the
    /// weighted defuzzifiers; an error for integral ones once something fired).
    pub aggregation: Option<SNorm>,
    /// The defuzzifier; `None` = fuzzylite's `none` (the output stays NaN / default).
    pub defuzzifier: Option<Defuzzifier>,
    /// Terms, in declaration order.
    pub terms: Vec<Term>,
}

/// A linguistic term: a name and a shape.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// Name.
    pub name: String,
    /// The shape and its parameters.
    pub shape: Shape,
    /// Height: multiplies every shaped term and `Discrete` (default 1). Ignored by `Constant`,
    /// `Linear` and `Function`.
    pub height: f64,
}

/// A membership function (or, for Takagi–Sugeno outputs, a consequent function). Parameter
/// names and orders are fuzzylite's (FLL order); the FIS reader reorders MATLAB's.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// `Triangle a b c`; `a ≤ b ≤ c`; `a = -inf` / `c = +inf` allowed.
    Triangle { a: f64, b: f64, c: f64 },
    /// `Trapezoid a b c d`; `a ≤ b ≤ c ≤ d`; infinite ends allowed.
    Trapezoid { a: f64, b: f64, c: f64, d: f64 },
    /// `Rectangle start end`: 1 on `[start, end]`.
    Rectangle { start: f64, end: f64 },
    /// `Gaussian mean sd`.
    Gaussian { mean: f64, sd: f64 },
    /// `GaussianProduct mean_a sd_a mean_b sd_b` (MATLAB `gauss2mf`).
    GaussianProduct { mean_a: f64, sd_a: f64, mean_b: f64, sd_b: f64 },
    /// `Bell center width slope` (MATLAB `gbellmf`).
    Bell { center: f64, width: f64, slope: f64 },
    /// `Sigmoid inflection slope` (MATLAB `sigmf`).
    Sigmoid { inflection: f64, slope: f64 },
    /// `SigmoidDifference left rising falling right`: |σ(rising, left) − σ(falling, right)|.
    SigmoidDifference { left: f64, rising: f64, falling: f64, right: f64 },
    /// `SigmoidProduct left rising falling right`.
    SigmoidProduct { left: f64, rising: f64, falling: f64, right: f64 },
    /// `ZShape start end`.
    ZShape { start: f64, end: f64 },
    /// `SShape start end`.
    SShape { start: f64, end: f64 },
    /// `PiShape bottom_left top_left top_right bottom_right`.
    PiShape { bottom_left: f64, top_left: f64, top_right: f64, bottom_right: f64 },
    /// `Ramp start end` (rising if `start < end`, falling otherwise).
    Ramp { start: f64, end: f64 },
    /// `Cosine center width`.
    Cosine { center: f64, width: f64 },
    /// `Spike center width`.
    Spike { center: f64, width: f64 },
    /// `Concave inflection end`.
    Concave { inflection: f64, end: f64 },
    /// `Binary start direction`.
    Binary { start: f64, direction: f64 },
    /// `SemiEllipse start end` (fuzzylite 7).
    SemiEllipse { start: f64, end: f64 },
    /// `Arc start end` (fuzzylite 7).
    Arc { start: f64, end: f64 },
    /// `Discrete x1 y1 … xn yn`: piecewise-linear through the points, flat beyond the ends;
    /// `x` ascending, at least one point.
    Discrete { points: Vec<(f64, f64)> },
    /// `Constant v` (Takagi–Sugeno).
    Constant { value: f64 },
    /// `Linear c1 … cn [c0]` over the system's inputs in declaration order (Takagi–Sugeno):
    /// coefficients exactly as written; see fuzzylite's rule for missing and extra ones.
    Linear { coefficients: Vec<f64> },
    /// `Function <formula>` in `x` and the variables' names.
    Function { formula: formula::Formula },
}

/// The conjunction / implication families (t-norms).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TNorm {
    /// min(a, b).
    Minimum,
    /// a·b.
    AlgebraicProduct,
    /// max(0, a + b − 1).
    BoundedDifference,
    /// max(a, b) ≈ 1 ? min(a, b) : 0.
    DrasticProduct,
    /// ab / (2 − (a + b − ab)).
    EinsteinProduct,
    /// a + b ≈ 0 ? 0 : ab / (a + b − ab).
    HamacherProduct,
    /// a + b ≻ 1 ? min(a, b) : 0.
    NilpotentMinimum,
}

/// The disjunction / aggregation families (s-norms).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SNorm {
    /// max(a, b).
    Maximum,
    /// a + b − ab.
    AlgebraicSum,
    /// min(1, a + b).
    BoundedSum,
    /// min(a, b) ≈ 0 ? max(a, b) : 1.
    DrasticSum,
    /// (a + b) / (1 + ab).
    EinsteinSum,
    /// ab ≈ 1 ? 1 : (a + b − 2ab) / (1 − ab).
    HamacherSum,
    /// a + b ≺ 1 ? max(a, b) : 1.
    NilpotentMaximum,
    /// (a + b) / max(1, a + b).
    NormalizedSum,
    /// a + b.
    UnboundedSum,
}

/// A linguistic hedge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Hedge {
    /// 1 − x.
    Not,
    /// x².
    Very,
    /// √x.
    Somewhat,
    /// x ≼ 0.5 ? 2x² : 1 − 2(1 − x)².
    Extremely,
    /// x ≼ 0.5 ? √(x/2) : 1 − √((1 − x)/2).
    Seldom,
}

/// A variable of the system, as read by a proposition or a formula.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VarRef {
    /// `inputs[i]`.
    Input(usize),
    /// `outputs[i]` (chaining: its fuzzy degree so far in rules, its crisp value in formulas).
    Output(usize),
}

/// `VAR is HEDGE* TERM` or `VAR is HEDGE* any`.
#[derive(Debug, Clone, PartialEq)]
pub struct Proposition {
    /// The variable.
    pub var: VarRef,
    /// Hedges as written, left to right; applied right to left (the one next to the term first).
    pub hedges: Vec<Hedge>,
    /// The term; `None` for `any`.
    pub term: Option<TermId>,
}

/// A rule's antecedent: propositions combined with `and` / `or` (parentheses are the tree).
#[derive(Debug, Clone, PartialEq)]
pub enum Antecedent {
    /// One proposition.
    Prop(Proposition),
    /// Conjunction (the block's `conjunction` t-norm).
    And(Box<Antecedent>, Box<Antecedent>),
    /// Disjunction (the block's `disjunction` s-norm).
    Or(Box<Antecedent>, Box<Antecedent>),
}

/// `OUTPUT is HEDGE* TERM` in a consequent.
#[derive(Debug, Clone, PartialEq)]
pub struct Conclusion {
    /// Index into `outputs`.
    pub output: usize,
    /// Hedges as written, applied right to left to the activation degree.
    pub hedges: Vec<Hedge>,
    /// The output's term.
    pub term: TermId,
}

/// `if ANTECEDENT then CONCLUSION (and CONCLUSION)* [with WEIGHT]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// The antecedent.
    pub antecedent: Antecedent,
    /// At least one conclusion.
    pub conclusions: Vec<Conclusion>,
    /// Weight (default 1; never clamped).
    pub weight: f64,
}

/// How a rule block chooses which rules to trigger.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Activation {
    /// Every rule, in order (the default).
    General,
    /// The first `n` rules (in order) whose degree is ≽ `threshold`.
    First { n: u32, threshold: f64 },
    /// The last `n` rules whose degree is ≽ `threshold`.
    Last { n: u32, threshold: f64 },
    /// The `n` rules with the highest degrees.
    Highest { n: u32 },
    /// The `n` rules with the lowest positive degrees.
    Lowest { n: u32 },
    /// Degrees normalised to sum 1.
    Proportional,
    /// Rules whose degree compares to `value` by `op`.
    Threshold { op: Comparison, value: f64 },
}

/// The comparison of [`Activation::Threshold`] (evaluated with fuzzylite's ε).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Comparison {
    /// `<`
    Less,
    /// `<=`
    LessOrEqual,
    /// `==`
    Equal,
    /// `!=`
    NotEqual,
    /// `>=`
    GreaterOrEqual,
    /// `>`
    Greater,
}

/// A rule block: operators, activation and rules.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleBlock {
    /// Name (may be empty).
    pub name: String,
    /// A disabled block triggers nothing.
    pub enabled: bool,
    /// `and`; `None` = not declared (a rule using `and` is then rejected by the front ends).
    pub conjunction: Option<TNorm>,
    /// `or`; `None` = not declared.
    pub disjunction: Option<SNorm>,
    /// Mamdani implication; `None` for Takagi–Sugeno / Tsukamoto blocks.
    pub implication: Option<TNorm>,
    /// How rules are chosen.
    pub activation: Activation,
    /// Rules, in order.
    pub rules: Vec<Rule>,
}

/// How an integral defuzzifier samples the output range `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    /// fuzzylite: `n` midpoints `lo + (i + ½)(hi − lo)/n`, i = 0..n (n ≥ 1).
    Midpoint(u32),
    /// MATLAB: `n` points `linspace(lo, hi, n)`, both ends included (n ≥ 2).
    Endpoints(u32),
    /// The exact integral; only where every term the output can take is piecewise linear and
    /// the operators keep it so (see the evaluator's docs). Centroid and bisector only.
    Exact,
}

/// The integral defuzzifiers (Mamdani).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntegralKind {
    /// Centre of gravity.
    Centroid,
    /// The point that halves the area.
    Bisector,
    /// Smallest of maximum.
    SmallestOfMaximum,
    /// Mean of maximum.
    MeanOfMaximum,
    /// Largest of maximum.
    LargestOfMaximum,
}

/// The weighted defuzzifiers (Takagi–Sugeno, Tsukamoto).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WeightedKind {
    /// Σ w z / Σ w.
    Average,
    /// Σ w z.
    Sum,
}

/// Which kind of consequent a weighted defuzzifier expects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WeightedMode {
    /// Decided from the fired terms' types (fuzzylite's `Automatic`).
    Automatic,
    /// Constant / Linear / Function consequents: z = the term's value.
    TakagiSugeno,
    /// Monotonic consequents: z = the term's inverse at the degree.
    Tsukamoto,
}

/// An output's defuzzifier.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Defuzzifier {
    /// Centroid, bisector, SOM, MOM, LOM over a sampling of the range.
    Integral { kind: IntegralKind, sampling: Sampling },
    /// Weighted average or sum.
    Weighted { kind: WeightedKind, mode: WeightedMode },
}

impl System {
    /// Index of the input named `name`.
    pub fn input(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|v| v.name == name)
    }

    /// Index of the output named `name`.
    pub fn output(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|v| v.name == name)
    }

    /// The variable named `name`, input or output.
    pub fn var(&self, name: &str) -> Option<VarRef> {
        self.input(name).map(VarRef::Input).or_else(|| self.output(name).map(VarRef::Output))
    }

    /// The name of a variable.
    pub fn var_name(&self, v: VarRef) -> &str {
        match v {
            VarRef::Input(i) => &self.inputs[i].name,
            VarRef::Output(i) => &self.outputs[i].name,
        }
    }

    /// The terms of a variable.
    pub fn var_terms(&self, v: VarRef) -> &[Term] {
        match v {
            VarRef::Input(i) => &self.inputs[i].terms,
            VarRef::Output(i) => &self.outputs[i].terms,
        }
    }
}

impl System {
    /// Replaces the sampling of every integral defuzzifier (weighted ones are left as they are):
    /// the `--defuzz` / `defuzz = "..."` overrides.
    pub fn set_sampling(&mut self, sampling: Sampling) {
        for o in &mut self.outputs {
            if let Some(Defuzzifier::Integral { sampling: s, .. }) = &mut o.defuzzifier {
                *s = sampling;
            }
        }
    }
}

impl Default for Input {
    /// fuzzylite's defaults: range `[-inf, inf]`, enabled, no lock-range, no terms, empty name.
    fn default() -> Self {
        Input {
            name: String::new(),
            lo: f64::NEG_INFINITY,
            hi: f64::INFINITY,
            enabled: true,
            lock_range: false,
            terms: Vec::new(),
        }
    }
}

impl Default for Output {
    /// fuzzylite's defaults: range `[-inf, inf]`, enabled, no locks, default NaN, no
    /// aggregation, no defuzzifier, no terms, empty name.
    fn default() -> Self {
        Output {
            name: String::new(),
            lo: f64::NEG_INFINITY,
            hi: f64::INFINITY,
            enabled: true,
            lock_range: false,
            lock_previous: false,
            default: f64::NAN,
            aggregation: None,
            defuzzifier: None,
            terms: Vec::new(),
        }
    }
}

impl Default for RuleBlock {
    /// fuzzylite's defaults: enabled, no operators, `General` activation, no rules.
    fn default() -> Self {
        RuleBlock {
            name: String::new(),
            enabled: true,
            conjunction: None,
            disjunction: None,
            implication: None,
            activation: Activation::General,
            rules: Vec::new(),
        }
    }
}
