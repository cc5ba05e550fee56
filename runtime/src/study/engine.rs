//! Where the study's controllers come from: the compiled maps (`include_fz!`, the default) or
//! the reference evaluator interpreting a `.fz` file (`--engine reference`).
//!
//! Both build a [`ControllerConfig`] through the same constructor from a variant's maps,
//! mechanisms, fixed values and flattened schema values, so the controllers differ only by
//! where their map functions are evaluated.

use std::sync::Arc;

use faac_dsl::ir::Program;

use crate::config::{ConfigError, ControllerConfig};

/// Why a controller of the study cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// The rules file does not compile.
    #[error("{0} does not compile:\n{1}")]
    Compile(String, String),
    /// The rules have no variant of that name.
    #[error("no variant `{0}` in the rules")]
    UnknownVariant(String),
    /// The variant's values do not configure a controller.
    #[error(transparent)]
    Config(#[from] ConfigError),
}

/// A source of controller configurations.
#[derive(Clone)]
pub enum Engine {
    /// The maps compiled into the binary by `include_fz!` (`crate::maps`).
    Compiled,
    /// The reference evaluator `faac_dsl::eval::eval` over a compiled program.
    Reference(Arc<Program>),
}

impl std::fmt::Debug for Engine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Compiles a `.fz` source into its IR program, rendering diagnostics into the error.
pub fn compile_program(file_name: &str, source: &str) -> Result<Program, EngineError> {
    let c = faac_dsl::compile(file_name, source);
    c.program.ok_or_else(|| {
        EngineError::Compile(file_name.to_string(), faac_dsl::diag::render(file_name, source, &c.diagnostics))
    })
}

impl Engine {
    /// Short name for reports: `compiled` or `reference`.
    pub fn name(&self) -> &'static str {
        match self {
            Engine::Compiled => "compiled",
            Engine::Reference(_) => "reference",
        }
    }

    /// The controller configuration of variant `name`.
    pub fn config(&self, name: &str) -> Result<ControllerConfig, EngineError> {
        match self {
            Engine::Compiled => compiled_config(name),
            Engine::Reference(program) => reference_config(program, name),
        }
    }
}

/// A variant of `program` with its maps interpreted by the reference evaluator.
pub fn reference_config(program: &Arc<Program>, name: &str) -> Result<ControllerConfig, EngineError> {
    crate::reference::config_from_program(program, name).map_err(|e| match e {
        crate::reference::ReferenceError::UnknownVariant(n) => EngineError::UnknownVariant(n),
        crate::reference::ReferenceError::Config(c) => EngineError::Config(c),
    })
}

/// A variant of the rules compiled into the binary (`crate::maps`).
pub fn compiled_config(name: &str) -> Result<ControllerConfig, EngineError> {
    Ok(ControllerConfig::compiled(name).ok_or_else(|| EngineError::UnknownVariant(name.to_string()))??)
}
