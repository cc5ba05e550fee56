//! `faac emit --c-lib DIR FILE...`: fuzzy systems as a C library, built from the generated Rust.
//!
//! Every system of the files (each map of a `.fz` file, the engine of an FLL or FIS file) is
//! compiled by the one code generator (`faac_dsl::back::rust::generate_system`, as
//! `include_fz!` and `faac eval --engine compiled` do) into its module; this module writes a small
//! crate around them: `Cargo.toml` (a `staticlib` and a `cdylib`, no dependencies), `src/lib.rs`
//! (the generated modules, then one `extern "C"` wrapper per function below) and
//! `include/NAME.h`, the matching declarations. There is no second code generator: the wrappers
//! only move arrays in and out of each module's documented items (`Engine`, `INPUTS`,
//! `OUTPUTS`, `Engine::new`, `process`, `restart`).
//!
//! For a library `lib` and a system module `sys` with N inputs and M outputs, the C API is:
//!
//! | function | what |
//! |---|---|
//! | `int32_t lib_sys_eval(const double inputs[N], double outputs[M])` | one evaluation by a fresh engine |
//! | `int32_t lib_sys_new(lib_sys_engine **engine)` | an engine (state: each output's value and previous value) |
//! | `int32_t lib_sys_process(lib_sys_engine *engine, const double inputs[N], double outputs[M])` | one evaluation in sequence |
//! | `int32_t lib_sys_restart(lib_sys_engine *engine)` | fuzzylite's `restart()` |
//! | `int32_t lib_sys_free(lib_sys_engine *engine)` | frees it (null allowed) |
//! | `const char *lib_status_message(int32_t status)` | the message of a code |
//!
//! The codes are those of `faac.h` (0 ok, 1 null pointer, 9 panic); no Rust panic crosses the
//! boundary. The header and the Rust wrappers are written from one description of each function
//! ([`Function`]), so they cannot disagree.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use faac_dsl::back::rust::{generate_system, system_module_name, SystemCodegenOptions};
use faac_dsl::ir::System;

/// Why a C library cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum CLibError {
    /// The library name is not usable as a C identifier and a Cargo package name.
    #[error("`{0}` cannot name a C library: use lowercase ASCII letters, digits and `_`, starting with a letter, at most 64 characters, not a Rust keyword (name it with --name)")]
    BadName(String),
    /// Two systems would get the same C names.
    #[error("two systems would have the same C names `{lib}_{module}_*`: {first} and {second}; emit them into two libraries")]
    Duplicate {
        /// Library name.
        lib: String,
        /// The module name they share (case-insensitively).
        module: String,
        /// Where the first comes from.
        first: String,
        /// Where the second comes from.
        second: String,
    },
    /// The code generator does not compile a construct of this system yet.
    #[error(
        "system `{system}` (from {file}) uses a construct the code generator does not compile yet: {message}"
    )]
    NotCompiled {
        /// System name.
        system: String,
        /// Its file.
        file: String,
        /// The generator's message.
        message: String,
    },
    /// The generated source does not parse (a bug of ours).
    #[error("the generated library does not parse (please report this as a bug): {0}")]
    Parse(String),
    /// The output folder is refused.
    #[error("{path}: {why}; choose a folder that does not exist yet or is empty")]
    Refused {
        /// The folder or file.
        path: String,
        /// Why.
        why: &'static str,
    },
    /// Writing failed.
    #[error("cannot write {path}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

/// A system to put in the library, with the file it comes from (for messages and comments).
#[derive(Debug, Clone)]
pub struct Source {
    /// The file, as the user named it.
    pub file: String,
    /// The system.
    pub system: System,
}

/// The files of the crate, relative to its folder, and their text.
#[derive(Debug, Clone, PartialEq)]
pub struct Crate {
    /// The library's name (`libNAME.a`, `NAME.h`, the prefix of every C name).
    pub name: String,
    /// `(relative path, text)`, in writing order.
    pub files: Vec<(PathBuf, String)>,
}

const RUST_KEYWORDS: &[&str] = &[
    "as",
    "async",
    "await",
    "break",
    "const",
    "continue",
    "crate",
    "dyn",
    "else",
    "enum",
    "extern",
    "false",
    "fn",
    "for",
    "if",
    "impl",
    "in",
    "let",
    "loop",
    "match",
    "mod",
    "move",
    "mut",
    "pub",
    "ref",
    "return",
    "self",
    "static",
    "struct",
    "super",
    "trait",
    "true",
    "type",
    "unsafe",
    "use",
    "where",
    "while",
    "abstract",
    "become",
    "box",
    "do",
    "final",
    "gen",
    "macro",
    "override",
    "priv",
    "try",
    "typeof",
    "unsized",
    "virtual",
    "yield",
    "core",
    "std",
    "alloc",
    "test",
    "proc_macro",
];

