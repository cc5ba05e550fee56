use super::*;
use proptest::prelude::*;
use std::io::Read as _;

/// Reads every row of `text`: the header and each row's cell texts.
fn read(text: &str, format: Option<TableFormat>) -> Result<(Vec<String>, Vec<Vec<String>>), TableError> {
    let mut r = TableReader::new(text.as_bytes(), format)?;
    let header = r.header().to_vec();
    let mut rows = Vec::new();
    let mut row = Row::default();
    while r.next_row(&mut row)? {
        for c in 0..row.len() {
            r.value(&row, c)?;
        }
        rows.push((0..row.len()).map(|c| row.text(c).to_string()).collect());
    }
    Ok((header, rows))
}

#[test]
fn a_dataset_reads_with_its_cells_kept() {
    let text = "service food tip\n0.000 1 nan\n\n# note\n5\t5.5  -inf\r\n";
    let mut r = TableReader::new(text.as_bytes(), None).unwrap();
    assert_eq!(r.format(), TableFormat::Fld);
    assert_eq!(r.header(), ["service", "food", "tip"]);
    assert_eq!(r.column("food"), Some(1));
    let mut row = Row::default();
    assert!(r.next_row(&mut row).unwrap());
    assert_eq!((row.line, row.text(0)), (2, "0.000"));
    assert!(r.value(&row, 2).unwrap().is_nan());
    assert!(r.next_row(&mut row).unwrap());
    assert_eq!((row.line, row.text(1), r.value(&row, 2).unwrap()), (5, "5.5", f64::NEG_INFINITY));
    assert!(!r.next_row(&mut row).unwrap());
}

#[test]
fn csv_is_read_off_the_header_or_named() {
    let (h, rows) = read("\u{feff}a, \"b c\" ,\"d\"\"e\"\n1,2 , 3\n", None).unwrap();
    assert_eq!(h, ["a", "b c", "d\"e"]);
    assert_eq!(rows, [["1", "2", "3"]]);
    // Named CSV, one column: no comma needed.
    let (h, rows) = read("x\n1\n", Some(TableFormat::Csv)).unwrap();
    assert_eq!((h, rows), (vec!["x".to_string()], vec![vec!["1".to_string()]]));
}

#[test]
fn a_byte_order_mark_is_dropped() {
    let (h, _) = read("\u{feff}service food\n1 2\n", None).unwrap();
    assert_eq!(h, ["service", "food"]);
}

#[test]
fn bad_tables_say_where() {
    let err = |t: &str| read(t, None).unwrap_err().to_string();
    assert!(matches!(read("  \n# c\n", None), Err(TableError::Empty)));
    assert_eq!(err("a a\n"), "line 1: column `a` is named twice in the header");
    assert_eq!(err("a b\n1\n"), "line 2: 1 values, but the header names 2 columns");
    assert_eq!(
        err("a b\n1 2\n3 x4\n"),
        "line 3, column 2 (`b`): `x4` is not a number (use digits, `nan`, `inf` or `-inf`)"
    );
    assert_eq!(err("a,,b\n"), "line 1: column 2 of the header has no name");
    assert_eq!(
        err("a,b\n\"1,2\n"),
        "line 2, column 1: a quoted cell does not end on its line (a row is one line)"
    );
    assert_eq!(err("a,b\n\"1\"x,2\n"), "line 2, column 1: text after the closing quote of a cell");
    assert!(err("a b\n1 \u{0}\u{0}\n").starts_with("line 2, column 2 (`b`): `\u{0}\u{0}` is not a number"));
    // Text in a column nobody reads is kept.
    let (_, rows) = {
        let mut r = TableReader::new("a b\n1 x\n".as_bytes(), None).unwrap();
        let mut row = Row::default();
        assert!(r.next_row(&mut row).unwrap());
        assert_eq!(r.value(&row, 0).unwrap(), 1.0);
        ((), row.text(1).to_string())
    };
    assert_eq!(rows, "x");
    let bad = [b"a b\n1 ".as_slice(), &[0xff, b'\n']].concat();
    let mut r = TableReader::new(bad.as_slice(), None).unwrap();
    assert_eq!(r.next_row(&mut Row::default()).unwrap_err().to_string(), "line 2, byte 3: not UTF-8 text");
}

