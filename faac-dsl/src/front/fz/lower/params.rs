//! Parameters: blocks of schema parameters and fixed values, checked and converted to SI.

use super::error::{Declared, Duplicated, End, LowerError, NameKind, ParamError, Quantity};
use super::{BlockInfo, Lowerer};
use crate::front::fz::ast::{self, Ident, ParamLit};
use crate::ir::schema::{self, Domain, Kind, ParamSpec};
use crate::ir::{self, ParamValue};

impl Lowerer {
    /// Lowers every parameter block (a name declared twice keeps the first); an entry that fails
    /// its checks is left out and remembered as failed.
    pub(super) fn params(&mut self, file: &ast::File) {
        let decls =
            file.items.iter().filter_map(|i| if let ast::Item::Params(b) = i { Some(b) } else { None });
        let (kept, index) = self.declarations(Declared::Block, decls, |b| &b.name);
        self.block_index = index;
        for b in kept {
            let mut info = BlockInfo {
                block: ir::ParamBlock { name: b.name.name.clone(), entries: Vec::new() },
                spans: Vec::new(),
                failed: Vec::new(),
                choices: Vec::new(),
            };
            let mut seen: Vec<&Ident> = Vec::new();
            for e in &b.entries {
                if let Some(prev) = seen.iter().find(|p| p.name == e.key.name) {
                    let what =
                        Duplicated::BlockEntry { param: e.key.name.clone(), block: b.name.name.clone() };
                    self.duplicate(what, &prev.span, &e.key.span);
                    continue;
                }
                seen.push(&e.key);
                match self.param_value(&e.key, &e.value) {
                    Some(v) => {
                        if let Some(c) = &e.choice {
                            info.choices.extend(self.choice(&b.name.name, e, c, v));
                        }
                        info.block.entries.push(ir::Param { name: e.key.name.clone(), value: v });
                        info.spans.push(e.span.clone());
                    }
                    None => info.failed.push(e.key.name.clone()),
                }
            }
            self.blocks.push(info);
        }
    }

    /// Checks one parameter value against the schema and converts it to SI.
    pub(super) fn param_value(&mut self, key: &Ident, lit: &ParamLit) -> Option<ParamValue> {
        let Some(spec) = schema::param(&key.name) else {
            self.unknown(NameKind::Parameter, key, schema::PARAMS.iter().map(|p| p.name.to_string()));
            return None;
        };
        let (unit, numbers): (Option<&ast::Unit>, Vec<&ast::Number>) = match (lit, spec.kind) {
            (ParamLit::Scalar(q), Kind::Scalar) => (q.unit.as_ref(), vec![&q.number]),
            (ParamLit::Range(r), Kind::Range) => (r.unit.as_ref(), vec![&r.lo, &r.hi]),
            (_, want) => {
                let (param, paper, span) = (key.name.clone(), spec.paper, lit.span());
                self.report(ParamError::Kind { param, want, paper, span });
                return None;
            }
        };
        let si = self.unit(unit)?;
        if si.dim != spec.dim {
            let of = Quantity::Param { name: key.name.clone(), paper: spec.paper };
            self.report(LowerError::UnitMismatch { of, want: spec.dim, found: si.dim, span: lit.span() });
            return None;
        }
        let mut vals = Vec::new();
        for n in numbers {
            vals.push(self.param_number(key, spec, n, si.factor, None)?);
        }
        match vals.as_slice() {
            [v] => Some(ParamValue::Scalar(*v)),
            [lo, hi] => {
                if lo > hi {
                    self.report(ParamError::InvertedRange { param: key.name.clone(), span: lit.span() });
                    return None;
                }
                Some(ParamValue::Range(*lo, *hi))
            }
            _ => None,
        }
    }

    /// One number of the value of parameter `key` (or, with `end`, one end of its choice's
    /// range) in SI units (`factor`), checked against the parameter's domain.
    pub(super) fn param_number(
        &mut self,
        key: &Ident,
        spec: &ParamSpec,
        n: &ast::Number,
        factor: f64,
        end: Option<End>,
    ) -> Option<f64> {
        let v = self.finite(n)? * factor;
        if !v.is_finite() {
            self.report(ParamError::SiOverflow { text: n.text.clone(), span: n.span.clone() });
            return None;
        }
        let outside = match spec.domain {
            Domain::Positive => v <= 0.0,
            Domain::NonNegative => v < 0.0,
            Domain::Count => v.fract() != 0.0 || v < 2.0 || v > f64::from(u32::MAX),
            Domain::Period => !(1e-4..=1.0).contains(&v),
        };
        if outside {
            self.report(ParamError::OutOfDomain {
                param: key.name.clone(),
                text: n.text.clone(),
                domain: spec.domain,
                paper: spec.paper,
                end,
                span: n.span.clone(),
            });
            return None;
        }
        Some(v)
    }

    /// Checks a `fixed NAME = VALUE` of a variant: a fixable value, in a unit of its dimension,
    /// positive (a stiffness may be zero); converts it to SI.
    pub(super) fn fixed_value(&mut self, key: &Ident, q: &ast::Quantity) -> Option<f64> {
        let Some(&(_, dim)) = schema::FIXABLE.iter().find(|(n, _)| *n == key.name) else {
            self.unknown(NameKind::Fixable, key, schema::FIXABLE.iter().map(|f| f.0.to_string()));
            return None;
        };
        let si = self.unit(q.unit.as_ref())?;
        if si.dim != dim {
            let of = Quantity::Fixed { name: key.name.clone() };
            self.report(LowerError::UnitMismatch { of, want: dim, found: si.dim, span: q.span.clone() });
            return None;
        }
        let v = self.finite(&q.number)? * si.factor;
        let zero_allowed = key.name == "lambda_k3";
        let min_ok = if zero_allowed { v >= 0.0 } else { v > 0.0 };
        if !v.is_finite() || !min_ok {
            let (name, text) = (key.name.clone(), q.number.text.clone());
            self.report(ParamError::FixedOutOfDomain { name, text, zero_allowed, span: q.span.clone() });
            return None;
        }
        Some(v)
    }
}
