//! `faac export`: the maps of a `.fz`, FLL or FIS file in fuzzylite's FLL or MATLAB's `.fis`
//! format.
//!
//! Both formats hold one system per file, so every file written holds one map:
//! - `--map NAME` (or a file with a single map): that map, to stdout or to `-o FILE` (`-o DIR`,
//!   an existing folder or a path ending in `/`, writes `DIR/NAME.fll`);
//! - a file with several maps and no `--map`: `-o DIR` writes each map to `DIR/NAME.fll` (or
//!   `.fis`), creating the folder if it is missing; without `-o` it is refused with the list of
//!   maps.
//!
//! Files are written through [`faac_cli::out_dir::write_file`]: a file that exists is replaced
//! only with `--force`, never the input, never through a symbolic link; each is written to a
//! temporary file and renamed. With several maps every name is checked before the first is
//! written. The writers are `faac_dsl::back::fll`
//! and `faac_dsl::back::fis`, the same that `faac import` reads back with.
//!
//! What FIS cannot say: a map's sampling and its inputs' `outside clamp`. MATLAB's `evalfis`
//! samples 101 points and handles out-of-range inputs itself; a map that defuzzifies otherwise
//! (`centroid exact`, `midpoint N`) or clamps is written without them, with a note on stderr.
//! Anything else FIS cannot express is an error that names it. FLL records every sampling
//! (fuzzylite reads `exact` and `samples N` as its nearest `Centroid N`, with a
//! `# faac-sampling:` comment that `faac import` honours).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context as _;

use faac_cli::systems::Format as InFormat;
use faac_dsl::back::{fis, fll};
use faac_dsl::ir::{Defuzzifier, Sampling, System};

use super::source;

/// Target format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// fuzzylite language (fuzzylite 6/7, pyfuzzylite).
    Fll,
    /// MATLAB Fuzzy Logic Toolbox `.fis`.
    Fis,
}

impl Format {
    fn extension(self) -> &'static str {
        match self {
            Format::Fll => "fll",
            Format::Fis => "fis",
        }
    }
}

/// Arguments of `faac export`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `.fz`, FLL or FIS file.
    pub file: PathBuf,
    /// The target format.
    #[arg(long, value_enum)]
    pub to: Format,
    /// Export only this map (default: every map; a file with several needs `-o DIR`).
    #[arg(long)]
    pub map: Option<String>,
    /// The file to write (one map), or the folder to write one file per map into (default:
    /// stdout, for one map).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Replace files that exist (never the input, never through a symbolic link).
    #[arg(long, requires = "output")]
    pub force: bool,
    /// The input file's format (default: from its extension).
    #[arg(long, value_enum)]
    pub from: Option<InFormat>,
}

/// Runs `faac export`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let Some(loaded) = source::load(&args.file, args.from)? else {
        return Ok(ExitCode::from(1));
    };
    let chosen: Vec<&System> = match &args.map {
        Some(name) => vec![loaded.system(Some(name)).map_err(anyhow::Error::msg)?],
        None => loaded.systems.iter().collect(),
    };
    let dir = match &args.output {
        Some(o) if chosen.len() > 1 || o.is_dir() || o.as_os_str().to_string_lossy().ends_with('/') => {
            Some(o.clone())
        }
        _ => None,
    };
    if chosen.len() > 1 && dir.is_none() {
        let names: Vec<&str> = chosen.iter().map(|s| s.name.as_str()).collect();
        anyhow::bail!(
            "`{}` holds {} maps ({}), and a .{} file holds one: write each to its own file with -o DIR, or choose one with --map NAME",
            args.file.display(),
            chosen.len(),
            names.join(", "),
            args.to.extension()
        );
    }
    // Every text first: nothing is written if one map cannot be exported.
    let texts = chosen.iter().map(|s| text(s, args.to)).collect::<anyhow::Result<Vec<String>>>()?;
    match (&dir, &args.output) {
        (Some(dir), _) => write_all(dir, &chosen, &texts, &args)?,
        (None, Some(file)) => {
            faac_cli::out_dir::write_file(file, texts[0].as_bytes(), args.force, &[&args.file])?;
            source::eprint(&format!("wrote {}\n", file.display()))?;
        }
        (None, None) => source::print_stdout(&texts[0])?,
    }
    Ok(ExitCode::SUCCESS)
}

/// Writes each system into `dir` under its name ([`faac_cli::out_dir::write_file`]: never the
/// input, never through a link, an existing file only with `--force`), creating `dir` if it is
/// missing; refuses before writing anything if two names would give one file or one of them
/// may not be written.
fn write_all(dir: &Path, systems: &[&System], texts: &[String], args: &Args) -> anyhow::Result<()> {
    use faac_cli::out_dir;
    let names: Vec<String> =
        systems.iter().map(|s| format!("{}.{}", source::file_stem(&s.name), args.to.extension())).collect();
    for (i, n) in names.iter().enumerate() {
        if let Some(j) = names[..i].iter().position(|m| m == n) {
            anyhow::bail!(
                "maps `{}` and `{}` would both be written to {}; export them one at a time with --map",
                systems[j].name,
                systems[i].name,
                dir.join(n).display()
            );
        }
    }
    if out_dir::check_no_symlink(dir)? {
        for n in &names {
            let path = dir.join(n);
            if out_dir::same_file(&path, &args.file) {
                return Err(out_dir::OutError::IsInput { path, input: args.file.clone() }.into());
            }
            match std::fs::symlink_metadata(&path) {
                Ok(m) if m.file_type().is_symlink() => return Err(out_dir::OutError::Symlink { path }.into()),
                Ok(m) if !m.is_file() => return Err(out_dir::OutError::NotRegular { path }.into()),
                Ok(_) if !args.force => return Err(out_dir::OutError::Exists { path }.into()),
                _ => {}
            }
        }
    } else {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    for (name, text) in names.iter().zip(texts) {
        let path = dir.join(name);
        out_dir::write_file(&path, text.as_bytes(), args.force, &[&args.file])?;
        source::eprint(&format!("wrote {}\n", path.display()))?;
    }
    Ok(())
}

/// One system in the target format.
fn text(system: &System, to: Format) -> anyhow::Result<String> {
    match to {
        Format::Fll => Ok(fll::write(system)),
        Format::Fis => to_fis(system),
    }
}

/// One system as FIS, its sampling made MATLAB's (with a note when that changes it).
fn to_fis(system: &System) -> anyhow::Result<String> {
    let mut s = system.clone();
    for i in &mut s.inputs {
        if i.lock_range {
            faac_cli::stderrln!(
                "note: map `{}`, input `{}`: a .fis file cannot say `outside clamp`; MATLAB's evalfis handles out-of-range inputs itself",
                system.name, i.name
            )?;
            i.lock_range = false;
        }
    }
    for o in &mut s.outputs {
        let declared = faac_dsl::back::fz::defuzzifier(o.defuzzifier);
        if let Some(Defuzzifier::Integral { sampling, .. }) = &mut o.defuzzifier {
            if *sampling != Sampling::Endpoints(faac_dsl::ir::names::FIS_SAMPLES) {
                faac_cli::stderrln!(
                    "note: map `{}`, output `{}`: a .fis file cannot say `{declared}`; MATLAB samples {} points",
                    system.name,
                    o.name,
                    faac_dsl::ir::names::FIS_SAMPLES
                )?;
                *sampling = Sampling::Endpoints(faac_dsl::ir::names::FIS_SAMPLES);
            }
        }
    }
    fis::write(&s).map_err(|e| anyhow::anyhow!("map `{}`: {e}", system.name))
}
