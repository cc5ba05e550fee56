//! `faac study --shard K/N` ([`run_shard`]) and `faac study merge DIR...` ([`merge`]); the
//! splitting rule is in `setup::shard`.
//!
//! A shard's folder holds `shard.json` (its [`Manifest`]: rules with their SHA-256, engine,
//! options, version, K/N), `rules.fz` (the rules' text, so the merge can check and reuse it),
//! its part of `sweep.csv`, `sensitivity.csv` (the points that depend on no other) and
//! `scenario_map.csv`, in the formats of a full run, and `manifest.json`
//! ([`crate::out_dir`]: every file with its size, SHA-256 and row count).
//!
//! The merge verifies everything before it writes anything: the parts are 1..=N of one run
//! (every difference named: the split, quick against full, rules, engine, options, version; a
//! missing part, a part given twice), every file is the one its shard wrote (a missing,
//! unlisted or changed file named), and every row is the job it stands for, in order (a
//! missing, duplicated or foreign row named with its line). Then it runs Figs. 4–6, the
//! polishing pass and the sensitivity grid (small, and the grid needs every one-at-a-time
//! point), and writes what one run writes.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use crate::engine::{Engine, Rules};
use crate::study::analysis::scenario_map::{map_jobs, scenario_map, Axes, Cell as MapCell};
use crate::study::analysis::sensitivity::{
    factors, finish, independent_points, run_points, values_at, Design, Kind, PointResult,
};
use crate::study::experiments::sweep::{sweep_jobs, sweep_rows, Sweep, SweepRow};
use crate::study::report::evidence::parse_point;
use crate::study::report::files::{parse_map_cells, parse_sweep_row, write_scenario_map, OutDir};
use crate::study::report::sections::Timing;
use crate::study::run::{assemble, unsharded, write_outputs, Outcome};
use crate::study::setup::bench::{Bench, CLAIM_CONTROLLERS};
use crate::study::setup::options::{Options, SensitivityRun, StudyError};
use crate::study::setup::provenance::sha256_hex;
use crate::study::setup::scenarios::{case_letter, parse_case};
use crate::study::setup::shard::{check_parts, interleave, read_csv, Manifest, Shard, MANIFEST};

/// The sensitivity level's name in a manifest.
fn level_name(s: SensitivityRun) -> &'static str {
    match s {
        SensitivityRun::Off => "off",
        SensitivityRun::Default => "default",
        SensitivityRun::Full => "full",
    }
}

fn level(name: &str) -> Result<SensitivityRun, String> {
    match name {
        "off" => Ok(SensitivityRun::Off),
        "default" => Ok(SensitivityRun::Default),
        "full" => Ok(SensitivityRun::Full),
        other => Err(format!("unknown sensitivity level `{other}`")),
    }
}

/// Runs part `shard` of the study's large experiments into `opts.out`; returns the files.
pub fn run_shard(opts: &Options, shard: Shard) -> Result<Vec<PathBuf>, StudyError> {
    let mut dir = OutDir::create(&opts.out)?;
    let bench = Bench::new(opts)?;
    let prov = bench.provenance.clone();
    let rows = sweep_rows(&bench, opts, Some(shard));
    dir.metrics_csv("sweep.csv", &rows, &prov)?;
    if let Some(design) = Design::of(opts.sensitivity, opts.quick) {
        let factors = factors(&bench);
        let points = run_points(
            &bench,
            opts,
            &factors,
            shard.select(independent_points(&factors, design)),
            "sensitivity",
        );
        dir.points_csv("sensitivity.csv", &factors, &points, &prov)?;
    }
    if let Some(axes) = Axes::of(opts.sensitivity) {
        let cells = scenario_map(&bench, opts, &axes, Some(shard));
        write_scenario_map(&cells, &prov, &mut dir)?;
    }
    dir.text("rules.fz", &opts.engine.rules()?.text)?;
    let manifest = Manifest {
        provenance: prov,
        shard,
        quick: opts.quick,
        cases: opts.cases.iter().map(|c| case_letter(*c).to_string()).collect(),
        controllers: opts.controllers.clone(),
        sensitivity: level_name(opts.sensitivity).into(),
    };
    dir.json(MANIFEST, &manifest)?;
    let rels: Vec<String> = dir.files.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    let plan = crate::out_dir::OutDir::check(&opts.out, crate::out_dir::Writer::Shard, true)?;
    crate::out_dir::write_manifest(plan, &rels)?;
    Ok(dir.files)
}

