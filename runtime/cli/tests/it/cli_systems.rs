//! Every subcommand takes every system (`.fz`, FLL, FIS), and `faac eval` and `faac surface` as
//! a user runs them: tables in CSV or `.fld` from a file or stdin, the plane of a surface, the
//! compiled engine's cache, `--explain`, bounded reading and closed pipes.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn command(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_faac"));
    c.args(args).current_dir(root());
    c
}

fn run(args: &[&str], stdin: &[u8]) -> Output {
    run_with(command(args), stdin)
}

fn run_with(mut c: Command, stdin: &[u8]) -> Output {
    let mut child =
        c.stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("faac runs");
    let mut pipe = child.stdin.take().unwrap();
    // A command that stops reading early closes its stdin: not this test's failure.
    let _ = pipe.write_all(stdin);
    drop(pipe);
    child.wait_with_output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_systems").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const TIPPER_FIS: &str = "tests/fixtures/import/tipper.fis";
const TIPPER_FLL: &str = "tests/fixtures/import/tipper.fll";

/// A three-input system: the plane of its surface holds one input.
const THREE: &str = "Engine: three\n\
InputVariable: a\n  range: 0 10\n  term: lo Triangle 0 0 10\n  term: hi Triangle 0 10 10\n\
InputVariable: b\n  range: 0 10\n  term: lo Triangle 0 0 10\n  term: hi Triangle 0 10 10\n\
InputVariable: c\n  range: 0 4\n  term: lo Triangle 0 0 4\n  term: hi Triangle 0 4 4\n\
OutputVariable: y\n  range: 0 1\n  aggregation: Maximum\n  defuzzifier: WeightedAverage\n  default: nan\n  term: low Constant 0\n  term: high Constant 1\n\
RuleBlock: r\n  conjunction: Minimum\n  rule: if a is hi and b is hi then y is high\n  rule: if c is lo then y is low\n";

#[test]
fn every_command_takes_an_imported_fis() {
    let dir = tmp("fis");
    let fz = dir.join("tipper.fz");
    let o = run(&["import", TIPPER_FIS, "-o", fz.to_str().unwrap()], b"");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    for file in [TIPPER_FIS, fz.to_str().unwrap()] {
        let o = run(&["check", file], b"");
        assert_eq!(o.status.code(), Some(0), "{file}: {}", text(&o.stderr));
        assert!(
            text(&o.stdout).contains("map tipper(service, food) -> tip: 3 rules in 1 block"),
            "{}",
            text(&o.stdout)
        );
        let o = run(&["surface", file, "--grid", "3"], b"");
        assert_eq!(o.status.code(), Some(0), "{file}: {}", text(&o.stderr));
        let csv = text(&o.stdout);
        assert_eq!(csv.lines().next(), Some("service,food,tip"));
        assert_eq!(csv.lines().count(), 10);
        let o = run(&["emit", file], b"");
        assert_eq!(o.status.code(), Some(0), "{file}: {}", text(&o.stderr));
        assert!(text(&o.stdout).contains("pub fn process("), "{file}");
        let o = run(&["export", file, "--to", "fll"], b"");
        assert_eq!(o.status.code(), Some(0), "{file}: {}", text(&o.stderr));
        assert_eq!(text(&o.stdout).matches("Engine: tipper").count(), 1);
        let o = run(&["eval", file], b"service food\n1 2\n");
        assert_eq!(o.status.code(), Some(0), "{file}: {}", text(&o.stderr));
        // MATLAB's documentation: evalfis(tipper, [1 2]) = 5.5586.
        let tip: f64 = text(&o.stdout).lines().nth(1).unwrap().split(' ').nth(2).unwrap().parse().unwrap();
        assert!((tip - 5.5586).abs() < 5e-5, "{tip}");
        let o = run(&["import", file], b"");
        assert_eq!(o.status.code(), Some(0), "{file}: {}", text(&o.stderr));
        let out = dir.join(Path::new(file).file_name().unwrap().to_str().unwrap().replace('.', "_"));
        let o = run(&["plot", file, "--out", out.to_str().unwrap(), "--grid", "20"], b"");
        assert_eq!(o.status.code(), Some(0), "{file}: {}", text(&o.stderr));
        for f in ["tipper_terms.png", "tipper_terms.svg", "tipper_surface.png", "tipper_surface.svg"] {
            let bytes = std::fs::read(out.join(f)).unwrap();
            assert!(bytes.len() > 1000, "{f}");
        }
    }
}

#[test]
fn surface_holds_the_inputs_off_the_grid_and_says_so() {
    let dir = tmp("surface");
    let three = dir.join("three.fll");
    std::fs::write(&three, THREE).unwrap();
    let f = three.to_str().unwrap();
    let o = run(&["surface", f, "--grid", "2"], b"");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let csv = text(&o.stdout);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "# c = 2 (the middle of its range [0, 4])");
    assert_eq!(lines[1], "a,b,y");
    assert_eq!(lines.len(), 6);
    // At c = 2 both rules fire; at a = b = 10 the average of 1 (degree 1) and 0 (degree 0.5).
    assert_eq!(lines[5], format!("10,10,{}", 1.0 / 1.5));
    let o = run(&["surface", f, "--grid", "2", "--x", "c", "--y", "a", "--at", "b=10"], b"");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(text(&o.stdout).starts_with("# b = 10 (held by --at)\nc,a,y\n0,0,"), "{}", text(&o.stdout));
    for (args, message) in [
        (&["--at", "d=1"][..], "--at `d`: map `three` has no such input; its inputs are: a, b, c"),
        (&["--x", "q"], "--x `q`: map `three` has no such input; its inputs are: a, b, c"),
        (&["--x", "a", "--y", "a"], "--x and --y both name `a`"),
        (&["--at", "a=1"], "--at a: `a` is on the grid"),
        (&["--at", "c"], "expected NAME=VALUE"),
    ] {
        let mut all = vec!["surface", f, "--grid", "2"];
        all.extend_from_slice(args);
        let o = run(&all, b"");
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(text(&o.stderr).contains(message), "{args:?}: {}", text(&o.stderr));
    }
    // A map whose name is not its file's: `--map` finds it (its maps were listed as empty).
    let o = run(&["surface", "faac-dsl/tests/data/tipper.fz", "--map", "tipper", "--grid", "2"], b"");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert_eq!(text(&o.stdout).lines().next(), Some("service,food,tip,ts"));
    // An infinite range needs --range.
    let open = dir.join("open.fll");
    std::fs::write(&open, THREE.replacen("range: 0 10", "range: -inf inf", 1)).unwrap();
    let o = run(&["surface", open.to_str().unwrap(), "--grid", "2"], b"");
    assert!(
        text(&o.stderr).contains("give the grid a finite one with --range a=LO:HI"),
        "{}",
        text(&o.stderr)
    );
    let o = run(&["surface", open.to_str().unwrap(), "--grid", "2", "--range", "a=0:1"], b"");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
}

