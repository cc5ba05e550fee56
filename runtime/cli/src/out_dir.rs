//! Where results go, and the rule that no result is ever lost: the one module every writer of
//! `faac` goes through (`faac run`, `faac study` with its shards and merge, `faac import -o`),
//! and the one reader of a results folder by name (merge today; `faac report` and `faac
//! replay` when they come). docs/hardening.md states the rule; in short:
//!
//! - `faac run` writes by default to a new folder per run, `out/runs/<UTC timestamp>`
//!   ([`OutDir::new_run`]), never reused: a second run in the same second gets `…Z-2`. An
//!   explicit `--out` that already holds a run's results is refused unless `--force`.
//! - `faac study` (and so `cargo run --release`) may replace its own previous output, a folder
//!   whose [`MANIFEST`] says a `faac study` wrote it; any other non-empty folder is refused
//!   unless `--force`. The `runs/` folder of `faac run` inside it is never touched.
//! - Nothing is followed through a symbolic link: a folder that is, or lies under, a link is
//!   refused, and so is a file name that is a link (or a FIFO, a device, a folder).
//! - Every file is written to a temporary file in its own folder, created with `O_CREAT |
//!   O_EXCL | O_NOFOLLOW`, and renamed over its name when complete: an interrupted write
//!   leaves the old file whole (and at most a hidden `.NAME*.tmp*` file beside it).
//! - Checking a folder creates nothing ([`OutDir::check`]): a command that fails on its
//!   arguments leaves no folder behind. A folder created by [`Plan::create`] that is still
//!   empty when its [`OutDir`] is dropped (the command failed before writing anything) is
//!   removed again.
//! - Every folder ends with a [`MANIFEST`] naming its writer, the `faac` version and every
//!   file with its size, SHA-256 and, for a CSV file, its row count ([`OutDir::finish`]).
//!
//! Checking and renaming are separate system calls: a folder swapped for a link between the
//! check and the write is not caught (a file is: `O_NOFOLLOW | O_EXCL`). The folders are the
//! user's own; the rule protects against mistakes, not against another user with write access
//! to them.

use std::ffi::OsString;
use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::{Component, Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest as _, Sha256};

/// The manifest's file name in every output folder.
pub const MANIFEST: &str = "manifest.json";

/// The folder of `faac run`'s default outputs inside `out/`: a study in `out/` leaves it alone.
pub const RUNS: &str = "runs";

/// The folder of `faac replay`'s default outputs inside `out/`.
pub const REPLAYS: &str = "replays";

/// The largest manifest read back, bytes.
pub const MAX_MANIFEST_BYTES: u64 = 16 << 20;

/// Who writes a folder, as its manifest names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Writer {
    /// `faac run`: a run's trace, metrics and figures.
    Run,
    /// `faac study`: the whole study.
    Study,
    /// `faac study --shard K/N`: a part of the study.
    Shard,
    /// `faac study merge`: the study, from its parts.
    Merge,
    /// `faac plot`: a system's figures.
    Plot,
    /// `faac replay`: a controller over a recorded run.
    Replay,
    /// `faac report`: a run report's figures (`RUN_DIR/report/`), replaced only with `--force`.
    Report,
}

impl Writer {
    /// The name in the manifest's `written_by`.
    pub fn name(self) -> &'static str {
        match self {
            Writer::Run => "faac run",
            Writer::Study => "faac study",
            Writer::Shard => "faac study --shard",
            Writer::Merge => "faac study merge",
            Writer::Plot => "faac plot",
            Writer::Replay => "faac replay",
            Writer::Report => "faac report",
        }
    }

    /// The names that make a folder hold this writer's results, for the writers that never
    /// replace them without `--force` (a run, a replay).
    fn results(self) -> Option<&'static [&'static str]> {
        match self {
            Writer::Run => Some(&RUN_OUTPUTS),
            Writer::Replay => Some(&REPLAY_OUTPUTS),
            _ => None,
        }
    }

    /// Whether this writer may replace what `other` wrote without `--force`: the study's
    /// three forms replace each other's output (a study folder is a study folder), `faac plot`
    /// its own figures; a run folder is never replaced without `--force`.
    fn replaces(self, other: &str) -> bool {
        let study = [Writer::Study, Writer::Shard, Writer::Merge];
        let own = self == Writer::Plot && self.name() == other;
        own || (study.contains(&self) && study.iter().any(|w| w.name() == other))
    }
}

