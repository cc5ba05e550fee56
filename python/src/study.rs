//! `faac.study(out, ...)`: the comparative study, run by the function `faac study` runs
//! (`faac_cli::study::run::run_guarded`: the study under the output rule), with the GIL
//! released; its metrics come back as Python objects.

use std::path::PathBuf;

use faac_cli::engine::{Engine, EngineChoice};
use faac_cli::study::analysis::claims::{verdict_word, ClaimRow};
use faac_cli::study::run::{run_guarded, Outcome};
use faac_cli::study::setup::bench::FIG_CONTROLLERS;
use faac_cli::study::setup::options::{Options, SensitivityRun, StudyError};
use faac_cli::study::setup::scenarios::parse_case;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::error::fz_error;
use crate::program::read_bounded;

/// What a study run produced: the output folder, the report, every file, the timing, the
/// paper's claims with their verdicts, and the metric tables (Figs. 4–6, Table 9, the sweep).
#[pyclass(frozen, get_all, module = "faac")]
pub struct StudyResult {
    /// The output folder, as given.
    out: PathBuf,
    /// `report.md`'s path.
    report_md: PathBuf,
    /// `report.html`'s path.
    report_html: PathBuf,
    /// Every file written, relative to `out` (`manifest.json` aside).
    files: Vec<PathBuf>,
    /// The stages' wall times in seconds and the thread count (`timing.json`).
    timing: Py<PyAny>,
    /// One dict per claim and fairness setting (the rows of `claims.csv`).
    claims: Py<PyList>,
    /// Figs. 4–6: one dict per run (`metrics.json`'s rows).
    figs: Py<PyAny>,
    /// The polishing pass (Table 9): one dict per controller and seed (`polishing.json`'s rows).
    polish: Py<PyAny>,
    /// The ablation sweep's summary (`sweep_summary.json`'s rows).
    sweep: Py<PyAny>,
}

#[pymethods]
impl StudyResult {
    fn __repr__(&self) -> String {
        format!(
            "<faac.StudyResult {} ({} files, report {})>",
            self.out.display(),
            self.files.len(),
            self.report_md.display()
        )
    }
}

/// A serialisable value as the Python object `json.loads` makes of its JSON: dicts, lists,
/// floats, strings (non-finite floats become `None`, as in the study's JSON files).
fn to_py<T: serde::Serialize>(py: Python<'_>, value: &T) -> PyResult<Py<PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// One claim row as a dict with the columns of `claims.csv`, typed: numbers as floats (`None`
/// where absent), the verdicts as `claims.csv` writes them, the per-seed differences as pairs.
fn claim_dict<'py>(py: Python<'py>, r: &ClaimRow) -> PyResult<Bound<'py, PyDict>> {
    let o = &r.outcome;
    let holm = r.holm.filter(|h| h.tested);
    let d = PyDict::new(py);
    d.set_item("claim", r.claim)?;
    d.set_item("setting", r.setting)?;
    d.set_item("statement", o.claim.statement)?;
    d.set_item("paper", o.claim.paper)?;
    d.set_item("ours", o.ours.map(|e| e.value))?;
    d.set_item("ci_low", o.ours.map(|e| e.interval.low))?;
    d.set_item("ci_high", o.ours.map(|e| e.interval.high))?;
    d.set_item("seeds", o.seeds())?;
    d.set_item("margin", o.margin.map(|e| e.value))?;
    d.set_item("margin_low", o.margin.map(|e| e.interval.low))?;
    d.set_item("margin_high", o.margin.map(|e| e.interval.high))?;
    d.set_item("delta", o.claim.delta)?;
    d.set_item("unit", o.claim.unit)?;
    d.set_item("verdict", verdict_word(o.verdict))?;
    d.set_item("holm_level", holm.map(|h| h.level))?;
    d.set_item("holm_low", holm.map(|h| h.interval.low))?;
    d.set_item("holm_high", holm.map(|h| h.interval.high))?;
    d.set_item("verdict_holm", verdict_word(r.holm.map(|h| h.verdict)))?;
    d.set_item("rival", o.rival.clone())?;
    d.set_item("untracked", o.untracked.clone())?;
    d.set_item("detail", o.detail.clone())?;
    d.set_item("per_seed", o.per_seed.clone())?;
    Ok(d)
}

fn result(py: Python<'_>, out: PathBuf, o: Outcome) -> PyResult<StudyResult> {
    let claims = PyList::empty(py);
    for r in &o.claims {
        claims.append(claim_dict(py, r)?)?;
    }
    Ok(StudyResult {
        out,
        timing: to_py(py, &o.timing)?,
        claims: claims.unbind(),
        figs: to_py(py, &o.figs)?,
        polish: to_py(py, &o.polish)?,
        sweep: to_py(py, &o.sweep)?,
        report_md: o.report_md,
        report_html: o.report_html,
        files: o.files,
    })
}

/// The Python exception of a failed study: a bad option `ValueError`, a refused output folder
/// or a failed write `OSError`, anything else `RuntimeError`; the message is the CLI's.
fn study_error(e: StudyError) -> PyErr {
    let mut text = e.to_string();
    let mut cause = std::error::Error::source(&e);
    while let Some(c) = cause {
        text.push_str(&format!(": {c}"));
        cause = c.source();
    }
    match e {
        StudyError::Options(_) | StudyError::Variant(_) => PyValueError::new_err(text),
        StudyError::Io { .. } | StudyError::Out(_) => PyOSError::new_err(text),
        _ => PyRuntimeError::new_err(text),
    }
}

