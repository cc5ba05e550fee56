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

    /// 1-based line and column (in characters) of the start of the span. A line ends at `\n`,
    /// `\r\n` or a lone `\r`.
    pub fn line_col(&self, source: &str) -> (usize, usize) {
        line_col(source, self.span.start)
    }
}

/// The error for a file whose bytes are not UTF-8: `text` is the file decoded lossily, whose
/// first `offset` bytes are the file's, and `byte` the first invalid byte.
pub(crate) fn invalid_utf8(text: &str, offset: usize, byte: Option<u8>) -> Diagnostic {
    let (line, col) = line_col(text, offset);
    let byte = byte.map_or_else(|| "a truncated character".to_string(), |b| format!("byte 0x{b:02X}"));
    let width = text.get(offset..).and_then(|t| t.chars().next()).map_or(0, char::len_utf8);
    Diagnostic::error(
        "invalid-utf8",
        format!("the file is not valid UTF-8: {byte} at byte offset {offset} (line {line}, column {col})"),
        offset..offset + width,
        "not UTF-8",
    )
    .with_hint(
        "save the file as UTF-8 (the language is ASCII; UTF-8 is needed only for `·` and for comments)",
    )
}

/// 1-based line and column (in characters) of byte `pos` of `source`; a line ends at `\n`,
/// `\r\n` or a lone `\r` (old Mac files).
pub fn line_col(source: &str, pos: usize) -> (usize, usize) {
    let before = source.get(..clamp_to_boundary(source, pos)).unwrap_or("");
    let bytes = before.as_bytes();
    let mut line = 1;
    let mut line_start = 0;
    for (i, &b) in bytes.iter().enumerate() {
        let ends_line = b == b'\n' || (b == b'\r' && bytes.get(i + 1) != Some(&b'\n'));
        if ends_line {
            line += 1;
            line_start = i + 1;
        }
    }
    let col = before.get(line_start..).map_or(0, |s| s.chars().count()) + 1;
    (line, col)
}

/// `text` with its control characters other than tab and line ends escaped the way Rust writes
/// them (`\0`, `\u{7}`), so that a diagnostic never echoes them raw to a terminal.
pub fn escape_controls(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(needs_escape) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if needs_escape(c) {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    std::borrow::Cow::Owned(out)
}

fn needs_escape(c: char) -> bool {
    c.is_control() && !matches!(c, '\t' | '\n' | '\r')
}

/// The source as the renderer shows it: a lone `\r` becomes `\n` (same length, so that the
/// renderer, which only knows `\n`, splits the lines where the parser does) and control
/// characters are escaped ([`escape_controls`]); `shifts` maps a byte offset of the source to
/// the same place in the shown text.
struct Shown {
    text: String,
    /// `(offset in the source after an escaped character, bytes added up to there)`, ascending.
    shifts: Vec<(usize, usize)>,
}

impl Shown {
    fn new(source: &str) -> Shown {
        let mut text = String::with_capacity(source.len());
        let mut shifts = Vec::new();
        let mut chars = source.char_indices().peekable();
        while let Some((i, c)) = chars.next() {
            if c == '\r' && chars.peek().is_none_or(|&(_, n)| n != '\n') {
                text.push('\n');
            } else if needs_escape(c) {
                text.extend(c.escape_debug());
                let end = i + c.len_utf8();
                shifts.push((end, text.len() - end));
            } else {
                text.push(c);
            }
        }
        Shown { text, shifts }
    }

    /// Where byte `pos` of the source (a char boundary) is in the shown text.
    fn map(&self, pos: usize) -> usize {
        let k = self.shifts.partition_point(|&(p, _)| p <= pos);
        pos + k.checked_sub(1).and_then(|k| self.shifts.get(k)).map_or(0, |&(_, added)| added)
    }

    fn range(&self, source: &str, span: &Range<usize>) -> Range<usize> {
        let r = safe_range(source, span);
        self.map(r.start)..self.map(r.end)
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
///
/// The source is shown with its line ends normalised and its control characters escaped
/// (`Shown`), the carets still under the text they point at; line and column are those of
/// [`line_col`].
pub fn render(file_name: &str, source: &str, diags: &[Diagnostic]) -> String {
    let shown = Shown::new(source);
    let file = SimpleFile::new(file_name, shown.text.as_str());
    let config = term::Config { chars: term::Chars::ascii(), ..term::Config::default() };
    let mut out = String::new();
    for d in diags {
        let base = match d.severity {
            Severity::Error => CsDiagnostic::error(),
            Severity::Warning => CsDiagnostic::warning(),
        };
        let mut labels = vec![Label::primary((), shown.range(source, &d.span)).with_message(d.label.clone())];
        for (span, label) in &d.secondary {
            labels.push(Label::secondary((), shown.range(source, span)).with_message(label.clone()));
        }
        let hint =
            d.hint.clone().unwrap_or_else(|| "see rules/faac.fz for the language by example".to_string());
        let cs = base
            .with_code(d.code)
            .with_message(d.message.clone())
            .with_labels(labels)
            .with_notes(vec![format!("help: {hint}")]);
        match term::emit_into_string(&config, &file, &cs) {
            Ok(s) => out.push_str(&locate(&s, file_name, d.line_col(source))),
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

/// `rendered` with its `--> file:line:col` line giving `at`, the line and column in the source:
/// the renderer counts columns in the shown text, where an escaped control character before the
/// span (`\0`) takes more columns than in the file.
fn locate(rendered: &str, file_name: &str, at: (usize, usize)) -> String {
    let marker = format!("--> {file_name}:");
    let Some(start) = rendered.find(&marker) else { return rendered.to_owned() };
    let from = start + marker.len();
    let end = rendered[from..].find('\n').map_or(rendered.len(), |i| from + i);
    format!("{}{}:{}{}", &rendered[..from], at.0, at.1, &rendered[end..])
}

#[cfg(test)]
mod tests {
    use super::{escape_controls, line_col, Shown};

    #[test]
    fn lines_end_at_lf_crlf_and_lone_cr() {
        for (source, pos, want) in [
            ("a\nbc", 3, (2, 2)),
            ("a\r\nbc", 4, (2, 2)),
            ("a\rbc", 3, (2, 2)),
            ("a\r\rbc", 4, (3, 2)),
            ("é\r\r\nx", 5, (3, 1)),
        ] {
            assert_eq!(line_col(source, pos), want, "{source:?} at {pos}");
        }
    }

    #[test]
    fn control_characters_are_escaped_and_offsets_follow() {
        assert_eq!(escape_controls("a\0b\u{7}c\td"), "a\\0b\\u{7}c\td");
        let shown = Shown::new("x\0y\rz");
        assert_eq!(shown.text, "x\\0y\nz");
        // `y` (byte 2 of the source) is at byte 3 of the shown text; `x` does not move.
        assert_eq!((shown.map(0), shown.map(1), shown.map(2), shown.map(4)), (0, 1, 3, 5));
    }
    #[test]
    fn the_location_counts_columns_in_the_file_not_in_the_escaped_text() {
        // Two NULs (shown as `\0\0`, four columns) before the span: the file's column is 3.
        let source = "\0\0x = 1\n";
        let d = super::Diagnostic::error("e", "an error", 2..3, "here").with_hint("h");
        let out = super::render("f.fz", source, &[d]);
        assert!(out.contains("--> f.fz:1:3\n"), "{out}");
        assert!(out.contains("\\0\\0x = 1"), "{out}");
    }
}
