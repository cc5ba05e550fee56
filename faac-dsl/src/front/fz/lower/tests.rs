//! Unit tests of lowering: coverage, cross checks, derived maps and variants.

use super::checks::uncovered_point;
use super::faac::{FaacMap, FaacVar, Triangle};
use super::variables::uniform_partition;
use crate::analysis::lattice::lattice;
use crate::ir::{Defuzzifier, IntegralKind, Role, Sampling, TermId};

const SMALL: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/small.fz"));

/// Compiles `SMALL` with one textual replacement (which must apply).
fn with(old: &str, new: &str) -> crate::Compiled {
    assert!(SMALL.contains(old), "`{old}` not in the base");
    crate::compile("small.fz", &SMALL.replacen(old, new, 1))
}

fn codes(c: &crate::Compiled) -> Vec<&'static str> {
    c.diagnostics.iter().map(|d| d.code).collect()
}

fn errors(c: &crate::Compiled) -> Vec<&'static str> {
    c.diagnostics.iter().filter(|d| d.is_error()).map(|d| d.code).collect()
}

fn mu(t: &Triangle, x: f64) -> f64 {
    ((x - t.a) / (t.b - t.a)).min((t.c - x) / (t.c - t.b)).max(0.0)
}

#[test]
fn the_small_base_is_clean() {
    let c = crate::compile("small.fz", SMALL);
    assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics);
    assert!(c.program.is_some());
}

/// A parameter with a schema default (`eps_scale`) may be left out, and then reads its default;
/// a file may set it; and the `eps_measured` switch is off unless a variant turns it on.
#[test]
fn an_optional_parameter_takes_its_default_and_a_switch_defaults_off() {
    let p = crate::compile("small.fz", SMALL).program.expect("compiles");
    assert_eq!(p.variant("v").and_then(|v| v.value("eps_scale")), Some(1.0));
    assert!(!p.variant("v").expect("v").mechanisms.eps_measured);
    let c = with("    tank_init          = 5 J\n", "    tank_init          = 5 J\n    eps_scale = 2e4\n");
    assert_eq!(c.program.expect("compiles").variant("w").and_then(|v| v.value("eps_scale")), Some(2e4));
    let c = with("    fixed r_md = 1\n", "    fixed r_md = 1\n    eps_measured on\n");
    let p = c.program.expect("compiles");
    assert!(p.variant("w").expect("w").mechanisms.eps_measured);
    assert!(!p.variant("v").expect("v").mechanisms.eps_measured);
    // The default passes the parameter's own domain check: a negative value does not.
    assert!(errors(&with(
        "    tank_init          = 5 J\n",
        "    tank_init          = 5 J\n    eps_scale = -1\n"
    ))
    .contains(&"out-of-domain"));
}

#[test]
fn uniform_partition_peaks_and_crossings() {
    let t = uniform_partition(-5.5, 5.5, 5);
    let peaks: Vec<f64> = t.iter().map(|t| t.b).collect();
    assert_eq!(peaks, [-5.5, -2.75, 0.0, 2.75, 5.5]);
    assert_eq!((t[0].a, t[4].c), (-8.25, 8.25));
    for k in 0..4 {
        assert_eq!(t[k].c, t[k + 1].b);
        assert_eq!(t[k + 1].a, t[k].b);
        let mid = 0.5 * (t[k].b + t[k + 1].b);
        assert!((mu(&t[k], mid) - 0.5).abs() < 1e-12);
        assert!((mu(&t[k + 1], mid) - 0.5).abs() < 1e-12);
    }
    // Memberships sum to one on the universe.
    for i in 0..=110 {
        let x = -5.5 + 0.1 * f64::from(i);
        let sum: f64 = t.iter().map(|t| mu(t, x)).sum();
        assert!((sum - 1.0).abs() < 1e-9, "sum {sum} at {x}");
    }
    let two = uniform_partition(0.0, 2.0, 2);
    assert_eq!(two, [Triangle { a: -2.0, b: 0.0, c: 2.0 }, Triangle { a: 0.0, b: 2.0, c: 4.0 }]);
    assert!(uniform_partition(0.0, 1.0, 1).is_empty());
    let ds = uniform_partition(-0.05, 0.05, 5);
    assert_eq!(ds[1].b, -0.025);
    assert_eq!(ds[4].b, 0.05);
}

#[test]
fn uniform_units_are_converted() {
    let c = with("input  spe in [0, 2e-3] m        uniform", "input  spe in [0, 2] mm uniform");
    let p = c.program.expect("program");
    let v = &p.variables[p.variable("spe").expect("spe")];
    assert_eq!((v.lo, v.hi), (0.0, 0.002));
    assert_eq!(v.unit.as_deref(), Some("mm"));
}

