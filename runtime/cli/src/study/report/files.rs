//! The study's files: the output folder, the traces, the CSV and JSON files of the results and
//! analyses, and the report as Markdown and self-contained HTML; with the readers of the files
//! a merge of shards reads back.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::metrics::SegmentMetrics;
use crate::report::Report;
use crate::study::analysis::mechanisms::{AblationDiff, ActivitySummary, Mechanisms};
use crate::study::analysis::regime::{ComboSummary, RegimeFindings, Table6};
use crate::study::analysis::scenario_map::Cell as MapCell;
use crate::study::analysis::Analyses;
use crate::study::experiments::figs::FigRow;
use crate::study::experiments::mechanisms::{ActivityRow, Coverage, CoverageRow, MapInput, MechRuns};
use crate::study::experiments::polishing::PolishRow;
use crate::study::experiments::regime::{ComboRun, RegimeRuns};
use crate::study::experiments::sweep::SweepRow;
use crate::study::experiments::Results;
use crate::study::report::mechanisms::{
    activity_cells, coverage_cells, summary_cells, summary_header, ACTIVITY_HEADER, COVERAGE_HEADER,
};
use crate::study::report::regime::{combo_cells, combo_summary_cells, COMBO_HEADER, COMBO_SUMMARY_HEADER};
use crate::study::setup::mechanisms::MechSetup;
use crate::study::setup::options::StudyError;
use crate::study::setup::provenance::Provenance;
use crate::study::setup::regime::{plant_choices, RegimeSetup};
use crate::study::setup::scenarios::{case_letter, parse_case, Setup};
use faac_control::sim::Trace;

/// The output folder and every file written into it, relative to it, in order.
pub struct OutDir<'a> {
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
    fn trace(&mut self, rel: String, tr: &Trace, prov: &Provenance) -> Result<(), StudyError> {
        self.write(rel, |p| write_trace_csv(p, tr, prov)).map(drop)
    }

    /// Writes metric rows as CSV: the rows' own columns, [`METRIC_HEADER`], then the provenance.
    pub fn metrics_csv<R: MetricRow>(
        &mut self,
        rel: &str,
        rows: &[R],
        prov: &Provenance,
    ) -> Result<(), StudyError> {
        let mut header = R::KEYS.to_vec();
        header.extend_from_slice(METRIC_HEADER);
        header.extend_from_slice(&Provenance::CSV_HEADER);
        let rows = rows
            .iter()
            .map(|r| {
                let mut v = r.keys();
                v.extend(metric_cells(r.metrics()));
                v.extend(prov.csv_cells());
                v
            })
            .collect();
        self.write(rel, |p| write_csv(p, &header, rows)).map(drop)
    }

    /// Writes a CSV file of `rows` under `header`, each row ending with the provenance.
    pub fn csv(
        &mut self,
        rel: &str,
        header: &[&str],
        rows: Vec<Vec<String>>,
        prov: &Provenance,
    ) -> Result<(), StudyError> {
        let mut header = header.to_vec();
        header.extend_from_slice(&Provenance::CSV_HEADER);
        let rows = rows
            .into_iter()
            .map(|mut r| {
                r.extend(prov.csv_cells());
                r
            })
            .collect();
        self.write(rel, |p| write_csv(p, &header, rows)).map(drop)
    }

    /// Writes `value` as pretty-printed JSON.
    pub fn json<T: Serialize>(&mut self, rel: &str, value: &T) -> Result<(), StudyError> {
        self.write(rel, |p| write_json(p, value)).map(drop)
    }

    /// Writes a text file; returns its full path.
    pub fn text(&mut self, rel: &str, text: &str) -> Result<PathBuf, StudyError> {
        self.write(rel, |p| write_file(p, text))
    }
}