/// The engine of `engine` and `rules`: a rules file is read (64 MiB at most) and a file that
/// does not compile raises `FzError`; then the CLI's rule (`Engine::of_options`).
fn engine(py: Python<'_>, engine: Option<&str>, rules: Option<PathBuf>) -> PyResult<Engine> {
    let choice = match engine {
        None => None,
        Some("compiled") => Some(EngineChoice::Compiled),
        Some("reference") => Some(EngineChoice::Reference),
        Some(other) => {
            return Err(PyValueError::new_err(format!(
                "unknown engine `{other}` (expected \"compiled\" or \"reference\")"
            )))
        }
    };
    // The Python error of a rules file that cannot be read (`OSError`) or does not compile
    // (`FzError` with its diagnostics), kept here while the engine rule runs.
    let mut raised: Option<PyErr> = None;
    let read = |p: PathBuf| -> anyhow::Result<faac_cli::rules::Source> {
        let name = p.display().to_string();
        let bytes = match read_bounded(&p) {
            Ok(b) => b,
            Err(e) => {
                raised = Some(PyOSError::new_err(format!("cannot read {name}: {e}")));
                anyhow::bail!("cannot read {name}");
            }
        };
        let (text, compiled) = faac_dsl::compile_bytes(&name, &bytes);
        let text = text.into_owned();
        if compiled.program.is_none() {
            let rendered = faac_cli::rules::errors_report(&name, &text, &compiled.diagnostics);
            raised = Some(fz_error(py, &name, &text, &compiled.diagnostics, rendered));
            anyhow::bail!("{name} does not compile");
        }
        Ok(faac_cli::rules::Source { name, text, compiled })
    };
    let result = Engine::of_options(choice, rules, read);
    match (result, raised) {
        (Ok(e), _) => Ok(e),
        (Err(_), Some(err)) => Err(err),
        (Err(e), None) => Err(PyValueError::new_err(format!("{e:#}"))),
    }
}

/// The sensing cases: "A,B,C" or a list of letters; each once, in the order given.
fn cases(cases: Vec<String>) -> PyResult<Vec<faac_control::plant::SensingCase>> {
    let mut out = Vec::new();
    for c in cases.iter().flat_map(|c| c.split(',')) {
        let case = parse_case(c).ok_or_else(|| {
            PyValueError::new_err(format!("unknown sensing case `{c}` (expected A, B or C)"))
        })?;
        if !out.contains(&case) {
            out.push(case);
        }
    }
    if out.is_empty() {
        return Err(PyValueError::new_err("no sensing case given (expected some of A, B, C)"));
    }
    Ok(out)
}

fn sensitivity(s: &str) -> PyResult<SensitivityRun> {
    match s {
        "default" => Ok(SensitivityRun::Default),
        "full" => Ok(SensitivityRun::Full),
        "off" => Ok(SensitivityRun::Off),
        other => Err(PyValueError::new_err(format!(
            "unknown sensitivity `{other}` (expected \"default\", \"full\" or \"off\")"
        ))),
    }
}

/// study(out, *, quick=False, cases=("A", "B", "C"), controllers=None, rules=None, engine=None, sensitivity="default", threads=None, force=False, progress=False) -> StudyResult
/// --
///
/// Runs the comparative study into the folder `out`, as `faac study --out OUT` does (the same
/// function): `quick` the short runs and thin sweep of `--quick`; `cases` the sensing cases;
/// `controllers` the variants drawn in Figs. 4–6 (default aac1, faac_m, faac; every variant
/// runs in every experiment); `rules` a rules file for the reference evaluator; `engine`
/// `"compiled"` or `"reference"`; `sensitivity` `"default"` (the main job's small part),
/// `"full"` (`--sensitivity`) or `"off"` (none: the quickest); `threads` the worker threads
/// (default: rayon's, `RAYON_NUM_THREADS` or one per core); `force` writes into a non-empty
/// folder that no study wrote (`--force`); `progress` shows the progress lines on stderr.
/// `out` must be absent, empty or a previous study output (replaced). The GIL is released
/// while the study runs.
#[pyfunction]
#[pyo3(signature = (out, *, quick=false, cases=None, controllers=None, rules=None, engine=None, sensitivity="default", threads=None, force=false, progress=false))]
#[allow(clippy::too_many_arguments, reason = "the keyword arguments of `faac study`")]
pub fn study(
    py: Python<'_>,
    out: PathBuf,
    quick: bool,
    cases: Option<Vec<String>>,
    controllers: Option<Vec<String>>,
    rules: Option<PathBuf>,
    engine: Option<&str>,
    sensitivity: &str,
    threads: Option<usize>,
    force: bool,
    progress: bool,
) -> PyResult<StudyResult> {
    let opts = Options {
        out: out.clone(),
        cases: self::cases(cases.unwrap_or_else(|| vec!["A,B,C".to_string()]))?,
        controllers: controllers
            .unwrap_or_else(|| FIG_CONTROLLERS.iter().map(|s| (*s).to_string()).collect()),
        quick,
        engine: self::engine(py, engine, rules)?,
        progress,
        sensitivity: self::sensitivity(sensitivity)?,
    };
    let pool = match threads {
        Some(0) => return Err(PyValueError::new_err("threads must be at least 1")),
        n => rayon::ThreadPoolBuilder::new()
            .num_threads(n.unwrap_or(0))
            .build()
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start the study's threads: {e}")))?,
    };
    let outcome = py.allow_threads(|| pool.install(|| run_guarded(&opts, force))).map_err(study_error)?;
    result(py, out, outcome)
}
