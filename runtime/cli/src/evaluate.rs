//! `faac eval` without the terminal: a table streamed in, the same table with the outputs
//! computed streamed out, in constant memory whatever the number of rows.
//!
//! The rules, in the words of the command's help:
//! - Columns that name the system's inputs are read; a missing input column is an error that
//!   names it. Columns that name its outputs are replaced by the computed values. Outputs the
//!   header does not name are appended at the end, in declaration order, so that a table of
//!   inputs alone gets its outputs. Every other column goes out as it came in ([`Layout`]).
//! - Rows are evaluated in order on one engine, as fuzzylite processes a dataset, so that
//!   `lock previous` sees the row before. They are read, evaluated and written [`CHUNK`] rows at a
//!   time: an engine ([`Batch`]) gets a block of rows per call (the compiled engine's library
//!   call is per block, not per row).
//! - An output is NaN where no rule fires, unless it declares a default.
//! - With a tolerance, the output columns of the input table are the expected values: each
//!   output's worst error, relative to its range, is reported, and exceeding the tolerance is a
//!   failure ([`Check::passed`]).
//! - A row the reader refuses (a cell that is not a number, a short row) stops the run with an
//!   error naming its line; the rows before it have been written.

use std::io::{BufRead, Write};

use faac_dsl::ir::System;

use crate::table::{Row, TableError, TableReader, TableWriter};

/// Rows per block handed to an engine.
pub const CHUNK: usize = 1024;

/// An engine that evaluates blocks of rows in order, carrying its state from row to row.
pub trait Batch {
    /// Evaluates `rows` rows: `inputs` holds `rows × n` values (row after row, inputs in the
    /// system's declaration order), `outputs` receives `rows × m`.
    fn process(&mut self, inputs: &[f64], outputs: &mut [f64], rows: usize) -> Result<(), String>;
}

/// The reference evaluator as a [`Batch`].
pub struct Reference<'s> {
    engine: faac_dsl::eval::Evaluator<'s>,
    n: usize,
    m: usize,
}

impl<'s> Reference<'s> {
    /// A fresh reference engine for `system`.
    pub fn new(system: &'s System) -> Self {
        Reference {
            engine: faac_dsl::eval::Evaluator::new(system),
            n: system.inputs.len(),
            m: system.outputs.len(),
        }
    }
}

impl Batch for Reference<'_> {
    fn process(&mut self, inputs: &[f64], outputs: &mut [f64], rows: usize) -> Result<(), String> {
        for r in 0..rows {
            let y = self.engine.infer(&inputs[r * self.n..(r + 1) * self.n]);
            outputs[r * self.m..(r + 1) * self.m].copy_from_slice(y);
        }
        Ok(())
    }
}

/// One output's comparison with the expected column.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputCheck {
    /// The output's name.
    pub name: String,
    /// The largest |computed − expected| / range (∞ where one is NaN and the other not).
    pub worst: f64,
    /// The 1-based data row of the worst error (0 if every row agrees exactly).
    pub worst_row: usize,
    /// The line of that row in the input (0 if every row agrees exactly).
    pub worst_line: usize,
    /// Rows compared.
    pub rows: usize,
    /// Rows whose error exceeds the tolerance.
    pub beyond: usize,
    /// The range the errors are divided by (1 when the output's range is not a positive finite
    /// number: the errors are then absolute).
    pub scale: f64,
    /// Whether the errors are relative to the range (`false`: absolute).
    pub relative: bool,
}

/// The comparison of every output present in the input table.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// The tolerance, relative to each output's range.
    pub tolerance: f64,
    /// One entry per output column of the input table.
    pub outputs: Vec<OutputCheck>,
}

impl Check {
    /// True if every output is within the tolerance.
    pub fn passed(&self) -> bool {
        self.outputs.iter().all(|o| o.beyond == 0)
    }

    /// One line per output: its verdict, its worst error and where.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        for o in &self.outputs {
            let relative = if o.relative { "of the range" } else { "absolute" };
            let line = if o.beyond == 0 {
                let worst = if o.worst == 0.0 {
                    "every row exact".to_string()
                } else {
                    format!(
                        "worst error {:.3e} {relative}, row {} (line {})",
                        o.worst, o.worst_row, o.worst_line
                    )
                };
                let rows = if o.rows == 1 { "the 1 row".to_string() } else { format!("all {} rows", o.rows) };
                format!("ok: {}: {rows} within tolerance {:.1e} ({worst})\n", o.name, self.tolerance)
            } else {
                format!(
                    "FAILED: {}: worst error {:.3e} {relative} (row {}, line {}); {} of {} rows beyond tolerance {:.1e}\n",
                    o.name, o.worst, o.worst_row, o.worst_line, o.beyond, o.rows, self.tolerance
                )
            };
            s.push_str(&line);
        }
        s
    }
}

