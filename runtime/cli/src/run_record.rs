//! What a run folder records for a replay (`faac replay`), and the one reader of it: the
//! format `faac run` writes and `faac replay` and `faac report` read.
//!
//! The controller reads, each cycle, a [`StepInput`]: F_ext, x, R_EE, the F_d vector and x_r;
//! its sample time dt is its variant's. A run folder records all of it:
//!
//! - `trace.csv`, one row per cycle: F_ext (`f_x`, `f_y`, `f_z`), x (`x`, `y`, `z`), the F_d
//!   vector (`f_d_x`, `f_d_y`, `f_d_z`), x_r (`x_r`, `y_r`, `z_r`), the phase, and what the
//!   controller answered (x_c, the applied parameters, the tank, contact). Every number is
//!   written in Rust's shortest round-trip form, so it reads back as the very `f64` logged.
//! - [`RECORD_FILE`] (`replay.json`): what the first cycle fixed for the whole run (the start
//!   position x0 and R_EE, which is constant over a run: the task's orientation or the robot's
//!   start orientation), dt, the variant, the phases, and where the rules are.
//! - [`CONFIG_FILE`] (`run.toml`): the run configuration as given; with `faac run --rules
//!   FILE`, the rules file's text as `replay-rules.<its extension>` ([`rules_file_name`]).
//!
//! The controller is built once, at the first cycle, and is never reset afterwards: a phase
//! change changes only the F_d vector and x_r it is given, which the trace records. JSON
//! numbers round-trip exactly too (serde_json writes the shortest form and reads it back with
//! `float_roundtrip`).
//!
//! Reading is bounded: [`MAX_RECORD_BYTES`] for `replay.json`, `MAX_LINE` (64 KiB) per trace row;
//! every fault is a positioned [`RecordError`] (file, line, column, the text, a hint).

use std::path::{Path, PathBuf};

use faac_control::controller::StepInput;
use faac_ur::robot::task::{column_index, RowError, TraceRow, TraceRows};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// The record of a run for a replay, beside `trace.csv`.
pub const RECORD_FILE: &str = "replay.json";
/// The run configuration, copied into the run folder.
pub const CONFIG_FILE: &str = "run.toml";
/// The trace.
pub const TRACE_FILE: &str = "trace.csv";
/// The largest `replay.json` read, bytes.
pub const MAX_RECORD_BYTES: u64 = 1 << 20;
/// The format version [`RunRecord::format`] this module writes and reads (2: `trace.csv`
/// gained the tank gates `beta_r`, `beta_f`, `beta_m` after `tank`; a format-1 run is refused
/// with its version, since its trace lacks them).
pub const FORMAT: u32 = 2;

/// One phase of the run as it was scheduled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhaseRecord {
    /// Name.
    pub name: String,
    /// First cycle.
    pub start: u64,
    /// Length in cycles.
    pub cycles: u64,
    /// F_d applied.
    pub contact: bool,
}

/// `replay.json`: what a replay needs besides the trace (module doc).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// [`FORMAT`].
    pub format: u32,
    /// The variant the run ran.
    pub controller: String,
    /// The rules file in the folder the variant came from (`faac run --rules`), or `None`
    /// for the compiled variants of the `faac` that ran.
    pub rules: Option<String>,
    /// The `faac` version that ran.
    pub faac_version: String,
    /// dt, the controller's sample time (= the robot's period), s.
    pub sample_time: f64,
    /// The position the controller was built at (the first row's x), m.
    pub x0: [f64; 3],
    /// The tool orientation commanded throughout (rotation vector).
    pub rotation: [f64; 3],
    /// R_EE as the controller got it (rows).
    pub r_ee: [[f64; 3]; 3],
    /// Rows of `trace.csv` (records written).
    pub records: u64,
    /// The phases.
    pub phases: Vec<PhaseRecord>,
    /// The command line's arguments that shaped the run beside `run.toml` (the robot, the
    /// overrides of the file's `[robot]` section, `--rules`, real time), as `faac run` takes
    /// them: `run.toml` is the file as given, and this says what the command line changed.
    /// Empty in records written before it existed.
    #[serde(default)]
    pub command_line: Vec<String>,
}

impl RunRecord {
    /// R_EE as a matrix.
    pub fn r_ee(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| self.r_ee[i][j])
    }
}