/// The largest shard file read, bytes (a sensitivity part of the full design is a few MB).
const MAX_PART_BYTES: u64 = 1 << 30;

/// The files of each part that the merge reads, in `dirs` order: each one listed in its
/// folder's `manifest.json` (written by `faac study --shard`) and still what it recorded
/// (SHA-256 of the content, a leading byte-order mark not counted; rows of a CSV file).
fn verified_files(dirs: &[PathBuf], names: &[&str]) -> Result<Vec<Vec<Vec<u8>>>, StudyError> {
    use crate::out_dir::{read_bounded, read_manifest, sha256_hex as sha, strip_bom, Writer};
    let mut all = Vec::new();
    for d in dirs {
        let m = read_manifest(d)?;
        if m.written_by != Writer::Shard.name() {
            return Err(options_error(format!(
                "{}: written by {}, not by {}",
                d.join(crate::out_dir::MANIFEST).display(),
                m.written_by,
                Writer::Shard.name()
            )));
        }
        let mut files = Vec::new();
        for name in names {
            let path = d.join(name);
            let Some(rec) = m.files.iter().find(|f| f.path == *name) else {
                return Err(options_error(format!(
                    "{}: its manifest.json does not list {name}",
                    d.display()
                )));
            };
            let bytes = read_bounded(&path, rec.bytes.saturating_add(3).min(MAX_PART_BYTES))?;
            let content = strip_bom(&bytes);
            let got = sha(content);
            if got != rec.sha256 {
                return Err(options_error(format!(
                    "{} was changed after its shard wrote it: SHA-256 {got}, its manifest.json records {}",
                    path.display(),
                    rec.sha256
                )));
            }
            files.push(content.to_vec());
        }
        all.push(files);
    }
    Ok(all)
}

/// Checks that the rows of part `k` of `name` are that part's jobs, in order: `keys` are the
/// rows' keys and `jobs` the part's job keys; a missing, duplicated or foreign row is named.
fn check_rows(path: &Path, keys: &[String], jobs: &[String]) -> Result<(), StudyError> {
    for (i, (got, want)) in keys.iter().zip(jobs).enumerate() {
        if got != want {
            let dup = keys[..i].contains(got);
            return Err(options_error(format!(
                "{}: row {} is {got}, expected {want} ({})",
                path.display(),
                i + 1,
                if dup {
                    "a row duplicated"
                } else if jobs.contains(got) {
                    "a row missing or out of order"
                } else {
                    "a row of another run"
                }
            )));
        }
    }
    if keys.len() != jobs.len() {
        let (what, n) = if keys.len() < jobs.len() {
            ("missing", jobs.len() - keys.len())
        } else {
            ("extra", keys.len() - jobs.len())
        };
        return Err(options_error(format!(
            "{}: {} rows, its part has {} jobs: {n} row(s) {what}{}",
            path.display(),
            keys.len(),
            jobs.len(),
            jobs.get(keys.len()).map_or(String::new(), |j| format!(" from {j} on"))
        )));
    }
    Ok(())
}

fn options_error(message: String) -> StudyError {
    StudyError::Options(message)
}

/// The engine a merge runs with: the shards' rules (`bytes` of `path`), checked against their
/// SHA-256.
fn merge_engine(manifest: &Manifest, path: &Path, bytes: &[u8]) -> Result<Engine, StudyError> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| options_error(format!("{} is not UTF-8 (byte {})", path.display(), e.valid_up_to())))?
        .to_string();
    let sha = &manifest.provenance.rules_sha256;
    if &sha256_hex(&text) != sha {
        return Err(options_error(format!(
            "{} does not have the SHA-256 its manifest records",
            path.display()
        )));
    }
    match manifest.provenance.engine.as_str() {
        "compiled" => {
            let shipped = Rules::shipped()?;
            if &sha256_hex(&shipped.text) != sha {
                return Err(options_error(
                    "the shards ran the compiled engine of another build (their rules' SHA-256 differs from the rules built into this faac)".into(),
                ));
            }
            Ok(Engine::Compiled)
        }
        "reference" => Ok(Engine::Reference(Arc::new(Rules::compile(&manifest.provenance.rules, &text)?))),
        other => Err(options_error(format!("unknown engine `{other}` in the manifest"))),
    }
}

