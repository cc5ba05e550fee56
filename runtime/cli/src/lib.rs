//! `faac-cli`: the tooling behind the `faac` command, as a library so that tests reach it.
//!
//! | module | what |
//! |---|---|
//! | [`c_lib`] | `faac emit --c-lib` without the I/O of the command: the generated Rust of fuzzy systems as a C library crate (wrappers, header), written into a new folder |
//! | [`engine`] | where controllers come from: the compiled maps or the reference evaluator over a rules file; the shipped rules' text |
//! | [`evaluate`] | `faac eval` without the terminal: a table streamed through a fuzzy system in blocks of rows, the outputs written back and checked |
//! | [`compiled`] | `faac eval --engine compiled`: the generated code built once by rustc into a shared library in a private cache, verified, loaded in process |
//! | [`explain`] | `faac eval --explain`: each row's memberships, rule degrees, fuzzy sets and values |
//! | [`check`] | `faac check` without the I/O: bytes in, rendered diagnostics and summary out |
//! | [`console`] | writing to stdout and stderr without panicking; a closed pipe ends a command with status 141 |
//! | [`out_dir`] | where results go: per-run folders, no overwrite without `--force`, no symlink followed, temporary file and rename, manifests |
//! | [`import`] | `faac import` without the I/O: a system as `.fz`, proven to read back the same |
//! | [`force_sensor`] | the `[force]` source of a run set up: an external sensor opened, put below the safety layer and zeroed |
//! | [`plot`] | figures drawn with plotters into SVG and PNG from one description, generic over what they show (the study's figures, `faac run`'s profile) |
//! | [`metrics`] | force-tracking metrics of a run, one implementation for the study and `faac run` |
//! | [`mod@reference`] | a controller configuration whose maps are the reference evaluator (`faac_dsl::eval`) over a checked program |
//! | [`report`] | a document of headings, paragraphs, lists, tables and figures, rendered as Markdown and as self-contained HTML |
//! | [`rules`] | reading a `.fz` file and reporting its diagnostics, alike in every subcommand |
//! | [`run_config`] | the `faac run` configuration file, parsed and checked |
//! | [`run_status`] | what `faac run` shows: the status line and missed-cycle warnings (a sink of the log writer), the per-phase table |
//! | [`stats`] | the study's statistics, pure: intervals over seeds, verdicts against δ, Holm, Wilson, Morris, Sobol' indices, design maps |
//! | [`study`] | the comparative study (paper §4.8 and §5): scenarios, metrics, figures, report |
//! | [`surface`] | `faac surface` and `faac plot` without the terminal: the plane of a surface (two inputs on a grid, the others held) and its CSV |
//! | [`system_figures`] | `faac plot` without the files: a fuzzy system's terms and surface as figures |
//! | [`systems`] | fuzzy systems read from `.fz`, FLL or FIS files, with positioned diagnostics |
//! | [`table`] | the tables of `faac eval`, read and written row by row: fuzzylite's `.fld` and CSV, with bounded lines and columns |
//!
//! The subcommands themselves live in the binary (`src/cli/`). This package may use the
//! compiler (`faac-dsl`) and any tooling crate; the controller library (`faac-control`) and the
//! UR driver (`faac-ur`) may not.

#![cfg_attr(not(test), deny(clippy::print_stdout, clippy::print_stderr))]

pub mod c_lib;
pub mod check;
pub mod compiled;
pub mod console;
pub mod engine;
pub mod evaluate;
pub mod explain;
pub mod force_sensor;
#[doc(hidden)]
pub mod fuzz;
pub mod import;
pub mod metrics;
pub mod out_dir;
pub mod plot;
pub mod realtime;
pub mod reference;
pub mod replay;
pub mod report;
pub mod rules;
pub mod run_config;
pub mod run_mcap;
pub mod run_record;
pub mod run_report;
pub mod run_status;
pub mod stats;
pub mod study;
pub mod surface;
pub mod system_figures;
pub mod systems;
pub mod table;
pub mod virtual_world;
