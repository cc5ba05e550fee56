//! `faac eval --engine compiled` (and `faac surface --engine compiled`): a system through the
//! code `include_fz!` generates for it, evaluated in this process.
//!
//! The generated module (`faac_dsl::back::rust::generate_system`, the code the proc-macro
//! emits, under the fixed module name `system`) is wrapped in a shared library with an
//! `extern "C"` batch entry ([`library_source`]): `faac_engine_batch` runs a block of rows
//! through one `Engine` in order, as the reference does. The library is built once per source
//! with `rustc -C opt-level=3` (the one from `$RUSTC`, else `rustc` on the `PATH`), cached, and
//! loaded with `libloading`; rows go to it in blocks of [`crate::evaluate::CHUNK`], as `f64`
//! arrays (no text in between).
//!
//! # The cache
//! - It lives in a private per-user folder ([`cache_root`]): `$FAAC_CACHE_DIR` if set (an empty
//!   value is an error), else `$XDG_CACHE_HOME/faac` (an absolute `XDG_CACHE_HOME`), else
//!   `~/.cache/faac`. A folder this module creates is created mode 0700; an existing one is used
//!   only if it is a real folder (not a link) owned by the user and writable by nobody else
//!   ([`private_dir`]), so a world-writable folder such as `/tmp` is refused.
//! - An entry is a folder named by the SHA-256 of the library's source (`eval-<hash>`): the
//!   source `engine.rs`, the library `libengine.so` and the record `entry`, which holds the
//!   SHA-256 of the source and of the library and the library's size ([`Record`]).
//! - Before it is loaded, an entry is verified: its record must name this source's hash, and the
//!   library on disk must have the recorded size and hash. An entry that is missing, truncated
//!   or mismatched in any way is rebuilt. The library reports its ABI version, the system's
//!   shape and the hash of the generated module it was built from, checked once more after
//!   loading.
//! - Every file is written under a temporary name in the entry's folder and renamed into
//!   place, so a concurrent run never loads a half-written library.
//! - A rustc failure is reported with the path of the generated file, which is kept.
//!
//! The folder's owner and permissions keep other users out; they do not protect against the
//! user's own processes, which could as well change the `faac` binary.

#![allow(unsafe_code, reason = "loading the built library and calling its extern \"C\" entry points")]

use std::fmt::Write as _;
use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use faac_dsl::back::rust::{generate_system, Kernels, SystemCodegenOptions};
use faac_dsl::ir::System;
use sha2::{Digest as _, Sha256};

use crate::evaluate::Batch;

/// The version of the library's entry points; part of every cache key.
pub const ABI: u32 = 1;

/// The most bytes of an entry's record read back.
const MAX_RECORD_BYTES: u64 = 4096;

/// The most lines of rustc's error output shown.
const RUSTC_LINES: usize = 60;

