//! The writing stage: the output folder, the traces, the CSV and JSON files of the results, and
//! the report as Markdown and self-contained HTML.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::study::experiments::{FigRow, PolishRow, Results, SweepRow};
use crate::study::metrics::SegmentMetrics;
use crate::study::report::Report;
use crate::study::run::{StudyError, POLISH_CONTROLLERS};
use crate::study::setup::case_letter;
use faac_control::sim::Trace;

/// The output folder and every file written into it, relative to it, in order.
pub(super) struct OutDir<'a> {
    /// The folder.
    pub root: &'a Path,
    /// Files written so far.
    pub files: Vec<PathBuf>,
}

impl<'a> OutDir<'a> {
    /// Creates `root` and its `traces` and `plots` folders.
    pub fn create(root: &'a Path) -> Result<Self, StudyError> {
        for d in [root.to_path_buf(), root.join("traces"), root.join("plots")] {
            std::fs::create_dir_all(&d).map_err(io_err(&d))?;
        }
        Ok(OutDir { root, files: Vec::new() })
    }

    /// Writes the file `rel` with `write` and records it; returns its full path.
    fn write(
        &mut self,
        rel: impl Into<PathBuf>,
        write: impl FnOnce(&Path) -> Result<(), StudyError>,
    ) -> Result<PathBuf, StudyError> {
        let rel = rel.into();
        let path = self.root.join(&rel);
        write(&path)?;
        self.files.push(rel);
        Ok(path)
    }

    /// Writes a trace as CSV, one line per sample.
    fn trace(&mut self, rel: String, tr: &Trace) -> Result<(), StudyError> {
        self.write(rel, |p| write_trace_csv(p, tr)).map(drop)
    }

    /// Writes metric rows as CSV: the rows' own columns, then [`METRIC_HEADER`].
    fn metrics_csv<R: MetricRow>(&mut self, rel: &str, rows: &[R]) -> Result<(), StudyError> {
        let mut header = R::KEYS.to_vec();
        header.extend_from_slice(METRIC_HEADER);
        let rows = rows
            .iter()
            .map(|r| {
                let mut v = r.keys();
                v.extend(metric_cells(r.metrics()));
                v
            })
            .collect();
        self.write(rel, |p| write_csv(p, &header, rows)).map(drop)
    }

    /// Writes `value` as pretty-printed JSON.
    pub fn json<T: Serialize>(&mut self, rel: &str, value: &T) -> Result<(), StudyError> {
        self.write(rel, |p| write_json(p, value)).map(drop)
    }

    /// Writes a text file; returns its full path.
    fn text(&mut self, rel: &str, text: &str) -> Result<PathBuf, StudyError> {
        self.write(rel, |p| write_file(p, text))
    }
}

/// Writes the traces of Figs. 4–6 and of the polishing pass, the metric tables of both (CSV and
/// JSON), the sweep's runs and summary, and the setup.
pub(super) fn write_data(res: &Results, dir: &mut OutDir) -> Result<(), StudyError> {
    for (run, tr) in res.figs.runs.iter().zip(&res.figs.traces) {
        dir.trace(format!("traces/fig_{}_{}_{:.0}.csv", case_letter(run.case), run.controller, run.k_e), tr)?;
    }
    for (c, tr) in POLISH_CONTROLLERS.iter().zip(&res.polish.traces) {
        dir.trace(format!("traces/polish_{c}.csv"), tr)?;
    }
    dir.metrics_csv("metrics.csv", &res.figs.rows)?;
    dir.json("metrics.json", &res.figs.rows)?;
    dir.metrics_csv("polishing.csv", &res.polish.rows)?;
    dir.json("polishing.json", &res.polish.rows)?;
    dir.metrics_csv("sweep.csv", &res.sweep.rows)?;
    dir.json("sweep_summary.json", &res.sweep.summary)?;
    write_mechanisms(&res.mechanisms, dir)?;
    dir.json("setup.json", &res.bench.setup)
}

/// The mechanisms experiment: the activity and coverage tables as CSV (the report's cells) and
/// the whole result as JSON.
fn write_mechanisms(m: &crate::study::mechanisms::Mechanisms, dir: &mut OutDir) -> Result<(), StudyError> {
    use crate::study::mechanisms_report::{activity_cells, coverage_cells, ACTIVITY_HEADER, COVERAGE_HEADER};
    let rows = m.activity.iter().map(activity_cells).collect();
    dir.write("mechanisms_activity.csv", |p| write_csv(p, ACTIVITY_HEADER, rows))?;
    let rows = m.coverage.iter().map(coverage_cells).collect();
    dir.write("mechanisms_coverage.csv", |p| write_csv(p, COVERAGE_HEADER, rows))?;
    dir.json("mechanisms.json", m)
}

