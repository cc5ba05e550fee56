//! Formulas of fuzzylite's `Function` term: `x`, numbers, the system's variable names, the
//! operators `^ * / % + - and or ! ~` and fuzzylite's built-in functions.
//!
//! The tree ([`Expr`]) is the IR; [`parse`] builds it from fuzzylite's infix text and
//! [`Formula::eval`] computes it. Grammar and precedence follow fuzzylite (see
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

/// fuzzylite's tolerance for `≈` (`fuzzylite::macheps`).
pub const EPS: f64 = 1e-6;

/// `a ≈ b` as fuzzylite compares: equal, within [`EPS`], or both NaN.
pub fn is_eq(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() < EPS || (a.is_nan() && b.is_nan())
}

/// `a ≺ b`: less, and not ≈.
pub fn is_lt(a: f64, b: f64) -> bool {
    !is_eq(a, b) && a < b
}

/// `a ≻ b`: greater, and not ≈.
pub fn is_gt(a: f64, b: f64) -> bool {
    !is_eq(a, b) && a > b
}

/// `a ≼ b`.
pub fn is_le(a: f64, b: f64) -> bool {
    is_eq(a, b) || a < b
}

/// `a ≽ b`.
pub fn is_ge(a: f64, b: f64) -> bool {
    is_eq(a, b) || a > b
}

fn truth(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

impl Formula {
    /// The formula's value at argument `x`, reading variables through `var`.
    pub fn eval(&self, x: f64, var: &dyn Fn(VarRef) -> f64) -> f64 {
        self.expr.eval(x, var)
    }
}

impl Expr {
    /// The value of this subtree at argument `x`, reading variables through `var`.
    pub fn eval(&self, x: f64, var: &dyn Fn(VarRef) -> f64) -> f64 {
        match self {
            Expr::Num(v) => *v,
            Expr::X => x,
            Expr::Var(v) => var(*v),
            Expr::Unary(op, a) => {
                let a = a.eval(x, var);
                match op {
                    UnaryOp::Not => truth(!is_eq(a, 1.0)),
                    UnaryOp::Neg => -a,
                }
            }
            Expr::Binary(op, a, b) => {
                let (a, b) = (a.eval(x, var), b.eval(x, var));
                match op {
                    BinaryOp::Pow => a.powf(b),
                    BinaryOp::Mul => a * b,
                    BinaryOp::Div => a / b,
                    BinaryOp::Mod => a % b,
                    BinaryOp::Add => a + b,
                    BinaryOp::Sub => a - b,
                    BinaryOp::And => truth(is_eq(a, 1.0) && is_eq(b, 1.0)),
                    BinaryOp::Or => truth(is_eq(a, 1.0) || is_eq(b, 1.0)),
                }
            }
            Expr::Call(f, args) => {
                let a = args.first().map_or(f64::NAN, |e| e.eval(x, var));
                let b = args.get(1).map_or(f64::NAN, |e| e.eval(x, var));
                f.apply(a, b)
            }
        }
    }
}

impl Builtin {
    /// Number of arguments.
    pub fn arity(self) -> usize {
        use Builtin::*;
        match self {
            Atan2 | Eq | Fmod | Ge | Gt | Le | Lt | Max | Min | Neq | Pow => 2,
            _ => 1,
        }
    }

    /// The function's value (`b` is ignored by one-argument functions).
    pub fn apply(self, a: f64, b: f64) -> f64 {
        use Builtin::*;
        match self {
            Abs | Fabs => a.abs(),
            Acos => a.acos(),
            Asin => a.asin(),
            Atan => a.atan(),
            Atan2 => a.atan2(b),
            Ceil => a.ceil(),
            Cos => a.cos(),
            Cosh => a.cosh(),
            Eq => truth(is_eq(a, b)),
            Exp => a.exp(),
            Floor => a.floor(),
            Fmod => a % b,
            Ge => truth(is_ge(a, b)),
            Gt => truth(is_gt(a, b)),
            Le => truth(is_le(a, b)),
            Log => a.ln(),
            Log10 => a.log10(),
            Lt => truth(is_lt(a, b)),
            Max => a.max(b),
            Min => a.min(b),
            Neq => truth(!is_eq(a, b)),
            Pow => a.powf(b),
            Round => a.round(),
            Sin => a.sin(),
            Sinh => a.sinh(),
            Sqrt => a.sqrt(),
            Tan => a.tan(),
            Tanh => a.tanh(),
            Acosh => a.acosh(),
            Asinh => a.asinh(),
            Atanh => a.atanh(),
            Log1p => a.ln_1p(),
        }
    }
}
