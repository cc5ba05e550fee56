use super::scan::{scan, BUCKETS};
use super::*;
use faac_ur::robot::log::stats::LogStats;
use faac_ur::robot::log::trace::{write_csv, CSV_HEADER};
use faac_ur::robot::task::Record;

/// A controller output to put in records.
fn output() -> faac_control::controller::StepOutput {
    use nalgebra::{Matrix3, Vector3};
    let cfg = faac_control::variants::config("faac").unwrap();
    let mut ctl = faac_control::controller::Controller::new(cfg, Vector3::zeros(), Matrix3::identity());
    ctl.step(&faac_control::controller::StepInput {
        f_ext: Vector3::zeros(),
        x: Vector3::zeros(),
        r_ee: Matrix3::identity(),
        f_d: Vector3::zeros(),
        x_r: Vector3::zeros(),
    })
}

/// `n` records over three phases: a force that rises, chatters around F_contact (lift-offs),
/// then settles; missed cycles in bursts; compute times with a tail.
fn records(n: u64) -> Vec<Record> {
    let out = output();
    let mut missed = 0;
    (0..n)
        .map(|k| {
            let phase = usize::from(k >= n / 3) + usize::from(k >= 2 * n / 3);
            let x = k as f64;
            let f = match phase {
                0 => (x * 0.01).min(10.0),
                1 => 2.0 + 1.5 * (x * 0.37).sin() + 0.2 * (x * 1.7).cos(),
                _ => 10.0 + 0.3 * (x * 0.11).sin(),
            };
            if k % 97 == 5 {
                missed += 1 + k % 3;
            }
            let mut o = out;
            o.lambda_m3 = 3.0 - x / n as f64;
            o.tank = 5.0 - 4.0 * x / n as f64;
            o.in_contact = f >= 2.0;
            Record {
                cycle: k,
                t: x * 0.002,
                timestamp: x * 0.002,
                phase,
                f_d: if phase == 2 { 0.0 } else { 10.0 },
                f_d_vector: [0.0, 0.0, 10.0],
                f,
                f_ext: [0.0, 0.0, f],
                x: [0.0; 3],
                x_r: [0.0; 3],
                out: o,
                missed,
                period: 0.002 + 1e-4 * (x * 0.3).sin().abs(),
                compute: 1e-6 * (2.0 + (k % 50) as f64 + if k % 1000 == 0 { 80.0 } else { 0.0 }),
            }
        })
        .collect()
}

const PHASES: [&str; 3] = ["approach", "polish", "retract"];

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("faac-run-report-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write_trace(path: &Path, rs: &[Record]) {
    let names: Vec<String> = PHASES.iter().map(|s| (*s).to_string()).collect();
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    use std::io::Write as _;
    writeln!(w, "{CSV_HEADER}").unwrap();
    for r in rs {
        write_csv(&mut w, r, &names).unwrap();
    }
}

