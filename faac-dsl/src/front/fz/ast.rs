//! The syntax tree of a `.fz` file, as parsed, with byte spans; nothing is checked yet.

use std::ops::Range;

/// A byte range in the source.
pub type Span = Range<usize>;

/// A name with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    /// The name.
    pub name: String,
    /// Where it is written (`r#` included for a raw name).
    pub span: Span,
    /// True if written as a raw name `r#NAME` (`name` is then NAME, without `r#`).
    pub raw: bool,
}

/// A numeric literal.
#[derive(Debug, Clone, PartialEq)]
pub struct Number {
    /// The value as parsed (may be non-finite: lowering rejects it).
    pub value: f64,
    /// The literal as written.
    pub text: String,
    /// Where it is written.
    pub span: Span,
}

/// A unit expression.
#[derive(Debug, Clone, PartialEq)]
pub enum UnitExpr {
    /// A unit name (`N`, `kg`, ...).
    Name(Ident),
    /// The number 1 (as in `1/s`).
    One(Span),
    /// Products and quotients evaluated left to right: the first factor, then each further
    /// factor with `true` for a quotient (`/`) and `false` for a product. Flat, so that a long
    /// chain does not nest (and cannot exhaust the stack when evaluated or dropped).
    Chain(Box<UnitExpr>, Vec<(bool, UnitExpr)>, Span),
    /// An integer power; the exponent's text and span are kept for diagnostics.
    Pow(Box<UnitExpr>, Number),
}

/// A unit as written after a number or range.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// The expression.
    pub expr: UnitExpr,
    /// The unit as written (`N/s`).
    pub text: String,
    /// Where it is written.
    pub span: Span,
}

/// A number with an optional unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// The number.
    pub number: Number,
    /// The unit.
    pub unit: Option<Unit>,
    /// The whole quantity.
    pub span: Span,
}

/// `[lo, hi] UNIT?`.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeLit {
    /// Lower end.
    pub lo: Number,
    /// Upper end.
    pub hi: Number,
    /// The unit of both ends.
    pub unit: Option<Unit>,
    /// The whole range.
    pub span: Span,
}

/// A whole file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct File {
    /// Top-level items in source order.
    pub items: Vec<Item>,
}

/// A top-level item.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// `scale ...`.
    Scale(ScaleDecl),
    /// `input ...` / `output ...`.
    Var(VarDecl),
    /// `map ...`.
    Map(MapDecl),
    /// `params ...`.
    Params(ParamsDecl),
    /// `variant ...`.
    Variant(VariantDecl),
}

/// `scale NB NS ZE PS PB`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleDecl {
    /// The terms in order.
    pub terms: Vec<Ident>,
    /// The whole declaration.
    pub span: Span,
}

/// Input or output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoleAst {
    /// `input`.
    Input,
    /// `output`.
    Output,
}

/// A variable declaration.
#[derive(Debug, Clone, PartialEq)]
pub struct VarDecl {
    /// Input or output.
    pub role: RoleAst,
    /// Name.
    pub name: Ident,
    /// Universe with unit.
    pub universe: RangeLit,
    /// Terms.
    pub terms: TermsDecl,
    /// The whole declaration.
    pub span: Span,
}

/// How a variable's terms are given.
#[derive(Debug, Clone, PartialEq)]
pub enum TermsDecl {
    /// `uniform`.
    Uniform(Span),
    /// `{ NB = (a, b, c) ... }`.
    Explicit(Vec<TermDef>, Span),
}

/// `NB = (a, b, c)` or `poor = gaussian(0, 1.5) height 0.8`.
#[derive(Debug, Clone, PartialEq)]
pub struct TermDef {
    /// Term name.
    pub name: Ident,
    /// The shape as written.
    pub shape: ShapeAst,
    /// `height H`, if written.
    pub height: Option<Number>,
    /// The whole definition.
    pub span: Span,
}

impl TermDef {
    /// The vertices of a triangle shorthand `(a, b, c)` without a height: the term form of the
    /// FAAC maps.
    pub fn shorthand(&self) -> Option<&[Number; 3]> {
        match (&self.shape, &self.height) {
            (ShapeAst::Short(abc), None) => Some(abc),
            _ => None,
        }
    }
}

