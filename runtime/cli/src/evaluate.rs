//! `faac eval` without the I/O: a table in, the same table with the outputs computed out.
//!
//! The rules, in the words of the command's help:
//! - Columns that name the system's inputs are read; a missing input column is an error that
//!   names it. Columns that name its outputs are replaced by the computed values. Outputs the
//!   header does not name are appended at the end, in declaration order, so that a table of
//!   inputs alone gets its outputs. Every other column goes out as it came in.
//! - Rows are evaluated in order on one engine, as fuzzylite processes a dataset, so that
//!   `lock previous` sees the row before.
//! - An output is NaN where no rule fires, unless it declares a default.
//! - With a tolerance, the output columns of the input table are the expected values: each
//!   output's worst error, relative to its range, is reported, and exceeding the tolerance is a
//!   failure ([`Check::passed`]).

use faac_dsl::ir::System;

use crate::table::Table;

/// One output's comparison with the expected column.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputCheck {
    /// The output's name.
    pub name: String,
    /// The largest |computed − expected| / range (∞ where one is NaN and the other not).
    pub worst: f64,
    /// The 1-based data row of the worst error (0 if every row agrees exactly).
    pub worst_row: usize,
    /// Rows compared.
    pub rows: usize,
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
        self.outputs.iter().all(|o| o.worst <= self.tolerance)
    }

    /// One line per output: name, worst error, its row.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        for o in &self.outputs {
            let verdict = if o.worst <= self.tolerance { "ok" } else { "FAILED" };
            s.push_str(&format!(
                "{verdict}: {}: worst error {:.3e} of the range (row {}), {} rows, tolerance {:.1e}\n",
                o.name, o.worst, o.worst_row, o.rows, self.tolerance
            ));
        }
        s
    }
}

/// Why a table cannot be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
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
        /// The header.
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
}

/// Evaluates every row of `table` with `process` (inputs in the system's declaration order in,
/// outputs in declaration order out), writes the outputs into the table, and, with a tolerance,
/// compares them with the output columns as they were.
pub fn evaluate(
    system: &System,
    table: &mut Table,
    tolerance: Option<f64>,
    mut process: impl FnMut(&[f64]) -> Vec<f64>,
) -> Result<Option<Check>, EvalError> {
    let names = |v: &mut dyn Iterator<Item = &str>| v.collect::<Vec<_>>().join(", ");
    let input_cols = system
        .inputs
        .iter()
        .map(|i| {
            table.column(&i.name).ok_or_else(|| EvalError::MissingInput {
                input: i.name.clone(),
                map: system.name.clone(),
                inputs: names(&mut system.inputs.iter().map(|i| i.name.as_str())),
                header: table.header.join(" "),
            })
        })
        .collect::<Result<Vec<usize>, EvalError>>()?;
    let present: Vec<Option<usize>> = system.outputs.iter().map(|o| table.column(&o.name)).collect();
    if tolerance.is_some() && present.iter().all(Option::is_none) {
        return Err(EvalError::NothingToCheck {
            map: system.name.clone(),
            outputs: names(&mut system.outputs.iter().map(|o| o.name.as_str())),
        });
    }
    let expected: Vec<Vec<f64>> = present
        .iter()
        .map(|c| c.map_or_else(Vec::new, |c| table.rows.iter().map(|r| r[c].value).collect()))
        .collect();
    let output_cols: Vec<usize> = present
        .iter()
        .zip(&system.outputs)
        .map(|(c, o)| {
            c.unwrap_or_else(|| {
                table.header.push(o.name.clone());
                for row in &mut table.rows {
                    row.push(crate::table::Cell { text: String::new(), value: f64::NAN });
                }
                table.header.len() - 1
            })
        })
        .collect();
    let mut inputs = vec![0.0; input_cols.len()];
    let mut computed: Vec<Vec<f64>> = vec![Vec::with_capacity(table.rows.len()); system.outputs.len()];
    for r in 0..table.rows.len() {
        for (x, &c) in inputs.iter_mut().zip(&input_cols) {
            *x = table.rows[r][c].value;
        }
        let y = process(&inputs);
        for (k, &c) in output_cols.iter().enumerate() {
            table.set(r, c, y[k]);
            computed[k].push(y[k]);
        }
    }
    Ok(tolerance.map(|tolerance| Check {
        tolerance,
        outputs: system
            .outputs
            .iter()
            .enumerate()
            .filter(|(k, _)| present[*k].is_some())
            .map(|(k, o)| compare(&o.name, o.hi - o.lo, &computed[k], &expected[k]))
            .collect(),
    }))
}

/// The worst error of `got` against `want`, relative to `range` (absolute when the range is not a
/// positive finite number). NaN equals NaN; NaN against a number is an infinite error.
fn compare(name: &str, range: f64, got: &[f64], want: &[f64]) -> OutputCheck {
    let scale = if range.is_finite() && range > 0.0 { range } else { 1.0 };
    let mut worst = 0.0;
    let mut worst_row = 0;
    for (i, (&a, &b)) in got.iter().zip(want).enumerate() {
        let e = if a.is_nan() && b.is_nan() || a == b {
            0.0
        } else if a.is_nan() || b.is_nan() {
            f64::INFINITY
        } else {
            (a - b).abs() / scale
        };
        if e > worst {
            worst = e;
            worst_row = i + 1;
        }
    }
    OutputCheck { name: name.to_string(), worst, worst_row, rows: got.len() }
}
