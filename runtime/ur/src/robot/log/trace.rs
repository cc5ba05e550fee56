//! `trace.csv`: the one place that writes a record as a CSV line and reads a column back.
//!
//! Numbers are written with `{}` (the shortest text that parses back to the same `f64`;
//! NaN as `NaN`, ∞ as `inf`), so a column read back with [`TraceColumn`] holds the very values
//! the loop logged, bit for bit.

use std::cell::RefCell;
use std::io::{BufRead, BufReader, Read, Write};
use std::ops::Range;
use std::path::PathBuf;
use std::rc::Rc;

use super::super::task::Record;

/// The header line of `trace.csv` ([`COLUMNS`] joined by commas).
pub const CSV_HEADER: &str = "cycle,t,timestamp,phase,phase_name,f_d,f_d_x,f_d_y,f_d_z,f,f_x,f_y,f_z,x,y,z,x_r,y_r,z_r,x_c,y_c,z_c,lambda_m3,lambda_d3,lambda_k3,r_md,lambda_s,tank,beta_r,beta_f,beta_m,in_contact,missed,period_s,compute_s";

/// The columns of `trace.csv`, in order. Every column is a number but `phase_name`.
pub const COLUMNS: [&str; 35] = [
    "cycle",
    "t",
    "timestamp",
    "phase",
    "phase_name",
    "f_d",
    "f_d_x",
    "f_d_y",
    "f_d_z",
    "f",
    "f_x",
    "f_y",
    "f_z",
    "x",
    "y",
    "z",
    "x_r",
    "y_r",
    "z_r",
    "x_c",
    "y_c",
    "z_c",
    "lambda_m3",
    "lambda_d3",
    "lambda_k3",
    "r_md",
    "lambda_s",
    "tank",
    "beta_r",
    "beta_f",
    "beta_m",
    "in_contact",
    "missed",
    "period_s",
    "compute_s",
];

/// The index of column `name` in [`COLUMNS`].
pub fn column_index(name: &str) -> Option<usize> {
    COLUMNS.iter().position(|c| *c == name)
}

/// A phase name as the trace writes it: `,`, `"` and control characters replaced by `_`, so
/// that the line splits on commas (`faac run` refuses such names in its config anyway).
pub fn phase_label(name: &str) -> std::borrow::Cow<'_, str> {
    if name.chars().any(|c| c == ',' || c == '"' || c.is_control()) {
        name.chars().map(|c| if c == ',' || c == '"' || c.is_control() { '_' } else { c }).collect()
    } else {
        name.into()
    }
}

/// Appends `r` as one CSV line; `phases` names the phases (a phase index beyond it is written
/// with an empty name).
pub fn write_csv(w: &mut impl Write, r: &Record, phases: &[String]) -> std::io::Result<()> {
    let name = phases.get(r.phase).map_or(std::borrow::Cow::Borrowed(""), |n| phase_label(n));
    let v = &r.f_d_vector;
    write!(
        w,
        "{},{},{},{},{name},{},{},{},{},{},",
        r.cycle, r.t, r.timestamp, r.phase, r.f_d, v[0], v[1], v[2], r.f
    )?;
    for a in [&r.f_ext, &r.x, &r.x_r, &r.out.x_c.into()] {
        write!(w, "{},{},{},", a[0], a[1], a[2])?;
    }
    let o = &r.out;
    writeln!(
        w,
        "{},{},{},{},{},{},{},{},{},{},{},{},{}",
        o.lambda_m3,
        o.lambda_d3,
        o.lambda_k3,
        o.r_md,
        o.lambda_s,
        o.tank,
        o.beta_r,
        o.beta_f,
        o.beta_m,
        u8::from(o.in_contact),
        r.missed,
        r.period,
        r.compute
    )
}

/// The longest line of `trace.csv` read back, bytes (a line of 35 numbers and a phase name is
/// under 1 KiB).
pub const MAX_LINE: usize = 64 * 1024;

/// A line of a trace file that cannot be a row: where (the column in characters, from 1), what,
/// and the line's text as it can be shown.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LineFault {
    /// Column in characters, from 1.
    pub column: u64,
    /// What is wrong.
    pub message: String,
    /// The line's text (lossy where it is not UTF-8; its first 80 bytes when too long).
    pub text: String,
}

