//! Variables: universes, units and the triangular terms of each input and output.

use super::error::{Declared, Duplicated, UniverseFault, ValueError};
use super::{Lowerer, VarInfo};
use crate::ast::{self, Span, TermsDecl};
use crate::ir::{self, Role, Triangle};

impl Lowerer {
    pub(super) fn variables(&mut self, file: &ast::File) {
        for item in &file.items {
            let ast::Item::Var(v) = item else { continue };
            if let Some(prev) = self.vars.iter().find(|p| p.var.name == v.name.name) {
                let what = Duplicated::Declaration { kind: Declared::Variable, name: v.name.name.clone() };
                let first = prev.name_span.clone();
                self.duplicate(what, &first, &v.name.span);
                continue;
            }
            let info = self.variable(v);
            self.vars.push(info);
        }
    }

    pub(super) fn variable(&mut self, v: &ast::VarDecl) -> VarInfo {
        let role = match v.role {
            ast::RoleAst::Input => Role::Input,
            ast::RoleAst::Output => Role::Output,
        };
        let si = self.unit(v.universe.unit.as_ref());
        let lo = self.finite(&v.universe.lo);
        let hi = self.finite(&v.universe.hi);
        let factor = si.map_or(1.0, |u| u.factor);
        let mut ok = si.is_some() && lo.is_some() && hi.is_some();
        let (lo, hi) = (lo.unwrap_or(0.0) * factor, hi.unwrap_or(1.0) * factor);
        if ok && (lo >= hi || !lo.is_finite() || !hi.is_finite()) {
            let fault = if lo == hi {
                UniverseFault::Empty
            } else if lo > hi {
                UniverseFault::Inverted
            } else {
                UniverseFault::Overflow
            };
            let (variable, span) = (v.name.name.clone(), v.universe.span.clone());
            self.report(ValueError::Universe { variable, fault, span });
            ok = false;
        }
        let n = self.scale.len();
        let mut terms = Vec::new();
        let mut outside_terms = Vec::new();
        let mut uniform = false;
        match &v.terms {
            TermsDecl::Uniform(_) => {
                uniform = true;
                if ok && self.scale_ok {
                    terms = uniform_partition(lo, hi, n);
                    if terms.iter().any(|t| !(t.a < t.b && t.b < t.c && t.a.is_finite() && t.c.is_finite())) {
                        let (variable, span) = (v.name.name.clone(), v.universe.span.clone());
                        self.report(ValueError::UniformOverflow { variable, span });
                        ok = false;
                    }
                }
            }
            TermsDecl::Explicit(defs, braces) => {
                let mut slots: Vec<Option<(Triangle, Span)>> = vec![None; n];
                for def in defs {
                    let id = self.term(&def.name);
                    let vals: Vec<Option<f64>> = def.abc.iter().map(|x| self.finite(x)).collect();
                    let Some(id) = id else {
                        ok = false;
                        continue;
                    };
                    if let Some(Some((_, prev))) = slots.get(id) {
                        let what = Duplicated::Triangle {
                            term: def.name.name.clone(),
                            variable: v.name.name.clone(),
                        };
                        let first = prev.clone();
                        self.duplicate(what, &first, &def.span);
                        ok = false;
                        continue;
                    }
                    let (Some(a), Some(b), Some(c)) = (vals[0], vals[1], vals[2]) else {
                        ok = false;
                        continue;
                    };
                    if !(a < b && b < c) {
                        let (term, span) = (def.name.name.clone(), def.span.clone());
                        self.report(ValueError::TriangleOrder { term, vertices: [a, b, c], span });
                        ok = false;
                        continue;
                    }
                    let t = Triangle { a: a * factor, b: b * factor, c: c * factor };
                    if let Some(slot) = slots.get_mut(id) {
                        *slot = Some((t, def.span.clone()));
                    }
                }
                if self.scale_ok {
                    let missing: Vec<String> = slots
                        .iter()
                        .zip(&self.scale)
                        .filter(|(s, _)| s.is_none())
                        .map(|(_, t)| t.clone())
                        .collect();
                    if !missing.is_empty() && ok {
                        let (variable, span) = (v.name.name.clone(), braces.clone());
                        self.report(ValueError::MissingTriangles { variable, missing, span });
                        ok = false;
                    }
                }
                if ok {
                    for (id, slot) in slots.into_iter().enumerate() {
                        if let Some((t, span)) = slot {
                            if t.c <= lo || t.a >= hi {
                                outside_terms.push((id, span));
                            }
                            terms.push(t);
                        }
                    }
                }
            }
        }
        VarInfo {
            var: ir::Variable {
                name: v.name.name.clone(),
                role,
                lo,
                hi,
                unit: v.universe.unit.as_ref().map(|u| u.text.clone()),
                terms,
                uniform,
            },
            dim: si.map(|u| u.dim),
            factor,
            ok: ok && self.scale_ok,
            outside_terms,
            name_span: v.name.span.clone(),
        }
    }
}

/// The uniform partition of `[lo, hi]` into `n` triangles: peaks at lo + k·(hi − lo)/(n − 1),
/// half-width (hi − lo)/(n − 1), so neighbours cross at ½; the outer halves of the first and
/// last terms lie outside the universe. The end peaks are exactly `lo` and `hi`.
pub fn uniform_partition(lo: f64, hi: f64, n: usize) -> Vec<Triangle> {
    if n < 2 {
        return Vec::new();
    }
    let den = (n - 1) as f64;
    let width = hi - lo;
    let peak = |k: usize| -> f64 {
        match k {
            0 => lo,
            k if k == n - 1 => hi,
            k => lo + (k as f64) * width / den,
        }
    };
    (0..n)
        .map(|k| {
            let a = if k == 0 { lo - width / den } else { peak(k - 1) };
            let c = if k == n - 1 { hi + width / den } else { peak(k + 1) };
            Triangle { a, b: peak(k), c }
        })
        .collect()
}
