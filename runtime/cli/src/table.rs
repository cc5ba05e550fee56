//! The whitespace-separated tables of `faac eval`: fuzzylite's dataset format (`.fld`).
//!
//! A table is a header line naming the columns, then one row of numbers per line. Cells are
//! separated by any run of blanks (spaces, tabs); `nan`, `inf` and `-inf` are numbers (any case).
//! Blank lines are skipped, and so are lines starting with `#` (a comment). Every row must have
//! as many cells as the header.
//!
//! [`Table::parse`] keeps each cell's text, so that the columns a caller does not replace go out
//! exactly as they came in; [`Table::write`] writes the header and the rows with one space
//! between cells.

use std::fmt::Write as _;

/// A parsed table.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names, in order.
    pub header: Vec<String>,
    /// Rows: each cell's text as read (or as set), and its value.
    pub rows: Vec<Vec<Cell>>,
}

/// One cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// The text, as read or as written by [`Table::set`].
    pub text: String,
    /// Its value.
    pub value: f64,
}

/// Why a table could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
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
    /// A cell that is not a number.
    #[error("line {line}, column {column} (`{name}`): `{text}` is not a number (use digits, `nan`, `inf` or `-inf`)")]
    NotANumber {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The column's name.
        name: String,
        /// The text.
        text: String,
    },
}

impl Table {
    /// Parses a table.
    pub fn parse(text: &str) -> Result<Table, TableError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (header_line, header) = lines.next().ok_or(TableError::Empty)?;
        let header: Vec<String> = header.split_whitespace().map(str::to_string).collect();
        for (i, name) in header.iter().enumerate() {
            if header[..i].contains(name) {
                return Err(TableError::DuplicateColumn { line: header_line, name: name.clone() });
            }
        }
        let mut rows = Vec::new();
        for (line, l) in lines {
            let cells: Vec<&str> = l.split_whitespace().collect();
            if cells.len() != header.len() {
                return Err(TableError::Width { line, found: cells.len(), expected: header.len() });
            }
            let row = cells
                .iter()
                .enumerate()
                .map(|(c, t)| {
                    parse_number(t).map(|value| Cell { text: (*t).to_string(), value }).ok_or_else(|| {
                        TableError::NotANumber {
                            line,
                            column: c + 1,
                            name: header[c].clone(),
                            text: (*t).to_string(),
                        }
                    })
                })
                .collect::<Result<Vec<Cell>, TableError>>()?;
            rows.push(row);
        }
        Ok(Table { header, rows })
    }

    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Sets a cell to `value`, written in the shortest form that reads back exactly (`nan`,
    /// `inf`, `-inf` for the special values).
    pub fn set(&mut self, row: usize, column: usize, value: f64) {
        self.rows[row][column] = Cell { text: format_number(value), value };
    }

    /// The table as text: the header, then the rows, cells separated by one space.
    pub fn write(&self) -> String {
        let mut out = self.header.join(" ");
        out.push('\n');
        for row in &self.rows {
            for (i, c) in row.iter().enumerate() {
                if i > 0 {
                    out.push(' ');
                }
                out.push_str(&c.text);
            }
            out.push('\n');
        }
        out
    }
}

/// A number as fuzzylite writes them in datasets, and as Rust reads them: decimal or
/// scientific notation, or `nan` / `inf` / `-inf` / `+inf` in any case.
pub fn parse_number(t: &str) -> Option<f64> {
    let v: f64 = t.parse().ok()?;
    // Rust also accepts `infinity` and `NaN` spellings; all are fine. Reject nothing else.
    Some(v)
}

/// The shortest text that reads back to `v` exactly; `nan`, `inf`, `-inf` for the specials.
pub fn format_number(v: f64) -> String {
    if v.is_nan() {
        "nan".to_string()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.to_string()
    } else {
        let mut s = String::new();
        let _ = write!(s, "{v}");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn a_dataset_reads_and_writes_back() {
        let t = Table::parse("service food tip\n0.000 1 nan\n\n# note\n5\t5.5  -inf\n").unwrap();
        assert_eq!(t.header, ["service", "food", "tip"]);
        assert_eq!(t.rows.len(), 2);
        assert!(t.rows[0][2].value.is_nan());
        assert_eq!(t.rows[1][2].value, f64::NEG_INFINITY);
        assert_eq!(t.write(), "service food tip\n0.000 1 nan\n5 5.5 -inf\n");
    }

    #[test]
    fn set_writes_the_shortest_exact_form() {
        let mut t = Table::parse("a b\n1 2\n").unwrap();
        t.set(0, 1, 0.1 + 0.2);
        t.set(0, 0, f64::NAN);
        assert_eq!(t.write(), "a b\nnan 0.30000000000000004\n");
    }

    #[test]
    fn bad_tables_say_where() {
        assert_eq!(Table::parse("  \n# c\n"), Err(TableError::Empty));
        assert_eq!(Table::parse("a a\n"), Err(TableError::DuplicateColumn { line: 1, name: "a".into() }));
        assert_eq!(Table::parse("a b\n1\n"), Err(TableError::Width { line: 2, found: 1, expected: 2 }));
        let e = Table::parse("a b\n1 2\n3 x4\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 3, column 2 (`b`): `x4` is not a number (use digits, `nan`, `inf` or `-inf`)"
        );
    }

    proptest! {
        #[test]
        fn any_text_parses_or_fails_without_panic(s in "\\PC{0,200}") {
            let _ = Table::parse(&s);
        }

        #[test]
        fn values_round_trip(v in proptest::num::f64::ANY) {
            let back = parse_number(&format_number(v)).unwrap();
            prop_assert!(back == v || (back.is_nan() && v.is_nan()));
        }
    }
}