/// A term's shape as written.
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeAst {
    /// `(a, b, c)`: left foot, peak, right foot.
    Short([Number; 3]),
    /// `SHAPE(args)`.
    Ctor {
        /// The constructor's name (`gaussian`).
        name: Ident,
        /// The arguments.
        args: Vec<Arg>,
        /// The parenthesised arguments.
        args_span: Span,
    },
}

/// An argument of a term constructor.
#[derive(Debug, Clone, PartialEq)]
pub enum Arg {
    /// A number.
    Num(Number),
    /// `(x, y)`.
    Point(Number, Number, Span),
    /// `"text"`, without the quotes; the span is the whole string.
    Str(String, Span),
}

impl Arg {
    /// Where the argument is written.
    pub fn span(&self) -> Span {
        match self {
            Arg::Num(n) => n.span.clone(),
            Arg::Point(_, _, s) | Arg::Str(_, s) => s.clone(),
        }
    }
}

/// A map declaration, base or derived.
#[derive(Debug, Clone, PartialEq)]
pub struct MapDecl {
    /// Name.
    pub name: Ident,
    /// Signature or base.
    pub head: MapHead,
    /// Body statements in order.
    pub items: Vec<MapItem>,
    /// The whole declaration.
    pub span: Span,
}

/// The head of a map.
#[derive(Debug, Clone, PartialEq)]
pub enum MapHead {
    /// `(in0, in1) -> out` or `(a, b, c) -> (o1, o2)`.
    Sig {
        /// The inputs in signature order (at least one).
        inputs: Vec<Ident>,
        /// The outputs in signature order (at least one).
        outputs: Vec<Ident>,
        /// True if the outputs are written in parentheses (`-> (o1)`).
        outputs_paren: bool,
    },
    /// `: BASE`.
    Base(Ident),
}

/// Which operator an operator setting chooses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OpKind {
    /// `and`.
    And,
    /// `or`.
    Or,
    /// `implication`.
    Implication,
    /// `aggregation`.
    Aggregation,
}

/// A defuzzifier as written.
#[derive(Debug, Clone, PartialEq)]
pub enum DefuzzAst {
    /// `centroid exact`, `bisector samples 101`, `som midpoint 100`, `centroid`.
    Integral {
        /// `centroid`, `bisector`, `som`, `mom`, `lom`.
        kind: Ident,
        /// The sampling, if written.
        sampling: Option<SamplingAst>,
    },
    /// `weighted average [takagi_sugeno]`.
    Weighted {
        /// `average` or `sum`.
        kind: Ident,
        /// `takagi_sugeno`, `tsukamoto` or `automatic`, if written.
        mode: Option<Ident>,
    },
    /// `none`.
    None(Span),
}

/// The sampling of an integral defuzzifier as written.
#[derive(Debug, Clone, PartialEq)]
pub enum SamplingAst {
    /// `exact`.
    Exact(Span),
    /// `samples N`.
    Samples(Number),
    /// `midpoint N`.
    Midpoint(Number),
}

/// `activation NAME [OP] NUMBER*` as written.
#[derive(Debug, Clone, PartialEq)]
pub struct ActivationAst {
    /// `general`, `first`, `last`, `highest`, `lowest`, `proportional`, `threshold`.
    pub kind: Ident,
    /// The comparison of `threshold`, with its span.
    pub op: Option<(String, Span)>,
    /// The numbers.
    pub args: Vec<Number>,
    /// The whole statement.
    pub span: Span,
}

/// `output NAME { ... }` / `input NAME { ... }` in a map.
#[derive(Debug, Clone, PartialEq)]
pub struct VarSettings {
    /// Input or output.
    pub role: RoleAst,
    /// The variable.
    pub name: Ident,
    /// The settings (only settings items).
    pub items: Vec<MapItem>,
    /// The whole statement.
    pub span: Span,
}

/// `block NAME { ... }`.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockAst {
    /// The block's name.
    pub name: Ident,
    /// Operators, activation, rule tables and rule lines.
    pub items: Vec<MapItem>,
    /// The whole block.
    pub span: Span,
}

