//! `faac report RUN_DIR`: a run's `report.md` and self-contained `report.html`, in the study's
//! style ([`crate::report`], [`crate::plot`]), from the folder `faac run` wrote.
//!
//! Results first: the per-phase table ([`phase_rows`]: force mean, STD, min and max along F_d,
//! contact losses, missed cycles, compute p99.9; the very function `faac run` prints its end
//! table and metrics.json's `phase_table` with), then the force against F_d with contact shaded
//! and lift-offs marked, the adapted parameters λ_M,3, r_MD, λ_s with the tank energy and its
//! gate bound T_min, the timing histograms (period in ms, compute in µs), the safety events
//! (the safety stop, missed-cycle bursts, lift-offs), and a section per phase with its own
//! figures.
//!
//! What it reads, and how:
//! - `trace.csv`, by column name ([`trace::TraceReader`]: a trace with more columns reads), in
//!   one streaming pass for the table and the figures' min/max envelopes (1024 buckets, about
//!   one per pixel column, so a trace of hours is never held whole) and one more per timing
//!   histogram; a malformed line is a positioned error (`FILE:LINE:COLUMN`, the text, a hint).
//! - `metrics.json` (at most [`MAX_METRICS_BYTES`]): the controller, its F_contact and tank
//!   bounds, the outcome and the safety stop. A folder from before metrics.json recorded the
//!   parameters falls back to the built-in variant of that name.
//!
//! What it writes, under the output rule ([`crate::out_dir`]): `RUN_DIR/report.md`,
//! `RUN_DIR/report.html` and the figures in `RUN_DIR/report/` (with their own manifest, written
//! by `faac report`); an existing report is refused unless `force`; nothing is written through a
//! symbolic link; every file goes to a temporary name first and is renamed when whole. The
//! run's own manifest is left as the run wrote it: the report is derived from the files it
//! lists.

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::out_dir::{self, OutDir, Writer};
use crate::run_status::PhaseRow;

mod figures;
pub mod scan;
pub mod trace;

#[cfg(test)]
mod tests;

/// The largest metrics.json read, bytes.
pub const MAX_METRICS_BYTES: u64 = 16 << 20;

/// The report's files in the run folder: the two pages, and the figures' folder.
pub const REPORT_MD: &str = "report.md";
/// See [`REPORT_MD`].
pub const REPORT_HTML: &str = "report.html";
/// See [`REPORT_MD`].
pub const FIGURES: &str = "report";

/// What metrics.json says of the run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunInfo {
    /// The controller variant.
    pub controller: String,
    /// Its contact threshold F_contact (N).
    pub f_contact: f64,
    /// Its tank bounds T_min, T_max (J), when known.
    pub tank_min: Option<f64>,
    /// See `tank_min`.
    pub tank_max: Option<f64>,
    /// "completed", or why the run stopped early.
    pub outcome: String,
    /// The safety stop (limit, message, cycle), if one ended the run.
    pub stop: Option<(String, String, u64)>,
    /// Records sent by the loop, written to the trace.
    pub sent: Option<u64>,
    /// See `sent`.
    pub written: Option<u64>,
}

/// The key of metrics.json that holds the variant's parameters the report needs.
pub const PARAMS_KEY: &str = "controller_params";

/// The parameters metrics.json records for the report (under [`PARAMS_KEY`]).
pub fn params_json(cfg: &faac_control::config::ControllerConfig) -> serde_json::Value {
    serde_json::json!({
        "f_contact": cfg.params.f_contact,
        "tank_min": cfg.params.tank_min,
        "tank_max": cfg.params.tank_max,
        "sample_time": cfg.params.sample_time,
    })
}

