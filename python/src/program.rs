//! `faac.load(path)` and `faac.shipped()`: a file's maps and variants on one engine.

use std::io::Read as _;
use std::path::Path;
use std::sync::Arc;

use faac_cli::systems::{self, Format};
use faac_dsl::ir::{self, System};
use pyo3::exceptions::{PyKeyError, PyOSError, PyValueError};
use pyo3::prelude::*;

use crate::control::Controller;
use crate::error::fz_error;
use crate::maps::{Kernel, Map};

/// The largest file `load` reads, in bytes: far beyond any rules file (the shipped one is
/// ~20 kB; fuzzylite's largest example engine ~300 kB).
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// Where a program's maps are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Engine {
    /// The reference evaluator (`faac.load`).
    Reference,
    /// The compiled engine's cached shared library (`program.compile()`).
    Compiled,
    /// The generated functions compiled into `faac-control` (`faac.shipped()`); another
    /// defuzzifier than the declared one goes to the compiled engine.
    Shipped,
}

impl Engine {
    fn name(self) -> &'static str {
        match self {
            Engine::Reference => "reference",
            Engine::Compiled => "compiled",
            Engine::Shipped => "shipped",
        }
    }
}

/// A file read and checked.
#[derive(Debug)]
pub struct Source {
    /// The path as given.
    pub name: String,
    /// Its format.
    pub format: Format,
    /// Every map (a `.fz` file's maps; an FLL or FIS file's one engine).
    pub systems: Vec<System>,
    /// The `.fz` program (variants, parameters); `None` for FLL and FIS.
    pub program: Option<Arc<ir::Program>>,
}

/// The maps and variants of a file (`faac.load`) or of the shipped rules (`faac.shipped()`),
/// evaluated by one engine: `engine` is `"reference"`, `"compiled"` or `"shipped"`.
#[pyclass(frozen, module = "faac")]
pub struct Program {
    pub(crate) source: Arc<Source>,
    pub(crate) engine: Engine,
}

pub(crate) fn read_bounded(path: &Path) -> std::io::Result<Vec<u8>> {
    let file = std::fs::File::open(path)?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(std::io::Error::other(format!("larger than {MAX_FILE_BYTES} bytes")));
    }
    Ok(bytes)
}

/// Reads `bytes` as `format`: the systems (and, for `.fz`, the program) or an `FzError`.
fn read(py: Python<'_>, name: String, bytes: &[u8], format: Format) -> PyResult<Source> {
    if format == Format::Fz {
        let (text, compiled) = faac_dsl::compile_bytes(&name, bytes);
        return match compiled.program {
            Some(p) => Ok(Source { name, format, systems: p.maps.clone(), program: Some(Arc::new(p)) }),
            None => {
                let rendered = faac_cli::rules::errors_report(&name, &text, &compiled.diagnostics);
                Err(fz_error(py, &name, &text, &compiled.diagnostics, rendered))
            }
        };
    }
    let loaded = systems::read_bytes(name.clone(), bytes, format);
    if loaded.has_errors() {
        return Err(fz_error(py, &name, &loaded.text, &loaded.diagnostics, loaded.report()));
    }
    Ok(Source { name, format, systems: loaded.systems, program: None })
}

fn parse_format(s: Option<&str>, path: &Path) -> PyResult<Format> {
    match s {
        Some("fz") => Ok(Format::Fz),
        Some("fll") => Ok(Format::Fll),
        Some("fis") => Ok(Format::Fis),
        Some(other) => Err(PyValueError::new_err(format!("format `{other}`: expected \"fz\", \"fll\" or \"fis\""))),
        None => Format::of(path).ok_or_else(|| {
            PyValueError::new_err(format!(
                "cannot tell the format of `{}` from its extension (.fz, .fll, .fis); pass format=\"fz\"|\"fll\"|\"fis\"",
                path.display()
            ))
        }),
    }
}

/// load(path, format=None)
/// --
///
/// Reads a `.fz`, fuzzylite `.fll` or MATLAB `.fis` file (format from the extension unless
/// given) and returns its `Program` on the reference evaluator. A file that does not compile
/// raises `FzError`; one that cannot be read, `OSError`.
#[pyfunction]
#[pyo3(signature = (path, format = None))]
pub fn load(py: Python<'_>, path: std::path::PathBuf, format: Option<&str>) -> PyResult<Program> {
    let format = parse_format(format, &path)?;
    let name = path.display().to_string();
    let bytes = read_bounded(&path).map_err(|e| PyOSError::new_err(format!("cannot read `{name}`: {e}")))?;
    let source = read(py, name, &bytes, format)?;
    Ok(Program { source: Arc::new(source), engine: Engine::Reference })
}

/// shipped()
/// --
///
/// The shipped rules, `rules/faac.fz` as compiled into the library: its maps run the
/// generated code (`faac_control::maps`, compiled speed), its controllers the compiled maps.
#[pyfunction]
pub fn shipped(py: Python<'_>) -> PyResult<Program> {
    let name = faac_cli::engine::SHIPPED_RULES_NAME.to_string();
    let source = read(py, name, faac_cli::engine::SHIPPED_RULES.as_bytes(), Format::Fz)?;
    Ok(Program { source: Arc::new(source), engine: Engine::Shipped })
}

impl Program {
    fn system(&self, name: &str) -> PyResult<&System> {
        self.source.systems.iter().find(|s| s.name == name).ok_or_else(|| {
            let names: Vec<&str> = self.source.systems.iter().map(|s| s.name.as_str()).collect();
            PyKeyError::new_err(format!(
                "no map `{name}` in `{}`; its maps are: {}",
                self.source.name,
                names.join(", ")
            ))
        })
    }
}