/// Why the compiled engine could not run.
#[derive(Debug, thiserror::Error)]
pub enum CompiledError {
    /// `FAAC_CACHE_DIR` is set to nothing.
    #[error(
        "FAAC_CACHE_DIR is set but empty: set it to a folder of your own, or unset it to use ~/.cache/faac"
    )]
    EmptyCacheDir,
    /// No folder for the cache can be named.
    #[error("the compiled engine needs a cache folder: set FAAC_CACHE_DIR, XDG_CACHE_HOME or HOME")]
    NoCacheDir,
    /// The cache folder (or an entry's folder) is not private.
    #[error("{}: {why}; the compiled engine's cache must be a folder of your own that no one else can write (set FAAC_CACHE_DIR to another)", path.display())]
    NotPrivate {
        /// The folder.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// The code generator does not compile a construct of the system.
    #[error("the code generator does not compile map `{map}` yet ({message}); use --engine reference")]
    NotCompiled {
        /// The system.
        map: String,
        /// The generator's message.
        message: String,
    },
    /// rustc could not be started.
    #[error("--engine compiled needs rustc to build the generated code, and `{rustc}` cannot be started (set RUSTC to its path)")]
    NoRustc {
        /// The command tried.
        rustc: String,
        /// The cause.
        source: std::io::Error,
    },
    /// rustc refused the generated code (a bug of ours).
    #[error("rustc could not build the generated code of map `{map}` ({status}; please report this as a bug); the source is kept at {}:\n{stderr}", source_path.display())]
    Build {
        /// The system.
        map: String,
        /// How rustc ended.
        status: std::process::ExitStatus,
        /// Where the source is.
        source_path: PathBuf,
        /// What rustc said (its last lines).
        stderr: String,
    },
    /// A file of the cache could not be read or written.
    #[error("compiled engine: cannot {action} {}", path.display())]
    Io {
        /// What was done.
        action: &'static str,
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The library could not be loaded.
    #[error("compiled engine: cannot load {}: {reason}", path.display())]
    Load {
        /// The library.
        path: PathBuf,
        /// The loader's message, without the path it repeats.
        reason: String,
    },
    /// The library loaded is not the one built for this system.
    #[error("compiled engine: {} {why}; delete its folder to rebuild it", path.display())]
    Mismatch {
        /// The library.
        path: PathBuf,
        /// What differs.
        why: String,
    },
}

fn io<'a>(action: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> CompiledError + 'a {
    move |source| CompiledError::Io { action, path: path.to_path_buf(), source }
}

/// Lowercase hexadecimal.
fn hex(bytes: &[u8]) -> String {
    let mut s = String::with_capacity(bytes.len() * 2);
    for b in bytes {
        let _ = write!(s, "{b:02x}");
    }
    s
}

/// The generated module of `system` (module `system`), and the SHA-256 of its text and [`ABI`]:
/// the key the library reports.
fn module(system: &System) -> Result<(String, [u8; 32]), CompiledError> {
    let opts = SystemCodegenOptions { module_name: Some("system".to_string()), kernels: Kernels::Auto };
    let tokens = generate_system(system, &opts).to_string();
    if let Some(at) = tokens.find("compile_error !") {
        let message: String =
            tokens[at..].chars().skip_while(|&c| c != '"').skip(1).take_while(|&c| c != '"').collect();
        return Err(CompiledError::NotCompiled { map: system.name.clone(), message });
    }
    let mut h = Sha256::new();
    h.update(tokens.as_bytes());
    h.update(ABI.to_le_bytes());
    Ok((tokens, h.finalize().into()))
}

/// The shared library's source for `system` (the generated module, then the entry points) and
/// the key it reports.
pub fn library_source(system: &System) -> Result<(String, [u8; 32]), CompiledError> {
    let (tokens, key) = module(system)?;
    let source = entry_points(&tokens, &key, system.inputs.len(), system.outputs.len());
    Ok((source, key))
}

/// The library's text: the module's `tokens`, then the entry points.
fn entry_points(tokens: &str, key: &[u8; 32], n: usize, m: usize) -> String {
    let key: Vec<String> = key.iter().map(|b| b.to_string()).collect();
    format!(
        "// The compiled engine of `faac eval --engine compiled` (faac-cli's compiled.rs): the module\n\
         // faac_dsl::back::rust generates, and extern \"C\" entry points around it.\n\
         {tokens}\n\
         const N: usize = {n};\n\
         const M: usize = {m};\n\
         static KEY: [u8; 32] = [{key}];\n\
         #[no_mangle]\n\
         pub extern \"C\" fn faac_engine_abi() -> u32 {{ {ABI} }}\n\
         #[no_mangle]\n\
         pub extern \"C\" fn faac_engine_key() -> *const u8 {{ KEY.as_ptr() }}\n\
         #[no_mangle]\n\
         pub extern \"C\" fn faac_engine_inputs() -> usize {{ N }}\n\
         #[no_mangle]\n\
         pub extern \"C\" fn faac_engine_outputs() -> usize {{ M }}\n\
         #[no_mangle]\n\
         pub extern \"C\" fn faac_engine_new() -> *mut system::Engine {{\n\
         ::std::boxed::Box::into_raw(::std::boxed::Box::new(system::Engine::new()))\n\
         }}\n\
         /// # Safety\n\
         /// `e` is null or came from `faac_engine_new` and is not used after.\n\
         #[no_mangle]\n\
         pub unsafe extern \"C\" fn faac_engine_free(e: *mut system::Engine) {{\n\
         if !e.is_null() {{ drop(::std::boxed::Box::from_raw(e)); }}\n\
         }}\n\
         /// Runs `rows` rows through the engine: `x` holds rows × N inputs, `y` receives rows × M\n\
         /// outputs. 0: done; 1: a null pointer or a size that overflows; 2: a panic (none is known).\n\
         /// # Safety\n\
         /// `e` came from `faac_engine_new`; `x` and `y` point to rows × N and rows × M doubles.\n\
         #[no_mangle]\n\
         pub unsafe extern \"C\" fn faac_engine_batch(e: *mut system::Engine, x: *const f64, y: *mut f64, rows: usize) -> i32 {{\n\
         let (Some(nx), Some(ny)) = (rows.checked_mul(N), rows.checked_mul(M)) else {{ return 1 }};\n\
         if e.is_null() || x.is_null() || y.is_null() {{ return 1; }}\n\
         let e = &mut *e;\n\
         let x = ::std::slice::from_raw_parts(x, nx);\n\
         let y = ::std::slice::from_raw_parts_mut(y, ny);\n\
         let run = ::std::panic::catch_unwind(::std::panic::AssertUnwindSafe(|| {{\n\
         for r in 0..rows {{\n\
         let mut a = [0.0f64; N];\n\
         a.copy_from_slice(&x[r * N..r * N + N]);\n\
         y[r * M..r * M + M].copy_from_slice(&e.process(a));\n\
         }}\n\
         }}));\n\
         if run.is_ok() {{ 0 }} else {{ 2 }}\n\
         }}\n",
        key = key.join(", "),
    )
}

/// The cache's root folder, as the environment names it (not yet checked or created).
pub fn cache_root() -> Result<PathBuf, CompiledError> {
    if let Some(dir) = std::env::var_os("FAAC_CACHE_DIR") {
        if dir.is_empty() {
            return Err(CompiledError::EmptyCacheDir);
        }
        return Ok(PathBuf::from(dir));
    }
    // The XDG base directory specification: a relative XDG_CACHE_HOME is to be ignored.
    if let Some(xdg) = std::env::var_os("XDG_CACHE_HOME").map(PathBuf::from).filter(|p| p.is_absolute()) {
        return Ok(xdg.join("faac"));
    }
    match std::env::var_os("HOME").filter(|h| !h.is_empty()) {
        Some(home) => Ok(PathBuf::from(home).join(".cache").join("faac")),
        None => Err(CompiledError::NoCacheDir),
    }
}

/// Makes sure `dir` is a private folder: created (with its missing parents) mode 0700, or, if
/// it exists, a real folder owned by the user that neither its group nor others can write.
pub fn private_dir(dir: &Path) -> Result<(), CompiledError> {
    let not_private = |why: String| CompiledError::NotPrivate { path: dir.to_path_buf(), why };
    match std::fs::symlink_metadata(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let mut b = std::fs::DirBuilder::new();
            b.recursive(true);
            #[cfg(unix)]
            std::os::unix::fs::DirBuilderExt::mode(&mut b, 0o700);
            b.create(dir).map_err(io("create", dir))?;
            // Checked again: a folder someone else made in between is not ours.
            private_dir_exists(dir, &std::fs::symlink_metadata(dir).map_err(io("inspect", dir))?)
                .map_err(not_private)
        }
        Err(e) => Err(io("inspect", dir)(e)),
        Ok(meta) => private_dir_exists(dir, &meta).map_err(not_private),
    }
}