/// Writes the traces of Figs. 4–6 (of the `selected` controllers) and of the polishing pass,
/// the metric tables of both (CSV and JSON), the sweep's runs and summary, and the setup; each
/// file records the rules, their SHA-256 and the engine ([`Provenance`]). The claims, the
/// fairness arms and the sensitivity are written by `evidence::write_evidence`.
pub fn write_data(
    res: &Results,
    an: &Analyses,
    selected: &[String],
    dir: &mut OutDir,
) -> Result<(), StudyError> {
    let prov = &res.bench.provenance;
    for (run, tr) in res.figs.runs.iter().zip(&res.figs.traces) {
        if selected.iter().any(|c| c == &run.controller) {
            let rel = format!("traces/fig_{}_{}_{:.0}.csv", case_letter(run.case), run.controller, run.k_e);
            dir.trace(rel, tr, prov)?;
        }
    }
    for (c, tr) in res.polish.controllers.iter().zip(&res.polish.traces) {
        dir.trace(format!("traces/polish_{c}.csv"), tr, prov)?;
    }
    dir.metrics_csv("metrics.csv", &res.figs.rows, prov)?;
    dir.json("metrics.json", &Recorded { provenance: prov, rows: &res.figs.rows })?;
    dir.metrics_csv("polishing.csv", &res.polish.rows, prov)?;
    dir.json("polishing.json", &Recorded { provenance: prov, rows: &res.polish.rows })?;
    dir.metrics_csv("sweep.csv", &res.sweep.rows, prov)?;
    dir.json("sweep_summary.json", &Recorded { provenance: prov, rows: &res.sweep.summary })?;
    write_mechanisms(&res.mechanisms, &an.mechanisms, prov, dir)?;
    write_regime(&res.mechanisms, &res.regime, &an.regime, prov, dir)?;
    dir.json("setup.json", &SetupFile { provenance: prov, setup: &res.bench.setup })?;
    if let Some(cells) = &an.scenario_map {
        write_scenario_map(cells, prov, dir)?;
    }
    Ok(())
}

/// `scenario_map.csv`: one row per cell and controller.
pub fn write_scenario_map(cells: &[MapCell], prov: &Provenance, dir: &mut OutDir) -> Result<(), StudyError> {
    let mut header = vec!["lip", "feed_m_s", "crown_m", "first", "controller", "seed", "f_d"];
    header.extend_from_slice(METRIC_HEADER);
    let rows = cells
        .iter()
        .flat_map(|c| {
            c.rows.iter().map(move |r| {
                let mut row = vec![
                    c.lip.to_string(),
                    c.feed.to_string(),
                    c.crown.to_string(),
                    c.first.clone().unwrap_or_default(),
                    r.controller.clone(),
                    r.seed.to_string(),
                    r.f_d.to_string(),
                ];
                row.extend(metric_cells(&r.m));
                row
            })
        })
        .collect();
    dir.csv("scenario_map.csv", &header, rows, prov)
}

/// A JSON output: what it ran on, then its rows.
#[derive(Serialize)]
pub struct Recorded<'a, T: Serialize> {
    /// Rules, SHA-256, engine, variants.
    pub provenance: &'a Provenance,
    /// The rows.
    pub rows: &'a T,
}

/// `setup.json`: what the study ran on, then the setup's fields.
#[derive(Serialize)]
struct SetupFile<'a> {
    provenance: &'a Provenance,
    #[serde(flatten)]
    setup: &'a Setup,
}

/// The mechanisms experiment: the activity and coverage tables as CSV (the report's cells) and
/// the whole result, runs and findings, as JSON.
fn write_mechanisms(
    m: &MechRuns,
    found: &Mechanisms,
    prov: &Provenance,
    dir: &mut OutDir,
) -> Result<(), StudyError> {
    /// `mechanisms.json`'s rows: the runs, then what they say together.
    #[derive(Serialize)]
    struct MechanismsFile<'a> {
        setup: &'a MechSetup,
        scenarios: &'a [(String, String)],
        inputs: &'a [MapInput],
        seeds: &'a [u64],
        activity: &'a [ActivityRow],
        summary: &'a [ActivitySummary],
        coverage: &'a [CoverageRow],
        pooled: &'a [Coverage],
        diffs: &'a [AblationDiff],
        warnings: &'a [String],
    }
    dir.csv(
        "mechanisms_activity.csv",
        ACTIVITY_HEADER,
        m.activity.iter().map(activity_cells).collect(),
        prov,
    )?;
    dir.csv(
        "mechanisms_activity_summary.csv",
        &summary_header().iter().map(String::as_str).collect::<Vec<_>>(),
        found.summary.iter().map(summary_cells).collect(),
        prov,
    )?;
    dir.csv(
        "mechanisms_coverage.csv",
        COVERAGE_HEADER,
        m.coverage.iter().map(coverage_cells).collect(),
        prov,
    )?;
    let file = MechanismsFile {
        setup: &m.setup,
        scenarios: &m.scenarios,
        inputs: &m.inputs,
        seeds: &m.seeds,
        activity: &m.activity,
        summary: &found.summary,
        coverage: &m.coverage,
        pooled: &found.pooled,
        diffs: &found.diffs,
        warnings: &found.warnings,
    };
    dir.json("mechanisms.json", &Recorded { provenance: prov, rows: &file })
}

