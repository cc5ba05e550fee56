//! The findings of lowering as data: a [`LowerError`] carries the names, spans and numbers of one
//! finding, and its conversion into a [`Diagnostic`] (the `From` impls below) is the one place
//! that words them: code, message, label, hint and secondary labels.
//!
//! Field conventions: `span` is the primary span (the offending text); other spans are secondary
//! labels; names are as written in the source; numbers are SI unless a variant says otherwise.

use crate::diag::Diagnostic;
use crate::front::fz::ast::{Slot, Span};
use crate::front::fz::units::{self, UnitError};
use crate::ir::schema::{Dim, Domain, Kind};
use crate::ir::Role;

use super::MAX_DERIVATION_DEPTH;
use super::{slot_name, slot_signature};
use crate::ir::limits::MAX_SAMPLES;

/// One finding of lowering; every one is an error except the warnings
/// [`TableError::Jump`] and [`CheckError::RuleNeverFires`].
#[derive(Debug, Clone, PartialEq)]
pub(super) enum LowerError {
    /// Something declared or written a second time: `second` is the primary span.
    Duplicate { what: Duplicated, first: Span, second: Span },
    /// A name that matches none of the `known` names of its kind (listed in declaration order).
    Unknown { what: NameKind, name: String, span: Span, known: Vec<String> },
    /// The file has no `scale`.
    MissingScale,
    /// The scale lists fewer than two distinct terms.
    ScaleTooSmall { span: Span },
    /// A map names the variable `name` where a variable of the role `want` belongs.
    WrongRole { name: String, want: Role, span: Span, declared: Span },
    /// Maps or variants that derive from each other: `names` go round the cycle, the first one
    /// repeated at the end; `span` is the reference that closes it.
    DeriveCycle { kind: Derived, names: Vec<String>, span: Span },
    /// A derivation chain longer than [`MAX_DERIVATION_DEPTH`], reported at `name`.
    DeriveTooDeep { kind: Derived, name: String, span: Span },
    /// A unit expression that does not evaluate.
    Unit(UnitError),
    /// A quantity whose unit has the dimension `found` instead of `want`.
    UnitMismatch { of: Quantity, want: Dim, found: Dim, span: Span },
    /// A number, a universe or the terms of a variable out of what they may be.
    Value(ValueError),
    /// A parameter value or a fixed value out of what it may be.
    Param(ParamError),
    /// A fault in a map's signature, settings or rule overrides.
    Map(MapError),
    /// A fault in a rule table, or a warning about its cells.
    Table(TableError),
    /// A finding of the checks that need every map.
    Check(CheckError),
    /// A fault of a variant: a map in a slot that does not fit, a missing parameter.
    Variant(VariantError),
    /// Parameters of a variant that contradict each other (the cross checks).
    Cross(CrossError),
    /// A fault in a general variable's terms or a general map.
    Fuzzy(FuzzyError),
    /// A fault of an open choice (`NAME = VALUE choice [lo, hi]`).
    Choice(ChoiceError),
}

/// Which end of a choice's range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum End {
    /// `lo`.
    Lower,
    /// `hi`.
    Upper,
}

impl End {
    /// `lower` or `upper`.
    fn word(self) -> &'static str {
        match self {
            End::Lower => "lower",
            End::Upper => "upper",
        }
    }
}

/// Faults of an open choice; `lo`, `hi` and `value` are the numbers as written, `unit` the
/// value's unit as written (empty if none).
#[derive(Debug, Clone, PartialEq)]
pub(super) enum ChoiceError {
    /// A choice on a parameter that takes a range (`[2, 10] kg choice [...]`).
    OnRange { param: String, span: Span },
    /// A choice after a variant's `set` or `fixed` (`keyword`).
    InVariant { keyword: &'static str, span: Span },
    /// A unit written after the `]` of a choice.
    Unit { param: String, unit: String, span: Span },
    /// lo >= hi (in SI units).
    Order { param: String, lo: String, hi: String, unit: String, span: Span },
    /// The value outside its choice's range.
    ValueOutside {
        param: String,
        value: String,
        lo: String,
        hi: String,
        unit: String,
        span: Span,
        value_span: Span,
    },
    /// `log` spacing asked for a range with lo <= 0.
    LogNonPositive { param: String, lo: String, unit: String, span: Span },
    /// A cross check of a variant that fails with the choice `param` set to one end (`text`, as
    /// written) of its range, the others at their values; `span` is that end.
    CrossCheck { param: String, end: End, text: String, inner: Box<CrossError>, span: Span },
}

/// Faults of the general language: terms of any shape, maps with any number of inputs and
/// outputs, rule lines, operators, activations and defuzzifiers.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum FuzzyError {
    /// A term constructor that is not one of the shapes (`known` lists them).
    UnknownShape { name: String, span: Span, known: Vec<String> },
    /// A constructor with the wrong number or kind of arguments; `form` is the expected form.
    Arity { shape: &'static str, found: String, form: &'static str, span: Span },
    /// A parameter out of what its shape allows: `why` says what, `form` is the expected form.
    BadParameter { shape: &'static str, why: String, form: &'static str, span: Span },
    /// A term named like a hedge or `any`, which a rule could not name.
    ReservedTermName { term: String, span: Span },
    /// A `function("...")` formula that does not parse (or, in a map, names something that is
    /// not one of `vars`, the map's variables); `span` is the offending text inside the string.
    BadFormula { error: crate::front::formula::FormulaError, span: Span, vars: Vec<String> },
    /// An operator, activation, defuzzifier or weighted mode name that is not one of `known`;
    /// `what` says which kind.
    UnknownName { what: &'static str, name: String, span: Span, known: Vec<String> },
    /// A variable named in a rule, table or per-variable settings that is not in the map's
    /// signature (`vars` lists the map's variables).
    NotInSignature { variable: String, map: String, vars: Vec<String>, span: Span },
    /// A term that the variable does not have (`known` lists its terms).
    UnknownTerm { term: String, variable: String, known: Vec<String>, span: Span },
    /// A rule's conclusion on a variable that is not an output of the map.
    ConclusionNotOutput { variable: String, outputs: Vec<String>, span: Span },
    /// A `with` weight outside [0, 1].
    WeightOutOfRange { text: String, span: Span },
    /// A value one of the checks every reader shares refused (`analysis::checks`).
    Refused { refusal: crate::analysis::checks::Refusal, span: Span },
    /// `and`/`or` in a rule, or an integral output, without the operator it needs declared
    /// (`none`): `key` is the setting to write.
    MissingOperator { key: &'static str, why: String, span: Span },
    /// `exact` on an output whose terms or operators do not keep the aggregate piecewise linear.
    ExactNotSupported { output: String, why: String, span: Span },
    /// An integral defuzzifier on an output with Takagi–Sugeno terms.
    IntegralOnFunctions { output: String, term: String, span: Span },
    /// A weighted defuzzifier on an output whose terms do not fit it.
    WeightedTerms { output: String, why: String, span: Span },
    /// An integral defuzzifier on an output with an infinite range.
    InfiniteRange { output: String, span: Span },
    /// An output with an integral defuzzifier whose range is one point (`[lo, lo]`).
    EmptyRange { output: String, span: Span },
    /// A setting that does not belong where it is written (`hint` says where it does).
    MisplacedSetting { key: String, hint: &'static str, span: Span },
    /// The two axes of a matrix in a map that is not two-input, one-output.
    MatrixShape { map: String, span: Span },
    /// A map derived from a general map.
    DeriveFromGeneral { map: String, base: String, span: Span },
    /// A controller slot naming a map that is not a FAAC-form map.
    SlotNotFaac { map: String, why: String, span: Span },
    /// A general map without any rule.
    NoRules { map: String, span: Span },
    /// The same rule block name twice in a map.
    DuplicateBlock { name: String, first: Span, span: Span },
}

/// What a [`LowerError::Duplicate`] repeats.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Duplicated {
    /// The `scale` declaration.
    Scale,
    /// A term listed twice in the scale.
    ScaleTerm { term: String },
    /// A name taken by two declarations of one kind.
    Declaration { kind: Declared, name: String },
    /// A term given two triangles in one variable.
    Triangle { term: String, variable: String },
    /// A second rule table in one map.
    RuleTable { map: String },
    /// A cell overridden by two `rule` lines of one derived map.
    RuleOverride,
    /// A setting (`and`, `defuzzify`, `outside`, ...) written twice in one map.
    MapSetting { key: &'static str, map: String },
    /// A term twice on one axis of a rule table (`scale` is listed in the hint).
    AxisTerm { axis: Axis, term: String, scale: Vec<String> },
    /// A parameter defined twice in one block.
    BlockEntry { param: String, block: String },
    /// A statement (`use`, a slot, a switch, `fixed NAME`, `set NAME`) twice in one variant; `key`
    /// is the statement's key (`use`, `mafm`, `fixed r_md`, ...).
    VariantStatement { key: String, variant: String },
    /// A block named twice in one `use`.
    UsedBlock { block: String },
    /// A parameter defined in two of the blocks a variant uses (in the order of the `use`);
    /// `used` is the `use` statement, or the variant's name if it inherits its blocks.
    ParamInUsedBlocks { param: String, blocks: [String; 2], used: Span },
}

/// The kinds of declaration whose names must be distinct.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Declared {
    /// `input` or `output`.
    Variable,
    /// `map`.
    Map,
    /// `params`.
    Block,
    /// `variant`.
    Variant,
}

/// The kinds of name that are looked up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum NameKind {
    /// A term of the scale.
    Term,
    /// A variable, expected in this role.
    Variable(Role),
    /// A map.
    Map,
    /// A variant.
    Variant,
    /// A parameter block.
    Block,
    /// A schema parameter.
    Parameter,
    /// An out-of-range policy (`outside ...`).
    Policy,
    /// A map's semantics (`semantics ...`).
    Semantics,
    /// A value a variant may fix.
    Fixable,
}

/// The two derivation graphs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Derived {
    /// A map derived from a map (`map b : a { ... }`).
    Map,
    /// A variant derived from a variant (`variant b : a { ... }`).
    Variant,
}

