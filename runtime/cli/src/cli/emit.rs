//! `faac emit`: prints the Rust code that `include_fz!` generates for a `.fz` file, or, with
//! `--c-lib DIR`, writes a C library crate built from the generated Rust of any systems
//! (`faac_cli::c_lib`, docs/c-api.md).

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use anyhow::Context;
use faac_cli::c_lib::{self, Source};
use faac_cli::systems;
use faac_dsl::back::rust::{self as codegen, CodegenOptions, Kernels};

/// Arguments of `faac emit`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `.fz` file; with --c-lib, one or more `.fz`, FLL (`.fll`) or FIS (`.fis`) files.
    #[arg(required = true, num_args = 1..)]
    pub files: Vec<PathBuf>,
    /// Replace every map's defuzzifier: `exact`, `samples:N` or `midpoint:N`.
    #[arg(long)]
    pub defuzz: Option<String>,
    /// Write a C library into DIR (a new or empty folder): a crate whose src/lib.rs is the
    /// generated Rust of every system of the files with `extern "C"` wrappers, and its header
    /// include/NAME.h. Build it with `cargo build --release` in DIR (or --build).
    #[arg(long, value_name = "DIR")]
    pub c_lib: Option<PathBuf>,
    /// With --c-lib: the library's name, the prefix of every C name (default: DIR's last
    /// component).
    #[arg(long, requires = "c_lib")]
    pub name: Option<String>,
    /// With --c-lib: the files' format (default: from each extension).
    #[arg(long, value_enum, requires = "c_lib")]
    pub from: Option<systems::Format>,
    /// With --c-lib: build the library now (`cargo build --release`, with `$CARGO` or `cargo`).
    #[arg(long, requires = "c_lib")]
    pub build: bool,
}

/// Runs `faac emit`: prints the generated module, pretty-printed; on a compile error prints the
/// rendered errors to stderr and exits with 1.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(dir) = &args.c_lib {
        return c_lib(&args, dir);
    }
    let [file] = args.files.as_slice() else {
        anyhow::bail!(
            "faac emit prints the module of one .fz file; several files go into a C library with --c-lib DIR"
        );
    };
    let name = file.display().to_string();
    let sampling = args.defuzz.as_deref().map(faac_dsl::front::parse_sampling).transpose()?;
    let Some(program) = super::source::load(file)? else {
        return Ok(ExitCode::from(1));
    };
    let module_name =
        faac_dsl::analysis::names::module_name(file.file_stem().and_then(|s| s.to_str()).unwrap_or(""));
    let opts = CodegenOptions {
        module_name,
        source_path: name,
        include_path: None,
        sampling,
        intrinsics: true,
        kernels: Kernels::Auto,
    };
    let file: syn::File =
        syn::parse2(codegen::generate(&program, &opts)).context("generated code does not parse")?;
    faac_cli::stdout!("{}", prettyplease::unparse(&file))?;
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
        args.defuzz.as_deref().map(super::eval::parse_defuzz).transpose().map_err(anyhow::Error::msg)?;
    let mut sources = Vec::new();
    for file in &args.files {
        let loaded = systems::load(file, args.from)?;
        faac_cli::stderr!("{}", loaded.report())?;
        if loaded.has_errors() {
            return Ok(ExitCode::from(1));
        }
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
