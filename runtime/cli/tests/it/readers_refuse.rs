//! Issue 21, item 1: every rule weight, activation parameter, resolution and defuzzifier is
//! checked by the one set of checks the readers share (`faac_dsl::analysis::checks`), on every
//! path (`faac eval`, `faac import`, `faac check`; FLL, FIS, `.fz`), and a refused value is ONE
//! positioned diagnostic: `file:line:col`, the text, a hint. docs/hardening.md has the table of
//! these reproducers, before and after.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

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
        .unwrap();
    let _ = child.stdin.take().unwrap().write_all(stdin);
    child.wait_with_output().unwrap()
}

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("readers_refuse");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `base` (a fixture) with `from` replaced by `to`, written as `name`.
fn mutated(base: &str, from: &str, to: &str, name: &str) -> PathBuf {
    let text = std::fs::read_to_string(root().join(base)).unwrap();
    assert!(text.contains(from), "{base}: {from}");
    let path = dir().join(name);
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path
}

/// `faac eval`, `faac import` and `faac check` of `path` each fail with exactly one error: `code`
/// at `path:line:col`, with the offending text shown and a hint.
fn refused_once(path: &Path, code: &str, line_col: &str) {
    let p = path.to_str().unwrap();
    let fz = dir().join(format!("{}.fz", path.file_name().unwrap().to_str().unwrap()));
    let _ = std::fs::remove_file(&fz);
    let fz = fz.to_str().unwrap().to_string();
    let runs: [&[&str]; 3] = [&["eval", p], &["import", p, "-o", &fz], &["check", p]];
    for args in runs {
        let o = faac(args, b"service food\n5 5\n");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?}: {}", String::from_utf8_lossy(&o.stdout));
        assert_eq!(err.matches("error[").count(), 1, "{args:?}: {err}");
        assert!(err.contains(&format!("error[{code}]")), "{args:?}: {err}");
        assert!(err.contains(&format!("{p}:{line_col}")), "{args:?}: {err}");
        assert!(err.contains("= help: "), "{args:?}: {err}");
        assert!(!err.contains("not expressible"), "{args:?}: {err}");
    }
    assert!(!Path::new(&fz).exists());
}

const FLL: &str = "tests/fixtures/import/tipper.fll";
const FIS: &str = "tests/fixtures/import/tipper.fis";
const FZ: &str = "tests/fixtures/import/fz/tipper_fll.fz";

#[test]
fn rule_weights_nan_infinite_negative_or_above_one_are_refused_in_every_format() {
    for (i, w) in ["nan", "inf", "-inf", "-1", "-0.5", "2", "1.0000001"].into_iter().enumerate() {
        let fll = mutated(
            FLL,
            "then tip is average",
            &format!("then tip is average with {w}"),
            &format!("w{i}.fll"),
        );
        refused_once(&fll, "invalid-weight", "36:53");
        let fis = mutated(FIS, "2 0, 2 (1) : 1", &format!("2 0, 2 ({w}) : 1"), &format!("w{i}.fis"));
        refused_once(&fis, "invalid-weight", "41:9");
    }
    // .fz has no NaN or infinite literal; out of [0, 1] it is the same check.
    for (i, w) in ["-1", "-0.5", "2", "1e300"].into_iter().enumerate() {
        let fz =
            mutated(FZ, "then tip is average", &format!("then tip is average with {w}"), &format!("w{i}.fz"));
        let o = faac(&["eval", fz.to_str().unwrap()], b"service food\n5 5\n");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert_eq!(err.matches("error[").count(), 1, "{err}");
        assert!(err.contains("error[weight-out-of-range]") && err.contains(":30:"), "{err}");
    }
}

#[test]
fn activation_parameters_that_are_not_numbers_of_rules_or_finite_thresholds_are_refused() {
    for (i, (act, col)) in [
        ("Threshold > nan", "27"),
        ("Threshold >= inf", "28"),
        ("First 1 nan", "23"),
        ("Last 2 -inf", "22"),
        ("First 1.5", "21"),
        ("Highest -1", "23"),
    ]
    .into_iter()
    .enumerate()
    {
        let fll = mutated(FLL, "activation: General", &format!("activation: {act}"), &format!("a{i}.fll"));
        refused_once(&fll, "activation-parameters", &format!("34:{col}"));
    }
}

#[test]
fn resolutions_zero_fractional_or_above_the_limit_are_refused_before_sampling() {
    for (i, r) in ["0", "1.5", "-3", "nan", "1000001", "2000000000"].into_iter().enumerate() {
        let fll = mutated(FLL, "Centroid 1000", &format!("Centroid {r}"), &format!("r{i}.fll"));
        refused_once(&fll, "invalid-resolution", "23:25");
    }
    let fz = mutated(FZ, "centroid midpoint 1000", "centroid midpoint 2000000000", "r.fz");
    let o = faac(&["eval", fz.to_str().unwrap()], b"service food\n5 5\n");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("error[bad-sample-count]") && err.matches("error[").count() == 1, "{err}");
}

