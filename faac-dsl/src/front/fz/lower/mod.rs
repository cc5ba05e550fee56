//! Lowering: [`ast::File`] to [`ir::Program`], with every check of the language.
//!
//! Every check runs and every finding is collected; a program is produced only when no error
//! was found. Checks that depend on a part that failed are skipped, so one fault gives one
//! error, not a cascade.
//!
//! Semantics decided here:
//! - Declaration order does not matter (a map may derive from one declared later, a variant
//!   from a later parent); the scale is read first.
//! - A derived map copies its base (signature, table, settings) and replaces the cells its
//!   `rule` lines name and the settings it writes.
//! - A variant starts from its parent's resolved state (a root variant: no blocks, every map
//!   slot and mechanism off, nothing fixed) and applies its statements: `use` replaces the list
//!   of blocks; a slot, switch, `fixed NAME` or `set NAME` replaces the inherited one.
//! - A schema parameter comes from a `set` (the nearest in the chain), else from exactly one of
//!   the used blocks; defined in two used blocks is an error.
//! - Cross checks run on the flattened values; `fixed` values replace adaptation and are not
//!   checked against the adaptive ranges.
//!
//! The passes, in the order [`lower`] runs them, each in its own file: `names` (the scale, and
//! the lookups of terms and variables), `variables`, `maps` (with `settings` and `tables`; the
//! derivation graph in `derive`), the post-map checks in `checks`, `params` (with the open choices
//! in `choices`), `variants` (whose cross checks are in `checks`, and at the ends of the choices
//! in `choices`). Every finding is a value of `error::LowerError`, worded
//! into a [`Diagnostic`] in `error` alone.

mod checks;
mod choices;
mod derive;
mod error;
mod faac;
mod general;
mod maps;
mod names;
mod params;
mod rust_names;
mod settings;
mod sizes;
mod tables;
mod terms;
#[cfg(test)]
mod tests;
mod variables;
mod variants;

use crate::diag::Diagnostic;
use crate::front::fz::ast::{self, Ident, Span};
use crate::ir::{self, MapId, ParamValue, TermId};

use crate::front::fz::units::{self, SiUnit};
use crate::ir::schema::Dim;
use faac::{FaacMap, FaacVar};

use error::{Duplicated, LowerError, NameKind, ValueError};

pub use terms::RESERVED_TERM_NAMES;

/// Longest chain of derived maps or variants (`a : b : c ...`) followed; longer chains are
/// reported, which also bounds the recursion of their resolution.
pub const MAX_DERIVATION_DEPTH: usize = 64;

/// Most known names a hint lists (every schema parameter fits).
pub const MAX_LISTED: usize = 32;

/// Lowers a parsed file; returns the program (if no error) and every diagnostic.
pub fn lower(file: &ast::File) -> (Option<ir::Program>, Vec<Diagnostic>) {
    if let Err(d) = sizes::check(file) {
        return (None, vec![*d]);
    }
    let mut lw = Lowerer::default();
    lw.scale(file);
    lw.variables(file);
    lw.maps(file);
    lw.post_map_checks();
    lw.general_maps(file);
    lw.params(file);
    lw.variants(file);
    lw.diags.extend(rust_names::check(file));
    let diags = dedupe(std::mem::take(&mut lw.diags));
    let failed = diags.iter().any(Diagnostic::is_error);
    let program = if failed { None } else { Some(lw.program()) };
    (program, diags)
}

impl Lowerer {
    /// The program of a lowering without errors: every declared variable, and one system per
    /// map in declaration order (a FAAC-form map's from its table, a general map's as lowered).
    fn program(self) -> ir::Program {
        let faac_vars: Vec<FaacVar> = self.vars.iter().map(|v| v.var.clone()).collect();
        let maps = self
            .maps
            .into_iter()
            .filter_map(|m| match (m.lowered, m.system) {
                (Some(faac), _) => Some(faac.system(&faac_vars, &self.scale)),
                (None, system) => system,
            })
            .collect();
        ir::Program {
            variables: self
                .vars
                .into_iter()
                .map(|v| {
                    let mut declared = v.var.declared(&self.scale);
                    if v.general {
                        declared.terms = v.fterms;
                    }
                    declared
                })
                .collect(),
            scale: self.scale,
            maps,
            choices: self.blocks.iter().flat_map(|b| b.choices.iter().map(|c| c.choice.clone())).collect(),
            param_blocks: self.blocks.into_iter().map(|b| b.block).collect(),
            variants: self.variants.into_iter().filter_map(|v| v.lowered).collect(),
        }
    }
}

/// Drops repeated diagnostics (same code, span and message), e.g. a cross check failing in
/// several variants that use the same blocks.
fn dedupe(diags: Vec<Diagnostic>) -> Vec<Diagnostic> {
    let mut seen = std::collections::HashSet::new();
    diags.into_iter().filter(|d| seen.insert((d.code, d.span.clone(), d.message.clone()))).collect()
}

/// The first [`MAX_LISTED`] + 1 of `names`: what a hint about an unknown name can list.
fn listing(names: impl IntoIterator<Item = String>) -> Vec<String> {
    names.into_iter().take(MAX_LISTED + 1).collect()
}