/// The quantity of a [`LowerError::UnitMismatch`].
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Quantity {
    /// A map's `default`, a value of its output.
    Default,
    /// A schema parameter, with what the paper calls it.
    Param { name: String, paper: &'static str },
    /// A `fixed` value of a variant.
    Fixed { name: String },
}

/// The axes of a rule table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Axis {
    /// The header: one column per term.
    Column,
    /// The row labels: one row per term.
    Row,
}

/// Numbers, universes and the terms of a variable that are out of what they may be.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum ValueError {
    /// A literal that is not finite (`1e400`, `nan`).
    NonFinite { text: String, span: Span },
    /// A universe that is empty, inverted or not finite in SI units.
    Universe { variable: String, fault: UniverseFault, span: Span },
    /// Uniform terms that overflow (the universe is finite, its spacing is not).
    UniformOverflow { variable: String, span: Span },
    /// Uniform terms that cannot be told apart: the spacing between their peaks rounds away
    /// (`[0, 5e-324]`, or a narrow universe far from zero).
    UniformTooNarrow { variable: String, span: Span },
    /// A triangle whose vertices, as written, are not in increasing order.
    TriangleOrder { term: String, vertices: [f64; 3], span: Span },
    /// Terms of the scale (`missing`, in scale order) that an explicit term list gives no triangle.
    MissingTriangles { variable: String, missing: Vec<String>, span: Span },
    /// A sample count of `centroid samples N` / `centroid midpoint N` that is not a whole number
    /// from `min` to [`MAX_SAMPLES`].
    SampleCount { text: String, min: f64, span: Span },
}

/// What is wrong with a universe.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum UniverseFault {
    /// lo = hi.
    Empty,
    /// lo > hi.
    Inverted,
    /// An end is not finite in SI units.
    Overflow,
}

/// Parameter values and fixed values out of what they may be; `paper` is what the paper calls
/// the parameter (from the schema).
#[derive(Debug, Clone, PartialEq)]
pub(super) enum ParamError {
    /// A parameter of the kind `want` written as the other kind (a range for a scalar, or the
    /// reverse).
    Kind { param: String, want: Kind, paper: &'static str, span: Span },
    /// A number that is finite as written but not in SI units.
    SiOverflow { text: String, span: Span },
    /// A number (`text` as written) outside its parameter's domain; `end` if it is an end of
    /// the parameter's choice range rather than its value.
    OutOfDomain {
        param: String,
        text: String,
        domain: Domain,
        paper: &'static str,
        end: Option<End>,
        span: Span,
    },
    /// A range whose ends are inverted.
    InvertedRange { param: String, span: Span },
    /// A fixed value that is not positive (negative, if `zero_allowed`: a stiffness), or not
    /// finite in SI units.
    FixedOutOfDomain { name: String, text: String, zero_allowed: bool, span: Span },
}

/// Faults in a map's signature, settings or rule overrides.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum MapError {
    /// A signature that reads `input` twice (`span`: the second mention).
    SignatureInputTwice { map: String, input: String, span: Span },
    /// A base map without a rule table (`span`: its name).
    MissingRules { map: String, span: Span },
    /// A rule table in a derived map.
    RulesInDerivedMap { map: String, span: Span },
    /// A `rule` override in a map with its own table.
    RuleInBaseMap { span: Span },
    /// A `rule` override naming a variable that is not one of the map's `inputs`.
    RuleVariableNotInput { variable: String, map: String, inputs: Vec<String>, span: Span },
    /// A `rule` override naming one input twice (`span`: the second mention).
    RuleInputTwice { input: String, span: Span },
    /// An operator other than Mamdani's: `key` is `and`, `implication` or `aggregation`, `want`
    /// the only operator supported there.
    UnsupportedOperator { key: &'static str, found: String, want: &'static str, span: Span },
}

