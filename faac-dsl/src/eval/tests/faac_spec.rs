//! The FAAC maps through the one evaluator: hand-computed cases, the closed form of the exact
//! centroid over a uniform partition (derived in the documentation of the lattice kernel's
//! `exact_uniform`) and convergence of the sampled centroids.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::analysis::lattice::lattice;
use crate::analysis::sampling::points;
use crate::ir::{Defuzzifier, IntegralKind, MapId, Program, Sampling};
use crate::testing::shipped_maps;

const MAFM: MapId = 0;
const DMRFM: MapId = 1;
const RQSFM: MapId = 2;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

/// Map `map` of `p` at `(x0, x1)`.
fn eval(p: &Program, map: MapId, x0: f64, x1: f64) -> f64 {
    crate::eval::eval(&p.maps[map], &[x0, x1])[0]
}

/// Map `map` of `p` at `(x0, x1)` with its centroid sampled by `sampling`.
fn eval_with(p: &Program, map: MapId, sampling: Sampling, x0: f64, x1: f64) -> f64 {
    let mut s = p.maps[map].clone();
    s.outputs[0].defuzzifier = Some(Defuzzifier::Integral { kind: IntegralKind::Centroid, sampling });
    crate::eval::eval(&s, &[x0, x1])[0]
}

/// The index of rule `(i0, i1)` in a FAAC map's block (one rule per cell, row-major).
fn rule(i0: usize, i1: usize) -> usize {
    i0 * 5 + i1
}

/// `mafm` with every rule removed except `(fe ZE, dfe NB) → PB`.
fn only_ze_nb_rule() -> Program {
    let mut p = shipped_maps();
    let keep = p.maps[MAFM].blocks[0].rules[rule(2, 0)].clone();
    p.maps[MAFM].blocks[0].rules = vec![keep];
    p
}

#[test]
fn single_rule_at_full_strength_is_the_centroid_of_the_cut_triangle() {
    // fe = 0 is the peak of ZE, dfe = −1000 the peak of NB: only (ZE, NB) → PB fires, w = 1.
    // PB = (0.25, 0.5, 0.75) cut at the universe end 0.5 is a right triangle rising on
    // [0.25, 0.5]: centroid 0.25 + (2/3)·0.25 = 5/12.
    let p = shipped_maps();
    assert!(close(eval(&p, MAFM, 0.0, -1000.0), 5.0 / 12.0, 1e-15));
}

#[test]
fn single_clipped_rule_matches_hand_integration() {
    // fe = 1.375 gives μ_ZE = 0.5, dfe = −1000 gives μ_NB = 1: w = 0.5. The clipped PB on
    // [0.25, 0.5] is a ramp to 0.375 then a plateau at 0.5: area 3/32, moment 29/768,
    // centroid 29/72.
    let p = only_ze_nb_rule();
    let mut ev = crate::eval::Evaluator::new(&p.maps[MAFM]);
    assert!(close(ev.process(&[1.375, -1000.0])[0], 29.0 / 72.0, 1e-15));
    assert_eq!(ev.fuzzy_set(0).len(), 1);
    let pl = crate::eval::exact::aggregate_pl(&ev, 0).expect("min/max");
    let (area, moment) = pl.area_moment();
    assert!(close(area, 3.0 / 32.0, 1e-15), "area {area}");
    assert!(close(moment, 29.0 / 768.0, 1e-15), "moment {moment}");
}

#[test]
fn two_clipped_rules_add_up_where_they_do_not_overlap() {
    // Keep (ZE, NB) → PB and add (ZE, NS) → NS. At fe = 0, dfe = −750: μ_NB = μ_NS = 0.5, so
    // both fire at 0.5. NS = (−0.5, −0.25, 0) clipped at 0.5 is a trapezoid on [−0.5, 0]:
    // area 0.5·0.5 − 2·(0.125·0.5/2) = 0.1875, centroid −0.25 by symmetry. PB clipped at 0.5 and
    // cut at 0.5: area 3/32, moment 29/768 (as above). The supports do not overlap.
    let mut p = only_ze_nb_rule();
    let mut extra = shipped_maps().maps[MAFM].blocks[0].rules[rule(2, 1)].clone();
    extra.conclusions[0].term = 1;
    p.maps[MAFM].blocks[0].rules.push(extra);
    let area = 0.1875 + 3.0 / 32.0;
    let moment = 0.1875 * -0.25 + 29.0 / 768.0;
    assert!(close(eval(&p, MAFM, 0.0, -750.0), moment / area, 1e-15));
}

