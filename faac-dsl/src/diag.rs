//! Diagnostics: errors and warnings with byte spans, rendered rustc-style with
//! `codespan-reporting` (no colour).

use std::ops::Range;

use codespan_reporting::diagnostic::{Diagnostic as CsDiagnostic, Label};
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term;

/// How bad a diagnostic is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    /// The program is rejected.
    Error,
    /// The program is accepted, but something looks wrong.
    Warning,
}

/// One finding about the source.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// Stable kebab-case code (`unknown-term`, `table-shape`, ...).
    pub code: &'static str,
    /// One-line message (lowercase, no trailing period).
    pub message: String,
    /// Byte range of the offending text.
    pub span: Range<usize>,
    /// Label under the offending text.
    pub label: String,
    /// What to do about it.
    pub hint: Option<String>,
    /// Secondary spans with their labels.
    pub secondary: Vec<(Range<usize>, String)>,
}

impl Diagnostic {
    /// An error.
    pub fn error(
        code: &'static str,
        message: impl Into<String>,
        span: Range<usize>,
        label: impl Into<String>,
    ) -> Self {
        Diagnostic {
            severity: Severity::Error,
            code,
            message: message.into(),
            span,
            label: label.into(),
            hint: None,
            secondary: Vec::new(),
        }
    }

    /// A warning.
    pub fn warning(
        code: &'static str,
        message: impl Into<String>,
        span: Range<usize>,
        label: impl Into<String>,
    ) -> Self {
        Diagnostic { severity: Severity::Warning, ..Diagnostic::error(code, message, span, label) }
    }

    /// Adds the hint.
    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    /// Adds a secondary label.
    pub fn with_secondary(mut self, span: Range<usize>, label: impl Into<String>) -> Self {
        self.secondary.push((span, label.into()));
        self
    }

    /// True for errors.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// 1-based line and column (in characters) of the start of the span.
    pub fn line_col(&self, source: &str) -> (usize, usize) {
        let start = clamp_to_boundary(source, self.span.start);
        let before = source.get(..start).unwrap_or("");
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let col = before.get(line_start..).map_or(0, |s| s.chars().count()) + 1;
        (line, col)
    }
}

/// The largest char boundary of `source` at or below `pos`.
fn clamp_to_boundary(source: &str, pos: usize) -> usize {
    let mut p = pos.min(source.len());
    while p > 0 && !source.is_char_boundary(p) {
        p -= 1;
    }
    p
}

fn safe_range(source: &str, span: &Range<usize>) -> Range<usize> {
    let start = clamp_to_boundary(source, span.start);
    let end = clamp_to_boundary(source, span.end.max(span.start));
    start..end.max(start)
}

/// Renders diagnostics rustc-style, without colour: `error[code]: message`, `--> file:line:col`,
/// the offending text underlined, and `= help: ...`.
pub fn render(file_name: &str, source: &str, diags: &[Diagnostic]) -> String {
    let file = SimpleFile::new(file_name, source);
    let config = term::Config { chars: term::Chars::ascii(), ..term::Config::default() };
    let mut out = String::new();
    for d in diags {
        let base = match d.severity {
            Severity::Error => CsDiagnostic::error(),
            Severity::Warning => CsDiagnostic::warning(),
        };
        let mut labels = vec![Label::primary((), safe_range(source, &d.span)).with_message(d.label.clone())];
        for (span, label) in &d.secondary {
            labels.push(Label::secondary((), safe_range(source, span)).with_message(label.clone()));
        }
        let hint =
            d.hint.clone().unwrap_or_else(|| "see rules/faac.fz for the language by example".to_string());
        let cs = base
            .with_code(d.code)
            .with_message(d.message.clone())
            .with_labels(labels)
            .with_notes(vec![format!("help: {hint}")]);
        match term::emit_into_string(&config, &file, &cs) {
            Ok(s) => out.push_str(&s),
            Err(e) => {
                let (line, col) = d.line_col(source);
                out.push_str(&format!(
                    "error[{}]: {}\n  --> {file_name}:{line}:{col}\n  (could not render: {e})\n",
                    d.code, d.message
                ));
            }
        }
    }
    out
}
