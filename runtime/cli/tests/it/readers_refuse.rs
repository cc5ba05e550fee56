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

/// Issue 21: `.fz` `activation first 0` and FLL `First 0` are one refusal with one message (a
/// block that can fire no rule), as are the other counts; `.fz` used to call it a sample count.
#[test]
fn a_rule_count_of_0_is_one_refusal_with_one_message_in_fll_and_fz() {
    let message = |err: &str| err.lines().find(|l| l.starts_with("error[")).unwrap_or("").to_string();
    for (i, (fll_act, fz_act)) in
        [("First 0", "first 0"), ("Highest 0", "highest 0"), ("Last 1.5", "last 1.5")].into_iter().enumerate()
    {
        let fll =
            mutated(FLL, "activation: General", &format!("activation: {fll_act}"), &format!("n{i}.fll"));
        let fz = mutated(FZ, "activation general", &format!("activation {fz_act}"), &format!("n{i}.fz"));
        let (a, b) =
            (faac(&["check", fll.to_str().unwrap()], b""), faac(&["check", fz.to_str().unwrap()], b""));
        let (a, b) = (String::from_utf8_lossy(&a.stderr), String::from_utf8_lossy(&b.stderr));
        assert_eq!(a.matches("error[").count(), 1, "{a}");
        assert_eq!(b.matches("error[").count(), 1, "{b}");
        assert!(message(&a).starts_with("error[activation-parameters]: `"), "{a}");
        assert_eq!(message(&a), message(&b), "FLL:\n{a}\n.fz:\n{b}");
        assert!(b.contains(&format!("n{i}.fz:28:")), "{b}");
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

/// Issue 21 item 3: a rule's antecedent is bounded (`faac_dsl::ir::limits::MAX_RULE_PROPOSITIONS`,
/// 1000 propositions) while it is read, before its tree is built deeper: 100 000 propositions
/// chained by `and` are one `rule-too-long` diagnostic in FLL and `.fz` (before: `faac import`
/// and `faac eval` of the FLL aborted with a stack overflow), and 1000 still evaluate, through
/// the reference evaluator, the `.fz` import and the compiled engine, to the one-proposition
/// rule's value (`good and good …` is `good`).
#[test]
fn a_rule_of_100000_propositions_is_a_diagnostic_and_one_of_1000_evaluates() {
    let chain = |n: usize| vec!["service is good"; n].join(" and ");
    let from = "if service is good then";
    let long = mutated(FLL, from, &format!("if {} then", chain(100_000)), "long.fll");
    // "  rule: if " is 11 characters; each "service is good and " 20: the 1001st proposition.
    refused_once(&long, "rule-too-long", &format!("36:{}", 12 + 1000 * 20));
    let long_fz = mutated(FZ, from, &format!("if {} then", chain(100_000)), "long.fz");
    for args in [["eval", long_fz.to_str().unwrap()], ["check", long_fz.to_str().unwrap()]] {
        let o = faac(&args, b"service food\n5 5\n");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(err.matches("error[").count(), 1, "{args:?}: {err}");
        assert!(err.contains("error[rule-too-long]") && err.contains("long.fz:30:9"), "{args:?}: {err}");
    }
    let table = b"service food\n5 5\n2 8\n9.5 1\n";
    let want = faac(&["eval", FLL], table);
    assert_eq!(want.status.code(), Some(0));
    let ok = mutated(FLL, from, &format!("if {} then", chain(1000)), "ok1000.fll");
    let fz = dir().join("ok1000.fz");
    let _ = std::fs::remove_file(&fz);
    let o = faac(&["import", ok.to_str().unwrap(), "-o", fz.to_str().unwrap()], b"");
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let cache = dir().join("cache1000");
    std::fs::create_dir_all(&cache).unwrap();
    let compiled = {
        let mut c = Command::new(env!("CARGO_BIN_EXE_faac"));
        c.args(["eval", ok.to_str().unwrap(), "--engine", "compiled"]).current_dir(root());
        c.env("FAAC_CACHE_DIR", &cache).stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped());
        let mut child = c.spawn().unwrap();
        child.stdin.take().unwrap().write_all(table).unwrap();
        child.wait_with_output().unwrap()
    };
    for (how, o) in [
        ("reference", faac(&["eval", ok.to_str().unwrap()], table)),
        (".fz import", faac(&["eval", fz.to_str().unwrap()], table)),
        ("compiled", compiled),
    ] {
        assert_eq!(o.status.code(), Some(0), "{how}: {}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(o.stdout, want.stdout, "{how}");
    }
}

/// Issue 21, item 3: a size past its limit (`faac_dsl::ir::limits`) is one positioned
/// diagnostic on every path; the limits one by one, at and past each, are
/// `faac-dsl`'s `limits` tests.
#[test]
fn sizes_past_their_limits_are_one_positioned_diagnostic_on_every_path() {
    // An FLL engine of 1000 inputs (three lines each) and an output, its 1001st variable.
    let mut fll = String::from("Engine: e\n");
    for i in 0..1000 {
        fll += &format!("InputVariable: i{i}\n  range: 0 1\n  term: t Triangle 0 0.5 1\n");
    }
    fll += "OutputVariable: o\n  range: 0 1\n  term: low Triangle 0 0.5 1\nRuleBlock: b\n  rule: if i0 is t then o is low\n";
    let path = dir().join("vars1001.fll");
    std::fs::write(&path, fll).unwrap();
    refused_once(&path, "too-many-variables", "3002:1");
    // A FIS input of 1001 membership functions: `MF1001` on line 1016.
    let mut fis = String::from(
        "[System]\nName='t'\nType='mamdani'\nNumInputs=1\nNumOutputs=1\nAndMethod='min'\nOrMethod='max'\n\
         ImpMethod='min'\nAggMethod='max'\nDefuzzMethod='centroid'\n\n[Input1]\nName='i'\nRange=[0 1]\nNumMFs=1001\n",
    );
    for t in 1..=1001 {
        fis += &format!("MF{t}='t{t}':'trimf',[0 0.5 1]\n");
    }
    fis += "\n[Output1]\nName='o'\nRange=[0 1]\nNumMFs=1\nMF1='low':'trimf',[0 0.5 1]\n\n[Rules]\n1, 1 (1) : 1\n";
    let path = dir().join("mfs1001.fis");
    std::fs::write(&path, fis).unwrap();
    refused_once(&path, "too-many-terms", "1016:1");
}

/// Issue 21, item 3: every source file is read through one bounded read
/// (`faac_cli::systems::read_bounded`, 64 MiB): a file of one line over the cap, and a device
/// that never ends, are an error naming the path once, for `.fz` (`emit`, `check`, `surface`,
/// the `--rules` files), FLL and FIS alike.
#[test]
fn a_source_file_over_the_cap_or_a_device_without_end_is_refused() {
    let cap = faac_cli::systems::MAX_FILE_BYTES as usize;
    let big = dir().join("one_line.fz");
    std::fs::write(&big, vec![b'a'; cap + 1]).unwrap();
    let b = big.to_str().unwrap();
    let runs: [&[&str]; 6] = [
        &["emit", b],
        &["check", b],
        &["surface", b, "--map", "m"],
        &["emit", "--from", "fz", "/dev/zero"],
        &["check", "--from", "fll", "/dev/zero"],
        &["eval", "--from", "fis", "/dev/zero"],
    ];
    for args in runs {
        let o = faac(args, b"");
        let err = String::from_utf8_lossy(&o.stderr);
        let path = if args.contains(&b) { b } else { "/dev/zero" };
        assert!(matches!(o.status.code(), Some(1 | 2)), "{args:?}: {err}");
        assert!(err.contains(&format!("longer than {cap} bytes")), "{args:?}: {err}");
        assert_eq!(err.matches(path).count(), 1, "{args:?}: {err}");
    }
    std::fs::remove_file(&big).unwrap();
}

/// Issue 21, item 2, end to end: systems whose names are hostile to generated Rust compile
/// through rustc (`faac eval --engine compiled`) and agree with the reference evaluator.
/// `tests/fixtures/names/hostile.fz`: a FAAC-form map `r#std` (lattice kernel) whose inputs
/// are named `x1`, `x0` (the kernel's own locals: before the fix the second argument read the
/// clamped first, a wrong number: 0.5 for 0.1667 at (0, -1)), terms `r#fn`, `r#std`,
/// `r#self`, output `r#engine`; a general map `r#Engine` of `r#core` and `x0` into `r#v0`,
/// terms `r#let`, `r#Engine`, `r#bound`, `r#inputs`. `hostile.fll`: an engine named
/// `日本 a.b fn`, inputs `x1`, `x0`, output `poison`.
#[test]
fn systems_with_hostile_names_compile_and_agree_with_the_reference() {
    let numbers = |o: &Output| -> Vec<f64> {
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        text.lines()
            .skip(1)
            .flat_map(|l| l.split_whitespace().map(|c| c.parse::<f64>().unwrap()).collect::<Vec<_>>())
            .collect()
    };
    let cache = dir().join("cache_names");
    std::fs::create_dir_all(&cache).unwrap();
    let compiled = |args: &[&str], table: &[u8]| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_faac"));
        c.args(args).args(["--engine", "compiled"]).current_dir(root()).env("FAAC_CACHE_DIR", &cache);
        let mut child =
            c.stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
        child.stdin.take().unwrap().write_all(table).unwrap();
        child.wait_with_output().unwrap()
    };
    let fz = "tests/fixtures/names/hostile.fz";
    let fll = "tests/fixtures/names/hostile.fll";
    let xs = b"x1 x0\n0 -1\n3.3 0.2\n7 0.9\n10 1\n-3 2\n";
    for (args, table) in [
        (vec!["eval", fz, "--map", "std"], &xs[..]),
        (vec!["eval", fz, "--map", "Engine"], &b"core x0\n0 -1\n0.3 0.2\n0.7 0.9\n1 1\n"[..]),
        (vec!["eval", fll], &xs[..]),
    ] {
        let (want, got) = (faac(&args, table), compiled(&args, table));
        assert_eq!(want.status.code(), Some(0), "{args:?}: {}", String::from_utf8_lossy(&want.stderr));
        assert_eq!(got.status.code(), Some(0), "{args:?}: {}", String::from_utf8_lossy(&got.stderr));
        let (want, got) = (numbers(&want), numbers(&got));
        assert_eq!(want.len(), got.len(), "{args:?}");
        for (a, b) in want.iter().zip(&got) {
            assert!((a - b).abs() <= 1e-12, "{args:?}: reference {a}, compiled {b}");
        }
    }
    assert!((numbers(&faac(&["eval", fz, "--map", "std"], xs))[2] - 1.0 / 6.0).abs() < 1e-12);
}
