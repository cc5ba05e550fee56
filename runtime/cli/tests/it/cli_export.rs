//! `faac export`: one valid file per map, read back by `faac import` and meaning what fuzzylite
//! computes on it. The datasets were made offline by `tests/scripts/gen_export_fixtures.py`
//! (pyfuzzylite 8.0.6 reading each exported FLL, Debian's fuzzylite 6.0 evaluating it; fuzzylite
//! 6.0 reading each exported FIS and evaluating its reading), so this test needs neither tool.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Each source exported by the fixture script, its fixture folder and the formats.
const SOURCES: [(&str, &str, &[&str]); 4] = [
    ("rules/faac.fz", "faac_fz", &["fll", "fis"]),
    ("faac-dsl/tests/data/tipper.fz", "tipper_fz", &["fll"]),
    ("tests/fixtures/import/tipper.fis", "tipper_fis", &["fll", "fis"]),
    ("tests/fixtures/import/hybrid_blocks.fll", "hybrid_blocks_fll", &["fll"]),
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn faac(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_faac")).args(args).current_dir(root()).output().expect("faac runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A fresh path `cli_export/NAME` under the target's temporary folder: removed if it exists,
/// its parent created (a test that writes `NAME.ext` beside it must not depend on another test
/// having created the parent first).
fn tmp(name: &str) -> PathBuf {
    let parent = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_export");
    std::fs::create_dir_all(&parent).unwrap();
    let dir = parent.join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    v.sort();
    v
}

#[test]
fn every_map_exports_to_its_own_file_as_committed() {
    for (source, fixture, formats) in SOURCES {
        let want = root().join("tests/fixtures/export").join(fixture);
        for to in formats {
            let dir = tmp(&format!("{fixture}_{to}"));
            let d = format!("{}/", dir.display());
            let o = faac(&["export", source, "--to", to, "-o", &d]);
            assert_eq!(o.status.code(), Some(0), "{source} --to {to}: {}", text(&o.stderr));
            let got = files(&dir, to);
            assert!(!got.is_empty());
            for path in got {
                let name = path.file_name().unwrap();
                let committed = std::fs::read(want.join(name)).expect("a committed export");
                assert!(
                    std::fs::read(&path).unwrap() == committed,
                    "{} differs from tests/fixtures/export/{fixture}: run tests/scripts/gen_export_fixtures.py if the change is meant",
                    path.display()
                );
                let o = faac(&["import", path.to_str().unwrap()]);
                assert_eq!(
                    o.status.code(),
                    Some(0),
                    "{} does not import: {}",
                    path.display(),
                    text(&o.stderr)
                );
            }
        }
    }
}

/// `faac eval --check` of `file` against `dataset`; the worst-error lines.
fn check(file: &Path, dataset: &Path, extra: &[&str]) -> String {
    let mut args = vec!["eval", file.to_str().unwrap(), dataset.to_str().unwrap(), "--check", "1e-9"];
    args.extend_from_slice(extra);
    let o = faac(&args);
    let stderr = text(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{}: {stderr}", file.display());
    assert!(stderr.contains("within tolerance"), "{stderr}");
    stderr
}

#[test]
fn exported_fll_files_compute_what_fuzzylite_computes_on_them() {
    let mut checked = 0;
    for (_, fixture, _) in SOURCES {
        let dir = root().join("tests/fixtures/export").join(fixture);
        for fll in files(&dir, "fll").into_iter().filter(|p| !p.to_str().unwrap().ends_with(".fis.fll")) {
            // As fuzzylite reads the file: the `# faac-sampling:` and `# faac-semantics:` comments
            // that `faac import` honours are comments to it, so the centroid is its midpoint rule
            // and the semantics its own.
            let as_fuzzylite = tmp("as_fuzzylite").with_extension("fll");
            std::fs::create_dir_all(as_fuzzylite.parent().unwrap()).unwrap();
            let plain: String = std::fs::read_to_string(&fll)
                .unwrap()
                .lines()
                .map(|l| l.split(" # faac-").next().unwrap().to_string() + "\n")
                .collect();
            std::fs::write(&as_fuzzylite, plain).unwrap();
            let report = check(&as_fuzzylite, &fll.with_extension("fll.fld"), &[]);
            eprintln!("{}: {report}", fll.display());
            checked += 1;
        }
    }
    assert_eq!(checked, 6);
}

#[test]
fn exported_fis_files_are_read_by_fuzzylite_as_the_same_system() {
    for (_, fixture, _) in SOURCES.iter().filter(|s| s.2.contains(&"fis")) {
        let dir = root().join("tests/fixtures/export").join(fixture);
        for fis in files(&dir, "fis") {
            // fuzzylite reads a FIS file with its own default resolution (its reading is
            // committed beside it); evaluated with that sampling and fuzzylite's semantics, our
            // reading gives its values.
            // The datasets have no NaN row (fuzzylite 6.0 computes no NaN rule of ours); a FIS
            // output's default is MATLAB's range midpoint besides, where fuzzylite's reading of a
            // FIS has none.
            let reading = std::fs::read_to_string(fis.with_extension("fis.fll")).unwrap();
            let resolution = reading
                .lines()
                .find_map(|l| l.trim().strip_prefix("defuzzifier: Centroid "))
                .expect("fuzzylite's reading has a centroid")
                .trim()
                .to_string();
            let data = std::fs::read_to_string(fis.with_extension("fis.fld")).unwrap();
            let numbers: String =
                data.lines().filter(|l| !l.contains("nan")).map(|l| format!("{l}\n")).collect();
            assert_eq!(data.lines().count(), numbers.lines().count(), "no NaN row");
            let table = tmp("fis_numbers").with_extension("fld");
            std::fs::write(&table, numbers).unwrap();
            // Read as fuzzylite reads it: its resolution and its semantics (ours for a FIS is
            // MATLAB's, exact comparisons; fuzzylite's are within 1e-6, which moves the tipper's
            // output by up to 5.4e-7 of its range).
            let midpoint = format!("midpoint:{resolution}");
            let report = check(&fis, &table, &["--defuzz", &midpoint, "--semantics", "fuzzylite"]);
            eprintln!("{}: {report}", fis.display());
        }
    }
}

#[test]
fn several_maps_need_a_folder_and_nothing_is_overwritten_without_force() {
    let dir = tmp("policy");
    let d = dir.to_str().unwrap();
    let o = faac(&["export", "rules/faac.fz", "--to", "fll", "-o", d]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert_eq!(files(&dir, "fll").len(), 3);
    // Again: refused before anything is written, naming the file.
    let o = faac(&["export", "rules/faac.fz", "--to", "fll", "-o", d]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("mafm.fll exists: give --force to replace it"), "{}", text(&o.stderr));
    let o = faac(&["export", "rules/faac.fz", "--to", "fll", "-o", d, "--force"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    // One map to one file, or to stdout.
    let one = dir.join("one.fis");
    let o = faac(&["export", "rules/faac.fz", "--to", "fis", "--map", "rqsfm", "-o", one.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert_eq!(std::fs::read_to_string(&one).unwrap().matches("[System]").count(), 1);
    let o = faac(&["export", "rules/faac.fz", "--to", "fll", "--map", "mafm"]);
    assert_eq!(text(&o.stdout).matches("Engine:").count(), 1);
    // The input is never the output, even with --force.
    let copy = dir.join("copy.fll");
    std::fs::copy(root().join("tests/fixtures/import/tipper.fll"), &copy).unwrap();
    let c = copy.to_str().unwrap();
    let o = faac(&["export", c, "--to", "fll", "-o", c, "--force"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("is the input"), "{}", text(&o.stderr));
    // A symbolic link is not written through.
    let link = dir.join("link.fll");
    std::os::unix::fs::symlink(&copy, &link).unwrap();
    let o = faac(&[
        "export",
        "rules/faac.fz",
        "--to",
        "fll",
        "--map",
        "mafm",
        "-o",
        link.to_str().unwrap(),
        "--force",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("symbolic link"), "{}", text(&o.stderr));
    assert_eq!(
        std::fs::read(&copy).unwrap(),
        std::fs::read(root().join("tests/fixtures/import/tipper.fll")).unwrap()
    );
}