impl RunInfo {
    /// Reads `dir/metrics.json`.
    pub fn read(dir: &Path) -> anyhow::Result<Self> {
        let path = dir.join("metrics.json");
        let bytes = out_dir::read_bounded(&path, MAX_METRICS_BYTES).with_context(|| {
            format!("cannot read {}: RUN_DIR must be a folder `faac run` wrote", path.display())
        })?;
        let m: serde_json::Value = serde_json::from_slice(out_dir::strip_bom(&bytes)).map_err(|e| {
            anyhow::anyhow!(
                "{}:{}:{}: not JSON: {e}\n  = hint: metrics.json is written by `faac run` at the end of a run",
                path.display(),
                e.line(),
                e.column()
            )
        })?;
        let controller = m["controller"]
            .as_str()
            .with_context(|| format!("{}: no string `controller`", path.display()))?
            .to_string();
        let p = &m[PARAMS_KEY];
        let (f_contact, tank_min, tank_max) = match p["f_contact"].as_f64() {
            Some(f) => (f, p["tank_min"].as_f64(), p["tank_max"].as_f64()),
            None => {
                let cfg = faac_control::variants::config(&controller).map_err(|e| {
                    anyhow::anyhow!(
                        "{}: no `{PARAMS_KEY}` and `{controller}` is not a built-in variant ({e}); \
                         hint: a run of today's `faac run` records them",
                        path.display()
                    )
                })?;
                (cfg.params.f_contact, Some(cfg.params.tank_min), Some(cfg.params.tank_max))
            }
        };
        let stop = m["stop"].as_object().map(|s| {
            let text = |k: &str| s.get(k).and_then(|v| v.as_str()).unwrap_or("").to_string();
            (text("limit"), text("message"), s.get("cycle").and_then(serde_json::Value::as_u64).unwrap_or(0))
        });
        Ok(Self {
            controller,
            f_contact,
            tank_min,
            tank_max,
            outcome: m["outcome"].as_str().unwrap_or("unknown").to_string(),
            stop,
            sent: m["records_sent"].as_u64(),
            written: m["records_written"].as_u64(),
        })
    }
}

/// Opens `dir/trace.csv`: a regular file, not through a link.
fn open_trace(dir: &Path) -> anyhow::Result<(std::fs::File, PathBuf)> {
    let path = dir.join("trace.csv");
    let file = open_regular(&path).with_context(|| {
        format!("cannot read {}: RUN_DIR must be a folder `faac run` wrote", path.display())
    })?;
    Ok((file, path))
}

/// `path` opened for reading: a regular file, never through a symbolic link.
fn open_regular(path: &Path) -> anyhow::Result<std::fs::File> {
    let meta = std::fs::symlink_metadata(path)?;
    anyhow::ensure!(!meta.file_type().is_symlink(), "a symbolic link: not followed");
    anyhow::ensure!(meta.is_file(), "not a regular file");
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(&mut options, libc::O_NOFOLLOW | libc::O_NONBLOCK);
    let file = options.open(path)?;
    anyhow::ensure!(file.metadata()?.is_file(), "not a regular file");
    Ok(file)
}

/// The per-phase table of the run whose trace is `trace`, with F_contact `f_contact` (N): one
/// pass over the trace ([`scan::scan`]). `faac run` prints it at its end and writes it to
/// metrics.json; the report shows it; the same function makes it for both.
pub fn phase_rows(trace: &Path, f_contact: f64) -> anyhow::Result<Vec<PhaseRow>> {
    let file = open_regular(trace).with_context(|| format!("cannot read {}", trace.display()))?;
    Ok(scan::scan(file, trace, f_contact)?.rows())
}

/// What [`write`] wrote.
#[derive(Debug, Clone)]
pub struct Written {
    /// The two pages.
    pub markdown: PathBuf,
    /// See `markdown`.
    pub html: PathBuf,
    /// The per-phase table it shows.
    pub table: Vec<PhaseRow>,
}

/// Checks that `dir` is a run folder the report may be written into: a folder (not through a
/// link) holding a trace, with no report yet unless `force`. Creates nothing.
fn check_dir(dir: &Path, force: bool) -> anyhow::Result<out_dir::Plan> {
    let exists = out_dir::check_no_symlink(dir)?;
    anyhow::ensure!(exists, "{}: no such folder (RUN_DIR is the folder `faac run` wrote)", dir.display());
    anyhow::ensure!(dir.is_dir(), "{}: not a folder (RUN_DIR is the folder `faac run` wrote)", dir.display());
    for name in [REPORT_MD, REPORT_HTML] {
        let path = dir.join(name);
        match std::fs::symlink_metadata(&path) {
            Ok(m) if m.file_type().is_symlink() => {
                anyhow::bail!("{} is a symbolic link: refusing to write through it", path.display())
            }
            Ok(m) if !m.is_file() => anyhow::bail!("{} exists and is not a regular file", path.display()),
            Ok(_) if !force => anyhow::bail!(
                "{} exists: refusing to overwrite a report (--force replaces it)",
                path.display()
            ),
            _ => {}
        }
    }
    Ok(OutDir::check(&dir.join(FIGURES), Writer::Report, force)?)
}