/// Faults in a rule table, and the warning about jumps between neighbouring cells; `inputs` are
/// the map's inputs in signature order, `scale` the scale (listed in hints).
#[derive(Debug, Clone, PartialEq)]
pub(super) enum TableError {
    /// An axis labelled with a variable that is not an input of the map.
    LabelNotInput { label: String, map: String, inputs: [String; 2], span: Span },
    /// Rows and columns labelled with the same input (`span`: the columns' label).
    SameLabels { label: String, inputs: [String; 2], span: Span },
    /// A row with `cells` cells under a header of `columns` columns.
    Shape { row: String, cells: usize, columns: usize, span: Span, header: Span },
    /// Terms of the scale (`missing`, in scale order) absent from an axis.
    AxisMissing { axis: Axis, missing: Vec<String>, scale: Vec<String>, span: Span },
    /// An axis against the scale order: `term` comes after `after`.
    AxisOrder { axis: Axis, term: String, after: String, scale: Vec<String>, span: Span },
    /// Warning: neighbouring cells whose consequents `from` and `to` are `distance` (more than
    /// two) terms apart; `second` (the neighbour) is the primary span.
    Jump { from: String, to: String, direction: Direction, distance: usize, first: Span, second: Span },
}

/// Where the neighbour of a table cell lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Direction {
    /// The next cell of the row.
    Horizontally,
    /// The cell below.
    Vertically,
}

/// Findings of the checks that need every map.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum CheckError {
    /// A term with no support in its universe (given in the author's unit), where that is not
    /// allowed.
    TermOutsideUniverse { term: String, variable: String, universe: [f64; 2], span: Span },
    /// An `outside extend` map with no `default` (`span`: the `outside` setting).
    ExtendWithoutDefault { map: String, span: Span },
    /// Warning: a rule on a term that its clamped input never reaches.
    RuleNeverFires { variable: String, term: String, span: Span },
    /// A point where no rule fires and there is no default: each input with its coordinate, in
    /// the author's unit (`span`: the map's name).
    UncoveredInput { map: String, at: [(String, f64); 2], span: Span },
}

/// Faults of a variant.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum VariantError {
    /// A map whose inputs and output have the dimensions `have`, which do not fit `slot`.
    SlotSignature { map: String, slot: Slot, have: [Dim; 3], span: Span },
    /// A schema parameter that no used block defines (`span`: the `use`, or the variant's name).
    MissingParameter { variant: String, param: &'static str, paper: &'static str, span: Span },
}

/// Parameters of a variant that contradict each other; the first span is the primary one.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum CrossError {
    /// The λ_s range not inside the λ_M,3 range (Eq. 31), both in kg.
    LambdaSOutsideLambdaM3 { s: [f64; 2], m3: [f64; 2], s_span: Span, m3_span: Span },
    /// The tank's band with T_min ≥ T_max (Table 7), in J.
    TankBand { min: f64, max: f64, min_span: Span, max_span: Span },
    /// τ_base > τ_max (Eq. 53), in s.
    TauOrder { base: f64, max: f64, base_span: Span, max_span: Span },
    /// An initial value outside the range its parameter is adapted in.
    InitOutsideRange { name: &'static str, value: f64, range: [f64; 2], span: Span, range_span: Span },
}

macro_rules! family {
    ($($family:ident => $variant:ident),* $(,)?) => {
        $(impl From<$family> for LowerError {
            fn from(e: $family) -> Self {
                LowerError::$variant(e)
            }
        })*
    };
}

family!(
    ValueError => Value,
    ParamError => Param,
    MapError => Map,
    TableError => Table,
    CheckError => Check,
    VariantError => Variant,
    CrossError => Cross,
    FuzzyError => Fuzzy,
    ChoiceError => Choice,
);

/// A hint listing the declared names of a kind (`map`, `variant`, ...).
fn near_names(kind: &str, candidates: &[String]) -> String {
    if candidates.is_empty() {
        format!("no {kind} is declared")
    } else {
        format!("declared {kind}s: {}", listed(candidates, ", "))
    }
}

/// The known names of a hint joined by `sep`: at most [`super::MAX_LISTED`], then `…` if there
/// are more.
fn listed(known: &[String], sep: &str) -> String {
    let mut out = known.get(..super::MAX_LISTED).unwrap_or(known).join(sep);
    if known.len() > super::MAX_LISTED {
        out.push_str(sep);
        out.push('…');
    }
    out
}

/// An error with its hint.
fn error(
    code: &'static str,
    message: impl Into<String>,
    span: Span,
    label: impl Into<String>,
    hint: impl Into<String>,
) -> Diagnostic {
    Diagnostic::error(code, message, span, label).with_hint(hint)
}

impl Declared {
    /// The code of a name declared twice.
    fn code(self) -> &'static str {
        match self {
            Declared::Variable => "duplicate-variable",
            Declared::Map => "duplicate-map",
            Declared::Block => "duplicate-block",
            Declared::Variant => "duplicate-variant",
        }
    }

    /// The declaration's kind in words.
    fn noun(self) -> &'static str {
        match self {
            Declared::Variable => "variable",
            Declared::Map => "map",
            Declared::Block => "parameter block",
            Declared::Variant => "variant",
        }
    }
}

impl Derived {
    /// The kind's name, singular.
    fn noun(self) -> &'static str {
        match self {
            Derived::Map => "map",
            Derived::Variant => "variant",
        }
    }

    /// The name kind of a derivation's base.
    pub(super) fn base_kind(self) -> NameKind {
        match self {
            Derived::Map => NameKind::Map,
            Derived::Variant => NameKind::Variant,
        }
    }

    /// How to break a cycle of this kind.
    fn cycle_hint(self) -> &'static str {
        match self {
            Derived::Map => "a derived map must start from a map with its own rule table",
            Derived::Variant => "one variant of the chain must start from nothing (no `: PARENT`)",
        }
    }
}

impl Axis {
    /// `column` or `row`.
    fn noun(self) -> &'static str {
        match self {
            Axis::Column => "column",
            Axis::Row => "row",
        }
    }

    /// What an axis must list.
    fn hint(self, scale: &[String]) -> String {
        format!("the {}s are the scale terms, each once, in order: {}", self.noun(), scale.join(" "))
    }
}

/// `input` or `output`.
fn role_noun(role: Role) -> &'static str {
    if role == Role::Input {
        "input"
    } else {
        "output"
    }
}

