//! The parser of fuzzylite's `Function` formulas: infix text to [`crate::ir::formula::Formula`].
//!
//! Grammar and precedence follow fuzzylite (`../shared/notes/fuzzy-general.md` §1): binary `^`
//! (right-associative, 90), `* / %` (80), `+ -` (70), `and` (60), `or` (50); unary `!` and `~`
//! (100). Nesting is bounded ([`MAX_DEPTH`]), so that no text overflows the stack.

use crate::ir::formula::{BinaryOp, Builtin, Expr, Formula, UnaryOp};
use crate::ir::VarRef;

/// What went wrong in [`parse`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FormulaErrorKind {
    /// A character or token that does not fit the grammar here.
    Syntax,
    /// A name that is neither `x` nor a variable (nor `nan` / `inf`).
    UnknownName,
    /// `name(` where `name` is not one of fuzzylite's functions.
    UnknownFunction,
    /// A function called with the wrong number of arguments.
    Arity,
}

/// A formula that does not parse: where (byte offsets within the formula's text) and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FormulaError {
    /// What kind of error.
    pub kind: FormulaErrorKind,
    /// Byte offset of the offending text within the formula's text.
    pub offset: usize,
    /// Its length in bytes (0 at the end of the text).
    pub len: usize,
    /// One-line message (lowercase, no trailing period).
    pub message: String,
}

impl std::fmt::Display for FormulaError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} (at byte {})", self.message, self.offset)
    }
}

impl std::error::Error for FormulaError {}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Tok<'a> {
    Num(f64),
    Name(&'a str),
    Op(char),
    LParen,
    RParen,
    Comma,
    End,
}

/// The longest prefix of `s` that reads as a decimal number (`1`, `.5`, `2.`, `1e-3`), if any.
pub(crate) fn number_prefix(s: &str) -> usize {
    let b = s.as_bytes();
    let mut i = 0;
    let digits = |i: &mut usize| {
        let start = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i - start
    };
    let int = digits(&mut i);
    let mut frac = 0;
    if i < b.len() && b[i] == b'.' {
        let save = i;
        i += 1;
        frac = digits(&mut i);
        if int == 0 && frac == 0 {
            i = save;
        }
    }
    if int == 0 && frac == 0 {
        return 0;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        if digits(&mut j) > 0 {
            i = j;
        }
    }
    i
}

fn is_name_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_' || c == b'.'
}

struct Lexer<'a> {
    text: &'a str,
    pos: usize,
}

impl<'a> Lexer<'a> {
    /// The next token and its byte range.
    fn next(&mut self) -> Result<(Tok<'a>, usize, usize), FormulaError> {
        let b = self.text.as_bytes();
        while self.pos < b.len() && b[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let start = self.pos;
        if start >= b.len() {
            return Ok((Tok::End, start, start));
        }
        let c = b[start];
        let tok = match c {
            b'(' => Tok::LParen,
            b')' => Tok::RParen,
            b',' => Tok::Comma,
            b'^' | b'*' | b'/' | b'%' | b'+' | b'-' | b'!' | b'~' => Tok::Op(c as char),
            _ if is_name_char(c) => {
                let mut end = start;
                while end < b.len() && is_name_char(b[end]) {
                    end += 1;
                }
                // A number may continue with an exponent sign (`1e-3`).
                let n = number_prefix(&self.text[start..]);
                let end = end.max(start + n);
                let word = &self.text[start..end];
                self.pos = end;
                return Ok(if n == word.len() {
                    match word.parse::<f64>() {
                        Ok(v) => (Tok::Num(v), start, end),
                        Err(_) => (Tok::Name(word), start, end),
                    }
                } else {
                    (Tok::Name(word), start, end)
                });
            }
            _ => {
                let len = self.text[start..].chars().next().map_or(1, char::len_utf8);
                return Err(FormulaError {
                    kind: FormulaErrorKind::Syntax,
                    offset: start,
                    len,
                    message: format!("unexpected character `{}`", &self.text[start..start + len]),
                });
            }
        };
        self.pos = start + 1;
        Ok((tok, start, start + 1))
    }
}

struct Parser<'a, 'r> {
    lexer: Lexer<'a>,
    peeked: (Tok<'a>, usize, usize),
    resolve: &'r dyn Fn(&str) -> Option<VarRef>,
    depth: usize,
}

/// Nesting deeper than this is refused (so that no input can exhaust the stack).
/// Deepest nesting of parentheses and unary operators a formula may have.
pub const MAX_DEPTH: usize = 200;

fn syntax(offset: usize, len: usize, message: impl Into<String>) -> FormulaError {
    FormulaError { kind: FormulaErrorKind::Syntax, offset, len, message: message.into() }
}

fn binary_op(tok: Tok<'_>) -> Option<(BinaryOp, u8)> {
    Some(match tok {
        Tok::Op('^') => (BinaryOp::Pow, 90),
        Tok::Op('*') => (BinaryOp::Mul, 80),
        Tok::Op('/') => (BinaryOp::Div, 80),
        Tok::Op('%') => (BinaryOp::Mod, 80),
        Tok::Op('+') => (BinaryOp::Add, 70),
        Tok::Op('-') => (BinaryOp::Sub, 70),
        Tok::Name("and") => (BinaryOp::And, 60),
        Tok::Name("or") => (BinaryOp::Or, 50),
        _ => return None,
    })
}

impl<'a> Parser<'a, '_> {
    fn bump(&mut self) -> Result<(Tok<'a>, usize, usize), FormulaError> {
        let next = self.lexer.next()?;
        Ok(std::mem::replace(&mut self.peeked, next))
    }

