//! What the tooling subcommands share: reading a system file (`.fz`, FLL or FIS) with its
//! diagnostics printed, the compiled engine, and writing to the terminal.

use std::path::Path;

use anyhow::Context as _;
use faac_cli::systems::{self, Format, Loaded};
use faac_dsl::ir::System;

/// Reads `path` in `format` (or its extension's). If the file has an error, the errors (and a
/// count of the warnings) are printed to stderr and `Ok(None)` returned (the caller exits with
/// status 1); warnings alone are only counted on stderr (`faac check` shows them):
/// [`faac_cli::rules::errors_report`]. An unreadable file or an unknown format is an `Err`.
pub fn load(path: &Path, format: Option<Format>) -> anyhow::Result<Option<Loaded>> {
    let loaded = systems::load(path, format)?;
    eprint(&loaded.report())?;
    Ok(if loaded.has_errors() { None } else { Some(loaded) })
}

/// Reads `path` and picks its system `map` (or its only one): [`load`] then
/// [`Loaded::system`], whose error lists the maps the file holds.
pub fn load_system(path: &Path, format: Option<Format>, map: Option<&str>) -> anyhow::Result<Option<System>> {
    let Some(loaded) = load(path, format)? else {
        return Ok(None);
    };
    Ok(Some(loaded.system(map).map_err(anyhow::Error::msg)?.clone()))
}

/// The compiled engine of `system`: its cached library (built first if missing or broken,
/// with a note on stderr, as it takes a few seconds), loaded.
pub fn compiled_engine(system: &System) -> anyhow::Result<faac_cli::compiled::Compiled> {
    let root = faac_cli::compiled::cache_root()?;
    let probe = faac_cli::compiled::cached_library(system, &root)?;
    if probe.built {
        eprint(&format!(
            "note: built the compiled engine of `{}` into {} (once per system)\n",
            system.name,
            probe.entry.dir.display()
        ))?;
    }
    Ok(faac_cli::compiled::Compiled::new(system, &probe)?)
}

/// A `--defuzz` value: `exact`, `samples:N` (N points, both ends) or `midpoint:N` (fuzzylite's
/// N midpoints), with the bounds a file has ([`faac_dsl::front::parse_sampling`]); the error
/// becomes a usage error.
pub fn parse_sampling(s: &str) -> Result<faac_dsl::ir::Sampling, String> {
    faac_dsl::front::parse_sampling(s).map_err(|e| e.to_string())
}

/// A write error on stdout as the command reports it: a closed pipe is
/// [`faac_cli::console::OutputClosed`] (status 141, quietly).
pub fn stdout_error(e: std::io::Error) -> anyhow::Error {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        faac_cli::console::OutputClosed { stream: "stdout" }.into()
    } else {
        anyhow::Error::new(e).context("cannot write to stdout")
    }
}

/// An error of a command that streams to stdout: a closed pipe anywhere in its chain becomes
/// [`faac_cli::console::OutputClosed`], anything else is kept.
pub fn stdout_closed(e: anyhow::Error) -> anyhow::Error {
    let pipe = e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>().is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    });
    if pipe {
        faac_cli::console::OutputClosed { stream: "stdout" }.into()
    } else {
        e
    }
}

/// Writes `text` to stdout ([`faac_cli::console`]: a closed pipe ends the command quietly).
pub fn print_stdout(text: &str) -> anyhow::Result<()> {
    Ok(faac_cli::stdout!("{text}")?)
}

/// Writes `text` to stderr ([`faac_cli::console`]).
pub fn eprint(text: &str) -> anyhow::Result<()> {
    Ok(faac_cli::stderr!("{text}")?)
}

/// Reads `path` as a `.fz` program for the commands that need the FAAC program itself (its
/// variants): the errors printed as [`load`] prints them, `Ok(None)` on an error.
pub fn load_program(path: &Path) -> anyhow::Result<Option<faac_dsl::ir::Program>> {
    let s = faac_cli::rules::read(path).with_context(|| format!("cannot read `{}`", path.display()))?;
    eprint(&faac_cli::rules::errors_report(&s.name, &s.text, &s.compiled.diagnostics))?;
    Ok(s.compiled.program)
}

/// A map name as a file name: ASCII letters, digits, `_`, `-` and `.` kept, anything else `_`;
/// never empty and never starting with `.`.
pub fn file_stem(name: &str) -> String {
    let mut s: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() || "_-.".contains(c) { c } else { '_' }).collect();
    if s.is_empty() || s.starts_with('.') {
        s.insert(0, '_');
    }
    s
}