/// The table from the trace equals the one the log writer's accumulators give (the force
/// moments, missed cycles and compute p99.9 of [`LogStats`], bit for bit) with the study's
/// contact losses ([`crate::metrics::segment_stream`] over each phase).
#[test]
fn the_table_is_the_writers_accumulators_and_the_study_metric() {
    let dir = temp("table");
    let rs = records(30_000);
    let trace = dir.join("trace.csv");
    write_trace(&trace, &rs);
    let mut stats = LogStats::new(3);
    for r in &rs {
        stats.fold(r);
    }
    let f_contact = 2.0;
    let rows = phase_rows(&trace, f_contact).unwrap();
    assert_eq!(rows.len(), 3);
    for (i, row) in rows.iter().enumerate() {
        let s = &stats.phases[i];
        let force: Vec<f64> = rs.iter().filter(|r| r.phase == i).map(|r| r.f).collect();
        let spec =
            crate::metrics::SegmentSpec { f_d: 10.0, f_contact, steady_fraction: 0.25, diverge_force: 1e4 };
        let m = crate::metrics::segment(&force, 0.002, &spec);
        assert_eq!(row.phase, PHASES[i]);
        assert_eq!(row.records, s.records);
        assert_eq!(row.force_mean.to_bits(), s.force.mean.to_bits());
        assert_eq!(row.force_std.to_bits(), s.force.std().to_bits());
        assert_eq!((row.force_min, row.force_max), (s.force.min, s.force.max));
        assert_eq!(row.missed, s.missed());
        assert_eq!(row.compute_p99_9_us, s.compute.percentile(99.9) * 1e6);
        assert_eq!(row.contact_losses, m.contact_losses);
        assert_eq!(row.contact, i < 2);
    }
    assert!(rows[1].contact_losses > 100, "the chattering phase loses contact: {}", rows[1].contact_losses);
    assert!(rows.iter().all(|r| r.missed > 0));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Columns are found by name: a trace with columns added (anywhere) gives the same table, and
/// its gate columns are drawn; the envelopes stay bounded however long the trace.
#[test]
fn columns_are_read_by_name_and_the_envelopes_are_bounded() {
    let dir = temp("names");
    let rs = records(20_000);
    let plain = dir.join("trace.csv");
    write_trace(&plain, &rs);
    let text = std::fs::read_to_string(&plain).unwrap();
    // Widened: a column inserted and one appended; narrowed: the gate columns dropped (a
    // trace of another writer).
    let gate_at: Vec<usize> = ["beta_r", "beta_f", "beta_m"]
        .iter()
        .map(|g| faac_ur::robot::task::column_index(g).unwrap())
        .collect();
    let (mut wide, mut narrow) = (String::new(), String::new());
    for (i, line) in text.lines().enumerate() {
        let mut fields: Vec<String> = line.split(',').map(String::from).collect();
        let kept: Vec<&str> = fields
            .iter()
            .enumerate()
            .filter(|(k, _)| !gate_at.contains(k))
            .map(|(_, f)| f.as_str())
            .collect();
        narrow.push_str(&kept.join(","));
        narrow.push('\n');
        fields.insert(3, if i == 0 { "note".to_string() } else { format!("x{i}") });
        fields.push(if i == 0 { "spare".to_string() } else { "0.5".to_string() });
        wide.push_str(&fields.join(","));
        wide.push('\n');
    }
    let (widened, narrowed) = (dir.join("wide.csv"), dir.join("narrow.csv"));
    std::fs::write(&widened, wide).unwrap();
    std::fs::write(&narrowed, narrow).unwrap();
    let a = phase_rows(&plain, 2.0).unwrap();
    for other in [&widened, &narrowed] {
        assert_eq!(format!("{a:?}"), format!("{:?}", phase_rows(other, 2.0).unwrap()));
    }
    let s = scan(std::fs::File::open(&widened).unwrap(), &widened, 2.0).unwrap();
    assert!(s.gates);
    let (t, _) = s.envelope.points();
    assert!(t.len() <= 2 * BUCKETS, "{} points", t.len());
    assert!(s.phases.iter().all(|p| p.envelope.points().0.len() <= 2 * BUCKETS));
    assert!(scan(std::fs::File::open(&plain).unwrap(), &plain, 2.0).unwrap().gates);
    assert!(!scan(std::fs::File::open(&narrowed).unwrap(), &narrowed, 2.0).unwrap().gates);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A malformed trace is a positioned diagnostic: file, line, column, the text and a hint.
#[test]
fn a_bad_trace_is_a_positioned_error() {
    let dir = temp("bad");
    let rs = records(50);
    let trace = dir.join("trace.csv");
    write_trace(&trace, &rs);
    let good = std::fs::read_to_string(&trace).unwrap();
    let err = |text: &str| {
        std::fs::write(&trace, text).unwrap();
        format!("{:#}", phase_rows(&trace, 2.0).unwrap_err())
    };
    // A number that is not one, on line 6 (the header is line 1), in column `f`.
    let mut lines: Vec<String> = good.lines().map(String::from).collect();
    let f_col = CSV_HEADER.split(',').position(|c| c == "f").unwrap();
    let mut fields: Vec<String> = lines[5].split(',').map(String::from).collect();
    fields[f_col] = "9.x".into();
    lines[5] = fields.join(",");
    let col = lines[5].split(',').take(f_col).map(|s| s.chars().count() + 1).sum::<usize>() + 1;
    let e = err(&(lines.join("\n") + "\n"));
    assert!(e.contains(&format!("trace.csv:6:{col}: column `f`: \"9.x\" is not a number")), "{e}");
    assert!(e.contains("hint:") && e.contains("| "), "{e}");
    // A needed column missing from the header.
    let e = err(&good.replacen(",tank,", ",tonk,", 1));
    assert!(e.contains("trace.csv:1:1: the header has no column `tank`"), "{e}");
    // The last line cut short, a row short of fields, an empty file.
    let e = err(&good[..good.len() - 3]);
    assert!(e.contains(&format!("trace.csv:{}:", lines.len())) && e.contains("cut short"), "{e}");
    let e = err(&format!("{CSV_HEADER}\n1,2,3\n"));
    assert!(e.contains("trace.csv:2:") && e.contains("3 fields"), "{e}");
    let e = err("");
    assert!(e.contains("trace.csv:1:1: empty file"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A whole report from a synthetic run folder: every section, the table's numbers, every
/// figure embedded, and the output rule (no overwrite without force, no link followed).
#[test]
fn a_report_has_every_section_and_follows_the_output_rule() {
    let dir = temp("whole");
    write_trace(&dir.join("trace.csv"), &records(6_000));
    let cfg = faac_control::variants::config("faac").unwrap();
    let metrics = serde_json::json!({
        "controller": "faac", PARAMS_KEY: params_json(&cfg), "outcome": "completed",
        "records_sent": 6000, "records_written": 6000,
        "stop": {"limit": "Force", "message": "force 61 N above max_force 60 N", "cycle": 5000},
    });
    std::fs::write(dir.join("metrics.json"), metrics.to_string()).unwrap();
    let w = write(&dir, false).unwrap();
    let md = std::fs::read_to_string(&w.markdown).unwrap();
    for section in [
        "## Results per phase",
        "## Force",
        "## Adaptation and tank",
        "## Timing",
        "## Safety events",
        "## Phase `approach`",
        "## Phase `polish`",
        "## Phase `retract`",
    ] {
        assert!(md.contains(section), "{section} missing:\n{md}");
    }
    let (_, cells) = build::table_cells(&w.table);
    for row in &cells {
        assert!(md.contains(&format!("| {} |", row.join(" | "))), "{row:?}\n{md}");
    }
    assert!(
        md.contains("| 10.000 | `retract` | safety stop | force 61 N above max_force 60 N | Force |"),
        "{md}"
    );
    assert!(md.contains("lift-off") && md.contains("missed cycle"), "{md}");
    let html = std::fs::read_to_string(&w.html).unwrap();
    assert_eq!(html.matches("<img ").count(), 3 + 2 * 3, "every figure embedded");
    assert!(html.contains("data:image/png;base64,") && !html.contains("src=\"report/"));
    // Again: refused; with force: replaced.
    let e = write(&dir, false).unwrap_err().to_string();
    assert!(e.contains("report.md exists: refusing to overwrite a report (--force replaces it)"), "{e}");
    write(&dir, true).unwrap();
    // A link where the page goes is refused, with force too, and what it points to untouched.
    #[cfg(unix)]
    {
        let target = dir.join("elsewhere.html");
        std::fs::write(&target, "keep").unwrap();
        std::fs::remove_file(dir.join(REPORT_HTML)).unwrap();
        std::os::unix::fs::symlink(&target, dir.join(REPORT_HTML)).unwrap();
        let e = write(&dir, true).unwrap_err().to_string();
        assert!(e.contains("symbolic link"), "{e}");
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A folder that is not a run's: a clear error naming what is missing, and nothing written.
#[test]
fn a_folder_that_is_not_a_run_is_refused() {
    let dir = temp("notrun");
    let e = format!("{:#}", write(&dir.join("missing"), false).unwrap_err());
    assert!(e.contains("missing: no such folder"), "{e}");
    let e = format!("{:#}", write(&dir, false).unwrap_err());
    assert!(e.contains("metrics.json") && e.contains("RUN_DIR must be a folder `faac run` wrote"), "{e}");
    std::fs::write(dir.join("metrics.json"), "{\"controller\": \"faac\",\n  oops}").unwrap();
    let e = format!("{:#}", write(&dir, false).unwrap_err());
    assert!(e.contains("metrics.json:2:3: not JSON"), "{e}");
    std::fs::write(dir.join("metrics.json"), "{\"controller\": \"faac\"}").unwrap();
    let e = format!("{:#}", write(&dir, false).unwrap_err());
    assert!(e.contains("trace.csv") && e.contains("RUN_DIR must be a folder"), "{e}");
    std::fs::write(dir.join("trace.csv"), format!("{CSV_HEADER}\n")).unwrap();
    let e = format!("{:#}", write(&dir, false).unwrap_err());
    assert!(e.contains("no rows after the header"), "{e}");
    let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 2, "nothing written: {names:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
