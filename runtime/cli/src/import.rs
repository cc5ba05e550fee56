//! `faac import` without the I/O: a system read from FLL or FIS, written as `.fz`, and proven to
//! read back as the same system before anything is written.

use faac_dsl::ir::{Defuzzifier, Sampling, Shape, System};

/// Why a system cannot be imported or evaluated.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// The system uses something `.fz` cannot say (transparent: the message once, not again as
    /// its own source in an error chain).
    #[error(transparent)]
    Inexpressible(#[from] faac_dsl::back::fz::WriteError),
    /// The written `.fz` does not read back as the same system: a bug of ours, reported with the
    /// text so that it can be filed.
    #[error("internal error: the .fz written for `{name}` {problem} (please report this as a bug)\n{text}")]
    RoundTrip {
        /// The system.
        name: String,
        /// What went wrong.
        problem: String,
        /// The text written.
        text: String,
    },
    /// `exact` asked of an output that is not piecewise linear.
    #[error("output `{output}` of `{map}` cannot be defuzzified exactly: {why}; use `--defuzz samples:N` or `--defuzz midpoint:N`")]
    NotExact {
        /// The map.
        map: String,
        /// The output.
        output: String,
        /// The reason.
        why: String,
    },
}

/// The `.fz` text for `system`, checked: it is compiled back, and the one map it holds must be
/// `system` itself, but for the names the writer had to change (it lists them in the file).
pub fn to_fz(system: &System) -> Result<String, ImportError> {
    let text = faac_dsl::back::fz::write(system)?;
    let fail =
        |problem: String| ImportError::RoundTrip { name: system.name.clone(), problem, text: text.clone() };
    let compiled = faac_dsl::compile("import.fz", &text);
    let Some(program) = compiled.program else {
        let errors: Vec<_> = compiled.diagnostics.into_iter().filter(|d| d.is_error()).collect();
        return Err(fail(format!(
            "does not compile:\n{}",
            faac_dsl::diag::render("import.fz", &text, &errors)
        )));
    };
    match program.maps.as_slice() {
        [back] if same_up_to_names(system, back) => Ok(text),
        [_] => Err(fail("reads back as a different system".into())),
        other => Err(fail(format!("holds {} maps instead of one", other.len()))),
    }
}

/// True if `b` is `a` with (possibly) other names: every name of `b` replaced by the name at
/// the same place in `a` gives `a`, number for number (NaN equal to NaN).
pub fn same_up_to_names(a: &System, b: &System) -> bool {
    let shape_ok = a.inputs.len() == b.inputs.len()
        && a.outputs.len() == b.outputs.len()
        && a.blocks.len() == b.blocks.len()
        && a.inputs.iter().zip(&b.inputs).all(|(x, y)| x.terms.len() == y.terms.len())
        && a.outputs.iter().zip(&b.outputs).all(|(x, y)| x.terms.len() == y.terms.len());
    if !shape_ok {
        return false;
    }
    let mut b = b.clone();
    b.name.clone_from(&a.name);
    for (x, y) in a.inputs.iter().zip(&mut b.inputs) {
        y.name.clone_from(&x.name);
        rename_terms(&x.terms, &mut y.terms);
    }
    for (x, y) in a.outputs.iter().zip(&mut b.outputs) {
        y.name.clone_from(&x.name);
        rename_terms(&x.terms, &mut y.terms);
    }
    for (x, y) in a.blocks.iter().zip(&mut b.blocks) {
        y.name.clone_from(&x.name);
    }
    // Compared through `Debug`, which prints every number exactly and NaN as NaN (`==` would
    // call two NaN defaults different).
    format!("{a:?}") == format!("{b:?}")
}

/// Copies term names (and formula texts, which spell variable names) from `from` to `to`.
fn rename_terms(from: &[faac_dsl::ir::Term], to: &mut [faac_dsl::ir::Term]) {
    for (x, y) in from.iter().zip(to) {
        y.name.clone_from(&x.name);
        if let (Shape::Function { formula: fx }, Shape::Function { formula: fy }) = (&x.shape, &mut y.shape) {
            fy.text.clone_from(&fx.text);
        }
    }
}

/// Checks what the evaluators need beyond the IR's invariants: an output asked to defuzzify
/// `exact` (by the file or by `--defuzz exact`) must be piecewise linear.
pub fn check_evaluable(system: &System) -> Result<(), ImportError> {
    for (o, out) in system.outputs.iter().enumerate() {
        if let Some(Defuzzifier::Integral { sampling: Sampling::Exact, .. }) = out.defuzzifier {
            if let Err(why) = faac_dsl::analysis::exact::support(system, o) {
                return Err(ImportError::NotExact {
                    map: system.name.clone(),
                    output: out.name.clone(),
                    why,
                });
            }
        }
    }
    Ok(())
}