/// The checks of an existing folder: what is wrong with it, if anything.
fn private_dir_exists(_dir: &Path, meta: &std::fs::Metadata) -> Result<(), String> {
    if meta.file_type().is_symlink() {
        return Err("is a symbolic link".into());
    }
    if !meta.is_dir() {
        return Err("is not a folder".into());
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        // SAFETY: geteuid has no preconditions and cannot fail.
        let me = unsafe { libc::geteuid() };
        if meta.uid() != me {
            return Err(format!("belongs to user {}, not to you (user {me})", meta.uid()));
        }
        if meta.mode() & 0o022 != 0 {
            return Err(format!("can be written by others (mode {:o})", meta.mode() & 0o7777));
        }
    }
    Ok(())
}

/// What an entry's `entry` file records.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Record {
    /// SHA-256 of `engine.rs`.
    pub source_sha256: String,
    /// SHA-256 of `libengine.so`.
    pub artifact_sha256: String,
    /// Size of `libengine.so` in bytes.
    pub artifact_bytes: u64,
}

impl Record {
    const HEAD: &'static str = "faac compiled-engine cache entry";

    /// The record as text.
    fn write(&self) -> String {
        format!(
            "{} v{ABI}\nsource_sha256 {}\nartifact_sha256 {}\nartifact_bytes {}\n",
            Record::HEAD,
            self.source_sha256,
            self.artifact_sha256,
            self.artifact_bytes
        )
    }

