//! Formulas of fuzzylite's `Function` term: `x`, numbers, the system's variable names, the
//! operators `^ * / % + - and or ! ~` and fuzzylite's built-in functions.
//!
//! The tree ([`Expr`]) is the IR; `front::formula::parse` builds it from fuzzylite's infix text
//! and `analysis::formula` computes it. The writers write [`Formula::text`] back verbatim. Grammar and precedence follow fuzzylite (see
//! `../shared/notes/fuzzy-general.md` §1): binary `^` (right-associative, 90), `* / %` (80),
//! `+ -` (70), `and` (60), `or` (50); unary `!` and `~` (100).

use super::VarRef;

/// A parsed formula, with the text it was read from (written back verbatim by the writers).
#[derive(Debug, Clone, PartialEq)]
pub struct Formula {
    /// The source text, as written.
    pub text: String,
    /// The tree.
    pub expr: Expr,
}

/// A formula's tree.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number.
    Num(f64),
    /// The term's argument `x` (the value being fuzzified, or the activation degree in weighted
    /// defuzzifiers).
    X,
    /// A variable's crisp value.
    Var(VarRef),
    /// A unary operator.
    Unary(UnaryOp, Box<Expr>),
    /// A binary operator.
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// A built-in function call.
    Call(Builtin, Vec<Expr>),
}

/// Unary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnaryOp {
    /// `!`: logical not (1 if the operand is ≈ 0, else 0).
    Not,
    /// `~`: negation.
    Neg,
}

/// Binary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinaryOp {
    /// `^`
    Pow,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `%` (C `fmod`)
    Mod,
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `and` (1 if both ≈ 1, else 0)
    And,
    /// `or` (1 if either ≈ 1, else 0)
    Or,
}

/// fuzzylite's built-in functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Builtin {
    /// `abs`
    Abs,
    /// `acos`
    Acos,
    /// `asin`
    Asin,
    /// `atan`
    Atan,
    /// `atan2(y, x)`
    Atan2,
    /// `ceil`
    Ceil,
    /// `cos`
    Cos,
    /// `cosh`
    Cosh,
    /// `eq(a, b)`: 1 if a ≈ b
    Eq,
    /// `exp`
    Exp,
    /// `fabs`
    Fabs,
    /// `floor`
    Floor,
    /// `fmod(a, b)`
    Fmod,
    /// `ge(a, b)`
    Ge,
    /// `gt(a, b)`
    Gt,
    /// `le(a, b)`
    Le,
    /// `log` (natural)
    Log,
    /// `log10`
    Log10,
    /// `lt(a, b)`
    Lt,
    /// `max(a, b)`
    Max,
    /// `min(a, b)`
    Min,
    /// `neq(a, b)`
    Neq,
    /// `pow(a, b)`
    Pow,
    /// `round` (half away from zero)
    Round,
    /// `sin`
    Sin,
    /// `sinh`
    Sinh,
    /// `sqrt`
    Sqrt,
    /// `tan`
    Tan,
    /// `tanh`
    Tanh,
    /// `acosh`
    Acosh,
    /// `asinh`
    Asinh,
    /// `atanh`
    Atanh,
    /// `log1p`
    Log1p,
}

impl Builtin {
    /// Every built-in function, with its name as fuzzylite spells it (case-sensitive).
    pub const ALL: [(&'static str, Builtin); 33] = [
        ("abs", Builtin::Abs),
        ("acos", Builtin::Acos),
        ("asin", Builtin::Asin),
        ("atan", Builtin::Atan),
        ("atan2", Builtin::Atan2),
        ("ceil", Builtin::Ceil),
        ("cos", Builtin::Cos),
        ("cosh", Builtin::Cosh),
        ("eq", Builtin::Eq),
        ("exp", Builtin::Exp),
        ("fabs", Builtin::Fabs),
        ("floor", Builtin::Floor),
        ("fmod", Builtin::Fmod),
        ("ge", Builtin::Ge),
        ("gt", Builtin::Gt),
        ("le", Builtin::Le),
        ("log", Builtin::Log),
        ("log10", Builtin::Log10),
        ("lt", Builtin::Lt),
        ("max", Builtin::Max),
        ("min", Builtin::Min),
        ("neq", Builtin::Neq),
        ("pow", Builtin::Pow),
        ("round", Builtin::Round),
        ("sin", Builtin::Sin),
        ("sinh", Builtin::Sinh),
        ("sqrt", Builtin::Sqrt),
        ("tan", Builtin::Tan),
        ("tanh", Builtin::Tanh),
        ("acosh", Builtin::Acosh),
        ("asinh", Builtin::Asinh),
        ("atanh", Builtin::Atanh),
        ("log1p", Builtin::Log1p),
    ];

    /// The function named `name` (case-sensitive).
    pub fn from_name(name: &str) -> Option<Builtin> {
        Builtin::ALL.iter().find(|(n, _)| *n == name).map(|&(_, b)| b)
    }

    /// Number of arguments.
    pub fn arity(self) -> usize {
        use Builtin::*;
        match self {
            Atan2 | Eq | Fmod | Ge | Gt | Le | Lt | Max | Min | Neq | Pow => 2,
            _ => 1,
        }
    }

    /// The name fuzzylite gives the function.
    pub fn name(self) -> &'static str {
        Builtin::ALL.iter().find(|(_, b)| *b == self).map_or("?", |&(n, _)| n)
    }
}
