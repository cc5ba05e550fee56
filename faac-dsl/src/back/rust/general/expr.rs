//! A small scalar expression IR with ONE definition and two readings: [`E::eval`] computes it
//! at generation time (the `const` tables of output memberships at the sample points) and
//! [`E::tokens`] emits it as branch-free Rust (data-dependent choices are the generated
//! module's `sel`, tolerant comparisons its `feq`/`flt`/… helpers). Every shape, hedge,
//! Tsukamoto value and `Function` formula is written once as an `E`, so the tables and the
//! emitted code cannot drift apart. The `T*` comparisons are the system's: fuzzylite's tolerant
//! ones under tolerant semantics, exact ones otherwise, resolved by the `tolerant` flag of
//! [`E::eval`] and of [`Ctx`].

use proc_macro2::{Literal, TokenStream};
use quote::quote;

use crate::analysis::compare::Cmp as Semantic;
use crate::ir::formula::{BinaryOp, Builtin, Expr, UnaryOp};
use crate::ir::VarRef;

/// A scalar expression in the argument `x`, the inputs' values and the outputs' crisp values.
#[derive(Debug, Clone, PartialEq)]
pub enum E {
    /// A constant.
    C(f64),
    /// The argument.
    X,
    /// Input `i`'s value (after lock-range).
    In(usize),
    /// Output `i`'s current crisp value.
    Out(usize),
    /// A local variable of the generated function.
    Local(String),
    /// `-a`.
    Neg(Box<E>),
    /// A binary operation.
    Bin(Op, Box<E>, Box<E>),
    /// A one-argument function.
    Call(Fun, Box<E>),
    /// `c ? a : b` (bit-mask select: both sides are computed).
    Sel(Box<B>, Box<E>, Box<E>),
}

/// Binary operations (`Min`/`Max` are Rust's `f64::min`/`max`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    Pow,
    Min,
    Max,
    Atan2,
    /// fuzzylite's `Op::min`: NaN if either operand is NaN.
    NMin,
    /// fuzzylite's `Op::max`: NaN if either operand is NaN.
    NMax,
}

/// One-argument functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fun {
    Exp,
    Abs,
    Sqrt,
    Ln,
    Log10,
    Ln1p,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Asinh,
    Acosh,
    Atanh,
    Ceil,
    Floor,
    Round,
}

/// Comparisons; `T*` are the system's (tolerant, ε = 1e-6, or exact), the others always exact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cmp {
    TEq,
    TLt,
    TGt,
    TLe,
    TGe,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
}

/// A boolean condition.
#[derive(Debug, Clone, PartialEq)]
pub enum B {
    Lit(bool),
    /// A `bool` local of the generated function.
    Flag(String),
    Cmp(Cmp, E, E),
    IsNan(E),
    And(Box<B>, Box<B>),
    Or(Box<B>, Box<B>),
    Not(Box<B>),
}