/// The file name a run gives the copy of its rules file `original` (its extension kept, which
/// chooses the format: `.fz`, `.fll`, `.fis`).
pub fn rules_file_name(original: &Path) -> String {
    match original.extension().and_then(|e| e.to_str()) {
        Some(ext) if !ext.is_empty() && ext.chars().all(|c| c.is_ascii_alphanumeric()) => {
            format!("replay-rules.{ext}")
        }
        _ => "replay-rules.fz".into(),
    }
}

/// A run folder that cannot be replayed: where, what and what to do.
#[derive(Debug)]
pub struct RecordError {
    /// The file.
    pub file: PathBuf,
    /// Line, from 1 (1 for a file that is missing or unreadable as a whole).
    pub line: u64,
    /// Column in characters, from 1.
    pub column: u64,
    /// What is wrong.
    pub message: String,
    /// The line's text (empty for a file-level fault).
    pub text: String,
    /// What to do.
    pub hint: String,
}

impl std::fmt::Display for RecordError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}: {}", self.file.display(), self.line, self.column, self.message)?;
        if !self.text.is_empty() {
            write!(f, "\n    {}", self.text)?;
        }
        write!(f, "\n    hint: {}", self.hint)
    }
}

impl std::error::Error for RecordError {}

impl RecordError {
    fn file(file: &Path, message: impl Into<String>, hint: impl Into<String>) -> Self {
        Self {
            file: file.into(),
            line: 1,
            column: 1,
            message: message.into(),
            text: String::new(),
            hint: hint.into(),
        }
    }
}

/// The hint for a folder that is not a run's.
const NOT_A_RUN: &str = "give the folder `faac run` wrote (out/runs/<UTC time>, or its --out), written by a faac that records replays";

/// Reads `dir/replay.json` (at most [`MAX_RECORD_BYTES`]), checked.
pub fn read_record(dir: &Path) -> Result<RunRecord, RecordError> {
    let path = dir.join(RECORD_FILE);
    let bytes = crate::out_dir::read_bounded(&path, MAX_RECORD_BYTES)
        .map_err(|e| RecordError::file(&path, e.to_string(), NOT_A_RUN))?;
    let text = String::from_utf8_lossy(crate::out_dir::strip_bom(&bytes));
    let record: RunRecord = serde_json::from_str(&text).map_err(|e| {
        let line_text = text.lines().nth(e.line().saturating_sub(1)).unwrap_or("").to_string();
        RecordError {
            file: path.clone(),
            line: e.line() as u64,
            column: e.column() as u64,
            message: format!("not a run record: {e}"),
            text: line_text,
            hint: "replay.json is written by `faac run`; was it edited or cut?".into(),
        }
    })?;
    check_record(&path, &record)?;
    Ok(record)
}

/// The record's own consistency: the format, a positive dt, finite start values.
fn check_record(path: &Path, r: &RunRecord) -> Result<(), RecordError> {
    if r.format != FORMAT {
        let msg = format!("format {} (this faac reads format {FORMAT})", r.format);
        return Err(RecordError::file(path, msg, "replay it with the faac version that recorded it"));
    }
    let finite = r.x0.iter().chain(&r.rotation).chain(r.r_ee.iter().flatten()).all(|v| v.is_finite());
    if !(r.sample_time.is_finite() && r.sample_time > 0.0 && finite) {
        return Err(RecordError::file(
            path,
            "sample_time, x0, rotation or r_ee is not finite (or dt <= 0)",
            NOT_A_RUN,
        ));
    }
    if let Some(rules) = &r.rules {
        let plain = Path::new(rules).file_name().is_some_and(|n| n == rules.as_str());
        if !plain {
            return Err(RecordError::file(
                path,
                format!("rules = {rules:?} is not a file name in the folder"),
                NOT_A_RUN,
            ));
        }
    }
    Ok(())
}

/// The trace's columns a replay reads and compares, by name.
#[derive(Debug, Clone, Copy)]
struct Columns {
    f_ext: [usize; 3],
    x: [usize; 3],
    f_d: [usize; 3],
    x_r: [usize; 3],
    cycle: usize,
}

fn col(name: &str) -> usize {
    column_index(name).unwrap_or_else(|| unreachable!("{name} is a trace column"))
}

impl Columns {
    fn new() -> Self {
        let three = |a: &str, b: &str, c: &str| [col(a), col(b), col(c)];
        Self {
            f_ext: three("f_x", "f_y", "f_z"),
            x: three("x", "y", "z"),
            f_d: three("f_d_x", "f_d_y", "f_d_z"),
            x_r: three("x_r", "y_r", "z_r"),
            cycle: col("cycle"),
        }
    }
}

