//! Reading a `.fz` file and reporting its diagnostics, the same way in every subcommand.
//!
//! The rule: `faac check` prints every diagnostic. Every other subcommand that compiles a file
//! (`surface`, `emit`, `export`, `study --rules`) prints, when the file has errors, the errors
//! only, then one line counting the warnings it left out and naming `faac check FILE`; when the
//! file compiles with warnings, only that line.

use std::path::Path;

use faac_dsl::diag::Diagnostic;
use faac_dsl::Compiled;

/// A `.fz` file read and compiled.
#[derive(Debug)]
pub struct Source {
    /// The name its diagnostics carry (the path as given).
    pub name: String,
    /// The text to render its diagnostics with (a lossy copy if the file is not UTF-8).
    pub text: String,
    /// The result of compiling it.
    pub compiled: Compiled,
}

/// Reads `path` ([`crate::systems::read_bounded`]: at most 64 MiB) and compiles its bytes
/// ([`faac_dsl::compile_bytes`]: a file that is not UTF-8 is an `invalid-utf8` diagnostic, not
/// an I/O error). Only an unreadable or too long file is an `Err`.
pub fn read(path: &Path) -> std::io::Result<Source> {
    let name = path.display().to_string();
    let bytes = crate::systems::read_bounded(path)?;
    let (text, compiled) = faac_dsl::compile_bytes(&name, &bytes);
    Ok(Source { text: text.into_owned(), name, compiled })
}

/// What a subcommand other than `check` prints about a file's diagnostics: the errors, rendered,
/// then a line for the warnings left out (nothing if there are none).
pub fn errors_report(name: &str, text: &str, diags: &[Diagnostic]) -> String {
    let errors: Vec<Diagnostic> = diags.iter().filter(|d| d.is_error()).cloned().collect();
    let warnings = diags.len() - errors.len();
    let mut out = faac_dsl::diag::render(name, text, &errors);
    if warnings > 0 {
        let (and, s) = (if errors.is_empty() { "" } else { "and " }, if warnings == 1 { "" } else { "s" });
        out.push_str(&format!("{name}: {and}{warnings} warning{s}; run `faac check {name}` to see them\n"));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::errors_report;
    use faac_dsl::diag::Diagnostic;

    #[test]
    fn errors_are_shown_and_warnings_counted() {
        let text = "scale A B\n";
        let warning = Diagnostic::warning("w", "a warning", 0..5, "here").with_hint("h");
        let error = Diagnostic::error("e", "an error", 6..7, "here").with_hint("h");
        let out = errors_report("f.fz", text, &[warning.clone(), error, warning.clone()]);
        assert!(out.starts_with("error[e]: an error"), "{out}");
        assert!(!out.contains("a warning"), "{out}");
        assert!(out.ends_with("f.fz: and 2 warnings; run `faac check f.fz` to see them\n"), "{out}");
        let out = errors_report("f.fz", text, &[warning]);
        assert_eq!(out, "f.fz: 1 warning; run `faac check f.fz` to see them\n");
    }
}