/// Writes the report of the run in `dir` (module doc); an existing report is replaced only
/// with `force`.
pub fn write(dir: &Path, force: bool) -> anyhow::Result<Written> {
    let plan = check_dir(dir, force)?;
    let info = RunInfo::read(dir)?;
    let (file, trace) = open_trace(dir)?;
    let scan = scan::scan(file, &trace, info.f_contact)?;
    anyhow::ensure!(scan.rows > 0, "{}: no rows after the header: the run wrote no cycle", trace.display());
    let timing = timing_bins(dir, &scan)?;
    let mut figures = plan.create()?;
    let report = build(&info, &scan, dir, |stem, fig| draw(&mut figures, stem, fig), timing)?;
    figures.finish(Some(serde_json::json!({ "report_of": dir.display().to_string() })))?;
    let title = format!(
        "Run report: {}",
        dir.file_name().map_or(dir.display().to_string(), |n| n.to_string_lossy().into_owned())
    );
    let html = report.to_html(&title, dir)?;
    let markdown = dir.join(REPORT_MD);
    let page = dir.join(REPORT_HTML);
    out_dir::write_file(&markdown, report.to_markdown().as_bytes(), force, &[])?;
    out_dir::write_file(&page, html.as_bytes(), force, &[])?;
    Ok(Written { markdown, html: page, table: scan.rows() })
}

/// The report at the end of `faac run` (`force`: the run's own `--force`, which let it write
/// into a folder that may hold an older report): written, or the reason it was not, on stderr.
/// A report that fails never fails the run: the trace and metrics are already in place; only a
/// closed stderr is returned (the console's rule).
pub fn after_run(dir: &Path, force: bool) -> Result<(), crate::console::ConsoleError> {
    match write(dir, force) {
        Ok(w) => crate::stderrln!("report: {}", w.html.display()),
        Err(e) => crate::stderrln!(
            "warning: the report was not written ({e:#}); the run's files are whole: `faac report {}` retries",
            dir.display()
        ),
    }
}

/// The timing histograms' bins: a second pass per column over the range the first pass's
/// percentiles chose.
type TimingBins = ((f64, Vec<u64>, u64), (f64, Vec<u64>, u64));

fn timing_bins(dir: &Path, scan: &scan::Scan) -> anyhow::Result<TimingBins> {
    let hi_p = figures::timing_range(scan.period.percentile(99.9) * 1e3, scan.dt * 1e3);
    let hi_c = figures::timing_range(scan.compute.percentile(99.9) * 1e6, 0.0);
    let (f, path) = open_trace(dir)?;
    let (cp, ap) = scan::bin_column(f, &path, "period_s", 1e3, hi_p, figures::TIMING_BINS)?;
    let (f, path) = open_trace(dir)?;
    let (cc, ac) = scan::bin_column(f, &path, "compute_s", 1e6, hi_c, figures::TIMING_BINS)?;
    Ok(((hi_p, cp, ap), (hi_c, cc, ac)))
}

/// A figure as `<stem>.svg` and `<stem>.png` in the figures' folder.
enum Fig {
    Profile(crate::plot::Profile),
    Histograms(crate::plot::Histograms),
}

fn draw(dir: &mut OutDir, stem: &str, fig: Fig) -> anyhow::Result<()> {
    for ext in ["svg", "png"] {
        let name = format!("{stem}.{ext}");
        dir.write(&name, |p| match &fig {
            Fig::Profile(f) => crate::plot::save_as(f, p).map_err(anyhow::Error::from),
            Fig::Histograms(f) => crate::plot::save_as(f, p).map_err(anyhow::Error::from),
        })?;
    }
    Ok(())
}

mod build;
use build::build;
