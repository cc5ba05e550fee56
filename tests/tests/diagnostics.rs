//! Every bad-input fixture in `tests/fixtures/err/` is rejected with the diagnostic code named
//! in its first line (`// expect: CODE`), as its only error; the rendered diagnostics are
//! snapshot-tested.

use faac_dsl::diag::{render, Severity};

#[test]
fn bad_inputs_are_rejected_with_the_expected_code() {
    let mut seen = 0;
    insta::glob!("../fixtures", "err/*.fz", |path| {
        seen += 1;
        let source = std::fs::read_to_string(path).expect("fixture is readable");
        let name = format!("tests/fixtures/err/{}", path.file_name().and_then(|n| n.to_str()).unwrap_or("?"));
        let expected = source
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("// expect: "))
            .map(str::trim)
            .unwrap_or_else(|| panic!("{name}: first line must be `// expect: CODE`"));
        let compiled = faac_dsl::compile(&name, &source);
        let rendered = render(&name, &source, &compiled.diagnostics);
        assert!(compiled.program.is_none(), "{name}: compiled to a program\n{rendered}");
        let errors: Vec<&str> =
            compiled.diagnostics.iter().filter(|d| d.severity == Severity::Error).map(|d| d.code).collect();
        assert_eq!(errors, [expected], "{name}: expected exactly one error `{expected}`\n{rendered}");
        assert!(compiled.diagnostics.iter().all(|d| d.hint.is_some()), "{name}: a diagnostic has no hint");
        assert!(rendered.contains(&format!("error[{expected}]")), "{name}: rendering lacks the code");
        assert!(rendered.contains("= help:"), "{name}: rendering lacks the hint");
        insta::assert_snapshot!(rendered);
    });
    assert!(seen >= 25, "only {seen} fixtures");
}