fn small_map(rules: Vec<Option<TermId>>) -> FaacMap {
    FaacMap { rules, ..FaacMap::with_defaults("m".into(), [0, 1], 2, 3) }
}

fn var(terms: Vec<Triangle>, lo: f64, hi: f64) -> FaacVar {
    FaacVar { name: "x".into(), role: Role::Input, lo, hi, unit: None, terms, uniform: false }
}

#[test]
fn coverage_full_table_is_covered() {
    let v = var(uniform_partition(-1.0, 1.0, 3), -1.0, 1.0);
    assert_eq!(uncovered_point(&small_map(vec![Some(1); 9]), &v, &v, 3), None);
}

#[test]
fn coverage_finds_a_missing_corner() {
    let v = var(uniform_partition(-1.0, 1.0, 3), -1.0, 1.0);
    let mut rules = vec![Some(1); 9];
    rules[8] = None;
    assert_eq!(uncovered_point(&small_map(rules), &v, &v, 3), Some((1.0, 1.0)));
}

#[test]
fn coverage_finds_a_single_breakpoint() {
    // Only ZE is positive at exactly 0: without the (ZE, ZE) rule, (0, 0) is uncovered
    // although every open interval around it is covered.
    let v = var(uniform_partition(-1.0, 1.0, 3), -1.0, 1.0);
    let mut rules = vec![Some(1); 9];
    rules[4] = None;
    assert_eq!(uncovered_point(&small_map(rules), &v, &v, 3), Some((0.0, 0.0)));
}

#[test]
fn coverage_finds_a_gap_between_supports() {
    let gap = var(
        vec![
            Triangle { a: -1.0, b: 0.0, c: 1.0 },
            Triangle { a: 1.5, b: 2.0, c: 2.5 },
            Triangle { a: 2.0, b: 3.0, c: 4.0 },
        ],
        0.0,
        3.0,
    );
    let full = var(uniform_partition(-1.0, 1.0, 3), -1.0, 1.0);
    let found = uncovered_point(&small_map(vec![Some(0); 9]), &gap, &full, 3).expect("gap");
    assert!(found.0 >= 1.0 && found.0 <= 1.5, "{found:?}");
}

#[test]
fn uncovered_map_with_default_is_accepted() {
    let c = with("        NB | PB  PB  ZE\n", "        NB | -   PB  ZE\n");
    assert_eq!(errors(&c), ["uncovered-input"]);
    let c = crate::compile(
        "small.fz",
        &SMALL.replacen("        NB | PB  PB  ZE\n", "        NB | -   PB  ZE\n", 1).replacen(
            "    defuzzify centroid exact\n",
            "    defuzzify centroid exact\n    default 0 kg\n",
            1,
        ),
    );
    assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics);
    let p = c.program.expect("program");
    assert_eq!(p.maps[0].outputs[0].default, 0.0);
    assert_eq!(lattice(&p.maps[0]).expect("a FAAC map").cell(0, 0), None);
}

#[test]
fn cross_check_lambda_s_inside_lambda_m3() {
    assert_eq!(
        errors(&with("lambda_s     = [2, 5] kg", "lambda_s     = [1, 5] kg")),
        ["lambda-s-outside-lambda-m3"]
    );
    assert_eq!(
        errors(&with("lambda_s     = [2, 5] kg", "lambda_s     = [2, 11] kg")),
        ["lambda-s-outside-lambda-m3"]
    );
    assert!(errors(&with("lambda_s     = [2, 5] kg", "lambda_s     = [2, 10] kg")).is_empty());
}

#[test]
fn cross_check_tank_band() {
    assert_eq!(errors(&with("tank_min     = 0.2 J", "tank_min     = 10 J")), ["tank-min-ge-max"]);
    assert_eq!(errors(&with("tank_min     = 0.2 J", "tank_min     = 11 J")), ["tank-min-ge-max"]);
    assert!(errors(&with("tank_min     = 0.2 J", "tank_min     = 0 J")).is_empty());
}

#[test]
fn cross_check_tau_order() {
    assert_eq!(errors(&with("tau_base     = 1 s", "tau_base     = 5001 ms")), ["tau-base-gt-max"]);
    assert!(errors(&with("tau_base     = 1 s", "tau_base     = 5 s")).is_empty());
}

#[test]
fn cross_check_initial_values() {
    for (old, new) in [
        ("lambda_m3_init     = 3 kg", "lambda_m3_init     = 1 kg"),
        ("r_md_init          = 1", "r_md_init          = 21"),
        ("lambda_s_init      = 2 kg", "lambda_s_init      = 1900 g"),
        ("tank_init          = 5 J", "tank_init          = 11 J"),
        ("aac_stiffness_init = 1000 N/m", "aac_stiffness_init = 5 N/m"),
    ] {
        assert_eq!(errors(&with(old, new)), ["init-outside-range"], "{new}");
    }
    // The ends of a range are inside it.
    assert!(errors(&with("lambda_m3_init     = 3 kg", "lambda_m3_init     = 10 kg")).is_empty());
}

