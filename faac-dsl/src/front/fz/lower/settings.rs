//! Map settings: the operators, the defuzzifier, the out-of-range policy and the default, each
//! written at most once; and the sample counts of the sampled centroids.

use super::error::{Duplicated, LowerError, MapError, NameKind, Quantity, ValueError};
use super::faac::{FaacMap, OutOfRange};
use super::Lowerer;
use crate::front::fz::ast::{self, Ident, MapItem, Span};
use crate::ir::{Sampling, VarId};

/// The out-of-range policies by name (`outside clamp`, `outside extend`).
const POLICIES: [(&str, OutOfRange); 2] = [("clamp", OutOfRange::Clamp), ("extend", OutOfRange::Extend)];

impl Lowerer {
    /// Applies the settings of the body of map `i` to `map`; checks duplicates and values. `out`
    /// is the map's output, if known; `derived` allows `rule` overrides.
    pub(super) fn settings(
        &mut self,
        map: &mut FaacMap,
        decl: &ast::MapDecl,
        out: Option<VarId>,
        derived: bool,
        i: usize,
    ) -> bool {
        let mut ok = true;
        let mut seen: Vec<(&'static str, Span)> = Vec::new();
        for item in &decl.items {
            if let MapItem::Rule(r) = item {
                if !derived {
                    self.report(MapError::RuleInBaseMap { span: r.span.clone() });
                    ok = false;
                }
                continue;
            }
            let Some((key, span)) = setting_key(item) else { continue };
            if let Some((_, prev)) = seen.iter().find(|(k, _)| *k == key) {
                let first = prev.clone();
                self.duplicate(Duplicated::MapSetting { key, map: decl.name.name.clone() }, &first, &span);
                ok = false;
                continue;
            }
            seen.push((key, span));
            ok &= self.setting(map, item, key, out, i);
        }
        ok
    }

    /// Applies one setting (its keyword is `key`) to map `i`.
    fn setting(
        &mut self,
        map: &mut FaacMap,
        item: &MapItem,
        key: &'static str,
        out: Option<VarId>,
        i: usize,
    ) -> bool {
        match item {
            MapItem::Op { kind, value, .. } => self.operator(map, *kind, value, key),
            MapItem::Defuzz(d, _) => self.defuzzifier(map, d),
            MapItem::Outside(p, span) => {
                let ok = self.policy(map, p);
                if let Some(info) = self.maps.get_mut(i) {
                    info.outside_span = Some(span.clone());
                }
                ok
            }
            MapItem::Default(q, _) => self.default_value(map, q, out),
            MapItem::Semantics(id, _) => self.semantics(id).map(|s| map.semantics = s).is_some(),
            _ => true,
        }
    }

    /// `and`, `implication` or `aggregation`: only Mamdani's operators are supported.
    fn operator(&mut self, map: &mut FaacMap, kind: ast::OpKind, value: &Ident, key: &'static str) -> bool {
        // A FAAC-form map has only Mamdani's operators (any other makes it a general map).
        let _ = map;
        let want = match kind {
            ast::OpKind::Aggregation | ast::OpKind::Or => "max",
            _ => "min",
        };
        let ok = value.name == want;
        if !ok {
            let (found, span) = (value.name.clone(), value.span.clone());
            self.report(MapError::UnsupportedOperator { key, found, want, span });
        }
        ok
    }

    /// `defuzzify centroid exact | samples N | midpoint N`.
    fn defuzzifier(&mut self, map: &mut FaacMap, d: &ast::DefuzzAst) -> bool {
        // A FAAC-form map has a centroid (any other defuzzifier makes it a general map).
        let defuzz = match d {
            ast::DefuzzAst::Integral { sampling: None | Some(ast::SamplingAst::Exact(_)), .. } => {
                Some(Sampling::Exact)
            }
            ast::DefuzzAst::Integral { sampling: Some(ast::SamplingAst::Samples(n)), .. } => {
                self.count(n, 2.0).map(Sampling::Endpoints)
            }
            ast::DefuzzAst::Integral { sampling: Some(ast::SamplingAst::Midpoint(n)), .. } => {
                self.count(n, 1.0).map(Sampling::Midpoint)
            }
            _ => None,
        };
        if let Some(defuzz) = defuzz {
            map.sampling = defuzz;
        }
        defuzz.is_some()
    }

    /// `outside clamp | extend`.
    fn policy(&mut self, map: &mut FaacMap, p: &Ident) -> bool {
        match POLICIES.iter().find(|(name, _)| *name == p.name) {
            Some(&(_, policy)) => {
                map.out_of_range = policy;
                true
            }
            None => {
                self.unknown(NameKind::Policy, p, POLICIES.iter().map(|x| x.0.to_string()));
                false
            }
        }
    }

    /// `default VALUE`: a value of the map's output `out`, in a unit of its dimension.
    fn default_value(&mut self, map: &mut FaacMap, q: &ast::Quantity, out: Option<VarId>) -> bool {
        let si = self.unit(q.unit.as_ref());
        let v = self.finite(&q.number);
        let (Some(si), Some(v)) = (si, v) else { return false };
        let mut ok = true;
        let want = out.and_then(|o| self.vars.get(o)).and_then(|o| o.dim);
        if let Some(want) = want {
            if want != si.dim {
                let (found, span) = (si.dim, q.span.clone());
                self.report(LowerError::UnitMismatch { of: Quantity::Default, want, found, span });
                ok = false;
            }
        }
        map.default = Some(v * si.factor);
        ok
    }

    /// A sample count: a whole number in [min, `ir::limits::MAX_SAMPLES`].
    pub(super) fn count(&mut self, n: &ast::Number, min: f64) -> Option<u32> {
        let v = n.value;
        // The one check of every reader (`analysis::checks::resolution`); `min` is 1 or 2.
        if let Ok(n) = crate::analysis::checks::resolution(v, &n.text, min as u32) {
            Some(n)
        } else {
            self.report(ValueError::SampleCount { text: n.text.clone(), min, span: n.span.clone() });
            None
        }
    }
}

/// The keyword and span of a setting; `None` for the rule table and `rule` overrides.
pub(super) fn setting_key(item: &MapItem) -> Option<(&'static str, Span)> {
    let (key, span) = match item {
        MapItem::Op { kind: ast::OpKind::And, span, .. } => ("and", span),
        MapItem::Op { kind: ast::OpKind::Or, span, .. } => ("or", span),
        MapItem::Activation(a) => ("activation", &a.span),
        MapItem::Lock(l, span) if l.name == "range" => ("lock range", span),
        MapItem::Lock(_, span) => ("lock previous", span),
        MapItem::Op { kind: ast::OpKind::Implication, span, .. } => ("implication", span),
        MapItem::Op { kind: ast::OpKind::Aggregation, span, .. } => ("aggregation", span),
        MapItem::Defuzz(_, span) => ("defuzzify", span),
        MapItem::Outside(_, span) => ("outside", span),
        MapItem::Semantics(_, span) => ("semantics", span),
        MapItem::Default(_, span) => ("default", span),
        _ => return None,
    };
    Some((key, span.clone()))
}