/// Every part's rows of the CSV file `name` (`files[part][index]` holds its verified bytes),
/// parsed by `parse`, each part's row keys (`key`) checked against its jobs (`jobs`, all of
/// them, in job order; part k keeps every N-th from k − 1), interleaved into job order.
#[allow(clippy::too_many_arguments, reason = "one call per data file, each argument a different piece")]
fn merged<T>(
    dirs: &[PathBuf],
    files: &[Vec<Vec<u8>>],
    index: usize,
    name: &str,
    parse: impl Fn(&[Vec<String>]) -> Result<Vec<T>, String>,
    key: impl Fn(&T) -> String,
    jobs: &[String],
) -> Result<Vec<T>, StudyError> {
    let n = dirs.len();
    let mut parts = Vec::new();
    for (k, d) in dirs.iter().enumerate() {
        let path = d.join(name);
        let (_, rows) = read_csv(&path, &files[k][index]).map_err(options_error)?;
        let part = parse(&rows).map_err(|e| options_error(format!("{}: {e}", path.display())))?;
        let keys: Vec<String> = part.iter().map(&key).collect();
        let want: Vec<String> = Shard { k: k + 1, n }.select(jobs.to_vec());
        check_rows(&path, &keys, &want)?;
        parts.push(part);
    }
    interleave(parts).ok_or_else(|| options_error(format!("the parts of {name} do not fit together")))
}

/// A float as a key: its bits, so that a row matches its job exactly.
fn fkey(x: f64) -> String {
    format!("{x:?}")
}

/// What the shards hold, verified: the options, the bench, and every large experiment's rows.
struct Verified {
    opts: Options,
    bench: Bench,
    sweep_rows: Vec<SweepRow>,
    points: Option<Vec<PointResult>>,
    cells: Option<Vec<MapCell>>,
}

