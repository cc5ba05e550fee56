//! A map: one system of a program on one engine, evaluated over NumPy arrays with the GIL
//! released.
//!
//! Rows go through one engine in order, as `faac eval` does (a map with `lock previous` sees
//! the row before); every call starts a fresh engine, so calls do not depend on each other.

use std::sync::{Arc, Mutex};

use faac_cli::compiled::{self, Compiled};
use faac_cli::evaluate::{Batch, Reference};
use faac_dsl::eval::Evaluator;
use faac_dsl::ir::System;
use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyReadwriteArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyInt, PyList, PyTuple};

use crate::program::Engine;

/// The compiled engine's loaded library and its engine, movable between threads.
///
/// `Compiled` holds the raw handle the library's `faac_engine_new` returned, which makes it
/// neither `Send` nor `Sync` by default. The handle is owned by this one value, every use goes
/// through the `Mutex` around it (one thread at a time), and the generated engine is plain data
/// (no thread-local state), so moving it to another thread is sound.
pub struct SendCompiled(Compiled);

// SAFETY: see the type's documentation: exclusive access through `Mutex`, no thread affinity.
unsafe impl Send for SendCompiled {}

/// Where a map's rows are evaluated.
pub enum Kernel {
    /// The reference evaluator, a fresh engine per call.
    Reference,
    /// The compiled engine's cached shared library and one engine of it. A system with a
    /// `lock previous` output gets a fresh engine per call, as the reference does (`stateful`).
    Compiled { cached: compiled::Cached, engine: Mutex<SendCompiled>, stateful: bool },
    /// A shipped map's generated function (`faac_control::maps::MAPS`): two inputs, one output,
    /// stateless.
    Shipped(fn(f64, f64) -> f64),
}

fn runtime(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(format!("{e:#}"))
}

impl Kernel {
    /// The kernel of `system` on `engine`; a shipped map whose defuzzifier was replaced
    /// (`replaced`) is not the shipped code and goes to the compiled engine.
    pub fn new(py: Python<'_>, engine: Engine, system: &System, replaced: bool) -> PyResult<Kernel> {
        match engine {
            Engine::Reference => Ok(Kernel::Reference),
            Engine::Shipped if !replaced => faac_control::maps::MAPS
                .iter()
                .find(|m| m.name == system.name)
                .map(|m| Kernel::Shipped(m.eval))
                .ok_or_else(|| runtime(format!("no shipped map `{}`", system.name))),
            Engine::Compiled | Engine::Shipped => {
                let cached = py.allow_threads(|| {
                    let root = compiled::cache_root()?;
                    compiled::cached_library(system, &root)
                });
                let cached = cached.map_err(runtime)?;
                let engine = Compiled::new(system, &cached).map_err(runtime)?;
                let stateful = system.outputs.iter().any(|o| o.lock_previous);
                Ok(Kernel::Compiled { cached, engine: Mutex::new(SendCompiled(engine)), stateful })
            }
        }
    }

    /// Starts one call: the engine its rows go through, in order (a fresh one for the
    /// reference evaluator and for a compiled system with a `lock previous` output).
    fn session<'k>(&'k self, system: &'k System) -> Result<Session<'k>, String> {
        Ok(match self {
            Kernel::Reference => Session::Reference(Box::new(Reference::new(system))),
            Kernel::Compiled { cached, engine, stateful } => {
                let mut slot =
                    engine.lock().map_err(|_| "the compiled engine panicked earlier".to_string())?;
                if *stateful {
                    // A fresh engine per call, as for the reference: no state from the last call.
                    slot.0 = Compiled::new(system, cached).map_err(|e| e.to_string())?;
                }
                Session::Compiled(slot)
            }
            Kernel::Shipped(f) => Session::Shipped(*f),
        })
    }

    /// Evaluates `rows` rows of `inputs` (row-major, `n` per row) into `outputs` (`m` per row),
    /// as one call.
    fn run(&self, system: &System, inputs: &[f64], outputs: &mut [f64], rows: usize) -> Result<(), String> {
        self.session(system)?.process(inputs, outputs, rows)
    }
}