/// Reads one line of at most [`MAX_LINE`] bytes into `buf` and returns it without its line
/// end: `Ok(None)` at the end of the file, `Err(Ok(fault))` for a line that is too long, not
/// UTF-8 or cut short with no newline, `Err(Err(e))` for a read failure. The one line reader
/// of every trace reader (`TraceRows` here, `faac report`'s by-name reader).
pub fn read_line<'b>(
    reader: &mut impl BufRead,
    buf: &'b mut Vec<u8>,
) -> Result<Option<&'b str>, Result<LineFault, std::io::Error>> {
    buf.clear();
    let n = reader.take(MAX_LINE as u64 + 1).read_until(b'\n', buf).map_err(Err)?;
    if n == 0 {
        return Ok(None);
    }
    let fault = |column: usize, message: String, text: String| {
        Err(Ok(LineFault { column: column as u64, message, text }))
    };
    if n > MAX_LINE {
        let head = String::from_utf8_lossy(&buf[..80]);
        return fault(1, format!("line longer than {MAX_LINE} bytes"), format!("{head}…"));
    }
    let text = match std::str::from_utf8(buf) {
        Ok(t) => t,
        Err(e) => {
            let column = String::from_utf8_lossy(&buf[..e.valid_up_to()]).chars().count() + 1;
            let shown = String::from_utf8_lossy(buf).trim_end().to_string();
            return fault(column, "not UTF-8".into(), shown);
        }
    };
    if !text.ends_with('\n') {
        let column = text.chars().count() + 1;
        return fault(column, "the last line is cut short (no newline)".into(), text.to_string());
    }
    Ok(Some(text.trim_end_matches(['\n', '\r'])))
}

/// One row of `trace.csv` read back: every numeric column by its [`COLUMNS`] index (the
/// `phase_name` slot holds NaN), and the phase name.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TraceRow {
    /// The numbers, by column index.
    pub values: Vec<f64>,
    /// The `phase_name` column.
    pub phase_name: String,
}

impl TraceRow {
    /// The value of column `i` (a [`column_index`]).
    pub fn at(&self, i: usize) -> f64 {
        self.values.get(i).copied().unwrap_or(f64::NAN)
    }
}

/// Every row of a `trace.csv`, one at a time into a row the caller keeps (no allocation per
/// row once the row's buffers have grown): a 1 MiB read buffer and one line of at most
/// [`MAX_LINE`] bytes.
#[derive(Debug)]
pub struct TraceRows {
    reader: BufReader<std::fs::File>,
    line: Vec<u8>,
    /// Data rows read so far.
    pub rows: u64,
    path: PathBuf,
}

impl TraceRows {
    /// Opens `path`, whose header must be [`CSV_HEADER`].
    pub fn open(path: impl Into<PathBuf>) -> std::io::Result<Self> {
        let path = path.into();
        let mut reader = BufReader::with_capacity(1 << 20, std::fs::File::open(&path)?);
        let mut header = Vec::new();
        (&mut reader).take(MAX_LINE as u64).read_until(b'\n', &mut header)?;
        if std::str::from_utf8(&header).map(str::trim_end) != Ok(CSV_HEADER) {
            return Err(invalid(format!("{} does not start with the trace header", path.display())));
        }
        Ok(Self { reader, line: Vec::new(), rows: 0, path })
    }

    /// Reads the next row into `row`; `false` at the end of the file. A line that is not a
    /// row of the trace (too long, not UTF-8, a field missing or not a number, a field too
    /// many, cut short with no newline) is an error positioned as `FILE:LINE:COLUMN` (the
    /// header is line 1; the column counts characters from 1), with the line's text and a hint.
    pub fn next_row(&mut self, row: &mut TraceRow) -> std::io::Result<bool> {
        let line = self.rows + 2;
        let at = |column: usize, what: &str, text: &str, hint: &str| {
            let e = RowError {
                path: self.path.clone(),
                line,
                column: column as u64,
                message: what.into(),
                text: text.into(),
                hint: hint.into(),
            };
            std::io::Error::new(std::io::ErrorKind::InvalidData, e)
        };
        let text = match read_line(&mut self.reader, &mut self.line) {
            Ok(Some(text)) => text,
            Ok(None) => return Ok(false),
            Err(Ok(f)) => return Err(at(f.column as usize, &f.message, &f.text, CUT_HINT)),
            Err(Err(e)) => return Err(e),
        };
        row.values.clear();
        row.phase_name.clear();
        let mut fields = text.split(',');
        let mut column = 1;
        for name in COLUMNS {
            let Some(field) = fields.next() else {
                let what = format!("no column `{name}` (a row has {} fields)", COLUMNS.len());
                return Err(at(text.chars().count() + 1, &what, text, CUT_HINT));
            };
            if name == "phase_name" {
                row.phase_name.push_str(field);
                row.values.push(f64::NAN);
            } else {
                let v = field.parse::<f64>().map_err(|_| {
                    let what = format!("`{name}` = `{field}` is not a number");
                    at(column, &what, text, "trace.csv numbers are Rust's shortest form (`0.1`, `NaN`, `inf`); was the file edited?")
                })?;
                row.values.push(v);
            }
            column += field.chars().count() + 1;
        }
        if fields.next().is_some() {
            let what = format!("more than {} fields", COLUMNS.len());
            return Err(at(column, &what, text, "is this the trace.csv of another faac version?"));
        }
        self.rows += 1;
        Ok(true)
    }
}

