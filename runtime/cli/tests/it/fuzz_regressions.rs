//! The committed inputs of the `fz_front_end`, `run_config`, `fll_reader`, `fis_reader`,
//! `shard_merge` and `table` fuzz targets through their harnesses (`faac_cli::fuzz`, which assert the properties): the seeds the fuzzing step starts
//! from (docs/fuzzing.md) and the inputs that once failed (`tests/fixtures/fuzz/<target>/`).

use std::path::PathBuf;

use faac_cli::fuzz::{fis_reader, fll_reader, fz_front_end, run_config, shard_merge, table};
use faac_cli::systems::Format;
use faac_ur::rtde::fuzz::inputs;

fn dirs(ds: &[&str]) -> Vec<PathBuf> {
    ds.iter().map(|d| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join(d)).collect()
}

fn run_all(harness: fn(&[u8]), files: Vec<(PathBuf, Vec<u8>)>) {
    for (path, bytes) in files {
        if let Err(e) = std::panic::catch_unwind(|| harness(&bytes)) {
            let why = e.downcast_ref::<String>().map(String::as_str).or(e.downcast_ref::<&str>().copied());
            panic!("{}: {}", path.display(), why.unwrap_or("panic"));
        }
    }
}

/// The seed directories of `target`, from `fuzz/seed-dirs` (which .ci/steps/fuzz.sh reads too).
fn seed_dirs(target: &str) -> Vec<PathBuf> {
    let list = std::fs::read_to_string(dirs(&["fuzz/seed-dirs"]).remove(0)).expect("fuzz/seed-dirs");
    let line = list.lines().find(|l| l.split_whitespace().next() == Some(target));
    let found: Vec<&str> = line.expect("the target is listed").split_whitespace().skip(1).collect();
    dirs(&found)
}

#[test]
fn fz_front_end_seeds_and_regressions() {
    let files = inputs(&seed_dirs("fz_front_end"));
    // Every fault fixture is a seed, and each must be refused with an error (the harness checks
    // that every diagnostic is rendered at its line:col).
    let faults: Vec<_> =
        files.iter().filter(|(p, _)| p.starts_with(&dirs(&["tests/fixtures/err"])[0])).collect();
    assert!(faults.len() > 50, "the fault fixtures are missing");
    for (path, bytes) in faults.iter().filter(|(p, _)| p.extension().is_some_and(|e| e == "fz")) {
        let report = faac_cli::check::check("f.fz", bytes);
        assert!(!report.ok() && report.stderr.contains("f.fz:"), "{}", path.display());
    }
    run_all(fz_front_end, files);
    run_all(fz_front_end, inputs(&dirs(&["tests/fixtures/fuzz/fz_front_end"])));
}

#[test]
fn run_config_seeds_and_regressions() {
    let files = inputs(&seed_dirs("run_config"));
    let parsed = files
        .iter()
        .filter(|(_, b)| faac_cli::run_config::RunConfig::parse(&String::from_utf8_lossy(b)).is_ok());
    assert!(
        parsed.count() >= 4,
        "most run_config seeds must parse, so that the fuzzer starts past the parser"
    );
    run_all(run_config, files);
    run_all(run_config, inputs(&dirs(&["tests/fixtures/fuzz/run_config"])));
}

#[test]
fn table_seeds_and_regressions() {
    let files = inputs(&seed_dirs("table"));
    let read = files.iter().filter(|(_, b)| faac_cli::table::TableReader::new(b.as_slice(), None).is_ok());
    assert!(read.count() >= 8, "most table seeds must read, so that the fuzzer starts past the header");
    run_all(table, files);
    run_all(table, inputs(&dirs(&["tests/fixtures/fuzz/table"])));
}

/// The inputs of `dirs` whose names end in `.ext`.
fn with_ext(dirs: &[PathBuf], ext: &str) -> Vec<(PathBuf, Vec<u8>)> {
    inputs(dirs).into_iter().filter(|(p, _)| p.extension().is_some_and(|e| e == ext)).collect()
}

