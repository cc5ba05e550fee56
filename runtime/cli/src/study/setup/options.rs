//! The options of one study run, and why a run fails.

use std::path::PathBuf;

use faac_control::plant::SensingCase;
use faac_control::variants::VariantError;

use crate::engine::{CompileError, Engine};
use crate::plot::PlotError;
use crate::report::RenderError;

/// Why the study failed.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A controller could not be built.
    #[error(transparent)]
    Variant(#[from] VariantError),
    /// The rules do not compile.
    #[error(transparent)]
    Compile(#[from] CompileError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// The HTML report could not embed a figure.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// A file could not be written.
    #[error("cannot write {path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A CSV or JSON file could not be serialised.
    #[error("cannot serialise {path}: {message}")]
    Serialise {
        /// The file.
        path: PathBuf,
        /// The cause.
        message: String,
    },
    /// A bad option value.
    #[error("{0}")]
    Options(String),
    /// An output folder's rule refused, or a results folder could not be read
    /// ([`crate::out_dir`]).
    #[error(transparent)]
    Out(#[from] crate::out_dir::OutError),
}

/// Options of one study run.
#[derive(Debug, Clone)]
pub struct Options {
    /// Output folder.
    pub out: PathBuf,
    /// Sensing cases for Figs. 4–6 and the sweep.
    pub cases: Vec<SensingCase>,
    /// Controllers of Figs. 4–6.
    pub controllers: Vec<String>,
    /// Short runs.
    pub quick: bool,
    /// Where the maps come from.
    pub engine: Engine,
    /// Show progress (a bar on a terminal, else lines on stderr).
    pub progress: bool,
    /// How much of the sensitivity study and the scenario map to run.
    pub sensitivity: SensitivityRun,
}

/// How much of the sensitivity study and the scenario map a study run includes (their sizes:
/// `analysis::sensitivity::Design::of` and `analysis::scenario_map::Axes::of`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensitivityRun {
    /// Neither.
    Off,
    /// The main job's small part: no sensitivity design, a 3 × 2 scenario map.
    Default,
    /// `--sensitivity`: the full designs and the 5 × 4 scenario map.
    Full,
}
