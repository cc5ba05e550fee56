//! `faac import` and `faac eval` end to end, on our own engines and on MATLAB's tipper, against
//! the datasets pyfuzzylite 8.0.6 (and, for the `.fis`, an independent transcription of MATLAB's
//! evalfis) computed offline (`tests/scripts/gen_import_fixtures.py`; the datasets are committed).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const FIXTURES: &str = "tests/fixtures/import";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn faac(args: &[&str], stdin: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_faac"))
        .args(args)
        .current_dir(root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("faac runs");
    child.stdin.take().unwrap().write_all(stdin).unwrap();
    child.wait_with_output().unwrap()
}

/// A fresh path in the test folder (what an earlier run left there is removed: `import -o`
/// refuses to replace a file without `--force`).
fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("import_eval");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let _ = std::fs::remove_file(&path);
    path
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn dataset(name: &str) -> Vec<u8> {
    std::fs::read(root().join(FIXTURES).join(name)).unwrap()
}

/// The worst errors `faac eval --check` reported, one per output.
fn worst_errors(stderr: &str) -> Vec<f64> {
    stderr
        .lines()
        .filter_map(|l| match l.split("worst error ").nth(1) {
            Some(rest) => Some(rest.split_whitespace().next().unwrap().parse().unwrap()),
            None => l.contains("(every row exact)").then_some(0.0),
        })
        .collect()
}

/// Imports `engine`, then evaluates the `.fz` it wrote on `dataset` with `--check tol` (plus
/// `extra` arguments); returns the worst error of each output.
fn import_then_eval(engine: &str, dataset_name: &str, tol: &str, extra: &[&str]) -> Vec<f64> {
    let fz = tmp(&format!("{}.fz", engine.replace('.', "_")));
    let fz = fz.to_str().unwrap();
    let out = faac(&["import", &format!("{FIXTURES}/{engine}"), "-o", fz], b"");
    assert_eq!(out.status.code(), Some(0), "import {engine}: {}", text(&out.stderr));
    let mut args = vec!["eval", fz, "--check", tol];
    args.extend_from_slice(extra);
    let out = faac(&args, &dataset(dataset_name));
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "eval {engine}: {stderr}");
    let worst = worst_errors(&stderr);
    assert!(!worst.is_empty(), "{stderr}");
    eprintln!("{engine} on {dataset_name}: worst {worst:?}");
    worst
}

#[test]
fn our_engines_import_and_evaluate_as_pyfuzzylite_does() {
    for engine in ["tipper", "sugeno_linear", "hybrid_blocks", "tsukamoto_mix"] {
        let worst = import_then_eval(&format!("{engine}.fll"), &format!("{engine}.fld"), "1e-12", &[]);
        assert!(worst.iter().all(|&w| w <= 1e-12), "{engine}: {worst:?}");
    }
}

#[test]
fn matlab_tipper_fis_evaluates_as_matlab_does() {
    // MATLAB's own semantics: 101 points including both ends.
    let worst = import_then_eval("tipper.fis", "tipper.matlab.fld", "1e-12", &[]);
    assert!(worst[0] <= 1e-12, "{worst:?}");
    // With fuzzylite's sampling and semantics the same file gives fuzzylite's values (the dataset, made by
    // fuzzylite's C++ tool, has no NaN row: tests/scripts/gen_cpp_datasets.py); at a NaN input a
    // FIS output's default is MATLAB's range midpoint, where an FLL output's is NaN.
    let fz = tmp("tipper_fis_mid.fz");
    let out = faac(&["import", &format!("{FIXTURES}/tipper.fis"), "-o", fz.to_str().unwrap()], b"");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let data = text(&dataset("tipper.fld"));
    let (numbers, nan_row): (Vec<&str>, Vec<&str>) = data.lines().skip(1).partition(|l| !l.contains("nan"));
    assert!(nan_row.is_empty(), "{nan_row:?}");
    let table = format!("service food tip\n{}\n", numbers.join("\n"));
    let args = [
        "eval",
        fz.to_str().unwrap(),
        "--defuzz",
        "midpoint:1000",
        "--semantics",
        "fuzzylite",
        "--check",
        "1e-12",
    ];
    let out = faac(&args, table.as_bytes());
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    // At a NaN input: MATLAB's semantics (exact, NaN propagates: `ir::Semantics::MATLAB`, a
    // documented choice, since MATLAB documents none) give NaN; fuzzylite's give the default.
    let out = faac(&["eval", fz.to_str().unwrap()], b"service food\nnan nan\n");
    assert_eq!(text(&out.stdout), "service food tip\nnan nan nan\n");
    let out = faac(&["eval", fz.to_str().unwrap(), "--semantics", "fuzzylite"], b"service food\nnan nan\n");
    assert_eq!(text(&out.stdout), "service food tip\nnan nan 15\n");
}

#[test]
fn a_failed_check_exits_1_and_names_the_row() {
    let mut data = text(&dataset("tipper.fld"));
    data = data.replacen("5.006981693432684", "5.1", 1);
    let out = faac(&["eval", &format!("{FIXTURES}/tipper.fll"), "--check", "1e-9"], data.as_bytes());
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("FAILED: tip: worst error"), "{stderr}");
    assert!(stderr.contains("(row 1, line 2); 1 of 754 rows beyond tolerance"), "{stderr}");
}