impl Duplicated {
    /// The code of the duplicate.
    fn code(&self) -> &'static str {
        match self {
            Duplicated::Scale => "duplicate-scale",
            Duplicated::Declaration { kind, .. } => kind.code(),
            Duplicated::ScaleTerm { .. } | Duplicated::Triangle { .. } | Duplicated::AxisTerm { .. } => {
                "duplicate-term"
            }
            Duplicated::RuleTable { .. }
            | Duplicated::MapSetting { .. }
            | Duplicated::VariantStatement { .. } => "duplicate-setting",
            Duplicated::RuleOverride => "duplicate-rule",
            Duplicated::BlockEntry { .. } | Duplicated::ParamInUsedBlocks { .. } => "duplicate-parameter",
            Duplicated::UsedBlock { .. } => "duplicate-use",
        }
    }

    /// The message of the duplicate.
    fn message(&self) -> String {
        match self {
            Duplicated::Scale => "the scale is declared twice".to_string(),
            Duplicated::ScaleTerm { term } => format!("term `{term}` appears twice in the scale"),
            Duplicated::Declaration { kind, name } => format!("{} `{name}` is declared twice", kind.noun()),
            Duplicated::Triangle { term, variable } => {
                format!("term `{term}` of `{variable}` is defined twice")
            }
            Duplicated::RuleTable { map } => format!("map `{map}` has two rule tables"),
            Duplicated::RuleOverride => "this rule is overridden twice".to_string(),
            Duplicated::MapSetting { key, map } => format!("`{key}` is set twice in map `{map}`"),
            Duplicated::AxisTerm { axis, term, .. } => format!("{} `{term}` appears twice", axis.noun()),
            Duplicated::BlockEntry { param, block } => {
                format!("parameter `{param}` is defined twice in block `{block}`")
            }
            Duplicated::VariantStatement { key, variant } => {
                format!("`{key}` appears twice in variant `{variant}`")
            }
            Duplicated::UsedBlock { block } => format!("block `{block}` is used twice"),
            Duplicated::ParamInUsedBlocks { param, blocks: [b0, b1], .. } => {
                format!("`{param}` is defined in both `{b0}` and `{b1}`, used together")
            }
        }
    }

    /// The labels of the repeat and of the first occurrence.
    fn labels(&self) -> (&'static str, &'static str) {
        match self {
            Duplicated::Scale => ("second scale", "first declared here"),
            Duplicated::ScaleTerm { .. } => ("duplicate term", "first here"),
            Duplicated::Declaration { .. } => ("second declaration", "first declared here"),
            Duplicated::Triangle { .. }
            | Duplicated::BlockEntry { .. }
            | Duplicated::ParamInUsedBlocks { .. } => ("second definition", "first definition"),
            Duplicated::RuleTable { .. } => ("second table", "first table"),
            Duplicated::RuleOverride => ("second override", "first override"),
            Duplicated::MapSetting { .. } => ("second setting", "first setting"),
            Duplicated::AxisTerm { .. }
            | Duplicated::VariantStatement { .. }
            | Duplicated::UsedBlock { .. } => ("second time", "first time"),
        }
    }

    /// What to do about the duplicate.
    fn hint(&self) -> String {
        match self {
            Duplicated::Scale => "declare the linguistic scale once, before the variables".to_string(),
            Duplicated::ScaleTerm { .. } => "each linguistic term is listed once".to_string(),
            Duplicated::Declaration { .. } => "rename one of them".to_string(),
            Duplicated::Triangle { .. } => "define each term once".to_string(),
            Duplicated::RuleTable { .. } => "merge them into one table".to_string(),
            Duplicated::RuleOverride
            | Duplicated::MapSetting { .. }
            | Duplicated::BlockEntry { .. }
            | Duplicated::VariantStatement { .. } => "keep one of the two".to_string(),
            Duplicated::AxisTerm { axis, scale, .. } => axis.hint(scale),
            Duplicated::UsedBlock { .. } => "list each block once".to_string(),
            Duplicated::ParamInUsedBlocks { param, .. } => {
                format!("define `{param}` in one of the used blocks only (or override it with `set`)")
            }
        }
    }
}

/// The diagnostic of a [`LowerError::Duplicate`]: the repeat, with the first occurrence as a
/// secondary label.
fn duplicate(what: Duplicated, first: Span, second: Span) -> Diagnostic {
    let (label, first_label) = what.labels();
    let d = error(what.code(), what.message(), second, label, what.hint()).with_secondary(first, first_label);
    match what {
        Duplicated::ParamInUsedBlocks { used, .. } => d.with_secondary(used, "both used here"),
        _ => d,
    }
}

/// The diagnostic of a [`LowerError::Unknown`]; its hint lists the known names of the kind.
fn unknown(what: NameKind, name: &str, span: Span, known: &[String]) -> Diagnostic {
    let (code, message, label, hint) = match what {
        NameKind::Term => (
            "unknown-term",
            format!("unknown term `{name}`"),
            "not a term of the scale",
            format!("terms are those of the scale: {}", listed(known, " ")),
        ),
        NameKind::Variable(role) => {
            let role = role_noun(role);
            let declared = near_names(role, known);
            let hint = format!("declare it with `{role} {name} in [lo, hi] uniform`; {declared}");
            ("unknown-variable", format!("unknown variable `{name}`"), "not declared", hint)
        }
        NameKind::Map => {
            ("unknown-map", format!("unknown map `{name}`"), "no such map", near_names("map", known))
        }
        NameKind::Variant => (
            "unknown-variant",
            format!("unknown variant `{name}`"),
            "no such variant",
            near_names("variant", known),
        ),
        NameKind::Block => (
            "unknown-block",
            format!("unknown parameter block `{name}`"),
            "no such block",
            near_names("parameter block", known),
        ),
        NameKind::Parameter => (
            "unknown-parameter",
            format!("unknown parameter `{name}`"),
            "not in the schema",
            format!("parameters are: {}", listed(known, ", ")),
        ),
        NameKind::Policy => {
            let written: Vec<String> = known.iter().map(|k| format!("`outside {k}`")).collect();
            let hint = format!("write {}", written.join(" or "));
            ("unknown-policy", format!("unknown out-of-range policy `{name}`"), "not a policy", hint)
        }
        NameKind::Semantics => {
            let written: Vec<String> = known.iter().map(|k| format!("`semantics {k}`")).collect();
            let hint = format!(
                "write {} (exact: exact comparisons, NaN propagates; fuzzylite: comparisons within 1e-6, NaN to the default; matlab: as exact)",
                written.join(", ")
            );
            ("unknown-semantics", format!("unknown semantics `{name}`"), "not a semantics", hint)
        }
        NameKind::Fixable => (
            "not-fixable",
            format!("`{name}` cannot be fixed"),
            "not fixable",
            format!("fixable values: {}", listed(known, ", ")),
        ),
    };
    error(code, message, span, label, hint)
}

/// The diagnostic of a [`LowerError::WrongRole`].
fn wrong_role(name: &str, want: Role, span: Span, declared: Span) -> Diagnostic {
    let (code, want) =
        if want == Role::Input { ("not-an-input", "an input") } else { ("not-an-output", "an output") };
    error(
        code,
        format!("`{name}` is not {want} variable"),
        span,
        format!("must be {want}"),
        "map inputs are `input` variables and the map's result is an `output` variable",
    )
    .with_secondary(declared, "declared here")
}

/// The diagnostic of a unit expression that does not evaluate.
fn unit(e: UnitError) -> Diagnostic {
    let (code, hint) = match &e {
        UnitError::Unknown(..) => ("unknown-unit", units::known_units()),
        UnitError::Overflow(_) => ("unit-overflow", "use a smaller power".to_string()),
    };
    error(code, e.to_string(), e.span(), "in this unit", hint)
}