    fn expr(&mut self, min_prec: u8) -> Result<Expr, FormulaError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            let (_, s, e) = self.peeked;
            return Err(syntax(s, e - s, "the formula nests too deeply"));
        }
        let mut lhs = self.unary()?;
        while let Some((op, prec)) = binary_op(self.peeked.0) {
            if prec < min_prec {
                break;
            }
            self.bump()?;
            // `^` is right-associative; the others left-associative.
            let next = if op == BinaryOp::Pow { prec } else { prec + 1 };
            let rhs = self.expr(next)?;
            lhs = Expr::Binary(op, Box::new(lhs), Box::new(rhs));
        }
        self.depth -= 1;
        Ok(lhs)
    }

    fn unary(&mut self) -> Result<Expr, FormulaError> {
        let op = match self.peeked.0 {
            Tok::Op('!') => UnaryOp::Not,
            Tok::Op('~') => UnaryOp::Neg,
            _ => return self.primary(),
        };
        self.bump()?;
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            let (_, s, e) = self.peeked;
            return Err(syntax(s, e - s, "the formula nests too deeply"));
        }
        let operand = self.unary()?;
        self.depth -= 1;
        Ok(Expr::Unary(op, Box::new(operand)))
    }

    fn expect_rparen(&mut self, open: usize) -> Result<(), FormulaError> {
        match self.bump()? {
            (Tok::RParen, _, _) => Ok(()),
            (_, s, e) => Err(syntax(s, e - s, format!("expected `)` to close the `(` at byte {open}"))),
        }
    }

    fn primary(&mut self) -> Result<Expr, FormulaError> {
        let (tok, s, e) = self.bump()?;
        match tok {
            Tok::Num(v) => Ok(Expr::Num(v)),
            Tok::LParen => {
                let inner = self.expr(0)?;
                self.expect_rparen(s)?;
                Ok(inner)
            }
            Tok::Name(name) if self.peeked.0 == Tok::LParen => {
                let Some(f) = Builtin::from_name(name) else {
                    return Err(FormulaError {
                        kind: FormulaErrorKind::UnknownFunction,
                        offset: s,
                        len: e - s,
                        message: format!("unknown function `{name}`"),
                    });
                };
                let (_, open, _) = self.bump()?;
                let mut args = Vec::new();
                if self.peeked.0 != Tok::RParen {
                    loop {
                        args.push(self.expr(0)?);
                        if self.peeked.0 != Tok::Comma {
                            break;
                        }
                        self.bump()?;
                    }
                }
                let (_, _, close) = self.peeked;
                self.expect_rparen(open)?;
                if args.len() != f.arity() {
                    return Err(FormulaError {
                        kind: FormulaErrorKind::Arity,
                        offset: s,
                        len: close - s,
                        message: format!(
                            "`{name}` takes {} argument{}, not {}",
                            f.arity(),
                            if f.arity() == 1 { "" } else { "s" },
                            args.len()
                        ),
                    });
                }
                Ok(Expr::Call(f, args))
            }
            Tok::Name("x") => Ok(Expr::X),
            Tok::Name(name) => match (self.resolve)(name) {
                Some(v) => Ok(Expr::Var(v)),
                None => match name {
                    "nan" => Ok(Expr::Num(f64::NAN)),
                    "inf" => Ok(Expr::Num(f64::INFINITY)),
                    _ => Err(FormulaError {
                        kind: FormulaErrorKind::UnknownName,
                        offset: s,
                        len: e - s,
                        message: format!("`{name}` is neither `x` nor a variable"),
                    }),
                },
            },
            Tok::Op('-') => Err(syntax(s, e - s, "fuzzylite has no unary minus: write `~` to negate")),
            Tok::End => Err(syntax(s, 0, "the formula ends where an operand was expected")),
            _ => Err(syntax(s, e - s, format!("expected an operand, found `{}`", &self.lexer.text[s..e]))),
        }
    }
}