/// Reads and verifies the shard folders `dirs` ([`check_parts`], [`verified_files`], every
/// row against its job) without writing anything.
fn verify(dirs: &[PathBuf], out: PathBuf, progress: bool) -> Result<Verified, StudyError> {
    let (manifest, dirs) = check_parts(dirs).map_err(options_error)?;
    let sensitivity = level(&manifest.sensitivity).map_err(options_error)?;
    let mut names = vec![MANIFEST, "rules.fz", "sweep.csv"];
    if Design::of(sensitivity, manifest.quick).is_some() {
        names.push("sensitivity.csv");
    }
    if Axes::of(sensitivity).is_some() {
        names.push("scenario_map.csv");
    }
    let files = verified_files(&dirs, &names)?;
    let cases = manifest
        .cases
        .iter()
        .map(|c| parse_case(c).ok_or_else(|| options_error(format!("unknown case `{c}` in the manifest"))))
        .collect::<Result<Vec<_>, _>>()?;
    let opts = Options {
        out,
        cases: cases.clone(),
        controllers: manifest.controllers.clone(),
        quick: manifest.quick,
        engine: merge_engine(&manifest, &dirs[0].join("rules.fz"), &files[0][1])?,
        progress,
        sensitivity,
    };
    let bench = Bench::new(&opts)?;
    if bench.provenance != manifest.provenance {
        return Err(options_error(
            "this faac reads the shards' rules differently (variants or version differ)".into(),
        ));
    }
    let sweep_key =
        |r: &SweepRow| format!("{} case {} k_e {} seed {}", r.controller, r.case, fkey(r.k_e), r.seed);
    let jobs: Vec<String> = sweep_jobs(&bench.setup, bench.variants(), &cases)
        .into_iter()
        .map(|(v, c, k, seed)| format!("{v} case {} k_e {} seed {seed}", case_letter(c), fkey(k)))
        .collect();
    let parse = |rows: &[Vec<String>]| rows.iter().map(|r| parse_sweep_row(r)).collect();
    let sweep_rows = merged(&dirs, &files, 2, "sweep.csv", parse, sweep_key, &jobs)?;
    let points = match Design::of(sensitivity, manifest.quick) {
        Some(design) => {
            let factors = factors(&bench);
            let key = |kind: &Kind, values: &[f64]| {
                format!("{kind:?} {}", values.iter().map(|v| fkey(*v)).collect::<Vec<_>>().join(" "))
            };
            let jobs: Vec<String> = independent_points(&factors, design)
                .iter()
                .map(|(k, u)| key(k, &values_at(&factors, u)))
                .collect();
            let parse = |rows: &[Vec<String>]| rows.iter().map(|r| parse_point(&factors, r)).collect();
            let pkey = |p: &PointResult| key(&p.kind, &p.values);
            Some(merged(&dirs, &files, 3, "sensitivity.csv", parse, pkey, &jobs)?)
        }
        None => None,
    };
    let cells = match Axes::of(sensitivity) {
        Some(axes) => {
            // Each cell holds every polishing controller at every seed, controllers in order.
            let seeds = bench.setup.seeds();
            let names: Vec<String> = bench
                .with_setup(bench.setup.clone(), &CLAIM_CONTROLLERS)
                .polish_controllers()
                .iter()
                .flat_map(|c| seeds.iter().map(move |s| format!("{c}@{s}")))
                .collect();
            let names = names.join(",");
            let key = |feed: f64, crown: f64, lip: bool, c: &str| {
                format!("feed {} crown {} lip {lip}: {c}", fkey(feed), fkey(crown))
            };
            let jobs: Vec<String> =
                map_jobs(&axes).into_iter().map(|(f, c, l)| key(f, c, l, &names)).collect();
            let ckey = |c: &MapCell| {
                let names: Vec<String> =
                    c.rows.iter().map(|r| format!("{}@{}", r.controller, r.seed)).collect();
                key(c.feed, c.crown, c.lip, &names.join(","))
            };
            let index = names_index(sensitivity, manifest.quick);
            Some(merged(&dirs, &files, index, "scenario_map.csv", parse_map_cells, ckey, &jobs)?)
        }
        None => None,
    };
    Ok(Verified { opts, bench, sweep_rows, points, cells })
}

/// Where `scenario_map.csv` is in the verified files of a shard (after the sensitivity
/// points, when there are any).
fn names_index(s: SensitivityRun, quick: bool) -> usize {
    if Design::of(s, quick).is_some() {
        4
    } else {
        3
    }
}

/// Merges the shard folders `dirs` into `out`: the outputs of one unsharded run. Every check
/// comes first ([`verify`]); `out` is created only when the parts are whole.
pub fn merge(dirs: &[PathBuf], out: PathBuf, progress: bool) -> Result<Outcome, StudyError> {
    let t_all = Instant::now();
    let Verified { opts, bench, sweep_rows, points, cells } = verify(dirs, out, progress)?;
    let dir = OutDir::create(&opts.out)?;
    let u = unsharded(&bench, &opts);
    let sweep = Sweep::from_rows(sweep_rows, bench.variants());
    let t_sens = Instant::now();
    let sensitivity = match (Design::of(opts.sensitivity, opts.quick), points) {
        (Some(design), Some(points)) => Some(finish(&bench, &opts, factors(&bench), design, points)),
        _ => None,
    };
    let timing = Timing {
        simulation: u.simulation,
        sweep: 0.0,
        mechanisms: u.mechanisms_time,
        sensitivity: t_sens.elapsed().as_secs_f64(),
        plotting: 0.0,
        writing: 0.0,
        total: 0.0,
        threads: rayon::current_num_threads(),
    };
    let (res, an) = assemble(bench, u, sweep, sensitivity, cells);
    write_outputs(res, &an, &opts, dir, timing, t_all)
}

/// Verifies the shard folders `dirs` as [`merge`] does before it writes anything, and returns
/// how many sweep rows they hold; writes nothing. The `shard_merge` fuzz target's entry
/// (`crate::fuzz`).
#[doc(hidden)]
pub fn verify_parts(dirs: &[PathBuf]) -> Result<usize, StudyError> {
    Ok(verify(dirs, PathBuf::from("merged"), false)?.sweep_rows.len())
}
