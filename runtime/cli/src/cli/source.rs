//! Loading a `.fz` file for the tooling subcommands: read, compile, print diagnostics.

use std::path::Path;

use anyhow::Context as _;
use faac_dsl::ir::{MapId, Program};

/// Reads and compiles `path`. If there is an error, every diagnostic is printed to stderr and
/// `Ok(None)` returned (the caller exits with status 1); warnings alone are only counted on
/// stderr (`faac check` shows them). Only an unreadable file is an `Err`.
pub fn load(path: &Path) -> anyhow::Result<Option<Program>> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).with_context(|| format!("cannot read `{name}`"))?;
    let source = faac_cli::check::text(&name, &bytes).with_context(|| format!("cannot read `{name}`"))?;
    let compiled = faac_dsl::compile(&name, source);
    match compiled.program {
        None => eprint!("{}", faac_dsl::diag::render(&name, source, &compiled.diagnostics)),
        Some(_) if !compiled.diagnostics.is_empty() => {
            eprintln!("{name}: {} warning(s); `faac check {name}` shows them", compiled.diagnostics.len());
        }
        Some(_) => {}
    }
    Ok(compiled.program)
}

/// Looks a map up by name; the error lists the maps the file declares.
pub fn find_map(program: &Program, file: &Path, name: &str) -> anyhow::Result<MapId> {
    program.map(name).with_context(|| {
        let names: Vec<&str> = program.maps.iter().map(|m| m.name.as_str()).collect();
        format!("no map `{name}` in `{}`; its maps are: {}", file.display(), names.join(", "))
    })
}

/// Writes `text` to stdout; a closed pipe (`faac ... | head`) is not an error.
pub fn print_stdout(text: &str) -> anyhow::Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e).context("cannot write to stdout"),
        _ => Ok(()),
    }
}
