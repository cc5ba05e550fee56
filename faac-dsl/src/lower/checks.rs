//! Checks that need every map: terms outside their universe, `outside extend` without a
//! default, rules that never fire, and coverage of the input space.

use super::error::CheckError;
use super::Lowerer;
use crate::ir::{self, OutOfRange, Role, Triangle, VarId};

impl Lowerer {
    /// Checks that need every map: terms outside their universe, `outside extend` without a
    /// default, rules that can never fire, and coverage of the input space.
    pub(super) fn post_map_checks(&mut self) {
        // Inputs read by some `outside extend` map may have terms outside their universe.
        let extended: Vec<VarId> = self
            .maps
            .iter()
            .filter_map(|m| m.lowered.as_ref())
            .filter(|m| m.out_of_range == OutOfRange::Extend)
            .flat_map(|m| m.inputs)
            .collect();
        let mut outside_errors = Vec::new();
        for v in &self.vars {
            for (t, span) in &v.outside_terms {
                let allowed = v.var.role == Role::Input
                    && extended.contains(
                        &self.vars.iter().position(|x| x.var.name == v.var.name).unwrap_or(usize::MAX),
                    );
                if !allowed {
                    let term = self.scale.get(*t).cloned().unwrap_or_default();
                    outside_errors.push(CheckError::TermOutsideUniverse {
                        term,
                        variable: v.var.name.clone(),
                        universe: [v.var.lo / v.factor, v.var.hi / v.factor],
                        span: span.clone(),
                    });
                }
            }
        }
        let outside_failed: Vec<VarId> = self
            .vars
            .iter()
            .enumerate()
            .filter(|(_, v)| !v.outside_terms.is_empty())
            .map(|(i, _)| i)
            .filter(|i| !extended.contains(i) || self.vars[*i].var.role == Role::Output)
            .collect();
        for e in outside_errors {
            self.report(e);
        }
        let n = self.scale.len();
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
                for (k, rule) in map.rules.iter().enumerate() {
                    let (i0, i1) = (k / n.max(1), k % n.max(1));
                    if rule.is_none() {
                        continue;
                    }
                    let dead = [(map.inputs[0], i0), (map.inputs[1], i1)]
                        .iter()
                        .find(|(v, t)| {
                            self.vars.get(*v).is_some_and(|x| x.outside_terms.iter().any(|(o, _)| o == t))
                        })
                        .copied();
                    if let Some((v, t)) = dead {
                        let var = &self.vars[v];
                        let span = m.cell_spans.get(k).cloned().flatten().unwrap_or(m.name.span.clone());
                        found.push(CheckError::RuleNeverFires {
                            variable: var.var.name.clone(),
                            term: self.scale.get(t).cloned().unwrap_or_default(),
                            span,
                        });
                    }
                }
            }
            if map.default.is_none() {
                let (v0, v1) = (&self.vars[map.inputs[0]], &self.vars[map.inputs[1]]);
                if let Some((x0, x1)) = uncovered_point(map, &v0.var, &v1.var, n) {
                    found.push(CheckError::UncoveredInput {
                        map: map.name.clone(),
                        at: [(v0.var.name.clone(), x0 / v0.factor), (v1.var.name.clone(), x1 / v1.factor)],
                        span: m.name.span.clone(),
                    });
                }
            }
        }
        for e in found {
            self.report(e);
        }
    }
}

/// Membership is positive exactly on the open support (a, c).
fn active(t: &Triangle, x: f64) -> bool {
    t.a < x && x < t.c
}

/// The points at which coverage must be tested on one (clamped) universe: every breakpoint of
/// every term inside [lo, hi], both ends, and the midpoint of each elementary interval between
/// consecutive breakpoints (on which the set of active terms is constant).
fn probe_points(v: &ir::Variable) -> Vec<f64> {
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
pub fn uncovered_point(map: &ir::Map, v0: &ir::Variable, v1: &ir::Variable, n: usize) -> Option<(f64, f64)> {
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
