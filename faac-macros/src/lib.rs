//! `faac-macros`: the `include_fz!` proc-macro, a thin shim over `faac_dsl::back::rust`.
//!
//! All it does is glue: resolve the path against the invoking crate's `CARGO_MANIFEST_DIR`
//! (absolute paths are refused, so a checkout builds anywhere), read the file, call
//! [`faac_dsl::compile`] and [`faac_dsl::back::rust::generate`]. On any error it emits ONE
//! `compile_error!` carrying `file:line:col`, the message and the rendered source excerpt, next to
//! a stub module with the same items (map functions returning NaN, empty tables), so that the
//! user sees one error and not a cascade of unresolved names.

use std::path::{Path, PathBuf};

use faac_dsl::back::rust::{self as codegen, CodegenOptions, Kernels};
use proc_macro2::{Span, TokenStream};
use quote::quote_spanned;
use syn::parse::{Parse, ParseStream};
use syn::{Ident, LitStr, Token};

/// Compiles a `.fz` file into a module named after the file stem.
///
/// ```ignore
/// faac_macros::include_fz!("../rules/faac.fz");                        // declared defuzzifiers
/// faac_macros::include_fz!("../rules/faac.fz", defuzz = "samples:101"); // every map overridden
/// faac_macros::include_fz!("../rules/faac.fz", intrinsics = false);     // no unsafe code
/// faac_macros::include_fz!("../rules/faac.fz", kernels = "general");    // no lattice kernel
/// ```
///
/// The path is relative to the invoking crate's `Cargo.toml` directory. `defuzz` is one of
/// `"exact"`, `"samples:N"` (N ≥ 2) or `"midpoint:N"` (N ≥ 1). By default the generated module
/// uses the SSE2 scalar min/max intrinsics on x86-64 in one `#[allow(unsafe_code)]` block; a crate
/// that has `#![forbid(unsafe_code)]` passes `intrinsics = false` (plain `f64::min`/`max`: slower,
/// still branch-free). The expansion is
/// `pub mod <stem> { ... }` with the items listed in docs/codegen.md; editing the
/// file rebuilds the invoking crate.
#[proc_macro]
pub fn include_fz(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    match syn::parse::<Args>(input) {
        Ok(args) => expand(&args).into(),
        Err(err) => err.to_compile_error().into(),
    }
}

/// `"path"` optionally followed by `, defuzz = "mode"`, `, intrinsics = true|false` and/or
/// `, kernels = "auto"|"general"` (in any order) and a trailing comma.
struct Args {
    path: LitStr,
    defuzz: Option<LitStr>,
    intrinsics: bool,
    kernels: Option<LitStr>,
}

impl Parse for Args {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let path: LitStr = input.parse()?;
        let mut args = Args { path, defuzz: None, intrinsics: true, kernels: None };
        let mut seen: Vec<String> = Vec::new();
        while input.parse::<Option<Token![,]>>()?.is_some() && !input.is_empty() {
            let key: Ident = input.parse()?;
            let name = key.to_string();
            if seen.contains(&name) {
                return Err(syn::Error::new(key.span(), format!("`{name}` is given twice")));
            }
            if name != "defuzz" && name != "intrinsics" && name != "kernels" {
                return Err(syn::Error::new(
                    key.span(),
                    "expected `defuzz = \"exact\" | \"samples:N\" | \"midpoint:N\"`, \
                     `intrinsics = true | false` or `kernels = \"auto\" | \"general\"`",
                ));
            }
            input.parse::<Token![=]>()?;
            match name.as_str() {
                "defuzz" => args.defuzz = Some(input.parse()?),
                "kernels" => args.kernels = Some(input.parse()?),
                _ => args.intrinsics = input.parse::<syn::LitBool>()?.value,
            }
            seen.push(name);
        }
        if !input.is_empty() {
            return Err(input.error("unexpected tokens after the arguments of `include_fz!`"));
        }
        Ok(args)
    }
}

/// The module name for a path: its file stem, made a valid identifier
/// ([`faac_dsl::analysis::names::module_name`]).
fn module_name(path: &str) -> String {
    faac_dsl::analysis::names::module_name(Path::new(path).file_stem().and_then(|s| s.to_str()).unwrap_or(""))
}

