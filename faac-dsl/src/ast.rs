//! The syntax tree of a `.fz` file, as parsed, with byte spans; nothing is checked yet.

use std::ops::Range;

/// A byte range in the source.
pub type Span = Range<usize>;

/// A name with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    /// The name.
    pub name: String,
    /// Where it is written.
    pub span: Span,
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

/// `NB = (a, b, c)`.
#[derive(Debug, Clone, PartialEq)]
pub struct TermDef {
    /// Term name.
    pub name: Ident,
    /// Left foot, peak, right foot.
    pub abc: [Number; 3],
    /// The whole definition.
    pub span: Span,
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
    /// `(in0, in1) -> out`.
    Sig {
        /// The two inputs in signature order.
        inputs: [Ident; 2],
        /// The output.
        output: Ident,
    },
    /// `: BASE`.
    Base(Ident),
}

/// Which operator an operator setting chooses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OpKind {
    /// `and`.
    And,
    /// `implication`.
    Implication,
    /// `aggregation`.
    Aggregation,
}

/// A defuzzifier as written.
#[derive(Debug, Clone, PartialEq)]
pub enum DefuzzAst {
    /// `centroid exact`.
    Exact,
    /// `centroid samples N`.
    Samples(Number),
    /// `centroid midpoint N`.
    Midpoint(Number),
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
    /// `default VALUE`.
    Default(Quantity, Span),
    /// `rules R \ C { ... }`.
    Rules(RuleTable),
    /// `rule a is X and b is Y -> Z`.
    Rule(RuleOverride),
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

/// `key = value`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamEntry {
    /// Parameter name.
    pub key: Ident,
    /// Value.
    pub value: ParamLit,
    /// The whole entry.
    pub span: Span,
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
    /// `fixed NAME = VALUE`.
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
    /// The whole declaration.
    pub span: Span,
}
