//! `faac.FzError`: a file that does not read, with the diagnostic the CLI prints.

use faac_dsl::diag::Diagnostic;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

pyo3::create_exception!(
    _faac,
    FzError,
    PyException,
    "A file that does not compile or read: the message is the positioned diagnostic `faac` \
     prints; `.line`, `.column` (1-based) and `.code` (the diagnostic's stable kebab-case code) \
     are those of the first error; `.path` is the file, `.diagnostics` every error as \
     (line, column, code, message)."
);

/// The `FzError` of a file's diagnostics: `rendered` is what the CLI prints for them
/// (`faac_cli::rules::errors_report`), the attributes are the first error's.
pub fn fz_error(py: Python<'_>, path: &str, text: &str, diags: &[Diagnostic], rendered: String) -> PyErr {
    let errors: Vec<&Diagnostic> = diags.iter().filter(|d| d.is_error()).collect();
    let err = FzError::new_err(rendered);
    let value = err.value(py);
    let all: Vec<(usize, usize, &str, &str)> = errors
        .iter()
        .map(|d| {
            let (l, c) = d.line_col(text);
            (l, c, d.code, d.message.as_str())
        })
        .collect();
    let (line, column, code) =
        all.first().map_or((None, None, None), |&(l, c, code, _)| (Some(l), Some(c), Some(code)));
    // Setting attributes on a fresh exception instance cannot fail but for memory.
    let _ = value.setattr("line", line);
    let _ = value.setattr("column", column);
    let _ = value.setattr("code", code);
    let _ = value.setattr("path", path);
    let _ = value.setattr("diagnostics", all);
    err
}
