//! `faac emit --c-lib` end to end: the shipped rules (`rules/faac.fz`: mafm, dmrfm, rqsfm),
//! MATLAB's tipper (`.fis`) and a two-output fuzzylite engine (`.fll`) into one library, built
//! once with `--build`, a C program (`tests/c/emitted.c`) compiled with `cc` and linked against
//! its static library; every output, by a fresh engine and by one engine in sequence, agrees with
//! the reference evaluator within 1e-12 of the output's range. Then the folder is refused when
//! asked again. Skipped, with a message, where `cc` is missing.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use faac_dsl::eval::Evaluator;
use faac_dsl::ir::System;

const FILES: [&str; 3] =
    ["rules/faac.fz", "tests/fixtures/import/tipper.fis", "tests/fixtures/import/hybrid_blocks.fll"];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn faac(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_faac")).args(args).current_dir(root()).output().expect("faac runs")
}

/// The systems of the files, as `faac emit` reads them.
fn systems() -> Vec<System> {
    FILES
        .iter()
        .flat_map(|f| faac_cli::systems::load(&root().join(f), None).expect("readable").systems)
        .collect()
}

/// Probe points of a system: a grid over each input from 20 % below to 20 % above its range,
/// with NaN and ±∞ (product over two inputs).
fn points(s: &System) -> Vec<Vec<f64>> {
    let axis = |lo: f64, hi: f64| {
        let mut v: Vec<f64> =
            (0..=12).map(|k| lo - 0.2 * (hi - lo) + 1.4 * (hi - lo) * f64::from(k) / 12.0).collect();
        v.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
        v
    };
    assert_eq!(s.inputs.len(), 2, "the probes are written for two-input systems");
    let (a, b) = (axis(s.inputs[0].lo, s.inputs[0].hi), axis(s.inputs[1].lo, s.inputs[1].hi));
    a.iter().flat_map(|&x| b.iter().map(move |&y| vec![x, y])).collect()
}

fn close(got: f64, want: f64, range: f64) -> bool {
    (got.is_nan() && want.is_nan()) || got == want || (got - want).abs() <= 1e-12 * range.max(want.abs())
}

/// Compares one line of the C program's answer with the reference.
fn check_line(line: &str, s: &System, fresh: &[f64], seq: &[f64]) -> usize {
    let words: Vec<&str> = line.split_whitespace().collect();
    let k = s.outputs.len();
    assert_eq!(words[0], codegen_name(s));
    assert_eq!((words[1], words[2 + k]), ("e", "p"), "{line}");
    let bits = |w: &[&str]| -> Vec<f64> {
        w.iter().map(|h| f64::from_bits(u64::from_str_radix(h, 16).unwrap())).collect()
    };
    let (e, p) = (bits(&words[2..2 + k]), bits(&words[3 + k..3 + 2 * k]));
    for o in 0..k {
        let range = s.outputs[o].hi - s.outputs[o].lo;
        assert!(
            close(e[o], fresh[o], range),
            "{} output {o}: fresh {} vs reference {}",
            s.name,
            e[o],
            fresh[o]
        );
        assert!(
            close(p[o], seq[o], range),
            "{} output {o}: in sequence {} vs reference {}",
            s.name,
            p[o],
            seq[o]
        );
    }
    2 * k
}

fn codegen_name(s: &System) -> String {
    faac_dsl::analysis::names::module_name(&s.name)
}

#[test]
fn emit_c_lib_builds_a_library_c_links_and_the_reference_agrees() {
    if Command::new("cc").arg("--version").output().is_err() {
        eprintln!("SKIPPED: no `cc` on this machine, so the emitted C library is not compiled against");
        return;
    }
    let base = Path::new(env!("CARGO_TARGET_TMPDIR")).join("c_lib");
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    let dir = base.join("emitted");
    let d = dir.to_str().unwrap();
    let mut args = vec!["emit", "--c-lib", d];
    args.extend(FILES);
    args.push("--build");
    let out = faac(&args);
    assert!(out.status.success(), "emit --c-lib: {}\n{}", text(&out.stdout), text(&out.stderr));
    let said = text(&out.stdout);
    assert!(said.contains("5 systems: mafm, dmrfm, rqsfm, tipper, hybrid_blocks"), "{said}");
    assert!(dir.join("include/emitted.h").is_file() && dir.join("target/release/libemitted.a").is_file());

    // A second run refuses the folder and changes nothing in it.
    let lib_rs = std::fs::read(dir.join("src/lib.rs")).unwrap();
    let again = faac(&args[..args.len() - 1]);
    assert_eq!(again.status.code(), Some(2), "{}", text(&again.stderr));
    assert!(text(&again.stderr).contains("is not empty"), "{}", text(&again.stderr));
    assert_eq!(std::fs::read(dir.join("src/lib.rs")).unwrap(), lib_rs);

    let exe = base.join("emitted_test");
    let cc = Command::new("cc")
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(dir.join("include"))
        .arg(root().join("runtime/cli/tests/c/emitted.c"))
        .arg(dir.join("target/release/libemitted.a"))
        .args(["-lm", "-lpthread", "-ldl", "-o"])
        .arg(&exe)
        .output()
        .unwrap();
    assert!(cc.status.success(), "cc: {}", text(&cc.stderr));

    let systems = systems();
    let mut input = String::new();
    for s in &systems {
        for p in points(s) {
            input.push_str(&format!("{} {:?} {:?}\n", codegen_name(s), p[0], p[1]));
        }
        input.push_str(&format!("restart {}\n", codegen_name(s)));
    }
    let mut child = Command::new(&exe)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    let run = child.wait_with_output().unwrap();
    assert!(run.status.success(), "{}", text(&run.stderr));
    let answer = text(&run.stdout);
    let mut lines = answer.lines();
    let header: Vec<String> = systems
        .iter()
        .map(|s| format!("{}:{}:{}", codegen_name(s), s.inputs.len(), s.outputs.len()))
        .collect();
    assert_eq!(lines.next().unwrap(), format!("systems {}", header.join(" ")));
    let mut compared = 0;
    for s in &systems {
        let mut seq = Evaluator::new(s);
        for p in points(s) {
            let fresh = Evaluator::new(s).process(&p);
            let in_sequence = seq.process(&p);
            compared += check_line(lines.next().expect("an answer per point"), s, &fresh, &in_sequence);
        }
    }
    assert!(lines.next().is_none());
    eprintln!("{compared} outputs of {} systems agree with the reference evaluator", systems.len());
}