/// Parses fuzzylite's infix formula `text`; names other than `x` and the built-in functions
/// are looked up with `resolve`. Names are case-sensitive; `nan` and `inf` are numbers unless
/// `resolve` knows them. There is no unary minus (fuzzylite's negation is `~`).
/// [`Formula::text`] is `text` trimmed.
pub fn parse(text: &str, resolve: &dyn Fn(&str) -> Option<VarRef>) -> Result<Formula, FormulaError> {
    let mut lexer = Lexer { text, pos: 0 };
    let first = lexer.next()?;
    let mut p = Parser { lexer, peeked: first, resolve, depth: 0 };
    let expr = p.expr(0)?;
    match p.peeked {
        (Tok::End, _, _) => Ok(Formula { text: text.trim().to_string(), expr }),
        (Tok::RParen, s, e) => Err(syntax(s, e - s, "`)` without a matching `(`")),
        (_, s, e) => Err(syntax(s, e - s, format!("expected an operator, found `{}`", &text[s..e]))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars(name: &str) -> Option<VarRef> {
        match name {
            "in1" => Some(VarRef::Input(0)),
            "out.a" => Some(VarRef::Output(0)),
            _ => None,
        }
    }

    fn ev(text: &str) -> f64 {
        let f = parse(text, &vars).unwrap();
        let var = |v: VarRef| if v == VarRef::Input(0) { 10.0 } else { 100.0 };
        crate::analysis::formula::value(&f.expr, 2.0, &var, crate::analysis::compare::Cmp::TOLERANT)
    }

    #[test]
    fn precedence_and_associativity() {
        assert_eq!(ev("1 + 2 * 3"), 7.0);
        assert_eq!(ev("(1 + 2) * 3"), 9.0);
        assert_eq!(ev("2 ^ 3 ^ 2"), 512.0);
        assert_eq!(ev("10 - 4 - 3"), 3.0);
        assert_eq!(ev("16 / 4 / 2"), 2.0);
        assert_eq!(ev("7 % 4 * 2"), 6.0);
        assert_eq!(ev("~x ^ 2"), 4.0);
        assert_eq!(ev("~x + 1"), -1.0);
        assert_eq!(ev("1 or 0 and 0"), 1.0);
        assert_eq!(ev("(1 or 0) and 0"), 0.0);
        assert_eq!(ev("!0"), 1.0);
        assert_eq!(ev("!!1"), 1.0);
        assert_eq!(ev("1 + 1 and 1"), 0.0);
    }

    #[test]
    fn names_numbers_and_functions() {
        assert_eq!(ev("x * in1 + out.a"), 120.0);
        assert_eq!(ev("1e-3 * 1000 + .5 + 2."), 3.5);
        assert_eq!(ev("max(x, 3) + min(in1, 1) + pow(2, 3)"), 12.0);
        assert_eq!(ev("lt(x, 3) + eq(x, 2.0000001) + gt(x, 3)"), 2.0);
        assert_eq!(ev("sin(0) + abs(~3) + round(2.5) + atan2(0, 1)"), 6.0);
        assert!(ev("nan").is_nan());
        assert_eq!(ev("~inf"), f64::NEG_INFINITY);
        let f = parse("  sin(in1)/in1 ", &vars).unwrap();
        assert_eq!(f.text, "sin(in1)/in1");
        assert_eq!(
            f.expr,
            Expr::Binary(
                BinaryOp::Div,
                Box::new(Expr::Call(Builtin::Sin, vec![Expr::Var(VarRef::Input(0))])),
                Box::new(Expr::Var(VarRef::Input(0)))
            )
        );
        for (name, b) in Builtin::ALL {
            assert_eq!(Builtin::from_name(name), Some(b));
            assert_eq!(b.name(), name);
        }
        assert_eq!(Builtin::from_name("Sin"), None);
    }

    fn err(text: &str) -> (FormulaErrorKind, usize, usize) {
        let e = parse(text, &vars).unwrap_err();
        (e.kind, e.offset, e.len)
    }

    #[test]
    fn errors_point_at_the_offending_text() {
        use FormulaErrorKind::*;
        assert_eq!(err("x + y"), (UnknownName, 4, 1));
        assert_eq!(err("X"), (UnknownName, 0, 1));
        assert_eq!(err("foo(x)"), (UnknownFunction, 0, 3));
        assert_eq!(err("max(x)"), (Arity, 0, 6));
        assert_eq!(err("sin(x, 1)"), (Arity, 0, 9));
        assert_eq!(err("x +"), (Syntax, 3, 0));
        assert_eq!(err(""), (Syntax, 0, 0));
        assert_eq!(err("(x + 1"), (Syntax, 6, 0));
        assert_eq!(err("x + 1)"), (Syntax, 5, 1));
        assert_eq!(err("x 1"), (Syntax, 2, 1));
        assert_eq!(err("-x"), (Syntax, 0, 1));
        assert_eq!(err("x $ 1"), (Syntax, 2, 1));
        assert_eq!(err("x + é"), (Syntax, 4, 2));
        assert_eq!(err("x + *"), (Syntax, 4, 1));
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        let deep = "(".repeat(100_000) + "x" + &")".repeat(100_000);
        assert_eq!(parse(&deep, &vars).unwrap_err().kind, FormulaErrorKind::Syntax);
        let nots = "!".repeat(100_000) + "x";
        assert!(parse(&nots, &vars).is_err());
        let pows = "x^".repeat(100_000) + "x";
        assert!(parse(&pows, &vars).is_err());
        assert!(parse(&"(x)+".repeat(150), &vars).is_err());
        assert!(parse(&("(x)+".repeat(150) + "x"), &vars).is_ok());
    }
}
