//! The harnesses of the fuzz targets `fz_front_end`, `run_config`, `fll_reader`, `fis_reader`,
//! `shard_merge` and `table` (`fuzz/fuzz_targets/`), shared with their regression test
//! (`runtime/cli/tests/it/fuzz_regressions.rs`). Not part of the library's API; see
//! docs/fuzzing.md. Each function panics if a property fails.

use crate::check::{self, Report};
use crate::engine::Engine;
use crate::run_config::{controller_config, RunConfig};
use crate::systems::{self, Format};

mod shard;
pub use shard::{pack_shards, shard_merge, unpack_shards, SHARD_FILES};

/// The file name the `fz_front_end` harness gives its input.
pub const FZ_NAME: &str = "fuzz.fz";

/// `data` as the content of a `.fz` file, through `faac check`'s own path ([`check::check`]):
/// read as text, parse, lower and check, render every diagnostic, summarise.
///
/// Bytes that are not UTF-8 must give exactly one `invalid-utf8` error at the first invalid
/// byte; so that the mutator's invalid bytes still reach the parser, the text a lossy reader
/// would make of them (U+FFFD for each invalid sequence) is then checked too.
pub fn fz_front_end(data: &[u8]) {
    let report = check::check(FZ_NAME, data);
    match std::str::from_utf8(data) {
        Ok(text) => fz_properties(text, &report),
        Err(e) => {
            let d = &report.compiled.diagnostics;
            assert!(d.len() == 1 && d[0].code == "invalid-utf8", "{}", report.stderr);
            assert_eq!(d[0].span.start, e.valid_up_to(), "not at the first invalid byte");
            fz_properties(&report.text, &report);
            let lossy = String::from_utf8_lossy(data);
            fz_properties(&lossy, &check::check(FZ_NAME, lossy.as_bytes()));
        }
    }
}

/// What `faac check` promises of any text: a program exactly when there is no error, a summary
/// exactly then, and every diagnostic rendered with its code, its message and its
/// `file:line:col`.
fn fz_properties(source: &str, report: &Report) {
    let compiled = &report.compiled;
    assert_eq!(compiled.program.is_some(), !compiled.has_errors(), "{}", report.stderr);
    assert_eq!(report.ok(), !report.stdout.is_empty(), "a summary exactly when there is no error");
    for d in &compiled.diagnostics {
        let (line, col) = d.line_col(source);
        let at = format!("{FZ_NAME}:{line}:{col}");
        assert!(
            report.stderr.contains(&at),
            "diagnostic {} not rendered at {at}:\n{}",
            d.code,
            report.stderr
        );
        let head = format!("[{}]: {}", d.code, d.message);
        assert!(report.stderr.contains(&head), "`{head}` not rendered:\n{}", report.stderr);
    }
    if !report.ok() {
        assert!(report.stderr.contains("error["), "an error without its diagnostic:\n{}", report.stderr);
    }
}

/// `data` as a `faac run` configuration file: parsed and checked ([`RunConfig::parse`]); if it
/// parses, the robot connection for loopback (dry run and real run), the task for the robot's
/// period, the timeouts and the controller variant (compiled engine) are resolved as `faac run`
/// resolves them. (`netft`, which resolves a host name from the file, is left out: no lookups.) Text that is not
/// UTF-8 is skipped (`faac run` refuses it before parsing).
pub fn run_config(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let config = match RunConfig::parse(text) {
        Ok(config) => config,
        Err(e) => {
            assert!(!format!("{e:#}").is_empty(), "an error without a message");
            return;
        }
    };
    let real = config.robot_config("127.0.0.1", false);
    let robot = config.robot_config("127.0.0.1", true);
    assert_eq!(real.is_ok(), robot.is_ok(), "the dry run and the run refuse the same robot settings");
    let period = robot.as_ref().ok().and_then(|r| r.servo).map_or(0.002, |s| s.t);
    let task = config.task(period);
    assert_eq!(task.phases.len(), config.phases.len());
    assert!(task.phases.iter().all(|p| p.cycles >= 1), "a phase of no cycle");
    let _ = (config.duration(), config.timeouts(), config.timing_line());
    if let Ok(robot) = &robot {
        match controller_config(&config, robot, &Engine::Compiled) {
            Ok(None) => assert_eq!(config.controller, "hold"),
            Ok(Some(cfg)) => assert!((cfg.params.sample_time - period).abs() <= 1e-12),
            Err(e) => assert!(!format!("{e:#}").is_empty(), "an error without a message"),
        }
    }
}

/// The file name the `fll_reader` harness gives its input.
pub const FLL_NAME: &str = "fuzz.fll";
/// The file name the `fis_reader` harness gives its input.
pub const FIS_NAME: &str = "fuzz.fis";

/// `data` as an FLL file, through the reader `faac import` and `faac eval` use: see
/// [`system_reader`].
pub fn fll_reader(data: &[u8]) {
    system_reader(FLL_NAME, data, Format::Fll);
}

