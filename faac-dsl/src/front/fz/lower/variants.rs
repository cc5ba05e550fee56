//! Variants: inheritance, statements, map slots, and the flattened parameter values.

use super::derive::Visit;
use super::error::{Declared, Derived, Duplicated, NameKind, VariantError};
use super::names::NameIndex;
use super::{slot_name, slot_signature, Lowerer, VState, VariantInfo};
use crate::front::fz::ast::{self, Ident, Span, VariantStmt};
use crate::ir::schema::{self, ParamSpec};
use crate::ir::{self, MapId, ParamValue};

impl Lowerer {
    /// Lowers every variant (a name declared twice keeps the first), each after its parent; the
    /// program keeps them in declaration order.
    pub(super) fn variants(&mut self, file: &ast::File) {
        let decls =
            file.items.iter().filter_map(|i| if let ast::Item::Variant(v) = i { Some(v) } else { None });
        let (decls, index) = self.declarations(Declared::Variant, decls, |v| &v.name);
        self.variants = decls.iter().map(|_| VariantInfo { state: None, lowered: None }).collect();
        let mut state = vec![Visit::Todo; decls.len()];
        for i in 0..decls.len() {
            self.resolve_variant(i, &decls, &index, &mut state, &mut Vec::new());
        }
    }

    /// Resolves variant `i` of `decls` in its derivation graph (its parent first).
    fn resolve_variant(
        &mut self,
        i: usize,
        decls: &[&ast::VariantDecl],
        index: &NameIndex,
        state: &mut [Visit],
        stack: &mut Vec<usize>,
    ) -> bool {
        let Some(decl) = decls.get(i).copied() else { return false };
        self.resolve_node(i, &decl.name, Derived::Variant, state, stack, |this, state, stack| {
            let parent_state = match &decl.parent {
                None => Some(VState::default()),
                Some(p) => {
                    let name_of = |k: usize| decls.get(k).map(|d| d.name.name.clone());
                    let found = index.get(&p.name);
                    match this.find_base(Derived::Variant, p, found, state, stack, decls.len(), name_of) {
                        Some(j) if this.resolve_variant(j, decls, index, state, stack) => {
                            this.variants.get(j).and_then(|v| v.state.clone())
                        }
                        _ => None,
                    }
                }
            };
            match parent_state {
                Some(ps) => this.variant(i, decl, ps),
                None => false,
            }
        })
    }

    /// Lowers variant `i`: applies its statements to its parent's resolved state `st`, then
    /// flattens its parameters.
    fn variant(&mut self, i: usize, decl: &ast::VariantDecl, mut st: VState) -> bool {
        if !self.statements(decl, &mut st) {
            return false;
        }
        let Some(values) = self.flatten(decl, &st) else { return false };
        let lowered = lowered_variant(decl, &st, values);
        if let Some(v) = self.variants.get_mut(i) {
            v.state = Some(st);
            v.lowered = Some(lowered);
        }
        true
    }

    /// Applies the statements of a variant, each at most once, to the state `st`.
    fn statements(&mut self, decl: &ast::VariantDecl, st: &mut VState) -> bool {
        let mut ok = self.variant_choices(decl);
        let mut seen: Vec<(String, Span)> = Vec::new();
        for stmt in &decl.stmts {
            let key = statement_key(stmt);
            if let Some((_, prev)) = seen.iter().find(|(k, _)| *k == key) {
                let first = prev.clone();
                let what = Duplicated::VariantStatement { key, variant: decl.name.name.clone() };
                self.duplicate(what, &first, &stmt.span());
                ok = false;
                continue;
            }
            seen.push((key, stmt.span()));
            ok &= self.statement(stmt, st);
        }
        ok
    }

