//! `trace.csv`: the one place that writes a record as a CSV line and reads a column back.
//!
//! Numbers are written with `{}` (the shortest text that parses back to the same `f64`;
//! NaN as `NaN`, ∞ as `inf`), so a column read back with [`TraceColumn`] holds the very values
//! the loop logged, bit for bit.

use std::cell::RefCell;
use std::io::{BufRead, BufReader, Write};
use std::ops::Range;
use std::path::PathBuf;
use std::rc::Rc;

use super::super::task::Record;

/// The header line of `trace.csv`.
pub const CSV_HEADER: &str = "cycle,t,timestamp,phase,f_d,f,f_x,f_y,f_z,x,y,z,x_r,y_r,z_r,x_c,y_c,z_c,lambda_m3,lambda_d3,lambda_k3,r_md,lambda_s,tank,in_contact,missed,period_s,compute_s";

/// Appends `r` as one CSV line.
pub fn write_csv(w: &mut impl Write, r: &Record) -> std::io::Result<()> {
    writeln!(
        w,
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        r.cycle,
        r.t,
        r.timestamp,
        r.phase,
        r.f_d,
        r.f,
        r.f_ext[0],
        r.f_ext[1],
        r.f_ext[2],
        r.x[0],
        r.x[1],
        r.x[2],
        r.x_r[0],
        r.x_r[1],
        r.x_r[2],
        r.out.x_c[0],
        r.out.x_c[1],
        r.out.x_c[2],
        r.out.lambda_m3,
        r.out.lambda_d3,
        r.out.lambda_k3,
        r.out.r_md,
        r.out.lambda_s,
        r.out.tank,
        u8::from(r.out.in_contact),
        r.missed,
        r.period,
        r.compute
    )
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