/// Checks a library name: `[a-z][a-z0-9_]*`, at most 64 bytes, not a keyword or a standard crate.
pub fn check_name(name: &str) -> Result<(), CLibError> {
    let ok = name.len() <= 64
        && name.starts_with(|c: char| c.is_ascii_lowercase())
        && name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && !RUST_KEYWORDS.contains(&name);
    if ok {
        Ok(())
    } else {
        Err(CLibError::BadName(name.to_owned()))
    }
}

/// The library name a folder implies: its last component.
pub fn name_of_dir(dir: &Path) -> Result<String, CLibError> {
    let name = dir.file_name().and_then(|n| n.to_str()).unwrap_or("").to_owned();
    check_name(&name)?;
    Ok(name)
}

/// One system's generated module and C names.
struct Part<'a> {
    source: &'a Source,
    module: String,
    tokens: String,
}

/// The crate for `sources` under the library name `name`.
pub fn generate(name: &str, sources: &[Source], faac_version: &str) -> Result<Crate, CLibError> {
    check_name(name)?;
    let mut parts: Vec<Part> = Vec::new();
    for s in sources {
        let opts = SystemCodegenOptions::default();
        let module = system_module_name(&s.system, &opts);
        if let Some(p) = parts.iter().find(|p| p.module.eq_ignore_ascii_case(&module)) {
            return Err(CLibError::Duplicate {
                lib: name.to_owned(),
                module,
                first: format!("`{}` of {}", p.source.system.name, p.source.file),
                second: format!("`{}` of {}", s.system.name, s.file),
            });
        }
        let tokens = generate_system(&s.system, &opts).to_string();
        if let Some(message) = compile_error_message(&tokens) {
            return Err(CLibError::NotCompiled {
                system: s.system.name.clone(),
                file: s.file.clone(),
                message,
            });
        }
        parts.push(Part { source: s, module, tokens });
    }
    let files: Vec<String> = sources.iter().map(|s| s.file.clone()).collect();
    let from = files.join(", ");
    let lib_rs = rust_source(name, &parts, &from)?;
    let header = header(name, &parts, &from, faac_version);
    Ok(Crate {
        name: name.to_owned(),
        files: vec![
            (PathBuf::from("Cargo.toml"), cargo_toml(name, &from)),
            (PathBuf::from(".gitignore"), "/target\n".to_owned()),
            (PathBuf::from("src/lib.rs"), lib_rs),
            (PathBuf::from(format!("include/{name}.h")), header),
            (PathBuf::from("README.md"), readme(name, &parts, &from)),
        ],
    })
}

/// The message of the first `compile_error!` in generated tokens, if any.
fn compile_error_message(tokens: &str) -> Option<String> {
    let at = tokens.find("compile_error !")?;
    let rest = &tokens[at..];
    let start = rest.find('"')? + 1;
    let end = rest[start..].find("\")")? + start;
    Some(rest[start..end].replace("\\\"", "\"").replace("\\\\", "\\"))
}

fn cargo_toml(name: &str, from: &str) -> String {
    format!(
        "# Generated by `faac emit --c-lib` from {from}.\n\
         # Build: cargo build --release (target/release/lib{name}.a and lib{name}.so, include/{name}.h).\n\
         [package]\n\
         name = \"{name}\"\n\
         version = \"0.1.0\"\n\
         edition = \"2021\"\n\
         rust-version = \"1.88\"\n\
         publish = false\n\n\
         [lib]\n\
         crate-type = [\"staticlib\", \"cdylib\"]\n\n\
         # A crate of its own, even inside another workspace's folder.\n\
         [workspace]\n"
    )
}

/// Text safe inside a C block comment and on one line.
fn comment(text: &str) -> String {
    text.replace("*/", "* /").replace(['\n', '\r'], " ")
}

/// `1 input`, `2 inputs`.
fn count(n: usize, what: &str) -> String {
    format!("{n} {what}{}", if n == 1 { "" } else { "s" })
}

/// A range for a comment: `[lo, hi]`.
fn range(lo: f64, hi: f64) -> String {
    format!("[{lo}, {hi}]")
}

