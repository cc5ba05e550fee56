//! Maps: signatures, settings and rule overrides; derived maps copy their base.

use std::collections::HashMap;

use super::derive::Visit;
use super::error::{Declared, Derived, Duplicated, LowerError, MapError, NameKind, Quantity, ValueError};
use super::{Lowerer, MapInfo, MAX_SAMPLES};
use crate::ast::{self, Cell, Ident, MapHead, MapItem, Span};
use crate::ir::{self, Defuzz, Op, OutOfRange, Role, TermId, VarId};

/// The out-of-range policies by name (`outside clamp`, `outside extend`).
const POLICIES: [(&str, OutOfRange); 2] = [("clamp", OutOfRange::Clamp), ("extend", OutOfRange::Extend)];

impl Lowerer {
    pub(super) fn maps(&mut self, file: &ast::File) {
        let decls: Vec<&ast::MapDecl> = file
            .items
            .iter()
            .filter_map(|i| match i {
                ast::Item::Map(m) => Some(m),
                _ => None,
            })
            .collect();
        // Names first, so that derived maps may name a base declared later.
        let mut index: HashMap<String, usize> = HashMap::new();
        let mut kept: Vec<&ast::MapDecl> = Vec::new();
        for m in decls {
            if let Some(&j) = index.get(&m.name.name) {
                let what = Duplicated::Declaration { kind: Declared::Map, name: m.name.name.clone() };
                self.duplicate(what, &kept[j].name.span, &m.name.span);
                continue;
            }
            index.insert(m.name.name.clone(), kept.len());
            kept.push(m);
        }
        self.maps = kept
            .iter()
            .map(|m| MapInfo {
                name: m.name.clone(),
                lowered: None,
                cell_spans: Vec::new(),
                outside_span: None,
            })
            .collect();
        let mut state = vec![Visit::Todo; kept.len()];
        for i in 0..kept.len() {
            self.resolve_map(i, &kept, &index, &mut state, &mut Vec::new());
        }
    }

    pub(super) fn resolve_map(
        &mut self,
        i: usize,
        decls: &[&ast::MapDecl],
        index: &HashMap<String, usize>,
        state: &mut [Visit],
        stack: &mut Vec<usize>,
    ) -> bool {
        let Some(decl) = decls.get(i).copied() else { return false };
        self.resolve_node(i, &decl.name, Derived::Map, state, stack, |this, state, stack| match &decl.head {
            MapHead::Sig { inputs, output } => this.base_map(i, decl, inputs, output),
            MapHead::Base(base) => {
                let name_of = |k: usize| decls.get(k).map(|m| m.name.name.clone());
                let found = index.get(&base.name).copied();
                match this.find_base(Derived::Map, base, found, state, stack, decls.len(), name_of) {
                    Some(j) => {
                        this.resolve_map(j, decls, index, state, stack) && this.derived_map(i, j, decl)
                    }
                    None => false,
                }
            }
        })
    }

    pub(super) fn base_map(
        &mut self,
        i: usize,
        decl: &ast::MapDecl,
        inputs: &[Ident; 2],
        output: &Ident,
    ) -> bool {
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
        let mut map = ir::Map {
            name: decl.name.name.clone(),
            inputs: [in0.unwrap_or(0), in1.unwrap_or(0)],
            output: out.unwrap_or(0),
            rules: vec![None; n * n],
            rows_input: 0,
            ops: ir::Operators { and: Op::Min, implication: Op::Min, aggregation: Op::Max },
            defuzz: Defuzz::Exact,
            out_of_range: OutOfRange::Clamp,
            default: None,
            base: None,
        };
        let mut spans = vec![None; n * n];
        let settings_ok = self.settings(&mut map, decl, out, false, i);
        let tables: Vec<&ast::RuleTable> = decl
            .items
            .iter()
            .filter_map(|it| if let MapItem::Rules(t) = it { Some(t) } else { None })
            .collect();
        match tables.as_slice() {
            [] => {
                self.report(MapError::MissingRules {
                    map: decl.name.name.clone(),
                    span: decl.name.span.clone(),
                });
                ok = false;
            }
            [t, rest @ ..] => {
                for extra in rest {
                    self.duplicate(
                        Duplicated::RuleTable { map: decl.name.name.clone() },
                        &t.span,
                        &extra.span,
                    );
                    ok = false;
                }
                let sig_ok = ok;
                let vars_ok = ok
                    && self.vars.get(map.inputs[0]).is_some_and(|v| v.ok)
                    && self.vars.get(map.inputs[1]).is_some_and(|v| v.ok);
                ok &= self.table(&mut map, &mut spans, t, inputs, sig_ok, vars_ok);
            }
        }
        if let Some(info) = self.maps.get_mut(i) {
            info.cell_spans = spans;
        }
        let vars_ok = [map.inputs[0], map.inputs[1], map.output]
            .iter()
            .all(|&v| self.vars.get(v).is_some_and(|x| x.ok));
        let ok = ok && settings_ok && self.scale_ok && vars_ok;
        if ok {
            self.maps[i].lowered = Some(map);
        }
        ok
    }