/// `data` as a MATLAB `.fis` file, through the reader `faac import` and `faac eval` use: see
/// [`system_reader`].
pub fn fis_reader(data: &[u8]) {
    system_reader(FIS_NAME, data, Format::Fis);
}

/// What `faac import` and `faac eval` promise of any file: a system exactly when no
/// diagnostic is an error; every error rendered with its `[code]` at its `file:line:col`; a
/// system that is read either imports as `.fz` text that reads back as the same system, or is
/// refused as inexpressible (never the internal round-trip error); and it evaluates without a
/// panic to one value per output, at the ends and the middle of every input's range, outside
/// it, at infinity and at NaN.
fn system_reader(name: &str, data: &[u8], format: Format) {
    let loaded = systems::read_bytes(name.to_string(), data, format);
    assert_eq!(loaded.systems.is_empty(), loaded.has_errors(), "a system exactly when there is no error");
    assert!(loaded.systems.len() <= 1, "one engine per file");
    let report = loaded.report();
    for d in loaded.diagnostics.iter().filter(|d| d.is_error()) {
        let (line, col) = d.line_col(&loaded.text);
        let at = format!("{name}:{line}:{col}");
        assert!(report.contains(&at), "diagnostic {} not rendered at {at}:\n{report}", d.code);
        assert!(report.contains(&format!("[{}]", d.code)), "`{}` not rendered:\n{report}", d.code);
    }
    for system in &loaded.systems {
        if let Err(e @ crate::import::ImportError::RoundTrip { .. }) = crate::import::to_fz(system) {
            panic!("{e}");
        }
        if crate::import::check_evaluable(system).is_ok() {
            let mut engine = faac_dsl::eval::Evaluator::new(system);
            for point in probe_points(system) {
                assert_eq!(engine.process(&point).len(), system.outputs.len(), "one value per output");
            }
        }
    }
}

/// Input vectors that probe `system`: every input at the same one of its range's low end,
/// middle and high end, a value beyond each end, ±infinity and NaN.
fn probe_points(system: &faac_dsl::ir::System) -> Vec<Vec<f64>> {
    let at = |f: &dyn Fn(f64, f64) -> f64| system.inputs.iter().map(|i| f(i.lo, i.hi)).collect::<Vec<f64>>();
    vec![
        at(&|lo, _| lo),
        at(&|lo, hi| lo + (hi - lo) / 2.0),
        at(&|_, hi| hi),
        at(&|lo, hi| lo - (hi - lo).abs() - 1.0),
        at(&|lo, hi| hi + (hi - lo).abs() + 1.0),
        at(&|_, _| f64::INFINITY),
        at(&|_, _| f64::NEG_INFINITY),
        at(&|_, _| f64::NAN),
    ]
}

/// `data` as a table of `faac eval` ([`crate::table`]), read as `.fld`, as CSV and with the
/// format sniffed from its header. Whatever the bytes: an error or rows, never a panic; every
/// row as wide as the header; every cell either a number or an error naming its line; and the
/// table written back in its format ([`crate::table::TableWriter`]) reads back to the same
/// header and cells.
pub fn table(data: &[u8]) {
    use crate::table::{Row, TableFormat, TableReader, TableWriter};
    for format in [Some(TableFormat::Fld), Some(TableFormat::Csv), None] {
        let Ok(mut reader) = TableReader::new(data, format) else { continue };
        let header = reader.header().to_vec();
        assert!(!header.is_empty() && header.len() <= crate::table::MAX_COLUMNS);
        let mut writer = TableWriter::new(Vec::new(), reader.format());
        writer.begin();
        header.iter().for_each(|h| writer.cell(h));
        writer.end().expect("a Vec");
        let mut rows = Vec::new();
        let mut row = Row::default();
        while let Ok(true) = reader.next_row(&mut row) {
            assert_eq!(row.len(), header.len(), "line {}", row.line);
            for c in 0..row.len() {
                if let Err(e) = reader.value(&row, c) {
                    assert!(e.to_string().contains(&format!("line {}", row.line)), "{e}");
                }
            }
            writer.begin();
            (0..row.len()).for_each(|c| writer.cell(row.text(c)));
            writer.end().expect("a Vec");
            rows.push(row.clone());
        }
        let written = writer.into_inner();
        let mut again = TableReader::new(written.as_slice(), Some(reader.format()))
            .unwrap_or_else(|e| panic!("the written table does not read back: {e}"));
        assert_eq!(again.header(), header.as_slice(), "the header reads back");
        for expected in &rows {
            assert!(again.next_row(&mut row).expect("a written row reads back"), "a row is lost");
            let cells = |r: &Row| (0..r.len()).map(|c| r.text(c).to_string()).collect::<Vec<_>>();
            assert_eq!(cells(&row), cells(expected), "row of line {} reads back", expected.line);
        }
        assert!(!again.next_row(&mut row).expect("the end"), "a row too many");
    }
}
