//! `faac import`: a fuzzylite FLL or MATLAB FIS file as a readable `.fz` file.
//!
//! The `.fz` text is compiled back before it is written, and must give the same system: an
//! import that would not read back is refused as a bug, never written. `-o` never overwrites
//! the input, replaces another file only with `--force`, and writes through a temporary file
//! renamed when complete ([`faac_cli::out_dir::write_file`]).

use std::path::PathBuf;
use std::process::ExitCode;

use faac_cli::systems::Format;

use super::source;

/// Arguments of `faac import`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The FLL or FIS file (or a `.fz` file with one map).
    pub file: PathBuf,
    /// Where to write the `.fz` file (default: stdout); never the input, and an existing file
    /// only with --force.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// The map to import, when the file holds several (a `.fz` file).
    #[arg(long)]
    pub map: Option<String>,
    /// Replace an existing --output file (never the input, never through a symbolic link).
    #[arg(long, requires = "output")]
    pub force: bool,
    /// The file's format (default: from its extension).
    #[arg(long, value_enum)]
    pub from: Option<Format>,
    /// The semantics the imported map declares: `exact`, `fuzzylite` or `matlab` (default: the
    /// format's, fuzzylite's for FLL and MATLAB's for FIS).
    #[arg(long, value_parser = super::eval::parse_semantics)]
    pub semantics: Option<faac_dsl::ir::Semantics>,
}

/// Runs `faac import`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(out) = &args.output {
        // Refused before the input is even read: the output's rule does not depend on it.
        if faac_cli::out_dir::same_file(out, &args.file) {
            return Err(
                faac_cli::out_dir::OutError::IsInput { path: out.clone(), input: args.file.clone() }.into()
            );
        }
    }
    let Some(loaded) = source::load(&args.file, args.from)? else {
        return Ok(ExitCode::from(1));
    };
    let system = loaded.system(args.map.as_deref()).map_err(anyhow::Error::msg)?;
    let text = faac_cli::import::to_fz(system)?;
    match &args.output {
        Some(path) => faac_cli::out_dir::write_file(path, text.as_bytes(), args.force, &[&args.file])?,
        None => source::print_stdout(&text)?,
    }
    let rules: usize = system.blocks.iter().map(|b| b.rules.len()).sum();
    faac_cli::stderrln!(
        "imported `{}`: {} inputs, {} outputs, {} rules{}",
        system.name,
        system.inputs.len(),
        system.outputs.len(),
        rules,
        args.output.as_ref().map(|p| format!(" -> {}", p.display())).unwrap_or_default()
    )?;
    Ok(ExitCode::SUCCESS)
}
