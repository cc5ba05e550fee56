//! Open choices: `NAME = VALUE choice [lo, hi] SPACING?` in a params block, checked and converted
//! to SI (the ends in the value's unit, through the value's own checks); a choice written in a
//! variant is refused; and the cross checks of each variant at both ends of every choice it
//! reads, each end set alone (what a one-at-a-time sensitivity study runs).

use super::checks::cross_errors;
use super::error::{ChoiceError, End};
use super::Lowerer;
use crate::front::fz::ast::{self, ParamLit, Spacing, Span};
use crate::ir::schema;
use crate::ir::{self, ParamValue};

/// A checked choice of a parameter block, with what the checks of the variants need.
pub(super) struct BlockChoice {
    /// The choice as the program holds it.
    pub(super) choice: ir::Choice,
    /// The span of its entry, as the resolved parameters of a variant record the definition.
    entry: Span,
    /// Each end (lower, upper) as written, with the value's unit, and its span.
    ends: [(String, Span); 2],
}

impl Lowerer {
    /// Checks the choice `c` of entry `e` of block `block`, whose value lowered to `value`: a
    /// scalar, no unit of its own, both ends in the parameter's domain, lo < hi, the value
    /// within, log spacing only with lo > 0. Reports the first fault.
    pub(super) fn choice(
        &mut self,
        block: &str,
        e: &ast::ParamEntry,
        c: &ast::ChoiceLit,
        value: ParamValue,
    ) -> Option<BlockChoice> {
        let param = e.key.name.clone();
        let (ParamValue::Scalar(v), ParamLit::Scalar(q)) = (value, &e.value) else {
            self.report(ChoiceError::OnRange { param, span: c.span.clone() });
            return None;
        };
        if let Some(u) = &c.unit {
            self.report(ChoiceError::Unit { param, unit: u.text.clone(), span: u.span.clone() });
            return None;
        }
        let spec = schema::param(&param)?;
        let si = self.unit(q.unit.as_ref())?;
        let lo = self.param_number(&e.key, spec, &c.lo, si.factor, Some(End::Lower));
        let hi = self.param_number(&e.key, spec, &c.hi, si.factor, Some(End::Upper));
        let (lo, hi) = (lo?, hi?);
        let unit = q.unit.as_ref().map(|u| u.text.clone()).unwrap_or_default();
        let (lo_text, hi_text) = (c.lo.text.clone(), c.hi.text.clone());
        let span = c.range_span.clone();
        if lo >= hi {
            self.report(ChoiceError::Order { param, lo: lo_text, hi: hi_text, unit, span });
            return None;
        }
        if v < lo || v > hi {
            let (value, value_span) = (q.number.text.clone(), q.span.clone());
            self.report(ChoiceError::ValueOutside {
                param,
                value,
                lo: lo_text,
                hi: hi_text,
                unit,
                span,
                value_span,
            });
            return None;
        }
        let log = match &c.spacing {
            Some((Spacing::Log, span)) if lo <= 0.0 => {
                self.report(ChoiceError::LogNonPositive { param, lo: lo_text, unit, span: span.clone() });
                return None;
            }
            Some((spacing, _)) => *spacing == Spacing::Log,
            None => lo > 0.0 && hi / lo >= 10.0,
        };
        let with_unit = |t: &str| if unit.is_empty() { t.to_string() } else { format!("{t} {unit}") };
        let ends = [(with_unit(&lo_text), c.lo.span.clone()), (with_unit(&hi_text), c.hi.span.clone())];
        let (reason, line) = (c.reason.clone(), c.line);
        let unit_factor = crate::front::fz::parse::unit_text(&unit).map_or(1.0, |u| u.factor);
        let choice = ir::Choice {
            block: block.to_string(),
            name: param,
            value: v,
            lo,
            hi,
            log,
            unit,
            unit_factor,
            reason,
            line,
        };
        Some(BlockChoice { choice, entry: e.span.clone(), ends })
    }

    /// Refuses every `choice` written after a `set` or `fixed` of variant `decl`; true if there
    /// is none.
    pub(super) fn variant_choices(&mut self, decl: &ast::VariantDecl) -> bool {
        for (keyword, c) in &decl.choices {
            self.report(ChoiceError::InVariant { keyword, span: c.span.clone() });
        }
        decl.choices.is_empty()
    }

    /// The cross checks of a variant (whose resolved parameters, in schema order, passed them)
    /// with each choice it reads from its used blocks `uses` set alone to each end of its range.
    /// Reports every failure; true if there is none.
    pub(super) fn choice_cross_checks(
        &mut self,
        uses: &[(usize, Span)],
        resolved: &[(ParamValue, Span)],
    ) -> bool {
        let mut found = Vec::new();
        for (b, _) in uses {
            let Some(block) = self.blocks.get(*b) else { continue };
            for bc in &block.choices {
                let Some(k) = schema::PARAMS.iter().position(|p| p.name == bc.choice.name) else { continue };
                // A `set` of the variant (another span) replaces the block's value and its choice.
                if resolved.get(k).map(|r| &r.1) != Some(&bc.entry) {
                    continue;
                }
                let [lower, upper] = &bc.ends;
                for (end, x, (text, span)) in
                    [(End::Lower, bc.choice.lo, lower), (End::Upper, bc.choice.hi, upper)]
                {
                    let mut at = resolved.to_vec();
                    at[k].0 = ParamValue::Scalar(x);
                    for inner in cross_errors(&at) {
                        let (param, text, span) = (bc.choice.name.clone(), text.clone(), span.clone());
                        found.push(ChoiceError::CrossCheck {
                            param,
                            end,
                            text,
                            inner: Box::new(inner),
                            span,
                        });
                    }
                }
            }
        }
        let ok = found.is_empty();
        for e in found {
            self.report(e);
        }
        ok
    }
}

#[cfg(test)]
mod tests;
