//! Variants: inheritance, statements, map slots, and the flattened parameter values.

use super::derive::Visit;
use super::error::{CrossError, Declared, Derived, Duplicated, NameKind, VariantError};
use super::{Lowerer, VState, VariantInfo};
use crate::ast::{self, Ident, Span, VariantStmt};
use crate::ir::{self, MapId, ParamValue};
use crate::schema::{self, Dim};

impl Lowerer {
    pub(super) fn variants(&mut self, file: &ast::File) {
        let mut decls: Vec<&ast::VariantDecl> = Vec::new();
        for item in &file.items {
            let ast::Item::Variant(v) = item else { continue };
            if let Some(prev) = decls.iter().find(|p| p.name.name == v.name.name) {
                let what = Duplicated::Declaration { kind: Declared::Variant, name: v.name.name.clone() };
                self.duplicate(what, &prev.name.span, &v.name.span);
                continue;
            }
            decls.push(v);
        }
        self.variants = decls.iter().map(|_| VariantInfo { state: None, lowered: None }).collect();
        let mut state = vec![Visit::Todo; decls.len()];
        for i in 0..decls.len() {
            self.resolve_variant(i, &decls, &mut state, &mut Vec::new());
        }
        // Keep declaration order in the program.
    }

    pub(super) fn resolve_variant(
        &mut self,
        i: usize,
        decls: &[&ast::VariantDecl],
        state: &mut [Visit],
        stack: &mut Vec<usize>,
    ) -> bool {
        let Some(decl) = decls.get(i).copied() else { return false };
        self.resolve_node(i, &decl.name, Derived::Variant, state, stack, |this, state, stack| {
            let parent_state = match &decl.parent {
                None => Some(VState::default()),
                Some(p) => {
                    let name_of = |k: usize| decls.get(k).map(|d| d.name.name.clone());
                    let found = decls.iter().position(|d| d.name.name == p.name);
                    match this.find_base(Derived::Variant, p, found, state, stack, decls.len(), name_of) {
                        Some(j) if this.resolve_variant(j, decls, state, stack) => {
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

    pub(super) fn variant(&mut self, i: usize, decl: &ast::VariantDecl, mut st: VState) -> bool {
        let mut ok = true;
        let mut seen: Vec<(String, Span)> = Vec::new();
        for stmt in &decl.stmts {
            let key = match stmt {
                VariantStmt::Use(..) => "use".to_string(),
                VariantStmt::Slot(s, ..) => slot_name(*s).to_string(),
                VariantStmt::Switch(s, ..) => switch_name(*s).to_string(),
                VariantStmt::Fixed(k, ..) => format!("fixed {}", k.name),
                VariantStmt::Set(k, ..) => format!("set {}", k.name),
            };
            if let Some((_, prev)) = seen.iter().find(|(k, _)| *k == key) {
                let first = prev.clone();
                let what = Duplicated::VariantStatement { key, variant: decl.name.name.clone() };
                self.duplicate(what, &first, &stmt.span());
                ok = false;
                continue;
            }
            seen.push((key, stmt.span()));
            match stmt {
                VariantStmt::Use(names, span) => {
                    let mut uses: Vec<(usize, Span)> = Vec::new();
                    for n in names {
                        match self.blocks.iter().position(|b| b.block.name == n.name) {
                            None => {
                                let known = self.blocks.iter().map(|b| b.block.name.clone()).collect();
                                self.unknown(NameKind::Block, n, known);
                                ok = false;
                            }
                            Some(b) => {
                                if let Some((_, prev)) = uses.iter().find(|(x, _)| *x == b) {
                                    let first = prev.clone();
                                    self.duplicate(
                                        Duplicated::UsedBlock { block: n.name.clone() },
                                        &first,
                                        &n.span,
                                    );
                                    ok = false;
                                } else {
                                    uses.push((b, n.span.clone()));
                                }
                            }
                        }
                    }
                    st.uses = uses;
                    st.use_span = Some(span.clone());
                }
                VariantStmt::Slot(slot, target, _) => {
                    let k = *slot as usize;
                    match target {
                        None => st.slots[k] = None,
                        Some(name) => match self.maps.iter().position(|m| m.name.name == name.name) {
                            None => {
                                let known = self.maps.iter().map(|m| m.name.name.clone()).collect();
                                self.unknown(NameKind::Map, name, known);
                                ok = false;
                            }
                            Some(m) => {
                                if self.slot_fits(*slot, m, name) {
                                    st.slots[k] = Some(m);
                                } else {
                                    ok = false;
                                }
                            }
                        },
                    }
                }
                VariantStmt::Switch(sw, on, _) => st.mechanisms[*sw as usize] = *on,
                VariantStmt::Fixed(key, q, _) => match self.fixed_value(key, q) {
                    Some(v) => {
                        st.fixed.retain(|(n, _)| *n != key.name);
                        st.fixed.push((key.name.clone(), v));
                    }
                    None => ok = false,
                },
                VariantStmt::Set(key, lit, span) => match self.param_value(key, lit) {
                    Some(v) => {
                        st.sets.retain(|(n, _, _)| *n != key.name);
                        st.sets.push((key.name.clone(), v, span.clone()));
                    }
                    None => ok = false,
                },
            }
        }
        if !ok {
            return false;
        }
        let Some(values) = self.flatten(decl, &st) else { return false };
        let mut fixed: Vec<(String, f64)> = Vec::new();
        for (name, _) in schema::FIXABLE {
            if let Some((n, v)) = st.fixed.iter().find(|(n, _)| n == name) {
                fixed.push((n.clone(), *v));
            }
        }
        let [tank, recovery, stiffness_adaptation] = st.mechanisms;
        let lowered = ir::Variant {
            name: decl.name.name.clone(),
            parent: decl.parent.as_ref().map(|p| p.name.clone()),
            mafm: st.slots[0],
            dmrfm: st.slots[1],
            rqsfm: st.slots[2],
            mechanisms: ir::Mechanisms { tank, recovery, stiffness_adaptation },
            fixed,
            values,
        };
        if let Some(v) = self.variants.get_mut(i) {
            v.state = Some(st);
            v.lowered = Some(lowered);
        }
        true
    }

    pub(super) fn slot_fits(&mut self, slot: ast::Slot, m: MapId, name: &Ident) -> bool {
        let Some(map) = self.maps.get(m).and_then(|x| x.lowered.as_ref()) else { return false };
        let want = slot_signature(slot).0;
        let have: Vec<Option<Dim>> = [map.inputs[0], map.inputs[1], map.output]
            .iter()
            .map(|&v| self.vars.get(v).and_then(|x| x.dim))
            .collect();
        if have.iter().any(Option::is_none) {
            return false;
        }
        let have: Vec<Dim> = have.into_iter().flatten().collect();
        if have != want {
            let have = [have[0], have[1], have[2]];
            let (map, span) = (name.name.clone(), name.span.clone());
            self.report(VariantError::SlotSignature { map, slot, have, span });
            return false;
        }
        true
    }

    /// Flattens the parameters of a variant in schema order and runs the cross checks.
    pub(super) fn flatten(&mut self, decl: &ast::VariantDecl, st: &VState) -> Option<Vec<(String, f64)>> {
        let anchor = st.use_span.clone().unwrap_or(decl.name.span.clone());
        let mut ok = true;
        let mut resolved: Vec<Option<(ParamValue, Span)>> = Vec::new();
        for spec in schema::PARAMS {
            if let Some((_, v, span)) = st.sets.iter().find(|(n, _, _)| n == spec.name) {
                resolved.push(Some((*v, span.clone())));
                continue;
            }
            let mut defs: Vec<(ParamValue, Span, String)> = Vec::new();
            for (b, _) in &st.uses {
                let Some(block) = self.blocks.get(*b) else { continue };
                for (e, span) in block.block.entries.iter().zip(&block.spans) {
                    if e.name == spec.name {
                        defs.push((e.value, span.clone(), block.block.name.clone()));
                    }
                }
            }
            let poisoned = st
                .uses
                .iter()
                .any(|(b, _)| self.blocks.get(*b).is_some_and(|x| x.failed.iter().any(|f| f == spec.name)));
            match defs.as_slice() {
                [] if poisoned => {
                    ok = false;
                    resolved.push(None);
                }
                [] => {
                    self.report(VariantError::MissingParameter {
                        variant: decl.name.name.clone(),
                        param: spec.name,
                        paper: spec.paper,
                        span: anchor.clone(),
                    });
                    ok = false;
                    resolved.push(None);
                }
                [one] => resolved.push(Some((one.0, one.1.clone()))),
                [first, second, ..] => {
                    let what = Duplicated::ParamInUsedBlocks {
                        param: spec.name.to_string(),
                        blocks: [first.2.clone(), second.2.clone()],
                        used: anchor.clone(),
                    };
                    self.duplicate(what, &first.1, &second.1);
                    ok = false;
                    resolved.push(None);
                }
            }
        }
        if !ok {
            return None;
        }
        let get = |name: &str| -> Option<(ParamValue, Span)> {
            schema::PARAMS
                .iter()
                .position(|p| p.name == name)
                .and_then(|k| resolved.get(k).cloned().flatten())
        };
        let range = |name: &str| match get(name) {
            Some((ParamValue::Range(lo, hi), s)) => Some((lo, hi, s)),
            Some((ParamValue::Scalar(v), s)) => Some((v, v, s)),
            None => None,
        };
        let scalar = |name: &str| match get(name) {
            Some((ParamValue::Scalar(v), s)) => Some((v, s)),
            _ => None,
        };
        let mut cross = Vec::new();
        if let (Some((slo, shi, ss)), Some((mlo, mhi, ms))) = (range("lambda_s"), range("lambda_m3")) {
            if slo < mlo || shi > mhi {
                cross.push(CrossError::LambdaSOutsideLambdaM3 {
                    s: [slo, shi],
                    m3: [mlo, mhi],
                    s_span: ss,
                    m3_span: ms,
                });
            }
        }
        if let (Some((tmin, s0)), Some((tmax, s1))) = (scalar("tank_min"), scalar("tank_max")) {
            if tmin >= tmax {
                cross.push(CrossError::TankBand { min: tmin, max: tmax, min_span: s0, max_span: s1 });
            }
        }
        if let (Some((base, s0)), Some((max, s1))) = (scalar("tau_base"), scalar("tau_max")) {
            if base > max {
                cross.push(CrossError::TauOrder { base, max, base_span: s0, max_span: s1 });
            }
        }
        let inits: [(&'static str, Bounds); 5] = [
            ("lambda_m3_init", range("lambda_m3")),
            ("r_md_init", range("r_md")),
            ("lambda_s_init", range("lambda_s")),
            (
                "tank_init",
                match (scalar("tank_min"), scalar("tank_max")) {
                    (Some((lo, s)), Some((hi, _))) if lo < hi => Some((lo, hi, s)),
                    _ => None,
                },
            ),
            ("aac_stiffness_init", range("aac_stiffness")),
        ];
        for (name, r) in inits {
            if let (Some((v, vs)), Some((lo, hi, rs))) = (scalar(name), r) {
                if v < lo || v > hi {
                    cross.push(CrossError::InitOutsideRange {
                        name,
                        value: v,
                        range: [lo, hi],
                        span: vs,
                        range_span: rs,
                    });
                }
            }
        }
        if !cross.is_empty() {
            for e in cross {
                self.report(e);
            }
            return None;
        }
        let mut values = Vec::new();
        for (spec, r) in schema::PARAMS.iter().zip(&resolved) {
            match r {
                Some((ParamValue::Scalar(v), _)) => values.push((spec.name.to_string(), *v)),
                Some((ParamValue::Range(lo, hi), _)) => {
                    values.push((format!("{}_min", spec.name), *lo));
                    values.push((format!("{}_max", spec.name), *hi));
                }
                None => return None,
            }
        }
        Some(values)
    }
}

/// A closed interval with the span that defines it.
type Bounds = Option<(f64, f64, Span)>;

/// The dimensions of the inputs and output a slot takes, and how a diagnostic shows them.
pub(super) fn slot_signature(slot: ast::Slot) -> ([Dim; 3], &'static str) {
    match slot {
        ast::Slot::Mafm => ([Dim::FORCE, Dim::FORCE_RATE, Dim::MASS], "(force, force rate) -> mass"),
        ast::Slot::Dmrfm => ([Dim::FORCE, Dim::FORCE_RATE, Dim::NONE], "(force, force rate) -> plain number"),
        ast::Slot::Rqsfm => ([Dim::FORCE, Dim::LENGTH, Dim::MASS], "(force, length) -> mass"),
    }
}

/// The keyword of a slot.
pub(super) fn slot_name(s: ast::Slot) -> &'static str {
    match s {
        ast::Slot::Mafm => "mafm",
        ast::Slot::Dmrfm => "dmrfm",
        ast::Slot::Rqsfm => "rqsfm",
    }
}

fn switch_name(s: ast::Switch) -> &'static str {
    match s {
        ast::Switch::Tank => "tank",
        ast::Switch::Recovery => "recovery",
        ast::Switch::StiffnessAdaptation => "stiffness_adaptation",
    }
}