fn expand(args: &Args) -> TokenStream {
    let rel = args.path.value();
    let mut opts = CodegenOptions {
        module_name: module_name(&rel),
        source_path: rel.clone(),
        include_path: None,
        sampling: None,
        intrinsics: args.intrinsics,
        kernels: Kernels::Auto,
    };
    let fail = |span: Span, message: String, opts: &CodegenOptions, maps: &[(String, [String; 2])]| {
        let stub = codegen::stub(opts, maps);
        let error = quote_spanned!(span=> ::core::compile_error!(#message););
        quote::quote!(#error #stub)
    };
    if Path::new(&rel).is_absolute() {
        let message = format!(
            "include_fz!: absolute path `{rel}` refused; give the path relative to the crate's directory (CARGO_MANIFEST_DIR)"
        );
        return fail(args.path.span(), message, &opts, &[]);
    }
    if let Some(k) = &args.kernels {
        match k.value().as_str() {
            "auto" => opts.kernels = Kernels::Auto,
            "general" => opts.kernels = Kernels::General,
            other => {
                let message =
                    format!("include_fz!: unknown `kernels = \"{other}\"`; expected \"auto\" or \"general\"");
                return fail(k.span(), message, &opts, &[]);
            }
        }
    }
    if let Some(defuzz) = &args.defuzz {
        match faac_dsl::front::parse_sampling(&defuzz.value()) {
            Ok(d) => opts.sampling = Some(d),
            Err(err) => return fail(defuzz.span(), format!("include_fz!: {err}"), &opts, &[]),
        }
    }
    let Some(dir) = std::env::var_os("CARGO_MANIFEST_DIR") else {
        return fail(
            args.path.span(),
            "include_fz!: CARGO_MANIFEST_DIR is not set (build with cargo)".into(),
            &opts,
            &[],
        );
    };
    let full: PathBuf = Path::new(&dir).join(&rel);
    let bytes = match std::fs::read(&full) {
        Ok(bytes) => bytes,
        Err(err) => {
            let message =
                format!("include_fz!: cannot read `{rel}` (resolved to `{}`): {err}", full.display());
            return fail(args.path.span(), message, &opts, &[]);
        }
    };
    // From here on the file exists: the expansion depends on it, whatever the outcome.
    opts.include_path = Some(full.to_string_lossy().into_owned());
    let (source, compiled) = faac_dsl::compile_bytes(&rel, &bytes);
    match compiled.program {
        Some(program) => codegen::generate(&program, &opts),
        None => {
            let errors: Vec<_> = compiled
                .diagnostics
                .iter()
                .filter(|d| matches!(d.severity, faac_dsl::diag::Severity::Error))
                .cloned()
                .collect();
            let head = match errors.first() {
                Some(first) => {
                    let (line, col) = first.line_col(&source);
                    let more = match errors.len() {
                        1 => String::new(),
                        n => format!(" (and {} more error{})", n - 1, if n == 2 { "" } else { "s" }),
                    };
                    format!("{rel}:{line}:{col}: {}{more}", first.message)
                }
                None => format!("{rel}: the file did not compile"),
            };
            let rendered = faac_dsl::diag::render(&rel, &source, &errors);
            let message = format!("include_fz!: {head}\n\n{rendered}");
            fail(args.path.span(), message, &opts, &scan_maps(&source))
        }
    }
}

/// Best-effort list of the maps declared in a source that did not compile, `map NAME(A, B)`, so
/// that the stub defines the functions the rest of the crate calls.
fn scan_maps(source: &str) -> Vec<(String, [String; 2])> {
    let ident = |s: &str| {
        let s = s.trim();
        (!s.is_empty()
            && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            && !s.starts_with(|c: char| c.is_ascii_digit()))
        .then(|| s.to_string())
    };
    source
        .split(['\n', '\r'])
        .filter_map(|line| {
            let rest = line.trim_start().strip_prefix("map ")?;
            let (name, rest) = rest.split_once('(')?;
            let (params, _) = rest.split_once(')')?;
            let (a, b) = params.split_once(',')?;
            Some((ident(name)?, [ident(a)?, ident(b)?]))
        })
        .collect()
}