/// A row of `trace.csv` that [`TraceRows`] refuses, positioned (the `io::Error` of
/// [`TraceRows::next_row`] holds one: `e.get_ref()` and `downcast_ref`).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}:{line}:{column}: {message}\n    {text}\n    hint: {hint}", path.display())]
pub struct RowError {
    /// The file.
    pub path: PathBuf,
    /// Line, from 1 (the header).
    pub line: u64,
    /// Column in characters, from 1.
    pub column: u64,
    /// What is wrong.
    pub message: String,
    /// The line's text.
    pub text: String,
    /// What to do.
    pub hint: String,
}

/// The hint of a row cut short or garbled.
const CUT_HINT: &str =
    "the trace was cut or damaged (a full disk, a copy that stopped); a run writes whole lines only";

fn invalid(message: String) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidData, message)
}

/// One numeric column of rows `rows` of a `trace.csv`, read from disk every time it is
/// iterated: a re-iterable source of exactly `rows.len()` values in bounded memory (a 1 MiB
/// read buffer and one line), for metrics that take several passes.
///
/// A read or parse failure yields NaN for the rest of the pass and is kept: check
/// [`TraceColumn::take_error`] after use.
#[derive(Debug, Clone)]
pub struct TraceColumn {
    path: PathBuf,
    column: usize,
    rows: Range<u64>,
    error: Rc<RefCell<Option<std::io::Error>>>,
}

impl TraceColumn {
    /// Column `name` (a [`CSV_HEADER`] name) of data rows `rows` (0 = the first record) of the
    /// file at `path`; the file's header must be [`CSV_HEADER`].
    pub fn new(path: impl Into<PathBuf>, name: &str, rows: Range<u64>) -> std::io::Result<Self> {
        let path = path.into();
        let column = CSV_HEADER.split(',').position(|c| c == name).ok_or_else(|| {
            std::io::Error::new(std::io::ErrorKind::InvalidInput, format!("trace.csv has no column {name}"))
        })?;
        let mut header = String::new();
        BufReader::new(std::fs::File::open(&path)?).read_line(&mut header)?;
        if header.trim_end() != CSV_HEADER {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("{} does not start with the trace header", path.display()),
            ));
        }
        Ok(Self { path, column, rows, error: Rc::new(RefCell::new(None)) })
    }

    /// The first read or parse error of any pass so far, if any (and forgets it).
    pub fn take_error(&self) -> Option<std::io::Error> {
        self.error.borrow_mut().take()
    }
}

impl IntoIterator for TraceColumn {
    type Item = f64;
    type IntoIter = TraceIter;

    fn into_iter(self) -> TraceIter {
        #[allow(clippy::cast_possible_truncation, reason = "row counts of one run")]
        let left = (self.rows.end.saturating_sub(self.rows.start)) as usize;
        let mut it =
            TraceIter { reader: None, line: Vec::new(), column: self.column, left, error: self.error };
        let opened = std::fs::File::open(&self.path).and_then(|f| {
            let mut r = BufReader::with_capacity(1 << 20, f);
            // The header, then the rows before the first one wanted.
            for _ in 0..=self.rows.start {
                let mut skip = Vec::new();
                if r.read_until(b'\n', &mut skip)? == 0 {
                    return Err(short_file());
                }
            }
            Ok(r)
        });
        match opened {
            Ok(r) => it.reader = Some(r),
            Err(e) => it.fail(e),
        }
        it
    }
}

fn short_file() -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::UnexpectedEof, "trace.csv has fewer rows than the run wrote")
}

/// A pass over a [`TraceColumn`].
#[derive(Debug)]
pub struct TraceIter {
    reader: Option<BufReader<std::fs::File>>,
    line: Vec<u8>,
    column: usize,
    left: usize,
    error: Rc<RefCell<Option<std::io::Error>>>,
}

impl TraceIter {
    fn fail(&mut self, e: std::io::Error) {
        self.reader = None;
        self.error.borrow_mut().get_or_insert(e);
    }

    fn read(&mut self) -> std::io::Result<f64> {
        let Some(r) = self.reader.as_mut() else { return Ok(f64::NAN) };
        self.line.clear();
        if r.read_until(b'\n', &mut self.line)? == 0 {
            return Err(short_file());
        }
        let field = self.line.split(|&b| b == b',' || b == b'\n').nth(self.column).unwrap_or_default();
        std::str::from_utf8(field).ok().and_then(|s| s.parse().ok()).ok_or_else(|| {
            std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "trace.csv: not a number in column {}: {:?}",
                    self.column,
                    String::from_utf8_lossy(field)
                ),
            )
        })
    }
}

impl Iterator for TraceIter {
    type Item = f64;

    fn next(&mut self) -> Option<f64> {
        if self.left == 0 {
            return None;
        }
        self.left -= 1;
        match self.read() {
            Ok(v) => Some(v),
            Err(e) => {
                self.fail(e);
                Some(f64::NAN)
            }
        }
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.left, Some(self.left))
    }
}

impl ExactSizeIterator for TraceIter {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_is_the_columns() {
        assert_eq!(CSV_HEADER, COLUMNS.join(","));
        assert_eq!(phase_label("polish, pass \"1\"\n"), "polish_ pass _1__");
        assert_eq!(phase_label("approach"), "approach");
    }
}