/// One call's engine (`Kernel::session`): every chunk of the call's rows goes through it.
enum Session<'k> {
    Reference(Box<Reference<'k>>),
    Compiled(std::sync::MutexGuard<'k, SendCompiled>),
    Shipped(fn(f64, f64) -> f64),
}

/// Rows per chunk of an array call: the inputs are interleaved into, and the outputs taken
/// from, buffers of this many rows that stay in the cache (a few kB).
const CHUNK: usize = 256;

impl Session<'_> {
    /// Evaluates `rows` rows of `inputs` (row-major) into `outputs` (row-major), in order.
    fn process(&mut self, inputs: &[f64], outputs: &mut [f64], rows: usize) -> Result<(), String> {
        match self {
            Session::Reference(r) => r.process(inputs, outputs, rows),
            Session::Compiled(slot) => slot.0.process(inputs, outputs, rows),
            Session::Shipped(f) => {
                for (x, y) in inputs.chunks_exact(2).zip(outputs.iter_mut()) {
                    *y = f(x[0], x[1]);
                }
                Ok(())
            }
        }
    }

    /// Evaluates the rows of the input columns `inputs` (one slice per input, all of one length)
    /// into the output columns `outputs`, in order. A shipped map reads and writes the columns
    /// directly; the others go through the row-major buffers of [`CHUNK`] rows.
    fn columns(&mut self, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) -> Result<(), String> {
        if let (Session::Shipped(f), [a, b], [y]) = (&*self, inputs, &mut *outputs) {
            for ((y, &a), &b) in y.iter_mut().zip(a.iter()).zip(b.iter()) {
                *y = f(a, b);
            }
            return Ok(());
        }
        let (n, m) = (inputs.len(), outputs.len());
        let rows = inputs.first().map_or(0, |c| c.len());
        let mut xin = vec![0.0; CHUNK * n];
        let mut xout = vec![0.0; CHUNK * m];
        for start in (0..rows).step_by(CHUNK) {
            let k = CHUNK.min(rows - start);
            for (j, col) in inputs.iter().enumerate() {
                for (r, &x) in col[start..start + k].iter().enumerate() {
                    xin[r * n + j] = x;
                }
            }
            self.process(&xin[..k * n], &mut xout[..k * m], k)?;
            for (o, col) in outputs.iter_mut().enumerate() {
                for (r, y) in col[start..start + k].iter_mut().enumerate() {
                    *y = xout[r * m + o];
                }
            }
        }
        Ok(())
    }
}

/// A fuzzy map: call it with one value or one array per input (`m(f_e, dfe)`); arrays are
/// broadcast against each other and the result has their shape (a tuple of arrays for a map
/// with several outputs). Inputs and outputs are in SI units. Rows are evaluated in order on
/// one fresh engine per call, with the GIL released for arrays.
#[pyclass(frozen, module = "faac")]
pub struct Map {
    system: Arc<System>,
    kernel: Kernel,
}

impl Map {
    /// `system` on `kernel`.
    pub fn new(system: System, kernel: Kernel) -> Map {
        Map { system: Arc::new(system), kernel }
    }

    fn check_arity(&self, got: usize) -> PyResult<()> {
        let n = self.system.inputs.len();
        if got == n {
            return Ok(());
        }
        let names: Vec<&str> = self.system.inputs.iter().map(|i| i.name.as_str()).collect();
        Err(PyValueError::new_err(format!(
            "map `{}` takes {n} inputs ({}), got {got}",
            self.system.name,
            names.join(", ")
        )))
    }
}

#[pymethods]
impl Map {
    /// The map's name.
    #[getter]
    fn name(&self) -> &str {
        &self.system.name
    }