/// The regime runs: `faac` under each combination as CSV (the report's cells), and the runs,
/// their findings and the UR-like plant's values and choices as JSON.
fn write_regime(
    m: &MechRuns,
    reg: &RegimeRuns,
    found: &RegimeFindings,
    prov: &Provenance,
    dir: &mut OutDir,
) -> Result<(), StudyError> {
    /// `mechanisms_regime.json`'s rows.
    #[derive(Serialize)]
    struct RegimeFile<'a> {
        setup: &'a RegimeSetup,
        /// (name, value, lo, hi, unit, reason), SI.
        plant_choices: Vec<(String, f64, f64, f64, String, String)>,
        eps_half_width: f64,
        seeds: &'a [u64],
        combos: &'a [ComboRun],
        vs_no_rqsfm: &'a [Option<(String, f64, f64)>],
        summary: &'a [ComboSummary],
        table6: Option<&'a Table6>,
    }
    let cells = reg.combos.iter().zip(&found.vs_no_rqsfm).map(|(c, v)| combo_cells(c, v.as_ref())).collect();
    dir.csv("mechanisms_combos.csv", COMBO_HEADER, cells, prov)?;
    let cells = found.summary.iter().map(combo_summary_cells).collect();
    dir.csv("mechanisms_combos_summary.csv", COMBO_SUMMARY_HEADER, cells, prov)?;
    let file = RegimeFile {
        setup: &m.regime,
        plant_choices: plant_choices(&m.regime)
            .into_iter()
            .map(|c| (c.name, c.value, c.lo, c.hi, c.unit, c.reason))
            .collect(),
        eps_half_width: reg.eps_half_width,
        seeds: &m.seeds,
        combos: &reg.combos,
        vs_no_rqsfm: &found.vs_no_rqsfm,
        summary: &found.summary,
        table6: found.table6.as_ref(),
    };
    dir.json("mechanisms_regime.json", &Recorded { provenance: prov, rows: &file })
}

/// Writes `report.md` and the self-contained `report.html`; returns their paths.
pub fn write_report(report: &Report, dir: &mut OutDir) -> Result<(PathBuf, PathBuf), StudyError> {
    let md = dir.text("report.md", &report.to_markdown())?;
    let html = report.to_html("FAAC comparative study (simulation)", dir.root)?;
    let html = dir.text("report.html", &html)?;
    Ok((md, html))
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> StudyError + '_ {
    move |source| StudyError::Io { path: path.to_path_buf(), source }
}

fn write_file(path: &Path, text: &str) -> Result<(), StudyError> {
    std::fs::write(path, text).map_err(io_err(path))
}

fn write_trace_csv(path: &Path, tr: &Trace, prov: &Provenance) -> Result<(), StudyError> {
    use std::fmt::Write as _;
    let [rules, sha, engine] = prov.csv_cells().map(|c| csv_field(&c));
    let mut s = String::with_capacity(tr.t.len() * (120 + rules.len() + sha.len() + engine.len()));
    s.push_str("t,f_d,f_true,f_meas,x,x_c,lambda_m3,lambda_d3,lambda_k3,r_md,lambda_s,tank,");
    s.push_str(&Provenance::CSV_HEADER.join(","));
    s.push('\n');
    for i in 0..tr.t.len() {
        let o = &tr.out[i];
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{rules},{sha},{engine}",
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

/// A CSV field, quoted when it holds a comma, a quote or a line break (RFC 4180).
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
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
pub trait MetricRow {
    /// Names of the row's own columns.
    const KEYS: &'static [&'static str];
    /// The row's own cells.
    fn keys(&self) -> Vec<String>;
    /// The metrics.
    fn metrics(&self) -> &SegmentMetrics;
}

impl MetricRow for FigRow {
    const KEYS: &'static [&'static str] = &["case", "controller", "k_e", "seed", "segment", "f_d"];
    fn keys(&self) -> Vec<String> {
        vec![
            self.case.to_string(),
            self.controller.clone(),
            self.k_e.to_string(),
            self.seed.to_string(),
            self.segment.to_string(),
            self.f_d.to_string(),
        ]
    }
    fn metrics(&self) -> &SegmentMetrics {
        &self.m
    }
}

