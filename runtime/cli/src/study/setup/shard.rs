//! Splitting a study over machines: `faac study --shard K/N` runs the K-th of N interleaved
//! parts of every large experiment (the sweep's runs, the sensitivity points that do not depend
//! on other points, the scenario map's cells) and writes them into its folder with a
//! manifest; `faac study merge DIR...` checks that the parts belong together, interleaves them
//! back, runs the small experiments itself and writes the same outputs as one unsharded run.
//!
//! Job `i` of an experiment belongs to shard `i mod N + 1`, so every shard gets a similar mix
//! of controllers and cases.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::study::setup::provenance::Provenance;

/// One part of N: `k` in 1..=n.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This part, 1-based.
    pub k: usize,
    /// Number of parts.
    pub n: usize,
}

impl Shard {
    /// Parses `K/N` with 1 ≤ K ≤ N ≤ 10 000.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let bad = || format!("--shard takes K/N with 1 ≤ K ≤ N (for example 2/8), not `{s}`");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) =
            (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if k == 0 || k > n || n > 10_000 {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// Whether job `i` (0-based) belongs to this part.
    pub fn keeps(&self, i: usize) -> bool {
        i % self.n == self.k - 1
    }

    /// The jobs of `all` that belong to this part, in order.
    pub fn select<T>(&self, all: Vec<T>) -> Vec<T> {
        all.into_iter().enumerate().filter(|(i, _)| self.keeps(*i)).map(|(_, x)| x).collect()
    }
}

/// Puts the parts `parts[k − 1]` of shards 1..=N back into job order (the inverse of
/// [`Shard::select`] over every part); `None` when their lengths cannot come from one list.
pub fn interleave<T>(parts: Vec<Vec<T>>) -> Option<Vec<T>> {
    let n = parts.len();
    let total: usize = parts.iter().map(Vec::len).sum();
    // Part k holds the jobs k−1, k−1+n, ...: ceil((total − (k−1)) / n) of them.
    if parts.iter().enumerate().any(|(k, p)| p.len() != (total + n - 1 - k) / n.max(1)) {
        return None;
    }
    let mut iters: Vec<_> = parts.into_iter().map(Vec::into_iter).collect();
    let mut out = Vec::with_capacity(total);
    for i in 0..total {
        out.push(iters[i % n].next()?);
    }
    Some(out)
}

/// What a shard ran on, written as `shard.json` into its folder: merge refuses parts whose
/// manifests differ in anything but `shard`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Rules, SHA-256, engine, variants.
    pub provenance: Provenance,
    /// Which part.
    pub shard: Shard,
    /// `--quick`.
    pub quick: bool,
    /// Sensing cases, letters.
    pub cases: Vec<String>,
    /// Controllers drawn.
    pub controllers: Vec<String>,
    /// `off`, `default` or `full`.
    pub sensitivity: String,
}

impl Manifest {
    /// The manifest with the shard left out, for comparing parts.
    pub fn same_run(&self, other: &Manifest) -> bool {
        Manifest { shard: other.shard, ..self.clone() } == *other
    }
}

/// The manifest's file name in a shard's folder.
pub const MANIFEST: &str = "shard.json";

/// The largest `shard.json` read, bytes.
const MAX_MANIFEST_BYTES: u64 = 1 << 20;

/// How part `b` differs from part `a` (same run or not), every difference named: the split
/// (`part 1/2 … with part 1/3`), quick against full, the rules (path and SHA-256), the engine,
/// the variants, the version, the cases, the controllers, the sensitivity level. Empty when
/// they are parts of one run.
pub fn differences(a: &Manifest, b: &Manifest) -> Vec<String> {
    let mut d = Vec::new();
    let (pa, pb) = (&a.provenance, &b.provenance);
    if a.shard.n != b.shard.n {
        d.push(format!(
            "part {}/{} merged with part {}/{}: every part must come from the same --shard K/N split",
            a.shard.k, a.shard.n, b.shard.k, b.shard.n
        ));
    }
    let quick = |q: bool| if q { "a --quick run" } else { "a full run" };
    if a.quick != b.quick {
        d.push(format!("{} merged with {}", quick(a.quick), quick(b.quick)));
    }
    if pa.rules != pb.rules || pa.rules_sha256 != pb.rules_sha256 {
        d.push(format!(
            "other rules: {} (SHA-256 {}) against {} (SHA-256 {})",
            pa.rules, pa.rules_sha256, pb.rules, pb.rules_sha256
        ));
    }
    let mut field = |name: &str, x: String, y: String| {
        if x != y {
            d.push(format!("{name} {x} against {y}"));
        }
    };
    field("engine", pa.engine.clone(), pb.engine.clone());
    field("variants", pa.variants.join(","), pb.variants.join(","));
    field("faac version", pa.faac_version.clone(), pb.faac_version.clone());
    field("--cases", a.cases.join(","), b.cases.join(","));
    field("--controllers", a.controllers.join(","), b.controllers.join(","));
    field("sensitivity", a.sensitivity.clone(), b.sensitivity.clone());
    d
}

/// Reads `dir/shard.json` (not through a link, at most [`MAX_MANIFEST_BYTES`], a leading
/// byte-order mark dropped).
pub fn read_manifest(dir: &Path) -> Result<Manifest, String> {
    let path = dir.join(MANIFEST);
    let bytes = crate::out_dir::read_bounded(&path, MAX_MANIFEST_BYTES).map_err(|e| {
        format!("{} (is it the output folder of `faac study --shard K/N`?)", faac_ur::error_chain(&e))
    })?;
    serde_json::from_slice(crate::out_dir::strip_bom(&bytes)).map_err(|e| format!("{}: {e}", path.display()))
}

/// Reads the manifests of `dirs`, checks that they are the parts 1..=N of one run (naming
/// every difference, a missing part and a part given twice), and returns the folders in part
/// order with the common manifest.
pub fn check_parts(dirs: &[PathBuf]) -> Result<(Manifest, Vec<PathBuf>), String> {
    let mut parts: Vec<(Manifest, PathBuf)> = Vec::new();
    for d in dirs {
        parts.push((read_manifest(d)?, d.clone()));
    }
    let Some((first, first_dir)) = parts.first().cloned() else {
        return Err("merge needs the folders of the shards".into());
    };
    let name = |m: &Manifest, d: &Path| format!("part {}/{} ({})", m.shard.k, m.shard.n, d.display());
    for (m, d) in &parts[1..] {
        let diff = differences(&first, m);
        if !diff.is_empty() {
            return Err(format!(
                "{} and {} are not parts of one run: {}",
                name(&first, &first_dir),
                name(m, d),
                diff.join("; ")
            ));
        }
    }
    let n = first.shard.n;
    parts.sort_by_key(|(m, _)| m.shard.k);
    for w in parts.windows(2) {
        if w[0].0.shard.k == w[1].0.shard.k {
            return Err(format!(
                "part {}/{n} given twice: {} and {}",
                w[0].0.shard.k,
                w[0].1.display(),
                w[1].1.display()
            ));
        }
    }
    let missing: Vec<String> =
        (1..=n).filter(|k| !parts.iter().any(|(m, _)| m.shard.k == *k)).map(|k| format!("{k}/{n}")).collect();
    if !missing.is_empty() {
        return Err(format!("merge needs every part 1..={n}: part {} missing", missing.join(", ")));
    }
    Ok((first, parts.into_iter().map(|(_, d)| d).collect()))
}

/// Parses a CSV file written by the study (its `bytes`, a leading byte-order mark dropped):
/// its header and its records; `path` names it in errors.
pub fn read_csv(path: &Path, bytes: &[u8]) -> Result<(Vec<String>, Vec<Vec<String>>), String> {
    let err = |e: csv::Error| format!("{}: {e}", path.display());
    let mut r = csv::Reader::from_reader(crate::out_dir::strip_bom(bytes));
    let header = r.headers().map_err(err)?.iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.map(|r| r.iter().map(String::from).collect()))
        .collect::<Result<_, _>>()
        .map_err(err)?;
    Ok((header, rows))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn parse_accepts_k_of_n_and_refuses_the_rest() {
        assert_eq!(Shard::parse("2/8"), Ok(Shard { k: 2, n: 8 }));
        assert_eq!(Shard::parse(" 1 / 1 "), Ok(Shard { k: 1, n: 1 }));
        for bad in ["0/2", "3/2", "2", "a/b", "1/0", "1/100000", "-1/2"] {
            assert!(Shard::parse(bad).unwrap_err().contains("K/N"), "{bad}");
        }
    }

    proptest! {
        #[test]
        fn selecting_every_part_and_interleaving_is_the_identity(len in 0usize..200, n in 1usize..12) {
            let all: Vec<usize> = (0..len).collect();
            let parts = (1..=n).map(|k| Shard { k, n }.select(all.clone())).collect();
            prop_assert_eq!(interleave(parts), Some(all));
        }
    }

    #[test]
    fn parts_of_wrong_lengths_are_refused() {
        assert_eq!(interleave(vec![vec![0, 2], vec![1, 3, 5]]), None);
        assert_eq!(interleave(vec![vec![0, 2, 4], vec![1]]), None);
    }
}
