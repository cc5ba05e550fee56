//! The `shard_merge` harness: shard folders packed into one byte string, unpacked into a
//! temporary folder and verified as `faac study merge` verifies them before it writes anything.
//!
//! The packed form is a sequence of files, each a header line `@@ K NAME` (part folder K, 1 to
//! [`MAX_PARTS`], and the file's name) followed by its content and one line end, up to the next
//! line that starts with `@@ ` (that last line end is not part of the content). Only the names of [`SHARD_FILES`] and `manifest.json` are written; a part whose
//! packed files hold no `manifest.json` gets one that records its files as they are (what
//! `faac study --shard` writes), so that the mutated content reaches the parsers behind the
//! integrity check instead of stopping at its SHA-256.

use std::path::PathBuf;

use crate::out_dir::{FileRecord, Manifest, Writer, MANIFEST};

/// The files of a shard folder that the merge reads, besides `manifest.json`.
pub const SHARD_FILES: [&str; 5] =
    ["shard.json", "rules.fz", "sweep.csv", "sensitivity.csv", "scenario_map.csv"];

/// The most part folders an input makes.
const MAX_PARTS: usize = 4;

/// One packed file: its part (1-based), name and content.
type Packed = (usize, String, Vec<u8>);

/// The files packed in `data` whose header names a part in 1..=[`MAX_PARTS`]; bytes before
/// the first header, and malformed headers with what follows them, are skipped.
pub fn unpack_shards(data: &[u8]) -> Vec<Packed> {
    let mut files: Vec<Packed> = Vec::new();
    let mut current: Option<usize> = None;
    for line in data.split_inclusive(|b| *b == b'\n') {
        if let Some(header) = line.strip_prefix(b"@@ ") {
            current = parse_header(header).map(|(k, name)| {
                files.push((k, name, Vec::new()));
                files.len() - 1
            });
            continue;
        }
        if let Some(i) = current {
            files[i].2.extend_from_slice(line);
        }
    }
    for f in &mut files {
        if f.2.last() == Some(&b'\n') {
            f.2.pop();
        }
    }
    files
}

/// `K NAME` (the header line without `@@ `, with its line end).
fn parse_header(header: &[u8]) -> Option<(usize, String)> {
    let text = std::str::from_utf8(header).ok()?.trim_end_matches(['\n', '\r']);
    let (k, name) = text.split_once(' ')?;
    let k: usize = k.parse().ok()?;
    ((1..=MAX_PARTS).contains(&k)).then(|| (k, name.to_string()))
}

/// The folders `dirs` packed as [`unpack_shards`] reads them (every file of [`SHARD_FILES`]
/// and `manifest.json` that each holds), for the seed corpus. A file holding a line that starts
/// with `@@ ` cannot be packed: an error.
pub fn pack_shards(dirs: &[PathBuf]) -> std::io::Result<Vec<u8>> {
    let mut out = Vec::new();
    for (k, dir) in dirs.iter().enumerate() {
        for name in SHARD_FILES.iter().chain([&MANIFEST]) {
            let path = dir.join(name);
            if !path.exists() {
                continue;
            }
            let bytes = std::fs::read(&path)?;
            if bytes.split(|b| *b == b'\n').any(|l| l.starts_with(b"@@ ")) {
                let why = format!("{} cannot be packed (a line starts with `@@ `)", path.display());
                return Err(std::io::Error::new(std::io::ErrorKind::InvalidData, why));
            }
            out.extend_from_slice(format!("@@ {} {name}\n", k + 1).as_bytes());
            out.extend_from_slice(&bytes);
            out.push(b'\n');
        }
    }
    Ok(out)
}

/// What `faac study merge` promises of any folders: it verifies them without a panic; a
/// refusal names what it refuses; and an accepted set's sweep holds exactly the rows of the
/// parts' `sweep.csv` files (none lost, none added).
pub fn shard_merge(data: &[u8]) {
    let files = unpack_shards(data);
    let Some(parts) = files.iter().map(|f| f.0).max() else {
        return;
    };
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let dirs: Vec<PathBuf> = (1..=parts).map(|k| tmp.path().join(format!("part{k}"))).collect();
    for d in &dirs {
        std::fs::create_dir(d).expect("a part folder");
    }
    for (k, name, bytes) in &files {
        if SHARD_FILES.contains(&name.as_str()) || name == MANIFEST {
            std::fs::write(dirs[k - 1].join(name), bytes).expect("a part's file");
        }
    }
    for (k, d) in dirs.iter().enumerate() {
        if !files.iter().any(|(part, name, _)| *part == k + 1 && name == MANIFEST) {
            write_manifest(d, &files, k + 1);
        }
    }
    match crate::study::merge::verify_parts(&dirs) {
        Ok(rows) => {
            let csv_rows: u64 = dirs.iter().map(|d| sweep_records(&d.join("sweep.csv"))).sum();
            assert_eq!(rows as u64, csv_rows, "the merged sweep is not the parts' rows");
        }
        Err(e) => assert!(!e.to_string().trim().is_empty(), "a refusal without a message"),
    }
}

/// Writes the manifest `faac study --shard` would have written for part `k`'s files.
fn write_manifest(dir: &std::path::Path, files: &[Packed], k: usize) {
    let records = files
        .iter()
        .filter(|(part, name, _)| *part == k && SHARD_FILES.contains(&name.as_str()))
        .map(|(_, name, bytes)| FileRecord::of(name, bytes))
        .collect();
    let manifest = Manifest {
        written_by: Writer::Shard.name().to_string(),
        faac_version: env!("CARGO_PKG_VERSION").to_string(),
        files: records,
        details: None,
    };
    let text = serde_json::to_vec_pretty(&manifest).expect("a manifest serialises");
    std::fs::write(dir.join(MANIFEST), text).expect("a part's manifest");
}

/// The records below the header of the CSV file at `path`, as the manifest counts them (0 if
/// it is missing or does not parse).
fn sweep_records(path: &std::path::Path) -> u64 {
    std::fs::read(path).ok().and_then(|b| FileRecord::of("sweep.csv", &b).rows).unwrap_or(0)
}
