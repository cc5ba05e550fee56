//! Weighted defuzzifiers in generated code (`Evaluator::weighted`, fuzzylite 6.0 and MATLAB):
//! one term per activation, no grouping; `Automatic` reads the kind of the first activated term.

use super::expr::*;
use super::{fired_b, shapes, Entry, Gen};
use crate::analysis::shapes::is_takagi_sugeno;
use crate::ir::{WeightedKind, WeightedMode};

/// `Σ d z / Σ d` or `Σ d z` over the fired entries of output `o`, `z` the entry's term's value
/// (Takagi–Sugeno) or Tsukamoto value at its degree.
pub(super) fn weighted(
    g: &mut Gen,
    o: usize,
    entries: &[Entry],
    kind: WeightedKind,
    mode: WeightedMode,
) -> E {
    if entries.is_empty() {
        return c(f64::NAN);
    }
    let (lo, hi) = (g.sys.outputs[o].lo, g.sys.outputs[o].hi);
    let n_inputs = g.sys.inputs.len();
    // Under `Automatic`, whether the first fired entry's term is not Takagi–Sugeno (a fold in
    // trigger order: the first fired entry decides).
    let tsukamoto_mode = match mode {
        WeightedMode::TakagiSugeno => B::Lit(false),
        WeightedMode::Tsukamoto => B::Lit(true),
        WeightedMode::Automatic => {
            let (mut decided, mut tsu) = (B::Lit(false), B::Lit(false));
            for e in entries {
                let this = B::Lit(!is_takagi_sugeno(&g.sys.outputs[o].terms[e.term].shape));
                let fired = fired_b(&e.fired);
                let t = g.bind_bool(
                    "t",
                    &or(and(decided.clone(), tsu), and(not(decided.clone()), and(fired.clone(), this))),
                );
                let d = g.bind_bool("k", &or(decided, fired));
                tsu = fired_b(&t);
                decided = fired_b(&d);
            }
            tsu
        }
    };
    let (mut num, mut den) = (c(0.0), c(0.0));
    for e in entries {
        let term = &g.sys.outputs[o].terms[e.term];
        let w = local(&e.degree);
        let z = match &tsukamoto_mode {
            B::Lit(false) => shapes::membership(term, n_inputs, g.sem).subst_x(&w),
            B::Lit(true) => shapes::tsukamoto(term, n_inputs, lo, hi, g.sem).subst_x(&w),
            mode => sel(
                mode.clone(),
                shapes::tsukamoto(term, n_inputs, lo, hi, g.sem).subst_x(&w),
                shapes::membership(term, n_inputs, g.sem).subst_x(&w),
            ),
        };
        let z = g.bind("z", z);
        let fired = fired_b(&e.fired);
        num = g.bind("num", add(num, sel(fired.clone(), mul(w.clone(), z), c(0.0))));
        den = g.bind("den", add(den, sel(fired, w, c(0.0))));
    }
    match kind {
        WeightedKind::Average => div(num, den),
        WeightedKind::Sum => num,
    }
}
