//! Names: the linguistic scale, terms of the scale, variables looked up by role.

use super::error::{Duplicated, LowerError, NameKind};
use super::Lowerer;
use crate::ast::{self, Ident};
use crate::ir::{Role, TermId, VarId};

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
        if first.is_none() {
            self.report(LowerError::MissingScale);
        }
    }

    /// The term of the scale named `id` (reported if unknown and the scale is valid).
    pub(super) fn term(&mut self, id: &Ident) -> Option<TermId> {
        let found = self.scale.iter().position(|t| *t == id.name);
        if found.is_none() && self.scale_ok {
            self.unknown(NameKind::Term, id, self.scale.clone());
        }
        found
    }

    /// The variable named `id`, which must have the role `role`.
    pub(super) fn var_lookup(&mut self, id: &Ident, role: Role) -> Option<VarId> {
        let Some(i) = self.vars.iter().position(|v| v.var.name == id.name) else {
            let known = self.vars.iter().filter(|v| v.var.role == role).map(|v| v.var.name.clone()).collect();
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
