//! A run's `trace.csv` read back by column name, one row at a time in bounded memory: the
//! columns a reader needs are found in the header by name, so a trace that gained columns
//! (another writer's) still reads, and one that lacks a needed column is refused at its header.
//! Every failure is positioned: `FILE:LINE:COLUMN: what`, the line's text (cut to a screen
//! width) and a hint.

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

use faac_ur::robot::log::trace::read_line;
/// The longest line read, bytes (a row of `faac run` is under 1 KiB): the trace writer's.
pub use faac_ur::robot::log::trace::MAX_LINE;

/// A positioned error in a trace file.
#[derive(Debug, thiserror::Error)]
#[error("{}:{line}:{column}: {message}\n  | {text}\n  = hint: {hint}", path.display())]
pub struct TraceError {
    /// The file.
    pub path: PathBuf,
    /// Line, from 1 (the header).
    pub line: u64,
    /// Column, in characters from 1.
    pub column: u64,
    /// What is wrong.
    pub message: String,
    /// The line (cut).
    pub text: String,
    /// What to do.
    pub hint: String,
}

const TRACE_HINT: &str = "RUN_DIR must hold the trace.csv that `faac run` wrote; a run cut short may leave its last line incomplete";

/// Rows of a trace, the named columns of each.
#[derive(Debug)]
pub struct TraceReader {
    reader: BufReader<std::fs::File>,
    path: PathBuf,
    line: Vec<u8>,
    /// Lines read so far (the header is line 1).
    lines: u64,
    /// The field index of each wanted column (`None`: an optional column the trace lacks).
    index: Vec<Option<usize>>,
    /// The field index of `phase_name`.
    phase_name: usize,
    /// The largest field index wanted.
    last: usize,
    names: Vec<&'static str>,
}

/// A prefix of `s` of at most `n` characters, with `…` when cut.
fn cut(s: &str, n: usize) -> String {
    let mut out: String = s.chars().take(n).collect();
    if s.chars().count() > n {
        out.push('…');
    }
    out
}

impl TraceReader {
    /// Opens `file` (a regular file, no link followed) and finds `required` and `optional`
    /// columns and `phase_name` in its header; values come back in the order `required` then
    /// `optional` (NaN for an optional column the trace lacks).
    pub fn open(
        file: std::fs::File,
        path: &Path,
        required: &[&'static str],
        optional: &[&'static str],
    ) -> Result<Self, TraceError> {
        let mut reader = BufReader::with_capacity(1 << 20, file);
        let mut header = Vec::new();
        let err = |line, column, message: String, text: &str, hint: &str| TraceError {
            path: path.to_path_buf(),
            line,
            column,
            message,
            text: cut(text, 120),
            hint: hint.into(),
        };
        (&mut reader)
            .take(MAX_LINE as u64)
            .read_until(b'\n', &mut header)
            .map_err(|e| err(1, 1, format!("cannot read: {e}"), "", TRACE_HINT))?;
        let text = String::from_utf8_lossy(crate::out_dir::strip_bom(&header)).into_owned();
        let text = text.trim_end_matches(['\n', '\r']);
        if text.is_empty() {
            return Err(err(1, 1, "empty file: no header line".into(), "", TRACE_HINT));
        }
        let fields: Vec<&str> = text.split(',').collect();
        let find = |name: &str| fields.iter().position(|f| f.trim() == name);
        let mut index = Vec::new();
        for name in required.iter().chain(&["phase_name"]) {
            match find(name) {
                Some(i) => index.push(Some(i)),
                None => {
                    let message = format!("the header has no column `{name}`");
                    let hint = format!("a trace of `faac run` has the columns {}", required.join(","));
                    return Err(err(1, 1, message, text, &hint));
                }
            }
        }
        let phase_name = index.pop().flatten().unwrap_or_default();
        index.extend(optional.iter().map(|n| find(n)));
        let last = index.iter().flatten().copied().chain([phase_name]).max().unwrap_or(0);
        let names = required.iter().chain(optional).copied().collect();
        Ok(Self {
            reader,
            path: path.to_path_buf(),
            line: Vec::new(),
            lines: 1,
            index,
            phase_name,
            last,
            names,
        })
    }

    /// Whether the optional column `k` (an index into `optional`) is in the trace.
    pub fn has(&self, name: &str) -> bool {
        self.names.iter().zip(&self.index).any(|(n, i)| *n == name && i.is_some())
    }

    /// Reads the next row into `values` (one per wanted column) and `phase`; `false` at the end.
    pub fn next_row(&mut self, values: &mut [f64], phase: &mut String) -> Result<bool, TraceError> {
        let line_no = self.lines + 1;
        let body = match read_line(&mut self.reader, &mut self.line) {
            Ok(Some(body)) => body.to_owned(),
            Ok(None) => return Ok(false),
            Err(Ok(f)) => return Err(self.error(line_no, f.column, f.message, &f.text)),
            Err(Err(e)) => return Err(self.error(line_no, 1, format!("cannot read: {e}"), "")),
        };
        self.lines = line_no;
        let body = body.as_str();
        // The character column where each field starts.
        let mut starts = Vec::with_capacity(self.last + 1);
        let mut fields = Vec::with_capacity(self.last + 1);
        let mut col = 1u64;
        for f in body.split(',').take(self.last + 1) {
            starts.push(col);
            fields.push(f);
            col += f.chars().count() as u64 + 1;
        }
        if fields.len() <= self.last {
            let message = format!("{} fields; the header names at least {}", fields.len(), self.last + 1);
            return Err(self.error(line_no, col.saturating_sub(1).max(1), message, body));
        }
        for (k, i) in self.index.iter().enumerate() {
            let Some(i) = *i else {
                values[k] = f64::NAN;
                continue;
            };
            let field = fields[i].trim();
            values[k] = match field.parse::<f64>() {
                Ok(v) => v,
                Err(_) => {
                    let message = format!("column `{}`: {field:?} is not a number", self.names[k]);
                    return Err(self.error(line_no, starts[i], message, body));
                }
            };
        }
        phase.clear();
        phase.push_str(fields[self.phase_name]);
        Ok(true)
    }

    fn error(&self, line: u64, column: u64, message: String, text: &str) -> TraceError {
        TraceError {
            path: self.path.clone(),
            line,
            column,
            message,
            text: cut(text, 120),
            hint: TRACE_HINT.into(),
        }
    }
}
