//! `faac study` as a user runs it: README's ablation workflow, verbatim but for `--quick`, and
//! its usage errors.

use std::path::PathBuf;
use std::process::Command;

fn faac(dir: &PathBuf, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_faac"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the faac binary runs")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("faac-cli-study-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The README's lines: copy the rules, append a variant, run the study on the copy.
#[test]
fn readme_ablation_workflow_runs_a_new_variant() {
    let dir = temp_dir("readme");
    let shipped =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../rules/faac.fz")).unwrap();
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md")).unwrap();
    // The variant exactly as the README's printf line writes it.
    let line = readme.lines().find(|l| l.starts_with("printf 'variant mine")).expect("README's printf line");
    let body = line.trim_start_matches("printf '").split("' >>").next().unwrap().replace("\\n", "\n");
    std::fs::write(dir.join("my.fz"), format!("{shipped}{body}")).unwrap();
    assert!(
        readme.contains("cargo run --release -- study --rules my.fz --controllers mine,faac --out out-mine")
    );
    let o = faac(
        &dir,
        &["study", "--rules", "my.fz", "--controllers", "mine,faac", "--out", "out-mine", "--quick"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(dir.join("out-mine/report.md")).unwrap();
    let sha =
        faac_cli::study::setup::provenance::sha256_hex(&std::fs::read_to_string(dir.join("my.fz")).unwrap());
    assert!(report.contains(&sha) && report.contains("`mine`"), "the report names the rules and the variant");
    let sweep = std::fs::read_to_string(dir.join("out-mine/sweep.csv")).unwrap();
    assert!(sweep.lines().any(|l| l.starts_with("mine,") && l.contains(&sha) && l.ends_with(",reference")));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_undeclared_controller_or_compiled_rules_are_usage_errors() {
    let dir = temp_dir("usage");
    let o = faac(&dir, &["study", "--controllers", "mine", "--quick", "--out", "o"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("unknown controller `mine`") && err.contains("faac_no_tank"), "{err}");
    let o = faac(&dir, &["study", "--controllers", "9x"]);
    assert_eq!(o.status.code(), Some(2), "a clap usage error");
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a variant name"));
    let o = faac(&dir, &["study", "--shard", "3/2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--shard takes K/N"));
    let o = faac(&dir, &["study", "merge", "no-such-dir"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no-such-dir/shard.json"));
    let o = faac(&dir, &["study", "merge"]);
    assert_eq!(o.status.code(), Some(2), "merge needs folders");
    let o = faac(&dir, &["study", "--rules", "x.fz", "--engine", "compiled"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("drop --engine compiled"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `faac study --out` replaces only a folder a `faac study` wrote (its manifest.json says so);
/// any other non-empty folder is refused unless --force, and a command that fails on its
/// arguments leaves no folder.
#[test]
fn the_study_replaces_only_its_own_output() {
    let dir = temp_dir("own-output");
    std::fs::create_dir_all(dir.join("thesis")).unwrap();
    std::fs::write(dir.join("thesis/report.md"), "years of work").unwrap();
    let o = faac(&dir, &["study", "--quick", "--cases", "A", "--out", "thesis"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("is not empty and holds no output of faac study") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(dir.join("thesis/report.md")).unwrap(), "years of work");
    let o = faac(&dir, &["study", "--quick", "--controllers", "nope", "--out", "never"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!dir.join("never").exists(), "a bad argument creates no folder");
    let _ = std::fs::remove_dir_all(&dir);
}
