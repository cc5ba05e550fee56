//! The FAAC controller from Python: `program.controller(variant)` and `program.simulate(...)`.
//!
//! Vectors are 3 floats (a NumPy array or any sequence) in the world frame, SI units, the
//! sensor's sign convention (`f_ext` is the force the environment exerts on the tool, `f_d` the
//! force the surface should exert, along the outward normal). `r_ee` is the tool rotation R_EE
//! as a 3×3 matrix whose columns are the tool's x, y, z axes in the world frame (NumPy's
//! `r_ee[:, 2]` is the tool z axis), as the Rust `Matrix3` holds it.

use std::sync::Arc;

use faac_control::config::ControllerConfig;
use faac_control::controller::{Controller as Inner, StepInput, StepOutput};
use faac_control::plant::SensingCase;
use faac_control::sim::{simulate as run_sim, Scenario};
use nalgebra::{Matrix3, Vector3};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::program::{Engine, Program};

/// Three floats from a float64 NumPy array or a sequence; the error names the argument.
pub fn vec3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector3<f64>> {
    let bad =
        || PyValueError::new_err(format!("{what}: expected 3 floats (a vector in the world frame, SI)"));
    if let Ok(a) = obj.downcast::<PyArray1<f64>>() {
        // SAFETY: the GIL is held and the view lives only for these three reads; this package
        // never holds a mutable view of a caller's array (rust-numpy's borrow tracking, which
        // `readonly()` would add, costs more than the controller step itself). A contiguous
        // array is read as a slice (no ndarray view to build: the most of this call's cost).
        if let Ok(&[x, y, z]) = unsafe { a.as_slice() } {
            return Ok(Vector3::new(x, y, z));
        }
        let v = unsafe { a.as_array() };
        return match v.len() {
            3 => Ok(Vector3::new(v[0], v[1], v[2])),
            _ => Err(bad()),
        };
    }
    obj.extract::<[f64; 3]>().map(Vector3::from).map_err(|_| bad())
}

/// A 3×3 matrix from a float64 NumPy array or nested sequences, `m[i][j]` row `i`, column `j`.
pub fn mat3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Matrix3<f64>> {
    let bad = || {
        PyValueError::new_err(format!(
            "{what}: expected a 3×3 matrix (its columns the tool's axes in the world frame)"
        ))
    };
    if let Ok(a) = obj.downcast::<PyArray2<f64>>() {
        // SAFETY: as in `vec3`: the GIL is held, the view is read at once and dropped. A
        // C-contiguous array (NumPy's default) is read as a row-major slice.
        if a.is_c_contiguous() {
            if let Ok(m) = unsafe { a.as_slice() } {
                if let Ok(m) = <&[f64; 9]>::try_from(m) {
                    return Ok(Matrix3::from_fn(|i, j| m[3 * i + j]));
                }
            }
        }
        let v = unsafe { a.as_array() };
        if v.shape() != [3, 3] {
            return Err(bad());
        }
        return Ok(Matrix3::from_fn(|i, j| v[[i, j]]));
    }
    let rows = obj.extract::<[[f64; 3]; 3]>().map_err(|_| bad())?;
    Ok(Matrix3::from_fn(|i, j| rows[i][j]))
}

/// The tool pointing down (tool z = −world z), as `faac_control::sim::Scenario::flat` holds it.
fn tool_down() -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0))
}

/// The configuration of `variant` in `program`, its maps on the program's engine.
pub fn config(py: Python<'_>, program: &Program, variant: &str) -> PyResult<ControllerConfig> {
    let error = |e: faac_control::variants::VariantError| PyValueError::new_err(e.to_string());
    match program.engine {
        Engine::Shipped => faac_control::variants::config(variant).map_err(error),
        Engine::Reference | Engine::Compiled => {
            let Some(p) = program.source.program.as_ref() else {
                return Err(PyValueError::new_err(format!(
                    "`{}` holds no controller variants (an FLL or FIS file holds one fuzzy system); load a .fz file",
                    program.source.name
                )));
            };
            if program.engine == Engine::Reference {
                return faac_cli::reference::config_from_program(p, variant).map_err(error);
            }
            let maps = crate::maps::compiled_map_fns(py, p, variant)?;
            faac_cli::reference::config_from_program_maps(p, variant, &[], &|id| Arc::clone(&maps[id]))
                .map_err(error)
        }
    }
}

