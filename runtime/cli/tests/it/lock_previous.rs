//! lock-previous as fuzzylite: an output's last value that is not NaN is held across any number
//! of rows that fire nothing. `faac eval`, with the reference and the compiled engine, against
//! datasets pyfuzzylite 8.0.6 made offline and fuzzylite's C++ 6.0 confirmed
//! (`tests/scripts/gen_lock_previous_fixtures.py`; the datasets are committed, 400 rows each, with
//! runs of 1 to 11 rows that fire nothing, the first row among them).

use std::path::{Path, PathBuf};
use std::process::Command;

const FIXTURES: &str = "tests/fixtures/lock_previous";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The rows of a committed dataset, as numbers.
fn table(name: &str) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(root().join(FIXTURES).join(name)).unwrap();
    text.lines().skip(1).map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect()).collect()
}

/// The longest run of rows over which column `held` keeps one value while column `free` (the same
/// output without lock-previous, or an output of a row that fired nothing) is NaN.
fn longest_hold(rows: &[Vec<f64>], held: usize, free: usize) -> usize {
    let (mut best, mut n) = (0, 0);
    for w in rows.windows(2) {
        let holds = w[1][free].is_nan() && !w[1][held].is_nan() && w[1][held] == w[0][held];
        n = if holds { n + 1 } else { 0 };
        best = best.max(n);
    }
    best
}

/// `faac eval ENGINE.fll ENGINE.fld --engine ENGINE --check 1e-12`: its exit status and report.
fn check(engine: &str, kind: &str) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_faac"))
        .args(["eval", &format!("{FIXTURES}/{engine}.fll"), &format!("{FIXTURES}/{engine}.fld")])
        .args(["--engine", kind, "--check", "1e-12"])
        .env("FAAC_CACHE_DIR", Path::new(env!("CARGO_TARGET_TMPDIR")).join("lock_previous_cache"))
        .current_dir(root())
        .output()
        .unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn the_datasets_hold_values_over_runs_of_silent_rows() {
    // Mamdani: y1 (lock-previous, default nan) against y2 (the same output without it).
    let rows = table("mamdani.fld");
    assert_eq!(rows.len(), 400);
    assert!(longest_hold(&rows, 2, 3) >= 5, "{}", longest_hold(&rows, 2, 3));
    // Takagi–Sugeno: the first rows fire nothing (u is its default, nan; v its default, -1) ...
    let rows = table("sugeno.fld");
    assert!(rows[0][2].is_nan() && rows[1][2].is_nan() && rows[0][3] == -1.0 && rows[1][3] == -1.0);
    // ... and later runs of rows that fire nothing keep the last weighted average: the longest
    // stretch where u repeats exactly after a change.
    let (mut best, mut n) = (0, 0);
    for w in rows.windows(2) {
        n = if w[1][2] == w[0][2] && !w[1][2].is_nan() { n + 1 } else { 0 };
        best = best.max(n);
    }
    assert!(best >= 5, "{best}");
}

#[test]
fn eval_holds_the_last_value_as_fuzzylite_on_both_engines() {
    for engine in ["mamdani", "sugeno"] {
        for kind in ["reference", "compiled"] {
            let (code, report) = check(engine, kind);
            assert_eq!(code, Some(0), "{engine} {kind}: {report}");
            let oks =
                report.lines().filter(|l| l.starts_with("ok: ") && l.contains("all 400 rows within")).count();
            assert_eq!(oks, if engine == "mamdani" { 3 } else { 2 }, "{engine} {kind}: {report}");
        }
    }
}
