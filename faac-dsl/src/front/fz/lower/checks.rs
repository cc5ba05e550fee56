//! Checks across declarations: those that need every map (terms outside their universe,
//! `outside extend` without a default, rules that never fire, coverage of the input space) and
//! the cross checks between the parameters of a variant.

use super::error::{CheckError, CrossError};
use super::faac::{FaacMap, FaacVar, OutOfRange, Triangle};
use super::{Lowerer, MapInfo};
use crate::front::fz::ast::Span;
use crate::ir::schema;
use crate::ir::{ParamValue, Role, VarId};

impl Lowerer {
    /// Checks that need every map: terms outside their universe, `outside extend` without a
    /// default, rules that can never fire, and coverage of the input space.
    pub(super) fn post_map_checks(&mut self) {
        let extended = self.extended_inputs();
        let outside = self.terms_outside(&extended);
        let outside_failed = self.outside_failed(&extended);
        for e in outside {
            self.report(e);
        }
        let mut found = Vec::new();
        for m in &self.maps {
            let Some(map) = &m.lowered else { continue };
            if map.out_of_range == OutOfRange::Extend && map.default.is_none() {
                found.push(CheckError::ExtendWithoutDefault {
                    map: map.name.clone(),
                    span: m.outside_span.clone().unwrap_or(m.name.span.clone()),
                });
                continue;
            }
            if map.inputs.iter().chain([&map.output]).any(|v| outside_failed.contains(v)) {
                continue;
            }
            if map.out_of_range == OutOfRange::Clamp {
                found.extend(self.never_firing_rules(m, map));
            }
            if map.default.is_none() {
                found.extend(self.coverage_gap(m, map));
            }
        }
        for e in found {
            self.report(e);
        }
    }

    /// The inputs read by some `outside extend` map: only they may have terms outside their
    /// universe.
    fn extended_inputs(&self) -> Vec<VarId> {
        self.maps
            .iter()
            .filter_map(|m| m.lowered.as_ref())
            .filter(|m| m.out_of_range == OutOfRange::Extend)
            .flat_map(|m| m.inputs)
            .collect()
    }

    /// The terms outside their universe that are not allowed to be.
    fn terms_outside(&self, extended: &[VarId]) -> Vec<CheckError> {
        let mut found = Vec::new();
        for (i, v) in self.vars.iter().enumerate() {
            for (t, span) in &v.outside_terms {
                let allowed = v.var.role == Role::Input && extended.contains(&i);
                if !allowed {
                    found.push(CheckError::TermOutsideUniverse {
                        term: self.scale.get(*t).cloned().unwrap_or_default(),
                        variable: v.var.name.clone(),
                        universe: [v.var.lo / v.factor, v.var.hi / v.factor],
                        span: span.clone(),
                    });
                }
            }
        }
        found
    }

    /// The variables reported by [`Self::terms_outside`]: the maps reading or writing them are
    /// not checked further.
    fn outside_failed(&self, extended: &[VarId]) -> Vec<VarId> {
        self.vars
            .iter()
            .enumerate()
            .filter(|(_, v)| !v.outside_terms.is_empty())
            .map(|(i, _)| i)
            .filter(|i| !extended.contains(i) || self.vars[*i].var.role == Role::Output)
            .collect()
    }

    /// Warnings for the rules of a clamping map on an input term outside the universe.
    fn never_firing_rules(&self, m: &MapInfo, map: &FaacMap) -> Vec<CheckError> {
        let n = self.scale.len();
        let mut found = Vec::new();
        for (k, rule) in map.rules.iter().enumerate() {
            let (i0, i1) = (k / n.max(1), k % n.max(1));
            if rule.is_none() {
                continue;
            }
            let dead = [(map.inputs[0], i0), (map.inputs[1], i1)]
                .iter()
                .find(|(v, t)| self.vars.get(*v).is_some_and(|x| x.outside_terms.iter().any(|(o, _)| o == t)))
                .copied();
            if let Some((v, t)) = dead {
                found.push(CheckError::RuleNeverFires {
                    variable: self.vars[v].var.name.clone(),
                    term: self.scale.get(t).cloned().unwrap_or_default(),
                    span: m.cell_spans.get(k).cloned().flatten().unwrap_or(m.name.span.clone()),
                });
            }
        }
        found
    }

    /// A point of the clamped input space where no rule of the map fires, if there is one.
    fn coverage_gap(&self, m: &MapInfo, map: &FaacMap) -> Option<CheckError> {
        let (v0, v1) = (&self.vars[map.inputs[0]], &self.vars[map.inputs[1]]);
        let (x0, x1) = uncovered_point(map, &v0.var, &v1.var, self.scale.len())?;
        Some(CheckError::UncoveredInput {
            map: map.name.clone(),
            at: [(v0.var.name.clone(), x0 / v0.factor), (v1.var.name.clone(), x1 / v1.factor)],
            span: m.name.span.clone(),
        })
    }
    /// The cross checks between the resolved parameters of a variant (in schema order); `fixed`
    /// values are not checked against them. Reports every failure; true if there is none.
    pub(super) fn cross_checks(&mut self, resolved: &[(ParamValue, Span)]) -> bool {
        let found = cross_errors(resolved);
        let ok = found.is_empty();
        for e in found {
            self.report(e);
        }
        ok
    }
}

/// The failures of the cross checks between resolved parameters (in schema order).
pub(super) fn cross_errors(resolved: &[(ParamValue, Span)]) -> Vec<CrossError> {
    let p = Resolved(resolved);
    let mut found: Vec<CrossError> =
        [lambda_s_inside_lambda_m3(&p), tank_band(&p), tau_order(&p)].into_iter().flatten().collect();
    found.extend(initial_values(&p));
    found
}