#[test]
fn eval_reads_csv_or_fld_from_a_file_or_stdin_and_writes_what_it_read() {
    let dir = tmp("tables");
    // CSV on stdin, with a byte-order mark, a quoted text column and CRLF line ends.
    let csv = "\u{feff}id,service,food\r\n\"a, b\",1,2\r\nx,5,9\r\n";
    let o = run(&["eval", TIPPER_FLL], csv.as_bytes());
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "id,service,food,tip");
    assert!(lines[1].starts_with("\"a, b\",1,2,5.5"), "{out}");
    // The same as a file argument, named by its extension; `.fld` from a file; `-` is stdin.
    let file = dir.join("t.csv");
    std::fs::write(&file, csv).unwrap();
    let o = run(&["eval", TIPPER_FLL, file.to_str().unwrap()], b"");
    assert_eq!(text(&o.stdout), out);
    let fld = dir.join("t.fld");
    std::fs::write(&fld, "service food\n1 2\n").unwrap();
    let o = run(&["eval", TIPPER_FLL, fld.to_str().unwrap()], b"");
    assert!(text(&o.stdout).starts_with("service food tip\n1 2 5.5"), "{}", text(&o.stdout));
    let o = run(&["eval", TIPPER_FLL, "-"], b"service food\n1 2\n");
    assert!(text(&o.stdout).starts_with("service food tip\n1 2 5.5"), "{}", text(&o.stdout));
    let o = run(&["eval", TIPPER_FLL, "--table-format", "csv"], b"service\n1\n");
    assert!(text(&o.stderr).contains("the table has no column `food`"), "{}", text(&o.stderr));
    // A bad cell names its line and column; the rows before it were written.
    let o = run(&["eval", TIPPER_FLL], b"service food\n1 2\n3 x\n");
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("stdin: line 3, column 2 (`food`): `x` is not a number"),
        "{}",
        text(&o.stderr)
    );
    assert_eq!(text(&o.stdout).lines().count(), 2);
    // --check says so when every row is within the tolerance.
    let o = run(&["eval", TIPPER_FLL, "tests/fixtures/import/tipper.fld", "--check", "1e-9"], b"");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).starts_with("ok: tip: all 754 rows within tolerance 1.0e-9"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn eval_reads_a_device_or_a_line_without_end_in_bounded_time() {
    let started = std::time::Instant::now();
    let o = run(&["eval", TIPPER_FLL, "/dev/zero"], b"");
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("/dev/zero: line 1 is longer than 1048576 bytes"),
        "{}",
        text(&o.stderr)
    );
    // Not a timing test: a generous bound only shows that it did not read forever.
    assert!(started.elapsed().as_secs() < 60);
    let wide: String = (0..5000).map(|i| format!("c{i} ")).collect();
    let o = run(&["eval", TIPPER_FLL], wide.as_bytes());
    assert!(text(&o.stderr).contains("more than 4096 cells"), "{}", text(&o.stderr));
}