/// The diagnostic of a [`LowerError::UnitMismatch`].
fn unit_mismatch(of: Quantity, want: Dim, found: Dim, span: Span) -> Diagnostic {
    let (want, found) = (units::dim_name(want), units::dim_name(found));
    let expects = |name: &str| format!("`{name}` expects {want}, found {found}");
    let (message, label, hint) = match of {
        Quantity::Default => (
            format!("the default must be {want}, found {found}"),
            "wrong dimension".to_string(),
            "the default is a value of the map's output variable, in a unit of its dimension".to_string(),
        ),
        Quantity::Param { name, paper } => {
            (expects(&name), format!("expected {want}"), format!("{paper} is {want}"))
        }
        Quantity::Fixed { name } => {
            (expects(&name), format!("expected {want}"), format!("write the value in a unit of {want}"))
        }
    };
    error("unit-mismatch", message, span, label, hint)
}

impl From<ValueError> for Diagnostic {
    fn from(e: ValueError) -> Self {
        match e {
            ValueError::NonFinite { text, span } => error(
                "non-finite-number",
                format!("`{text}` is not a finite number"),
                span,
                "not finite",
                "write a finite decimal number such as `2.5` or `1e-6` (magnitude below about 1.8e308)",
            ),
            ValueError::Universe { variable, fault, span } => {
                let (code, what) = match fault {
                    UniverseFault::Empty => ("empty-universe", "is empty"),
                    UniverseFault::Inverted => ("inverted-universe", "is inverted"),
                    UniverseFault::Overflow => ("non-finite-number", "overflows in SI units"),
                };
                let hint = "write the universe as `[lo, hi]` with lo < hi";
                error(code, format!("the universe of `{variable}` {what}"), span, "needs lo < hi", hint)
            }
            ValueError::UniformOverflow { variable, span } => error(
                "non-finite-number",
                format!("the uniform terms of `{variable}` overflow"),
                span,
                "too large",
                "use a smaller universe",
            ),
            ValueError::UniformTooNarrow { variable, span } => error(
                "universe-too-narrow",
                format!("the uniform terms of `{variable}` cannot be told apart"),
                span,
                "too narrow for its terms",
                "widen the universe: the spacing of its terms, (hi − lo)/(terms − 1), must be a number that shifts its ends",
            ),
            ValueError::TriangleOrder { term, vertices: [a, b, c], span } => error(
                "triangle-order",
                format!("triangle of `{term}` needs a < b < c, found ({a}, {b}, {c})"),
                span,
                "vertices out of order",
                "write the left foot, the peak and the right foot in increasing order",
            ),
            ValueError::MissingTriangles { variable, missing, span } => error(
                "missing-term",
                format!("`{variable}` defines no triangle for {}", missing.join(", ")),
                span,
                "incomplete term list",
                "define one triangle per scale term, or write `uniform`",
            ),
            ValueError::SampleCount { text, min, span } => error(
                "bad-sample-count",
                format!("`{text}` is not a valid number of points"),
                span,
                format!("needs a whole number in [{min}, {MAX_SAMPLES}]"),
                format!("the sampled centroids need at least {min} point(s), e.g. `centroid samples 101`"),
            ),
        }
    }
}

impl From<ParamError> for Diagnostic {
    fn from(e: ParamError) -> Self {
        match e {
            ParamError::Kind { param, want, paper, span } => {
                let (want, example) = match want {
                    Kind::Scalar => ("a single value", format!("`{param} = 2 ...`")),
                    Kind::Range => ("a range", format!("`{param} = [lo, hi] ...`")),
                };
                let hint = format!("write {example} ({paper})");
                error("param-kind", format!("`{param}` takes {want}"), span, format!("expected {want}"), hint)
            }
            ParamError::SiOverflow { text, span } => error(
                "non-finite-number",
                format!("`{text}` overflows in SI units"),
                span,
                "too large",
                "use a smaller value",
            ),
            ParamError::OutOfDomain { param, text, domain, paper, end, span } => {
                let why = match domain {
                    Domain::Positive => "must be positive",
                    Domain::NonNegative => "must not be negative",
                    Domain::Count => "must be a whole number of at least 2",
                    Domain::Period => "must be from 0.1 ms to 1 s",
                };
                match end {
                    None => error(
                        "out-of-domain",
                        format!("`{param}` {why}, found {text}"),
                        span,
                        why,
                        format!("{paper} {why}"),
                    ),
                    Some(end) => error(
                        "choice-out-of-domain",
                        format!("the {} end of the choice of `{param}` {why}, found {text}", end.word()),
                        span,
                        why,
                        format!(
                            "a sensitivity study runs the controller at each end of a choice's range, so both ends \
                             must pass the checks of the value: {paper} {why}"
                        ),
                    ),
                }
            }
            ParamError::InvertedRange { param, span } => error(
                "inverted-range",
                format!("the range of `{param}` is inverted"),
                span,
                "needs lo <= hi",
                "write the range as `[lo, hi]` with lo <= hi",
            ),
            ParamError::FixedOutOfDomain { name, text, zero_allowed, span } => error(
                "out-of-domain",
                format!(
                    "fixed `{name}` must be {}, found {text}",
                    if zero_allowed { "non-negative" } else { "positive" }
                ),
                span,
                "out of domain",
                "masses, dampings and ratios are positive; a stiffness may be zero",
            ),
        }
    }
}

impl From<MapError> for Diagnostic {
    fn from(e: MapError) -> Self {
        match e {
            MapError::SignatureInputTwice { map, input, span } => error(
                "same-input-twice",
                format!("map `{map}` reads `{input}` twice"),
                span,
                "same input again",
                "a map has two distinct inputs",
            ),
            MapError::MissingRules { map, span } => error(
                "missing-rules",
                format!("map `{map}` has no rule table"),
                span,
                "no `rules` table",
                "add `rules ROWS \\ COLUMNS { ... }` with one row per term",
            ),
            MapError::RulesInDerivedMap { map, span } => error(
                "rules-in-derived-map",
                format!("derived map `{map}` cannot have a rule table"),
                span,
                "table in a derived map",
                "change single cells with `rule VAR is TERM and VAR is TERM -> TERM`, or declare a signature to write a new table",
            ),
            MapError::RuleInBaseMap { span } => error(
                "rule-in-base-map",
                "a single-rule override in a map with its own table",
                span,
                "override outside a derived map",
                "write the consequent in the table, or derive a map with `map NAME : BASE { rule ... }`",
            ),
            MapError::RuleVariableNotInput { variable, map, inputs, span } => error(
                "rule-variable-not-input",
                format!("`{variable}` is not an input of map `{map}`"),
                span,
                "not an input of this map",
                format!("the inputs are {}", inputs.join(" and ")),
            ),
            MapError::RuleInputTwice { input, span } => error(
                "same-input-twice",
                format!("the rule names `{input}` twice"),
                span,
                "same input again",
                "name each of the map's two inputs once",
            ),
            MapError::UnsupportedOperator { key, found, want, span } => error(
                "unsupported-operator",
                format!("`{key} {found}` is not supported"),
                span,
                format!("only `{want}` is supported"),
                format!("Mamdani inference: `and min`, `implication min`, `aggregation max`; write `{key} {want}`"),
            ),
        }
    }
}