#[test]
fn set_overrides_and_is_checked() {
    let c = with("    fixed r_md = 1\n", "    fixed r_md = 1\n    set tau_max = 7 s\n");
    let p = c.program.expect("program");
    assert_eq!(p.variant("w").and_then(|v| v.value("tau_max")), Some(7.0));
    assert_eq!(p.variant("v").and_then(|v| v.value("tau_max")), Some(5.0));
    let c = with("    fixed r_md = 1\n", "    fixed r_md = 1\n    set tau_max = 0.5 s\n");
    assert_eq!(errors(&c), ["tau-base-gt-max"]);
    let c = with("    fixed r_md = 1\n", "    fixed r_md = 1\n    set tau_max = 5 kg\n");
    assert_eq!(errors(&c), ["unit-mismatch"]);
}

#[test]
fn fixed_values_are_not_checked_against_ranges() {
    let c = with("fixed r_md = 1", "fixed r_md = 100");
    assert!(errors(&c).is_empty(), "{:?}", c.diagnostics);
    assert_eq!(c.program.and_then(|p| p.variant("w").and_then(|v| v.fixed("r_md"))), Some(100.0));
}

#[test]
fn derived_map_replaces_cells_and_settings() {
    let c = crate::compile(
        "small.fz",
        &format!("{SMALL}\nmap m2 : mafm {{\n    defuzzify centroid samples 101\n    rule dfe is NB and fe is PB -> NB\n}}\n"),
    );
    assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics);
    let p = c.program.expect("program");
    let m2 = &p.maps[p.map("m2").expect("m2")];
    let mafm = &p.maps[p.map("mafm").expect("mafm")];
    let sampled = Defuzzifier::Integral { kind: IntegralKind::Centroid, sampling: Sampling::Endpoints(101) };
    assert_eq!(m2.outputs[0].defuzzifier, Some(sampled));
    // fe = PB (2), dfe = NB (0) in signature order (fe, dfe).
    let (l2, l) = (lattice(m2).expect("m2"), lattice(mafm).expect("mafm"));
    assert_eq!(l.cell(2, 0), Some(1));
    assert_eq!(l2.cell(2, 0), Some(0));
    let changed = l2.cells.iter().zip(&l.cells).filter(|(a, b)| a != b).count();
    assert_eq!(changed, 1);
}

#[test]
fn extend_maps_allow_input_terms_outside_the_universe() {
    let src = SMALL.replacen(
        "input  spe in [0, 2e-3] m        uniform",
        "input  spe in [0, 2] mm {\n    NB = (-1, 0, 1)\n    ZE = (0, 1, 2.5)\n    PB = (2, 3, 4)\n}",
        1,
    ) + "\nmap r2 : rqsfm {\n    outside extend\n    default 0 kg\n}\n";
    let c = crate::compile("small.fz", &src);
    assert!(errors(&c).is_empty(), "{:?}", c.diagnostics);
    // rqsfm clamps: its three rules on spe = PB can never fire.
    let never: Vec<_> = c.diagnostics.iter().filter(|d| d.code == "rule-never-fires").collect();
    assert_eq!(never.len(), 3, "{:?}", codes(&c));
    assert!(c.program.is_some());
}

#[test]
fn every_error_is_collected() {
    let src = SMALL
        .replacen("f_contact    = 2 N", "f_contact    = 2 kg", 1)
        .replacen("ZE | NB  ZE  NB", "ZE | NB  ZQ  NB", 1)
        .replacen("input  eps in [-5e6, 5e6] N", "input  eps in [5e6, -5e6] N", 1);
    let c = crate::compile("small.fz", &src);
    let mut e = errors(&c);
    e.sort_unstable();
    assert_eq!(e, ["inverted-universe", "unit-mismatch", "unknown-term"]);
    assert!(c.program.is_none());
}

#[test]
fn brackets_in_comments_do_not_count_as_nesting() {
    let c = crate::compile("small.fz", &format!("// {}\n{SMALL}", "(".repeat(100)));
    assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics);
    let c = crate::compile("small.fz", &format!("{}\n{SMALL}", "(".repeat(100)));
    assert_eq!(errors(&c), ["nesting-too-deep"]);
}