#[test]
fn explain_shows_memberships_rule_degrees_and_the_aggregate() {
    let o = run(&["eval", TIPPER_FIS, "--explain"], b"service food\n3 8\n");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(
        out.starts_with(
            "row 1 (line 2): service = 3, food = 8\n  service = 3: poor 0.1353, good 0.4111, excellent 0\n"
        ),
        "{out}"
    );
    assert!(
        out.contains(
            "    rule  3:    0.5  if service is excellent or food is delicious then tip is generous\n"
        ),
        "{out}"
    );
    assert!(out.contains("    fuzzy set: cheap 0.1353, average 0.4111, generous 0.5\n"), "{out}");
    assert!(out.contains("    aggregate on [0, 30] (101 points): |"), "{out}");
    let o = run(&["eval", TIPPER_FIS, "--explain", "--engine", "compiled"], b"service food\n3 8\n");
    assert_eq!(o.status.code(), Some(2));
}

/// A pipe whose reader is already gone: every write to it fails, whatever the timing.
fn closed_pipe() -> std::io::PipeWriter {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    writer
}

#[test]
fn a_closed_pipe_ends_quietly_with_status_141() {
    let rows: String = std::iter::once("service food\n".to_string())
        .chain((0..20_000).map(|i| format!("{} 5\n", i % 10)))
        .collect();
    for args in [
        &["eval", TIPPER_FLL][..],
        &["surface", TIPPER_FIS, "--grid", "300"],
        &["emit", "rules/faac.fz"],
        &["export", "rules/faac.fz", "--to", "fll", "--map", "mafm"],
        &["check", "rules/faac.fz"],
    ] {
        let mut c = command(args);
        c.stdout(closed_pipe());
        let mut child = c.stdin(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
        let _ = child.stdin.take().unwrap().write_all(rows.as_bytes());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(141), "{args:?}: {}", text(&o.stderr));
        assert!(!text(&o.stderr).contains("panicked"), "{args:?}: {}", text(&o.stderr));
    }
}