/// The one description of a C function: its header prototype and its Rust wrapper come from it.
pub struct Function {
    /// C name.
    pub name: String,
    /// Doc comment (one paragraph).
    pub doc: String,
    /// `(C type, Rust type, parameter name)`; an array parameter's C type ends in `[N]` after
    /// the name (written `double NAME[N]`).
    pub params: Vec<(String, String, String)>,
    /// The wrapper's body: returns `Result<(), i32>` (the error code).
    pub body: String,
}

impl Function {
    /// `int32_t name(params);` with its comment.
    fn prototype(&self) -> String {
        let params: Vec<String> = self
            .params
            .iter()
            .map(|(c, _, n)| match c.split_once('[') {
                Some((ty, len)) => format!("{ty} {n}[{len}"),
                None if c.ends_with('*') => format!("{c}{n}"),
                None => format!("{c} {n}"),
            })
            .collect();
        let params = if params.is_empty() { "void".to_owned() } else { params.join(", ") };
        format!("/* {} */\nint32_t {}({params});\n", comment(&self.doc), self.name)
    }

    /// The `#[no_mangle] pub unsafe extern "C" fn` wrapper.
    fn wrapper(&self) -> String {
        let params: Vec<String> = self.params.iter().map(|(_, r, n)| format!("{n}: {r}")).collect();
        let body: String = self.body.lines().map(|l| format!("        {l}\n")).collect();
        format!(
            "\n#[doc = {doc:?}]\n\
             ///\n\
             /// # Safety\n\
             /// Each pointer is null or points to what the header says: an engine from `_new` not\n\
             /// yet freed and used by one thread at a time, arrays of the stated length.\n\
             #[no_mangle]\n\
             pub unsafe extern \"C\" fn {name}({params}) -> i32 {{\n    \
             guard(|| {{\n{body}    }})\n\
             }}\n",
            doc = self.doc,
            name = self.name,
            params = params.join(", "),
        )
    }
}

/// The five functions of one system.
fn functions(lib: &str, p: &Part) -> Vec<Function> {
    let (m, sys) = (&p.module, &p.source.system);
    let (n, k) = (sys.inputs.len(), sys.outputs.len());
    let prefix = format!("{lib}_{m}");
    let engine_param = || (format!("{prefix}_engine *"), format!("*mut Engine_{m}"), "engine".to_owned());
    let inputs = || (format!("const double[{n}]"), "*const f64".to_owned(), "inputs".to_owned());
    let outputs = || (format!("double[{k}]"), "*mut f64".to_owned(), "outputs".to_owned());
    let f = |name: &str, doc: String, params, body: &str| Function {
        name: format!("{prefix}_{name}"),
        doc,
        params,
        body: body.replace("{m}", m).replace("{n}", &n.to_string()).replace("{k}", &k.to_string()),
    };
    let name = comment(&sys.name);
    vec![
        f(
            "eval",
            format!(
                "One evaluation of `{name}` by a fresh engine: {} in, {} out.",
                count(n, "input"),
                count(k, "output")
            ),
            vec![inputs(), outputs()],
            EVAL,
        ),
        f(
            "new",
            format!("Creates an engine of `{name}` (every value NaN, as after a restart) and writes it to *engine."),
            vec![(format!("{prefix}_engine **"), format!("*mut *mut Engine_{m}"), "engine".to_owned())],
            NEW,
        ),
        f(
            "process",
            "One evaluation in sequence: the engine keeps each output's value and previous value \
             (for lock-previous and formulas that read outputs)."
                .to_owned(),
            vec![engine_param(), inputs(), outputs()],
            PROCESS,
        ),
        f("restart", "Forgets every value of the engine (fuzzylite's restart()).".to_owned(), vec![engine_param()], RESTART),
        f("free", "Frees an engine; null is allowed and does nothing.".to_owned(), vec![engine_param()], FREE),
    ]
}

const EVAL: &str = "// SAFETY: the caller's contract (the header's array lengths).
let x = unsafe { read::<{n}>(inputs)? };
non_null(outputs)?;
let y: [f64; {k}] = systems::{m}::Engine::new().process(x);
// SAFETY: as above.
unsafe { write::<{k}>(outputs, y) }";

const NEW: &str = "non_null(engine)?;
let e = Box::into_raw(Box::new(Engine_{m}(systems::{m}::Engine::new())));
// SAFETY: non-null, and the caller's contract gives a writable pointer.
unsafe { engine.write_unaligned(e) };
Ok(())";