    /// `"reference"`, `"compiled"` or `"shipped"`.
    #[getter]
    fn engine(&self) -> &'static str {
        match self.kernel {
            Kernel::Reference => "reference",
            Kernel::Compiled { .. } => "compiled",
            Kernel::Shipped(_) => "shipped",
        }
    }

    /// The inputs, in argument order: a list of (name, lo, hi), the universe in SI units.
    #[getter]
    fn inputs(&self) -> Vec<(String, f64, f64)> {
        self.system.inputs.iter().map(|i| (i.name.clone(), i.lo, i.hi)).collect()
    }

    /// The outputs, in result order: a list of (name, lo, hi).
    #[getter]
    fn outputs(&self) -> Vec<(String, f64, f64)> {
        self.system.outputs.iter().map(|o| (o.name.clone(), o.lo, o.hi)).collect()
    }

    /// Each output's defuzzifier as `.fz` writes it (`centroid exact`, `centroid samples 101`, ...).
    #[getter]
    fn defuzzifiers(&self) -> Vec<String> {
        self.system.outputs.iter().map(|o| faac_dsl::back::fz::defuzzifier(o.defuzzifier)).collect()
    }

    /// m(*x): one value per input. All Python numbers: the outputs as floats (one float for a
    /// one-output map, else a tuple). Otherwise the inputs are broadcast against each other
    /// (NumPy's rules) and converted to float64; the outputs are arrays of the broadcast shape.
    #[pyo3(signature = (*x))]
    fn __call__<'py>(&self, py: Python<'py>, x: &Bound<'py, PyTuple>) -> PyResult<Bound<'py, PyAny>> {
        let scalars: Option<Vec<f64>> = x
            .iter()
            .map(|v| {
                if v.is_instance_of::<PyFloat>() || v.is_instance_of::<PyInt>() {
                    v.extract().ok()
                } else {
                    None
                }
            })
            .collect();
        let one = self.system.outputs.len() == 1;
        if let Some(xs) = scalars {
            if let (Kernel::Shipped(f), [a, b]) = (&self.kernel, xs.as_slice()) {
                // The shipped maps' two inputs: the generated function, with nothing between.
                return Ok(PyFloat::new(py, f(*a, *b)).into_any());
            }
            let y = self._eval_scalar(xs)?;
            return if one {
                Ok(y[0].into_pyobject(py)?.into_any())
            } else {
                Ok(PyTuple::new(py, y)?.into_any())
            };
        }
        self.check_arity(x.len())?;
        let np = py.import("numpy")?;
        let arrays: Vec<PyReadonlyArrayDyn<'py, f64>> = np
            .call_method1("broadcast_arrays", x)?
            .try_iter()?
            .map(|a| {
                let kw = PyDict::new(py);
                kw.set_item("dtype", np.getattr("float64")?)?;
                np.call_method("ascontiguousarray", (a?,), Some(&kw))?.extract()
            })
            .collect::<PyResult<_>>()?;
        let out = self._eval_arrays(py, arrays)?;
        if one {
            out.get_item(0)
        } else {
            Ok(PyTuple::new(py, out)?.into_any())
        }
    }

    /// _eval_scalar(xs) -> list[float]: one row.
    fn _eval_scalar(&self, xs: Vec<f64>) -> PyResult<Vec<f64>> {
        self.check_arity(xs.len())?;
        let mut y = vec![0.0; self.system.outputs.len()];
        self.kernel.run(&self.system, &xs, &mut y, 1).map_err(runtime)?;
        Ok(y)
    }

    /// _eval_arrays(arrays) -> list[ndarray]: one float64 array per input, all of one shape
    /// (the Python layer broadcasts them); one array of that shape per output. The rows are
    /// evaluated with the GIL released.
    fn _eval_arrays<'py>(
        &self,
        py: Python<'py>,
        arrays: Vec<PyReadonlyArrayDyn<'py, f64>>,
    ) -> PyResult<Bound<'py, PyList>> {
        self.check_arity(arrays.len())?;
        let shape: Vec<usize> = arrays.first().map_or_else(Vec::new, |a| a.shape().to_vec());
        if let Some(bad) = arrays.iter().find(|a| a.shape() != shape.as_slice()) {
            return Err(PyValueError::new_err(format!(
                "the inputs' shapes differ ({:?} and {:?}); broadcast them first",
                shape,
                bad.shape()
            )));
        }
        let m = self.system.outputs.len();
        let columns: Vec<&[f64]> = arrays
            .iter()
            .map(|a| a.as_slice().map_err(|_| PyValueError::new_err("an input array is not contiguous")))
            .collect::<PyResult<_>>()?;
        let arrays_out: Vec<Bound<'py, PyArrayDyn<f64>>> =
            (0..m).map(|_| PyArrayDyn::zeros(py, shape.as_slice(), false)).collect();
        let mut views: Vec<PyReadwriteArrayDyn<'py, f64>> =
            arrays_out.iter().map(|a| a.readwrite()).collect();
        let mut outputs: Vec<&mut [f64]> = views
            .iter_mut()
            .map(|v| v.as_slice_mut().map_err(|_| PyRuntimeError::new_err("a new array is not contiguous")))
            .collect::<PyResult<_>>()?;
        let (system, kernel) = (&*self.system, &self.kernel);
        py.allow_threads(|| kernel.session(system)?.columns(&columns, &mut outputs)).map_err(runtime)?;
        drop(outputs);
        drop(views);
        PyList::new(py, arrays_out)
    }

    /// explain(*x) -> dict
    /// --
    ///
    /// What the reference evaluator does at one point `x` (one value per input): `inputs`
    /// maps each input's name to its value and the membership degree of each of its terms;
    /// `rules` lists each rule's block, text and degree (weight × antecedent); `outputs` maps
    /// each output to its value and the activated terms of its fuzzy set; `text` is what
    /// `faac eval --explain` prints for the row. A compiled or shipped map is explained by the
    /// reference evaluator on the same system (they agree on every input: docs/equivalence.md).
    #[pyo3(signature = (*x))]
    fn explain<'py>(&self, py: Python<'py>, x: Vec<f64>) -> PyResult<Bound<'py, PyDict>> {
        self.check_arity(x.len())?;
        let system = &*self.system;
        let mut engine = Evaluator::new(system);
        engine.process(&x);
        let out = PyDict::new(py);
        let inputs = PyDict::new(py);
        for (i, input) in system.inputs.iter().enumerate() {
            let terms = PyDict::new(py);
            for t in &input.terms {
                terms.set_item(&t.name, engine.membership(t, engine.inputs()[i]))?;
            }
            let entry = PyDict::new(py);
            entry.set_item("value", engine.inputs()[i])?;
            entry.set_item("terms", terms)?;
            inputs.set_item(&input.name, entry)?;
        }
        out.set_item("inputs", inputs)?;
        let rules = PyList::empty(py);
        for (b, block) in system.blocks.iter().enumerate() {
            for (r, rule) in block.rules.iter().enumerate() {
                let degree = engine.rule_degrees(b).get(r).copied().unwrap_or(f64::NAN);
                let text = faac_dsl::back::fll::rule_text(system, rule);
                rules.append((block.name.clone(), text, degree))?;
            }
        }
        out.set_item("rules", rules)?;
        let outputs = PyDict::new(py);
        for (o, output) in system.outputs.iter().enumerate() {
            let set: Vec<(String, f64)> =
                engine.fuzzy_set(o).iter().map(|a| (output.terms[a.term].name.clone(), a.degree)).collect();
            let entry = PyDict::new(py);
            entry.set_item("value", engine.outputs()[o])?;
            entry.set_item("fuzzy_set", set)?;
            outputs.set_item(&output.name, entry)?;
        }
        out.set_item("outputs", outputs)?;
        out.set_item("text", faac_cli::explain::explain(system, &engine, 1, 0))?;
        Ok(out)
    }

    /// to_fll() -> str
    /// --
    ///
    /// The map as a fuzzylite FLL engine (`faac export --to fll`'s text), for pyfuzzylite.
    fn to_fll(&self) -> String {
        faac_dsl::back::fll::write(&self.system)
    }

    fn __repr__(&self) -> String {
        let io = |v: Vec<(String, f64, f64)>| {
            v.into_iter().map(|(n, lo, hi)| format!("{n} [{lo}, {hi}]")).collect::<Vec<_>>().join(", ")
        };
        format!(
            "<faac.Map {}({}) -> {} on the {} engine>",
            self.system.name,
            io(self.inputs()),
            io(self.outputs()),
            self.engine()
        )
    }
}

