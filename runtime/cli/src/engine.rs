//! Where controllers come from, for the study and `faac run`: the compiled maps (`include_fz!`,
//! the default) or the reference evaluator interpreting a `.fz` file (`--engine reference`).
//!
//! Both build a [`ControllerConfig`] through the same constructor from a variant's maps,
//! mechanisms, fixed values and flattened schema values, so the controllers differ only by
//! where their map functions are evaluated.

use std::path::Path;
use std::sync::Arc;

use anyhow::Context as _;
use faac_dsl::ir::Program;

use faac_control::config::ControllerConfig;
use faac_control::variants::VariantError;

/// The shipped rules file, as compiled into the library.
pub const SHIPPED_RULES: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../../rules/faac.fz"));
/// Display name of the shipped rules file.
pub const SHIPPED_RULES_NAME: &str = "rules/faac.fz";

/// A rules file that does not compile, with its rendered diagnostics.
#[derive(Debug, thiserror::Error)]
#[error("{file} does not compile:\n{rendered}")]
pub struct CompileError {
    /// The file's display name.
    pub file: String,
    /// Every diagnostic, rendered.
    pub rendered: String,
}

/// Which evaluator provides the maps (`faac study --engine`, `faac.study(engine=...)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EngineChoice {
    /// The maps compiled into the binary (`include_fz!`).
    Compiled,
    /// The reference evaluator interpreting `--rules`.
    Reference,
}

/// A source of controller configurations.
#[derive(Clone)]
pub enum Engine {
    /// The maps compiled into the binary by `include_fz!` (`faac_control::maps`).
    Compiled,
    /// The reference evaluator `faac_dsl::eval::eval` over a compiled rules file.
    Reference(Arc<Rules>),
}

/// A rules file as read and compiled: its display name, its text and its program.
#[derive(Debug)]
pub struct Rules {
    /// The file's path as given (display name).
    pub name: String,
    /// Its text, exactly as read (the SHA-256 of the outputs is taken of it).
    pub text: String,
    /// The compiled program.
    pub program: Arc<Program>,
}

impl Rules {
    /// Compiles `text` (from the file `name`).
    pub fn compile(name: &str, text: &str) -> Result<Self, CompileError> {
        Ok(Rules {
            name: name.to_string(),
            text: text.to_string(),
            program: Arc::new(compile_program(name, text)?),
        })
    }

    /// The shipped rules file, `rules/faac.fz`, as compiled into this binary.
    pub fn shipped() -> Result<Self, CompileError> {
        Self::compile(SHIPPED_RULES_NAME, SHIPPED_RULES)
    }
}

impl std::fmt::Debug for Engine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Reads the rules file `path` ([`crate::rules::read`]), naming it in the error.
pub fn read_rules(path: &Path) -> anyhow::Result<crate::rules::Source> {
    crate::rules::read(path).with_context(|| format!("cannot read {}", path.display()))
}

/// Compiles a `.fz` source into its IR program, rendering its errors into the error
/// ([`crate::rules::errors_report`]).
pub fn compile_program(file_name: &str, source: &str) -> Result<Program, CompileError> {
    program_of(file_name, source, faac_dsl::compile(file_name, source))
}

/// The program of a compiled source, or its errors rendered ([`crate::rules::errors_report`]).
pub fn program_of(file_name: &str, text: &str, c: faac_dsl::Compiled) -> Result<Program, CompileError> {
    c.program.ok_or_else(|| CompileError {
        file: file_name.to_string(),
        rendered: crate::rules::errors_report(file_name, text, &c.diagnostics),
    })
}

impl Engine {
    /// The reference engine over the rules file `rules` (the shipped rules when `None`): the
    /// study's `--engine reference`, `faac run --rules`, `faac replay`.
    pub fn reference_of(rules: Option<&Path>) -> anyhow::Result<Engine> {
        Engine::of_options(Some(EngineChoice::Reference), rules, read_rules)
    }

    /// The reference engine over a rules file as read ([`crate::rules::read`]), or its
    /// rendered errors when it does not compile.
    pub fn reference_from(s: crate::rules::Source) -> Result<Engine, CompileError> {
        let program = Arc::new(program_of(&s.name, &s.text, s.compiled)?);
        Ok(Engine::Reference(Arc::new(Rules { name: s.name, text: s.text, program })))
    }

    /// The study's engine from its options `--engine` and `--rules` (`faac study`,
    /// `faac.study`): compiled by default, the reference evaluator over the rules file when one
    /// is given (the compiled engine cannot run one: its maps are the shipped rules), over the
    /// shipped rules with `--engine reference` alone. The rules file is read with `read`, after
    /// the options are found to agree.
    pub fn of_options<R>(
        engine: Option<EngineChoice>,
        rules: Option<R>,
        read: impl FnOnce(R) -> anyhow::Result<crate::rules::Source>,
    ) -> anyhow::Result<Engine> {
        match (engine, rules) {
            (Some(EngineChoice::Compiled), Some(_)) => anyhow::bail!(
                "--rules is interpreted by the reference evaluator: drop --engine compiled (the \
                 compiled engine runs the rules built into this binary, rules/faac.fz)"
            ),
            (Some(EngineChoice::Compiled), None) | (None, None) => Ok(Engine::Compiled),
            (_, Some(r)) => Ok(Engine::reference_from(read(r)?)?),
            (Some(EngineChoice::Reference), None) => Ok(Engine::Reference(Arc::new(Rules::shipped()?))),
        }
    }

    /// Short name for reports: `compiled` or `reference`.
    pub fn name(&self) -> &'static str {
        match self {
            Engine::Compiled => "compiled",
            Engine::Reference(_) => "reference",
        }
    }

    /// The controller configuration of variant `name`.
    pub fn config(&self, name: &str) -> Result<ControllerConfig, VariantError> {
        self.config_with(name, &[])
    }

    /// The controller configuration of variant `name` with some flattened schema values
    /// replaced (`(name, SI value)`): an open choice set to another value of its range.
    pub fn config_with(
        &self,
        name: &str,
        overrides: &[(String, f64)],
    ) -> Result<ControllerConfig, VariantError> {
        match self {
            Engine::Compiled => faac_control::variants::config_with(name, overrides),
            Engine::Reference(rules) => {
                crate::reference::config_from_program_with(&rules.program, name, overrides)
            }
        }
    }

    /// The rules in use: the shipped file for [`Engine::Compiled`] (the text `include_fz!`
    /// compiled), else the file the reference evaluator interprets.
    pub fn rules(&self) -> Result<Arc<Rules>, CompileError> {
        match self {
            Engine::Compiled => Rules::shipped().map(Arc::new),
            Engine::Reference(rules) => Ok(Arc::clone(rules)),
        }
    }
}