#[test]
fn symmetric_cases_give_zero() {
    let p = shipped_maps();
    // (ZE, ZE) → ZE alone.
    assert_eq!(eval(&p, MAFM, 0.0, 0.0), 0.0);
    assert_eq!(eval(&p, DMRFM, 0.0, 0.0), 0.0);
    // An odd table (consequent = first input's term) on symmetric universes gives an odd map:
    // f(0, x1) = 0 and f(−x0, x1) = −f(x0, x1).
    let mut odd = shipped_maps();
    for (cell, r) in odd.maps[MAFM].blocks[0].rules.iter_mut().enumerate() {
        r.conclusions[0].term = cell / 5;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..1000 {
        let x0 = rng.gen_range(-5.5..5.5);
        let x1 = rng.gen_range(-1000.0..1000.0);
        assert!(close(eval(&odd, MAFM, 0.0, x1), 0.0, 1e-15));
        let (pos, neg) = (eval(&odd, MAFM, x0, x1), eval(&odd, MAFM, -x0, x1));
        assert!(close(pos, -neg, 1e-15), "{x0} {x1}: {pos} vs {neg}");
    }
}

#[test]
fn dmrfm_is_even_in_both_inputs() {
    // Table 5 is symmetric under fe → −fe and under Δf_e → −Δf_e.
    let p = shipped_maps();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for _ in 0..1000 {
        let x0 = rng.gen_range(-5.5..5.5);
        let x1 = rng.gen_range(-1000.0..1000.0);
        let v = eval(&p, DMRFM, x0, x1);
        assert!(close(v, eval(&p, DMRFM, -x0, x1), 1e-12));
        assert!(close(v, eval(&p, DMRFM, x0, -x1), 1e-12));
    }
}

#[test]
fn nan_clamp_and_extend() {
    let mut p = shipped_maps();
    assert!(eval(&p, MAFM, f64::NAN, 0.0).is_nan());
    assert!(eval(&p, MAFM, 0.0, f64::NAN).is_nan());
    // Clamp: anything beyond the universe is the edge.
    assert_eq!(eval(&p, MAFM, 1e9, -1e9), eval(&p, MAFM, 5.5, -1000.0));
    assert_eq!(eval(&p, MAFM, f64::INFINITY, f64::NEG_INFINITY), eval(&p, MAFM, 5.5, -1000.0));
    // Extend: far outside, no term fires, so the default is returned.
    for i in &mut p.maps[MAFM].inputs {
        i.lock_range = false;
    }
    p.maps[MAFM].outputs[0].default = 0.125;
    assert_eq!(eval(&p, MAFM, 100.0, 0.0), 0.125);
    assert_eq!(eval(&p, MAFM, f64::INFINITY, 0.0), 0.125);
    p.maps[MAFM].outputs[0].default = 0.0;
    assert_eq!(eval(&p, MAFM, 100.0, 0.0), 0.0);
    // Inside the universe, extend and clamp agree.
    assert_eq!(eval(&p, MAFM, 1.0, 200.0), eval(&shipped_maps(), MAFM, 1.0, 200.0));
}

#[test]
fn empty_rule_table_falls_back() {
    let mut p = shipped_maps();
    p.maps[RQSFM].blocks[0].rules.clear();
    for sampling in [Sampling::Exact, Sampling::Endpoints(101), Sampling::Midpoint(100)] {
        assert_eq!(eval_with(&p, RQSFM, sampling, 0.0, 1e-3), 0.0);
    }
    p.maps[RQSFM].outputs[0].default = -0.01;
    assert_eq!(eval(&p, RQSFM, 0.0, 1e-3), -0.01);
}

#[test]
fn sample_grids_follow_the_contract() {
    assert_eq!(points(-1.0, 1.0, Sampling::Endpoints(5)), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
    assert_eq!(points(0.0, 1.0, Sampling::Midpoint(4)), vec![0.125, 0.375, 0.625, 0.875]);
    assert_eq!(points(0.0, 1.0, Sampling::Endpoints(1)), vec![0.0]);
    assert!(points(0.0, 1.0, Sampling::Endpoints(0)).is_empty());
}

/// The closed form of the exact centroid (see `codegen::exact_uniform`) for a uniform five-term
/// output partition on `[p0, p4]`, from the per-term strengths `w_k` (max over the rules with
/// consequent `k`).
fn closed_form(w: [f64; 5], p0: f64, h: f64) -> f64 {
    let mut num = 0.0;
    let mut den = 0.0;
    for k in 0..4 {
        let (a, b) = (w[k], w[k + 1]);
        let c = a.min(b).min(0.5);
        let area = (a - a * a / 2.0) + (b - b * b / 2.0) - (c - c * c);
        let moment = (1.0 - (1.0 - a).powi(3)) / 6.0 + (b / 2.0 - b.powi(3) / 6.0) - (c - c * c) / 2.0;
        let pk = p0 + f64::from(k as u32) * h;
        num += h * (pk * area + h * moment);
        den += h * area;
    }
    num / den
}

/// μ of a triangle, `max(0, min(rising, falling))`, written independently of the evaluator.
fn mu(t: &crate::analysis::lattice::Tri, x: f64) -> f64 {
    ((x - t.a) / (t.b - t.a)).min((t.c - x) / (t.c - t.b)).max(0.0)
}

/// Per-term strengths of the output of `map` at `(x0, x1)`, from the rules directly.
fn term_strengths(p: &Program, map: MapId, x0: f64, x1: f64) -> [f64; 5] {
    let l = lattice(&p.maps[map]).expect("a FAAC map");
    let (v0, v1) = (&l.inputs[0], &l.inputs[1]);
    let (x0, x1) = (x0.clamp(v0.lo, v0.hi), x1.clamp(v1.lo, v1.hi));
    let mut w = [0.0; 5];
    for i0 in 0..5 {
        for i1 in 0..5 {
            if let Some(k) = l.cell(i0, i1) {
                w[k] = f64::max(w[k], mu(&v0.terms[i0], x0).min(mu(&v1.terms[i1], x1)));
            }
        }
    }
    w
}

fn random_input(p: &Program, map: MapId, rng: &mut ChaCha8Rng) -> (f64, f64) {
    let m = &p.maps[map];
    let (v0, v1) = (&m.inputs[0], &m.inputs[1]);
    // 10 % beyond each side, so that clamping is exercised too.
    let (s0, s1) = (0.1 * (v0.hi - v0.lo), 0.1 * (v1.hi - v1.lo));
    (rng.gen_range(v0.lo - s0..v0.hi + s0), rng.gen_range(v1.lo - s1..v1.hi + s1))
}

#[test]
fn exact_agrees_with_the_uniform_closed_form() {
    let p = shipped_maps();
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    for map in [MAFM, DMRFM, RQSFM] {
        let out = &p.maps[map].outputs[0];
        let h = (out.hi - out.lo) / 4.0;
        let mut worst: f64 = 0.0;
        for _ in 0..5000 {
            let (x0, x1) = random_input(&p, map, &mut rng);
            let expected = closed_form(term_strengths(&p, map, x0, x1), out.lo, h);
            let got = eval(&p, map, x0, x1);
            worst = worst.max((got - expected).abs());
        }
        // Relative to the output span; the closed form and the breakpoint algorithm round
        // differently, nothing more.
        assert!(worst <= 1e-12 * (out.hi - out.lo), "{}: {worst:e}", p.maps[map].name);
    }
}

/// Worst |sampled − exact| over a fixed set of random points, relative to the output span.
fn worst_sampled_error(p: &Program, map: MapId, defuzz: Sampling) -> f64 {
    let out = &p.maps[map].outputs[0];
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    (0..300)
        .map(|_| {
            let (x0, x1) = random_input(p, map, &mut rng);
            (eval_with(p, map, defuzz, x0, x1) - eval(p, map, x0, x1)).abs()
        })
        .fold(0.0, f64::max)
        / (out.hi - out.lo)
}

#[test]
fn midpoint_converges_to_exact_as_one_over_n_squared() {
    let p = shipped_maps();
    for map in [MAFM, DMRFM, RQSFM] {
        let errs: Vec<f64> = [100, 1000, 10_000]
            .iter()
            .map(|&n| worst_sampled_error(&p, map, Sampling::Midpoint(n)))
            .collect();
        for (i, e) in errs.iter().enumerate() {
            // Error bound C/N² of the span with C = 10 (measured: about 2.2 for mafm); a
            // first-order error would be near 1e-2 at N = 100 and fail this by far.
            let n = 100.0 * 10f64.powi(i as i32);
            assert!(*e <= 10.0 / (n * n), "{} midpoint {n}: {e:e}", p.maps[map].name);
        }
        // Each tenfold N cuts the error by far more than tenfold (≈ 100×).
        println!("{} midpoint errors at N = 1e2, 1e3, 1e4: {errs:?}", p.maps[map].name);
        assert!(errs[1] < errs[0] / 30.0 && errs[2] < errs[1] / 30.0, "{}: {errs:?}", p.maps[map].name);
    }
}

#[test]
fn matlab_samples_converge_to_exact() {
    let p = shipped_maps();
    for map in [MAFM, DMRFM, RQSFM] {
        let errs: Vec<f64> = [101, 1001, 10_001]
            .iter()
            .map(|&n| worst_sampled_error(&p, map, Sampling::Endpoints(n)))
            .collect();
        // The inclusive sum weights the two ends fully (a trapezoid rule would halve them), so
        // the error falls only as 1/N.
        for (i, e) in errs.iter().enumerate() {
            let n = 100.0 * 10f64.powi(i as i32);
            assert!(*e <= 1.0 / n, "{} samples {n}: {e:e}", p.maps[map].name);
        }
        println!("{} samples errors at N = 101, 1001, 10001: {errs:?}", p.maps[map].name);
        assert!(errs[1] < errs[0] / 5.0 && errs[2] < errs[1] / 5.0, "{}: {errs:?}", p.maps[map].name);
    }
}
