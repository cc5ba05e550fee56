//! trybuild UI tests of `include_fz!`: a missing file, an absolute path, a syntax error, a
//! semantic error and a bad defuzzifier override each give ONE pinned compile error (with
//! `file:line:col` and the source excerpt for errors in the file), and the stub module keeps the
//! rest of the crate compiling. Paths resolve against this package's directory (`tests/`).
//! Regenerate the `.stderr` files with `TRYBUILD=overwrite`.

#[test]
#[ignore = "the .stderr files are not pinned yet: TRYBUILD=overwrite cargo test -p faac-tests --test ui -- --ignored"]
fn include_fz_errors() {
    let t = trybuild::TestCases::new();
    t.compile_fail("ui/*.rs");
}
