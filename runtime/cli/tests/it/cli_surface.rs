//! `faac surface` and `faac export`, run as the built binary against the shipped rules.

use std::process::{Command, Output};

use faac_dsl::ir::{Defuzzifier, Program, Sampling};

const RULES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../rules/faac.fz");

fn faac(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_faac")).args(args).output().expect("the faac binary runs")
}

fn shipped() -> Program {
    let source = std::fs::read_to_string(RULES).unwrap();
    faac_dsl::compile("rules/faac.fz", &source).program.expect("the shipped rules compile")
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

/// Parses the surface CSV into its header and rows of three numbers.
fn parse_csv(text: &str) -> (String, Vec<[f64; 3]>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_owned();
    let rows = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect();
    (header, rows)
}

fn check_surface(map_name: &str, n: usize, defuzz: Option<(&str, Sampling)>) {
    let p = shipped();
    let map = p.map(map_name).unwrap();
    let m = &p.maps[map];
    let grid = n.to_string();
    let mut args = vec!["surface", RULES, "--map", map_name, "--grid", &grid];
    if let Some((flag, _)) = defuzz {
        args.extend(["--defuzz", flag]);
    }
    let o = faac(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = parse_csv(&stdout(&o));
    let (v0, v1) = (&m.inputs[0], &m.inputs[1]);
    assert_eq!(header, format!("{},{},{}", v0.name, v1.name, m.outputs[0].name));
    let mut system = m.clone();
    if let Some((_, sampling)) = defuzz {
        system.set_sampling(sampling);
    }
    assert!(matches!(system.outputs[0].defuzzifier, Some(Defuzzifier::Integral { .. })));
    assert_eq!(rows.len(), n * n);
    for (r, row) in rows.iter().enumerate() {
        let (i0, i1) = (r % n, r / n);
        // First input fastest: it runs lo..hi within each block of n rows; the second input is
        // constant within a block and runs lo..hi across blocks.
        assert_eq!(row[1], rows[i1 * n][1]);
        if i0 == 0 {
            assert_eq!(row[0], v0.lo);
        }
        if i0 == n - 1 {
            assert_eq!(row[0], v0.hi);
        }
        if i0 > 0 {
            assert!(row[0] > rows[r - 1][0]);
        }
        let expected_x1 =
            if i1 == n - 1 { v1.hi } else { v1.lo + i1 as f64 * (v1.hi - v1.lo) / (n - 1) as f64 };
        assert_eq!(row[1], expected_x1);
        // Shortest round-trip printing: the value read back is the evaluated f64, bit for bit,
        // of the reference evaluator of the map's system (what `faac eval` evaluates too).
        assert_eq!(
            row[2].to_bits(),
            faac_dsl::eval::eval(&system, &[row[0], row[1]])[0].to_bits(),
            "row {r}"
        );
    }
}

#[test]
fn surface_rows_are_the_reference_evaluator() {
    check_surface("mafm", 7, None);
    check_surface("rqsfm", 4, None);
    check_surface("dmrfm", 5, Some(("samples:101", Sampling::Endpoints(101))));
    check_surface("mafm", 3, Some(("midpoint:100", Sampling::Midpoint(100))));
}

#[test]
fn surface_errors() {
    // Unknown map: the error lists the file's maps.
    let o = faac(&["surface", RULES, "--map", "nope", "--grid", "3"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("mafm, dmrfm, rqsfm"), "{}", stderr(&o));
    // Bad arguments are clap usage errors (exit status 2).
    for bad in [
        &["--grid", "1"][..],
        &["--grid", "x"],
        &["--grid", "3", "--defuzz", "samples:1"],
        &["--grid", "3", "--defuzz", "cog"],
    ] {
        let mut args = vec!["surface", RULES, "--map", "mafm"];
        args.extend(bad);
        let o = faac(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
        assert!(stderr(&o).contains("invalid value"), "{bad:?}: {}", stderr(&o));
    }
    // The builtin engine (the include_fz! code inside the binary) prints the same grid as the
    // reference evaluator, to 1e-12 of the output span, for every shipped map.
    for (map, span) in [("mafm", 1.0), ("dmrfm", 5.0), ("rqsfm", 0.1)] {
        let run = |engine: &str| {
            stdout(&faac(&["surface", RULES, "--map", map, "--grid", "41", "--engine", engine]))
        };
        let (compiled, reference) = (run("builtin"), run("reference"));
        assert_eq!(compiled.lines().count(), 41 * 41 + 1, "{map}");
        for (c, r) in compiled.lines().zip(reference.lines()).skip(1) {
            let out = |l: &str| l.rsplit(',').next().unwrap().parse::<f64>().unwrap();
            assert!((out(c) - out(r)).abs() <= 1e-12 * span, "{map}: {c} vs {r}");
        }
    }
    // It refuses what it cannot evaluate: another defuzzifier, or a file other than the shipped one.
    let o = faac(&[
        "surface",
        RULES,
        "--map",
        "mafm",
        "--grid",
        "3",
        "--engine",
        "builtin",
        "--defuzz",
        "samples:101",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("declared defuzzifier"), "{}", stderr(&o));
    let edited = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("edited.fz");
    std::fs::write(
        &edited,
        std::fs::read_to_string(RULES).unwrap().replace("tau_base     = 1 s", "tau_base     = 2 s"),
    )
    .unwrap();
    let o =
        faac(&["surface", edited.to_str().unwrap(), "--map", "mafm", "--grid", "3", "--engine", "builtin"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("differs"), "{}", stderr(&o));
    // A file with errors: its diagnostics, exit status 1.
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("broken.fz");
    std::fs::write(&path, "scale NB NS ZE PS PB\ninput x in [1, 0] uniform\n").unwrap();
    let o = faac(&["surface", path.to_str().unwrap(), "--map", "mafm", "--grid", "3"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("error"), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
}

#[test]
fn export_reads_back_as_the_same_maps() {
    use faac_dsl::front::{fis, fll};
    use faac_dsl::ir::System;
    let p = shipped();
    for (to, read) in [("fll", fll::read as fn(&str) -> _), ("fis", fis::read)] {
        // One map alone: a loadable file, read back by our own reader.
        for m in &p.maps {
            let o = faac(&["export", RULES, "--to", to, "--map", &m.name]);
            assert!(o.status.success(), "{}", stderr(&o));
            let s: System = read(&stdout(&o)).unwrap();
            let want = m;
            assert_eq!(s.name, want.name);
            assert_eq!(
                s.inputs.iter().map(|v| &v.name).collect::<Vec<_>>(),
                want.inputs.iter().map(|v| &v.name).collect::<Vec<_>>()
            );
            assert_eq!(s.outputs[0].name, want.outputs[0].name);
            assert_eq!(s.outputs[0].terms, want.outputs[0].terms);
            assert_eq!(s.blocks[0].rules, want.blocks[0].rules);
            if to == "fll" {
                assert_eq!(s.outputs[0].defuzzifier, want.outputs[0].defuzzifier, "FLL keeps the sampling");
            } else {
                assert!(stderr(&o).contains("MATLAB samples 101 points"), "{}", stderr(&o));
            }
        }
        // Every map at once needs a folder: a file holds one system.
        let o = faac(&["export", RULES, "--to", to]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("holds 3 maps (mafm, dmrfm, rqsfm)"), "{}", stderr(&o));
        assert!(stderr(&o).contains("-o DIR"), "{}", stderr(&o));
        assert!(o.stdout.is_empty());
    }
}

/// Sizes that would take minutes or gigabytes are usage errors, not long runs: the grid is at
/// most 2001 points per input and a sample count at most 10⁶, as in files.
#[test]
fn surface_sizes_are_bounded() {
    for bad in [&["--grid", "100000"][..], &["--grid", "3", "--defuzz", "samples:1000000000"]] {
        let mut args = vec!["surface", RULES, "--map", "mafm"];
        args.extend(bad);
        let o = faac(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
        assert!(stderr(&o).contains("invalid value"), "{bad:?}: {}", stderr(&o));
    }
}
