//! The tables of `faac eval`, read and written one row at a time: fuzzylite's dataset format
//! (`.fld`) and CSV.
//!
//! # Formats
//! - **`.fld`** (fuzzylite's datasets): a header line naming the columns, then one row of
//!   numbers per line, cells separated by any run of blanks (spaces, tabs).
//! - **CSV**: the same with cells separated by commas (RFC 4180: a cell may be quoted with `"`,
//!   `""` inside quotes is one `"`; blanks around a cell are ignored). A quoted cell cannot span
//!   lines: a table's row is one line.
//!
//! In both, `nan`, `inf` and `-inf` are numbers (any case, as Rust reads them); blank lines and
//! lines starting with `#` (a comment) are skipped; `\r\n` line ends are accepted; a UTF-8
//! byte-order mark at the start is dropped. Every row must have as many cells as the header,
//! and header names must be distinct.
//!
//! The format is named by the caller ([`TableFormat::of`]: `.csv` is CSV, `.fld` is fuzzylite's);
//! otherwise (stdin, another extension) it is read off the header: a header line with a comma is
//! CSV. The writer writes the format the table was read in.
//!
//! # Limits
//! Checked as the bytes arrive, before anything is allocated for them, so that a device, a
//! binary file or a file with no newline (`faac eval /dev/zero`) ends in an error after at most
//! [`MAX_LINE_BYTES`] bytes instead of reading forever:
//! - a line holds at most [`MAX_LINE_BYTES`] bytes;
//! - a row (and the header) holds at most [`MAX_COLUMNS`] cells.
//!
//! The number of rows is not limited: rows are read, evaluated and written one at a time, in
//! constant memory. Parsing is linear in the size of the input, the header included (names are
//! looked up through a hash map).
//!
//! # Cells kept verbatim
//! A row keeps each cell's text, so that the columns a caller does not replace go out exactly
//! as they came in (a CSV cell that needs quotes is quoted again).

use std::collections::HashMap;
use std::io::{BufRead, Write};

pub use faac_dsl::ir::limits::{MAX_TABLE_COLUMNS as MAX_COLUMNS, MAX_TABLE_LINE_BYTES as MAX_LINE_BYTES};

/// A table format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TableFormat {
    /// fuzzylite's datasets: cells separated by blanks.
    Fld,
    /// Comma-separated values, with a header.
    Csv,
}

impl TableFormat {
    /// The format an extension names: `.csv` (any case) is CSV, `.fld` fuzzylite's; else `None`.
    pub fn of(path: &std::path::Path) -> Option<TableFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "csv" => Some(TableFormat::Csv),
            "fld" => Some(TableFormat::Fld),
            _ => None,
        }
    }

    /// The format a header line implies: CSV if it holds a comma.
    fn sniff(header: &[u8]) -> TableFormat {
        if header.contains(&b',') {
            TableFormat::Csv
        } else {
            TableFormat::Fld
        }
    }
}

/// Why a table could not be read.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// No header line.
    #[error(
        "the table is empty: expected a header line naming the columns (for example `service food tip`)"
    )]
    Empty,
    /// A header name given twice.
    #[error("line {line}: column `{name}` is named twice in the header")]
    DuplicateColumn {
        /// 1-based line.
        line: usize,
        /// The name.
        name: String,
    },
    /// An empty header name (CSV: `a,,b`).
    #[error("line {line}: column {column} of the header has no name")]
    EmptyName {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
    },
    /// A row with the wrong number of cells.
    #[error("line {line}: {found} values, but the header names {expected} columns")]
    Width {
        /// 1-based line.
        line: usize,
        /// Cells found.
        found: usize,
        /// Columns in the header.
        expected: usize,
    },
    /// A row with more cells than [`MAX_COLUMNS`].
    #[error("line {line}: more than {MAX_COLUMNS} cells; a table has at most {MAX_COLUMNS} columns")]
    TooManyColumns {
        /// 1-based line.
        line: usize,
    },
    /// A line longer than [`MAX_LINE_BYTES`].
    #[error("line {line} is longer than {MAX_LINE_BYTES} bytes (no line end found): is this a table?")]
    LineTooLong {
        /// 1-based line.
        line: usize,
    },
    /// A line that is not UTF-8.
    #[error("line {line}, byte {byte}: not UTF-8 text")]
    NotUtf8 {
        /// 1-based line.
        line: usize,
        /// 1-based byte in the line.
        byte: usize,
    },
    /// A CSV quote that does not end on its line.
    #[error("line {line}, column {column}: a quoted cell does not end on its line (a row is one line)")]
    OpenQuote {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
    },
    /// Text after a closing CSV quote.
    #[error("line {line}, column {column}: text after the closing quote of a cell")]
    AfterQuote {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
    },
    /// A cell that is not a number.
    #[error("line {line}, column {column} (`{name}`): `{text}` is not a number (use digits, `nan`, `inf` or `-inf`)")]
    NotANumber {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The column's name.
        name: String,
        /// The text (at most 40 characters of it).
        text: String,
    },
    /// The input could not be read.
    #[error("cannot read the table")]
    Io(#[source] std::io::Error),
}