    pub(super) fn derived_map(&mut self, i: usize, base: usize, decl: &ast::MapDecl) -> bool {
        let Some(mut map) = self.maps.get(base).and_then(|m| m.lowered.clone()) else { return false };
        let mut spans = self.maps.get(base).map(|m| m.cell_spans.clone()).unwrap_or_default();
        map.name = decl.name.name.clone();
        map.base = self.maps.get(base).map(|m| m.name.name.clone());
        let out = Some(map.output);
        let mut ok = self.settings(&mut map, decl, out, true, i);
        let n = self.scale.len();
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
                MapItem::Rule(r) => {
                    let mut pos: [Option<(usize, TermId)>; 2] = [None, None];
                    for (k, (var, term)) in r.ante.iter().enumerate() {
                        let which = map
                            .inputs
                            .iter()
                            .position(|&v| self.vars.get(v).is_some_and(|x| x.var.name == var.name));
                        let t = self.term(term);
                        match which {
                            None => {
                                let names: Vec<String> = map
                                    .inputs
                                    .iter()
                                    .filter_map(|&v| self.vars.get(v).map(|x| x.var.name.clone()))
                                    .collect();
                                self.report(MapError::RuleVariableNotInput {
                                    variable: var.name.clone(),
                                    map: decl.name.name.clone(),
                                    inputs: names,
                                    span: var.span.clone(),
                                });
                                ok = false;
                            }
                            Some(w) => {
                                if k == 1 && pos[0].is_some_and(|(p, _)| p == w) {
                                    let input = var.name.clone();
                                    self.report(MapError::RuleInputTwice { input, span: var.span.clone() });
                                    ok = false;
                                } else if let Some(t) = t {
                                    pos[k] = Some((w, t));
                                }
                            }
                        }
                        if t.is_none() {
                            ok = false;
                        }
                    }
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
                    if let ([Some((w0, t0)), Some((_, t1))], Some(c)) = (pos, consequent) {
                        let (i0, i1) = if w0 == 0 { (t0, t1) } else { (t1, t0) };
                        let idx = i0 * n + i1;
                        if let Some((_, prev)) = seen.iter().find(|(s, _)| *s == idx) {
                            let first = prev.clone();
                            self.duplicate(Duplicated::RuleOverride, &first, &r.span);
                            ok = false;
                            continue;
                        }
                        seen.push((idx, r.span.clone()));
                        if let Some(slot) = map.rules.get_mut(idx) {
                            *slot = c;
                        }
                        if let Some(slot) = spans.get_mut(idx) {
                            *slot = Some(r.span.clone());
                        }
                    }
                }
                _ => {}
            }
        }
        if let Some(info) = self.maps.get_mut(i) {
            info.cell_spans = spans;
        }
        if ok {
            self.maps[i].lowered = Some(map);
        }
        ok
    }

    /// Applies the settings of a map body; checks duplicates and values.
    pub(super) fn settings(
        &mut self,
        map: &mut ir::Map,
        decl: &ast::MapDecl,
        out: Option<VarId>,
        derived: bool,
        i: usize,
    ) -> bool {
        let mut ok = true;
        let mut seen: Vec<(&'static str, Span)> = Vec::new();
        for item in &decl.items {
            let (key, span): (&'static str, Span) = match item {
                MapItem::Op { kind: ast::OpKind::And, span, .. } => ("and", span.clone()),
                MapItem::Op { kind: ast::OpKind::Implication, span, .. } => ("implication", span.clone()),
                MapItem::Op { kind: ast::OpKind::Aggregation, span, .. } => ("aggregation", span.clone()),
                MapItem::Defuzz(_, span) => ("defuzzify", span.clone()),
                MapItem::Outside(_, span) => ("outside", span.clone()),
                MapItem::Default(_, span) => ("default", span.clone()),
                MapItem::Rule(r) => {
                    if !derived {
                        self.report(MapError::RuleInBaseMap { span: r.span.clone() });
                        ok = false;
                    }
                    continue;
                }
                MapItem::Rules(_) => continue,
            };
            if let Some((_, prev)) = seen.iter().find(|(k, _)| *k == key) {
                let first = prev.clone();
                self.duplicate(Duplicated::MapSetting { key, map: decl.name.name.clone() }, &first, &span);
                ok = false;
                continue;
            }
            seen.push((key, span.clone()));
            match item {
                MapItem::Op { kind, value, .. } => {
                    let (want, op) = match kind {
                        ast::OpKind::Aggregation => ("max", Op::Max),
                        _ => ("min", Op::Min),
                    };
                    if value.name != want {
                        let (found, span) = (value.name.clone(), value.span.clone());
                        self.report(MapError::UnsupportedOperator { key, found, want, span });
                        ok = false;
                    }
                    match kind {
                        ast::OpKind::And => map.ops.and = op,
                        ast::OpKind::Implication => map.ops.implication = op,
                        ast::OpKind::Aggregation => map.ops.aggregation = op,
                    }
                }
                MapItem::Defuzz(d, _) => match d {
                    ast::DefuzzAst::Exact => map.defuzz = Defuzz::Exact,
                    ast::DefuzzAst::Samples(n) => match self.count(n, 2.0) {
                        Some(n) => map.defuzz = Defuzz::Samples(n),
                        None => ok = false,
                    },
                    ast::DefuzzAst::Midpoint(n) => match self.count(n, 1.0) {
                        Some(n) => map.defuzz = Defuzz::Midpoint(n),
                        None => ok = false,
                    },
                },
                MapItem::Outside(p, span) => {
                    match POLICIES.iter().find(|(name, _)| *name == p.name) {
                        Some(&(_, policy)) => map.out_of_range = policy,
                        None => {
                            self.unknown(
                                NameKind::Policy,
                                p,
                                POLICIES.iter().map(|x| x.0.to_string()).collect(),
                            );
                            ok = false;
                        }
                    }
                    if let Some(info) = self.maps.get_mut(i) {
                        info.outside_span = Some(span.clone());
                    }
                }
                MapItem::Default(q, _) => {
                    let si = self.unit(q.unit.as_ref());
                    let v = self.finite(&q.number);
                    match (si, v) {
                        (Some(si), Some(v)) => {
                            let want = out.and_then(|o| self.vars.get(o)).and_then(|o| o.dim);
                            if let Some(want) = want {
                                if want != si.dim {
                                    let (found, span) = (si.dim, q.span.clone());
                                    self.report(LowerError::UnitMismatch {
                                        of: Quantity::Default,
                                        want,
                                        found,
                                        span,
                                    });
                                    ok = false;
                                }
                            }
                            map.default = Some(v * si.factor);
                        }
                        _ => ok = false,
                    }
                }
                MapItem::Rule(_) | MapItem::Rules(_) => {}
            }
        }
        ok
    }

    /// A sample count: a whole number in [min, MAX_SAMPLES].
    pub(super) fn count(&mut self, n: &ast::Number, min: f64) -> Option<u32> {
        let v = n.value;
        if v.is_finite() && v.fract() == 0.0 && v >= min && v <= MAX_SAMPLES {
            // In range and whole, so the conversion is exact.
            Some(v as u32)
        } else {
            self.report(ValueError::SampleCount { text: n.text.clone(), min, span: n.span.clone() });
            None
        }
    }
}
