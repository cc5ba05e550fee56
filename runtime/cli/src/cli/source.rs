//! Loading a `.fz` file for the tooling subcommands: read, compile, print diagnostics.

use std::path::Path;

use anyhow::Context as _;
use faac_dsl::ir::{MapId, Program};

/// Reads and compiles `path`. If there is an error, the errors (and a count of the warnings) are
/// printed to stderr and `Ok(None)` returned (the caller exits with status 1); warnings alone are
/// only counted on stderr (`faac check` shows them): [`faac_cli::rules::errors_report`]. Only an
/// unreadable file is an `Err`.
pub fn load(path: &Path) -> anyhow::Result<Option<Program>> {
    let s = faac_cli::rules::read(path).with_context(|| format!("cannot read `{}`", path.display()))?;
    faac_cli::stderr!("{}", faac_cli::rules::errors_report(&s.name, &s.text, &s.compiled.diagnostics))?;
    Ok(s.compiled.program)
}

/// Looks a map up by name; the error lists the maps the file declares.
pub fn find_map(program: &Program, file: &Path, name: &str) -> anyhow::Result<MapId> {
    program.map(name).with_context(|| {
        let names: Vec<&str> = program.maps.iter().map(|m| m.name.as_str()).collect();
        format!("no map `{name}` in `{}`; its maps are: {}", file.display(), names.join(", "))
    })
}

/// Writes `text` to stdout; a closed pipe (`faac ... | head`) ends the command quietly with
/// status 141 (`faac_cli::console`).
pub fn print_stdout(text: &str) -> anyhow::Result<()> {
    Ok(faac_cli::stdout!("{text}")?)
}