#[test]
fn a_fis_whose_type_and_defuzzifier_disagree_is_refused_with_its_line() {
    let fis = mutated(FIS, "DefuzzMethod='centroid'", "DefuzzMethod='wtaver'", "wtaver.fis");
    refused_once(&fis, "type-defuzzifier", "14:15");
    let err = String::from_utf8_lossy(&faac(&["check", fis.to_str().unwrap()], b"").stderr).into_owned();
    assert!(err.contains("Type='mamdani'") && err.contains("the type"), "{err}");
    // A Sugeno system with an integral defuzzifier is the other way round.
    let fis = mutated(FIS, "Type='mamdani'", "Type='sugeno'", "sugeno_centroid.fis");
    refused_once(&fis, "type-defuzzifier", "14:15");
    // A weighted defuzzifier on Triangle terms in FLL: the same check of the terms.
    let fll = mutated(FLL, "defuzzifier: Centroid 1000", "defuzzifier: WeightedAverage", "wtaver.fll");
    refused_once(&fll, "weighted-term-kind", "23:16");
}

#[test]
fn an_empty_or_output_less_system_is_an_error_not_its_inputs_echoed() {
    let cases = [("", "empty.fll", "1:1"), ("Engine: e\n", "engine.fll", "1:1")];
    for (text, name, at) in cases {
        let path = dir().join(name);
        std::fs::write(&path, text).unwrap();
        refused_once(&path, "no-output", at);
    }
    let text = std::fs::read_to_string(root().join(FLL)).unwrap();
    let inputs_only: String = text.split("OutputVariable:").next().unwrap().to_string();
    let path = dir().join("inputs_only.fll");
    std::fs::write(&path, inputs_only).unwrap();
    refused_once(&path, "no-output", "4:1");
}

#[test]
fn duplicate_terms_warn_as_documented_and_the_warning_is_shown() {
    // FLL: the later term is dropped (fuzzylite's rules only ever find the first) with a warning;
    // a rule naming the term that became unreachable is the error it would be without it.
    let fll = mutated(FLL, "term: generous Triangle 20 25 30", "term: cheap Triangle 20 25 30", "dup.fll");
    let o = faac(&["check", fll.to_str().unwrap()], b"");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("warning[duplicate-term]") && err.contains("this one is dropped"), "{err}");
    // FIS: MATLAB rules use indices, so the second `poor` is renamed `poor_2`, with a warning;
    // `eval` says there is one and where to see it, `check` prints it.
    let fis = mutated(FIS, "MF2='good'", "MF2='poor'", "dup.fis");
    let o = faac(&["eval", fis.to_str().unwrap()], b"service food\n5 5\n");
    assert_eq!(o.status.code(), Some(0));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("1 warning; run `faac check"), "{err}");
    let o = faac(&["check", fis.to_str().unwrap()], b"");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("warning[duplicate-term]") && err.contains("renamed `poor_2`"), "{err}");
}

#[test]
fn rule_blocks_whose_names_collide_in_fz_are_renamed_apart_and_the_file_says_so() {
    // `a b` and `a_b` would both be `a_b` in .fz (the "internal error"); duplicate FLL
    // block names too.
    let text = std::fs::read_to_string(root().join(FLL)).unwrap();
    let at = text.find("RuleBlock: rules").unwrap();
    let (head, block) = text.split_at(at);
    let mut fll = head.to_string();
    for name in ["a b", "a_b", "a_b", ""] {
        fll += &block.replace("RuleBlock: rules", &format!("RuleBlock: {name}"));
    }
    let src = dir().join("blocks.fll");
    std::fs::write(&src, fll).unwrap();
    let fz = dir().join("blocks.fz");
    let _ = std::fs::remove_file(&fz);
    let o = faac(&["import", src.to_str().unwrap(), "-o", fz.to_str().unwrap()], b"");
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let written = std::fs::read_to_string(&fz).unwrap();
    for line in
        ["// renamed: block a b -> block a_b_2", "// renamed: block a_b -> block a_b_3", "block a_b {"]
    {
        assert!(written.contains(line), "{line}: {written}");
    }
    // Both read the same rows the same way.
    let table = b"service food\n5 5\n1 9\n";
    let a = faac(&["eval", src.to_str().unwrap()], table);
    let b = faac(&["eval", fz.to_str().unwrap()], table);
    assert_eq!(a.status.code(), Some(0), "{}", String::from_utf8_lossy(&a.stderr));
    assert_eq!(a.stdout, b.stdout);
}