const PROCESS: &str = "non_null(engine)?;
// SAFETY: the caller's contract (the header's array lengths).
let x = unsafe { read::<{n}>(inputs)? };
non_null(outputs)?;
// SAFETY: non-null, and the caller's contract gives a live engine used by this thread only.
let y: [f64; {k}] = unsafe { &mut *engine }.0.process(x);
// SAFETY: as above.
unsafe { write::<{k}>(outputs, y) }";

const RESTART: &str = "non_null(engine)?;
// SAFETY: non-null, and the caller's contract gives a live engine used by this thread only.
unsafe { &mut *engine }.0.restart();
Ok(())";

const FREE: &str = "if !engine.is_null() {
    // SAFETY: the caller's contract: an engine from `_new`, freed once.
    drop(unsafe { Box::from_raw(engine) });
}
Ok(())";

/// The helpers every wrapper uses: the status codes, the panic guard, array reads and writes.
const HELPERS: &str = r#"
/// The status codes (the values of faac.h): 0 ok, 1 a null pointer, 9 a panic caught.
pub const STATUS_OK: i32 = 0;
/// A pointer argument that must not be null is null.
pub const STATUS_NULL_POINTER: i32 = 1;
/// An internal error: a Rust panic was caught at the boundary.
pub const STATUS_PANIC: i32 = 9;

/// Runs `body`; a panic becomes `STATUS_PANIC` instead of unwinding into C.
fn guard(body: impl FnOnce() -> Result<(), i32>) -> i32 {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(body)) {
        Ok(Ok(())) => STATUS_OK,
        Ok(Err(code)) => code,
        Err(payload) => {
            // Dropping the payload could panic again, outside the guard.
            std::mem::forget(payload);
            STATUS_PANIC
        }
    }
}

fn non_null<T>(p: *const T) -> Result<(), i32> {
    if p.is_null() {
        Err(STATUS_NULL_POINTER)
    } else {
        Ok(())
    }
}

/// The `N` doubles at `p` (unaligned is fine).
///
/// # Safety
/// `p` is null or points to `N` readable doubles.
unsafe fn read<const N: usize>(p: *const f64) -> Result<[f64; N], i32> {
    non_null(p)?;
    // SAFETY: non-null, and the caller's contract gives N readable doubles.
    Ok(unsafe { p.cast::<[f64; N]>().read_unaligned() })
}

/// Writes `N` doubles to `p` (unaligned is fine).
///
/// # Safety
/// `p` is null or points to `N` writable doubles.
unsafe fn write<const N: usize>(p: *mut f64, value: [f64; N]) -> Result<(), i32> {
    non_null(p)?;
    // SAFETY: non-null, and the caller's contract gives N writable doubles.
    unsafe { p.cast::<[f64; N]>().write_unaligned(value) };
    Ok(())
}
"#;

fn rust_source(lib: &str, parts: &[Part], from: &str) -> Result<String, CLibError> {
    let mut modules = String::from("pub mod systems {\n");
    for p in parts {
        modules.push_str(&p.tokens);
        modules.push('\n');
    }
    modules.push_str("}\n");
    let modules = syn::parse_file(&modules).map_err(|e| CLibError::Parse(e.to_string()))?;
    let mut s = format!(
        "//! `{lib}`: fuzzy systems compiled by `faac emit --c-lib` from {from}, behind a C ABI\n\
         //! (`include/{lib}.h`). Generated: do not edit.\n\
         #![allow(non_camel_case_types, reason = \"the engines' C names\")]\n\n\
         /// The generated modules, one per system (`faac_dsl::back::rust`).\n",
        from = from.replace('\n', " ")
    );
    s.push_str(&prettyplease::unparse(&modules));
    s.push_str(HELPERS);
    writeln!(
        s,
        "\n/// The message of a status code (static; never free it).\n\
         #[no_mangle]\n\
         pub extern \"C\" fn {lib}_status_message(status: i32) -> *const std::ffi::c_char {{\n    \
         match status {{\n        \
         STATUS_OK => c\"ok\",\n        \
         STATUS_NULL_POINTER => c\"a pointer argument that must not be null is null\",\n        \
         STATUS_PANIC => c\"internal error: a Rust panic was caught at the C boundary (please report it as a bug)\",\n        \
         _ => c\"unknown status code\",\n    \
         }}\n    \
         .as_ptr()\n\
         }}"
    )
    .expect("a String");
    for p in parts {
        let m = &p.module;
        writeln!(s, "\n/// An engine of `{m}` (opaque in C).\npub struct Engine_{m}(systems::{m}::Engine);")
            .expect("a String");
        for f in functions(lib, p) {
            s.push_str(&f.wrapper());
        }
    }
    syn::parse_file(&s).map_err(|e| CLibError::Parse(e.to_string()))?;
    Ok(s)
}