impl MetricRow for PolishRow {
    const KEYS: &'static [&'static str] = &["controller", "seed", "f_d"];
    fn keys(&self) -> Vec<String> {
        vec![self.controller.clone(), self.seed.to_string(), self.f_d.to_string()]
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

/// A number as the study writes it (Rust's shortest round-trip form, `NaN`, `inf`).
pub(crate) fn parse_f64(cell: &str) -> Result<f64, String> {
    cell.parse().map_err(|_| format!("`{cell}` is not a number"))
}

/// Parses the [`METRIC_HEADER`] cells of a row back into metrics (the inverse of
/// `metric_cells`, bit for bit).
pub fn parse_metrics(cells: &[String]) -> Result<SegmentMetrics, String> {
    if cells.len() < METRIC_HEADER.len() {
        return Err(format!("{} metric cells, expected {}", cells.len(), METRIC_HEADER.len()));
    }
    let opt = |c: &str| if c.is_empty() { Ok(None) } else { parse_f64(c).map(Some) };
    let bool_cell = |c: &str| c.parse::<bool>().map_err(|_| format!("`{c}` is not true or false"));
    Ok(SegmentMetrics {
        first_contact: opt(&cells[0])?,
        overshoot_pct: parse_f64(&cells[1])?,
        settling_time: opt(&cells[2])?,
        ss_mean_error: parse_f64(&cells[3])?,
        ss_std: parse_f64(&cells[4])?,
        max_abs_error: parse_f64(&cells[5])?,
        min_force: parse_f64(&cells[6])?,
        max_force: parse_f64(&cells[7])?,
        force_std: parse_f64(&cells[8])?,
        contact_losses: cells[9].parse().map_err(|_| format!("`{}` is not a count", cells[9]))?,
        time_detached: parse_f64(&cells[10])?,
        diverged: bool_cell(&cells[11])?,
    })
}

/// Parses a row of `sweep.csv` back.
pub fn parse_sweep_row(row: &[String]) -> Result<SweepRow, String> {
    if row.len() < 4 + METRIC_HEADER.len() {
        return Err(format!("a sweep row has {} cells", row.len()));
    }
    let case = parse_case(&row[1]).map(case_letter).ok_or_else(|| format!("unknown case `{}`", row[1]))?;
    Ok(SweepRow {
        controller: row[0].clone(),
        case,
        k_e: parse_f64(&row[2])?,
        seed: row[3].parse().map_err(|_| format!("`{}` is not a seed", row[3]))?,
        m: parse_metrics(&row[4..])?,
    })
}

/// Parses the rows of `scenario_map.csv` back into cells (consecutive rows of one cell).
pub fn parse_map_cells(rows: &[Vec<String>]) -> Result<Vec<MapCell>, String> {
    let mut cells: Vec<MapCell> = Vec::new();
    for row in rows {
        if row.len() < 7 + METRIC_HEADER.len() {
            return Err(format!("a scenario map row has {} cells", row.len()));
        }
        let lip = row[0].parse::<bool>().map_err(|_| format!("lip `{}`", row[0]))?;
        let (feed, crown) = (parse_f64(&row[1])?, parse_f64(&row[2])?);
        let first = Some(row[3].clone()).filter(|f| !f.is_empty());
        let seed = row[5].parse().map_err(|_| format!("`{}` is not a seed", row[5]))?;
        let polish = PolishRow {
            controller: row[4].clone(),
            seed,
            f_d: parse_f64(&row[6])?,
            m: parse_metrics(&row[7..])?,
        };
        match cells.last_mut() {
            Some(c)
                if c.lip == lip
                    && c.feed.to_bits() == feed.to_bits()
                    && c.crown.to_bits() == crown.to_bits() =>
            {
                c.rows.push(polish);
            }
            _ => cells.push(MapCell { feed, crown, lip, first, rows: vec![polish] }),
        }
    }
    Ok(cells)
}
