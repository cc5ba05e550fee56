//! Every map of `rules/faac.fz`, converted by `fuzzy::from_map`, gives through this evaluator what
//! the FAAC evaluator `crate::eval` gives: exact vs exact, midpoint vs midpoint, endpoints vs
//! samples, within 1e-12 of the output range on a grid (breakpoints included, out of range too).

use crate::eval::eval_with;
use crate::fuzzy::{from_map, Defuzzifier, IntegralKind, Sampling, System};
use crate::ir::{Defuzz, Program};

fn program() -> Program {
    let source = include_str!("../../../../../rules/faac.fz");
    let compiled = crate::compile("faac.fz", source);
    compiled.program.expect("rules/faac.fz compiles")
}

fn with_sampling(system: &System, sampling: Sampling) -> System {
    let mut s = system.clone();
    s.outputs[0].defuzzifier = Some(Defuzzifier::Integral { kind: IntegralKind::Centroid, sampling });
    s
}

/// A grid over `[lo, hi]` widened by a quarter on each side, with every term breakpoint.
fn grid(lo: f64, hi: f64, breakpoints: &[f64]) -> Vec<f64> {
    let n = 37;
    let (a, b) = (lo - 0.25 * (hi - lo), hi + 0.25 * (hi - lo));
    let mut xs: Vec<f64> = (0..=n).map(|i| a + (b - a) * f64::from(i) / f64::from(n)).collect();
    xs.extend_from_slice(breakpoints);
    xs
}

#[test]
fn every_faac_map_agrees_with_the_faac_evaluator() {
    let p = program();
    let mut checked = 0;
    for (id, map) in p.maps.iter().enumerate() {
        let system = from_map(&p, map);
        let range = system.outputs[0].hi - system.outputs[0].lo;
        let axes: Vec<Vec<f64>> = system
            .inputs
            .iter()
            .map(|v| {
                let bps: Vec<f64> = v
                    .terms
                    .iter()
                    .flat_map(|t| match t.shape {
                        crate::fuzzy::Shape::Triangle { a, b, c } => vec![a, b, c],
                        _ => vec![],
                    })
                    .collect();
                grid(v.lo, v.hi, &bps)
            })
            .collect();
        for (sampling, defuzz) in [
            (Sampling::Exact, Defuzz::Exact),
            (Sampling::Midpoint(100), Defuzz::Midpoint(100)),
            (Sampling::Midpoint(1000), Defuzz::Midpoint(1000)),
            (Sampling::Endpoints(101), Defuzz::Samples(101)),
        ] {
            let s = with_sampling(&system, sampling);
            for &x0 in &axes[0] {
                for &x1 in &axes[1] {
                    let ours = crate::fuzzy::eval::eval(&s, &[x0, x1])[0];
                    let theirs = eval_with(&p, id, defuzz, x0, x1);
                    assert!(
                        (ours - theirs).abs() <= 1e-12 * range,
                        "map {} {sampling:?} at ({x0}, {x1}): {ours} vs {theirs}",
                        map.name
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 10_000, "{checked}");
}