/// One controller step's result: the command `x_c` (a NumPy array, world frame, m) with the
/// adapted parameters, the tank, the gates and the step's diagnostics as attributes (the Rust
/// `StepOutput`'s fields, SI units).
#[pyclass(frozen, module = "faac")]
pub struct Step {
    out: StepOutput,
}

macro_rules! getters {
    ($($(#[$doc:meta])* $name:ident: $t:ty),* $(,)?) => {
        #[pymethods]
        impl Step {
            $($(#[$doc])* #[getter] fn $name(&self) -> $t { self.out.$name })*
    /// The command position x_c (m), world frame.
        #[getter]
        fn x_c<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
            PyArray1::from_slice(py, self.out.x_c.as_slice())
        }

        fn __repr__(&self) -> String {
            let x = self.out.x_c;
            format!(
                "<faac.Step x_c=({}, {}, {}) lambda_m3={} r_md={} lambda_s={} tank={}>",
                x[0], x[1], x[2], self.out.lambda_m3, self.out.r_md, self.out.lambda_s, self.out.tank
            )
        }

        }
    };
}

getters! {
    /// Applied λ_M,3 (kg), the contact-axis virtual mass.
    lambda_m3: f64,
    /// Applied λ_D,3 (N·s/m), Eq. (27).
    lambda_d3: f64,
    /// Applied λ_K,3 (N/m).
    lambda_k3: f64,
    /// Applied r_MD, the damper–mass ratio.
    r_md: f64,
    /// Applied λ_s (kg), the lower bound of λ_M,3.
    lambda_s: f64,
    /// Tank energy T after the step (J).
    tank: f64,
    /// Admissibility factor η_T (Eqs. 35–37).
    eta_t: f64,
    /// Rendering-quality index ε (N), Eq. (16).
    eps: f64,
    /// STD(x_c − x) over the window (m).
    std: f64,
    /// Force error f_e (N), Eq. (23).
    f_e: f64,
    /// Force-error rate Δf_e (N/s), Eq. (24).
    dfe: f64,
    /// MAFM's output Δλ*_M,3 (kg), Eq. (25); 0 when it did not run.
    d_lambda_m3: f64,
    /// DMRFM's output Δr*_MD, Eq. (28); 0 when it did not run.
    d_r_md: f64,
    /// RQ-SFM's output Δλ*_s (kg), Eq. (29); 0 when it did not run.
    d_lambda_s: f64,
    /// Controller-side gate β'_r on the reference-spring power (Eq. 46).
    beta_r: f64,
    /// Controller-side gate β'_f on the force-drive power (Eq. 46).
    beta_f: f64,
    /// Tank-side gate β_m on the parametric energy (Eq. 45).
    beta_m: f64,
    /// ‖F'_ext,3‖ > F_contact.
    in_contact: bool,
    /// False when the input was not finite: the command was held, nothing updated.
    valid: bool,
    /// The maps were evaluated this step.
    maps_ran: bool,
    /// Recovery (Algorithm 2) set this step's candidates.
    recovering: bool,
}

/// A FAAC controller of one variant (`program.controller(variant)`): call `step` once per
/// sample time `sample_time`.
#[pyclass(module = "faac")]
pub struct Controller {
    inner: Inner,
    cfg: ControllerConfig,
    x_c0: Vector3<f64>,
    r_ee: Matrix3<f64>,
}

impl Controller {
    /// A controller of `variant` of `program`, at rest at `x_c0` (default the origin) with
    /// rotation `r_ee` (default the tool pointing down).
    pub fn new(
        py: Python<'_>,
        program: &Program,
        variant: &str,
        x_c0: Option<&Bound<'_, PyAny>>,
        r_ee: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Controller> {
        let cfg = config(py, program, variant)?;
        let x_c0 = x_c0.map(|v| vec3(v, "x_c0")).transpose()?.unwrap_or_else(Vector3::zeros);
        let r_ee = r_ee.map(|m| mat3(m, "r_ee")).transpose()?.unwrap_or_else(tool_down);
        Ok(Controller { inner: Inner::new(cfg.clone(), x_c0, r_ee), cfg, x_c0, r_ee })
    }
}

#[pymethods]
impl Controller {
    /// step(f_ext, x, f_d, x_r, r_ee) -> Step
    /// --
    ///
    /// One control step: the measured force `f_ext` and position `x`, the desired force
    /// `f_d`, the reference position `x_r` and the tool rotation `r_ee` in; the command and
    /// the controller's state out. A non-finite input holds the command (`Step.valid` False).
    fn step(
        &mut self,
        f_ext: &Bound<'_, PyAny>,
        x: &Bound<'_, PyAny>,
        f_d: &Bound<'_, PyAny>,
        x_r: &Bound<'_, PyAny>,
        r_ee: &Bound<'_, PyAny>,
    ) -> PyResult<Step> {
        let input = StepInput {
            f_ext: vec3(f_ext, "f_ext")?,
            x: vec3(x, "x")?,
            f_d: vec3(f_d, "f_d")?,
            x_r: vec3(x_r, "x_r")?,
            r_ee: mat3(r_ee, "r_ee")?,
        };
        Ok(Step { out: self.inner.step(&input) })
    }

    /// reset(x_c0=None, r_ee=None)
    /// --
    ///
    /// Back to rest, as newly created: at `x_c0` and `r_ee` if given, else at the pose it was
    /// created with.
    #[pyo3(signature = (x_c0 = None, r_ee = None))]
    fn reset(&mut self, x_c0: Option<&Bound<'_, PyAny>>, r_ee: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        if let Some(v) = x_c0 {
            self.x_c0 = vec3(v, "x_c0")?;
        }
        if let Some(m) = r_ee {
            self.r_ee = mat3(m, "r_ee")?;
        }
        self.inner = Inner::new(self.cfg.clone(), self.x_c0, self.r_ee);
        Ok(())
    }

    /// The last step's result (before the first step: the initial state).
    #[getter]
    fn last(&self) -> Step {
        Step { out: *self.inner.last_output() }
    }

    /// The variant's name.
    #[getter]
    fn variant(&self) -> &str {
        &self.cfg.name
    }

    /// The sample time T_s (s): step once per T_s.
    #[getter]
    fn sample_time(&self) -> f64 {
        self.cfg.params.sample_time
    }

    /// The command position x_c (m) after the last step.
    #[getter]
    fn x_c<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.x_c().as_slice())
    }

    /// Applied λ_M,3 (kg) after the last step.
    #[getter]
    fn lambda_m3(&self) -> f64 {
        self.inner.last_output().lambda_m3
    }

    /// Applied r_MD after the last step.
    #[getter]
    fn r_md(&self) -> f64 {
        self.inner.last_output().r_md
    }

    /// Applied λ_D,3 (N·s/m) after the last step.
    #[getter]
    fn lambda_d3(&self) -> f64 {
        self.inner.last_output().lambda_d3
    }

    /// Applied λ_K,3 (N/m) after the last step.
    #[getter]
    fn lambda_k3(&self) -> f64 {
        self.inner.last_output().lambda_k3
    }

    /// Applied λ_s (kg) after the last step.
    #[getter]
    fn lambda_s(&self) -> f64 {
        self.inner.last_output().lambda_s
    }

    /// Tank energy T (J).
    #[getter]
    fn tank(&self) -> f64 {
        self.inner.tank()
    }

    /// The gates (β'_r, β'_f, β_m) of the last step (Eqs. 45–46).
    #[getter]
    fn gates(&self) -> (f64, f64, f64) {
        let o = self.inner.last_output();
        (o.beta_r, o.beta_f, o.beta_m)
    }

    fn __repr__(&self) -> String {
        format!("<faac.Controller {} (T_s = {} s)>", self.cfg.name, self.cfg.params.sample_time)
    }
}

/// The flat-surface scenario of `Program.simulate`'s keyword arguments.
pub struct ScenarioArgs<'a> {
    /// Control steps.
    pub steps: usize,
    /// Surface stiffness (N/m).
    pub k_e: f64,
    /// Initial gap above the surface (m).
    pub gap: f64,
    /// Desired-force schedule (from s, N).
    pub f_d: Vec<(f64, f64)>,
    /// `ideal`, `noisy` or `filtered`.
    pub sensing: &'a str,
    /// Noise seed.
    pub seed: u64,
}