/// Why an output could not be written, or a results folder not read.
#[derive(Debug, thiserror::Error)]
pub enum OutError {
    /// A folder or file on the way is a symbolic link.
    #[error("{} is a symbolic link: refusing to write through it (give the real path, `realpath {}`, if you mean it)", path.display(), path.display())]
    Symlink {
        /// The link.
        path: PathBuf,
    },
    /// Something on the way is not a folder.
    #[error("{} is not a folder", path.display())]
    NotAFolder {
        /// The file in the way.
        path: PathBuf,
    },
    /// The file name holds something other than a regular file.
    #[error("{} exists and is not a regular file (a FIFO, device or directory): refusing to write output there", path.display())]
    NotRegular {
        /// The file.
        path: PathBuf,
    },
    /// `faac run --out DIR` where DIR holds a run's results.
    #[error("{} already holds results ({found}): choose another --out, leave --out out to write a new folder (under out/runs/ for a run, out/replays/ for a replay), or give --force to replace them", path.display())]
    HoldsResults {
        /// The folder.
        path: PathBuf,
        /// What is there.
        found: String,
    },
    /// A non-empty folder that its writer did not write.
    #[error("{} is not empty and holds no output of {writer} ({found}): choose another --out, or give --force to write into it", path.display())]
    NotOurs {
        /// The folder.
        path: PathBuf,
        /// The writer that would write it.
        writer: &'static str,
        /// What is there.
        found: String,
    },
    /// An output file that exists without `--force`.
    #[error("{} exists: give --force to replace it", path.display())]
    Exists {
        /// The file.
        path: PathBuf,
    },
    /// An output that is one of the command's inputs.
    #[error("{} is the input {}: refusing to overwrite an input", path.display(), input.display())]
    IsInput {
        /// The output.
        path: PathBuf,
        /// The input.
        input: PathBuf,
    },
    /// An output folder inside one of the command's input folders.
    #[error("{} is inside the input {}: refusing to write into an input", path.display(), input.display())]
    InsideInput {
        /// The output.
        path: PathBuf,
        /// The input.
        input: PathBuf,
    },
    /// A path with `..`, an absolute part or no name where a file name inside the folder was expected.
    #[error("`{}` is not a file name inside the output folder", path.display())]
    BadName {
        /// The name.
        path: PathBuf,
    },
    /// A results folder read by name has no manifest, or a bad one.
    #[error("{}: {message}", path.display())]
    Manifest {
        /// The manifest.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// An I/O error on `path`.
    #[error("cannot {action} {}", path.display())]
    Io {
        /// What was being done: `create`, `write`, `read`, `rename`.
        action: &'static str,
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

fn io<'a>(action: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> OutError + 'a {
    move |source| OutError::Io { action, path: path.to_path_buf(), source }
}

/// One file of a folder, as the manifest records it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileRecord {
    /// Path inside the folder, `/`-separated.
    pub path: String,
    /// Size, bytes.
    pub bytes: u64,
    /// SHA-256 of the content, lower-case hex.
    pub sha256: String,
    /// Records below the header, for a CSV file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rows: Option<u64>,
}

impl FileRecord {
    /// The record of `bytes` stored as `path`.
    pub fn of(path: &str, bytes: &[u8]) -> FileRecord {
        // Reading from memory cannot fail.
        FileRecord::read(path, bytes).unwrap_or_else(|_| unreachable!("a slice reads without error"))
    }

    /// The record of what `reader` yields, stored as `path`, in one pass and constant memory
    /// (a 10 h trace is gigabytes): hashed as it is read, and its records counted when `path`
    /// is a CSV file.
    pub fn read(path: &str, reader: impl Read) -> std::io::Result<FileRecord> {
        let mut r = Hashing { inner: reader, hasher: Sha256::new(), bytes: 0 };
        let rows = if path.ends_with(".csv") {
            let mut csv = csv::ReaderBuilder::new().has_headers(true).flexible(true).from_reader(&mut r);
            let mut record = csv::ByteRecord::new();
            let mut n = 0u64;
            let mut parsed = true;
            loop {
                match csv.read_byte_record(&mut record) {
                    Ok(true) => n += 1,
                    Ok(false) => break,
                    Err(e) => match e.into_kind() {
                        csv::ErrorKind::Io(e) => return Err(e),
                        _ => {
                            parsed = false;
                            break;
                        }
                    },
                }
            }
            drop(csv);
            std::io::copy(&mut r, &mut std::io::sink())?;
            parsed.then_some(n)
        } else {
            std::io::copy(&mut r, &mut std::io::sink())?;
            None
        };
        let sha256 = hex(&r.hasher.finalize());
        Ok(FileRecord { path: path.to_string(), bytes: r.bytes, sha256, rows })
    }
}

/// A reader that hashes and counts what passes through it.
struct Hashing<R> {
    inner: R,
    hasher: Sha256,
    bytes: u64,
}

impl<R: Read> Read for Hashing<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.hasher.update(&buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }
}

fn hex(digest: &[u8]) -> String {
    use std::fmt::Write as _;
    digest.iter().fold(String::with_capacity(64), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

/// The record of the file at `path` (not through a link), stored as `rel`.
fn record_file(rel: &str, path: &Path) -> Result<FileRecord, OutError> {
    let file = open_no_follow(path)?;
    FileRecord::read(rel, std::io::BufReader::with_capacity(1 << 16, file)).map_err(io("read", path))
}

/// SHA-256 of `bytes`, lower-case hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

/// `bytes` without a leading UTF-8 byte-order mark (an editor's invisible `\u{feff}`, which
/// would otherwise become part of the first header name).
pub fn strip_bom(bytes: &[u8]) -> &[u8] {
    bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes)
}

/// What a folder's [`MANIFEST`] says.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The writer's name ([`Writer::name`]).
    pub written_by: String,
    /// The version of `faac` that wrote it.
    pub faac_version: String,
    /// Every file written, in order (the manifest itself excluded).
    pub files: Vec<FileRecord>,
    /// What the writer adds (a shard's part, rules and options).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub details: Option<serde_json::Value>,
}

/// Every prefix of `path` as given (`a`, `a/b`, `a/b/c`; `/`, `/a`, … for an absolute one),
/// checked with `lstat`: the first symbolic link is an error, and so is a prefix that is not a
/// folder (the last one may be missing, or a folder). Returns whether `path` exists.
pub fn check_no_symlink(path: &Path) -> Result<bool, OutError> {
    if path.as_os_str().is_empty() {
        return Err(OutError::BadName { path: path.to_path_buf() });
    }
    let mut prefix = PathBuf::new();
    for c in path.components() {
        prefix.push(c);
        if matches!(c, Component::RootDir | Component::Prefix(_) | Component::CurDir) {
            continue;
        }
        match std::fs::symlink_metadata(&prefix) {
            Ok(m) if m.file_type().is_symlink() => return Err(OutError::Symlink { path: prefix }),
            Ok(m) if !m.is_dir() => return Err(OutError::NotAFolder { path: prefix }),
            Ok(_) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
            Err(e) => return Err(io("read", &prefix)(e)),
        }
    }
    Ok(true)
}

/// `name` as a relative path of plain names (no `..`, no root, not empty).
fn plain(name: &str) -> Result<PathBuf, OutError> {
    let p = PathBuf::from(name);
    let ok = !name.is_empty() && p.components().all(|c| matches!(c, Component::Normal(_)));
    if ok {
        Ok(p)
    } else {
        Err(OutError::BadName { path: p })
    }
}

/// What is at `path`, by `lstat`: `None` when nothing is.
fn kind(path: &Path) -> Result<Option<std::fs::FileType>, OutError> {
    match std::fs::symlink_metadata(path) {
        Ok(m) => Ok(Some(m.file_type())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(io("read", path)(e)),
    }
}

/// Refuses a file name that holds a link, a FIFO, a device or a folder; `true` if a regular
/// file is there.
fn regular_or_absent(path: &Path) -> Result<bool, OutError> {
    match kind(path)? {
        None => Ok(false),
        Some(t) if t.is_symlink() => Err(OutError::Symlink { path: path.to_path_buf() }),
        Some(t) if t.is_file() => Ok(true),
        Some(_) => Err(OutError::NotRegular { path: path.to_path_buf() }),
    }
}

/// Reads at most `limit` bytes of the regular file `path` (not through a link): more is an
/// error.
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, OutError> {
    let file = open_no_follow(path)?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io("read", path))?;
    if bytes.len() as u64 > limit {
        return Err(OutError::Manifest {
            path: path.to_path_buf(),
            message: format!("larger than the {limit} bytes read at most"),
        });
    }
    Ok(bytes)
}

/// Opens the regular file `path` for reading, refusing a link (`O_NOFOLLOW`) and anything but a
/// regular file (a FIFO is opened non-blocking, so that it is refused instead of waited on).
fn open_no_follow(path: &Path) -> Result<File, OutError> {
    let mut options = OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(
        &mut options,
        libc::O_NOFOLLOW | libc::O_CLOEXEC | libc::O_NONBLOCK,
    );
    let file = options.open(path).map_err(|e| match e.raw_os_error() {
        Some(libc::ELOOP) => OutError::Symlink { path: path.to_path_buf() },
        _ => io("read", path)(e),
    })?;
    if !file.metadata().map_err(io("read", path))?.is_file() {
        return Err(OutError::NotRegular { path: path.to_path_buf() });
    }
    Ok(file)
}

fn no_follow(options: &mut OpenOptions) {
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(options, libc::O_NOFOLLOW | libc::O_CLOEXEC);
}

/// Reads the manifest of the folder `dir` (taken by name: no link on the way).
pub fn read_manifest(dir: &Path) -> Result<Manifest, OutError> {
    if !check_no_symlink(dir)? {
        return Err(io("read", dir)(std::io::ErrorKind::NotFound.into()));
    }
    let path = dir.join(MANIFEST);
    let bytes = read_bounded(&path, MAX_MANIFEST_BYTES)?;
    serde_json::from_slice(strip_bom(&bytes))
        .map_err(|e| OutError::Manifest { path, message: format!("not a faac manifest: {e}") })
}

/// Creates `root` and the missing folders above it, none through a link; returns the folders
/// created, outermost first.
fn create_all(root: &Path) -> Result<Vec<PathBuf>, OutError> {
    check_no_symlink(root)?;
    let mut created = Vec::new();
    let mut prefix = PathBuf::new();
    for c in root.components() {
        prefix.push(c);
        if matches!(c, Component::Normal(_) | Component::ParentDir) && kind(&prefix)?.is_none() {
            match std::fs::create_dir(&prefix) {
                Ok(()) => created.push(prefix.clone()),
                // Another process made it meanwhile: fine, if it is a folder (checked below).
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => return Err(io("create", &prefix)(e)),
            }
        }
    }
    // Nothing on the way became a link meanwhile.
    check_no_symlink(root)?;
    Ok(created)
}

/// A checked output folder, not created yet.
#[derive(Debug)]
pub struct Plan {
    root: PathBuf,
    writer: Writer,
    previous: Option<Manifest>,
}

/// The names `faac run` writes (trace, MCAP, metrics, figures, the sensor's bias, the replay
/// record and the configuration's copy, the report), and the manifest: a folder holding any of
/// them holds a run's results (so a `run.toml` of the user's in `--out` is refused, never
/// replaced).
pub const RUN_OUTPUTS: [&str; 11] = [
    "trace.csv",
    "trace.mcap",
    "metrics.json",
    "profile.svg",
    "profile.png",
    "force_bias.json",
    "replay.json",
    "run.toml",
    MANIFEST,
    "report.md",
    "report.html",
];

/// The names `faac replay` writes, and the manifest.
pub const REPLAY_OUTPUTS: [&str; 3] = ["replay.csv", "summary.json", MANIFEST];

/// The entries of the folder `root`, names sorted.
fn entries(root: &Path) -> Result<Vec<OsString>, OutError> {
    let mut names = Vec::new();
    for e in std::fs::read_dir(root).map_err(io("read", root))? {
        names.push(e.map_err(io("read", root))?.file_name());
    }
    names.sort();
    Ok(names)
}

/// A short list of `names` for a message.
fn listing(names: &[OsString]) -> String {
    let shown: Vec<String> = names.iter().take(4).map(|n| n.to_string_lossy().into_owned()).collect();
    let more = names.len().saturating_sub(shown.len());
    if more > 0 {
        format!("{}, and {more} more", shown.join(", "))
    } else {
        shown.join(", ")
    }
}

impl Plan {
    /// The folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Creates the folder (and its parents, none of them through a link).
    pub fn create(self) -> Result<OutDir, OutError> {
        let created = create_all(&self.root)?;
        Ok(OutDir {
            root: self.root,
            writer: self.writer,
            files: Vec::new(),
            created,
            previous: self.previous,
        })
    }
}

/// An output folder being written: every file through [`OutDir::write`] (a temporary file,
/// renamed when complete), recorded for the manifest that [`OutDir::finish`] writes.
#[derive(Debug)]
pub struct OutDir {
    root: PathBuf,
    writer: Writer,
    files: Vec<FileRecord>,
    /// Folders this value created, outermost first.
    created: Vec<PathBuf>,
    /// The manifest of the output this one replaces.
    previous: Option<Manifest>,
}

impl OutDir {
    /// Checks that `writer` may write into `root` under the rule (module doc), creating
    /// nothing; `force` lifts the rule on what the folder already holds, never the one on links.
    pub fn check(root: &Path, writer: Writer, force: bool) -> Result<Plan, OutError> {
        let exists = check_no_symlink(root)?;
        let mut plan = Plan { root: root.to_path_buf(), writer, previous: None };
        if !exists {
            return Ok(plan);
        }
        if let Some(outputs) = writer.results() {
            let mut found = Vec::new();
            for name in outputs {
                if regular_or_absent(&root.join(name))? {
                    found.push(OsString::from(name));
                }
            }
            if !found.is_empty() && !force {
                return Err(OutError::HoldsResults { path: plan.root, found: listing(&found) });
            }
            return Ok(plan);
        }
        let names: Vec<OsString> = entries(root)?.into_iter().filter(|n| n != RUNS).collect();
        if names.is_empty() {
            return Ok(plan);
        }
        let previous = match read_manifest(root) {
            Ok(m) => Some(m),
            Err(OutError::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => None,
            // With --force, a broken manifest is replaced like anything else.
            Err(_) if force => None,
            Err(e) => return Err(e),
        };
        let ours = previous.as_ref().is_some_and(|m| writer.replaces(&m.written_by));
        if !ours && !force {
            let found = match &previous {
                Some(m) => format!("its manifest says {} wrote it", m.written_by),
                None => format!("{}; no {MANIFEST}", listing(&names)),
            };
            return Err(OutError::NotOurs { path: plan.root, writer: writer.name(), found });
        }
        plan.previous = previous.filter(|_| ours);
        Ok(plan)
    }

    /// A new folder for one run of `faac run` under `base/runs/`, named by the UTC time
    /// (`20250102T030405Z`, then `…Z-2`, `…Z-3` within the same second): created with
    /// `mkdir`, which fails on an existing name, so no two runs ever share one.
    pub fn new_run(base: &Path) -> Result<OutDir, OutError> {
        Self::new_stamped(base, RUNS, Writer::Run)
    }

    /// A new folder for one replay of `faac replay` under `base/replays/`, named as
    /// [`OutDir::new_run`] names a run's.
    pub fn new_replay(base: &Path) -> Result<OutDir, OutError> {
        Self::new_stamped(base, REPLAYS, Writer::Replay)
    }

    fn new_stamped(base: &Path, sub: &str, writer: Writer) -> Result<OutDir, OutError> {
        let runs = base.join(sub);
        let mut created = create_all(&runs)?;
        let stamp = utc_stamp(std::time::SystemTime::now());
        for i in 1..=1000 {
            let name = if i == 1 { stamp.clone() } else { format!("{stamp}-{i}") };
            let root = runs.join(&name);
            match std::fs::create_dir(&root) {
                Ok(()) => {
                    created.push(root.clone());
                    return Ok(OutDir { root, writer, files: Vec::new(), created, previous: None });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(io("create", &root)(e)),
            }
        }
        Err(io("create", &runs.join(stamp))(std::io::ErrorKind::AlreadyExists.into()))
    }

    /// The folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The files written so far.
    pub fn files(&self) -> &[FileRecord] {
        &self.files
    }

    /// The full path of `rel`, its folders created (not through links), and refused if
    /// something other than a regular file holds the name.
    fn target(&mut self, rel: &str) -> Result<PathBuf, OutError> {
        let rel_path = plain(rel)?;
        let dest = self.root.join(&rel_path);
        let mut dir = self.root.clone();
        for c in rel_path.parent().into_iter().flat_map(Path::components) {
            dir.push(c);
            match kind(&dir)? {
                None => {
                    std::fs::create_dir(&dir).map_err(io("create", &dir))?;
                    self.created.push(dir.clone());
                }
                Some(t) if t.is_symlink() => return Err(OutError::Symlink { path: dir }),
                Some(t) if !t.is_dir() => return Err(OutError::NotAFolder { path: dir }),
                Some(_) => {}
            }
        }
        regular_or_absent(&dest)?;
        Ok(dest)
    }

    /// Refuses, before anything is written, a file name among `rels` that holds a link, a
    /// FIFO, a device or a folder.
    pub fn check_names(&self, rels: &[&str]) -> Result<(), OutError> {
        for rel in rels {
            regular_or_absent(&self.root.join(plain(rel)?))?;
        }
        Ok(())
    }

    /// Writes `rel` through `write`, which gets the path of a new, empty temporary file in
    /// `rel`'s folder (with `rel`'s extension, for writers that choose a format by it); the
    /// file is renamed to `rel` when `write` succeeds and deleted otherwise. Returns the full
    /// path.
    pub fn write<E: From<OutError>>(
        &mut self,
        rel: &str,
        write: impl FnOnce(&Path) -> Result<(), E>,
    ) -> Result<PathBuf, E> {
        let dest = self.target(rel)?;
        let tmp = temp_beside(&dest)?;
        write(tmp.path())?;
        let record = record_file(rel, tmp.path())?;
        commit(tmp, &dest)?;
        self.files.retain(|f| f.path != rel);
        self.files.push(record);
        Ok(dest)
    }

    /// Writes `bytes` as `rel` ([`OutDir::write`]).
    pub fn write_bytes(&mut self, rel: &str, bytes: &[u8]) -> Result<PathBuf, OutError> {
        self.write(rel, |p| {
            let mut f = OpenOptions::new().write(true).truncate(true).open(p).map_err(io("write", p))?;
            f.write_all(bytes).and_then(|()| f.sync_data()).map_err(io("write", p))
        })
    }

    /// A file streamed over time (`faac run`'s trace.csv): a temporary file beside `rel`, open
    /// for writing, that [`Streaming::commit`] renames to `rel` (and dropping deletes).
    pub fn stream(&mut self, rel: &str) -> Result<Streaming, OutError> {
        let dest = self.target(rel)?;
        let tmp = temp_beside(&dest)?;
        Ok(Streaming { rel: rel.to_string(), dest, tmp })
    }

    /// Writes the [`MANIFEST`] (the writer, the version, every file written, `details`), then
    /// removes the files the replaced output's manifest listed that this one did not write
    /// again (regular files only, inside the folder); returns the records.
    pub fn finish(mut self, details: Option<serde_json::Value>) -> Result<Vec<FileRecord>, OutError> {
        let manifest = Manifest {
            written_by: self.writer.name().into(),
            faac_version: env!("CARGO_PKG_VERSION").into(),
            files: self.files.clone(),
            details,
        };
        let text = serde_json::to_string_pretty(&manifest)
            .map_err(|e| OutError::Manifest { path: self.root.join(MANIFEST), message: e.to_string() })?;
        let dest = self.target(MANIFEST)?;
        let tmp = temp_beside(&dest)?;
        std::fs::write(tmp.path(), text).map_err(io("write", tmp.path()))?;
        commit(tmp, &dest)?;
        if let Some(old) = self.previous.take() {
            for f in old.files.iter().filter(|f| !manifest.files.iter().any(|n| n.path == f.path)) {
                let Ok(rel) = plain(&f.path) else { continue };
                let path = self.root.join(rel);
                if matches!(kind(&path), Ok(Some(t)) if t.is_file()) {
                    let _ = std::fs::remove_file(&path);
                }
            }
        }
        self.created.clear();
        Ok(manifest.files)
    }
}

impl Drop for OutDir {
    /// A folder this value created and left empty (the command failed before writing) is
    /// removed, innermost first; anything with a file in it stays.
    fn drop(&mut self) {
        if self.files.is_empty() {
            for d in self.created.iter().rev() {
                let _ = std::fs::remove_dir(d);
            }
        }
    }
}

/// A file being streamed ([`OutDir::stream`]).
#[derive(Debug)]
pub struct Streaming {
    rel: String,
    dest: PathBuf,
    tmp: tempfile::NamedTempFile,
}

impl Streaming {
    /// A second handle on the file, for a writer thread.
    pub fn file(&self) -> Result<File, OutError> {
        self.tmp.as_file().try_clone().map_err(io("write", self.tmp.path()))
    }

    /// Where the data is until [`Streaming::commit`]: read it back from here.
    pub fn path(&self) -> &Path {
        self.tmp.path()
    }

    /// Renames the file to its name and records it in `dir`; returns the full path.
    pub fn commit(self, dir: &mut OutDir) -> Result<PathBuf, OutError> {
        let record = record_file(&self.rel, self.tmp.path())?;
        commit(self.tmp, &self.dest)?;
        dir.files.retain(|f| f.path != self.rel);
        dir.files.push(record);
        Ok(self.dest)
    }
}

/// A new, empty temporary file in `dest`'s folder, named `.NAME-XXXXXX.tmp.EXT` (hidden, and
/// with `dest`'s extension), created with `O_CREAT | O_EXCL | O_NOFOLLOW`, mode 0644 less the
/// umask.
fn temp_beside(dest: &Path) -> Result<tempfile::NamedTempFile, OutError> {
    let dir = dest.parent().unwrap_or(Path::new("."));
    let stem = dest.file_stem().map_or_else(|| "out".into(), |s| s.to_string_lossy());
    let suffix =
        dest.extension().map_or_else(|| ".tmp".to_string(), |e| format!(".tmp.{}", e.to_string_lossy()));
    let prefix = format!(".{stem}-");
    tempfile::Builder::new()
        .prefix(&prefix)
        .suffix(&suffix)
        .make_in(dir, |path| {
            let mut o = OpenOptions::new();
            o.read(true).write(true).create_new(true);
            no_follow(&mut o);
            #[cfg(unix)]
            std::os::unix::fs::OpenOptionsExt::mode(&mut o, 0o644);
            o.open(path)
        })
        .map_err(io("create a temporary file in", dir))
}

/// Renames the finished temporary file over `dest` (a rename replaces the name itself, never
/// what a link there would point to).
fn commit(tmp: tempfile::NamedTempFile, dest: &Path) -> Result<(), OutError> {
    regular_or_absent(dest)?;
    tmp.as_file().sync_data().map_err(io("write", tmp.path()))?;
    tmp.persist(dest).map(drop).map_err(|e| io("rename a temporary file to", dest)(e.error))
}

/// The manifest of a folder whose files `rels` a writer wrote itself (the study's stages write
/// through their own functions): each file recorded (not through a link), then
/// [`OutDir::finish`]. `plan` is the check made before the writer started.
pub fn write_manifest(plan: Plan, rels: &[String]) -> Result<Vec<FileRecord>, OutError> {
    check_no_symlink(&plan.root)?;
    let mut dir = OutDir {
        root: plan.root,
        writer: plan.writer,
        files: Vec::new(),
        created: Vec::new(),
        previous: plan.previous,
    };
    for rel in rels {
        let path = dir.root.join(plain(rel)?);
        let record = record_file(rel, &path)?;
        dir.files.retain(|f| f.path != *rel);
        dir.files.push(record);
    }
    dir.finish(None)
}

/// Runs `work`, a writer that fills the folder `out` itself (the study, its shards and its
/// merge), under the output rule: `out` is checked before `work` starts ([`OutDir::check`]: a
/// previous output of `writer` is replaced, anything else non-empty refused unless `force`,
/// no link followed). When `work` succeeds the folder gets its manifest of the files `files`
/// names (relative to `out`); when it fails and `out` did not exist before, what it left of
/// the folder (empty folders) is removed.
pub fn guarded<T, E: From<OutError>>(
    out: &Path,
    writer: Writer,
    force: bool,
    files: impl Fn(&T) -> Vec<PathBuf>,
    work: impl FnOnce() -> Result<T, E>,
) -> Result<T, E> {
    let plan = OutDir::check(out, writer, force)?;
    let existed = out.exists();
    match work() {
        Ok(t) => {
            let rels: Vec<String> = files(&t).iter().map(|p| p.to_string_lossy().into_owned()).collect();
            write_manifest(plan, &rels)?;
            Ok(t)
        }
        Err(e) => {
            if !existed {
                remove_empty_tree(out);
            }
            Err(e)
        }
    }
}

/// Removes `root` and its subfolders if they hold no file (what a command that failed before
/// writing left of a folder it created); anything with a file in it stays.
pub fn remove_empty_tree(root: &Path) {
    if let Ok(entries) = std::fs::read_dir(root) {
        for e in entries.flatten() {
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                remove_empty_tree(&e.path());
            }
        }
    }
    let _ = std::fs::remove_dir(root);
}

/// One output file outside a results folder (`faac import -o FILE`): never one of `inputs`,
/// never through a link (in its name or its folders), an existing file replaced only with
/// `force`; written through a temporary file beside it and renamed.
pub fn write_file(path: &Path, bytes: &[u8], force: bool, inputs: &[&Path]) -> Result<(), OutError> {
    let name = path.file_name().ok_or_else(|| OutError::BadName { path: path.to_path_buf() })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !check_no_symlink(&dir)? {
        return Err(io("write", path)(std::io::ErrorKind::NotFound.into()));
    }
    let dest = dir.join(name);
    for input in inputs {
        if same_file(&dest, input) {
            return Err(OutError::IsInput { path: dest, input: input.to_path_buf() });
        }
    }
    if regular_or_absent(&dest)? && !force {
        return Err(OutError::Exists { path: dest });
    }
    let tmp = temp_beside(&dest)?;
    tmp.as_file().write_all(bytes).map_err(io("write", tmp.path()))?;
    commit(tmp, &dest)
}

/// Whether `a` and `b` name the same file (device and inode), following links as a reader
/// would.
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
    }
}