    /// Reads a record back; `None` if it is not one of this version.
    fn parse(text: &str) -> Option<Record> {
        let mut lines = text.lines();
        if lines.next()? != format!("{} v{ABI}", Record::HEAD) {
            return None;
        }
        let mut field = |key: &str| lines.next()?.strip_prefix(key)?.strip_prefix(' ').map(str::to_string);
        let source_sha256 = field("source_sha256")?;
        let artifact_sha256 = field("artifact_sha256")?;
        let artifact_bytes = field("artifact_bytes")?.parse().ok()?;
        Some(Record { source_sha256, artifact_sha256, artifact_bytes })
    }
}

/// The files of one cache entry.
#[derive(Debug, Clone)]
pub struct Entry {
    /// The entry's folder.
    pub dir: PathBuf,
    /// The generated source.
    pub source: PathBuf,
    /// The shared library.
    pub library: PathBuf,
    /// The record.
    pub record: PathBuf,
}

impl Entry {
    fn new(root: &Path, source_hash: &str) -> Entry {
        let dir = root.join(format!("eval-{}", &source_hash[..32]));
        let lib = format!("{}engine{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX);
        Entry { source: dir.join("engine.rs"), library: dir.join(lib), record: dir.join("entry"), dir }
    }
}

/// SHA-256 and size of the file at `path` (not followed if it is a link: an error).
fn file_hash(path: &Path) -> std::io::Result<(String, u64)> {
    let meta = std::fs::symlink_metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::other("not a regular file"));
    }
    let mut f = std::fs::File::open(path)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut n = 0u64;
    loop {
        let k = f.read(&mut buf)?;
        if k == 0 {
            break;
        }
        h.update(&buf[..k]);
        n += k as u64;
    }
    Ok((hex(&h.finalize()), n))
}

/// Whether `entry` holds a library built from a source with hash `source_hash`, whole.
fn verified(entry: &Entry, source_hash: &str) -> bool {
    let Ok(f) = std::fs::File::open(&entry.record) else { return false };
    let mut text = String::new();
    if f.take(MAX_RECORD_BYTES).read_to_string(&mut text).is_err() {
        return false;
    }
    let Some(record) = Record::parse(&text) else { return false };
    if record.source_sha256 != source_hash {
        return false;
    }
    matches!(file_hash(&entry.library), Ok((h, n)) if h == record.artifact_sha256 && n == record.artifact_bytes)
}

/// Writes `bytes` to `path` through a temporary file beside it, renamed into place.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CompiledError> {
    let tmp = temp_name(path);
    std::fs::write(&tmp, bytes).map_err(io("write", &tmp))?;
    std::fs::rename(&tmp, path).map_err(io("rename into place", path))
}

