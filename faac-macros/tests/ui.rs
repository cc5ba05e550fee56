//! UI tests of `include_fz!`: a missing file, an absolute path, a syntax error, a semantic error
//! and a bad defuzzifier override each give ONE pinned compile error (with `file:line:col` and the
//! source excerpt for errors in the file), and the stub module keeps the rest of the crate
//! compiling. `tests/pass/` holds what must compile and run: the rules under
//! `#![forbid(unsafe_code)]` with `intrinsics = false`.
//!
//! Each case is compiled by `rustc` directly, against the `faac-macros` proc-macro that cargo has
//! just built for this test (the newest `libfaac_macros-*` beside this test binary), with
//! `CARGO_MANIFEST_DIR` set to this package's directory, so paths in the cases are relative to
//! `faac-macros/`. This replaces trybuild, which builds the whole dependency tree a second time
//! in a target directory of its own (122 s of a clean `cargo test --workspace` on an idle
//! machine, 754 s on a loaded one); a case here costs one `rustc` run of a one-line crate.
//!
//! The expected output of a case is its `.stderr` file: rustc's message with the workspace's
//! path written `$WORKSPACE`, trailing spaces trimmed, and the closing "aborting due to" and "For more information" lines
//! left out. Regenerate with `FAAC_UI_OVERWRITE=1 cargo test -p faac-macros --test ui`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// This package's directory (the cases' `CARGO_MANIFEST_DIR` and `rustc`'s working directory).
fn package_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The proc-macro library cargo built for this test run: the newest `libfaac_macros-*.so`
/// (or `.dylib`/`.dll`) in the `deps` folder that holds this test binary.
fn proc_macro_library() -> PathBuf {
    let exe = std::env::current_exe().expect("the test binary's path");
    let deps = exe.parent().expect("the test binary lies in target/<profile>/deps");
    let newest = std::fs::read_dir(deps)
        .expect("the deps folder is readable")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            name.starts_with("libfaac_macros-") && [".so", ".dylib", ".dll"].iter().any(|s| name.ends_with(s))
        })
        .max_by_key(|p| std::fs::metadata(p).and_then(|m| m.modified()).ok());
    newest.expect("cargo builds libfaac_macros before this test")
}

/// Compiles `case` (a path relative to this package) as a binary crate; with `run`, also runs it.
fn rustc(case: &str, out: &Path, emit_binary: bool) -> Output {
    let lib = proc_macro_library();
    let deps = lib.parent().expect("deps folder").to_path_buf();
    let mut cmd = Command::new(std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into()));
    cmd.current_dir(package_dir())
        .env("CARGO_MANIFEST_DIR", package_dir())
        .args(["--edition", "2021", "--crate-type", "bin", "--color", "never", "--crate-name"])
        .arg(format!("ui_{}", Path::new(case).file_stem().unwrap().to_string_lossy()))
        .arg(case)
        .arg("--extern")
        .arg(format!("faac_macros={}", lib.display()))
        .arg("-L")
        .arg(format!("dependency={}", deps.display()))
        .arg("-o")
        .arg(out);
    if !emit_binary {
        cmd.arg("--emit=metadata");
    }
    cmd.output().expect("rustc runs")
}

/// rustc's stderr as pinned: workspace path replaced, closing summary lines dropped.
fn normalise(stderr: &[u8]) -> String {
    let workspace = package_dir().parent().expect("the workspace root").display().to_string();
    let text = String::from_utf8_lossy(stderr).replace(&workspace, "$WORKSPACE");
    let kept: Vec<&str> = text
        .lines()
        .map(str::trim_end)
        .filter(|l| !l.starts_with("error: aborting due to") && !l.starts_with("For more information about"))
        .collect();
    let mut s = kept.join("\n").trim_end().to_owned();
    s.push('\n');
    s
}

/// The `.rs` files of a folder of this package, sorted.
fn cases(folder: &str) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(package_dir().join(folder))
        .expect("the cases folder")
        .filter_map(Result::ok)
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".rs"))
        .map(|n| format!("{folder}/{n}"))
        .collect();
    v.sort();
    v
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("faac-macros-ui");
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir.join(name)
}

#[test]
fn include_fz_errors_are_one_pinned_error_each() {
    let overwrite = std::env::var_os("FAAC_UI_OVERWRITE").is_some();
    let all = cases("tests/ui");
    assert!(all.len() >= 5, "the UI cases are missing: {all:?}");
    let mut failures = Vec::new();
    for case in &all {
        let stem = Path::new(case).file_stem().unwrap().to_string_lossy().into_owned();
        let out = rustc(case, &scratch(&format!("{stem}.rmeta")), false);
        assert!(!out.status.success(), "{case} compiled, but it must fail");
        let got = normalise(&out.stderr);
        let errors = got.lines().filter(|l| l.starts_with("error")).count();
        if errors != 1 {
            failures.push(format!("{case}: {errors} errors, expected exactly one:\n{got}"));
        }
        let pinned = package_dir().join(case.replace(".rs", ".stderr"));
        if overwrite {
            std::fs::write(&pinned, &got).expect("write the .stderr file");
            continue;
        }
        let want = std::fs::read_to_string(&pinned).unwrap_or_default();
        if got != want {
            failures.push(format!(
                "{case}: stderr differs from {}\n--- got\n{got}--- want\n{want}",
                pinned.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn the_rules_compile_and_run_under_forbid_unsafe_code() {
    let all = cases("tests/pass");
    assert!(!all.is_empty(), "no pass case");
    for case in &all {
        let stem = Path::new(case).file_stem().unwrap().to_string_lossy().into_owned();
        let bin = scratch(&stem);
        let out = rustc(case, &bin, true);
        assert!(out.status.success(), "{case} must compile:\n{}", String::from_utf8_lossy(&out.stderr));
        let run = Command::new(&bin).output().expect("the compiled case runs");
        assert!(run.status.success(), "{case} failed when run:\n{}", String::from_utf8_lossy(&run.stderr));
    }
}