impl From<TableError> for Diagnostic {
    fn from(e: TableError) -> Self {
        match e {
            TableError::LabelNotInput { label, map, inputs: [in0, in1], span } => error(
                "table-label-not-input",
                format!("the table is labelled with `{label}`, which is not an input of map `{map}`"),
                span,
                "not an input of this map",
                format!("label rows and columns with the map's inputs, e.g. `rules {in1} \\ {in0}`"),
            ),
            TableError::SameLabels { label, inputs: [in0, in1], span } => error(
                "table-same-labels",
                format!("rows and columns are both labelled `{label}`"),
                span,
                "same variable again",
                format!("one axis is `{in0}`, the other `{in1}`"),
            ),
            TableError::Shape { row, cells, columns, span, header } => error(
                "table-shape",
                format!("row `{row}` has {cells} cell(s), the header has {columns} column(s)"),
                span,
                "wrong number of cells",
                "write one cell per column: a term, or `-` for no rule",
            )
            .with_secondary(header, "columns"),
            TableError::AxisMissing { axis, missing, scale, span } => error(
                "missing-term",
                format!("the table has no {} for {}", axis.noun(), missing.join(", ")),
                span,
                format!("incomplete {}s", axis.noun()),
                axis.hint(&scale),
            ),
            TableError::AxisOrder { axis, term, after, scale, span } => error(
                "header-order",
                format!("{} `{term}` comes after `{after}`, against the scale order", axis.noun()),
                span,
                "out of order",
                format!("write the {}s in scale order: {}", axis.noun(), scale.join(" ")),
            ),
            TableError::Jump { from, to, direction, distance, first, second } => {
                let direction = match direction {
                    Direction::Horizontally => "horizontally",
                    Direction::Vertically => "vertically",
                };
                Diagnostic::warning(
                    "rule-jump",
                    format!("neighbouring rules jump from {from} to {to} ({direction}, {distance} terms)"),
                    second,
                    format!("{to} next to {from}"),
                )
                .with_secondary(first, "neighbour")
                .with_hint("a jump of more than two terms between neighbouring cells makes the map's surface steep; check the table if this is not intended")
            }
        }
    }
}

impl From<CheckError> for Diagnostic {
    fn from(e: CheckError) -> Self {
        match e {
            CheckError::TermOutsideUniverse { term, variable, universe: [lo, hi], span } => error(
                "term-outside-universe",
                format!("term `{term}` of `{variable}` has no support inside [{lo}, {hi}]"),
                span,
                "outside the universe",
                "move the triangle so that it overlaps the universe; only an input read by an `outside extend` map may have terms outside it",
            ),
            CheckError::ExtendWithoutDefault { map, span } => error(
                "extend-without-default",
                format!("map `{map}` uses `outside extend` but declares no default"),
                span,
                "needs a `default`",
                "far outside the universe no rule fires; add `default VALUE` for that case",
            ),
            CheckError::RuleNeverFires { variable, term, span } => Diagnostic::warning(
                "rule-never-fires",
                format!("rule can never fire: `{variable}` is clamped to its universe, where `{term}` is zero"),
                span,
                "never fires",
            )
            .with_hint("this map clamps its inputs; the term is only reachable by `outside extend` maps"),
            CheckError::UncoveredInput { map, at: [(v0, x0), (v1, x1)], span } => error(
                "uncovered-input",
                format!("no rule of map `{map}` fires at {v0} = {x0}, {v1} = {x1}"),
                span,
                "input space not covered",
                "fill the empty cells (`-`) around that point, or declare `default VALUE` for where no rule fires",
            ),
        }
    }
}

impl From<VariantError> for Diagnostic {
    fn from(e: VariantError) -> Self {
        match e {
            VariantError::SlotSignature { map, slot, have: [h0, h1, h2], span } => {
                let (slot, need) = (slot_name(slot), slot_signature(slot).1);
                let (h0, h1, h2) = (units::dim_name(h0), units::dim_name(h1), units::dim_name(h2));
                error(
                    "map-signature",
                    format!("map `{map}` has signature ({h0}, {h1}) -> {h2}, but slot `{slot}` needs {need}"),
                    span,
                    "wrong signature for this slot",
                    format!("`{slot}` takes inputs and output with the dimensions {need}, in this order"),
                )
            }
            VariantError::MissingParameter { variant, param, paper, span } => error(
                "missing-parameter",
                format!("variant `{variant}` does not define `{param}`"),
                span,
                format!("no used block defines `{param}`"),
                format!("add `{param}` ({paper}) to a used block, or `set {param} = ...` in the variant"),
            ),
        }
    }
}

impl From<CrossError> for Diagnostic {
    fn from(e: CrossError) -> Self {
        match e {
            CrossError::LambdaSOutsideLambdaM3 { s: [slo, shi], m3: [mlo, mhi], s_span, m3_span } => error(
                "lambda-s-outside-lambda-m3",
                format!("the λ_s range [{slo}, {shi}] kg is not inside the λ_M,3 range [{mlo}, {mhi}] kg"),
                s_span,
                "λ_s range",
                "λ_s is a lower bound on λ_M,3 (Eq. 31): its range must lie inside `lambda_m3`",
            )
            .with_secondary(m3_span, "λ_M,3 range"),
            CrossError::TankBand { min, max, min_span, max_span } => error(
                "tank-min-ge-max",
                format!("tank_min = {min} J is not below tank_max = {max} J"),
                min_span,
                "T_min",
                "the tank's energy band needs T_min < T_max (Table 7)",
            )
            .with_secondary(max_span, "T_max"),
            CrossError::TauOrder { base, max, base_span, max_span } => error(
                "tau-base-gt-max",
                format!("tau_base = {base} s exceeds tau_max = {max} s"),
                base_span,
                "τ_base",
                "Eq. (53) needs τ_base ≤ τ_max",
            )
            .with_secondary(max_span, "τ_max"),
            CrossError::InitOutsideRange { name, value, range: [lo, hi], span, range_span } => error(
                "init-outside-range",
                format!("`{name}` = {value} is outside its range [{lo}, {hi}] (SI units)"),
                span,
                "initial value",
                "an initial value must lie inside the range its parameter is adapted in",
            )
            .with_secondary(range_span, "range"),
        }
    }
}