/// A closed interval with the span that defines it.
type Bounds = (f64, f64, Span);

/// The resolved parameters of a variant, in schema order, looked up by name.
struct Resolved<'a>(&'a [(ParamValue, Span)]);

impl Resolved<'_> {
    /// The value of a parameter with its span.
    fn get(&self, name: &str) -> Option<(ParamValue, Span)> {
        schema::PARAMS.iter().position(|p| p.name == name).and_then(|k| self.0.get(k).cloned())
    }

    /// The ends of a range parameter (a scalar as a one-point range).
    fn range(&self, name: &str) -> Option<Bounds> {
        match self.get(name)? {
            (ParamValue::Range(lo, hi), s) => Some((lo, hi, s)),
            (ParamValue::Scalar(v), s) => Some((v, v, s)),
        }
    }

    /// The value of a scalar parameter.
    fn scalar(&self, name: &str) -> Option<(f64, Span)> {
        match self.get(name)? {
            (ParamValue::Scalar(v), s) => Some((v, s)),
            (ParamValue::Range(..), _) => None,
        }
    }
}

/// λ_s is a lower bound on λ_M,3 (Eq. 31): its range must lie inside λ_M,3's.
fn lambda_s_inside_lambda_m3(p: &Resolved) -> Option<CrossError> {
    let ((slo, shi, s_span), (mlo, mhi, m3_span)) = (p.range("lambda_s")?, p.range("lambda_m3")?);
    (slo < mlo || shi > mhi).then_some(CrossError::LambdaSOutsideLambdaM3 {
        s: [slo, shi],
        m3: [mlo, mhi],
        s_span,
        m3_span,
    })
}

/// The tank's energy band needs T_min < T_max (Table 7).
fn tank_band(p: &Resolved) -> Option<CrossError> {
    let ((min, min_span), (max, max_span)) = (p.scalar("tank_min")?, p.scalar("tank_max")?);
    (min >= max).then_some(CrossError::TankBand { min, max, min_span, max_span })
}

/// Eq. (53) needs τ_base ≤ τ_max.
fn tau_order(p: &Resolved) -> Option<CrossError> {
    let ((base, base_span), (max, max_span)) = (p.scalar("tau_base")?, p.scalar("tau_max")?);
    (base > max).then_some(CrossError::TauOrder { base, max, base_span, max_span })
}

/// Each initial value must lie inside the range its parameter is adapted in (the tank's energy
/// inside a valid band [T_min, T_max]).
fn initial_values(p: &Resolved) -> Vec<CrossError> {
    let tank_band = match (p.scalar("tank_min"), p.scalar("tank_max")) {
        (Some((lo, s)), Some((hi, _))) if lo < hi => Some((lo, hi, s)),
        _ => None,
    };
    let inits: [(&'static str, Option<Bounds>); 5] = [
        ("lambda_m3_init", p.range("lambda_m3")),
        ("r_md_init", p.range("r_md")),
        ("lambda_s_init", p.range("lambda_s")),
        ("tank_init", tank_band),
        ("aac_stiffness_init", p.range("aac_stiffness")),
    ];
    let mut found = Vec::new();
    for (name, range) in inits {
        if let (Some((value, span)), Some((lo, hi, range_span))) = (p.scalar(name), range) {
            if value < lo || value > hi {
                found.push(CrossError::InitOutsideRange { name, value, range: [lo, hi], span, range_span });
            }
        }
    }
    found
}

/// Membership is positive exactly on the open support (a, c).
fn active(t: &Triangle, x: f64) -> bool {
    t.a < x && x < t.c
}

/// The points at which coverage must be tested on one (clamped) universe: every breakpoint of
/// every term inside [lo, hi], both ends, and the midpoint of each elementary interval between
/// consecutive breakpoints (on which the set of active terms is constant).
fn probe_points(v: &FaacVar) -> Vec<f64> {
    let mut bps: Vec<f64> = vec![v.lo, v.hi];
    for t in &v.terms {
        for x in [t.a, t.b, t.c] {
            if x > v.lo && x < v.hi {
                bps.push(x);
            }
        }
    }
    bps.sort_by(f64::total_cmp);
    bps.dedup();
    let mut pts = bps.clone();
    for w in bps.windows(2) {
        pts.push(0.5 * (w[0] + w[1]));
    }
    pts.sort_by(f64::total_cmp);
    pts
}

/// A point of the clamped input domain where no rule of `map` fires, if there is one. Exact:
/// the set of active terms is constant on each open elementary interval, so testing every
/// breakpoint and one point per interval decides coverage.
pub(super) fn uncovered_point(map: &FaacMap, v0: &FaacVar, v1: &FaacVar, n: usize) -> Option<(f64, f64)> {
    let (p0, p1) = (probe_points(v0), probe_points(v1));
    for &x0 in &p0 {
        let a0: Vec<usize> = (0..n).filter(|&i| v0.terms.get(i).is_some_and(|t| active(t, x0))).collect();
        for &x1 in &p1 {
            let fires = a0.iter().any(|&i0| {
                (0..n).any(|i1| {
                    v1.terms.get(i1).is_some_and(|t| active(t, x1))
                        && map.rules.get(i0 * n + i1).is_some_and(Option::is_some)
                })
            });
            if !fires {
                return Some((x0, x1));
            }
        }
    }
    None
}
