//! Maps: signatures, settings and rule overrides; derived maps copy their base.

use super::derive::Visit;
use super::error::{Declared, Derived, Duplicated, FuzzyError, MapError};
use super::faac::FaacMap;
use super::{Lowerer, MapInfo};
use crate::front::fz::ast::{self, Cell, Ident, MapHead, MapItem, RuleOverride, Span};
use crate::ir::{Role, TermId};

impl Lowerer {
    /// Lowers every map: names first (a name declared twice keeps the first), so that a derived
    /// map may name a base declared later, then each map after its base.
    pub(super) fn maps(&mut self, file: &ast::File) {
        let decls = file.items.iter().filter_map(|i| if let ast::Item::Map(m) = i { Some(m) } else { None });
        let (kept, index) = self.declarations(Declared::Map, decls, |m| &m.name);
        self.map_index = index;
        self.maps = kept
            .iter()
            .map(|m| MapInfo {
                name: m.name.clone(),
                lowered: None,
                cell_spans: Vec::new(),
                outside_span: None,
                general: None,
                system: None,
            })
            .collect();
        for (i, m) in kept.iter().enumerate() {
            let general = self.general_reason(m);
            if let Some(info) = self.maps.get_mut(i) {
                info.general = general;
            }
        }
        let mut state = vec![Visit::Todo; kept.len()];
        for i in 0..kept.len() {
            self.resolve_map(i, &kept, &mut state, &mut Vec::new());
        }
    }

    /// Resolves map `i` of `decls` in its derivation graph (its base first).
    fn resolve_map(
        &mut self,
        i: usize,
        decls: &[&ast::MapDecl],
        state: &mut [Visit],
        stack: &mut Vec<usize>,
    ) -> bool {
        let Some(decl) = decls.get(i).copied() else { return false };
        self.resolve_node(i, &decl.name, Derived::Map, state, stack, |this, state, stack| match &decl.head {
            MapHead::Sig { inputs, outputs, .. } => match (inputs.as_slice(), outputs.as_slice()) {
                ([in0, in1], [output]) if this.maps.get(i).is_none_or(|m| m.general.is_none()) => {
                    this.base_map(i, decl, &[in0.clone(), in1.clone()], output)
                }
                // A general map: lowered by `general`, after the FAAC-form maps.
                _ => false,
            },
            MapHead::Base(base) => {
                let name_of = |k: usize| decls.get(k).map(|m| m.name.name.clone());
                let found = this.map_index.get(&base.name);
                match this.find_base(Derived::Map, base, found, state, stack, decls.len(), name_of) {
                    Some(j) if this.maps.get(j).is_some_and(|m| m.general.is_some()) => {
                        let (map, base, span) =
                            (decl.name.name.clone(), base.name.clone(), base.span.clone());
                        this.report(FuzzyError::DeriveFromGeneral { map, base, span });
                        false
                    }
                    Some(j) => this.resolve_map(j, decls, state, stack) && this.derived_map(i, j, decl),
                    None => false,
                }
            }
        })
    }

    /// Lowers a map with its own signature and rule table.
    fn base_map(&mut self, i: usize, decl: &ast::MapDecl, inputs: &[Ident; 2], output: &Ident) -> bool {
        let in0 = self.var_lookup(&inputs[0], Role::Input);
        let in1 = self.var_lookup(&inputs[1], Role::Input);
        let out = self.var_lookup(output, Role::Output);
        let mut ok = in0.is_some() && in1.is_some() && out.is_some();
        if in0.is_some() && in0 == in1 {
            let (map, input) = (decl.name.name.clone(), inputs[0].name.clone());
            self.report(MapError::SignatureInputTwice { map, input, span: inputs[1].span.clone() });
            ok = false;
        }
        let n = self.scale.len();
        let mut map = FaacMap::with_defaults(
            decl.name.name.clone(),
            [in0.unwrap_or(0), in1.unwrap_or(0)],
            out.unwrap_or(0),
            n,
        );
        let mut spans = vec![None; n * n];
        let settings_ok = self.settings(&mut map, decl, out, false, i);
        ok &= self.base_table(&mut map, &mut spans, decl, inputs, ok);
        let vars_ok = [map.inputs[0], map.inputs[1], map.output]
            .iter()
            .all(|&v| self.vars.get(v).is_some_and(|x| x.ok));
        let ok = ok && settings_ok && self.scale_ok && vars_ok;
        self.finish_map(i, map, spans, ok)
    }

    /// Records the cell spans of map `i` and, if every check on it passed (`ok`), the map.
    fn finish_map(&mut self, i: usize, map: FaacMap, spans: Vec<Option<Span>>, ok: bool) -> bool {
        if let Some(info) = self.maps.get_mut(i) {
            info.cell_spans = spans;
            if ok {
                info.lowered = Some(map);
            }
        }
        ok
    }