/// The header's beginning; `@LIB@`, `@UPPER@`, `@FROM@` and `@VERSION@` are filled in.
const HEADER_START: &str = r#"/*
 * @LIB@.h: fuzzy systems compiled by `faac emit --c-lib` (faac @VERSION@) from
 * @FROM@.
 * Generated: do not edit. Link target/release/lib@LIB@.a (with -lm -lpthread -ldl) or lib@LIB@.so.
 * Every function returns a status: @UPPER@_STATUS_OK (0), @UPPER@_STATUS_NULL_POINTER (1) or
 * @UPPER@_STATUS_PANIC (9, a Rust panic caught: a bug). Inputs and outputs are in the
 * systems' units; NaN is an accepted input (see the systems' semantics in docs/language.md).
 * An engine is used by one thread at a time; the functions that take no engine are thread-safe.
 */
#ifndef @UPPER@_H
#define @UPPER@_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define @UPPER@_STATUS_OK 0
#define @UPPER@_STATUS_NULL_POINTER 1
#define @UPPER@_STATUS_PANIC 9

/* The message of a status code (a static string; never free it). */
const char *@LIB@_status_message(int32_t status);
"#;

/// The header's end; `@UPPER@` is filled in.
const HEADER_END: &str = r#"
#ifdef __cplusplus
}  /* extern "C" */
#endif

#endif  /* @UPPER@_H */
"#;

fn header(lib: &str, parts: &[Part], from: &str, faac_version: &str) -> String {
    let upper = lib.to_ascii_uppercase();
    let fill = |t: &str| {
        t.replace("@LIB@", lib)
            .replace("@UPPER@", &upper)
            .replace("@FROM@", &comment(from))
            .replace("@VERSION@", faac_version)
    };
    let mut h = fill(HEADER_START);
    for p in parts {
        header_system(&mut h, lib, p);
    }
    h.push_str(&fill(HEADER_END));
    h
}

fn header_system(h: &mut String, lib: &str, p: &Part) {
    let (m, sys) = (&p.module, &p.source.system);
    let upper = format!("{}_{}", lib.to_ascii_uppercase(), m.to_ascii_uppercase());
    let mut doc = format!(
        "\n/*\n * System `{}` (from {}): {}, {}.\n",
        comment(&sys.name),
        comment(&p.source.file),
        count(sys.inputs.len(), "input"),
        count(sys.outputs.len(), "output")
    );
    for (i, v) in sys.inputs.iter().enumerate() {
        writeln!(doc, " *   inputs[{i}]   {} {}", comment(&v.name), range(v.lo, v.hi)).expect("a String");
    }
    for (i, v) in sys.outputs.iter().enumerate() {
        writeln!(doc, " *   outputs[{i}]  {} {}", comment(&v.name), range(v.lo, v.hi)).expect("a String");
    }
    doc.push_str(" */\n");
    h.push_str(&doc);
    writeln!(h, "#define {upper}_INPUTS {}\n#define {upper}_OUTPUTS {}", sys.inputs.len(), sys.outputs.len())
        .expect("a String");
    writeln!(h, "typedef struct {lib}_{m}_engine {lib}_{m}_engine;").expect("a String");
    for f in functions(lib, p) {
        h.push_str(&f.prototype());
    }
}

fn readme(lib: &str, parts: &[Part], from: &str) -> String {
    let systems: Vec<String> = parts.iter().map(|p| format!("`{}`", p.module)).collect();
    format!(
        "# {lib}\n\nFuzzy systems {} compiled by `faac emit --c-lib` from {from}: the generated Rust\n\
         behind a C ABI. Generated; do not edit.\n\n\
         ```sh\ncargo build --release\n\
         cc -I include my_program.c target/release/lib{lib}.a -lm -lpthread -ldl -o my_program   # static\n\
         cc -I include my_program.c -L target/release -l{lib} -Wl,-rpath,$PWD/target/release -o my_program   # shared\n```\n\n\
         The functions and their conventions are in `include/{lib}.h`; the FAAC repository's\n\
         docs/c-api.md describes the path from a `.fz`, `.fll` or `.fis` file to this library.\n",
        systems.join(", ")
    )
}