#[pymethods]
impl Program {
    /// The file's path as given (`rules/faac.fz` for the shipped rules).
    #[getter]
    fn path(&self) -> &str {
        &self.source.name
    }

    /// The file's format: `"fz"`, `"fll"` or `"fis"`.
    #[getter]
    fn format(&self) -> &'static str {
        match self.source.format {
            Format::Fz => "fz",
            Format::Fll => "fll",
            Format::Fis => "fis",
        }
    }

    /// `"reference"`, `"compiled"` or `"shipped"`: where `map()` evaluates.
    #[getter]
    fn engine(&self) -> &'static str {
        self.engine.name()
    }

    /// The names of the maps, in declaration order (an FLL or FIS file holds one).
    #[getter]
    fn maps(&self) -> Vec<String> {
        self.source.systems.iter().map(|s| s.name.clone()).collect()
    }

    /// The names of the controller variants, in declaration order (none for FLL and FIS).
    #[getter]
    fn variants(&self) -> Vec<String> {
        self.source
            .program
            .as_ref()
            .map_or_else(Vec::new, |p| p.variants.iter().map(|v| v.name.clone()).collect())
    }

    /// map(name=None, defuzz=None)
    /// --
    ///
    /// The map `name` (the only one when the file holds one) on this program's engine.
    /// `defuzz` replaces every integral defuzzifier's sampling: `"exact"`, `"samples:N"` (N
    /// points, both ends) or `"midpoint:N"` (fuzzylite's N midpoints).
    #[pyo3(signature = (name = None, defuzz = None))]
    fn map(&self, py: Python<'_>, name: Option<&str>, defuzz: Option<&str>) -> PyResult<Map> {
        let system = match name {
            Some(n) => self.system(n)?,
            None if self.source.systems.len() == 1 => &self.source.systems[0],
            None => {
                return Err(PyValueError::new_err(format!(
                    "`{}` holds {} maps ({}); name one: program.map(NAME)",
                    self.source.name,
                    self.source.systems.len(),
                    self.maps().join(", ")
                )))
            }
        };
        let mut system = system.clone();
        if let Some(d) = defuzz {
            let sampling = faac_dsl::front::parse_sampling(d)
                .map_err(|e| PyValueError::new_err(format!("defuzz={d:?}: {e}")))?;
            system.set_sampling(sampling);
        }
        faac_cli::import::check_evaluable(&system).map_err(|e| PyValueError::new_err(format!("{e:#}")))?;
        let kernel = Kernel::new(py, self.engine, &system, defuzz.is_some())?;
        Ok(Map::new(system, kernel))
    }

    /// compile()
    /// --
    ///
    /// The same program on the compiled engine: each map's generated Rust built once (with
    /// rustc, `-C opt-level=3`) into a verified shared library in the private cache
    /// (`$FAAC_CACHE_DIR`, else `$XDG_CACHE_HOME/faac`, else `~/.cache/faac`) and loaded in
    /// this process.
    fn compile(&self) -> Program {
        Program { source: Arc::clone(&self.source), engine: Engine::Compiled }
    }

    /// controller(variant, x_c0=(0, 0, 0), r_ee=diag(1, -1, -1))
    /// --
    ///
    /// A FAAC controller of `variant`, at rest at `x_c0` with tool rotation `r_ee` (3×3, its
    /// columns the tool's axes in the world frame; the default points the tool down). Its maps
    /// run on this program's engine.
    #[pyo3(signature = (variant, x_c0 = None, r_ee = None))]
    fn controller(
        &self,
        py: Python<'_>,
        variant: &str,
        x_c0: Option<&Bound<'_, PyAny>>,
        r_ee: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Controller> {
        Controller::new(py, self, variant, x_c0, r_ee)
    }

    /// simulate(variant, steps, k_e=1e4, gap=1e-3, f_d=((0.0, 20.0),), sensing="filtered", seed=0)
    /// --
    ///
    /// Runs `variant` on the simulated plant (`faac_control::sim`, the study's inner loop,
    /// contact plane and sensor): a flat surface of stiffness `k_e` (N/m) `gap` (m) below the
    /// tool, the desired force schedule `f_d` as (from time s, N) pairs, sensing `"ideal"`,
    /// `"noisy"` or `"filtered"`, noise `seed`. Returns a dict of NumPy arrays, one value per
    /// step (`faac.simulate` wraps it in a pandas DataFrame when pandas is installed).
    #[pyo3(signature = (variant, steps, k_e = 1e4, gap = 1e-3, f_d = vec![(0.0, 20.0)], sensing = "filtered", seed = 0))]
    #[allow(clippy::too_many_arguments, reason = "the scenario's keyword arguments, as Python sees them")]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        variant: &str,
        steps: usize,
        k_e: f64,
        gap: f64,
        f_d: Vec<(f64, f64)>,
        sensing: &str,
        seed: u64,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let scenario = crate::control::ScenarioArgs { steps, k_e, gap, f_d, sensing, seed };
        crate::control::simulate(py, self, variant, &scenario)
    }

    fn __repr__(&self) -> String {
        format!(
            "<faac.Program {} ({} engine): maps {:?}, variants {:?}>",
            self.source.name,
            self.engine.name(),
            self.maps(),
            self.variants()
        )
    }
}
