//! `faac-dsl`: the one compiler of fuzzy systems and their semantics: `.fz`, FLL and FIS in,
//! a checked IR out, evaluated by the reference evaluator or compiled to Rust.
//!
//! What it is: text in, a checked [`ir::Program`] / [`ir::System`] (or every diagnostic at
//! once) out; the reference evaluator ([`eval`]), the executable specification of what a system
//! computes; back ends that turn the IR into Rust tokens (for `faac-macros`) or other tools'
//! formats.
//!
//! What it is not: it does no I/O and knows nothing of `proc_macro`; the runtime controller
//! never links it.
//!
//! The stages (each uses only lower ones; `tests/it/layout.rs` checks it):
//! 0. [`diag`]: diagnostics as data;
//! 1. [`ir`]: the IR ([`ir::System`] with its [`ir::Semantics`], [`ir::Program`]);
//! 2. [`analysis`]: what the evaluator and the generator both need (comparisons, classifiers,
//!    sample points, exactness, kernel eligibility, names);
//! 3. [`front`] (the `.fz`, FLL and FIS readers), [`eval`] (the reference evaluator) and
//!    [`back`] (the Rust generator, the `.fz`, FLL and FIS writers, the readable dump).

pub mod analysis;
pub mod back;
pub mod diag;
pub mod eval;
pub mod front;
pub mod ir;
#[cfg(any(test, feature = "testing"))]
pub mod testing;

/// The result of compiling a `.fz` source.
#[derive(Debug, Clone)]
pub struct Compiled {
    /// The checked program; `Some` iff no diagnostic is an error.
    pub program: Option<ir::Program>,
    /// Every error and warning, in the order found.
    pub diagnostics: Vec<diag::Diagnostic>,
}

impl Compiled {
    /// True if any diagnostic is an error.
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(diag::Diagnostic::is_error)
    }
}

/// Compiles a `.fz` file from its bytes, as read from disk: the one entry point of every reader
/// of files (the `faac` subcommands, `include_fz!`, the fixture tests). Returns the text to
/// render the diagnostics with and the result. Bytes that are not UTF-8 give one `invalid-utf8`
/// error at the first invalid byte; the text returned is then a lossy copy of the file (each
/// invalid sequence shown as `�`), identical up to that byte, so that the line and column are
/// those of the file.
pub fn compile_bytes<'a>(file_name: &str, bytes: &'a [u8]) -> (std::borrow::Cow<'a, str>, Compiled) {
    match decode(bytes) {
        Ok(text) => (std::borrow::Cow::Borrowed(text), compile(file_name, text)),
        Err(bad) => {
            let (text, d) = *bad;
            (std::borrow::Cow::Owned(text), Compiled { program: None, diagnostics: vec![d] })
        }
    }
}

/// A file's bytes as text: the text if they are UTF-8, else a lossy copy (each invalid sequence
/// shown as `�`, identical up to the first invalid byte, so that line and column are the file's)
/// and one `invalid-utf8` error at that byte. Every reader of files in any of our formats
/// (`.fz`, FLL, FIS) decodes through here.
pub fn decode(bytes: &[u8]) -> Result<&str, Box<(String, diag::Diagnostic)>> {
    std::str::from_utf8(bytes).map_err(|e| {
        let text = String::from_utf8_lossy(bytes).into_owned();
        let d = diag::invalid_utf8(&text, e.valid_up_to(), bytes.get(e.valid_up_to()).copied());
        Box::new((text, d))
    })
}

/// Compiles a `.fz` source: parse, lower, check. `file_name` is only used by callers to render
/// diagnostics; it is accepted here so that every entry point reads the same.
pub fn compile(file_name: &str, source: &str) -> Compiled {
    let _ = file_name;
    match front::fz::parse::parse(source) {
        Err(d) => Compiled { program: None, diagnostics: vec![*d] },
        Ok(file) => {
            let (program, diagnostics) = front::fz::lower::lower(&file);
            Compiled { program, diagnostics }
        }
    }
}