/// The map functions of `variant`'s maps in `program` on the compiled engine, indexed by map
/// id: each a shared library built (or found) in the cache, called one point at a time through
/// its lock. A map the variant does not use is not built and returns NaN (it is never called).
pub fn compiled_map_fns(
    py: Python<'_>,
    program: &faac_dsl::ir::Program,
    variant: &str,
) -> PyResult<Vec<faac_control::config::MapFn>> {
    let used: Vec<usize> = program
        .variants
        .iter()
        .filter(|v| v.name == variant)
        .flat_map(|v| [v.mafm, v.dmrfm, v.rqsfm])
        .flatten()
        .collect();
    let mut fns: Vec<faac_control::config::MapFn> = Vec::with_capacity(program.maps.len());
    for (id, system) in program.maps.iter().enumerate() {
        if !used.contains(&id) {
            fns.push(Arc::new(|_, _| f64::NAN));
            continue;
        }
        let kernel = Arc::new(Kernel::new(py, Engine::Compiled, system, false)?);
        let system = Arc::new(system.clone());
        fns.push(Arc::new(move |a: f64, b: f64| {
            let mut y = [f64::NAN];
            // The library reports a failure only for a shape mismatch, excluded at load: the
            // NaN left in `y` would hold the command (the controller treats it as invalid).
            let _ = kernel.run(&system, &[a, b], &mut y, 1);
            y[0]
        }));
    }
    Ok(fns)
}