/// A float literal as tokens that read back to the same bits.
pub fn lit(v: f64) -> TokenStream {
    if v.is_nan() {
        quote!(f64::NAN)
    } else if v == f64::INFINITY {
        quote!(f64::INFINITY)
    } else if v == f64::NEG_INFINITY {
        quote!(f64::NEG_INFINITY)
    } else if v.is_sign_negative() {
        let l = Literal::f64_suffixed(-v);
        quote!((-#l))
    } else {
        let l = Literal::f64_suffixed(v);
        quote!(#l)
    }
}

/// How `x` is spelled in the emitted code, and the system's comparisons.
pub struct Ctx<'a> {
    /// The argument.
    pub x: &'a TokenStream,
    /// True if the `T*` comparisons are fuzzylite's tolerant ones.
    pub tolerant: bool,
}

pub fn c(v: f64) -> E {
    E::C(v)
}
pub fn x() -> E {
    E::X
}

fn bin(op: Op, a: E, b: E) -> E {
    let e = E::Bin(op, Box::new(a), Box::new(b));
    if let E::Bin(_, a, b) = &e {
        if matches!((&**a, &**b), (E::C(_), E::C(_))) {
            return E::C(e.eval(0.0, false));
        }
    }
    e
}
pub fn add(a: E, b: E) -> E {
    bin(Op::Add, a, b)
}
pub fn sub(a: E, b: E) -> E {
    bin(Op::Sub, a, b)
}
pub fn mul(a: E, b: E) -> E {
    bin(Op::Mul, a, b)
}
pub fn div(a: E, b: E) -> E {
    bin(Op::Div, a, b)
}
pub fn fmin(a: E, b: E) -> E {
    bin(Op::Min, a, b)
}
pub fn fmax(a: E, b: E) -> E {
    bin(Op::Max, a, b)
}
pub fn nmin_e(a: E, b: E) -> E {
    bin(Op::NMin, a, b)
}
pub fn nmax_e(a: E, b: E) -> E {
    bin(Op::NMax, a, b)
}
pub fn local(name: &str) -> E {
    E::Local(name.to_string())
}
/// NaN if either is NaN, else the smaller.
pub fn nmin(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}
/// NaN if either is NaN, else the larger.
pub fn nmax(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}
pub fn pow(a: E, b: E) -> E {
    bin(Op::Pow, a, b)
}
pub fn neg(a: E) -> E {
    match a {
        E::C(v) => E::C(-v),
        a => E::Neg(Box::new(a)),
    }
}
pub fn call(f: Fun, a: E) -> E {
    match a {
        E::C(v) => E::C(f.apply(v)),
        a => E::Call(f, Box::new(a)),
    }
}
pub fn sel(cond: B, a: E, b: E) -> E {
    match cond {
        B::Lit(true) => a,
        B::Lit(false) => b,
        cond if a == b => {
            let _ = cond;
            a
        }
        cond => E::Sel(Box::new(cond), Box::new(a), Box::new(b)),
    }
}
pub fn cmp(op: Cmp, a: E, b: E) -> B {
    if let (E::C(u), E::C(v), false) = (&a, &b, op.is_systems()) {
        return B::Lit(op.apply(*u, *v, false));
    }
    B::Cmp(op, a, b)
}
pub fn and(a: B, b: B) -> B {
    match (a, b) {
        (B::Lit(false), _) | (_, B::Lit(false)) => B::Lit(false),
        (B::Lit(true), b) => b,
        (a, B::Lit(true)) => a,
        (a, b) => B::And(Box::new(a), Box::new(b)),
    }
}
pub fn or(a: B, b: B) -> B {
    match (a, b) {
        (B::Lit(true), _) | (_, B::Lit(true)) => B::Lit(true),
        (B::Lit(false), b) => b,
        (a, B::Lit(false)) => a,
        (a, b) => B::Or(Box::new(a), Box::new(b)),
    }
}
pub fn not(a: B) -> B {
    match a {
        B::Lit(v) => B::Lit(!v),
        a => B::Not(Box::new(a)),
    }
}
pub fn is_nan(a: E) -> B {
    match a {
        E::C(v) => B::Lit(v.is_nan()),
        a => B::IsNan(a),
    }
}
/// 1 if `b` else 0.
pub fn truth(b: B) -> E {
    sel(b, c(1.0), c(0.0))
}

impl Fun {
    pub fn apply(self, a: f64) -> f64 {
        use Fun::*;
        match self {
            Exp => a.exp(),
            Abs => a.abs(),
            Sqrt => a.sqrt(),
            Ln => a.ln(),
            Log10 => a.log10(),
            Ln1p => a.ln_1p(),
            Sin => a.sin(),
            Cos => a.cos(),
            Tan => a.tan(),
            Asin => a.asin(),
            Acos => a.acos(),
            Atan => a.atan(),
            Sinh => a.sinh(),
            Cosh => a.cosh(),
            Tanh => a.tanh(),
            Asinh => a.asinh(),
            Acosh => a.acosh(),
            Atanh => a.atanh(),
            Ceil => a.ceil(),
            Floor => a.floor(),
            Round => a.round(),
        }
    }

    fn method(self) -> TokenStream {
        use Fun::*;
        match self {
            Exp => quote!(exp),
            Abs => quote!(abs),
            Sqrt => quote!(sqrt),
            Ln => quote!(ln),
            Log10 => quote!(log10),
            Ln1p => quote!(ln_1p),
            Sin => quote!(sin),
            Cos => quote!(cos),
            Tan => quote!(tan),
            Asin => quote!(asin),
            Acos => quote!(acos),
            Atan => quote!(atan),
            Sinh => quote!(sinh),
            Cosh => quote!(cosh),
            Tanh => quote!(tanh),
            Asinh => quote!(asinh),
            Acosh => quote!(acosh),
            Atanh => quote!(atanh),
            Ceil => quote!(ceil),
            Floor => quote!(floor),
            Round => quote!(round),
        }
    }
}

impl Cmp {
    /// True for the system's comparisons (`T*`), whose meaning depends on the semantics.
    pub fn is_systems(self) -> bool {
        matches!(self, Cmp::TEq | Cmp::TLt | Cmp::TGt | Cmp::TLe | Cmp::TGe)
    }

    /// The comparison's value; `tolerant` decides the `T*` ones.
    pub fn apply(self, a: f64, b: f64, tolerant: bool) -> bool {
        let s = Semantic { tolerant };
        match self {
            Cmp::TEq => s.eq(a, b),
            Cmp::TLt => s.lt(a, b),
            Cmp::TGt => s.gt(a, b),
            Cmp::TLe => s.le(a, b),
            Cmp::TGe => s.ge(a, b),
            Cmp::Lt => a < b,
            Cmp::Le => a <= b,
            Cmp::Gt => a > b,
            Cmp::Ge => a >= b,
            Cmp::Eq => a == b,
        }
    }
}

impl E {
    /// The value at argument `x` (variables read as NaN: only variable-free expressions are
    /// evaluated at generation time); `tolerant` decides the `T*` comparisons.
    pub fn eval(&self, x: f64, tolerant: bool) -> f64 {
        match self {
            E::C(v) => *v,
            E::X => x,
            E::In(_) | E::Out(_) | E::Local(_) => f64::NAN,
            E::Neg(a) => -a.eval(x, tolerant),
            E::Bin(op, a, b) => {
                let (a, b) = (a.eval(x, tolerant), b.eval(x, tolerant));
                match op {
                    Op::Add => a + b,
                    Op::Sub => a - b,
                    Op::Mul => a * b,
                    Op::Div => a / b,
                    Op::Rem => a % b,
                    Op::Pow => a.powf(b),
                    Op::Min => a.min(b),
                    Op::Max => a.max(b),
                    Op::Atan2 => a.atan2(b),
                    Op::NMin => nmin(a, b),
                    Op::NMax => nmax(a, b),
                }
            }
            E::Call(f, a) => f.apply(a.eval(x, tolerant)),
            E::Sel(cond, a, b) => {
                let (a, b) = (a.eval(x, tolerant), b.eval(x, tolerant));
                if cond.eval(x, tolerant) {
                    a
                } else {
                    b
                }
            }
        }
    }

    /// True if the expression reads no variable (it can be tabulated).
    pub fn is_static(&self) -> bool {
        match self {
            E::C(_) | E::X => true,
            E::In(_) | E::Out(_) | E::Local(_) => false,
            E::Neg(a) | E::Call(_, a) => a.is_static(),
            E::Bin(_, a, b) => a.is_static() && b.is_static(),
            E::Sel(cond, a, b) => cond.is_static() && a.is_static() && b.is_static(),
        }
    }

    /// True if the expression reads `x`.
    pub fn reads_x(&self) -> bool {
        match self {
            E::X => true,
            E::C(_) | E::In(_) | E::Out(_) | E::Local(_) => false,
            E::Neg(a) | E::Call(_, a) => a.reads_x(),
            E::Bin(_, a, b) => a.reads_x() || b.reads_x(),
            E::Sel(cond, a, b) => cond.reads_x() || a.reads_x() || b.reads_x(),
        }
    }

    /// The expression with `x` replaced by `by`.
    pub fn subst_x(&self, by: &E) -> E {
        match self {
            E::X => by.clone(),
            E::C(_) | E::In(_) | E::Out(_) | E::Local(_) => self.clone(),
            E::Neg(a) => neg(a.subst_x(by)),
            E::Call(f, a) => call(*f, a.subst_x(by)),
            E::Bin(op, a, b) => bin(*op, a.subst_x(by), b.subst_x(by)),
            E::Sel(cond, a, b) => sel(cond.subst_x(by), a.subst_x(by), b.subst_x(by)),
        }
    }

    /// Branch-free Rust tokens (a parenthesised expression of type `f64`).
    pub fn tokens(&self, cx: &Ctx) -> TokenStream {
        match self {
            E::C(v) => lit(*v),
            E::X => {
                let x = cx.x;
                quote!(#x)
            }
            E::In(i) => {
                let v = quote::format_ident!("v{}", *i);
                quote!(#v)
            }
            E::Out(i) => {
                let i = Literal::usize_unsuffixed(*i);
                quote!(self.value[#i])
            }
            E::Local(name) => {
                let v = quote::format_ident!("{}", name);
                quote!(#v)
            }
            E::Neg(a) => {
                let a = a.tokens(cx);
                quote!((-#a))
            }
            E::Bin(op, a, rhs) => {
                let (a, b) = (a.tokens(cx), rhs.tokens(cx));
                match op {
                    Op::Add => quote!((#a + #b)),
                    Op::Sub => quote!((#a - #b)),
                    Op::Mul => quote!((#a * #b)),
                    Op::Div => quote!((#a / #b)),
                    Op::Rem => quote!((#a % #b)),
                    Op::Pow => quote!(f64::powf(#a, #b)),
                    Op::Min => quote!(f64::min(#a, #b)),
                    Op::Max => quote!(f64::max(#a, #b)),
                    Op::Atan2 => quote!(f64::atan2(#a, #b)),
                    Op::NMin => quote!(nmin(#a, #b)),
                    Op::NMax => quote!(nmax(#a, #b)),
                }
            }
            E::Call(f, a) => {
                let (m, a) = (f.method(), a.tokens(cx));
                quote!(f64::#m(#a))
            }
            E::Sel(cond, a, b) => {
                let (cond, a, b) = (cond.tokens(cx), a.tokens(cx), b.tokens(cx));
                quote!(sel(#cond, #a, #b))
            }
        }
    }
}

impl B {
    /// The condition's value at argument `x` (see [`E::eval`]).
    pub fn eval(&self, x: f64, tolerant: bool) -> bool {
        match self {
            B::Lit(v) => *v,
            B::Flag(_) => false,
            B::Cmp(op, a, b) => op.apply(a.eval(x, tolerant), b.eval(x, tolerant), tolerant),
            B::IsNan(a) => a.eval(x, tolerant).is_nan(),
            B::And(a, b) => a.eval(x, tolerant) & b.eval(x, tolerant),
            B::Or(a, b) => a.eval(x, tolerant) | b.eval(x, tolerant),
            B::Not(a) => !a.eval(x, tolerant),
        }
    }

    fn is_static(&self) -> bool {
        match self {
            B::Lit(_) => true,
            B::Flag(_) => false,
            B::Cmp(_, a, b) => a.is_static() && b.is_static(),
            B::IsNan(a) => a.is_static(),
            B::And(a, b) | B::Or(a, b) => a.is_static() && b.is_static(),
            B::Not(a) => a.is_static(),
        }
    }

    fn reads_x(&self) -> bool {
        match self {
            B::Lit(_) | B::Flag(_) => false,
            B::Cmp(_, a, b) => a.reads_x() || b.reads_x(),
            B::IsNan(a) => a.reads_x(),
            B::And(a, b) | B::Or(a, b) => a.reads_x() || b.reads_x(),
            B::Not(a) => a.reads_x(),
        }
    }

    fn subst_x(&self, by: &E) -> B {
        match self {
            B::Lit(_) | B::Flag(_) => self.clone(),
            B::Cmp(op, a, b) => cmp(*op, a.subst_x(by), b.subst_x(by)),
            B::IsNan(a) => is_nan(a.subst_x(by)),
            B::And(a, b) => and(a.subst_x(by), b.subst_x(by)),
            B::Or(a, b) => or(a.subst_x(by), b.subst_x(by)),
            B::Not(a) => not(a.subst_x(by)),
        }
    }

    /// Tokens of type `bool`, combined with the non-short-circuit `&`, `|`, `!`.
    pub fn tokens(&self, cx: &Ctx) -> TokenStream {
        match self {
            B::Lit(true) => quote!(true),
            B::Lit(false) => quote!(false),
            B::Flag(name) => {
                let v = quote::format_ident!("{}", name);
                quote!(#v)
            }
            B::Cmp(op, a, b) => {
                let (a, b) = (a.tokens(cx), b.tokens(cx));
                match (op, cx.tolerant) {
                    (Cmp::TEq, true) => quote!(feq(#a, #b)),
                    (Cmp::TLt, true) => quote!(flt(#a, #b)),
                    (Cmp::TGt, true) => quote!(fgt(#a, #b)),
                    (Cmp::TLe, true) => quote!(fle(#a, #b)),
                    (Cmp::TGe, true) => quote!(fge(#a, #b)),
                    (Cmp::TEq, false) => quote!((#a == #b)),
                    (Cmp::TLt, false) => quote!((#a < #b)),
                    (Cmp::TGt, false) => quote!((#a > #b)),
                    (Cmp::TLe, false) => quote!((#a <= #b)),
                    (Cmp::TGe, false) => quote!((#a >= #b)),
                    (Cmp::Lt, _) => quote!((#a < #b)),
                    (Cmp::Le, _) => quote!((#a <= #b)),
                    (Cmp::Gt, _) => quote!((#a > #b)),
                    (Cmp::Ge, _) => quote!((#a >= #b)),
                    (Cmp::Eq, _) => quote!((#a == #b)),
                }
            }
            B::IsNan(a) => {
                let a = a.tokens(cx);
                quote!(f64::is_nan(#a))
            }
            B::And(a, b) => {
                let (a, b) = (a.tokens(cx), b.tokens(cx));
                quote!((#a & #b))
            }
            B::Or(a, b) => {
                let (a, b) = (a.tokens(cx), b.tokens(cx));
                quote!((#a | #b))
            }
            B::Not(a) => {
                let a = a.tokens(cx);
                quote!((!#a))
            }
        }
    }
}

/// A `Function` formula as an expression (same operations, same order as `Expr::eval`).
pub fn from_formula(e: &Expr) -> E {
    match e {
        Expr::Num(v) => c(*v),
        Expr::X => x(),
        Expr::Var(VarRef::Input(i)) => E::In(*i),
        Expr::Var(VarRef::Output(i)) => E::Out(*i),
        Expr::Unary(UnaryOp::Not, a) => truth(not(cmp(Cmp::TEq, from_formula(a), c(1.0)))),
        Expr::Unary(UnaryOp::Neg, a) => neg(from_formula(a)),
        Expr::Binary(op, a, b) => {
            let (a, b) = (from_formula(a), from_formula(b));
            match op {
                BinaryOp::Pow => pow(a, b),
                BinaryOp::Mul => mul(a, b),
                BinaryOp::Div => div(a, b),
                BinaryOp::Mod => bin(Op::Rem, a, b),
                BinaryOp::Add => add(a, b),
                BinaryOp::Sub => sub(a, b),
                BinaryOp::And => truth(and(cmp(Cmp::TEq, a, c(1.0)), cmp(Cmp::TEq, b, c(1.0)))),
                BinaryOp::Or => truth(or(cmp(Cmp::TEq, a, c(1.0)), cmp(Cmp::TEq, b, c(1.0)))),
            }
        }
        Expr::Call(f, args) => {
            let a = args.first().map_or(c(f64::NAN), from_formula);
            let b = args.get(1).map_or(c(f64::NAN), from_formula);
            use Builtin::*;
            match f {
                Abs | Fabs => call(Fun::Abs, a),
                Acos => call(Fun::Acos, a),
                Asin => call(Fun::Asin, a),
                Atan => call(Fun::Atan, a),
                Atan2 => bin(Op::Atan2, a, b),
                Ceil => call(Fun::Ceil, a),
                Cos => call(Fun::Cos, a),
                Cosh => call(Fun::Cosh, a),
                Eq => truth(cmp(Cmp::TEq, a, b)),
                Exp => call(Fun::Exp, a),
                Floor => call(Fun::Floor, a),
                Fmod => bin(Op::Rem, a, b),
                Ge => truth(cmp(Cmp::TGe, a, b)),
                Gt => truth(cmp(Cmp::TGt, a, b)),
                Le => truth(cmp(Cmp::TLe, a, b)),
                Log => call(Fun::Ln, a),
                Log10 => call(Fun::Log10, a),
                Lt => truth(cmp(Cmp::TLt, a, b)),
                Max => fmax(a, b),
                Min => fmin(a, b),
                Neq => truth(not(cmp(Cmp::TEq, a, b))),
                Pow => pow(a, b),
                Round => call(Fun::Round, a),
                Sin => call(Fun::Sin, a),
                Sinh => call(Fun::Sinh, a),
                Sqrt => call(Fun::Sqrt, a),
                Tan => call(Fun::Tan, a),
                Tanh => call(Fun::Tanh, a),
                Acosh => call(Fun::Acosh, a),
                Asinh => call(Fun::Asinh, a),
                Atanh => call(Fun::Atanh, a),
                Log1p => call(Fun::Ln1p, a),
            }
        }
    }
}
