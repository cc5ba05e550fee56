//! The value of a `Function` formula ([`crate::ir::formula`]), under a system's comparisons:
//! `and`, `or`, `!` and the functions `eq ge gt le lt neq` compare with [`Cmp`] (tolerant under
//! fuzzylite's semantics, exact otherwise). The evaluator computes formulas with it, and the
//! generator folds constant calls with [`apply`], so both give the same value.

use super::compare::Cmp;
use crate::ir::formula::{BinaryOp, Builtin, Expr, UnaryOp};
use crate::ir::VarRef;

fn truth(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

/// The value of `expr` at argument `x`, reading variables through `var`.
pub fn value(expr: &Expr, x: f64, var: &dyn Fn(VarRef) -> f64, cmp: Cmp) -> f64 {
    match expr {
        Expr::Num(v) => *v,
        Expr::X => x,
        Expr::Var(v) => var(*v),
        Expr::Unary(op, a) => {
            let a = value(a, x, var, cmp);
            match op {
                UnaryOp::Not => truth(!cmp.eq(a, 1.0)),
                UnaryOp::Neg => -a,
            }
        }
        Expr::Binary(op, a, b) => {
            let (a, b) = (value(a, x, var, cmp), value(b, x, var, cmp));
            binary(*op, a, b, cmp)
        }
        Expr::Call(f, args) => {
            let a = args.first().map_or(f64::NAN, |e| value(e, x, var, cmp));
            let b = args.get(1).map_or(f64::NAN, |e| value(e, x, var, cmp));
            apply(*f, a, b, cmp)
        }
    }
}

/// A binary operator on two values.
pub fn binary(op: BinaryOp, a: f64, b: f64, cmp: Cmp) -> f64 {
    match op {
        BinaryOp::Pow => a.powf(b),
        BinaryOp::Mul => a * b,
        BinaryOp::Div => a / b,
        BinaryOp::Mod => a % b,
        BinaryOp::Add => a + b,
        BinaryOp::Sub => a - b,
        BinaryOp::And => truth(cmp.eq(a, 1.0) && cmp.eq(b, 1.0)),
        BinaryOp::Or => truth(cmp.eq(a, 1.0) || cmp.eq(b, 1.0)),
    }
}

/// A built-in function's value (`b` is ignored by one-argument functions).
pub fn apply(f: Builtin, a: f64, b: f64, cmp: Cmp) -> f64 {
    use Builtin::*;
    match f {
        Abs | Fabs => a.abs(),
        Acos => a.acos(),
        Asin => a.asin(),
        Atan => a.atan(),
        Atan2 => a.atan2(b),
        Ceil => a.ceil(),
        Cos => a.cos(),
        Cosh => a.cosh(),
        Eq => truth(cmp.eq(a, b)),
        Exp => a.exp(),
        Floor => a.floor(),
        Fmod => a % b,
        Ge => truth(cmp.ge(a, b)),
        Gt => truth(cmp.gt(a, b)),
        Le => truth(cmp.le(a, b)),
        Log => a.ln(),
        Log10 => a.log10(),
        Lt => truth(cmp.lt(a, b)),
        Max => a.max(b),
        Min => a.min(b),
        Neq => truth(!cmp.eq(a, b)),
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