/// One row: every cell's text, and its line. A cell is read as a number only when asked
/// ([`TableReader::value`]), so that columns nobody reads may hold any text.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Row {
    /// The 1-based line the row was read from.
    pub line: usize,
    text: String,
    spans: Vec<(usize, usize)>,
}

impl Row {
    /// The number of cells.
    pub fn len(&self) -> usize {
        self.spans.len()
    }

    /// True if the row has no cell.
    pub fn is_empty(&self) -> bool {
        self.spans.is_empty()
    }

    /// Cell `c`'s text (unquoted), as read.
    pub fn text(&self, c: usize) -> &str {
        let (a, b) = self.spans[c];
        &self.text[a..b]
    }
}

/// A table read row by row from a [`BufRead`].
pub struct TableReader<R> {
    input: R,
    format: TableFormat,
    header: Vec<String>,
    columns: HashMap<String, usize>,
    /// The number of the last line read (1-based).
    line: usize,
    /// The bytes of the current line.
    buf: Vec<u8>,
    /// Cell spans of the current line.
    cells: Vec<(usize, usize)>,
    /// Unquoted text of the current line's cells (CSV; a cell without quotes is not copied).
    unquoted: String,
}

impl<R: BufRead> TableReader<R> {
    /// Reads the header of `input`, in `format` (or the format its header implies).
    pub fn new(input: R, format: Option<TableFormat>) -> Result<Self, TableError> {
        let mut r = TableReader {
            input,
            format: format.unwrap_or(TableFormat::Fld),
            header: Vec::new(),
            columns: HashMap::new(),
            line: 0,
            buf: Vec::new(),
            cells: Vec::new(),
            unquoted: String::new(),
        };
        if !r.next_line()? {
            return Err(TableError::Empty);
        }
        if format.is_none() {
            r.format = TableFormat::sniff(&r.buf);
        }
        let header_line = r.line;
        let (text, spans) = r.split()?;
        let mut header = Vec::with_capacity(spans.len());
        let mut columns = HashMap::with_capacity(spans.len());
        for (c, &(a, b)) in spans.iter().enumerate() {
            // Byte-order marks that begin the first name are dropped, as at the start of the
            // input: written back, that name starts the file.
            let cell = &text[a..b];
            let name = if c == 0 { cell.trim_start_matches('\u{feff}') } else { cell }.to_string();
            if name.is_empty() {
                return Err(TableError::EmptyName { line: header_line, column: c + 1 });
            }
            if columns.insert(name.clone(), c).is_some() {
                return Err(TableError::DuplicateColumn { line: header_line, name });
            }
            header.push(name);
        }
        r.header = header;
        r.columns = columns;
        Ok(r)
    }

    /// The format being read.
    pub fn format(&self) -> TableFormat {
        self.format
    }

