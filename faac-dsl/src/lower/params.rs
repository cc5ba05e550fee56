//! Parameters: blocks of schema parameters and fixed values, checked and converted to SI.

use super::{BlockInfo, Lowerer};
use crate::ast::{self, Ident, ParamLit};
use crate::diag::Diagnostic;
use crate::ir::{self, ParamValue};
use crate::schema::{self, Domain, Kind};
use crate::units;

impl Lowerer {
    pub(super) fn params(&mut self, file: &ast::File) {
        for item in &file.items {
            let ast::Item::Params(b) = item else { continue };
            if let Some(prev) = self.blocks.iter().find(|x| x.block.name == b.name.name) {
                let d = Diagnostic::error(
                    "duplicate-block",
                    format!("parameter block `{}` is declared twice", b.name.name),
                    b.name.span.clone(),
                    "second declaration",
                )
                .with_secondary(prev.name_span.clone(), "first declared here")
                .with_hint("rename one of them");
                self.err(d);
                continue;
            }
            let mut info = BlockInfo {
                block: ir::ParamBlock { name: b.name.name.clone(), entries: Vec::new() },
                spans: Vec::new(),
                name_span: b.name.span.clone(),
                failed: Vec::new(),
            };
            let mut seen: Vec<&Ident> = Vec::new();
            for e in &b.entries {
                if let Some(prev) = seen.iter().find(|p| p.name == e.key.name) {
                    let d = Diagnostic::error(
                        "duplicate-parameter",
                        format!("parameter `{}` is defined twice in block `{}`", e.key.name, b.name.name),
                        e.key.span.clone(),
                        "second definition",
                    )
                    .with_secondary(prev.span.clone(), "first definition")
                    .with_hint("keep one of the two");
                    self.err(d);
                    continue;
                }
                seen.push(&e.key);
                match self.param_value(&e.key, &e.value) {
                    Some(v) => {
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
            let d = Diagnostic::error(
                "unknown-parameter",
                format!("unknown parameter `{}`", key.name),
                key.span.clone(),
                "not in the schema",
            )
            .with_hint(format!(
                "parameters are: {}",
                schema::PARAMS.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
            ));
            self.err(d);
            return None;
        };
        let (unit, numbers): (Option<&ast::Unit>, Vec<&ast::Number>) = match (lit, spec.kind) {
            (ParamLit::Scalar(q), Kind::Scalar) => (q.unit.as_ref(), vec![&q.number]),
            (ParamLit::Range(r), Kind::Range) => (r.unit.as_ref(), vec![&r.lo, &r.hi]),
            (_, kind) => {
                let (want, example) = match kind {
                    Kind::Scalar => ("a single value", format!("`{} = 2 ...`", key.name)),
                    Kind::Range => ("a range", format!("`{} = [lo, hi] ...`", key.name)),
                };
                let d = Diagnostic::error(
                    "param-kind",
                    format!("`{}` takes {want}", key.name),
                    lit.span(),
                    format!("expected {want}"),
                )
                .with_hint(format!("write {example} ({})", spec.paper));
                self.err(d);
                return None;
            }
        };
        let si = self.unit(unit)?;
        if si.dim != spec.dim {
            let d = Diagnostic::error(
                "unit-mismatch",
                format!(
                    "`{}` expects {}, found {}",
                    key.name,
                    units::dim_name(spec.dim),
                    units::dim_name(si.dim)
                ),
                lit.span(),
                format!("expected {}", units::dim_name(spec.dim)),
            )
            .with_hint(format!("{} is {}", spec.paper, units::dim_name(spec.dim)));
            self.err(d);
            return None;
        }
        let mut vals = Vec::new();
        for n in numbers {
            let v = self.finite(n)? * si.factor;
            if !v.is_finite() {
                let d = Diagnostic::error(
                    "non-finite-number",
                    format!("`{}` overflows in SI units", n.text),
                    n.span.clone(),
                    "too large",
                )
                .with_hint("use a smaller value");
                self.err(d);
                return None;
            }
            let bad = match spec.domain {
                Domain::Positive => (v <= 0.0).then_some("must be positive"),
                Domain::NonNegative => (v < 0.0).then_some("must not be negative"),
                Domain::Count => (v.fract() != 0.0 || v < 2.0 || v > f64::from(u32::MAX))
                    .then_some("must be a whole number of at least 2"),
            };
            if let Some(why) = bad {
                let d = Diagnostic::error(
                    "out-of-domain",
                    format!("`{}` {why}, found {}", key.name, n.text),
                    n.span.clone(),
                    why,
                )
                .with_hint(format!("{} {why}", spec.paper));
                self.err(d);
                return None;
            }
            vals.push(v);
        }
        match vals.as_slice() {
            [v] => Some(ParamValue::Scalar(*v)),
            [lo, hi] => {
                if lo > hi {
                    let d = Diagnostic::error(
                        "inverted-range",
                        format!("the range of `{}` is inverted", key.name),
                        lit.span(),
                        "needs lo <= hi",
                    )
                    .with_hint("write the range as `[lo, hi]` with lo <= hi");
                    self.err(d);
                    return None;
                }
                Some(ParamValue::Range(*lo, *hi))
            }
            _ => None,
        }
    }

    pub(super) fn fixed_value(&mut self, key: &Ident, q: &ast::Quantity) -> Option<f64> {
        let Some(&(_, dim)) = schema::FIXABLE.iter().find(|(n, _)| *n == key.name) else {
            let d = Diagnostic::error(
                "not-fixable",
                format!("`{}` cannot be fixed", key.name),
                key.span.clone(),
                "not fixable",
            )
            .with_hint(format!(
                "fixable values: {}",
                schema::FIXABLE.iter().map(|f| f.0).collect::<Vec<_>>().join(", ")
            ));
            self.err(d);
            return None;
        };
        let si = self.unit(q.unit.as_ref())?;
        if si.dim != dim {
            let d = Diagnostic::error(
                "unit-mismatch",
                format!("`{}` expects {}, found {}", key.name, units::dim_name(dim), units::dim_name(si.dim)),
                q.span.clone(),
                format!("expected {}", units::dim_name(dim)),
            )
            .with_hint(format!("write the value in a unit of {}", units::dim_name(dim)));
            self.err(d);
            return None;
        }
        let v = self.finite(&q.number)? * si.factor;
        let min_ok = if key.name == "lambda_k3" { v >= 0.0 } else { v > 0.0 };
        if !v.is_finite() || !min_ok {
            let d = Diagnostic::error(
                "out-of-domain",
                format!(
                    "fixed `{}` must be {}, found {}",
                    key.name,
                    if key.name == "lambda_k3" { "non-negative" } else { "positive" },
                    q.number.text
                ),
                q.span.clone(),
                "out of domain",
            )
            .with_hint("masses, dampings and ratios are positive; a stiffness may be zero");
            self.err(d);
            return None;
        }
        Some(v)
    }
}
