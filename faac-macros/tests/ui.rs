//! trybuild UI tests of `include_fz!`: a missing file, an absolute path, a syntax error, a
//! semantic error and a bad defuzzifier override each give ONE pinned compile error (with
//! `file:line:col` and the source excerpt for errors in the file), and the stub module keeps the
//! rest of the crate compiling. `tests/pass/` holds what must compile: the rules under
//! `#![forbid(unsafe_code)]` with `intrinsics = false`. Paths resolve against the directory
//! trybuild builds each case in (`target/tests/trybuild/faac-macros`), so `../../../../` is the
//! repository root.
//! Regenerate the `.stderr` files with `TRYBUILD=overwrite`.

#[test]
fn include_fz_errors() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
    // And one that must compile and run: `intrinsics = false` under `#![forbid(unsafe_code)]`.
    t.pass("tests/pass/*.rs");
}
