//! Variants: inheritance, statements, map slots, and the flattened parameter values.

use super::derive::{Visit, VARIANT_DERIVATION};
use super::{near_names, Lowerer, VState, VariantInfo};
use crate::ast::{self, Ident, Span, VariantStmt};
use crate::diag::Diagnostic;
use crate::ir::{self, MapId, ParamValue};
use crate::schema::{self, Dim};
use crate::units;

impl Lowerer {
    pub(super) fn variants(&mut self, file: &ast::File) {
        let mut decls: Vec<&ast::VariantDecl> = Vec::new();
        for item in &file.items {
            let ast::Item::Variant(v) = item else { continue };
            if let Some(prev) = decls.iter().find(|p| p.name.name == v.name.name) {
                let d = Diagnostic::error(
                    "duplicate-variant",
                    format!("variant `{}` is declared twice", v.name.name),
                    v.name.span.clone(),
                    "second declaration",
                )
                .with_secondary(prev.name.span.clone(), "first declared here")
                .with_hint("rename one of them");
                self.err(d);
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
        self.resolve_node(i, &decl.name, &VARIANT_DERIVATION, state, stack, |this, state, stack| {
            let parent_state = match &decl.parent {
                None => Some(VState::default()),
                Some(p) => {
                    let name_of = |k: usize| decls.get(k).map(|d| d.name.name.clone());
                    let found = decls.iter().position(|d| d.name.name == p.name);
                    match this.find_base(&VARIANT_DERIVATION, p, found, state, stack, decls.len(), name_of) {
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
                let d = Diagnostic::error(
                    "duplicate-setting",
                    format!("`{key}` appears twice in variant `{}`", decl.name.name),
                    stmt.span(),
                    "second time",
                )
                .with_secondary(prev.clone(), "first time")
                .with_hint("keep one of the two");
                self.err(d);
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
                                let hint = near_names(
                                    "parameter block",
                                    self.blocks.iter().map(|b| b.block.name.as_str()),
                                );
                                let d = Diagnostic::error(
                                    "unknown-block",
                                    format!("unknown parameter block `{}`", n.name),
                                    n.span.clone(),
                                    "no such block",
                                )
                                .with_hint(hint);
                                self.err(d);
                                ok = false;
                            }
                            Some(b) => {
                                if let Some((_, prev)) = uses.iter().find(|(x, _)| *x == b) {
                                    let d = Diagnostic::error(
                                        "duplicate-use",
                                        format!("block `{}` is used twice", n.name),
                                        n.span.clone(),
                                        "second time",
                                    )
                                    .with_secondary(prev.clone(), "first time")
                                    .with_hint("list each block once");
                                    self.err(d);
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
                                let hint = near_names("map", self.maps.iter().map(|m| m.name.name.as_str()));
                                let d = Diagnostic::error(
                                    "unknown-map",
                                    format!("unknown map `{}`", name.name),
                                    name.span.clone(),
                                    "no such map",
                                )
                                .with_hint(hint);
                                self.err(d);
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
        let (want, what): ([Dim; 3], &str) = match slot {
            ast::Slot::Mafm => ([Dim::FORCE, Dim::FORCE_RATE, Dim::MASS], "(force, force rate) -> mass"),
            ast::Slot::Dmrfm => {
                ([Dim::FORCE, Dim::FORCE_RATE, Dim::NONE], "(force, force rate) -> plain number")
            }
            ast::Slot::Rqsfm => ([Dim::FORCE, Dim::LENGTH, Dim::MASS], "(force, length) -> mass"),
        };
        let have: Vec<Option<Dim>> = [map.inputs[0], map.inputs[1], map.output]
            .iter()
            .map(|&v| self.vars.get(v).and_then(|x| x.dim))
            .collect();
        if have.iter().any(Option::is_none) {
            return false;
        }
        let have: Vec<Dim> = have.into_iter().flatten().collect();
        if have != want {
            let shown = |d: &Dim| units::dim_name(*d);
            let d = Diagnostic::error(
                "map-signature",
                format!(
                    "map `{}` has signature ({}, {}) -> {}, but slot `{}` needs {what}",
                    name.name,
                    shown(&have[0]),
                    shown(&have[1]),
                    shown(&have[2]),
                    slot_name(slot)
                ),
                name.span.clone(),
                "wrong signature for this slot",
            )
            .with_hint(format!(
                "`{}` takes inputs and output with the dimensions {what}, in this order",
                slot_name(slot)
            ));
            self.err(d);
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
                    let d = Diagnostic::error(
                        "missing-parameter",
                        format!("variant `{}` does not define `{}`", decl.name.name, spec.name),
                        anchor.clone(),
                        format!("no used block defines `{}`", spec.name),
                    )
                    .with_hint(format!(
                        "add `{}` ({}) to a used block, or `set {} = ...` in the variant",
                        spec.name, spec.paper, spec.name
                    ));
                    self.err(d);
                    ok = false;
                    resolved.push(None);
                }
                [one] => resolved.push(Some((one.0, one.1.clone()))),
                [first, second, ..] => {
                    let d = Diagnostic::error(
                        "duplicate-parameter",
                        format!(
                            "`{}` is defined in both `{}` and `{}`, used together",
                            spec.name, first.2, second.2
                        ),
                        second.1.clone(),
                        "second definition",
                    )
                    .with_secondary(first.1.clone(), "first definition")
                    .with_secondary(anchor.clone(), "both used here")
                    .with_hint(format!(
                        "define `{}` in one of the used blocks only (or override it with `set`)",
                        spec.name
                    ));
                    self.err(d);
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
                cross.push(
                    Diagnostic::error(
                        "lambda-s-outside-lambda-m3",
                        format!(
                            "the λ_s range [{slo}, {shi}] kg is not inside the λ_M,3 range [{mlo}, {mhi}] kg"
                        ),
                        ss,
                        "λ_s range",
                    )
                    .with_secondary(ms, "λ_M,3 range")
                    .with_hint(
                        "λ_s is a lower bound on λ_M,3 (Eq. 31): its range must lie inside `lambda_m3`",
                    ),
                );
            }
        }
        if let (Some((tmin, s0)), Some((tmax, s1))) = (scalar("tank_min"), scalar("tank_max")) {
            if tmin >= tmax {
                cross.push(
                    Diagnostic::error(
                        "tank-min-ge-max",
                        format!("tank_min = {tmin} J is not below tank_max = {tmax} J"),
                        s0,
                        "T_min",
                    )
                    .with_secondary(s1, "T_max")
                    .with_hint("the tank's energy band needs T_min < T_max (Table 7)"),
                );
            }
        }
        if let (Some((base, s0)), Some((max, s1))) = (scalar("tau_base"), scalar("tau_max")) {
            if base > max {
                cross.push(
                    Diagnostic::error(
                        "tau-base-gt-max",
                        format!("tau_base = {base} s exceeds tau_max = {max} s"),
                        s0,
                        "τ_base",
                    )
                    .with_secondary(s1, "τ_max")
                    .with_hint("Eq. (53) needs τ_base ≤ τ_max"),
                );
            }
        }
        let inits: [(&str, Bounds); 5] = [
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
                    cross.push(
                        Diagnostic::error(
                            "init-outside-range",
                            format!("`{name}` = {v} is outside its range [{lo}, {hi}] (SI units)"),
                            vs,
                            "initial value",
                        )
                        .with_secondary(rs, "range")
                        .with_hint("an initial value must lie inside the range its parameter is adapted in"),
                    );
                }
            }
        }
        if !cross.is_empty() {
            self.diags.extend(cross);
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

fn slot_name(s: ast::Slot) -> &'static str {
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
