//! The committed inputs of the `rtde_codec` fuzz target through its harness
//! (`faac_ur::rtde::fuzz::rtde_codec`, which asserts the round trips): the seed corpus
//! (`fuzz/seeds/rtde_codec/`, which must be what the generator makes) and the inputs that once
//! failed (`tests/fixtures/fuzz/rtde_codec/`). docs/fuzzing.md.
//!
//! (The seed directory is also listed in `fuzz/seed-dirs`.)
//! `FAAC_WRITE_FUZZ_SEEDS=1 cargo test -p faac-ur --test it fuzz_regressions` rewrites the seeds.

use std::path::PathBuf;

use faac_ur::rtde::codec::{Framer, ProtocolVersion, Reply, Request};
use faac_ur::rtde::fuzz::{inputs, rtde_codec, seeds};

fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

#[test]
fn the_committed_seeds_are_what_the_generator_makes() {
    let dir = root().join("fuzz/seeds/rtde_codec");
    if std::env::var_os("FAAC_WRITE_FUZZ_SEEDS").is_some() {
        std::fs::create_dir_all(&dir).unwrap();
        for (name, bytes) in seeds() {
            std::fs::write(dir.join(name), bytes).unwrap();
        }
    }
    let committed = inputs(&[dir]);
    let generated = seeds();
    assert_eq!(committed.len(), generated.len(), "stale seeds: FAAC_WRITE_FUZZ_SEEDS=1 rewrites them");
    for (name, bytes) in generated {
        let file = committed.iter().find(|(p, _)| p.ends_with(&name));
        assert_eq!(file.map(|(_, b)| b), Some(&bytes), "{name}: FAAC_WRITE_FUZZ_SEEDS=1 rewrites it");
    }
}

/// The seeds reach every decoder: each is a whole stream of packages that all decode, as
/// requests or as replies, in the version the seed was made for.
#[test]
fn every_seed_package_decodes() {
    for (name, bytes) in seeds() {
        let version = if name.contains("_v1") { ProtocolVersion::V1 } else { ProtocolVersion::V2 };
        let mut framer = Framer::new();
        framer.push(&bytes[1..]);
        let mut count = 0;
        while let Some(raw) = framer.next_package().unwrap() {
            let ok = if name.starts_with("requests") {
                Request::decode(version, &raw).is_ok()
            } else {
                Reply::decode(version, &raw).is_ok()
            };
            assert!(ok, "{name}: package '{}' does not decode", char::from(raw.kind));
            count += 1;
        }
        assert_eq!((count, framer.buffered()), (8, 0), "{name}");
    }
}

#[test]
fn every_committed_input_passes_the_harness() {
    let files =
        inputs(&[root().join("fuzz/seeds/rtde_codec"), root().join("tests/fixtures/fuzz/rtde_codec")]);
    assert!(files.len() >= seeds().len(), "the seed corpus is missing");
    for (path, bytes) in files {
        if let Err(e) = std::panic::catch_unwind(|| rtde_codec(&bytes)) {
            panic!("{}: {}", path.display(), e.downcast_ref::<String>().map_or("panic", String::as_str));
        }
    }
}
