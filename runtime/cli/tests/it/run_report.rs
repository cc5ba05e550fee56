//! `faac report` and the report `faac run` writes at its end, as processes against `faac
//! virtual-robot` in lockstep: the report holds every section and its per-phase numbers are the
//! run's printed table; `--force` semantics; bad RUN_DIR diagnostics; a report that cannot be
//! written never fails the run or loses its trace.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use super::run_process::{assert_trace_whole, metrics, rig, run, FAAC};

/// The example's polish phase shortened to 2 s (the run stays a few seconds of lockstep).
fn shorten(config: &Path) {
    let text = std::fs::read_to_string(config).unwrap();
    let polish = text.find("name = \"polish\"").unwrap();
    let (head, tail) = text.split_at(polish);
    std::fs::write(config, format!("{head}{}", tail.replacen("duration = 8.0", "duration = 2.0", 1)))
        .unwrap();
}

fn report(dir: &Path, extra: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(FAAC).arg("report").arg(dir).args(extra).output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// The rows of the end-of-run table `faac run` printed: the phase name and the numbers, as
/// printed.
fn printed_table(err: &str) -> Vec<Vec<String>> {
    err.lines()
        .skip_while(|l| !l.starts_with("phase "))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().filter(|w| *w != "µs").map(String::from).collect())
        .collect()
}

/// The per-phase table of report.md: the phase name and the numbers (the F_d column dropped).
fn report_table(md: &str) -> Vec<Vec<String>> {
    md.lines()
        .skip_while(|l| !l.starts_with("| phase |"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            let cells: Vec<String> = l
                .trim_matches('|')
                .split('|')
                .map(|c| c.trim().trim_matches('`').replace('−', "-"))
                .collect();
            std::iter::once(cells[0].clone()).chain(cells[2..].iter().cloned()).collect()
        })
        .collect()
}

#[test]
fn a_runs_report_holds_every_section_and_its_printed_numbers() {
    let rig = rig("report", &["--lockstep"]);
    shorten(&rig.config);
    let (status, err) = run(&rig, "out", &[]).finish(Duration::from_secs(120));
    assert_eq!(status.code(), Some(0), "{err}");
    let out = rig.dir.join("out");
    assert!(err.contains(&format!("report: {}", out.join("report.html").display())), "{err}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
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
        assert!(md.contains(section), "no {section}:\n{md}");
    }
    let printed = printed_table(&err);
    assert_eq!(printed.len(), 3, "{err}");
    assert_eq!(report_table(&md), printed, "report.md's table is the printed one\n{md}\n{err}");
    // metrics.json's table is the same one.
    let m = metrics(&out);
    for (row, p) in m["phase_table"].as_array().unwrap().iter().zip(&printed) {
        assert_eq!(row["phase"], p[0].as_str());
        assert_eq!(format!("{:.3}", row["force_mean"].as_f64().unwrap()), p[2]);
        assert_eq!(row["missed"].as_u64().unwrap().to_string(), p[7]);
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(html.matches("<img ").count(), 9, "3 figures and 2 per phase, embedded");
    assert!(!html.contains("src=\"report/"), "self-contained");
    assert!(out.join("report/force.png").is_file() && out.join("report/timing.svg").is_file());

    // Again: refused, then replaced with --force.
    let (code, e) = report(&out, &[]);
    assert_eq!(code, Some(2), "{e}");
    assert!(e.contains("report.md exists: refusing to overwrite a report (--force replaces it)"), "{e}");
    let before = std::fs::metadata(out.join("report.md")).unwrap().modified().unwrap();
    let (code, e) = report(&out, &["--force"]);
    assert_eq!(code, Some(0), "{e}");
    assert!(std::fs::metadata(out.join("report.md")).unwrap().modified().unwrap() >= before);
    assert_eq!(std::fs::read_to_string(out.join("report.md")).unwrap(), md, "the same report again");
}

#[test]
fn bad_run_dirs_get_a_clear_error() {
    let dir = std::env::temp_dir().join(format!("faac-report-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (code, e) = report(&dir.join("nowhere"), &[]);
    assert_eq!(code, Some(2));
    assert!(e.contains("nowhere: no such folder (RUN_DIR is the folder `faac run` wrote)"), "{e}");
    let (code, e) = report(&dir, &[]);
    assert_eq!(code, Some(2));
    assert!(e.contains("metrics.json") && e.contains("RUN_DIR must be a folder `faac run` wrote"), "{e}");
    let out = Command::new(FAAC).arg("report").output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("Usage: faac report"), "a usage message");
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(&dir, dir.join("link")).unwrap();
        let (code, e) = report(&dir.join("link"), &[]);
        assert_eq!(code, Some(2));
        assert!(e.contains("link"), "{e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A report that cannot be written (another program's `report/` folder in the run's --out
/// folder: refused under the output rule) is logged; the run succeeds with its trace whole.
#[test]
fn a_failing_report_never_fails_the_run() {
    let rig = rig("report-fails", &["--lockstep"]);
    shorten(&rig.config);
    let out = rig.dir.join("out");
    std::fs::create_dir_all(out.join("report")).unwrap();
    std::fs::write(out.join("report/notes.txt"), "someone's notes").unwrap();
    let (status, err) = run(&rig, "out", &[]).finish(Duration::from_secs(120));
    assert_eq!(status.code(), Some(0), "{err}");
    assert!(err.contains("warning: the report was not written ("), "{err}");
    assert!(err.contains("`faac report "), "{err}");
    let m = metrics(&out);
    assert_eq!(m["outcome"], "completed");
    assert_trace_whole(&out, &m);
    assert!(!out.join("report.md").exists() && !out.join("report.html").exists());
    assert_eq!(std::fs::read_to_string(out.join("report/notes.txt")).unwrap(), "someone's notes");
}