#[test]
fn fll_reader_seeds_and_regressions() {
    let seeds = seed_dirs("fll_reader");
    let fll = with_ext(&seeds, "fll");
    let read = fll
        .iter()
        .filter(|(_, b)| faac_cli::systems::read_bytes("s.fll".into(), b, Format::Fll).systems.len() == 1);
    assert!(
        read.count() >= 4,
        "the importer's FLL fixtures must read, so that the fuzzer starts past the reader"
    );
    assert!(fll.len() > 20, "the FLL fault fixtures are missing");
    run_all(fll_reader, inputs(&seeds));
    run_all(fll_reader, inputs(&dirs(&["tests/fixtures/fuzz/fll_reader"])));
}

#[test]
fn fis_reader_seeds_and_regressions() {
    let seeds = seed_dirs("fis_reader");
    let fis = with_ext(&seeds, "fis");
    let read = fis
        .iter()
        .filter(|(_, b)| faac_cli::systems::read_bytes("s.fis".into(), b, Format::Fis).systems.len() == 1);
    assert!(read.count() >= 3, "the FIS fixtures must read, so that the fuzzer starts past the reader");
    assert!(fis.len() > 20, "the FIS fault fixtures are missing");
    run_all(fis_reader, inputs(&seeds));
    run_all(fis_reader, inputs(&dirs(&["tests/fixtures/fuzz/fis_reader"])));
}

/// The `shard_merge` seeds: the shards of quick studies, in two parts and in one, as
/// `faac study --quick --shard K/N` writes them, packed (`faac_cli::fuzz::pack_shards`). With
/// `FAAC_WRITE_FUZZ_SEEDS=1` the test makes them again with this build's `faac` and rewrites
/// them (after a change to the study's files); otherwise each must still verify, so that the
/// fuzzer starts past the checks a stale seed would stop at.
#[test]
fn shard_merge_seeds_and_regressions() {
    let seed_dir = dirs(&["fuzz/seeds/shard_merge"]).remove(0);
    if std::env::var_os("FAAC_WRITE_FUZZ_SEEDS").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(&seed_dir).unwrap();
        for n in [1, 2] {
            let tmp = tempfile::tempdir().unwrap();
            let parts: Vec<PathBuf> = (1..=n).map(|k| tmp.path().join(format!("p{k}"))).collect();
            for (k, out) in parts.iter().enumerate() {
                let status = std::process::Command::new(env!("CARGO_BIN_EXE_faac"))
                    .args(["study", "--quick", "--shard", &format!("{}/{n}", k + 1), "--out"])
                    .arg(out)
                    .stdout(std::process::Stdio::null())
                    .stderr(std::process::Stdio::null())
                    .status()
                    .unwrap();
                assert!(status.success(), "faac study --shard {}/{n}", k + 1);
            }
            let packed = faac_cli::fuzz::pack_shards(&parts).unwrap();
            std::fs::write(seed_dir.join(format!("quick_{n}_parts.txt")), packed).unwrap();
        }
    }
    let seeds = inputs(&seed_dirs("shard_merge"));
    assert!(seeds.len() >= 2, "the shard_merge seeds are missing");
    for (path, bytes) in &seeds {
        let tmp = tempfile::tempdir().unwrap();
        let files = faac_cli::fuzz::unpack_shards(bytes);
        let parts = files.iter().map(|f| f.0).max().unwrap();
        let folders: Vec<PathBuf> = (1..=parts).map(|k| tmp.path().join(format!("p{k}"))).collect();
        for (k, name, content) in &files {
            std::fs::create_dir_all(&folders[k - 1]).unwrap();
            std::fs::write(folders[k - 1].join(name), content).unwrap();
        }
        let verified = faac_cli::study::merge::verify_parts(&folders);
        assert!(
            verified.is_ok(),
            "{} no longer verifies ({:?}); make the seeds again with FAAC_WRITE_FUZZ_SEEDS=1",
            path.display(),
            verified.err().map(|e| e.to_string())
        );
    }
    run_all(shard_merge, seeds);
    run_all(shard_merge, inputs(&dirs(&["tests/fixtures/fuzz/shard_merge"])));
}