#[test]
fn a_line_without_end_is_refused_after_the_limit() {
    // What `faac eval /dev/zero` reads: NUL bytes and no newline, forever.
    let zeros = std::io::repeat(0).take(10 * MAX_LINE_BYTES as u64);
    let e = TableReader::new(std::io::BufReader::new(zeros), None).err().unwrap();
    assert!(matches!(e, TableError::LineTooLong { line: 1 }), "{e}");
    // A row line too long, after a good header.
    let long = format!("a\n{}\n", "1".repeat(MAX_LINE_BYTES + 1));
    let mut r = TableReader::new(long.as_bytes(), None).unwrap();
    assert!(matches!(r.next_row(&mut Row::default()), Err(TableError::LineTooLong { line: 2 })));
    // Exactly at the limit is fine.
    let ok = format!("{}\n", "a".repeat(MAX_LINE_BYTES));
    assert!(TableReader::new(ok.as_bytes(), None).is_ok());
}

#[test]
fn too_many_columns_are_refused() {
    let names: Vec<String> = (0..=MAX_COLUMNS).map(|i| format!("c{i}")).collect();
    for sep in [" ", ","] {
        let e = TableReader::new(names.join(sep).as_bytes(), None).err().unwrap();
        assert!(matches!(e, TableError::TooManyColumns { line: 1 }), "{e}");
    }
    let ok: Vec<String> = (0..MAX_COLUMNS).map(|i| format!("c{i}")).collect();
    assert_eq!(TableReader::new(ok.join(" ").as_bytes(), None).unwrap().header().len(), MAX_COLUMNS);
}

#[test]
fn the_header_is_read_in_linear_time() {
    // 4096 distinct names and a duplicate at the end: found through the hash map. (A quadratic
    // check made 8 million comparisons here; this test guards the behaviour, the benchmark the
    // time.)
    let mut names: Vec<String> = (0..MAX_COLUMNS - 1).map(|i| format!("c{i}")).collect();
    names.push("c17".into());
    let e = TableReader::new(names.join(" ").as_bytes(), None).err().unwrap();
    assert_eq!(e.to_string(), "line 1: column `c17` is named twice in the header");
}

#[test]
fn the_writer_writes_each_format() {
    let mut w = TableWriter::new(Vec::new(), TableFormat::Csv);
    for cells in [["a", "b c", "q\"x"], ["1", " 2", "#3"]] {
        w.begin();
        for c in cells {
            w.cell(c);
        }
        w.end().unwrap();
    }
    w.begin();
    w.number(0.1 + 0.2);
    w.number(f64::NAN);
    w.number(f64::NEG_INFINITY);
    w.end().unwrap();
    assert_eq!(
        String::from_utf8(w.into_inner()).unwrap(),
        "a,b c,\"q\"\"x\"\n1,\" 2\",\"#3\"\n0.30000000000000004,nan,-inf\n"
    );
    let mut w = TableWriter::new(Vec::new(), TableFormat::Fld);
    w.begin();
    w.cell("x");
    w.number(1.0);
    w.end().unwrap();
    assert_eq!(String::from_utf8(w.into_inner()).unwrap(), "x 1\n");
}

#[test]
fn formats_come_from_extensions() {
    use std::path::Path;
    assert_eq!(TableFormat::of(Path::new("t.CSV")), Some(TableFormat::Csv));
    assert_eq!(TableFormat::of(Path::new("t.fld")), Some(TableFormat::Fld));
    assert_eq!(TableFormat::of(Path::new("t.txt")), None);
}

proptest! {
    #[test]
    fn any_bytes_read_or_fail_without_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        if let Ok(mut r) = TableReader::new(bytes.as_slice(), None) {
            let mut row = Row::default();
            while let Ok(true) = r.next_row(&mut row) {
                for c in 0..row.len() {
                    let _ = r.value(&row, c);
                }
            }
        }
    }

    #[test]
    fn written_csv_reads_back(cells in proptest::collection::vec("[ -~]{1,8}", 1..6)) {
        // Any printable cells (as header names, made distinct) survive a write and a read.
        let names: Vec<String> = cells.iter().enumerate().map(|(i, c)| format!("{i}{c}")).collect();
        let mut w = TableWriter::new(Vec::new(), TableFormat::Csv);
        w.begin();
        for n in &names {
            w.cell(n);
        }
        w.end().unwrap();
        let text = String::from_utf8(w.into_inner()).unwrap();
        let r = TableReader::new(text.as_bytes(), Some(TableFormat::Csv)).unwrap();
        prop_assert_eq!(r.header(), names.as_slice());
    }

    #[test]
    fn values_round_trip(v in proptest::num::f64::ANY) {
        let back = parse_number(&format_number(v)).unwrap();
        prop_assert!(back == v || (back.is_nan() && v.is_nan()));
    }
}
