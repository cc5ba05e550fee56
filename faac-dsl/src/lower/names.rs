//! Names: the linguistic scale, terms of the scale, variables looked up by role.

use super::{near_names, Lowerer};
use crate::ast::{self, Ident};
use crate::diag::Diagnostic;
use crate::ir::{Role, TermId, VarId};

impl Lowerer {
    pub(super) fn scale(&mut self, file: &ast::File) {
        let mut first: Option<&ast::ScaleDecl> = None;
        for item in &file.items {
            if let ast::Item::Scale(s) = item {
                if let Some(f) = first {
                    let d = Diagnostic::error(
                        "duplicate-scale",
                        "the scale is declared twice",
                        s.span.clone(),
                        "second scale",
                    )
                    .with_secondary(f.span.clone(), "first declared here")
                    .with_hint("declare the linguistic scale once, before the variables");
                    self.err(d);
                    continue;
                }
                first = Some(s);
                let mut names: Vec<&Ident> = Vec::new();
                for t in &s.terms {
                    if let Some(prev) = names.iter().find(|p| p.name == t.name) {
                        let d = Diagnostic::error(
                            "duplicate-term",
                            format!("term `{}` appears twice in the scale", t.name),
                            t.span.clone(),
                            "duplicate term",
                        )
                        .with_secondary(prev.span.clone(), "first here")
                        .with_hint("each linguistic term is listed once");
                        self.err(d);
                    } else {
                        names.push(t);
                    }
                }
                self.scale = names.iter().map(|t| t.name.clone()).collect();
                if self.scale.len() < 2 {
                    let d = Diagnostic::error(
                        "scale-too-small",
                        "the scale needs at least two terms",
                        s.span.clone(),
                        "too few terms",
                    )
                    .with_hint("for example `scale NB NS ZE PS PB`");
                    self.err(d);
                } else {
                    self.scale_ok = true;
                }
            }
        }
        if first.is_none() {
            let d = Diagnostic::error(
                "missing-scale",
                "the file declares no scale",
                0..0,
                "no `scale` declaration",
            )
            .with_hint("add `scale NB NS ZE PS PB` before the variables");
            self.err(d);
        }
    }

    pub(super) fn term(&mut self, id: &Ident) -> Option<TermId> {
        let found = self.scale.iter().position(|t| *t == id.name);
        if found.is_none() && self.scale_ok {
            let hint = format!("terms are those of the scale: {}", self.scale.join(" "));
            let d = Diagnostic::error(
                "unknown-term",
                format!("unknown term `{}`", id.name),
                id.span.clone(),
                "not a term of the scale",
            )
            .with_hint(hint);
            self.err(d);
        }
        found
    }

    pub(super) fn var_lookup(&mut self, id: &Ident, role: Role) -> Option<VarId> {
        let Some(i) = self.vars.iter().position(|v| v.var.name == id.name) else {
            let hint = near_names(
                if role == Role::Input { "input" } else { "output" },
                self.vars.iter().filter(|v| v.var.role == role).map(|v| v.var.name.as_str()),
            );
            let d = Diagnostic::error(
                "unknown-variable",
                format!("unknown variable `{}`", id.name),
                id.span.clone(),
                "not declared",
            )
            .with_hint(format!(
                "declare it with `{} {} in [lo, hi] uniform`; {hint}",
                if role == Role::Input { "input" } else { "output" },
                id.name
            ));
            self.err(d);
            return None;
        };
        let v = &self.vars[i];
        if v.var.role != role {
            let (code, want) = if role == Role::Input {
                ("not-an-input", "an input")
            } else {
                ("not-an-output", "an output")
            };
            let d = Diagnostic::error(
                code,
                format!("`{}` is not {want} variable", id.name),
                id.span.clone(),
                format!("must be {want}"),
            )
            .with_secondary(v.name_span.clone(), "declared here")
            .with_hint("map inputs are `input` variables and the map's result is an `output` variable");
            self.err(d);
            return None;
        }
        Some(i)
    }
}