#[test]
fn eval_keeps_the_table_and_fills_the_outputs() {
    let out = faac(&["eval", &format!("{FIXTURES}/tipper.fll")], b"note food service\n7 2 1\n8 nan nan\n");
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines[0], "note food service tip", "{stdout}");
    assert!(lines[1].starts_with("7 2 1 "), "{stdout}");
    // Nothing fires on NaN inputs: NaN, the FLL output's default.
    assert_eq!(lines[2], "8 nan nan nan", "{stdout}");
}

#[test]
fn a_missing_input_column_is_named() {
    let out = faac(&["eval", &format!("{FIXTURES}/tipper.fll")], b"service tip\n1 2\n");
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("the table has no column `food`, an input of map `tipper`"), "{stderr}");
}

#[test]
fn bad_arguments_get_a_usage_message() {
    let out = faac(&["eval", &format!("{FIXTURES}/tipper.fll"), "--defuzz", "centre"], b"");
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("expected `exact`, `samples:N` (N >= 2) or `midpoint:N` (N >= 1)"), "{stderr}");
    assert!(stderr.contains("try '--help'"), "{stderr}");
}

#[test]
fn a_malformed_engine_gets_a_positioned_diagnostic() {
    let path = tmp("broken.fll");
    std::fs::write(&path, "Engine: e\nInputVariable: a\n  range: 0 1\n  term: low Triangel 0 0.5 1\n")
        .unwrap();
    let name = path.to_str().unwrap();
    let out = faac(&["import", name], b"");
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains(&format!("--> {name}:4:")), "{stderr}");
    assert!(stderr.contains("Triangel"), "{stderr}");
    assert!(out.stdout.is_empty());
}

/// import → export → import gives the same program.
#[test]
fn import_export_import_is_identical() {
    for engine in ["tipper.fll", "sugeno_linear.fll", "hybrid_blocks.fll", "tsukamoto_mix.fll", "tipper.fis"]
    {
        let first = faac(&["import", &format!("{FIXTURES}/{engine}")], b"");
        assert_eq!(first.status.code(), Some(0), "{engine}: {}", text(&first.stderr));
        let fz = tmp(&format!("rt_{}.fz", engine.replace('.', "_")));
        std::fs::write(&fz, &first.stdout).unwrap();
        let ext = if engine.ends_with(".fis") { "fis" } else { "fll" };
        let exported = faac(&["export", fz.to_str().unwrap(), "--to", ext], b"");
        assert_eq!(exported.status.code(), Some(0), "{engine}: {}", text(&exported.stderr));
        let back = tmp(&format!("rt_{}.{ext}", engine.replace('.', "_")));
        std::fs::write(&back, &exported.stdout).unwrap();
        let second = faac(&["import", back.to_str().unwrap()], b"");
        assert_eq!(second.status.code(), Some(0), "{engine}: {}", text(&second.stderr));
        assert_eq!(text(&first.stdout), text(&second.stdout), "{engine}");
    }
}

/// What `faac import` writes is pinned: the `.fz` files in `tests/fixtures/import/fz/`, which
/// `tests/tests/it/include_general.rs` compiles with `include_fz!`.
#[test]
fn import_output_is_pinned() {
    for engine in ["tipper.fll", "tipper.fis", "sugeno_linear.fll", "hybrid_blocks.fll", "tsukamoto_mix.fll"]
    {
        let out = faac(&["import", &format!("{FIXTURES}/{engine}")], b"");
        assert_eq!(out.status.code(), Some(0), "{engine}: {}", text(&out.stderr));
        let pinned = std::fs::read_to_string(
            root().join(FIXTURES).join("fz").join(format!("{}.fz", engine.replace('.', "_"))),
        )
        .unwrap();
        assert_eq!(
            text(&out.stdout),
            pinned,
            "{engine}: regenerate with `faac import {engine} -o ...` if the change is intended"
        );
    }
}

/// `import -o` never overwrites its input (`import x.fll -o x.fll` destroyed the source) and
/// replaces another file only with `--force`, through a temporary file renamed when complete.
#[test]
fn import_never_overwrites_its_input_and_replaces_only_with_force() {
    let fll = tmp("own_input.fll");
    std::fs::copy(root().join(FIXTURES).join("tipper.fll"), &fll).unwrap();
    let source = std::fs::read(&fll).unwrap();
    let f = fll.to_str().unwrap();
    for extra in [&[][..], &["--force"][..]] {
        let mut args = vec!["import", f, "-o", f];
        args.extend_from_slice(extra);
        let out = faac(&args, b"");
        assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
        assert!(text(&out.stderr).contains("is the input"), "{}", text(&out.stderr));
        assert_eq!(std::fs::read(&fll).unwrap(), source, "the source is untouched");
    }
    let fz = tmp("own_output.fz");
    let z = fz.to_str().unwrap();
    std::fs::write(&fz, "keep me").unwrap();
    let out = faac(&["import", f, "-o", z], b"");
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("exists: give --force to replace it"), "{}", text(&out.stderr));
    assert_eq!(std::fs::read_to_string(&fz).unwrap(), "keep me");
    let out = faac(&["import", f, "-o", z, "--force"], b"");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(std::fs::read_to_string(&fz).unwrap().contains("map "), "the import replaced it");
    let leftovers = std::fs::read_dir(fz.parent().unwrap())
        .unwrap()
        .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with(".own_output"))
        .count();
    assert_eq!(leftovers, 0, "no temporary file left");
}
