//! `faac eval --engine compiled`: a system through the code `include_fz!` generates for it.
//!
//! The generated module (`faac_dsl::back::rust::generate_system`, the code the proc-macro
//! emits) is wrapped in a small program that reads rows of inputs on stdin and writes the
//! outputs of `Engine::process` on stdout, one line per row, every number in the shortest form
//! that reads back exactly. The program is built once with `rustc -C opt-level=3` (the one from
//! `$RUSTC`, else `rustc` on the `PATH`) into a cache folder named by a hash of its source
//! (`$FAAC_CACHE_DIR`, else the system's temporary folder under `faac-eval/`), and reused while
//! the source is the same. Rows go through one engine in order, as with the reference.

use std::hash::{Hash as _, Hasher as _};
use std::io::{BufRead as _, BufReader, Write as _};
use std::path::PathBuf;
use std::process::{Command, Stdio};

use faac_dsl::back::rust::{generate_system, system_module_name, SystemCodegenOptions};
use faac_dsl::ir::System;

use crate::evaluate::{self, Check};
use crate::table::{format_number, parse_number, Table};

/// Why the compiled engine could not run.
#[derive(Debug, thiserror::Error)]
pub enum CompiledError {
    /// rustc could not be started.
    #[error("--engine compiled needs rustc to build the generated code, and `{rustc}` cannot be started (set RUSTC to its path)")]
    NoRustc {
        /// The command tried.
        rustc: String,
        /// The cause.
        source: std::io::Error,
    },
    /// rustc refused the generated code (a bug of ours).
    #[error("rustc could not build the generated code (please report this as a bug), source kept at {source_path}:\n{stderr}")]
    Build {
        /// Where the source is.
        source_path: String,
        /// What rustc said.
        stderr: String,
    },
    /// The cache folder, the program or its pipes failed: the file and what was done with it
    /// (its cause is printed once, by the error chain).
    #[error("compiled engine: cannot {action} {}", path.display())]
    Io {
        /// `create`, `write`, `rename`, `run`, `talk to`.
        action: &'static str,
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The program answered something unexpected.
    #[error("compiled engine: {0}")]
    Protocol(String),
    /// The table does not fit the system.
    #[error(transparent)]
    Eval(#[from] evaluate::EvalError),
}

/// The wrapper program's source for `system`.
pub fn program_source(system: &System) -> String {
    let opts = SystemCodegenOptions::default();
    let module = system_module_name(system, &opts);
    let tokens = generate_system(system, &opts);
    let (n, m) = (system.inputs.len(), system.outputs.len());
    format!(
        "{tokens}\n\
         fn main() {{\n\
         use std::io::{{BufRead, Write}};\n\
         let mut engine = {module}::Engine::new();\n\
         let stdin = std::io::stdin();\n\
         let mut out = std::io::stdout().lock();\n\
         for line in stdin.lock().lines() {{\n\
         let line = line.expect(\"stdin\");\n\
         let mut x = [0.0f64; {n}];\n\
         for (v, t) in x.iter_mut().zip(line.split_whitespace()) {{ *v = t.parse().expect(\"number\"); }}\n\
         let y: [f64; {m}] = engine.process(x);\n\
         let cells: Vec<String> = y.iter().map(|v| if v.is_nan() {{ \"nan\".to_string() }} else {{ format!(\"{{}}\", v) }}).collect();\n\
         writeln!(out, \"{{}}\", cells.join(\" \")).expect(\"stdout\");\n\
         out.flush().expect(\"stdout\");\n\
         }}\n\
         }}\n"
    )
}

/// Builds (or finds in the cache) the wrapper program for `system`; returns its path.
pub fn build(system: &System) -> Result<PathBuf, CompiledError> {
    let source = program_source(system);
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".to_string());
    let mut h = std::collections::hash_map::DefaultHasher::new();
    source.hash(&mut h);
    rustc.hash(&mut h);
    let base = std::env::var_os("FAAC_CACHE_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("faac-eval"));
    let dir = base.join(format!("{:016x}", h.finish()));
    let exe = dir.join(if cfg!(windows) { "engine.exe" } else { "engine" });
    if exe.exists() {
        return Ok(exe);
    }
    std::fs::create_dir_all(&dir).map_err(io("create", &dir))?;
    let src = dir.join("engine.rs");
    std::fs::write(&src, &source).map_err(io("write", &src))?;
    let partial = dir.join(format!("engine.{}.part", std::process::id()));
    let out = Command::new(&rustc)
        .args(["--edition", "2021", "-C", "opt-level=3", "--crate-type", "bin", "-o"])
        .arg(&partial)
        .arg(&src)
        .output()
        .map_err(|source| CompiledError::NoRustc { rustc: rustc.clone(), source })?;
    if !out.status.success() {
        return Err(CompiledError::Build {
            source_path: src.display().to_string(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        });
    }
    // Renamed into place, so that a concurrent run never starts a half-written program.
    std::fs::rename(&partial, &exe).map_err(io("rename the built program to", &exe))?;
    Ok(exe)
}

fn io<'a>(
    action: &'static str,
    path: &'a std::path::Path,
) -> impl FnOnce(std::io::Error) -> CompiledError + 'a {
    move |source| CompiledError::Io { action, path: path.to_path_buf(), source }
}

/// `faac eval --engine compiled`: every row of `table` through the compiled engine.
pub fn evaluate(
    system: &System,
    table: &mut Table,
    tolerance: Option<f64>,
) -> Result<Option<Check>, CompiledError> {
    let exe = build(system)?;
    let mut child =
        Command::new(&exe).stdin(Stdio::piped()).stdout(Stdio::piped()).spawn().map_err(io("run", &exe))?;
    let mut stdin = child.stdin.take().ok_or_else(|| CompiledError::Protocol("no stdin".into()))?;
    let mut stdout =
        BufReader::new(child.stdout.take().ok_or_else(|| CompiledError::Protocol("no stdout".into()))?);
    let m = system.outputs.len();
    let mut failure: Option<CompiledError> = None;
    let mut line = String::new();
    let result = evaluate::evaluate(system, table, tolerance, |x| {
        if failure.is_some() {
            return vec![f64::NAN; m];
        }
        let row: Vec<String> = x.iter().map(|&v| format_number(v)).collect();
        line.clear();
        let answer = writeln!(stdin, "{}", row.join(" "))
            .and_then(|()| stdin.flush())
            .and_then(|()| stdout.read_line(&mut line));
        let parsed: Option<Vec<f64>> = line.split_whitespace().map(parse_number).collect();
        match (answer, parsed) {
            (Ok(_), Some(y)) if y.len() == m => y,
            (Err(e), _) => {
                failure = Some(io("talk to", &exe)(e));
                vec![f64::NAN; m]
            }
            _ => {
                failure = Some(CompiledError::Protocol(format!("unexpected answer `{}`", line.trim())));
                vec![f64::NAN; m]
            }
        }
    });
    drop(stdin);
    let _ = child.wait();
    match failure {
        Some(e) => Err(e),
        None => Ok(result?),
    }
}
