//! The shipped rules compile (warnings only); snapshots of the lowered program and warnings.

const SOURCE: &str = include_str!("../../rules/faac.fz");
const NAME: &str = "rules/faac.fz";

#[test]
fn shipped_rules_compile_with_warnings_only() {
    let c = faac_dsl::compile(NAME, SOURCE);
    let rendered = faac_dsl::diag::render(NAME, SOURCE, &c.diagnostics);
    assert!(!c.has_errors(), "{rendered}");
    let p = c.program.expect("program");
    assert_eq!(p.scale, ["NB", "NS", "ZE", "PS", "PB"]);
    assert_eq!(p.maps.len(), 3);
    assert_eq!(p.variants.len(), 8);
    println!("{rendered}");
    println!("{}", faac_dsl::pretty::program(&p));
}