impl From<LowerError> for Diagnostic {
    fn from(e: LowerError) -> Self {
        match e {
            LowerError::Duplicate { what, first, second } => duplicate(what, first, second),
            LowerError::Unknown { what, name, span, known } => unknown(what, &name, span, &known),
            LowerError::MissingScale => error(
                "missing-scale",
                "the file declares no scale",
                0..0,
                "no `scale` declaration",
                "add `scale NB NS ZE PS PB` before the variables",
            ),
            LowerError::ScaleTooSmall { span } => error(
                "scale-too-small",
                "the scale needs at least two terms",
                span,
                "too few terms",
                "for example `scale NB NS ZE PS PB`",
            ),
            LowerError::WrongRole { name, want, span, declared } => wrong_role(&name, want, span, declared),
            LowerError::DeriveCycle { kind, names, span } => error(
                "derive-cycle",
                format!("{}s derive from each other in a cycle: {}", kind.noun(), names.join(" -> ")),
                span,
                "closes the cycle",
                kind.cycle_hint(),
            ),
            LowerError::DeriveTooDeep { kind, name, span } => error(
                "derive-too-deep",
                format!(
                    "{} `{name}` is derived through more than {MAX_DERIVATION_DEPTH} levels",
                    kind.noun()
                ),
                span,
                "too deep",
                format!("derive this {} from one nearer the root of the chain", kind.noun()),
            ),
            LowerError::Unit(e) => unit(e),
            LowerError::UnitMismatch { of, want, found, span } => unit_mismatch(of, want, found, span),
            LowerError::Value(e) => e.into(),
            LowerError::Param(e) => e.into(),
            LowerError::Map(e) => e.into(),
            LowerError::Table(e) => e.into(),
            LowerError::Check(e) => e.into(),
            LowerError::Variant(e) => e.into(),
            LowerError::Cross(e) => e.into(),
            LowerError::Fuzzy(e) => e.into(),
            LowerError::Choice(e) => e.into(),
        }
    }
}

/// `[lo, hi] UNIT` as a message shows a choice's range.
fn written_range(lo: &str, hi: &str, unit: &str) -> String {
    if unit.is_empty() {
        format!("[{lo}, {hi}]")
    } else {
        format!("[{lo}, {hi}] {unit}")
    }
}

impl From<ChoiceError> for Diagnostic {
    fn from(e: ChoiceError) -> Self {
        match e {
            ChoiceError::OnRange { param, span } => error(
                "choice-on-range",
                format!("`{param}` takes a range, which cannot carry a choice"),
                span,
                "choice on a range",
                "a choice is the plausible range of one scalar value; write the range's ends as separate \
                 parameters if they are open, or drop the choice",
            ),
            ChoiceError::InVariant { keyword, span } => error(
                "choice-in-variant",
                format!("a `choice` after `{keyword}` in a variant"),
                span,
                "not in a variant",
                "choices belong to params blocks: declare the value and its range in a `params` block the \
                 variant uses, and keep `set`/`fixed` for plain values",
            ),
            ChoiceError::Unit { param, unit, span } => error(
                "choice-unit",
                format!("the choice of `{param}` has its own unit `{unit}`"),
                span,
                "unit after the range",
                "the ends of a choice take the value's unit, written once after the value: \
                 `NAME = 6000 N*s/m choice [600, 20000]`",
            ),
            ChoiceError::Order { param, lo, hi, unit, span } => error(
                "choice-range-order",
                format!(
                    "the choice range {} of `{param}` is empty or inverted",
                    written_range(&lo, &hi, &unit)
                ),
                span,
                "needs lo < hi",
                "write the plausible range as `choice [lo, hi]` with lo < hi",
            ),
            ChoiceError::ValueOutside { param, value, lo, hi, unit, span, value_span } => error(
                "value-outside-choice",
                format!(
                    "`{param}` = {value} lies outside its choice range {}",
                    written_range(&lo, &hi, &unit)
                ),
                span,
                "range without the value",
                "the value in use must lie inside its plausible range: widen the range or change the value",
            )
            .with_secondary(value_span, "the value"),
            ChoiceError::LogNonPositive { param, lo, unit, span } => error(
                "choice-log-nonpositive",
                format!(
                    "log spacing for the choice of `{param}`, whose lower end {lo}{} is not positive",
                    if unit.is_empty() { String::new() } else { format!(" {unit}") }
                ),
                span,
                "log spacing needs lo > 0",
                "write `lin`, or raise the lower end above zero",
            ),
            ChoiceError::CrossCheck { param, end, text, inner, span } => {
                let d = Diagnostic::from(*inner);
                let mut secondary = vec![(d.span, d.label)];
                secondary.extend(d.secondary);
                Diagnostic {
                    code: "choice-cross-check",
                    message: format!(
                        "with `{param}` at the {} end of its choice ({text}): {}",
                        end.word(),
                        d.message
                    ),
                    span,
                    label: format!("{} end", end.word()),
                    hint: Some(format!(
                        "a sensitivity study sets each choice alone to both ends of its range, so the cross \
                         checks must hold there too; narrow the range ({})",
                        d.hint.unwrap_or_default()
                    )),
                    secondary,
                    severity: d.severity,
                }
            }
        }
    }
}

impl From<FuzzyError> for Diagnostic {
    fn from(e: FuzzyError) -> Self {
        rule_error(e)
    }
}

/// Rule, setting and block errors; the output and the term errors go to [`output_error`]
/// and [`term_error`] (listed here by name, so that a new variant must be placed).
fn rule_error(e: FuzzyError) -> Diagnostic {
    match e {
        FuzzyError::UnknownName { what, name, span, known } => error(
            "unknown-operator",
            format!("unknown {what} `{name}`"),
            span,
            format!("not a {what}"),
            format!("{what}s: {}", listed(&known, ", ")),
        ),
        FuzzyError::NotInSignature { variable, map, vars, span } => error(
            "variable-not-in-map",
            format!("`{variable}` is not a variable of map `{map}`"),
            span,
            "not in the signature",
            format!("the map's variables are {}; add it to the signature to use it", vars.join(", ")),
        ),
        FuzzyError::UnknownTerm { term, variable, known, span } => error(
            "unknown-term",
            format!("unknown term `{term}` of `{variable}`"),
            span,
            format!("not a term of `{variable}`"),
            if known.is_empty() {
                format!("`{variable}` declares no terms")
            } else {
                format!("the terms of `{variable}` are: {}", listed(&known, " "))
            },
        ),
        FuzzyError::ConclusionNotOutput { variable, outputs, span } => error(
            "conclusion-not-output",
            format!("`{variable}` is not an output of the map, it cannot be concluded"),
            span,
            "not an output",
            format!("a conclusion names one of the map's outputs: {}", outputs.join(", ")),
        ),
        FuzzyError::Refused { refusal, span } => refusal.at(span),
        FuzzyError::WeightOutOfRange { text, span } => error(
            "weight-out-of-range",
            format!("rule weight {text} is not in [0, 1]"),
            span,
            "needs 0 <= weight <= 1",
            "a weight scales the rule's activation degree; write a number from 0 to 1, e.g. `with 0.5`",
        ),
        FuzzyError::MisplacedSetting { key, hint, span } => error(
            "misplaced-setting",
            format!("`{key}` cannot be set here"),
            span,
            "not allowed here",
            hint,
        ),
        FuzzyError::MatrixShape { map, span } => error(
            "matrix-shape",
            format!("map `{map}` has a rule matrix but not exactly one output"),
            span,
            "matrix",
            "a matrix `rules ROWS \\ COLUMNS { ... }` concludes on the map's one output; write rule lines `if ... then ...` for several outputs",
        ),
        FuzzyError::DeriveFromGeneral { map, base, span } => error(
            "derive-from-general-map",
            format!("map `{map}` derives from `{base}`, which is not a FAAC-form map"),
            span,
            "general base map",
            "only two-input, one-output Mamdani maps over the scale can be derived from; copy the base map and edit it instead",
        ),
        FuzzyError::SlotNotFaac { map, why, span } => error(
            "slot-needs-faac-map",
            format!("map `{map}` cannot fill a controller slot: {why}"),
            span,
            "not a FAAC-form map",
            "a controller slot takes a map with two inputs and one output over the scale, `and min`, `implication min`, `aggregation max` and a `centroid` defuzzifier",
        ),
        FuzzyError::NoRules { map, span } => error(
            "missing-rules",
            format!("map `{map}` has no rules"),
            span,
            "no rules",
            "add rule lines `if VAR is TERM then OUT is TERM`, or a matrix `rules ROWS \\ COLUMNS { ... }`",
        ),
        FuzzyError::DuplicateBlock { name, first, span } => error(
            "duplicate-setting",
            format!("rule block `{name}` is declared twice"),
            span,
            "second block",
            "rename one of them",
        )
        .with_secondary(first, "first block"),
        e @ (FuzzyError::MissingOperator { .. }
        | FuzzyError::ExactNotSupported { .. }
        | FuzzyError::IntegralOnFunctions { .. }
        | FuzzyError::WeightedTerms { .. }
        | FuzzyError::InfiniteRange { .. }
        | FuzzyError::EmptyRange { .. }) => output_error(e),
        e @ (FuzzyError::UnknownShape { .. }
        | FuzzyError::Arity { .. }
        | FuzzyError::BadParameter { .. }
        | FuzzyError::ReservedTermName { .. }
        | FuzzyError::BadFormula { .. }) => term_error(e),
    }
}