/// Writes `report.md` and the self-contained `report.html`; returns their paths.
pub(super) fn write_report(report: &Report, dir: &mut OutDir) -> Result<(PathBuf, PathBuf), StudyError> {
    let md = dir.text("report.md", &report.to_markdown())?;
    let html_path = dir.root.join("report.html");
    let html = report.to_html("FAAC comparative study (simulation)", dir.root).map_err(io_err(&html_path))?;
    let html = dir.text("report.html", &html)?;
    Ok((md, html))
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> StudyError + '_ {
    move |source| StudyError::Io { path: path.to_path_buf(), source }
}

fn write_file(path: &Path, text: &str) -> Result<(), StudyError> {
    std::fs::write(path, text).map_err(io_err(path))
}

fn write_trace_csv(path: &Path, tr: &Trace) -> Result<(), StudyError> {
    use std::fmt::Write as _;
    let mut s = String::with_capacity(tr.t.len() * 120);
    s.push_str("t,f_d,f_true,f_meas,x,x_c,lambda_m3,lambda_d3,lambda_k3,r_md,lambda_s,tank\n");
    for i in 0..tr.t.len() {
        let o = &tr.out[i];
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            tr.t[i],
            tr.f_d[i],
            tr.f_true[i],
            tr.f_meas[i],
            tr.x[i],
            tr.x_c[i],
            o.lambda_m3,
            o.lambda_d3,
            o.lambda_k3,
            o.r_md,
            o.lambda_s,
            o.tank
        );
    }
    write_file(path, &s)
}

const METRIC_HEADER: &[&str] = &[
    "first_contact_s",
    "overshoot_pct",
    "settling_s",
    "ss_mean_error_n",
    "ss_std_n",
    "max_abs_error_n",
    "min_force_n",
    "max_force_n",
    "force_std_n",
    "contact_losses",
    "time_detached_s",
    "diverged",
];

fn metric_cells(m: &SegmentMetrics) -> Vec<String> {
    let o = |v: Option<f64>| v.map_or_else(String::new, |x| x.to_string());
    vec![
        o(m.first_contact),
        m.overshoot_pct.to_string(),
        o(m.settling_time),
        m.ss_mean_error.to_string(),
        m.ss_std.to_string(),
        m.max_abs_error.to_string(),
        m.min_force.to_string(),
        m.max_force.to_string(),
        m.force_std.to_string(),
        m.contact_losses.to_string(),
        m.time_detached.to_string(),
        m.diverged.to_string(),
    ]
}

/// A row of a metrics CSV file: its own columns, then the metrics.
trait MetricRow {
    /// Names of the row's own columns.
    const KEYS: &'static [&'static str];
    /// The row's own cells.
    fn keys(&self) -> Vec<String>;
    /// The metrics.
    fn metrics(&self) -> &SegmentMetrics;
}

impl MetricRow for FigRow {
    const KEYS: &'static [&'static str] = &["case", "controller", "k_e", "segment", "f_d"];
    fn keys(&self) -> Vec<String> {
        vec![
            self.case.to_string(),
            self.controller.clone(),
            self.k_e.to_string(),
            self.segment.to_string(),
            self.f_d.to_string(),
        ]
    }
    fn metrics(&self) -> &SegmentMetrics {
        &self.m
    }
}

impl MetricRow for PolishRow {
    const KEYS: &'static [&'static str] = &["controller"];
    fn keys(&self) -> Vec<String> {
        vec![self.controller.clone()]
    }
    fn metrics(&self) -> &SegmentMetrics {
        &self.m
    }
}

impl MetricRow for SweepRow {
    const KEYS: &'static [&'static str] = &["controller", "case", "k_e", "seed"];
    fn keys(&self) -> Vec<String> {
        vec![self.controller.clone(), self.case.to_string(), self.k_e.to_string(), self.seed.to_string()]
    }
    fn metrics(&self) -> &SegmentMetrics {
        &self.m
    }
}

fn write_csv(path: &Path, header: &[&str], rows: Vec<Vec<String>>) -> Result<(), StudyError> {
    let ser = |e: csv::Error| StudyError::Serialise { path: path.to_path_buf(), message: e.to_string() };
    let mut w = csv::Writer::from_path(path).map_err(ser)?;
    w.write_record(header).map_err(ser)?;
    for r in rows {
        w.write_record(&r).map_err(ser)?;
    }
    w.flush().map_err(io_err(path))
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), StudyError> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| StudyError::Serialise { path: path.to_path_buf(), message: e.to_string() })?;
    write_file(path, &text)
}
