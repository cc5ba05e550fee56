//! Names: the linguistic scale, terms of the scale, variables looked up by role, and the
//! index of the declarations of each kind by name.
//!
//! Every lookup of a declaration by name goes through a [`NameIndex`] (a hash map), never a scan
//! of the declarations, so that lowering stays linear in the size of the file.

use std::collections::hash_map::Entry;
use std::collections::HashMap;

use super::error::{Declared, Duplicated, LowerError, NameKind};
use super::Lowerer;
use crate::front::fz::ast::{self, Ident};
use crate::ir::{Role, TermId, VarId};

/// The declarations of one kind by name: each name maps to the index of its first declaration.
#[derive(Debug, Default)]
pub(super) struct NameIndex(HashMap<String, usize>);

impl NameIndex {
    /// The index of the declaration named `name`.
    pub(super) fn get(&self, name: &str) -> Option<usize> {
        self.0.get(name).copied()
    }
}

impl Lowerer {
    /// The declarations of one kind, in order, with a repeated name reported (against the first
    /// declaration) and dropped; and their index by name.
    pub(super) fn declarations<'a, T>(
        &mut self,
        kind: Declared,
        decls: impl IntoIterator<Item = &'a T>,
        name: impl Fn(&T) -> &Ident,
    ) -> (Vec<&'a T>, NameIndex) {
        let mut index = NameIndex::default();
        let mut kept: Vec<&'a T> = Vec::new();
        for d in decls {
            let id = name(d);
            match index.0.entry(id.name.clone()) {
                Entry::Occupied(first) => {
                    let first = kept.get(*first.get()).map(|f| name(f).span.clone()).unwrap_or_default();
                    let what = Duplicated::Declaration { kind, name: id.name.clone() };
                    self.duplicate(what, &first, &id.span);
                }
                Entry::Vacant(slot) => {
                    slot.insert(kept.len());
                    kept.push(d);
                }
            }
        }
        (kept, index)
    }
}

impl Lowerer {
    /// Reads the scale: its terms, each once, at least two.
    pub(super) fn scale(&mut self, file: &ast::File) {
        let mut first: Option<&ast::ScaleDecl> = None;
        for item in &file.items {
            if let ast::Item::Scale(s) = item {
                if let Some(f) = first {
                    self.duplicate(Duplicated::Scale, &f.span, &s.span);
                    continue;
                }
                first = Some(s);
                let mut names: Vec<&Ident> = Vec::new();
                for t in &s.terms {
                    if let Some(prev) = names.iter().find(|p| p.name == t.name) {
                        self.duplicate(Duplicated::ScaleTerm { term: t.name.clone() }, &prev.span, &t.span);
                    } else {
                        names.push(t);
                    }
                }
                self.scale = names.iter().map(|t| t.name.clone()).collect();
                if self.scale.len() < 2 {
                    self.report(LowerError::ScaleTooSmall { span: s.span.clone() });
                } else {
                    self.scale_ok = true;
                }
            }
        }
        // Only the FAAC form needs a scale: a file of general variables (terms of their own)
        // does not.
        let needs_scale = file.items.iter().any(|i| match i {
            ast::Item::Var(v) => matches!(v.terms, ast::TermsDecl::Uniform(_)),
            _ => false,
        }) || !file
            .items
            .iter()
            .any(|i| matches!(i, ast::Item::Var(v) if matches!(v.terms, ast::TermsDecl::Explicit(..))));
        if first.is_none() && needs_scale {
            self.report(LowerError::MissingScale);
        }
    }

    /// The term of the scale named `id` (reported if unknown and the scale is valid).
    pub(super) fn term(&mut self, id: &Ident) -> Option<TermId> {
        let found = self.scale.iter().position(|t| *t == id.name);
        if found.is_none() && self.scale_ok {
            let known = self.scale.clone();
            self.unknown(NameKind::Term, id, known);
        }
        found
    }

    /// The variable named `id`, which must have the role `role`.
    pub(super) fn var_lookup(&mut self, id: &Ident, role: Role) -> Option<VarId> {
        let Some(i) = self.var_index.get(&id.name) else {
            let known =
                super::listing(self.vars.iter().filter(|v| v.var.role == role).map(|v| v.var.name.clone()));
            self.unknown(NameKind::Variable(role), id, known);
            return None;
        };
        let v = &self.vars[i];
        if v.var.role != role {
            let declared = v.name_span.clone();
            self.report(LowerError::WrongRole {
                name: id.name.clone(),
                want: role,
                span: id.span.clone(),
                declared,
            });
            return None;
        }
        Some(i)
    }
}