/// The most steps `simulate` runs: 10⁷ steps of 2 ms are 5.5 hours of robot time, and the
/// traces then take about 2 GB.
pub const MAX_STEPS: usize = 10_000_000;

impl ScenarioArgs<'_> {
    fn scenario(&self) -> PyResult<Scenario> {
        let sensing = match self.sensing {
            "ideal" => SensingCase::Ideal,
            "noisy" => SensingCase::Noisy,
            "filtered" => SensingCase::Filtered,
            s => {
                return Err(PyValueError::new_err(format!(
                    "sensing={s:?}: expected \"ideal\", \"noisy\" or \"filtered\""
                )))
            }
        };
        if self.steps > MAX_STEPS {
            return Err(PyValueError::new_err(format!("steps={}: at most {MAX_STEPS}", self.steps)));
        }
        if !(self.k_e.is_finite() && self.k_e >= 0.0 && self.gap.is_finite()) {
            return Err(PyValueError::new_err(
                "k_e must be a finite stiffness >= 0 (N/m) and gap a finite distance (m)",
            ));
        }
        if self.f_d.iter().any(|(t, f)| !(t.is_finite() && f.is_finite()))
            || !self.f_d.windows(2).all(|w| w[0].0 <= w[1].0)
        {
            return Err(PyValueError::new_err(
                "f_d: expected (time s, force N) pairs of finite numbers, sorted by time",
            ));
        }
        Ok(Scenario::flat(self.steps, self.k_e, self.gap, self.f_d.clone(), sensing, self.seed))
    }
}