    /// Applies one statement to the state `st`: it replaces what the parent had.
    fn statement(&mut self, stmt: &VariantStmt, st: &mut VState) -> bool {
        match stmt {
            VariantStmt::Use(names, span) => {
                let (uses, ok) = self.used_blocks(names);
                st.uses = uses;
                st.use_span = Some(span.clone());
                ok
            }
            VariantStmt::Slot(slot, target, _) => self.slot(st, *slot, target.as_ref()),
            VariantStmt::Switch(sw, on, _) => {
                st.mechanisms[*sw as usize] = *on;
                true
            }
            VariantStmt::Fixed(key, q, _) => match self.fixed_value(key, q) {
                Some(v) => {
                    st.fixed.retain(|(n, _)| *n != key.name);
                    st.fixed.push((key.name.clone(), v));
                    true
                }
                None => false,
            },
            VariantStmt::Set(key, lit, span) => match self.param_value(key, lit) {
                Some(v) => {
                    st.sets.retain(|(n, _, _)| *n != key.name);
                    st.sets.push((key.name.clone(), v, span.clone()));
                    true
                }
                None => false,
            },
        }
    }

    /// The blocks of a `use`, each known and named once, with the span of its name.
    fn used_blocks(&mut self, names: &[Ident]) -> (Vec<(usize, Span)>, bool) {
        let mut ok = true;
        let mut uses: Vec<(usize, Span)> = Vec::new();
        for n in names {
            match self.block_index.get(&n.name) {
                None => {
                    let known = super::listing(self.blocks.iter().map(|b| b.block.name.clone()));
                    self.unknown(NameKind::Block, n, known);
                    ok = false;
                }
                Some(b) => {
                    if let Some((_, prev)) = uses.iter().find(|(x, _)| *x == b) {
                        let first = prev.clone();
                        self.duplicate(Duplicated::UsedBlock { block: n.name.clone() }, &first, &n.span);
                        ok = false;
                    } else {
                        uses.push((b, n.span.clone()));
                    }
                }
            }
        }
        (uses, ok)
    }

    /// `mafm = NAME`, `dmrfm = off`, ...: puts a known map that fits the slot into it, or
    /// empties it.
    fn slot(&mut self, st: &mut VState, slot: ast::Slot, target: Option<&Ident>) -> bool {
        let k = slot as usize;
        let Some(name) = target else {
            st.slots[k] = None;
            return true;
        };
        match self.map_index.get(&name.name) {
            None => {
                let known = super::listing(self.maps.iter().map(|m| m.name.name.clone()));
                self.unknown(NameKind::Map, name, known);
                false
            }
            Some(m) if self.maps.get(m).is_some_and(|x| x.general.is_some()) => {
                let why = self.maps[m].general.clone().unwrap_or_default();
                let (map, span) = (name.name.clone(), name.span.clone());
                self.report(super::error::FuzzyError::SlotNotFaac { map, why, span });
                false
            }
            Some(m) if self.slot_fits(slot, m, name) => {
                st.slots[k] = Some(m);
                true
            }
            Some(_) => false,
        }
    }

    /// True if map `m` (named `name` in the slot statement) has the dimensions `slot` takes.
    fn slot_fits(&mut self, slot: ast::Slot, m: MapId, name: &Ident) -> bool {
        let Some(map) = self.maps.get(m).and_then(|x| x.lowered.as_ref()) else { return false };
        let dims = [map.inputs[0], map.inputs[1], map.output].map(|v| self.vars.get(v).and_then(|x| x.dim));
        let [Some(d0), Some(d1), Some(d2)] = dims else { return false };
        let have = [d0, d1, d2];
        if have != slot_signature(slot).0 {
            let (map, span) = (name.name.clone(), name.span.clone());
            self.report(VariantError::SlotSignature { map, slot, have, span });
            return false;
        }
        true
    }

    /// Flattens the parameters of a variant in schema order and runs the cross checks.
    fn flatten(&mut self, decl: &ast::VariantDecl, st: &VState) -> Option<Vec<(String, f64)>> {
        let resolved = self.resolve_params(decl, st)?;
        if !self.cross_checks(&resolved) || !self.choice_cross_checks(&st.uses, &resolved) {
            return None;
        }
        let mut values = Vec::new();
        for (spec, (value, _)) in schema::PARAMS.iter().zip(&resolved) {
            match value {
                ParamValue::Scalar(v) => values.push((spec.name.to_string(), *v)),
                ParamValue::Range(lo, hi) => {
                    values.push((format!("{}_min", spec.name), *lo));
                    values.push((format!("{}_max", spec.name), *hi));
                }
            }
        }
        Some(values)
    }