/// A hedge as written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HedgeAst {
    /// `not`.
    Not,
    /// `very`.
    Very,
    /// `somewhat`.
    Somewhat,
    /// `extremely`.
    Extremely,
    /// `seldom`.
    Seldom,
}

/// `VAR is HEDGE* TERM` / `VAR is HEDGE* any`.
#[derive(Debug, Clone, PartialEq)]
pub struct PropAst {
    /// The variable.
    pub var: Ident,
    /// Hedges, left to right.
    pub hedges: Vec<HedgeAst>,
    /// The term; `None` for `any` (whose span is `term_span`).
    pub term: Option<Ident>,
    /// Where the term (or `any`) is written.
    pub term_span: Span,
    /// The whole proposition.
    pub span: Span,
}

/// An antecedent as written.
#[derive(Debug, Clone, PartialEq)]
pub enum AnteAst {
    /// One proposition.
    Prop(PropAst),
    /// `a and b and ...` (at least two), with the spans of the `and`s.
    And(Vec<AnteAst>, Vec<Span>),
    /// `a or b or ...` (at least two), with the spans of the `or`s.
    Or(Vec<AnteAst>, Vec<Span>),
}

/// `if ANTECEDENT then CONCLUSION (and CONCLUSION)* [with WEIGHT]`.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleLine {
    /// The antecedent.
    pub antecedent: AnteAst,
    /// The conclusions (each a proposition whose term is never `any`).
    pub conclusions: Vec<PropAst>,
    /// `with WEIGHT`.
    pub weight: Option<Number>,
    /// The whole rule.
    pub span: Span,
}

/// A statement of a map body.
#[derive(Debug, Clone, PartialEq)]
pub enum MapItem {
    /// `and min` etc.
    Op {
        /// Which operator.
        kind: OpKind,
        /// The chosen operator's name.
        value: Ident,
        /// The whole statement.
        span: Span,
    },
    /// `defuzzify ...`.
    Defuzz(DefuzzAst, Span),
    /// `outside clamp|extend`.
    Outside(Ident, Span),
    /// `semantics exact|fuzzylite|matlab`.
    Semantics(Ident, Span),
    /// `default VALUE`.
    Default(Quantity, Span),
    /// `rules R \ C { ... }`.
    Rules(RuleTable),
    /// `rule a is X and b is Y -> Z`.
    Rule(RuleOverride),
    /// `activation ...`.
    Activation(ActivationAst),
    /// `lock previous|range` (per output).
    Lock(Ident, Span),
    /// `output NAME { ... }` / `input NAME { ... }`.
    VarSettings(VarSettings),
    /// `block NAME { ... }`.
    Block(BlockAst),
    /// `if ... then ...`.
    RuleLine(RuleLine),
}

/// A cell of a rule table.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A consequent term.
    Term(Ident),
    /// `-`: no rule.
    Empty(Span),
}

impl Cell {
    /// Where the cell is written.
    pub fn span(&self) -> Span {
        match self {
            Cell::Term(id) => id.span.clone(),
            Cell::Empty(s) => s.clone(),
        }
    }
}

/// `rules ROWS \ COLS { ... }`.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleTable {
    /// The variable labelling the rows.
    pub rows_var: Ident,
    /// The variable labelling the columns.
    pub cols_var: Ident,
    /// The column terms.
    pub header: Vec<Ident>,
    /// The span of the header row (may be empty).
    pub header_span: Span,
    /// The rows.
    pub rows: Vec<TableRow>,
    /// The whole table.
    pub span: Span,
}

/// `TERM | cells...`.
#[derive(Debug, Clone, PartialEq)]
pub struct TableRow {
    /// The row term.
    pub label: Ident,
    /// The cells.
    pub cells: Vec<Cell>,
    /// The whole row.
    pub span: Span,
}

/// `rule a is X and b is Y -> Z`.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleOverride {
    /// The two (variable, term) antecedents as written.
    pub ante: [(Ident, Ident); 2],
    /// The consequent.
    pub out: Cell,
    /// The whole statement.
    pub span: Span,
}

