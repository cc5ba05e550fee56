//! Round trips: export the shipped maps, read the text back, compare with the IR.

use super::read::{read_fis, read_fll, ReadSystem, ReadVariable};
use super::*;
use crate::eval::fallback;
use crate::ir::{Defuzz, MapId, OutOfRange, Program, Variable};
use crate::testing::shipped_maps;

fn same_variable(p: &Program, v: &Variable, r: &ReadVariable) {
    assert_eq!(r.name, v.name);
    assert_eq!((r.lo, r.hi), (v.lo, v.hi), "{}", v.name);
    let expected: Vec<_> = p.scale.iter().cloned().zip(v.terms.iter().copied()).collect();
    assert_eq!(r.terms, expected, "{}", v.name);
}

/// Checks that a system read back describes map `map` of `p`: name, variables in signature
/// order, triangles, and exactly the table's rules.
fn describes(p: &Program, map: MapId, r: &ReadSystem) {
    let m = &p.maps[map];
    assert_eq!(r.name, m.name);
    assert_eq!(r.inputs.len(), 2);
    for (k, &input) in m.inputs.iter().enumerate() {
        same_variable(p, &p.variables[input], &r.inputs[k]);
    }
    same_variable(p, &p.variables[m.output], &r.output);
    let n = p.scale.len();
    let mut expected = Vec::new();
    for i0 in 0..n {
        for i1 in 0..n {
            if let Some(k) = m.rule(i0, i1, n) {
                expected.push((p.scale[i0].clone(), p.scale[i1].clone(), p.scale[k].clone()));
            }
        }
    }
    assert_eq!(r.rules, expected, "{}", m.name);
}

#[test]
fn fll_round_trip_describes_the_same_maps() {
    let p = shipped_maps();
    let systems = read_fll(&to_fll(&p)).unwrap();
    assert_eq!(systems.len(), p.maps.len());
    for (map, r) in systems.iter().enumerate() {
        describes(&p, map, r);
        assert_eq!(r.lock_range, vec![true, true]);
        assert_eq!(r.resolution, Some(fll::EXACT_RESOLUTION));
        assert_eq!(r.default, Some(0.0));
        // One map alone is the same engine.
        assert_eq!(read_fll(&to_fll_map(&p, map)).unwrap(), vec![r.clone()]);
    }
}

#[test]
fn fll_carries_policy_resolution_and_default() {
    let mut p = shipped_maps();
    p.maps[0].out_of_range = OutOfRange::Extend;
    p.maps[0].default = Some(0.25);
    p.maps[0].defuzz = Defuzz::Midpoint(100);
    p.maps[1].defuzz = Defuzz::Samples(101);
    p.maps[2].rules[7] = None;
    let systems = read_fll(&to_fll(&p)).unwrap();
    assert_eq!(systems[0].lock_range, vec![false, false]);
    assert_eq!(systems[0].default, Some(0.25));
    assert_eq!(systems[0].resolution, Some(100));
    assert_eq!(systems[1].resolution, Some(101));
    assert_eq!(systems[2].default, Some(fallback(&p.maps[2], &p.variables[p.maps[2].output])));
    assert_eq!(systems[2].rules.len(), 24);
    describes(&p, 2, &systems[2]);
}

#[test]
fn fis_round_trip_describes_the_same_maps() {
    let mut p = shipped_maps();
    p.maps[1].rules[0] = None;
    let text = to_fis(&p);
    assert!(text.contains("Type='mamdani'") && text.contains("DefuzzMethod='centroid'"));
    let systems = read_fis(&text).unwrap();
    assert_eq!(systems.len(), p.maps.len());
    for (map, r) in systems.iter().enumerate() {
        describes(&p, map, r);
        assert_eq!(read_fis(&to_fis_map(&p, map)).unwrap(), vec![r.clone()]);
    }
}

#[test]
fn first_lines_of_each_format() {
    let p = shipped_maps();
    let fll = to_fll_map(&p, 0);
    assert!(fll.starts_with("Engine: mafm\n"));
    // Table 4, row Δf_e = NB, column f_e = PB: ZE.
    assert!(fll.contains("  rule: if fe is PB and dfe is NB then d_lambda_m3 is ZE\n"));
    assert!(fll.contains("  term: NB Triangle -8.25 -5.5 -2.75\n"));
    let fis = to_fis_map(&p, 0);
    assert!(fis.starts_with("[System]\nName='mafm'\nType='mamdani'\n"));
    assert!(fis.contains("MF1='NB':'trimf',[-8.25 -5.5 -2.75]\n"));
    // fe = PB (5), dfe = NB (1) → ZE (3).
    assert!(fis.contains("\n5 1, 3 (1) : 1\n"));
}

#[test]
fn readers_report_errors_instead_of_panicking() {
    assert!(read_fll("term: NB Triangle 1 2 3").is_err());
    assert!(read_fll("Engine: x\nInputVariable: a\n  range: 1\n").is_err());
    assert!(read_fll("Engine: x\n").is_err());
    assert!(read_fis("[System]\nName='x'\n[Input1]\nMF1='NB':'gaussmf',[1 2]\n").is_err());
    assert!(read_fis("[Rules]\n1 1, 1 (1) : 1\n").is_err());
    assert!(read_fis("[System]\n[Input1]\n[Input2]\n[Output1]\n[Rules]\n1 1, 1 (1) : 1\n").is_err());
}
