//! The unit algebra: unit expressions to an SI factor and a [`Dim`].

use crate::front::fz::ast::{Span, UnitExpr};
use crate::ir::schema::Dim;

/// A unit reduced to SI: value_SI = value_written · `factor`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiUnit {
    /// Multiplier to SI.
    pub factor: f64,
    /// Physical dimension.
    pub dim: Dim,
}

impl SiUnit {
    /// A plain number.
    pub const ONE: SiUnit = SiUnit { factor: 1.0, dim: Dim::NONE };
}

/// Why a unit expression could not be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UnitError {
    /// A name that is not a known unit.
    #[error("unknown unit `{0}`")]
    Unknown(String, Span),
    /// An exponent out of range, or a factor that overflows.
    #[error("unit power out of range")]
    Overflow(Span),
}

impl UnitError {
    /// Where the fault is.
    pub fn span(&self) -> Span {
        match self {
            UnitError::Unknown(_, s) | UnitError::Overflow(s) => s.clone(),
        }
    }
}

/// The known unit names.
pub const UNITS: &[(&str, f64, Dim)] = &[
    ("N", 1.0, Dim::FORCE),
    ("kN", 1e3, Dim::FORCE),
    ("m", 1.0, Dim::LENGTH),
    ("mm", 1e-3, Dim::LENGTH),
    ("um", 1e-6, Dim::LENGTH),
    ("s", 1.0, Dim::TIME),
    ("ms", 1e-3, Dim::TIME),
    ("kg", 1.0, Dim::MASS),
    ("g", 1e-3, Dim::MASS),
    ("J", 1.0, Dim::ENERGY),
    ("Hz", 1.0, Dim::new(0, 0, -1)),
    ("samples", 1.0, Dim::SAMPLES),
];

fn combine(a: Dim, b: Dim, sign: i8, span: &Span) -> Result<Dim, UnitError> {
    let f = |x: i8, y: i8| {
        y.checked_mul(sign).and_then(|y| x.checked_add(y)).ok_or(UnitError::Overflow(span.clone()))
    };
    Ok(Dim { kg: f(a.kg, b.kg)?, m: f(a.m, b.m)?, s: f(a.s, b.s)?, samples: a.samples || b.samples })
}

fn span_of(e: &UnitExpr) -> Span {
    match e {
        UnitExpr::Name(id) => id.span.clone(),
        UnitExpr::One(s) => s.clone(),
        UnitExpr::Chain(_, _, s) => s.clone(),
        UnitExpr::Pow(a, n) => span_of(a).start..n.span.end,
    }
}

/// The hint of a diagnostic about a unit: the unit names the language knows and how to combine
/// them.
pub fn known_units() -> String {
    let names: Vec<&str> = UNITS.iter().map(|u| u.0).collect();
    format!("known units: {} (combine with `*`, `·`, `/`, `^`)", names.join(", "))
}

/// Evaluates a unit expression.
pub fn eval(expr: &UnitExpr) -> Result<SiUnit, UnitError> {
    let checked = |u: SiUnit, span: Span| {
        if u.factor.is_finite() && u.factor != 0.0 {
            Ok(u)
        } else {
            Err(UnitError::Overflow(span))
        }
    };
    match expr {
        UnitExpr::Name(id) => UNITS
            .iter()
            .find(|(n, _, _)| *n == id.name)
            .map(|&(_, factor, dim)| SiUnit { factor, dim })
            .ok_or_else(|| UnitError::Unknown(id.name.clone(), id.span.clone())),
        UnitExpr::One(_) => Ok(SiUnit::ONE),
        UnitExpr::Chain(first, rest, span) => {
            let mut acc = eval(first)?;
            for (div, factor) in rest {
                let y = eval(factor)?;
                let (sign, f) = if *div { (-1, acc.factor / y.factor) } else { (1, acc.factor * y.factor) };
                acc = checked(SiUnit { factor: f, dim: combine(acc.dim, y.dim, sign, span)? }, span.clone())?;
            }
            Ok(acc)
        }
        UnitExpr::Pow(a, n) => {
            let x = eval(a)?;
            let span = span_of(expr);
            let k: i8 = n.text.parse().map_err(|_| UnitError::Overflow(n.span.clone()))?;
            let mul = |e: i8| e.checked_mul(k).ok_or(UnitError::Overflow(span.clone()));
            let dim = Dim { kg: mul(x.dim.kg)?, m: mul(x.dim.m)?, s: mul(x.dim.s)?, samples: x.dim.samples };
            checked(SiUnit { factor: x.factor.powi(i32::from(k)), dim }, span)
        }
    }
}