#[test]
fn long_chains_are_reported_not_overflowed() {
    let mut src = SMALL.to_string();
    for k in 0..2000 {
        // Each variant names the next one as its parent: resolution recurses down the chain.
        src.push_str(&format!(
            "variant c{k} : {} {{ tank off }}\n",
            if k == 1999 { "w".to_string() } else { format!("c{}", k + 1) }
        ));
    }
    let c = crate::compile("small.fz", &src);
    assert!(errors(&c).contains(&"derive-too-deep"));
    let unit = format!("N{}", "*N".repeat(20000));
    let c = with("f_contact    = 2 N", &format!("f_contact    = 2 {unit}"));
    assert_eq!(errors(&c), ["unit-overflow"]);
}

#[test]
fn shipped_rules_lower_to_the_hand_built_maps() {
    let c = crate::compile(
        "rules/faac.fz",
        include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../rules/faac.fz")),
    );
    let p = c.program.expect("program");
    let hand = crate::testing::shipped_maps();
    assert_eq!(p.scale, hand.scale);
    assert_eq!(p.maps, hand.maps);
    assert_eq!(p.variables.len(), hand.variables.len());
    for (v, h) in p.variables.iter().zip(&hand.variables) {
        assert_eq!(
            (&v.name, v.role, v.lo, v.hi, &v.unit, v.uniform),
            (&h.name, h.role, h.lo, h.hi, &h.unit, h.uniform)
        );
        // The hand-built terms compute b ± h, lowering takes the neighbouring peaks (and
        // puts the end peaks exactly on lo and hi): equal up to rounding.
        let tol = 1e-12 * (v.hi - v.lo);
        let peak = |t: &crate::ir::Term| match t.shape {
            crate::ir::Shape::Triangle { b, .. } => b,
            _ => f64::NAN,
        };
        for (t, u) in v.terms.iter().zip(&h.terms) {
            let (crate::ir::Shape::Triangle { a, b, c }, crate::ir::Shape::Triangle { a: a2, b: b2, c: c2 }) =
                (&t.shape, &u.shape)
            else {
                panic!("{}: not triangles", v.name)
            };
            for (x, y) in [(a, a2), (b, b2), (c, c2)] {
                assert!((x - y).abs() <= tol, "{}: {t:?} vs {u:?}", v.name);
            }
        }
        assert_eq!(v.terms.first().map(peak), Some(v.lo));
        assert_eq!(v.terms.last().map(peak), Some(v.hi));
    }
}

#[test]
fn line_col_is_one_based() {
    let c = with("f_contact    = 2 N", "f_contact    = 2 kg");
    let src = SMALL.replacen("f_contact    = 2 N", "f_contact    = 2 kg", 1);
    let d = &c.diagnostics[0];
    let (line, col) = d.line_col(&src);
    let expected_line = src.lines().position(|l| l.contains("f_contact")).expect("line") + 1;
    assert_eq!((line, col), (expected_line, 20));
}

#[test]
fn the_general_example_compiles_to_one_system() {
    let c = crate::compile(
        "tipper.fz",
        include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/tipper.fz")),
    );
    let rendered = crate::diag::render(
        "tipper.fz",
        include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/tipper.fz")),
        &c.diagnostics,
    );
    let p = c.program.unwrap_or_else(|| panic!("{rendered}"));
    assert_eq!(p.maps.len(), 1);
    assert_eq!(p.maps[0].semantics, crate::ir::Semantics::FUZZYLITE);
    let s = &p.maps[0];
    assert_eq!((s.inputs.len(), s.outputs.len(), s.blocks.len()), (2, 2, 2));
    assert_eq!(s.blocks[0].rules.len(), 5);
    assert_eq!(s.blocks[1].conjunction, Some(crate::ir::TNorm::AlgebraicProduct));
    assert_eq!(s.outputs[1].aggregation, None);
    assert!(s.outputs[1].lock_previous && s.outputs[1].lock_range && s.outputs[1].default.is_nan());
    assert_eq!(s.outputs[0].default, 15.0);
    assert_eq!(s.inputs[0].terms[2].height, 0.8);
}

#[test]
fn a_general_map_sits_next_to_the_faac_maps() {
    let text = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/small_general.fz"));
    let c = crate::compile("small_general.fz", text);
    let rendered = crate::diag::render("small_general.fz", text, &c.diagnostics);
    let p = c.program.unwrap_or_else(|| panic!("{rendered}"));
    assert!(c.diagnostics.is_empty(), "{rendered}");
    assert_eq!(p.maps.len(), 4);
    assert_eq!(p.maps[3].name, "gm");
    assert_eq!(p.maps[3].semantics, crate::ir::Semantics::FUZZYLITE);
    for m in &p.maps[..3] {
        assert_eq!(m.semantics, crate::ir::Semantics::EXACT);
        assert!(lattice(m).is_ok(), "{} fits the lattice kernel", m.name);
    }
    let v = p.variant("v").expect("variant v");
    assert_eq!(v.rqsfm, p.map("rqsfm"));
}
