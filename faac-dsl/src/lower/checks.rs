//! Checks that need every map: terms outside their universe, `outside extend` without a
//! default, rules that never fire, and coverage of the input space.

use super::{fmt_num, Lowerer};
use crate::diag::Diagnostic;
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
                    outside_errors.push(
                        Diagnostic::error("term-outside-universe", format!("term `{term}` of `{}` has no support inside [{}, {}]", v.var.name, fmt_num(v.var.lo / v.factor), fmt_num(v.var.hi / v.factor)), span.clone(), "outside the universe")
                            .with_hint("move the triangle so that it overlaps the universe; only an input read by an `outside extend` map may have terms outside it"),
                    );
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
        self.diags.extend(outside_errors);
        let n = self.scale.len();
        let mut found = Vec::new();
        for m in &self.maps {
            let Some(map) = &m.lowered else { continue };
            if map.out_of_range == OutOfRange::Extend && map.default.is_none() {
                found.push(
                    Diagnostic::error(
                        "extend-without-default",
                        format!("map `{}` uses `outside extend` but declares no default", map.name),
                        m.outside_span.clone().unwrap_or(m.name.span.clone()),
                        "needs a `default`",
                    )
                    .with_hint("far outside the universe no rule fires; add `default VALUE` for that case"),
                );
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
                        found.push(
                            Diagnostic::warning("rule-never-fires", format!("rule can never fire: `{}` is clamped to its universe, where `{}` is zero", var.var.name, self.scale.get(t).cloned().unwrap_or_default()), span, "never fires")
                                .with_hint("this map clamps its inputs; the term is only reachable by `outside extend` maps"),
                        );
                    }
                }
            }
            if map.default.is_none() {
                let (v0, v1) = (&self.vars[map.inputs[0]], &self.vars[map.inputs[1]]);
                if let Some((x0, x1)) = uncovered_point(map, &v0.var, &v1.var, n) {
                    found.push(
                        Diagnostic::error("uncovered-input", format!("no rule of map `{}` fires at {} = {}, {} = {}", map.name, v0.var.name, fmt_num(x0 / v0.factor), v1.var.name, fmt_num(x1 / v1.factor)), m.name.span.clone(), "input space not covered")
                            .with_hint("fill the empty cells (`-`) around that point, or declare `default VALUE` for where no rule fires"),
                    );
                }
            }
        }
        self.diags.extend(found);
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
