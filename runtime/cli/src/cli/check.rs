//! `faac check`: compile a `.fz` file, print every diagnostic, and summarise a clean file.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use faac_dsl::ir::Program;

/// Arguments of `faac check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `.fz` file to check (default: the shipped rules, as compiled into the binary).
    pub file: Option<PathBuf>,
}

/// Runs `faac check`: diagnostics to stderr, a summary to stdout when there is no error; exit
/// code 1 if any error was found.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let faac_cli::rules::Source { name, text: source, compiled } = match &args.file {
        Some(path) => {
            faac_cli::rules::read(path).with_context(|| format!("cannot read `{}`", path.display()))?
        }
        None => {
            let (name, text) = (super::SHIPPED_RULES_NAME, super::SHIPPED_RULES);
            faac_cli::rules::Source {
                name: name.into(),
                text: text.into(),
                compiled: faac_dsl::compile(name, text),
            }
        }
    };
    if !compiled.diagnostics.is_empty() {
        eprint!("{}", faac_dsl::diag::render(&name, &source, &compiled.diagnostics));
    }
    let errors = compiled.diagnostics.iter().filter(|d| d.is_error()).count();
    let warnings = compiled.diagnostics.len() - errors;
    match &compiled.program {
        Some(program) if errors == 0 => {
            print!("{}", summary(&name, program, warnings));
            Ok(ExitCode::SUCCESS)
        }
        _ => {
            eprintln!("{name}: {errors} error(s), {warnings} warning(s)");
            Ok(ExitCode::from(1))
        }
    }
}

/// The short summary of a clean program: maps and variants.
fn summary(name: &str, p: &Program, warnings: usize) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{name}: ok ({warnings} warning(s)); {} maps, {} variants",
        p.maps.len(),
        p.variants.len()
    );
    for m in &p.maps {
        let defuzz = m.defuzz;
        let rules = m.rules.iter().filter(|r| r.is_some()).count();
        let _ = writeln!(out, "map {}: {defuzz}, {rules} rules", p.signature(m));
    }
    for v in &p.variants {
        let slot = |s: Option<usize>| s.and_then(|m| p.maps.get(m)).map(|m| m.name.as_str());
        let mut parts: Vec<String> =
            [("mafm", slot(v.mafm)), ("dmrfm", slot(v.dmrfm)), ("rqsfm", slot(v.rqsfm))]
                .iter()
                .filter_map(|(k, m)| m.map(|m| if m == *k { m.to_string() } else { format!("{k}={m}") }))
                .collect();
        let mech = v.mechanisms;
        for (on, what) in [
            (mech.tank, "tank"),
            (mech.recovery, "recovery"),
            (mech.stiffness_adaptation, "stiffness_adaptation"),
        ] {
            if on {
                parts.push(what.to_string());
            }
        }
        for (k, x) in &v.fixed {
            parts.push(format!("fixed {k}={x}"));
        }
        let active = if parts.is_empty() { "nothing adaptive".to_string() } else { parts.join(", ") };
        let _ = writeln!(out, "variant {}: {active}", v.name);
    }
    out
}