/// Runs `variant` of `program` on the scenario; the traces as a dict of NumPy arrays.
pub fn simulate<'py>(
    py: Python<'py>,
    program: &Program,
    variant: &str,
    args: &ScenarioArgs<'_>,
) -> PyResult<Bound<'py, PyDict>> {
    let scenario = args.scenario()?;
    let cfg = config(py, program, variant)?;
    let tr = py.allow_threads(|| run_sim(&cfg, &scenario));
    let d = PyDict::new(py);
    let col = |v: &[f64]| PyArray1::from_slice(py, v);
    d.set_item("t", col(&tr.t))?;
    d.set_item("f_d", col(&tr.f_d))?;
    d.set_item("f_true", col(&tr.f_true))?;
    d.set_item("f_meas", col(&tr.f_meas))?;
    d.set_item("x", col(&tr.x))?;
    d.set_item("x_c", col(&tr.x_c))?;
    let field = |f: fn(&StepOutput) -> f64| PyArray1::from_vec(py, tr.out.iter().map(f).collect());
    d.set_item("lambda_m3", field(|o| o.lambda_m3))?;
    d.set_item("r_md", field(|o| o.r_md))?;
    d.set_item("lambda_d3", field(|o| o.lambda_d3))?;
    d.set_item("lambda_k3", field(|o| o.lambda_k3))?;
    d.set_item("lambda_s", field(|o| o.lambda_s))?;
    d.set_item("tank", field(|o| o.tank))?;
    d.set_item("eta_t", field(|o| o.eta_t))?;
    d.set_item("beta_r", field(|o| o.beta_r))?;
    d.set_item("beta_f", field(|o| o.beta_f))?;
    d.set_item("beta_m", field(|o| o.beta_m))?;
    d.set_item("f_e", field(|o| o.f_e))?;
    d.set_item("dfe", field(|o| o.dfe))?;
    d.set_item("eps", field(|o| o.eps))?;
    d.set_item("std", field(|o| o.std))?;
    d.set_item("in_contact", PyArray1::from_vec(py, tr.out.iter().map(|o| o.in_contact).collect()))?;
    d.set_item("finite", PyArray1::from_slice(py, &tr.finite))?;
    if tr.out.len() != args.steps {
        return Err(PyRuntimeError::new_err("the simulation returned fewer steps than asked"));
    }
    Ok(d)
}