/// A variable with what lowering knows about it.
struct VarInfo {
    var: FaacVar,
    /// Dimension of the unit; `None` if the unit was invalid (dimension checks are skipped).
    dim: Option<Dim>,
    /// SI factor of the unit (to print points in the author's unit).
    factor: f64,
    /// False if the universe or the terms are broken (checks on maps reading it are skipped).
    ok: bool,
    /// Terms whose support misses the universe, with the span of their definition.
    outside_terms: Vec<(TermId, Span)>,
    name_span: Span,
    /// True for a general variable (terms of its own; not in `Program.variables`).
    general: bool,
    /// The terms in the general view (a FAAC-form variable's scale triangles), empty if the
    /// terms are broken.
    fterms: Vec<crate::ir::Term>,
    /// The `function` terms among `fterms`: their index, where their formula's text starts and
    /// the text as written (its names are resolved against each map's variables).
    formulas: Vec<(usize, usize, String)>,
}

/// A map during lowering.
struct MapInfo {
    name: Ident,
    /// The fully built map, once every check on it passed.
    lowered: Option<FaacMap>,
    /// Where each rule (signature order) is written.
    cell_spans: Vec<Option<Span>>,
    /// Span of the `outside` setting, if written.
    outside_span: Option<Span>,
    /// Why the map is a general map (not FAAC-form), if it is one; it is then lowered by
    /// `general` into `system` only.
    general: Option<String>,
    /// The general map's system, once every check on it passed.
    system: Option<crate::ir::System>,
}

/// A parameter block during lowering.
struct BlockInfo {
    block: ir::ParamBlock,
    /// Entry spans, parallel to `block.entries`.
    spans: Vec<Span>,
    /// Names of entries that failed their checks (already reported).
    failed: Vec<String>,
    /// The entries' open choices that passed their own checks, in entry order.
    choices: Vec<choices::BlockChoice>,
}

/// Resolved state of a variant (inheritance applied).
#[derive(Clone, Default)]
struct VState {
    uses: Vec<(usize, Span)>,
    use_span: Option<Span>,
    slots: [Option<MapId>; 3],
    mechanisms: [bool; 4],
    fixed: Vec<(String, f64)>,
    sets: Vec<(String, ParamValue, Span)>,
}

/// A variant during lowering.
struct VariantInfo {
    /// Its resolved state, for the variants derived from it.
    state: Option<VState>,
    /// The lowered variant, once every check on it passed.
    lowered: Option<ir::Variant>,
}

/// The state of lowering: what each pass found, for the passes after it, and every diagnostic.
#[derive(Default)]
struct Lowerer {
    diags: Vec<Diagnostic>,
    scale: Vec<String>,
    /// False if the scale is missing or too small (checks that need the terms are skipped).
    scale_ok: bool,
    vars: Vec<VarInfo>,
    maps: Vec<MapInfo>,
    blocks: Vec<BlockInfo>,
    variants: Vec<VariantInfo>,
    /// The variables, maps and parameter blocks by name.
    var_index: names::NameIndex,
    map_index: names::NameIndex,
    block_index: names::NameIndex,
}

impl Lowerer {
    /// Records a finding.
    fn report(&mut self, e: impl Into<LowerError>) {
        self.diags.push(Diagnostic::from(e.into()));
    }

    /// Records something declared or written twice.
    fn duplicate(&mut self, what: Duplicated, first: &Span, second: &Span) {
        self.report(LowerError::Duplicate { what, first: first.clone(), second: second.clone() });
    }

    /// Records a name that matches none of the `known` names of its kind; at most
    /// [`MAX_LISTED`] + 1 of them are taken (a hint lists [`MAX_LISTED`] and `…`), so that an
    /// unknown name costs the same in a file with 10 declarations as in one with 100 000.
    fn unknown(&mut self, what: NameKind, id: &Ident, known: impl IntoIterator<Item = String>) {
        let known = listing(known);
        self.report(LowerError::Unknown { what, name: id.name.clone(), span: id.span.clone(), known });
    }

    /// A map's `semantics NAME`, reported if unknown.
    fn semantics(&mut self, id: &Ident) -> Option<ir::Semantics> {
        let found = ir::Semantics::named(&id.name);
        if found.is_none() {
            self.unknown(NameKind::Semantics, id, ir::Semantics::NAMED.iter().map(|(n, _)| n.to_string()));
        }
        found
    }

    /// The value of a literal, if finite.
    fn finite(&mut self, n: &ast::Number) -> Option<f64> {
        if n.value.is_finite() {
            Some(n.value)
        } else {
            self.report(ValueError::NonFinite { text: n.text.clone(), span: n.span.clone() });
            None
        }
    }

    /// The SI factor and dimension of a unit (a plain number if none is written).
    fn unit(&mut self, u: Option<&ast::Unit>) -> Option<SiUnit> {
        let Some(u) = u else { return Some(SiUnit::ONE) };
        match units::eval(&u.expr) {
            Ok(si) => Some(si),
            Err(e) => {
                self.report(LowerError::Unit(e));
                None
            }
        }
    }
}

/// The dimensions of the inputs and output a slot takes, and how a diagnostic shows them.
fn slot_signature(slot: ast::Slot) -> ([Dim; 3], &'static str) {
    match slot {
        ast::Slot::Mafm => ([Dim::FORCE, Dim::FORCE_RATE, Dim::MASS], "(force, force rate) -> mass"),
        ast::Slot::Dmrfm => ([Dim::FORCE, Dim::FORCE_RATE, Dim::NONE], "(force, force rate) -> plain number"),
        ast::Slot::Rqsfm => ([Dim::FORCE, Dim::LENGTH, Dim::MASS], "(force, length) -> mass"),
    }
}

/// The keyword of a slot.
fn slot_name(s: ast::Slot) -> &'static str {
    match s {
        ast::Slot::Mafm => "mafm",
        ast::Slot::Dmrfm => "dmrfm",
        ast::Slot::Rqsfm => "rqsfm",
    }
}
