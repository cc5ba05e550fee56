//! `faac check` without the I/O: a file's bytes in, what the command prints out. The binary
//! (`src/cli/check.rs`) reads the file and prints; the fuzz target `fz_front_end` and its
//! regression test call [`check`] on arbitrary bytes, so they take the command's own path.

use std::fmt::Write as _;

use faac_dsl::ir::Program;
use faac_dsl::Compiled;

/// What `faac check` found in a readable file.
#[derive(Debug, Clone)]
pub struct Report {
    /// The compiler's result: the program (if no error) and every diagnostic.
    pub compiled: Compiled,
    /// What the command writes to stderr: every diagnostic rendered, then, if there is an
    /// error, the `name: N error(s), M warning(s)` line.
    pub stderr: String,
    /// What it writes to stdout: the summary of a program without errors, else nothing.
    pub stdout: String,
}

impl Report {
    /// True if the program has no error (exit status 0).
    pub fn ok(&self) -> bool {
        self.compiled.program.is_some() && !self.compiled.has_errors()
    }
}

/// The file is not UTF-8 text; `line` and `column` (1-based, column in characters) locate the
/// first byte that is not.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{name}:{line}:{column}: not UTF-8 text (byte {offset} is not part of a UTF-8 character)")]
pub struct NotText {
    /// The file name as given.
    pub name: String,
    /// Byte offset of the first invalid byte.
    pub offset: usize,
    /// 1-based line of that byte.
    pub line: usize,
    /// 1-based column, in characters, of that byte.
    pub column: usize,
}

/// The `.fz` file `name`, as read: its text, or where it stops being UTF-8.
pub fn text<'a>(name: &str, bytes: &'a [u8]) -> Result<&'a str, NotText> {
    std::str::from_utf8(bytes).map_err(|e| {
        let offset = e.valid_up_to();
        // The prefix up to the first invalid byte is valid UTF-8 by definition.
        let before = std::str::from_utf8(&bytes[..offset]).unwrap_or_default();
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        NotText {
            name: name.to_owned(),
            offset,
            line: before.matches('\n').count() + 1,
            column: before[line_start..].chars().count() + 1,
        }
    })
}

/// Checks the file `name` whose content is `bytes`, as `faac check` does: read as text, compile
/// (parse, lower, every check), render every diagnostic, and summarise a clean program.
pub fn check(name: &str, bytes: &[u8]) -> Result<Report, NotText> {
    let source = text(name, bytes)?;
    let compiled = faac_dsl::compile(name, source);
    let mut stderr = faac_dsl::diag::render(name, source, &compiled.diagnostics);
    let errors = compiled.diagnostics.iter().filter(|d| d.is_error()).count();
    let warnings = compiled.diagnostics.len() - errors;
    let stdout = match &compiled.program {
        Some(program) if errors == 0 => summary(name, program, warnings),
        _ => {
            let _ = writeln!(stderr, "{name}: {errors} error(s), {warnings} warning(s)");
            String::new()
        }
    };
    Ok(Report { compiled, stderr, stdout })
}

/// The short summary of a clean program: maps and variants.
fn summary(name: &str, p: &Program, warnings: usize) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{name}: ok ({warnings} warning(s)); {} maps, {} variants",
        p.maps.len(),
        p.variants.len()
    );
    for m in &p.maps {
        let defuzz = m.defuzz;
        let rules = m.rules.iter().filter(|r| r.is_some()).count();
        let _ = writeln!(out, "map {}: {defuzz}, {rules} rules", p.signature(m));
    }
    for v in &p.variants {
        let slot = |s: Option<usize>| s.and_then(|m| p.maps.get(m)).map(|m| m.name.as_str());
        let mut parts: Vec<String> =
            [("mafm", slot(v.mafm)), ("dmrfm", slot(v.dmrfm)), ("rqsfm", slot(v.rqsfm))]
                .iter()
                .filter_map(|(k, m)| m.map(|m| if m == *k { m.to_string() } else { format!("{k}={m}") }))
                .collect();
        let mech = v.mechanisms;
        for (on, what) in [
            (mech.tank, "tank"),
            (mech.recovery, "recovery"),
            (mech.stiffness_adaptation, "stiffness_adaptation"),
        ] {
            if on {
                parts.push(what.to_string());
            }
        }
        for (k, x) in &v.fixed {
            parts.push(format!("fixed {k}={x}"));
        }
        let active = if parts.is_empty() { "nothing adaptive".to_string() } else { parts.join(", ") };
        let _ = writeln!(out, "variant {}: {active}", v.name);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_invalid_byte_is_located() {
        let e = check("a.fz", b"scale x\n  ab\xffc").unwrap_err();
        assert_eq!((e.offset, e.line, e.column), (12, 2, 5));
        assert_eq!(e.to_string(), "a.fz:2:5: not UTF-8 text (byte 12 is not part of a UTF-8 character)");
        // `é`, NUL, then a lone lead byte: the third character is the first invalid one.
        let e = text("b.fz", b"\xc3\xa9\x00\xc3").unwrap_err();
        assert_eq!((e.offset, e.line, e.column), (3, 1, 3));
    }

    #[test]
    fn a_bad_file_reports_its_errors_and_no_summary() {
        let r = check("bad.fz", b"map m(").unwrap();
        assert!(!r.ok() && r.stdout.is_empty());
        assert!(
            r.stderr.contains("--> bad.fz:1:") && r.stderr.ends_with("bad.fz: 1 error(s), 0 warning(s)\n")
        );
    }
}