/// Why a table cannot be evaluated.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// An input has no column.
    #[error("the table has no column `{input}`, an input of map `{map}` (its inputs: {inputs}); the header names: {header}")]
    MissingInput {
        /// The input.
        input: String,
        /// The map.
        map: String,
        /// All its inputs.
        inputs: String,
        /// The header (at most its first 32 names).
        header: String,
    },
    /// `--check` with no output column to compare.
    #[error("--check needs the expected values: the table has no column naming an output of map `{map}` ({outputs})")]
    NothingToCheck {
        /// The map.
        map: String,
        /// Its outputs.
        outputs: String,
    },
    /// The table could not be read.
    #[error(transparent)]
    Table(#[from] TableError),
    /// The output could not be written (a closed pipe among others: see the kind).
    #[error("cannot write the table")]
    Write(#[source] std::io::Error),
    /// The engine failed.
    #[error("{0}")]
    Engine(String),
}

/// Where each column of the output table comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// The column of each input, in declaration order.
    pub inputs: Vec<usize>,
    /// The input table's column of each output, in declaration order (`None`: appended).
    pub outputs: Vec<Option<usize>>,
    /// For each column of the input table, the output it holds.
    replaced: Vec<Option<usize>>,
    /// The outputs appended at the end, in declaration order.
    appended: Vec<usize>,
    /// The output table's header.
    pub header: Vec<String>,
}

impl Layout {
    /// The layout for `system` over a table with `header` (`column` finds a name in it).
    pub fn new(
        system: &System,
        header: &[String],
        column: impl Fn(&str) -> Option<usize>,
    ) -> Result<Layout, EvalError> {
        let inputs = system
            .inputs
            .iter()
            .map(|i| column(&i.name).ok_or_else(|| missing_input(system, &i.name, header)))
            .collect::<Result<Vec<usize>, EvalError>>()?;
        let outputs: Vec<Option<usize>> = system.outputs.iter().map(|o| column(&o.name)).collect();
        let mut replaced = vec![None; header.len()];
        for (k, c) in outputs.iter().enumerate() {
            if let Some(c) = c {
                replaced[*c] = Some(k);
            }
        }
        let appended: Vec<usize> = (0..outputs.len()).filter(|&k| outputs[k].is_none()).collect();
        let mut out_header = header.to_vec();
        out_header.extend(appended.iter().map(|&k| system.outputs[k].name.clone()));
        Ok(Layout { inputs, outputs, replaced, appended, header: out_header })
    }
}

fn missing_input(system: &System, input: &str, header: &[String]) -> EvalError {
    const SHOWN: usize = 32;
    let mut names = header.iter().take(SHOWN).cloned().collect::<Vec<_>>().join(" ");
    if header.len() > SHOWN {
        names.push_str(&format!(" … ({} columns)", header.len()));
    }
    EvalError::MissingInput {
        input: input.to_string(),
        map: system.name.clone(),
        inputs: system.inputs.iter().map(|i| i.name.as_str()).collect::<Vec<_>>().join(", "),
        header: names,
    }
}

/// The running comparison of one output.
struct Compare {
    column: usize,
    output: usize,
    tolerance: f64,
    check: OutputCheck,
}

impl Compare {
    fn observe(&mut self, got: f64, want: f64, row: usize, line: usize) {
        let e = error(got, want, self.check.scale);
        self.check.rows += 1;
        if e > self.tolerance {
            self.check.beyond += 1;
        }
        if e > self.check.worst {
            self.check.worst = e;
            self.check.worst_row = row;
            self.check.worst_line = line;
        }
    }
}

/// |got − want| / scale; NaN equals NaN; NaN against a number is an infinite error.
fn error(got: f64, want: f64, scale: f64) -> f64 {
    if got.is_nan() && want.is_nan() || got == want {
        0.0
    } else if got.is_nan() || want.is_nan() {
        f64::INFINITY
    } else {
        (got - want).abs() / scale
    }
}