/// Writes `krate` into `dir`, which must not exist or be an empty folder (not a symlink); every
/// file is created new, so nothing is overwritten and no symlink followed.
pub fn write(dir: &Path, krate: &Crate) -> Result<(), CLibError> {
    let shown = dir.display().to_string();
    let io = |path: &Path| {
        let path = path.display().to_string();
        move |source| CLibError::Io { path, source }
    };
    match std::fs::symlink_metadata(dir) {
        Ok(m) if m.file_type().is_symlink() => {
            return Err(CLibError::Refused { path: shown, why: "is a symbolic link (not followed)" })
        }
        Ok(m) if !m.is_dir() => {
            return Err(CLibError::Refused { path: shown, why: "exists and is not a folder" })
        }
        Ok(_) => {
            if std::fs::read_dir(dir).map_err(io(dir))?.next().is_some() {
                return Err(CLibError::Refused {
                    path: shown,
                    why: "exists and is not empty (nothing is overwritten)",
                });
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
                std::fs::create_dir_all(parent).map_err(io(parent))?;
            }
            std::fs::create_dir(dir).map_err(io(dir))?;
        }
        Err(e) => return Err(io(dir)(e)),
    }
    for (rel, text) in &krate.files {
        let path = dir.join(rel);
        if let Some(parent) = path.parent() {
            if !parent.exists() {
                std::fs::create_dir(parent).map_err(io(parent))?;
            }
        }
        let mut f =
            std::fs::OpenOptions::new().write(true).create_new(true).open(&path).map_err(io(&path))?;
        f.write_all(text.as_bytes()).map_err(io(&path))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_must_be_c_identifiers_and_package_names() {
        for ok in ["tipper", "faac_maps", "a1", "x"] {
            assert!(check_name(ok).is_ok(), "{ok}");
        }
        for bad in ["", "Tipper", "1lib", "_x", "my-lib", "fn", "std", "täst", &"a".repeat(65)] {
            assert!(check_name(bad).is_err(), "{bad}");
        }
        assert_eq!(name_of_dir(Path::new("out/tipper_c")).unwrap(), "tipper_c");
        assert!(name_of_dir(Path::new("out/Tipper")).is_err());
    }

    #[test]
    fn compile_errors_are_found_in_the_tokens() {
        let tokens = r#"pub mod x { compile_error ! ("faac-dsl: the exact \"Som\" of output `y` is not compiled yet") ; }"#;
        assert_eq!(
            compile_error_message(tokens).as_deref(),
            Some("faac-dsl: the exact \"Som\" of output `y` is not compiled yet")
        );
        assert_eq!(compile_error_message("pub mod x { }"), None);
    }

    #[test]
    fn comments_cannot_be_closed_by_a_name() {
        assert_eq!(comment("a*/b\nc"), "a* /b c");
    }

    #[test]
    fn refuses_a_non_empty_folder_a_file_and_a_symlink() {
        let base = std::env::temp_dir().join(format!("faac-c-lib-unit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        std::fs::create_dir_all(base.join("full")).unwrap();
        std::fs::write(base.join("full/keep.txt"), "mine").unwrap();
        std::fs::write(base.join("file"), "mine").unwrap();
        let krate = Crate { name: "t".into(), files: vec![(PathBuf::from("src/lib.rs"), "// t\n".into())] };
        let err = |p: &str| write(&base.join(p), &krate).unwrap_err().to_string();
        assert!(err("full").contains("not empty"), "{}", err("full"));
        assert_eq!(std::fs::read_to_string(base.join("full/keep.txt")).unwrap(), "mine");
        assert!(err("file").contains("not a folder"));
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(base.join("empty_target"), base.join("link")).unwrap();
            std::fs::create_dir(base.join("empty_target")).unwrap();
            assert!(err("link").contains("symbolic link"));
            assert!(std::fs::read_dir(base.join("empty_target")).unwrap().next().is_none());
        }
        std::fs::create_dir(base.join("empty")).unwrap();
        write(&base.join("empty"), &krate).unwrap();
        write(&base.join("new/deeper"), &krate).unwrap();
        assert_eq!(std::fs::read_to_string(base.join("new/deeper/src/lib.rs")).unwrap(), "// t\n");
        std::fs::remove_dir_all(&base).unwrap();
    }
}
