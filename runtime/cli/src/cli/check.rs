//! `faac check`: read a `.fz`, FLL or FIS file, print every diagnostic, and summarise a clean
//! file. The work is [`faac_cli::check::check`] (`.fz`) and [`faac_cli::check::check_system`]
//! (FLL, FIS); this module reads the file and prints.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use faac_cli::systems::Format;

use super::source;

/// Arguments of `faac check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `.fz`, FLL or FIS file to check (default: the shipped rules, as compiled into the
    /// binary).
    pub file: Option<PathBuf>,
    /// The file's format (default: from its extension).
    #[arg(long, value_enum)]
    pub from: Option<Format>,
}

/// Runs `faac check`: diagnostics to stderr, a summary to stdout when there is no error; exit
/// code 1 if any error was found.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let (name, bytes, format) = match &args.file {
        Some(path) => {
            let name = path.display().to_string();
            let format = args
                .from
                .or_else(|| Format::of(path))
                .ok_or_else(|| faac_cli::systems::LoadError::UnknownFormat(name.clone()))?;
            let bytes =
                faac_cli::systems::read_bounded(path).with_context(|| format!("cannot read `{name}`"))?;
            (name, bytes, format)
        }
        None => (super::SHIPPED_RULES_NAME.to_string(), super::SHIPPED_RULES.as_bytes().to_vec(), Format::Fz),
    };
    let (stderr, stdout, ok) = if format == Format::Fz {
        let r = faac_cli::check::check(&name, &bytes);
        let ok = r.ok();
        (r.stderr, r.stdout, ok)
    } else {
        let r = faac_cli::check::check_system(&name, &bytes, format);
        let ok = r.ok();
        (r.stderr, r.stdout, ok)
    };
    source::eprint(&stderr)?;
    source::print_stdout(&stdout)?;
    Ok(if ok { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
