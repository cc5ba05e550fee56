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
    assert!(
        stdout.contains(
            "map mafm(fe, dfe) -> d_lambda_m3: 25 rules in 1 block; d_lambda_m3: defuzzify centroid exact; \
             semantics exact (exact comparisons, NaN propagates)"
        ),
        "{stdout}"
    );
    assert!(stdout.contains("variant faac: mafm, dmrfm, rqsfm, tank, recovery"), "{stdout}");
    // The open choices, in the units as written, each followed by its reason.
    assert!(stdout.contains("12 open choices"), "{stdout}");
    assert!(
        stdout.contains("variant faac_eps_x: mafm, dmrfm, rqsfm, tank, recovery, eps_measured"),
        "{stdout}"
    );
    assert!(stdout.contains("choice operating_point.eps_scale = 1 in [1, 500000], log"), "{stdout}");
    assert!(
        stdout.contains("choice operating_point.lambda_d3_init = 6000 N*s/m in [600, 20000] N*s/m, log"),
        "{stdout}"
    );
    assert!(
        stdout.contains("choice aac_law.aac_gain = 2000 N/m/N/s in [200, 10000] N/m/N/s, log"),
        "{stdout}"
    );
    // Δ_r comes from each scenario of the study, so the rules give it no range.
    assert!(!stdout.contains("choice aac_law.aac_ref_offset"), "{stdout}");
    assert!(stdout.contains("choice operating_point.tank_init = 5 J in [0.2, 10] J, linear"), "{stdout}");
    assert!(stdout.contains("\n    initial and nominal contact-axis mass and damping."), "{stdout}");
    // One comment over two parameters: its text once, then a pointer.
    let mut lines = stdout.lines().skip_while(|l| !l.starts_with("choice operating_point.lambda_d3_init"));
    assert_eq!(lines.nth(1), Some("    (the reason of lambda_m3_init, above)"), "{stdout}");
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

/// A file that is not UTF-8 is refused with the line and column of its first invalid byte.
#[test]
fn a_file_that_is_not_text_is_located() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("not_text");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("latin1.fz");
    std::fs::write(&path, b"// rules\n// caf\xe9\n").unwrap();
    let name = path.to_str().unwrap();
    let out = faac(&["check", name]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("error[invalid-utf8]: the file is not valid UTF-8: byte 0xE9"), "{stderr}");
    assert!(stderr.contains(&format!("--> {name}:2:7")), "{stderr}");
}

/// `faac emit` derives a valid module name from any file name: leading digits, keywords and
/// non-ASCII letters included.
#[test]
fn emit_names_the_module_validly_for_any_file_name() {
    let rules = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../rules/faac.fz")).unwrap();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("emit_names");
    std::fs::create_dir_all(&dir).unwrap();
    for (stem, module) in
        [("2", "_2"), ("17_bom", "_17_bom"), ("self", "self_"), ("type", "type_"), ("é", "__")]
    {
        let path = dir.join(format!("{stem}.fz"));
        std::fs::write(&path, &rules).unwrap();
        let out = faac(&["emit", path.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{stem}.fz: {stderr}");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains(&format!("pub mod {module} {{")), "{stem}.fz: no `pub mod {module}`");
    }
}

/// An out-of-range `--seconds` is refused before any port is bound, with a message, not a panic.
#[test]
fn virtual_robot_refuses_a_duration_out_of_range() {
    for s in ["1e20", "-1", "nan", "inf"] {
        let out = faac(&["virtual-robot", &format!("--seconds={s}")]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--seconds {s}: {stderr}");
        assert!(stderr.contains("--seconds") && stderr.contains("expected a finite number >= 0"), "{stderr}");
    }
}

/// A general map is summarised with its signature, rules, blocks and each output's defuzzifier.
#[test]
fn a_general_map_is_summarised() {
    let out = faac(&["check", "faac-dsl/tests/data/tipper.fz"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("1 maps, 0 variants"), "{stdout}");
    assert!(
        stdout.contains("map tipper(service, food) -> (tip, ts): 6 rules in 2 blocks; tip: defuzzify centroid exact; ts: defuzzify weighted average"),
        "{stdout}"
    );
}