/// Operator and defuzzifier errors of an output.
fn output_error(e: FuzzyError) -> Diagnostic {
    match e {
        FuzzyError::MissingOperator { key, why, span } => error(
            "missing-operator",
            why,
            span,
            format!("needs `{key}`"),
            format!("declare the operator in the map or block, e.g. `{}`", example_operator(key)),
        ),
        FuzzyError::ExactNotSupported { output, why, span } => error(
            "exact-not-supported",
            format!("`exact` cannot defuzzify `{output}`: {why}"),
            span,
            "not exactly integrable",
            "use `samples N` or `midpoint N`",
        ),
        FuzzyError::IntegralOnFunctions { output, term, span } => error(
            "integral-on-functions",
            format!("an integral defuzzifier cannot defuzzify `{output}`: term `{term}` is not a membership function"),
            span,
            "integral defuzzifier",
            "`constant` and `linear` terms are Takagi–Sugeno consequents; use `defuzzify weighted average` or `weighted sum`",
        ),
        FuzzyError::WeightedTerms { output, why, span } => error(
            "weighted-term-kind",
            format!("a weighted defuzzifier cannot defuzzify `{output}`: {why}"),
            span,
            "weighted defuzzifier",
            "weighted defuzzifiers need all terms `constant`/`linear`/`function` (takagi_sugeno) or all `ramp`/`sigmoid`/`sshape`/`zshape`/`concave` (tsukamoto); use an integral defuzzifier such as `centroid exact` otherwise",
        ),
        FuzzyError::InfiniteRange { output, span } => error(
            "integral-infinite-range",
            format!("output `{output}` has an infinite range, which an integral defuzzifier cannot sample"),
            span,
            "infinite range",
            "give the output a finite range `[lo, hi]`, or use a weighted defuzzifier",
        ),
        FuzzyError::EmptyRange { output, span } => error(
            "integral-empty-range",
            format!("output `{output}` has an empty range, which an integral defuzzifier cannot sample"),
            span,
            "empty range",
            "give the output a range `[lo, hi]` with lo < hi, or use a weighted defuzzifier (whose outputs may have `[lo, lo]`)",
        ),
        other => rule_error(other),
    }
}

/// Term shape, parameter and formula errors.
fn term_error(e: FuzzyError) -> Diagnostic {
    match e {
        FuzzyError::UnknownShape { name, span, known } => error(
            "unknown-shape",
            format!("unknown term shape `{name}`"),
            span,
            "not a shape",
            format!("shapes: {}; or the triangle shorthand `(a, b, c)`", listed(&known, ", ")),
        ),
        FuzzyError::Arity { shape, found, form, span } => error(
            "term-arity",
            format!("`{shape}` takes {}, found {found}", form_args(form)),
            span,
            "wrong arguments",
            format!("write `{form}`"),
        ),
        FuzzyError::BadParameter { shape, why, form, span } => error(
            "bad-term-parameter",
            format!("invalid `{shape}` term: {why}"),
            span,
            why.clone(),
            format!("the form is `{form}`; see the language reference (docs/language.md) for each shape's constraints"),
        ),
        FuzzyError::ReservedTermName { term, span } => error(
            "reserved-term-name",
            format!("a term cannot be named `{term}`"),
            span,
            "a hedge or `any`",
            "`not`, `very`, `somewhat`, `extremely`, `seldom` and `any` are read as hedges in rules; write the name raw (`r#very`, also in the rules) or choose another name",
        ),
        FuzzyError::BadFormula { error: e, span, vars } => {
            use crate::front::formula::FormulaErrorKind as K;
            let label = match e.kind {
                K::Syntax => "does not fit the formula's grammar",
                K::UnknownName => "not `x` nor a variable of the map",
                K::UnknownFunction => "not a function",
                K::Arity => "wrong number of arguments",
            };
            let hint = match e.kind {
                K::UnknownName if vars.is_empty() => {
                    "a formula may use `x`, numbers and the names of its map's variables (case-sensitive, without `r#`)".to_string()
                }
                K::UnknownName => format!(
                    "a formula may use `x`, numbers and the names of its map's variables (case-sensitive, without `r#`): {}",
                    listed(&vars, " ")
                ),
                K::UnknownFunction | K::Arity => "the functions are abs acos asin atan atan2(y, x) ceil cos cosh eq(a, b) exp fabs \
                     floor fmod(a, b) ge(a, b) gt(a, b) le(a, b) log log10 lt(a, b) max(a, b) min(a, b) \
                     neq(a, b) pow(a, b) round sin sinh sqrt tan tanh acosh asinh atanh log1p".to_string(),
                K::Syntax => "formulas use numbers, `x`, variable names, `^ * / % + -`, `and`, `or`, `!`, `~` \
                     (negation) and parentheses, as in fuzzylite".to_string(),
            };
            error("bad-formula", format!("invalid formula: {}", e.message), span, label, hint)
        }
        other => rule_error(other),
    }
}

/// "the arguments (a, b, c)" of a form `triangle(a, b, c)`.
fn form_args(form: &str) -> String {
    match form.find('(') {
        Some(i) => format!("the arguments {}", &form[i..]),
        None => "no arguments".to_string(),
    }
}

/// An example of an operator setting.
fn example_operator(key: &str) -> &'static str {
    match key {
        "and" => "and min",
        "or" => "or max",
        "implication" => "implication min",
        _ => "aggregation max",
    }
}