/// A temporary name beside `path`, unique to this process.
fn temp_name(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// The rustc to run.
fn rustc() -> String {
    std::env::var("RUSTC").ok().filter(|r| !r.is_empty()).unwrap_or_else(|| "rustc".to_string())
}

/// Builds the library of `entry` from `source` (whose hash is `source_hash`) and records it.
fn build(entry: &Entry, map: &str, source: &str, source_hash: &str) -> Result<(), CompiledError> {
    private_dir(&entry.dir)?;
    write_atomic(&entry.source, source.as_bytes())?;
    let partial = temp_name(&entry.library);
    let rustc = rustc();
    let out = Command::new(&rustc)
        .args(["--edition", "2021", "--crate-type", "cdylib", "--crate-name", "faac_engine"])
        .args(["-C", "opt-level=3", "-C", "codegen-units=1", "-C", "debuginfo=0", "--cap-lints", "allow"])
        .arg("-o")
        .arg(&partial)
        .arg(&entry.source)
        .output()
        .map_err(|source| CompiledError::NoRustc { rustc: rustc.clone(), source })?;
    if !out.status.success() {
        let _ = std::fs::remove_file(&partial);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let lines: Vec<&str> = stderr.lines().collect();
        let shown = lines[lines.len().saturating_sub(RUSTC_LINES)..].join("\n");
        return Err(CompiledError::Build {
            map: map.to_string(),
            status: out.status,
            source_path: entry.source.clone(),
            stderr: shown,
        });
    }
    let (artifact_sha256, artifact_bytes) = file_hash(&partial).map_err(io("read", &partial))?;
    std::fs::rename(&partial, &entry.library).map_err(io("rename into place", &entry.library))?;
    let record = Record { source_sha256: source_hash.to_string(), artifact_sha256, artifact_bytes };
    write_atomic(&entry.record, record.write().as_bytes())
}

/// A library found in the cache (or just built into it).
#[derive(Debug, Clone)]
pub struct Cached {
    /// Its entry.
    pub entry: Entry,
    /// The key it must report.
    pub key: [u8; 32],
    /// Whether it was built now (it was missing, truncated or mismatched).
    pub built: bool,
}

/// The library for `system` in the cache under `root`: verified, or built (again) first.
pub fn cached_library(system: &System, root: &Path) -> Result<Cached, CompiledError> {
    let (source, key) = library_source(system)?;
    let source_hash = hex(&Sha256::digest(source.as_bytes()));
    private_dir(root)?;
    let entry = Entry::new(root, &source_hash);
    if std::fs::symlink_metadata(&entry.dir).is_ok() {
        private_dir(&entry.dir)?;
    }
    let built = !verified(&entry, &source_hash);
    if built {
        build(&entry, &system.name, &source, &source_hash)?;
        if !verified(&entry, &source_hash) {
            return Err(CompiledError::Mismatch {
                path: entry.library.clone(),
                why: "does not match its record right after it was built".into(),
            });
        }
    }
    Ok(Cached { entry, key, built })
}

type BatchFn = unsafe extern "C" fn(*mut std::ffi::c_void, *const f64, *mut f64, usize) -> i32;
type FreeFn = unsafe extern "C" fn(*mut std::ffi::c_void);

/// A loaded library and one engine of it: a [`Batch`] for `faac eval`.
pub struct Compiled {
    engine: *mut std::ffi::c_void,
    batch: BatchFn,
    free: FreeFn,
    path: PathBuf,
    // Last: the library is unloaded after the engine is freed.
    _library: libloading::Library,
}

impl Compiled {
    /// Loads the library `cached` holds for `system`, with a fresh engine.
    pub fn new(system: &System, cached: &Cached) -> Result<Compiled, CompiledError> {
        Compiled::load(&cached.entry.library, cached.key, system.inputs.len(), system.outputs.len())
    }

    /// Loads the library at `path` and checks that it reports ABI [`ABI`], the module `key`, `n`
    /// inputs and `m` outputs.
    fn load(path: &Path, key: [u8; 32], n: usize, m: usize) -> Result<Compiled, CompiledError> {
        let mismatch = |why: String| CompiledError::Mismatch { path: path.to_path_buf(), why };
        let load = |e: libloading::Error| {
            let text = std::error::Error::source(&e).map_or_else(|| e.to_string(), ToString::to_string);
            let shown = path.display().to_string();
            let reason = text.strip_prefix(&format!("{shown}: ")).map_or(text.clone(), str::to_owned);
            CompiledError::Load { path: path.to_path_buf(), reason }
        };
        // SAFETY: the library is one this module built from generated code and verified against
        // its record; its initialisers are Rust's own (no user code runs on load).
        let library = unsafe { libloading::Library::new(path) }.map_err(load)?;
        // SAFETY: each symbol is looked up with the signature `library_source` gives it; the
        // ABI version is checked first, so that a library of another version is not called
        // beyond `faac_engine_abi`, whose signature every version keeps.
        unsafe {
            let abi = *library.get::<extern "C" fn() -> u32>(b"faac_engine_abi").map_err(load)?;
            if abi() != ABI {
                return Err(mismatch(format!("has entry points of version {}, not {ABI}", abi())));
            }
            let got_key = *library.get::<extern "C" fn() -> *const u8>(b"faac_engine_key").map_err(load)?;
            let got = std::slice::from_raw_parts(got_key(), 32);
            if got != key {
                return Err(mismatch("was built from another system".into()));
            }
            let inputs = *library.get::<extern "C" fn() -> usize>(b"faac_engine_inputs").map_err(load)?;
            let outputs = *library.get::<extern "C" fn() -> usize>(b"faac_engine_outputs").map_err(load)?;
            if (inputs(), outputs()) != (n, m) {
                return Err(mismatch(format!(
                    "has {} inputs and {} outputs, not {n} and {m}",
                    inputs(),
                    outputs()
                )));
            }
            let new =
                *library.get::<extern "C" fn() -> *mut std::ffi::c_void>(b"faac_engine_new").map_err(load)?;
            let batch = *library.get::<BatchFn>(b"faac_engine_batch").map_err(load)?;
            let free = *library.get::<FreeFn>(b"faac_engine_free").map_err(load)?;
            let engine = new();
            Ok(Compiled { engine, batch, free, path: path.to_path_buf(), _library: library })
        }
    }

    /// The library loaded.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Batch for Compiled {
    fn process(&mut self, inputs: &[f64], outputs: &mut [f64], rows: usize) -> Result<(), String> {
        // The sizes are the caller's promise to the library: checked here, where they are known.
        let n = inputs.len().checked_div(rows).unwrap_or(0);
        let m = outputs.len().checked_div(rows).unwrap_or(0);
        if rows != 0 && (inputs.len() != rows * n || outputs.len() != rows * m) {
            return Err(format!(
                "compiled engine: {rows} rows do not fit {} inputs and {} outputs",
                inputs.len(),
                outputs.len()
            ));
        }
        // SAFETY: `engine` came from the library's `faac_engine_new` and is used by this one
        // owner; `inputs` and `outputs` hold `rows` rows of the library's N inputs and M
        // outputs (the shape was checked at load, the slices' lengths are `rows × N`, `rows × M`
        // by the caller's layout, and their exact division by `rows` above).
        let status = unsafe { (self.batch)(self.engine, inputs.as_ptr(), outputs.as_mut_ptr(), rows) };
        match status {
            0 => Ok(()),
            s => Err(format!(
                "compiled engine {}: the batch entry failed with status {s}",
                self.path.display()
            )),
        }
    }
}

impl Drop for Compiled {
    fn drop(&mut self) {
        // SAFETY: `engine` came from this library's `faac_engine_new` and is freed once, before
        // the library is unloaded (field order).
        unsafe { (self.free)(self.engine) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_reads_back_and_refuses_other_text() {
        let r = Record { source_sha256: "ab".into(), artifact_sha256: "cd".into(), artifact_bytes: 7 };
        assert_eq!(Record::parse(&r.write()), Some(r.clone()));
        assert_eq!(Record::parse(""), None);
        assert_eq!(Record::parse(&r.write().replace("v1", "v0")), None);
        assert_eq!(Record::parse(&r.write().replace(" 7", " x")), None);
    }

    #[cfg(unix)]
    #[test]
    fn a_folder_others_can_write_or_a_link_is_refused() {
        use std::os::unix::fs::PermissionsExt as _;
        let base = std::env::temp_dir().join(format!("faac-cache-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        let fresh = base.join("a/b/faac");
        private_dir(&fresh).unwrap();
        let mode = std::fs::metadata(&fresh).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o700);
        let open = base.join("open");
        std::fs::create_dir(&open).unwrap();
        std::fs::set_permissions(&open, std::fs::Permissions::from_mode(0o777)).unwrap();
        let e = private_dir(&open).unwrap_err().to_string();
        assert!(e.contains("can be written by others (mode 777)"), "{e}");
        let link = base.join("link");
        std::os::unix::fs::symlink(&fresh, &link).unwrap();
        assert!(private_dir(&link).unwrap_err().to_string().contains("is a symbolic link"));
        let e = private_dir(Path::new("/tmp")).unwrap_err().to_string();
        assert!(e.contains("/tmp:"), "{e}");
        std::fs::remove_dir_all(&base).unwrap();
    }
}