/// `params NAME { ... }`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamsDecl {
    /// Block name.
    pub name: Ident,
    /// Entries.
    pub entries: Vec<ParamEntry>,
    /// The whole block.
    pub span: Span,
}

/// A parameter value as written.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamLit {
    /// `NUMBER UNIT?`.
    Scalar(Quantity),
    /// `[lo, hi] UNIT?`.
    Range(RangeLit),
}

impl ParamLit {
    /// Where the value is written.
    pub fn span(&self) -> Span {
        match self {
            ParamLit::Scalar(q) => q.span.clone(),
            ParamLit::Range(r) => r.span.clone(),
        }
    }
}

/// `key = value` with an optional `choice [lo, hi]`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamEntry {
    /// Parameter name.
    pub key: Ident,
    /// Value.
    pub value: ParamLit,
    /// The plausible range of an open choice, if written.
    pub choice: Option<ChoiceLit>,
    /// The whole entry.
    pub span: Span,
}

/// How the range of a choice is sampled, as written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spacing {
    /// `log`: geometric spacing.
    Log,
    /// `lin`: arithmetic spacing.
    Lin,
}

/// `choice [lo, hi] SPACING?` after a parameter's value, with what the parser alone can see:
/// the source line and the `// CHOICE` comment above it.
#[derive(Debug, Clone, PartialEq)]
pub struct ChoiceLit {
    /// Lower end, in the unit of the value.
    pub lo: Number,
    /// Upper end, in the unit of the value.
    pub hi: Number,
    /// A unit written after the `]` (an error: the unit is written once, after the value).
    pub unit: Option<Unit>,
    /// The spacing keyword, if written, with its span.
    pub spacing: Option<(Spacing, Span)>,
    /// The whole `choice ...` text.
    pub span: Span,
    /// The `[lo, hi]`, from `[` to `]`.
    pub range_span: Span,
    /// 1-based source line of the parameter the choice belongs to.
    pub line: usize,
    /// The reason: the `// CHOICE` comment directly above the parameter or above the group of
    /// parameters directly below it (lines joined with spaces, without `//` and `CHOICE:`);
    /// empty when there is none.
    pub reason: String,
}

/// A map slot of a variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// MAFM.
    Mafm,
    /// DMRFM.
    Dmrfm,
    /// RQ-SFM.
    Rqsfm,
}

/// A switchable mechanism.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Switch {
    /// Energy tank.
    Tank,
    /// Contact recovery.
    Recovery,
    /// AAC stiffness adaptation.
    StiffnessAdaptation,
    /// ε (Eq. 16) from the measured position instead of the commanded motion.
    EpsMeasured,
}

/// A statement of a variant body.
#[derive(Debug, Clone, PartialEq)]
pub enum VariantStmt {
    /// `use a, b`.
    Use(Vec<Ident>, Span),
    /// `mafm = MAP` / `mafm off`.
    Slot(Slot, Option<Ident>, Span),
    /// `tank on|off`.
    Switch(Switch, bool, Span),
    /// `fixed NAME = VALUE` (a `choice` written after it is in [`VariantDecl::choices`]).
    Fixed(Ident, Quantity, Span),
    /// `set NAME = VALUE`.
    Set(Ident, ParamLit, Span),
}

impl VariantStmt {
    /// Where the statement is written.
    pub fn span(&self) -> Span {
        match self {
            VariantStmt::Use(_, s)
            | VariantStmt::Slot(_, _, s)
            | VariantStmt::Switch(_, _, s)
            | VariantStmt::Fixed(_, _, s)
            | VariantStmt::Set(_, _, s) => s.clone(),
        }
    }
}

/// `variant NAME (: PARENT)? { ... }`.
#[derive(Debug, Clone, PartialEq)]
pub struct VariantDecl {
    /// Name.
    pub name: Ident,
    /// Parent.
    pub parent: Option<Ident>,
    /// Statements.
    pub stmts: Vec<VariantStmt>,
    /// `choice` ranges written after a `set` or `fixed` statement, with the statement's keyword
    /// (`set`, `fixed`): always an error of lowering (choices belong to params blocks).
    pub choices: Vec<(&'static str, ChoiceLit)>,
    /// The whole declaration.
    pub span: Span,
}
