//! `faac check`: exit codes, diagnostics on stderr, summary on stdout.

use std::process::Command;

fn faac(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_faac"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .output()
        .expect("faac runs")
}

#[test]
fn shipped_rules_check_clean_with_a_summary() {
    let out = faac(&["check", "rules/faac.fz"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(stdout.contains("map mafm(fe, dfe) -> d_lambda_m3: centroid exact, 25 rules"), "{stdout}");
    assert!(stdout.contains("variant faac: mafm, dmrfm, rqsfm, tank, recovery"), "{stdout}");
    assert!(stderr.contains("warning[rule-jump]"), "{stderr}");
    assert!(!stderr.contains("error["), "{stderr}");
}

#[test]
fn a_bad_file_exits_1_with_its_diagnostic() {
    let out = faac(&["check", "tests/fixtures/err/unknown_term.fz"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("error[unknown-term]: unknown term `ZX`"), "{stderr}");
    assert!(stderr.contains("--> tests/fixtures/err/unknown_term.fz:"), "{stderr}");
    assert!(out.stdout.is_empty());
}

#[test]
fn an_unreadable_file_is_a_clear_error() {
    let out = faac(&["check", "no/such/file.fz"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr.contains("cannot read `no/such/file.fz`"), "{stderr}");
}