    /// The column names, in order.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.get(name).copied()
    }

    /// Reads the next row into `row`; `false` at the end of the table.
    pub fn next_row(&mut self, row: &mut Row) -> Result<bool, TableError> {
        if !self.next_line()? {
            return Ok(false);
        }
        let line = self.line;
        let (text, spans) = split_line(self.format, line, &self.buf, &mut self.cells, &mut self.unquoted)?;
        if spans.len() != self.header.len() {
            return Err(TableError::Width { line, found: spans.len(), expected: self.header.len() });
        }
        row.line = line;
        row.text.clear();
        row.text.push_str(text);
        row.spans.clear();
        row.spans.extend_from_slice(spans);
        Ok(true)
    }

    /// Cell `c` of `row` as a number; an error names the line, the column and its name.
    pub fn value(&self, row: &Row, c: usize) -> Result<f64, TableError> {
        let cell = row.text(c);
        parse_number(cell).ok_or_else(|| TableError::NotANumber {
            line: row.line,
            column: c + 1,
            name: self.header[c].clone(),
            text: cell.chars().take(40).collect(),
        })
    }

    /// Reads the next line that is neither blank nor a comment into `buf` (without its line
    /// end); `false` at the end of the input. Byte-order marks at the start of a line before
    /// the header is read (the very start, or after blank or comment lines) is dropped: written
    /// back, the header starts the file, where a reader drops the mark too (a fuzz finding,
    /// `tests/fixtures/fuzz/table/bom_after_a_blank_line.fld`).
    fn next_line(&mut self) -> Result<bool, TableError> {
        loop {
            self.buf.clear();
            let before_header = self.header.is_empty();
            if !self.read_line()? {
                return Ok(false);
            }
            while before_header && self.buf.starts_with("\u{feff}".as_bytes()) {
                self.buf.drain(..3);
            }
            let trimmed = self.buf.trim_ascii();
            if !trimmed.is_empty() && trimmed[0] != b'#' {
                return Ok(true);
            }
        }
    }

    /// Appends one line of the input to `buf` (line end dropped), reading at most
    /// [`MAX_LINE_BYTES`] bytes of it; `false` if the input had ended.
    fn read_line(&mut self) -> Result<bool, TableError> {
        let mut any = false;
        loop {
            let available = match self.input.fill_buf() {
                Ok(b) => b,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(TableError::Io(e)),
            };
            if available.is_empty() {
                if any {
                    self.line += 1;
                }
                return Ok(any);
            }
            any = true;
            let (chunk, done) = match available.iter().position(|&b| b == b'\n') {
                Some(i) => (&available[..i], Some(i + 1)),
                None => (available, None),
            };
            if self.buf.len() + chunk.len() > MAX_LINE_BYTES {
                return Err(TableError::LineTooLong { line: self.line + 1 });
            }
            self.buf.extend_from_slice(chunk);
            let used = done.unwrap_or(chunk.len());
            self.input.consume(used);
            if done.is_some() {
                self.line += 1;
                if self.buf.last() == Some(&b'\r') {
                    self.buf.pop();
                }
                return Ok(true);
            }
        }
    }

    /// Splits the current line into cells: their text and spans into it.
    fn split(&mut self) -> Result<Cells<'_>, TableError> {
        split_line(self.format, self.line, &self.buf, &mut self.cells, &mut self.unquoted)
    }
}

/// A line's cells: the text, and each cell's span in it.
type Cells<'a> = (&'a str, &'a [(usize, usize)]);

/// Splits `buf` (line `line`) into cells: the text the spans point into (the line itself, or
/// for CSV its cells unquoted into `unquoted`) and the spans, in `cells`.
fn split_line<'a>(
    format: TableFormat,
    line: usize,
    buf: &'a [u8],
    cells: &'a mut Vec<(usize, usize)>,
    unquoted: &'a mut String,
) -> Result<Cells<'a>, TableError> {
    let text =
        std::str::from_utf8(buf).map_err(|e| TableError::NotUtf8 { line, byte: e.valid_up_to() + 1 })?;
    cells.clear();
    match format {
        TableFormat::Fld => {
            split_blanks(text, cells).ok_or(TableError::TooManyColumns { line })?;
            Ok((text, cells))
        }
        TableFormat::Csv => {
            unquoted.clear();
            split_csv(text, line, cells, unquoted)?;
            Ok((unquoted, cells))
        }
    }
}

/// The spans of the blank-separated cells of `text`; `None` past [`MAX_COLUMNS`] cells.
fn split_blanks(text: &str, cells: &mut Vec<(usize, usize)>) -> Option<()> {
    let bytes = text.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        while i < bytes.len() && bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        let start = i;
        while i < bytes.len() && !bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        if i > start {
            if cells.len() == MAX_COLUMNS {
                return None;
            }
            cells.push((start, i));
        }
    }
    Some(())
}

/// Splits one CSV line into `out` (each cell's text, unquoted and trimmed, one after the other)
/// and the cells' spans into `out`.
fn split_csv(
    text: &str,
    line: usize,
    cells: &mut Vec<(usize, usize)>,
    out: &mut String,
) -> Result<(), TableError> {
    let mut rest = text;
    loop {
        if cells.len() == MAX_COLUMNS {
            return Err(TableError::TooManyColumns { line });
        }
        let column = cells.len() + 1;
        let cell = rest.trim_start_matches([' ', '\t']);
        let start = out.len();
        let after = if let Some(quoted) = cell.strip_prefix('"') {
            let end = unquote(quoted, out).ok_or(TableError::OpenQuote { line, column })?;
            let after = quoted[end..].trim_start_matches([' ', '\t']);
            if !(after.is_empty() || after.starts_with(',')) {
                return Err(TableError::AfterQuote { line, column });
            }
            after
        } else {
            let end = cell.find(',').unwrap_or(cell.len());
            out.push_str(cell[..end].trim_end_matches([' ', '\t']));
            &cell[end..]
        };
        cells.push((start, out.len()));
        match after.strip_prefix(',') {
            Some(next) => rest = next,
            None => return Ok(()),
        }
    }
}