#[test]
fn the_compiled_engine_is_a_verified_library_in_a_private_cache() {
    use std::os::unix::fs::PermissionsExt as _;
    let dir = tmp("cache");
    let cache = dir.join("faac");
    let cached = |extra: &[(&str, &str)]| {
        let mut c = command(&[
            "eval",
            TIPPER_FIS,
            "tests/fixtures/import/tipper.matlab.fld",
            "--engine",
            "compiled",
            "--check",
            "1e-12",
        ]);
        c.env("FAAC_CACHE_DIR", &cache);
        for (k, v) in extra {
            c.env(k, v);
        }
        run_with(c, b"")
    };
    // Built once (a note says so), in a folder only the user can enter; then loaded as it is.
    let o = cached(&[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("note: built the compiled engine of `tipper`"), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("ok: tip: all 754 rows within tolerance"), "{}", text(&o.stderr));
    assert_eq!(std::fs::metadata(&cache).unwrap().permissions().mode() & 0o777, 0o700);
    let entry = std::fs::read_dir(&cache).unwrap().next().unwrap().unwrap().path();
    let o = cached(&[]);
    assert!(!text(&o.stderr).contains("note: built"), "{}", text(&o.stderr));
    // A truncated library, or a record that does not match it, is rebuilt, not loaded.
    let lib = entry.join(format!("{}engine{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX));
    let bytes = std::fs::read(&lib).unwrap();
    std::fs::write(&lib, &bytes[..bytes.len() / 2]).unwrap();
    let o = cached(&[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("note: built"), "truncated: {}", text(&o.stderr));
    let record = entry.join("entry");
    let r = std::fs::read_to_string(&record).unwrap();
    std::fs::write(&record, r.replace("artifact_sha256 ", "artifact_sha256 00")).unwrap();
    let o = cached(&[]);
    assert!(text(&o.stderr).contains("note: built"), "mismatched: {}", text(&o.stderr));
    // A rustc failure names the generated file, which is kept.
    let o = cached(&[("RUSTC", "false")]);
    assert_eq!(o.status.code(), Some(0), "a verified entry needs no rustc: {}", text(&o.stderr));
    std::fs::remove_dir_all(&entry).unwrap();
    let o = cached(&[("RUSTC", "false")]);
    assert_eq!(o.status.code(), Some(2));
    let source = entry.join("engine.rs");
    assert!(
        text(&o.stderr).contains(&format!("the source is kept at {}", source.display())),
        "{}",
        text(&o.stderr)
    );
    assert!(source.exists());
    // The folder must be the user's own: an empty FAAC_CACHE_DIR, a world-writable folder and a
    // link are refused.
    let mut c = command(&["eval", TIPPER_FIS, "--engine", "compiled"]);
    c.env("FAAC_CACHE_DIR", "");
    let o = run_with(c, b"service food\n1 2\n");
    assert!(text(&o.stderr).contains("FAAC_CACHE_DIR is set but empty"), "{}", text(&o.stderr));
    let open = dir.join("open");
    std::fs::create_dir(&open).unwrap();
    std::fs::set_permissions(&open, std::fs::Permissions::from_mode(0o777)).unwrap();
    let mut c = command(&["eval", TIPPER_FIS, "--engine", "compiled"]);
    c.env("FAAC_CACHE_DIR", &open);
    let o = run_with(c, b"service food\n1 2\n");
    assert!(text(&o.stderr).contains("can be written by others (mode 777)"), "{}", text(&o.stderr));
    let link = dir.join("link");
    std::os::unix::fs::symlink(&cache, &link).unwrap();
    let mut c = command(&["eval", TIPPER_FIS, "--engine", "compiled"]);
    c.env("FAAC_CACHE_DIR", &link);
    let o = run_with(c, b"service food\n1 2\n");
    assert!(text(&o.stderr).contains("is a symbolic link"), "{}", text(&o.stderr));
}