pub use crate::ir::schema::si_symbol;

/// A human name of a dimension for messages: `N (force)`, `kg (mass)`, `a plain number`.
pub fn dim_name(d: Dim) -> String {
    let described: &[(Dim, &str)] = &[
        (Dim::MASS, "mass"),
        (Dim::LENGTH, "length"),
        (Dim::TIME, "time"),
        (Dim::FORCE, "force"),
        (Dim::FORCE_RATE, "force rate"),
        (Dim::STIFFNESS, "stiffness"),
        (Dim::DAMPING, "damping"),
        (Dim::ENERGY, "energy"),
        (Dim::STIFFNESS_GAIN, "stiffness gain"),
        (Dim::new(0, 0, -1), "frequency"),
    ];
    if d == Dim::NONE {
        return "a plain number".to_string();
    }
    match described.iter().find(|(x, _)| *x == d) {
        Some((_, what)) => format!("{} ({what})", si_symbol(d)),
        None => si_symbol(d),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(text: &str) -> Result<SiUnit, UnitError> {
        let src = format!("params p {{ x = 1 {text} }}");
        let file =
            crate::front::fz::parse::parse(&src).map_err(|d| UnitError::Unknown(d.message.clone(), 0..0))?;
        match &file.items[..] {
            [crate::front::fz::ast::Item::Params(p)] => match &p.entries[0].value {
                crate::front::fz::ast::ParamLit::Scalar(q) => eval(&q.unit.as_ref().expect("unit").expr),
                crate::front::fz::ast::ParamLit::Range(_) => panic!("range"),
            },
            _ => panic!("one block"),
        }
    }

    #[test]
    fn base_units_convert_to_si() {
        assert_eq!(unit("ms").unwrap(), SiUnit { factor: 1e-3, dim: Dim::TIME });
        assert_eq!(unit("kN").unwrap().factor, 1e3);
        assert_eq!(unit("um").unwrap(), SiUnit { factor: 1e-6, dim: Dim::LENGTH });
        assert_eq!(unit("g").unwrap().dim, Dim::MASS);
        assert_eq!(unit("J").unwrap().dim, Dim::ENERGY);
        assert_eq!(unit("Hz").unwrap().dim, Dim::new(0, 0, -1));
        assert_eq!(unit("samples").unwrap().dim, Dim::SAMPLES);
    }

    #[test]
    fn compound_units() {
        assert_eq!(unit("N/s").unwrap().dim, Dim::FORCE_RATE);
        assert_eq!(unit("N*s/m").unwrap().dim, Dim::DAMPING);
        assert_eq!(unit("N·s/m").unwrap().dim, Dim::DAMPING);
        assert_eq!(unit("N/m").unwrap().dim, Dim::STIFFNESS);
        assert_eq!(unit("kg*m^2/s^2").unwrap().dim, Dim::ENERGY);
        assert_eq!(unit("s^-1").unwrap().dim, unit("Hz").unwrap().dim);
        assert_eq!(unit("1/s").unwrap().dim, unit("Hz").unwrap().dim);
        let mm2 = unit("mm^2").unwrap();
        assert!((mm2.factor - 1e-6).abs() < 1e-18);
        assert_eq!(mm2.dim, Dim::new(0, 2, 0));
    }

    #[test]
    fn quotients_associate_left() {
        let a = unit("N/m/N/s").unwrap();
        let b = unit("(N/m)/(N*s)").unwrap();
        assert_eq!(a, b);
        assert_eq!(a.dim, Dim::STIFFNESS_GAIN);
        assert_eq!(unit("kN/mm").unwrap().factor, 1e6);
    }

    #[test]
    fn unknown_and_overflowing_units_are_errors() {
        assert!(matches!(unit("lbf"), Err(UnitError::Unknown(n, _)) if n == "lbf"));
        assert!(matches!(unit("m^100*m^100"), Err(UnitError::Overflow(_))));
        assert!(matches!(unit("m^1000"), Err(UnitError::Overflow(_))));
        assert!(matches!(unit("um^99"), Err(UnitError::Overflow(_))));
    }

    #[test]
    fn dim_names() {
        assert_eq!(dim_name(Dim::FORCE), "N (force)");
        assert_eq!(dim_name(Dim::new(2, -1, 0)), "kg^2*m^-1");
    }
}