/// Streams every row of `reader` through `engine` into `writer`: the header, then each row with
/// its outputs computed ([`Layout`]); with a tolerance, compares the computed outputs with the
/// output columns of the input table.
pub fn stream<R: BufRead, W: Write>(
    system: &System,
    reader: &mut TableReader<R>,
    writer: &mut TableWriter<W>,
    engine: &mut dyn Batch,
    tolerance: Option<f64>,
) -> Result<Option<Check>, EvalError> {
    let layout = Layout::new(system, reader.header(), |n| reader.column(n))?;
    let mut compares = comparisons(system, &layout, tolerance)?;
    writer.begin();
    for name in &layout.header {
        writer.cell(name);
    }
    writer.end().map_err(EvalError::Write)?;
    let (n, m) = (system.inputs.len(), system.outputs.len());
    let mut rows: Vec<Row> = vec![Row::default(); CHUNK];
    let e = compares.len();
    let mut xs = vec![0.0; CHUNK * n];
    let mut ys = vec![0.0; CHUNK * m];
    let mut expected = vec![0.0; CHUNK * e];
    let mut done = 0;
    loop {
        let mut k = 0;
        // A row the reader refuses ends the table after the rows before it are written.
        let mut refused = None;
        while k < CHUNK {
            match read_row(
                reader,
                &mut rows[k],
                &layout.inputs,
                &compares,
                &mut xs[k * n..(k + 1) * n],
                &mut expected[k * e..(k + 1) * e],
            ) {
                Ok(true) => k += 1,
                Ok(false) => break,
                Err(err) => {
                    refused = Some(err);
                    break;
                }
            }
        }
        if k == 0 {
            match refused {
                Some(err) => return Err(err.into()),
                None => break,
            }
        }
        engine.process(&xs[..k * n], &mut ys[..k * m], k).map_err(EvalError::Engine)?;
        for (r, row) in rows[..k].iter().enumerate() {
            let y = &ys[r * m..(r + 1) * m];
            for (j, c) in compares.iter_mut().enumerate() {
                c.observe(y[c.output], expected[r * e + j], done + r + 1, row.line);
            }
            write_row(writer, &layout, row, y).map_err(EvalError::Write)?;
        }
        done += k;
        if let Some(err) = refused {
            writer.flush().map_err(EvalError::Write)?;
            return Err(err.into());
        }
    }
    writer.flush().map_err(EvalError::Write)?;
    Ok(tolerance
        .map(|tolerance| Check { tolerance, outputs: compares.into_iter().map(|c| c.check).collect() }))
}

/// Reads the next row into `row`, its inputs into `xs` and its expected outputs into
/// `expected`; `false` at the end of the table.
fn read_row<R: BufRead>(
    reader: &mut TableReader<R>,
    row: &mut Row,
    inputs: &[usize],
    compares: &[Compare],
    xs: &mut [f64],
    expected: &mut [f64],
) -> Result<bool, TableError> {
    if !reader.next_row(row)? {
        return Ok(false);
    }
    for (x, &c) in xs.iter_mut().zip(inputs) {
        *x = reader.value(row, c)?;
    }
    for (v, c) in expected.iter_mut().zip(compares) {
        *v = reader.value(row, c.column)?;
    }
    Ok(true)
}

/// The comparisons `--check` makes: one per output the input table names.
fn comparisons(system: &System, layout: &Layout, tolerance: Option<f64>) -> Result<Vec<Compare>, EvalError> {
    let Some(tolerance) = tolerance else {
        return Ok(Vec::new());
    };
    let compares: Vec<Compare> = layout
        .outputs
        .iter()
        .enumerate()
        .filter_map(|(k, c)| c.map(|c| (k, c)))
        .map(|(k, column)| {
            let o = &system.outputs[k];
            let range = o.hi - o.lo;
            let relative = range.is_finite() && range > 0.0;
            let scale = if relative { range } else { 1.0 };
            Compare {
                column,
                output: k,
                tolerance,
                check: OutputCheck {
                    name: o.name.clone(),
                    worst: 0.0,
                    worst_row: 0,
                    worst_line: 0,
                    rows: 0,
                    beyond: 0,
                    scale,
                    relative,
                },
            }
        })
        .collect();
    if compares.is_empty() {
        return Err(EvalError::NothingToCheck {
            map: system.name.clone(),
            outputs: system.outputs.iter().map(|o| o.name.as_str()).collect::<Vec<_>>().join(", "),
        });
    }
    Ok(compares)
}