/// Appends the content of a quoted cell (`s` starts after its opening quote) to `out`; returns
/// the length of `s` up to and including the closing quote, `None` if there is none.
fn unquote(s: &str, out: &mut String) -> Option<usize> {
    let mut i = 0;
    loop {
        let q = s[i..].find('"')? + i;
        out.push_str(&s[i..q]);
        if s[q + 1..].starts_with('"') {
            out.push('"');
            i = q + 2;
        } else {
            return Some(q + 1);
        }
    }
}

/// A table written row by row, in one format.
pub struct TableWriter<W: Write> {
    out: W,
    format: TableFormat,
    line: String,
    /// Cells on the current line so far (a separator goes before every cell but the first,
    /// whatever the text of the cells before it: an empty first CSV cell is a cell).
    cells: usize,
}

impl<W: Write> TableWriter<W> {
    /// A writer of `format` onto `out`.
    pub fn new(out: W, format: TableFormat) -> Self {
        TableWriter { out, format, line: String::new(), cells: 0 }
    }

    /// Starts a line.
    pub fn begin(&mut self) {
        self.line.clear();
        self.cells = 0;
    }

    /// The separator before the next cell, if it is not the line's first.
    fn separate(&mut self) {
        if self.cells > 0 {
            self.line.push(match self.format {
                TableFormat::Fld => ' ',
                TableFormat::Csv => ',',
            });
        }
        self.cells += 1;
    }

    /// Appends a cell to the current line (quoted in CSV if it must be).
    pub fn cell(&mut self, text: &str) {
        self.separate();
        if self.format == TableFormat::Csv && needs_quotes(text) {
            self.line.push('"');
            self.line.push_str(&text.replace('"', "\"\""));
            self.line.push('"');
        } else {
            self.line.push_str(text);
        }
    }

    /// Appends a number in the shortest form that reads back exactly ([`format_number`]).
    pub fn number(&mut self, v: f64) {
        self.separate();
        let mut s = std::mem::take(&mut self.line);
        push_number(&mut s, v);
        self.line = s;
    }

    /// Ends the line and writes it (a CSV line of one empty cell as `""`, which a reader would
    /// otherwise skip as blank).
    pub fn end(&mut self) -> std::io::Result<()> {
        if self.line.is_empty() && self.format == TableFormat::Csv {
            self.line.push_str("\"\"");
        }
        self.line.push('\n');
        self.out.write_all(self.line.as_bytes())
    }

    /// Flushes the output.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }

    /// The output.
    pub fn into_inner(self) -> W {
        self.out
    }
}

/// Whether a CSV cell must be quoted: it holds a comma, a quote or a line end, starts with `#`
/// (it would read as a comment) or has blanks at an end (they would be trimmed).
fn needs_quotes(text: &str) -> bool {
    text.contains([',', '"', '\n', '\r'])
        || text.starts_with('#')
        || text.starts_with([' ', '\t'])
        || text.ends_with([' ', '\t'])
}

/// A number as fuzzylite writes them in datasets, and as Rust reads them: decimal or
/// scientific notation, or `nan` / `inf` / `-inf` / `+inf` / `infinity` in any case.
pub fn parse_number(t: &str) -> Option<f64> {
    t.parse().ok()
}

/// The shortest text that reads back to `v` exactly; `nan`, `inf`, `-inf` for the specials.
pub fn format_number(v: f64) -> String {
    let mut s = String::new();
    push_number(&mut s, v);
    s
}

/// Appends [`format_number`]`(v)` to `s`.
fn push_number(s: &mut String, v: f64) {
    use std::fmt::Write as _;
    if v.is_nan() {
        s.push_str("nan");
    } else if v.is_infinite() {
        s.push_str(if v > 0.0 { "inf" } else { "-inf" });
    } else {
        let _ = write!(s, "{v}");
    }
}

#[cfg(test)]
mod tests;
