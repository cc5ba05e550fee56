//! Variables: universes, units and the triangular terms of each input and output.

use super::error::{Declared, Duplicated, UniverseFault, ValueError};
use super::faac::{FaacVar, Triangle};
use super::{Lowerer, VarInfo};
use crate::front::fz::ast::{self, Span, TermsDecl};
use crate::front::fz::units::SiUnit;
use crate::ir::{Role, TermId};

impl Lowerer {
    /// Lowers every variable, in declaration order; a name declared twice keeps the first.
    pub(super) fn variables(&mut self, file: &ast::File) {
        let decls = file.items.iter().filter_map(|i| if let ast::Item::Var(v) = i { Some(v) } else { None });
        let (kept, index) = self.declarations(Declared::Variable, decls, |v| &v.name);
        self.var_index = index;
        let has_scale = file.items.iter().any(|i| matches!(i, ast::Item::Scale(_)));
        for v in kept {
            let info = if super::general::is_general_var(v, has_scale) {
                self.general_variable(v)
            } else {
                self.variable(v)
            };
            self.vars.push(info);
        }
    }

    /// Lowers one variable: its universe in SI units and its terms.
    fn variable(&mut self, v: &ast::VarDecl) -> VarInfo {
        let role = match v.role {
            ast::RoleAst::Input => Role::Input,
            ast::RoleAst::Output => Role::Output,
        };
        let universe = self.universe(v);
        let (terms, outside_terms, ok) = match &v.terms {
            TermsDecl::Uniform(_) => {
                let (terms, ok) = self.uniform_terms(v, &universe);
                (terms, Vec::new(), ok)
            }
            TermsDecl::Explicit(defs, braces) => self.explicit_terms(v, defs, braces, &universe),
        };
        VarInfo {
            var: FaacVar {
                name: v.name.name.clone(),
                role,
                lo: universe.lo,
                hi: universe.hi,
                unit: v.universe.unit.as_ref().map(|u| u.text.clone()),
                terms,
                uniform: matches!(v.terms, TermsDecl::Uniform(_)),
            },
            dim: universe.si.map(|u| u.dim),
            factor: universe.factor,
            ok: ok && self.scale_ok,
            outside_terms,
            name_span: v.name.span.clone(),
            general: false,
            fterms: Vec::new(),
            formulas: Vec::new(),
        }
        .with_fterms(&self.scale)
    }

    /// Reads the universe of `v` (its unit and its ends) and checks that lo < hi in SI units.
    fn universe(&mut self, v: &ast::VarDecl) -> Universe {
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
        Universe { lo, hi, si, factor, ok }
    }

    /// The uniform partition of a valid universe, and whether it is finite.
    fn uniform_terms(&mut self, v: &ast::VarDecl, u: &Universe) -> (Vec<Triangle>, bool) {
        if !(u.ok && self.scale_ok) {
            return (Vec::new(), u.ok);
        }
        let terms = uniform_partition(u.lo, u.hi, self.scale.len());
        let finite = terms.iter().all(|t| t.a.is_finite() && t.c.is_finite());
        if !finite || terms.iter().any(|t| !(t.a < t.b && t.b < t.c)) {
            let (variable, span) = (v.name.name.clone(), v.universe.span.clone());
            self.report(if finite {
                ValueError::UniformTooNarrow { variable, span }
            } else {
                ValueError::UniformOverflow { variable, span }
            });
            return (terms, false);
        }
        (terms, true)
    }

    /// The triangles of an explicit term list in scale order, the terms among them whose support
    /// misses the universe, and whether the list is valid: one triangle per scale term.
    fn explicit_terms(
        &mut self,
        v: &ast::VarDecl,
        defs: &[ast::TermDef],
        braces: &Span,
        u: &Universe,
    ) -> (Vec<Triangle>, Vec<(TermId, Span)>, bool) {
        let mut ok = u.ok;
        let mut slots: Vec<Option<(Triangle, Span)>> = vec![None; self.scale.len()];
        for def in defs {
            ok &= self.triangle(v, def, u.factor, &mut slots);
        }
        if self.scale_ok {
            let missing: Vec<String> =
                slots.iter().zip(&self.scale).filter(|(s, _)| s.is_none()).map(|(_, t)| t.clone()).collect();
            if !missing.is_empty() && ok {
                let (variable, span) = (v.name.name.clone(), braces.clone());
                self.report(ValueError::MissingTriangles { variable, missing, span });
                ok = false;
            }
        }
        if !ok {
            return (Vec::new(), Vec::new(), false);
        }
        let mut terms = Vec::new();
        let mut outside_terms = Vec::new();
        for (id, slot) in slots.into_iter().enumerate() {
            if let Some((t, span)) = slot {
                if t.c <= u.lo || t.a >= u.hi {
                    outside_terms.push((id, span));
                }
                terms.push(t);
            }
        }
        (terms, outside_terms, true)
    }

    /// Checks one triangle definition (a term of the scale, defined once, finite vertices in
    /// order) and puts it, in SI units, into its term's slot.
    fn triangle(
        &mut self,
        v: &ast::VarDecl,
        def: &ast::TermDef,
        factor: f64,
        slots: &mut [Option<(Triangle, Span)>],
    ) -> bool {
        let id = self.term(&def.name);
        let Some(abc) = def.shorthand() else { return false };
        let vals: Vec<Option<f64>> = abc.iter().map(|x| self.finite(x)).collect();
        let Some(id) = id else { return false };
        if let Some(Some((_, prev))) = slots.get(id) {
            let what = Duplicated::Triangle { term: def.name.name.clone(), variable: v.name.name.clone() };
            let first = prev.clone();
            self.duplicate(what, &first, &def.span);
            return false;
        }
        let (Some(a), Some(b), Some(c)) = (vals[0], vals[1], vals[2]) else { return false };
        if !(a < b && b < c) {
            let (term, span) = (def.name.name.clone(), def.span.clone());
            self.report(ValueError::TriangleOrder { term, vertices: [a, b, c], span });
            return false;
        }
        if let Some(slot) = slots.get_mut(id) {
            *slot = Some((Triangle { a: a * factor, b: b * factor, c: c * factor }, def.span.clone()));
        }
        true
    }
}

/// A universe as read: its ends in SI units, its unit (`None` if invalid) and the unit's SI
/// factor; `ok` if the ends are finite and in order.
struct Universe {
    lo: f64,
    hi: f64,
    si: Option<SiUnit>,
    factor: f64,
    ok: bool,
}

/// The uniform partition of `[lo, hi]` into `n` triangles: peaks at lo + k·(hi − lo)/(n − 1),
/// half-width (hi − lo)/(n − 1), so neighbours cross at ½; the outer halves of the first and
/// last terms lie outside the universe. The end peaks are exactly `lo` and `hi`.
pub(super) fn uniform_partition(lo: f64, hi: f64, n: usize) -> Vec<Triangle> {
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

impl VarInfo {
    /// Fills the general view of a FAAC-form variable: its triangles named by the scale.
    fn with_fterms(mut self, scale: &[String]) -> Self {
        self.fterms = scale
            .iter()
            .zip(&self.var.terms)
            .map(|(name, t)| crate::ir::Term {
                name: name.clone(),
                shape: crate::ir::Shape::Triangle { a: t.a, b: t.b, c: t.c },
                height: 1.0,
            })
            .collect();
        self
    }
}
