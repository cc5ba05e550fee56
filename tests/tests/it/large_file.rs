//! The front end on large generated files (`faac_tests::large`): every declaration is lowered
//! and every fault reported, once, and the diagnostics render, with their line numbers. (The
//! time is measured by `tests/bench/benches/check.rs`; this test checks the counts.)

use faac_dsl::diag::render;
use faac_tests::large;

const N: usize = 20_000;

#[test]
fn many_variants_compile_without_diagnostics() {
    let source = large::variants(N);
    let compiled = faac_dsl::compile("variants.fz", &source);
    assert!(compiled.diagnostics.is_empty(), "{:?}", compiled.diagnostics.first());
    let program = compiled.program.expect("compiles");
    // `v` and `w` of the base, then the generated ones.
    assert_eq!(program.variants.len(), N + 2);
    assert_eq!(program.variants.last().map(|v| v.name.as_str()), Some(format!("v{}", N - 1).as_str()));
}

#[test]
fn many_empty_blocks_compile_without_diagnostics() {
    let compiled = faac_dsl::compile("params.fz", &large::empty_params(N));
    assert!(compiled.diagnostics.is_empty(), "{:?}", compiled.diagnostics.first());
    assert_eq!(compiled.program.map(|p| p.param_blocks.len()), Some(N + 2));
}

#[test]
fn every_bad_block_is_reported_once_and_rendered_at_its_line() {
    let source = large::bad_params(N);
    let compiled = faac_dsl::compile("bad.fz", &source);
    assert!(compiled.program.is_none());
    assert_eq!(compiled.diagnostics.len(), N);
    assert!(compiled.diagnostics.iter().all(|d| d.code == "unknown-parameter"));
    let rendered = render("bad.fz", &source, &compiled.diagnostics);
    assert_eq!(rendered.matches("error[unknown-parameter]").count(), N);
    let base_lines = large::BASE.lines().count();
    let col = format!("params b{} {{ ", N - 1).len() + 1;
    let last = format!("--> bad.fz:{}:{col}", base_lines + N);
    assert!(rendered.contains(&last), "no `{last}` in the rendering");
}

#[test]
fn a_duplicate_among_many_blocks_is_found() {
    let mut source = large::empty_params(N);
    source.push_str("params p7 { }\n");
    let compiled = faac_dsl::compile("dup.fz", &source);
    let codes: Vec<&str> = compiled.diagnostics.iter().map(|d| d.code).collect();
    assert_eq!(codes, ["duplicate-block"]);
}