/// One output row: the input row's cells, outputs replaced, then the appended outputs.
fn write_row<W: Write>(
    writer: &mut TableWriter<W>,
    layout: &Layout,
    row: &Row,
    y: &[f64],
) -> std::io::Result<()> {
    writer.begin();
    for (c, replaced) in layout.replaced.iter().enumerate() {
        match replaced {
            Some(k) => writer.number(y[*k]),
            None => writer.cell(row.text(c)),
        }
    }
    for &k in &layout.appended {
        writer.number(y[k]);
    }
    writer.end()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::TableFormat;

    fn system() -> System {
        let text = "Engine: e\nInputVariable: a\n  range: 0 1\n  term: t Triangle 0 0.5 1\n\
                    OutputVariable: y\n  range: 0 1\n  aggregation: Maximum\n  defuzzifier: Centroid 100\n  \
                    term: u Triangle 0 0.5 1\nRuleBlock: r\n  implication: Minimum\n  rule: if a is t then y is u\n";
        faac_dsl::front::fll::read(text).unwrap()
    }

    /// A batch engine that doubles the first input, counting its calls.
    struct Double(usize);
    impl Batch for Double {
        fn process(&mut self, x: &[f64], y: &mut [f64], rows: usize) -> Result<(), String> {
            self.0 += 1;
            for r in 0..rows {
                y[r] = 2.0 * x[r];
            }
            Ok(())
        }
    }

    fn run(table: &str, tol: Option<f64>) -> (String, Option<Check>, usize) {
        let s = system();
        let mut reader = TableReader::new(table.as_bytes(), None).unwrap();
        let format = reader.format();
        let mut writer = TableWriter::new(Vec::new(), format);
        let mut engine = Double(0);
        let check = stream(&s, &mut reader, &mut writer, &mut engine, tol).unwrap();
        (String::from_utf8(writer.into_inner()).unwrap(), check, engine.0)
    }

    #[test]
    fn outputs_are_replaced_or_appended_and_the_rest_kept() {
        let (out, _, _) = run("note,a\nx,0.25\n\"q,r\",1e-1\n", None);
        assert_eq!(out, "note,a,y\nx,0.25,0.5\n\"q,r\",1e-1,0.2\n");
        let (out, _, _) = run("y a\n9 0.5\n", None);
        assert_eq!(out, "y a\n1 0.5\n");
    }

    #[test]
    fn rows_go_to_the_engine_in_blocks() {
        let table: String =
            std::iter::once("a\n".to_string()).chain((0..CHUNK * 2 + 5).map(|i| format!("{i}\n"))).collect();
        let (out, _, calls) = run(&table, None);
        assert_eq!(calls, 3);
        assert_eq!(out.lines().count(), CHUNK * 2 + 6);
        assert_eq!(out.lines().last(), Some(format!("{} {}", CHUNK * 2 + 4, 2 * (CHUNK * 2 + 4)).as_str()));
    }

    #[test]
    fn the_check_says_all_rows_within_tolerance_or_names_the_worst() {
        let (_, check, _) = run("a y\n1 2\n2 4\n", Some(0.0));
        let check = check.unwrap();
        assert!(check.passed());
        assert_eq!(check.summary(), "ok: y: all 2 rows within tolerance 0.0e0 (every row exact)\n");
        let (_, check, _) = run("a y\n1 2\n\n2 4.5\n3 nan\n", Some(0.1));
        let check = check.unwrap();
        assert!(!check.passed());
        assert_eq!(
            check.summary(),
            "FAILED: y: worst error inf of the range (row 3, line 5); 2 of 3 rows beyond tolerance 1.0e-1\n"
        );
        let (_, check, _) = run("a y\n1 2.01\n", Some(0.1));
        assert_eq!(
            check.unwrap().summary(),
            "ok: y: the 1 row within tolerance 1.0e-1 (worst error 1.000e-2 of the range, row 1 (line 2))\n"
        );
    }

    #[test]
    fn a_missing_input_or_nothing_to_check_is_named() {
        let s = system();
        let mut reader = TableReader::new("b\n1\n".as_bytes(), Some(TableFormat::Fld)).unwrap();
        let mut writer = TableWriter::new(Vec::new(), TableFormat::Fld);
        let e = stream(&s, &mut reader, &mut writer, &mut Double(0), None).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the table has no column `a`, an input of map `e` (its inputs: a); the header names: b"
        );
        let mut reader = TableReader::new("a\n1\n".as_bytes(), None).unwrap();
        let e = stream(&s, &mut reader, &mut writer, &mut Double(0), Some(1e-9)).unwrap_err();
        assert!(e.to_string().starts_with("--check needs the expected values"), "{e}");
    }

    #[test]
    fn the_reference_engine_is_the_evaluator() {
        let s = system();
        let mut engine = Reference::new(&s);
        let mut y = [0.0; 2];
        engine.process(&[0.5, f64::NAN], &mut y, 2).unwrap();
        assert_eq!(y[0], faac_dsl::eval::eval(&s, &[0.5])[0]);
        assert!(y[1].is_nan());
    }
}