    /// The one rule table of a base map, checked into `map` if the signature is valid (`sig_ok`).
    fn base_table(
        &mut self,
        map: &mut FaacMap,
        spans: &mut [Option<Span>],
        decl: &ast::MapDecl,
        inputs: &[Ident; 2],
        sig_ok: bool,
    ) -> bool {
        let tables: Vec<&ast::RuleTable> = decl
            .items
            .iter()
            .filter_map(|it| if let MapItem::Rules(t) = it { Some(t) } else { None })
            .collect();
        let [t, rest @ ..] = tables.as_slice() else {
            self.report(MapError::MissingRules { map: decl.name.name.clone(), span: decl.name.span.clone() });
            return false;
        };
        for extra in rest {
            self.duplicate(Duplicated::RuleTable { map: decl.name.name.clone() }, &t.span, &extra.span);
        }
        let sig_ok = sig_ok && rest.is_empty();
        let vars_ok = sig_ok
            && self.vars.get(map.inputs[0]).is_some_and(|v| v.ok)
            && self.vars.get(map.inputs[1]).is_some_and(|v| v.ok);
        self.table(map, spans, t, inputs, sig_ok, vars_ok) && rest.is_empty()
    }

    /// Lowers a map derived from the lowered map `base`: a copy of it with the settings and the
    /// cells that `decl` writes replaced.
    fn derived_map(&mut self, i: usize, base: usize, decl: &ast::MapDecl) -> bool {
        let Some(mut map) = self.maps.get(base).and_then(|m| m.lowered.clone()) else { return false };
        let mut spans = self.maps.get(base).map(|m| m.cell_spans.clone()).unwrap_or_default();
        map.name = decl.name.name.clone();
        let out = Some(map.output);
        let mut ok = self.settings(&mut map, decl, out, true, i);
        let mut seen: Vec<(usize, Span)> = Vec::new();
        for item in &decl.items {
            match item {
                MapItem::Rules(t) => {
                    self.report(MapError::RulesInDerivedMap {
                        map: decl.name.name.clone(),
                        span: t.span.clone(),
                    });
                    ok = false;
                }
                MapItem::Rule(r) => ok &= self.rule_override(&mut map, &mut spans, &mut seen, decl, r),
                _ => {}
            }
        }
        self.finish_map(i, map, spans, ok)
    }

    /// Applies one `rule` line of a derived map to its cell; `seen` holds the cells already
    /// overridden, with the span of their `rule` line.
    fn rule_override(
        &mut self,
        map: &mut FaacMap,
        spans: &mut [Option<Span>],
        seen: &mut Vec<(usize, Span)>,
        decl: &ast::MapDecl,
        r: &RuleOverride,
    ) -> bool {
        let (pos, mut ok) = self.override_antecedents(map, decl, r);
        let consequent = match &r.out {
            Cell::Term(id) => match self.term(id) {
                Some(t) => Some(Some(t)),
                None => {
                    ok = false;
                    None
                }
            },
            Cell::Empty(_) => Some(None),
        };
        let ([Some((w0, t0)), Some((_, t1))], Some(c)) = (pos, consequent) else { return ok };
        let (i0, i1) = if w0 == 0 { (t0, t1) } else { (t1, t0) };
        let idx = i0 * self.scale.len() + i1;
        if let Some((_, prev)) = seen.iter().find(|(s, _)| *s == idx) {
            let first = prev.clone();
            self.duplicate(Duplicated::RuleOverride, &first, &r.span);
            return false;
        }
        seen.push((idx, r.span.clone()));
        if let Some(slot) = map.rules.get_mut(idx) {
            *slot = c;
        }
        if let Some(slot) = spans.get_mut(idx) {
            *slot = Some(r.span.clone());
        }
        ok
    }

    /// The antecedents of a `rule` line as (which input of the map, term), each `None` if it
    /// names no input or no term, and whether both are valid and name distinct inputs.
    fn override_antecedents(
        &mut self,
        map: &FaacMap,
        decl: &ast::MapDecl,
        r: &RuleOverride,
    ) -> ([Option<(usize, TermId)>; 2], bool) {
        let mut ok = true;
        let mut pos: [Option<(usize, TermId)>; 2] = [None, None];
        for (k, (var, term)) in r.ante.iter().enumerate() {
            let which =
                map.inputs.iter().position(|&v| self.vars.get(v).is_some_and(|x| x.var.name == var.name));
            let t = self.term(term);
            match which {
                None => {
                    let inputs: Vec<String> = map
                        .inputs
                        .iter()
                        .filter_map(|&v| self.vars.get(v).map(|x| x.var.name.clone()))
                        .collect();
                    let (variable, map, span) = (var.name.clone(), decl.name.name.clone(), var.span.clone());
                    self.report(MapError::RuleVariableNotInput { variable, map, inputs, span });
                    ok = false;
                }
                Some(w) if k == 1 && pos[0].is_some_and(|(p, _)| p == w) => {
                    self.report(MapError::RuleInputTwice { input: var.name.clone(), span: var.span.clone() });
                    ok = false;
                }
                Some(w) => pos[k] = t.map(|t| (w, t)),
            }
            if t.is_none() {
                ok = false;
            }
        }
        (pos, ok)
    }
}
