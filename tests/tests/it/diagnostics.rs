//! Every bad-input fixture in `tests/fixtures/err/` is rejected with the diagnostic code named
//! in its first line (`// expect: CODE`), as its only error; the rendered diagnostics are
//! snapshot-tested.

use faac_dsl::diag::{render, Severity};

#[test]
fn bad_inputs_are_rejected_with_the_expected_code() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/err");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .expect("the fixtures folder is readable")
        .map(|e| e.expect("a readable folder entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "fz"))
        .collect();
    paths.sort();
    for path in &paths {
        let file = path.file_name().and_then(|n| n.to_str()).unwrap_or("?");
        let bytes = std::fs::read(path).expect("fixture is readable");
        let name = format!("tests/fixtures/err/{file}");
        // Read as the `faac` command and `include_fz!` read a file; the first line may end in
        // `\n`, `\r\n` or `\r`.
        let (source, compiled) = faac_dsl::compile_bytes(&name, &bytes);
        let expected = source
            .split(['\n', '\r'])
            .next()
            .and_then(|l| l.strip_prefix("// expect: "))
            .map(str::trim)
            .unwrap_or_else(|| panic!("{name}: first line must be `// expect: CODE`"));
        let rendered = render(&name, &source, &compiled.diagnostics);
        assert!(compiled.program.is_none(), "{name}: compiled to a program\n{rendered}");
        let errors: Vec<&str> =
            compiled.diagnostics.iter().filter(|d| d.severity == Severity::Error).map(|d| d.code).collect();
        assert_eq!(errors, [expected], "{name}: expected exactly one error `{expected}`\n{rendered}");
        assert!(compiled.diagnostics.iter().all(|d| d.hint.is_some()), "{name}: a diagnostic has no hint");
        assert!(rendered.contains(&format!("error[{expected}]")), "{name}: rendering lacks the code");
        assert!(rendered.contains("= help:"), "{name}: rendering lacks the hint");
        // One snapshot per fixture, named as `insta::glob!` names them (`…@FILE.snap`).
        insta::with_settings!({ snapshot_suffix => file, input_file => path }, {
            insta::assert_snapshot!(rendered);
        });
    }
    assert!(paths.len() >= 25, "only {} fixtures", paths.len());
}
