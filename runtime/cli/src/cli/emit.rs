//! `faac emit`: prints the Rust code that `include_fz!` generates for a `.fz` file.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use faac_dsl::back::rust::{self as codegen, CodegenOptions, Kernels};

/// Arguments of `faac emit`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `.fz` file.
    pub file: PathBuf,
    /// Replace every map's defuzzifier: `exact`, `samples:N` or `midpoint:N`.
    #[arg(long)]
    pub defuzz: Option<String>,
}

/// Runs `faac emit`: prints the generated module, pretty-printed; on a compile error prints the
/// rendered errors to stderr and exits with 1.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let name = args.file.display().to_string();
    let sampling = args.defuzz.as_deref().map(faac_dsl::front::parse_sampling).transpose()?;
    let Some(program) = super::source::load(&args.file)? else {
        return Ok(ExitCode::from(1));
    };
    let module_name =
        faac_dsl::analysis::names::module_name(args.file.file_stem().and_then(|s| s.to_str()).unwrap_or(""));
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
    print!("{}", prettyplease::unparse(&file));
    Ok(ExitCode::SUCCESS)
}
