//! `faac plot`: a map's terms and its surface as PNG and SVG ([`faac_cli::system_figures`]).
//!
//! For each map (the one `--map` names, else every map of the file) it writes, into `--out DIR`
//! (default `out/plot/<file stem>`, created if missing):
//! - `<map>_terms.svg|png`: every input's and output's terms;
//! - `<map>_surface.svg|png` (one output) or `<map>_surface_<output>.svg|png`: the outputs over
//!   two inputs (`--x`, `--y`, the others held at `--at` or the middle of their range).
//!
//! The folder follows the output rule ([`faac_cli::out_dir`]): a previous `faac plot`'s folder
//! is replaced, any other non-empty one only with `--force`; each figure is drawn to a
//! temporary file beside its name and renamed into place, never through a symbolic link; a
//! manifest lists the files.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use faac_cli::evaluate::{Batch, Reference};
use faac_cli::out_dir::{OutDir, Writer};
use faac_cli::surface::{parse_at, parse_range, plane};
use faac_cli::system_figures::{self, SurfaceFigure};
use faac_cli::systems::Format;
use faac_dsl::ir::{Sampling, System};

use super::source;

/// Arguments of `faac plot`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `.fz`, FLL or FIS file.
    pub file: PathBuf,
    /// The map to draw (default: every map of the file).
    #[arg(long)]
    pub map: Option<String>,
    /// The folder to write into (default: out/plot/<file stem>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into a folder that holds something other than a previous `faac plot`'s figures.
    #[arg(long)]
    pub force: bool,
    /// The file's format (default: from its extension).
    #[arg(long, value_enum)]
    pub from: Option<Format>,
    /// The surface's first axis (default: the map's first input).
    #[arg(long, value_name = "NAME")]
    pub x: Option<String>,
    /// The surface's second axis (default: the first input that is not `--x`).
    #[arg(long, value_name = "NAME")]
    pub y: Option<String>,
    /// Hold an input that is not on the surface at VALUE (default: the middle of its range).
    #[arg(long, value_name = "NAME=VALUE", value_parser = parse_at)]
    pub at: Vec<(String, f64)>,
    /// Span an axis over [LO, HI] instead of its input's range.
    #[arg(long, value_name = "NAME=LO:HI", value_parser = parse_range)]
    pub range: Vec<(String, (f64, f64))>,
    /// Cells per axis of the surface, 2 to 400.
    #[arg(long, default_value_t = 101, value_parser = clap::value_parser!(u32).range(2..=400))]
    pub grid: u32,
    /// Replace every integral defuzzifier's sampling: `exact`, `samples:N` or `midpoint:N`.
    #[arg(long, value_parser = source::parse_sampling)]
    pub defuzz: Option<Sampling>,
}

/// Runs `faac plot`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let Some(loaded) = source::load(&args.file, args.from)? else {
        return Ok(ExitCode::from(1));
    };
    let chosen: Vec<System> = match &args.map {
        Some(name) => vec![loaded.system(Some(name)).map_err(anyhow::Error::msg)?.clone()],
        None => loaded.systems.clone(),
    };
    // Everything is checked and drawn in memory first: a bad argument leaves no folder behind.
    let mut figures = Vec::new();
    for mut system in chosen {
        if let Some(s) = args.defuzz {
            system.set_sampling(s);
        }
        faac_cli::import::check_evaluable(&system)?;
        let plane = plane(&system, args.x.as_deref(), args.y.as_deref(), &args.at, &args.range)
            .map_err(|e| e.context(format!("map `{}`", system.name)))?;
        let terms = system_figures::terms(&system, &plane).map_err(anyhow::Error::msg)?;
        let mut engine = Reference::new(&system);
        let engine: &mut dyn Batch = &mut engine;
        let surfaces = system_figures::surfaces(&system, &plane, args.grid as usize, engine)
            .map_err(anyhow::Error::msg)?;
        figures.push((system.name.clone(), terms, surfaces));
    }
    let dir = args.out.clone().unwrap_or_else(|| {
        let stem = args.file.file_stem().map_or("plot".into(), |s| s.to_string_lossy().into_owned());
        Path::new("out").join("plot").join(stem)
    });
    let mut planned: Vec<String> = Vec::new();
    for (name, _, surfaces) in &figures {
        planned.push(source::file_stem(&format!("{name}_terms")));
        for (output, _) in surfaces {
            let stem = if surfaces.len() == 1 {
                format!("{name}_surface")
            } else {
                format!("{name}_surface_{output}")
            };
            planned.push(source::file_stem(&stem));
        }
    }
    for (i, stem) in planned.iter().enumerate() {
        anyhow::ensure!(
            !planned[..i].contains(stem),
            "two figures would both be written to {}: draw one map at a time with --map",
            dir.join(stem).display()
        );
    }
    let rels: Vec<String> =
        planned.iter().flat_map(|stem| ["svg", "png"].map(|ext| format!("{stem}.{ext}"))).collect();
    let plan = OutDir::check(&dir, Writer::Plot, args.force)?;
    let mut out = plan.create()?;
    out.check_names(&rels.iter().map(String::as_str).collect::<Vec<_>>())?;
    let mut k = 0;
    for (_, terms, surfaces) in &figures {
        save(terms, &mut out, &planned[k])?;
        k += 1;
        for (_, fig) in surfaces {
            match fig {
                SurfaceFigure::Heatmap(h) => save(h, &mut out, &planned[k])?,
                SurfaceFigure::Curves(c) => save(c, &mut out, &planned[k])?,
            }
            k += 1;
        }
    }
    out.finish(None)?;
    Ok(ExitCode::SUCCESS)
}

/// Draws `fig` as `stem.svg` and `stem.png` in `out` (each to a temporary file, renamed).
fn save(fig: &impl faac_cli::plot::Figure, out: &mut OutDir, stem: &str) -> anyhow::Result<()> {
    for ext in ["svg", "png"] {
        let path = out.write(&format!("{stem}.{ext}"), |p| -> anyhow::Result<()> {
            Ok(faac_cli::plot::save_as(fig, p)?)
        })?;
        source::eprint(&format!("wrote {}\n", path.display()))?;
    }
    Ok(())
}
