//! `faac emit`: prints the Rust code that `include_fz!` generates for a `.fz` file, or the
//! module the code generator makes of an FLL or FIS file's system (the code
//! `faac eval --engine compiled` builds); with `--c-lib DIR`, writes a C library crate built
//! from the generated Rust of any systems (`faac_cli::c_lib`, docs/c-api.md).

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use anyhow::Context;
use faac_cli::c_lib::{self, Source};
use faac_cli::systems::Format;
use faac_dsl::back::rust::{self as codegen, generate_system, CodegenOptions, Kernels, SystemCodegenOptions};

use super::source;

/// Arguments of `faac emit`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `.fz`, FLL or FIS file; with --c-lib, one or more.
    #[arg(required = true, num_args = 1..)]
    pub files: Vec<PathBuf>,
    /// Replace every map's defuzzifier: `exact`, `samples:N` or `midpoint:N`.
    #[arg(long)]
    pub defuzz: Option<String>,
    /// The files' format (default: from each extension).
    #[arg(long, value_enum)]
    pub from: Option<Format>,
    /// Write a C library into DIR (a new or empty folder): a crate whose src/lib.rs is the
    /// generated Rust of every system of the files with `extern "C"` wrappers, and its header
    /// include/NAME.h. Build it with `cargo build --release` in DIR (or --build).
    #[arg(long, value_name = "DIR")]
    pub c_lib: Option<PathBuf>,
    /// With --c-lib: the library's name, the prefix of every C name (default: DIR's last
    /// component).
    #[arg(long, requires = "c_lib")]
    pub name: Option<String>,
    /// With --c-lib: build the library now (`cargo build --release`, with `$CARGO` or `cargo`).
    #[arg(long, requires = "c_lib")]
    pub build: bool,
}

/// Runs `faac emit`: prints the generated module, pretty-printed; on a read or compile error
/// prints the rendered errors to stderr and exits with 1.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(dir) = &args.c_lib {
        return c_lib(&args, dir);
    }
    let [file] = args.files.as_slice() else {
        anyhow::bail!(
            "faac emit prints the module of one file; several files go into a C library with --c-lib DIR"
        );
    };
    let name = file.display().to_string();
    let sampling = args.defuzz.as_deref().map(faac_dsl::front::parse_sampling).transpose()?;
    let format = args
        .from
        .or_else(|| Format::of(file))
        .ok_or_else(|| faac_cli::systems::LoadError::UnknownFormat(name.clone()))?;
    let module_name =
        faac_dsl::analysis::names::module_name(file.file_stem().and_then(|s| s.to_str()).unwrap_or(""));
    let tokens = if format == Format::Fz {
        let Some(program) = source::load_program(file)? else {
            return Ok(ExitCode::from(1));
        };
        let opts = CodegenOptions {
            module_name,
            source_path: name,
            include_path: None,
            sampling,
            intrinsics: true,
            kernels: Kernels::Auto,
        };
        codegen::generate(&program, &opts)
    } else {
        let Some(mut system) = source::load_system(file, Some(format), None)? else {
            return Ok(ExitCode::from(1));
        };
        if let Some(d) = sampling {
            system.set_sampling(d);
        }
        generate_system(
            &system,
            &SystemCodegenOptions { module_name: Some(module_name), kernels: Kernels::Auto },
        )
    };
    let parsed: syn::File = syn::parse2(tokens).context("generated code does not parse")?;
    source::print_stdout(&prettyplease::unparse(&parsed))?;
    Ok(ExitCode::SUCCESS)
}

/// `faac emit --c-lib DIR FILE...`: reads every system, writes the crate, builds it if asked.
fn c_lib(args: &Args, dir: &Path) -> anyhow::Result<ExitCode> {
    let name = match &args.name {
        Some(n) => {
            c_lib::check_name(n)?;
            n.clone()
        }
        None => c_lib::name_of_dir(dir)?,
    };
    let sampling =
        args.defuzz.as_deref().map(source::parse_sampling).transpose().map_err(anyhow::Error::msg)?;
    let mut sources = Vec::new();
    for file in &args.files {
        let Some(loaded) = source::load(file, args.from)? else {
            return Ok(ExitCode::from(1));
        };
        for mut system in loaded.systems {
            if let Some(s) = sampling {
                system.set_sampling(s);
            }
            faac_cli::import::check_evaluable(&system)?;
            sources.push(Source { file: file.display().to_string(), system });
        }
    }
    let krate = c_lib::generate(&name, &sources, env!("CARGO_PKG_VERSION"))?;
    c_lib::write(dir, &krate)?;
    let files: Vec<String> = krate.files.iter().map(|(p, _)| p.display().to_string()).collect();
    let systems: Vec<&str> = sources.iter().map(|s| s.system.name.as_str()).collect();
    let count = if systems.len() == 1 { "1 system".to_owned() } else { format!("{} systems", systems.len()) };
    faac_cli::stdoutln!("wrote {}: {} ({count}: {})", dir.display(), files.join(", "), systems.join(", "))?;
    let manifest = dir.join("Cargo.toml");
    let release = dir.join("target/release");
    if args.build {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let status = Command::new(&cargo)
            .args(["build", "--release", "--manifest-path"])
            .arg(&manifest)
            .arg("--target-dir")
            .arg(dir.join("target"))
            .status()
            .with_context(|| format!("cannot start `{}` to build the library", cargo.to_string_lossy()))?;
        anyhow::ensure!(
            status.success(),
            "`cargo build --release` of {} failed ({status})",
            manifest.display()
        );
    } else {
        faac_cli::stdoutln!("build:  cargo build --release --manifest-path {}", manifest.display())?;
    }
    faac_cli::stdoutln!(
        "link:   {} (static: add -lm -lpthread -ldl) or {}, header {}",
        release.join(format!("lib{name}.a")).display(),
        release.join(format!("lib{name}.so")).display(),
        dir.join(format!("include/{name}.h")).display()
    )?;
    Ok(ExitCode::SUCCESS)
}
