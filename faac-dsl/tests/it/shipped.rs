//! The shipped rules compile with warnings only; snapshots of the lowered program and of the
//! rendered warnings.

use faac_dsl::diag::{render, Severity};

const SOURCE: &str = include_str!("../../../rules/faac.fz");
const NAME: &str = "rules/faac.fz";

#[test]
fn shipped_rules_compile_with_warnings_only() {
    let c = faac_dsl::compile(NAME, SOURCE);
    let rendered = render(NAME, SOURCE, &c.diagnostics);
    assert!(c.diagnostics.iter().all(|d| d.severity == Severity::Warning), "{rendered}");
    // Table 4 has jumps of three terms between neighbouring cells.
    assert!(c.diagnostics.iter().any(|d| d.code == "rule-jump"));
    let p = c.program.expect("program");
    assert_eq!(p.scale, ["NB", "NS", "ZE", "PS", "PB"]);
    assert_eq!(p.maps.len(), 3);
    assert_eq!(p.variants.len(), 10);
    // Units are converted to SI.
    let op = p.variant("faac").expect("faac");
    assert_eq!(op.value("sample_time"), Some(0.002));
    assert_eq!(op.value("aac_ref_offset"), Some(0.05));
    assert_eq!(op.value("lambda_m3_min"), Some(2.0));
    assert_eq!(op.value("lambda_m3_max"), Some(10.0));
    assert_eq!(op.values.len(), faac_dsl::ir::schema::flattened_names().len());
    // Table 1's ε universe as written, ε from the commanded motion; `faac_eps_x` reads x.
    assert_eq!(op.value("eps_scale"), Some(1.0));
    assert!(
        !op.mechanisms.eps_measured && p.variant("faac_eps_x").expect("declared").mechanisms.eps_measured
    );
    // Inheritance: aac2 starts from aac1 and overrides the fixed values.
    let aac2 = p.variant("aac2").expect("aac2");
    assert_eq!(aac2.fixed("lambda_m3"), Some(3.0));
    assert_eq!(aac2.fixed("lambda_d3"), Some(6000.0));
    assert!(aac2.mechanisms.stiffness_adaptation && !aac2.mechanisms.tank);
    assert_eq!(aac2.mafm, None);
    // Table 4, row Δf_e = NB, column f_e = PB is ZE: signature order is (fe, dfe).
    let mafm = &p.maps[p.map("mafm").expect("mafm")];
    assert_eq!(mafm.semantics, faac_dsl::ir::Semantics::EXACT);
    let grid = faac_dsl::analysis::lattice::lattice(mafm).expect("mafm fits the lattice kernel");
    assert_eq!(grid.cell(4, 0), Some(2));
    assert_eq!(grid.cell(0, 4), Some(2));
    assert_eq!(grid.cell(0, 1), Some(3));
}

#[test]
fn snapshot_of_the_lowered_program() {
    let c = faac_dsl::compile(NAME, SOURCE);
    let p = c.program.expect("program");
    insta::assert_snapshot!(faac_dsl::back::pretty::program(&p));
}

#[test]
fn snapshot_of_the_warnings() {
    let c = faac_dsl::compile(NAME, SOURCE);
    insta::assert_snapshot!(render(NAME, SOURCE, &c.diagnostics));
}