/// The recorded rows of a run, one at a time (bounded memory: one row), as the controller's
/// inputs and the row itself.
#[derive(Debug)]
pub struct RecordedRows {
    rows: TraceRows,
    row: TraceRow,
    columns: Columns,
    r_ee: Matrix3<f64>,
    path: PathBuf,
    expected: u64,
    x0: [f64; 3],
}

impl RecordedRows {
    /// Opens `dir/trace.csv` for the run `record`.
    pub fn open(dir: &Path, record: &RunRecord) -> Result<Self, RecordError> {
        let path = dir.join(TRACE_FILE);
        if std::fs::symlink_metadata(&path).is_ok_and(|m| m.file_type().is_symlink()) {
            return Err(RecordError::file(
                &path,
                "a symbolic link: refusing to follow it",
                "give the real run folder",
            ));
        }
        let rows = TraceRows::open(&path).map_err(|e| {
            RecordError::file(&path, e.to_string(), "the trace starts with the header `faac run` writes")
        })?;
        Ok(Self {
            rows,
            row: TraceRow::default(),
            columns: Columns::new(),
            r_ee: record.r_ee(),
            path,
            expected: record.records,
            x0: record.x0,
        })
    }

    /// The next row's controller input and the row (its values by [`column_index`]);
    /// `Ok(None)` after the last. A row out of order, a row beyond or short of the record's
    /// count, and every row [`TraceRows`] refuses are positioned errors.
    pub fn next_input(&mut self) -> Result<Option<(StepInput, &TraceRow)>, RecordError> {
        let read = self.rows.next_row(&mut self.row).map_err(|e| self.row_error(&e))?;
        let n = self.rows.rows;
        if !read {
            if n != self.expected {
                let msg = format!("{n} rows, but replay.json records {} written", self.expected);
                return Err(self.at(n + 2, msg, "the trace is cut short: copy the whole run folder"));
            }
            return Ok(None);
        }
        if n > self.expected {
            let msg = format!("row {n} beyond the {} rows replay.json records", self.expected);
            return Err(self.at(n + 1, msg, "the trace and replay.json are of different runs"));
        }
        let c = self.columns;
        #[allow(clippy::cast_precision_loss, reason = "row counts far below 2^52")]
        if self.row.at(c.cycle) != (n - 1) as f64 {
            let msg = format!("cycle {} where cycle {} was due", self.row.at(c.cycle), n - 1);
            return Err(self.at(n + 1, msg, "rows are missing or out of order: the trace was edited"));
        }
        let v = |i: [usize; 3]| Vector3::new(self.row.at(i[0]), self.row.at(i[1]), self.row.at(i[2]));
        if n == 1 && v(c.x).iter().zip(&self.x0).any(|(a, b)| a.to_bits() != b.to_bits()) {
            let msg = format!(
                "the first row's x {:?} is not replay.json's x0 {:?}",
                [v(c.x).x, v(c.x).y, v(c.x).z],
                self.x0
            );
            return Err(self.at(2, msg, "the trace and replay.json are of different runs"));
        }
        let input = StepInput { f_ext: v(c.f_ext), x: v(c.x), r_ee: self.r_ee, f_d: v(c.f_d), x_r: v(c.x_r) };
        Ok(Some((input, &self.row)))
    }

    fn at(&self, line: u64, message: String, hint: &str) -> RecordError {
        RecordError {
            file: self.path.clone(),
            line,
            column: 1,
            message,
            text: String::new(),
            hint: hint.into(),
        }
    }