/// Refuses an output folder `out` that is one of `inputs` or lies inside one (compared by
/// their real paths, the output's nearest existing ancestor resolved).
pub fn check_not_input(out: &Path, inputs: &[PathBuf]) -> Result<(), OutError> {
    let resolved = resolve_existing(out);
    for input in inputs {
        let Ok(input_real) = input.canonicalize() else { continue };
        if resolved == input_real {
            return Err(OutError::IsInput { path: out.to_path_buf(), input: input.clone() });
        }
        if resolved.starts_with(&input_real) {
            return Err(OutError::InsideInput { path: out.to_path_buf(), input: input.clone() });
        }
    }
    Ok(())
}

/// `path` with its nearest existing ancestor canonicalised and the missing rest appended.
fn resolve_existing(path: &Path) -> PathBuf {
    let abs = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(path)
    };
    let mut missing = Vec::new();
    let mut cur = abs.as_path();
    loop {
        if let Ok(real) = cur.canonicalize() {
            return missing.iter().rev().fold(real, |p: PathBuf, c| p.join(c));
        }
        match (cur.file_name(), cur.parent()) {
            (Some(name), Some(parent)) => {
                missing.push(name.to_os_string());
                cur = parent;
            }
            _ => return abs,
        }
    }
}

/// The UTC time `t` as `YYYYMMDDTHHMMSSZ` (ISO 8601, basic format).
pub fn utc_stamp(t: std::time::SystemTime) -> String {
    let secs = t.duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let (y, m, d) = civil_from_days(days);
    format!("{y:04}{m:02}{d:02}T{:02}{:02}{:02}Z", rem / 3600, rem % 3600 / 60, rem % 60)
}

/// The proleptic Gregorian date of `days` after 1970-01-01 (H. Hinnant's `civil_from_days`).
fn civil_from_days(days: u64) -> (u64, u64, u64) {
    let z = days + 719_468;
    let era = z / 146_097;
    let doe = z % 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + u64::from(m <= 2);
    (y, m, d)
}

/// The run folders under `base/runs/`, oldest first (their names sort by time): what `faac
/// report` and `faac replay` will offer when given no folder.
pub fn runs(base: &Path) -> Result<Vec<PathBuf>, OutError> {
    let dir = base.join(RUNS);
    if !check_no_symlink(&dir)? {
        return Ok(Vec::new());
    }
    let mut found = Vec::new();
    for name in entries(&dir)? {
        let path = dir.join(&name);
        if kind(&path)?.is_some_and(|t| t.is_dir()) {
            found.push(path);
        }
    }
    Ok(found)
}

#[cfg(test)]
mod tests;