    /// Every schema parameter of a variant (in schema order) with the span that defines it, if
    /// each is defined exactly once.
    fn resolve_params(&mut self, decl: &ast::VariantDecl, st: &VState) -> Option<Vec<(ParamValue, Span)>> {
        let anchor = st.use_span.clone().unwrap_or(decl.name.span.clone());
        let resolved: Vec<Option<(ParamValue, Span)>> =
            schema::PARAMS.iter().map(|spec| self.resolve_param(decl, st, spec, &anchor)).collect();
        resolved.into_iter().collect()
    }

    /// One schema parameter of a variant: from the nearest `set`, else from exactly one used
    /// block. `anchor` is where a missing or doubly defined parameter is reported.
    fn resolve_param(
        &mut self,
        decl: &ast::VariantDecl,
        st: &VState,
        spec: &ParamSpec,
        anchor: &Span,
    ) -> Option<(ParamValue, Span)> {
        if let Some((_, v, span)) = st.sets.iter().find(|(n, _, _)| n == spec.name) {
            return Some((*v, span.clone()));
        }
        let mut defs: Vec<(ParamValue, Span, usize)> = Vec::new();
        for (b, _) in &st.uses {
            let Some(block) = self.blocks.get(*b) else { continue };
            for (e, span) in block.block.entries.iter().zip(&block.spans) {
                if e.name == spec.name {
                    defs.push((e.value, span.clone(), *b));
                }
            }
        }
        // A definition that failed its own checks was reported with its block.
        let poisoned = st
            .uses
            .iter()
            .any(|(b, _)| self.blocks.get(*b).is_some_and(|x| x.failed.iter().any(|f| f == spec.name)));
        match defs.as_slice() {
            [] if poisoned => None,
            [] if spec.default.is_some() => spec.default.map(|d| (ParamValue::Scalar(d), anchor.clone())),
            [] => {
                let (variant, span) = (decl.name.name.clone(), anchor.clone());
                self.report(VariantError::MissingParameter {
                    variant,
                    param: spec.name,
                    paper: spec.paper,
                    span,
                });
                None
            }
            [one] => Some((one.0, one.1.clone())),
            [first, second, ..] => {
                let what = Duplicated::ParamInUsedBlocks {
                    param: spec.name.to_string(),
                    blocks: [first.2, second.2].map(|b| self.blocks[b].block.name.clone()),
                    used: anchor.clone(),
                };
                self.duplicate(what, &first.1, &second.1);
                None
            }
        }
    }
}

/// The lowered variant from its resolved state and its flattened parameter values; the fixed
/// values are listed in the order of [`schema::FIXABLE`].
fn lowered_variant(decl: &ast::VariantDecl, st: &VState, values: Vec<(String, f64)>) -> ir::Variant {
    let mut fixed: Vec<(String, f64)> = Vec::new();
    for (name, _) in schema::FIXABLE {
        if let Some((n, v)) = st.fixed.iter().find(|(n, _)| n == name) {
            fixed.push((n.clone(), *v));
        }
    }
    let [tank, recovery, stiffness_adaptation, eps_measured] = st.mechanisms;
    ir::Variant {
        name: decl.name.name.clone(),
        parent: decl.parent.as_ref().map(|p| p.name.clone()),
        mafm: st.slots[0],
        dmrfm: st.slots[1],
        rqsfm: st.slots[2],
        mechanisms: ir::Mechanisms { tank, recovery, stiffness_adaptation, eps_measured },
        fixed,
        values,
    }
}

/// The key under which a statement may appear once in a variant: `use`, the slot or switch
/// name, `fixed NAME` or `set NAME`.
fn statement_key(stmt: &VariantStmt) -> String {
    match stmt {
        VariantStmt::Use(..) => "use".to_string(),
        VariantStmt::Slot(s, ..) => slot_name(*s).to_string(),
        VariantStmt::Switch(s, ..) => switch_name(*s).to_string(),
        VariantStmt::Fixed(k, ..) => format!("fixed {}", k.name),
        VariantStmt::Set(k, ..) => format!("set {}", k.name),
    }
}

/// The keyword of a switch.
fn switch_name(s: ast::Switch) -> &'static str {
    match s {
        ast::Switch::Tank => "tank",
        ast::Switch::Recovery => "recovery",
        ast::Switch::StiffnessAdaptation => "stiffness_adaptation",
        ast::Switch::EpsMeasured => "eps_measured",
    }
}