    /// A [`TraceRows`] error as a [`RecordError`] (positioned when it is a [`RowError`]).
    fn row_error(&self, e: &std::io::Error) -> RecordError {
        match e.get_ref().and_then(|r| r.downcast_ref::<RowError>()) {
            Some(r) => RecordError {
                file: r.path.clone(),
                line: r.line,
                column: r.column,
                message: r.message.clone(),
                text: r.text.clone(),
                hint: r.hint.clone(),
            },
            None => self.at(self.rows.rows + 2, format!("cannot read: {e}"), "is the file readable?"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faac_ur::robot::task::{COLUMNS, CSV_HEADER};
    use proptest::prelude::*;

    fn record(records: u64) -> RunRecord {
        RunRecord {
            format: FORMAT,
            controller: "faac".into(),
            rules: None,
            faac_version: "test".into(),
            sample_time: 0.002,
            x0: [0.25; 3],
            rotation: [0.0, std::f64::consts::PI, 0.0],
            r_ee: [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]],
            records,
            phases: vec![PhaseRecord { name: "p".into(), start: 0, cycles: records, contact: true }],
            command_line: vec!["--robot".into(), "127.0.0.1".into(), "--timing".into(), "simulator".into()],
        }
    }

    /// A row of cycle `k`: every number 0.25, the phase `p`.
    fn row(k: u64) -> String {
        COLUMNS
            .iter()
            .map(|c| match *c {
                "cycle" => k.to_string(),
                "phase_name" => "p".into(),
                _ => "0.25".into(),
            })
            .collect::<Vec<_>>()
            .join(",")
    }

    /// A run folder with `record` and the trace `csv`; every input of every row it replays.
    fn read(record: &RunRecord, csv: &[u8]) -> Result<Vec<StepInput>, RecordError> {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join(RECORD_FILE), serde_json::to_string(record).unwrap()).unwrap();
        std::fs::write(dir.path().join(TRACE_FILE), csv).unwrap();
        let r = read_record(dir.path())?;
        assert_eq!(&r, record, "replay.json reads back as written");
        let mut rows = RecordedRows::open(dir.path(), &r)?;
        let mut all = Vec::new();
        while let Some((input, _)) = rows.next_input()? {
            all.push(input);
        }
        Ok(all)
    }

    fn trace(rows: impl IntoIterator<Item = String>) -> String {
        let mut s = format!("{CSV_HEADER}\n");
        for r in rows {
            s.push_str(&r);
            s.push('\n');
        }
        s
    }

    #[test]
    fn a_whole_trace_reads_back_as_the_controllers_inputs() {
        let inputs = read(&record(3), trace((0..3).map(row)).as_bytes()).unwrap();
        assert_eq!(inputs.len(), 3);
        assert_eq!(inputs[2].f_ext, Vector3::new(0.25, 0.25, 0.25));
        assert_eq!(inputs[0].r_ee, record(3).r_ee());
    }

    #[test]
    fn every_fault_is_positioned_with_a_hint() {
        let err = |rec: &RunRecord, csv: String| read(rec, csv.as_bytes()).unwrap_err().to_string();
        let path_line = |e: &str, at: &str| {
            assert!(e.contains(&format!("trace.csv:{at}: ")) && e.contains("hint: "), "{e}")
        };
        // A row short of the record's count, and one too many.
        path_line(&err(&record(4), trace((0..3).map(row))), "5:1");
        path_line(&err(&record(2), trace((0..3).map(row))), "4:1");
        // Out of order.
        path_line(&err(&record(3), trace([0, 2, 1].map(row))), "3:1");
        // A field missing, at the end of the line.
        let short = row(1).rsplit_once(',').unwrap().0.to_string();
        let e = err(&record(2), trace([row(0), short.clone()]));
        path_line(&e, &format!("3:{}", short.len() + 1));
        assert!(e.contains("no column `compute_s`") && e.contains(&short), "{e}");
        // Not UTF-8, at its byte's character.
        let mut bytes = trace([row(0)]).into_bytes();
        let at = CSV_HEADER.len() + 3;
        bytes[at] = 0xff;
        let e = read(&record(1), &bytes).unwrap_err().to_string();
        path_line(&e, "2:3");
        // x0 that is not the first row's x.
        let mut other = record(1);
        other.x0 = [0.5; 3];
        path_line(&err(&other, trace([row(0)])), "2:1");
        // Another format, a rules name that leaves the folder.
        let mut f = record(1);
        f.format = 7;
        assert!(err(&f, trace([row(0)])).contains("replay.json:1:1: format 7"));
        let mut f = record(1);
        f.rules = Some("../x.fz".into());
        assert!(err(&f, trace([row(0)])).contains("is not a file name in the folder"));
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
        /// Any bytes after the header (a damaged trace) give rows or a positioned error, never
        /// a panic; a valid trace with one byte changed likewise.
        #[test]
        fn damaged_traces_never_panic(tail in proptest::collection::vec(any::<u8>(), 0..400), at in 0usize..2000, byte in any::<u8>()) {
            let mut bytes = format!("{CSV_HEADER}\n").into_bytes();
            bytes.extend(&tail);
            if let Err(e) = read(&record(2), &bytes) {
                prop_assert!(e.to_string().contains("hint: "));
            }
            let mut valid = trace((0..3).map(row)).into_bytes();
            let i = at % valid.len();
            valid[i] = byte;
            if let Err(e) = read(&record(3), &valid) {
                prop_assert!(e.line >= 1 && e.column >= 1 && !e.hint.is_empty());
            }
        }
    }
}
