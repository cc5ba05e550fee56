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

use std::collections::HashMap;

use crate::ast::{self, Cell, Ident, MapHead, MapItem, ParamLit, Span, TermsDecl, VariantStmt};
use crate::diag::Diagnostic;
use crate::ir::{self, Defuzz, MapId, Op, OutOfRange, ParamValue, Role, TermId, Triangle, VarId};
use crate::schema::{self, Dim, Domain, Kind};
use crate::units::{self, SiUnit};

/// Longest chain of derived maps or variants (`a : b : c ...`) followed; longer chains are
/// reported, which also bounds the recursion of their resolution.
pub const MAX_DERIVATION_DEPTH: usize = 64;

/// Largest sample count accepted for `centroid samples N` / `centroid midpoint N`.
pub const MAX_SAMPLES: f64 = 1_000_000.0;

/// Lowers a parsed file; returns the program (if no error) and every diagnostic.
pub fn lower(file: &ast::File) -> (Option<ir::Program>, Vec<Diagnostic>) {
    let mut lw = Lowerer::default();
    lw.scale(file);
    lw.variables(file);
    lw.maps(file);
    lw.post_map_checks();
    lw.params(file);
    lw.variants(file);
    let diags = dedupe(lw.diags);
    let failed = diags.iter().any(Diagnostic::is_error);
    let program = if failed {
        None
    } else {
        Some(ir::Program {
            scale: lw.scale,
            variables: lw.vars.into_iter().map(|v| v.var).collect(),
            maps: lw.maps.into_iter().filter_map(|m| m.lowered).collect(),
            param_blocks: lw.blocks.into_iter().map(|b| b.block).collect(),
            variants: lw.variants.into_iter().filter_map(|v| v.lowered).collect(),
        })
    };
    (program, diags)
}

/// Drops repeated diagnostics (same code, span and message), e.g. a cross check failing in
/// several variants that use the same blocks.
fn dedupe(diags: Vec<Diagnostic>) -> Vec<Diagnostic> {
    let mut seen = std::collections::HashSet::new();
    diags.into_iter().filter(|d| seen.insert((d.code, d.span.clone(), d.message.clone()))).collect()
}

/// A variable with what lowering knows about it.
struct VarInfo {
    var: ir::Variable,
    /// Dimension of the unit; `None` if the unit was invalid (dimension checks are skipped).
    dim: Option<Dim>,
    /// SI factor of the unit (to print points in the author's unit).
    factor: f64,
    /// False if the universe or the terms are broken (checks on maps reading it are skipped).
    ok: bool,
    /// Terms whose support misses the universe, with the span of their definition.
    outside_terms: Vec<(TermId, Span)>,
    name_span: Span,
}

/// A map during lowering.
struct MapInfo {
    name: Ident,
    /// The fully built map, once every check on it passed.
    lowered: Option<ir::Map>,
    /// Where each rule (signature order) is written.
    cell_spans: Vec<Option<Span>>,
    /// Span of the `outside` setting, if written.
    outside_span: Option<Span>,
}

struct BlockInfo {
    block: ir::ParamBlock,
    /// Entry spans, parallel to `block.entries`.
    spans: Vec<Span>,
    name_span: Span,
    /// Names of entries that failed their checks (already reported).
    failed: Vec<String>,
}

/// Resolved state of a variant (inheritance applied).
#[derive(Clone, Default)]
struct VState {
    uses: Vec<(usize, Span)>,
    use_span: Option<Span>,
    slots: [Option<MapId>; 3],
    mechanisms: [bool; 3],
    fixed: Vec<(String, f64)>,
    sets: Vec<(String, ParamValue, Span)>,
}

struct VariantInfo {
    state: Option<VState>,
    lowered: Option<ir::Variant>,
}

#[derive(Default)]
struct Lowerer {
    diags: Vec<Diagnostic>,
    scale: Vec<String>,
    scale_ok: bool,
    vars: Vec<VarInfo>,
    maps: Vec<MapInfo>,
    blocks: Vec<BlockInfo>,
    variants: Vec<VariantInfo>,
}

fn fmt_num(x: f64) -> String {
    format!("{x}")
}

/// A hint listing the declared names of a kind (`map`, `variant`, ...).
fn near_names<'a>(kind: &str, candidates: impl Iterator<Item = &'a str>) -> String {
    let all: Vec<&str> = candidates.collect();
    if all.is_empty() {
        format!("no {kind} is declared")
    } else {
        format!("declared {kind}s: {}", all.join(", "))
    }
}

impl Lowerer {
    fn err(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    // -----------------------------------------------------------------------------------------
    // Scale.

    fn scale(&mut self, file: &ast::File) {
        let mut first: Option<&ast::ScaleDecl> = None;
        for item in &file.items {
            if let ast::Item::Scale(s) = item {
                if let Some(f) = first {
                    let d = Diagnostic::error(
                        "duplicate-scale",
                        "the scale is declared twice",
                        s.span.clone(),
                        "second scale",
                    )
                    .with_secondary(f.span.clone(), "first declared here")
                    .with_hint("declare the linguistic scale once, before the variables");
                    self.err(d);
                    continue;
                }
                first = Some(s);
                let mut names: Vec<&Ident> = Vec::new();
                for t in &s.terms {
                    if let Some(prev) = names.iter().find(|p| p.name == t.name) {
                        let d = Diagnostic::error(
                            "duplicate-term",
                            format!("term `{}` appears twice in the scale", t.name),
                            t.span.clone(),
                            "duplicate term",
                        )
                        .with_secondary(prev.span.clone(), "first here")
                        .with_hint("each linguistic term is listed once");
                        self.err(d);
                    } else {
                        names.push(t);
                    }
                }
                self.scale = names.iter().map(|t| t.name.clone()).collect();
                if self.scale.len() < 2 {
                    let d = Diagnostic::error(
                        "scale-too-small",
                        "the scale needs at least two terms",
                        s.span.clone(),
                        "too few terms",
                    )
                    .with_hint("for example `scale NB NS ZE PS PB`");
                    self.err(d);
                } else {
                    self.scale_ok = true;
                }
            }
        }
        if first.is_none() {
            let d = Diagnostic::error(
                "missing-scale",
                "the file declares no scale",
                0..0,
                "no `scale` declaration",
            )
            .with_hint("add `scale NB NS ZE PS PB` before the variables");
            self.err(d);
        }
    }

    /// Reports a derivation from an unknown declaration (`map b : nope`, `variant b : nope`).
    fn unknown_base<'n>(
        &mut self,
        code: &'static str,
        kind: &str,
        base: &Ident,
        known: impl Iterator<Item = &'n str>,
    ) {
        let hint = near_names(kind, known);
        let d = Diagnostic::error(
            code,
            format!("unknown {kind} `{}`", base.name),
            base.span.clone(),
            format!("no such {kind}"),
        )
        .with_hint(hint);
        self.err(d);
    }

    /// Reports a derivation cycle: the declarations on `stack` from index `j` on, closed by the
    /// reference `closing` back to `j`.
    fn derive_cycle(
        &mut self,
        kinds: &str,
        stack: &[usize],
        j: usize,
        name_of: impl Fn(usize) -> Option<String>,
        closing: &Ident,
        hint: &str,
    ) {
        let start = stack.iter().position(|&k| k == j).unwrap_or(0);
        let mut names: Vec<String> =
            stack.get(start..).unwrap_or(&[]).iter().filter_map(|&k| name_of(k)).collect();
        names.push(closing.name.clone());
        let d = Diagnostic::error(
            "derive-cycle",
            format!("{kinds} derive from each other in a cycle: {}", names.join(" -> ")),
            closing.span.clone(),
            "closes the cycle",
        )
        .with_hint(hint);
        self.err(d);
    }

    /// Reports a derivation chain longer than [`MAX_DERIVATION_DEPTH`].
    /// One node of a derivation graph (a map derived from a map, a variant from a variant),
    /// resolved depth first: a node already done returns its result, a node on the stack is a
    /// cycle (reported by [`Self::find_base`]), a chain deeper than the limit is an error;
    /// otherwise `body` resolves the node (recursing into its base) with the node on the stack.
    fn resolve_node(
        &mut self,
        i: usize,
        name: &Ident,
        kind: &Derivation,
        state: &mut [Visit],
        stack: &mut Vec<usize>,
        body: impl FnOnce(&mut Self, &mut [Visit], &mut Vec<usize>) -> bool,
    ) -> bool {
        match state.get(i) {
            Some(Visit::Done(ok)) => return *ok,
            Some(Visit::Active) => return false,
            _ => {}
        }
        if self.too_deep(stack.len(), name, kind.kind) {
            state[i] = Visit::Done(false);
            return false;
        }
        state[i] = Visit::Active;
        stack.push(i);
        let ok = body(self, state, stack);
        stack.pop();
        state[i] = Visit::Done(ok);
        ok
    }

    /// The base `base` of a derived node, found at `found` among `count` declarations named by
    /// `name_of`: reports an unknown base or a cycle (the base is on the stack) and returns `None`
    /// then, else the base's index.
    #[allow(clippy::too_many_arguments, reason = "one call per derivation kind, all by name")]
    fn find_base(
        &mut self,
        kind: &Derivation,
        base: &Ident,
        found: Option<usize>,
        state: &[Visit],
        stack: &[usize],
        count: usize,
        name_of: impl Fn(usize) -> Option<String>,
    ) -> Option<usize> {
        match found {
            None => {
                let known: Vec<String> = (0..count).filter_map(&name_of).collect();
                self.unknown_base(kind.unknown_code, kind.kind, base, known.iter().map(String::as_str));
                None
            }
            Some(j) if state.get(j) == Some(&Visit::Active) => {
                self.derive_cycle(kind.plural, stack, j, name_of, base, kind.cycle_hint);
                None
            }
            Some(j) => Some(j),
        }
    }

    fn too_deep(&mut self, depth: usize, name: &Ident, kind: &str) -> bool {
        if depth < MAX_DERIVATION_DEPTH {
            return false;
        }
        let d = Diagnostic::error(
            "derive-too-deep",
            format!("{kind} `{}` is derived through more than {MAX_DERIVATION_DEPTH} levels", name.name),
            name.span.clone(),
            "too deep",
        )
        .with_hint(format!("derive this {kind} from one nearer the root of the chain"));
        self.err(d);
        true
    }

    fn term(&mut self, id: &Ident) -> Option<TermId> {
        let found = self.scale.iter().position(|t| *t == id.name);
        if found.is_none() && self.scale_ok {
            let hint = format!("terms are those of the scale: {}", self.scale.join(" "));
            let d = Diagnostic::error(
                "unknown-term",
                format!("unknown term `{}`", id.name),
                id.span.clone(),
                "not a term of the scale",
            )
            .with_hint(hint);
            self.err(d);
        }
        found
    }

    fn finite(&mut self, n: &ast::Number) -> Option<f64> {
        if n.value.is_finite() {
            Some(n.value)
        } else {
            let d = Diagnostic::error(
                "non-finite-number",
                format!("`{}` is not a finite number", n.text),
                n.span.clone(),
                "not finite",
            )
            .with_hint(
                "write a finite decimal number such as `2.5` or `1e-6` (magnitude below about 1.8e308)",
            );
            self.err(d);
            None
        }
    }

    fn unit(&mut self, u: Option<&ast::Unit>) -> Option<SiUnit> {
        let Some(u) = u else { return Some(SiUnit::ONE) };
        match units::eval(&u.expr) {
            Ok(si) => Some(si),
            Err(e) => {
                let (code, hint) = match &e {
                    units::UnitError::Unknown(..) => (
                        "unknown-unit",
                        format!(
                            "known units: {} (combine with `*`, `·`, `/`, `^`)",
                            units::UNITS.iter().map(|u| u.0).collect::<Vec<_>>().join(", ")
                        ),
                    ),
                    units::UnitError::Overflow(_) => ("unit-overflow", "use a smaller power".to_string()),
                };
                let d = Diagnostic::error(code, e.to_string(), e.span(), "in this unit").with_hint(hint);
                self.err(d);
                None
            }
        }
    }

    // -----------------------------------------------------------------------------------------
    // Variables.

    fn variables(&mut self, file: &ast::File) {
        for item in &file.items {
            let ast::Item::Var(v) = item else { continue };
            if let Some(prev) = self.vars.iter().find(|p| p.var.name == v.name.name) {
                let d = Diagnostic::error(
                    "duplicate-variable",
                    format!("variable `{}` is declared twice", v.name.name),
                    v.name.span.clone(),
                    "second declaration",
                )
                .with_secondary(prev.name_span.clone(), "first declared here")
                .with_hint("rename one of them");
                self.err(d);
                continue;
            }
            let info = self.variable(v);
            self.vars.push(info);
        }
    }

    fn variable(&mut self, v: &ast::VarDecl) -> VarInfo {
        let role = match v.role {
            ast::RoleAst::Input => Role::Input,
            ast::RoleAst::Output => Role::Output,
        };
        let si = self.unit(v.universe.unit.as_ref());
        let lo = self.finite(&v.universe.lo);
        let hi = self.finite(&v.universe.hi);
        let factor = si.map_or(1.0, |u| u.factor);
        let mut ok = si.is_some() && lo.is_some() && hi.is_some();
        let (lo, hi) = (lo.unwrap_or(0.0) * factor, hi.unwrap_or(1.0) * factor);
        if ok && (lo >= hi || !lo.is_finite() || !hi.is_finite()) {
            let (code, msg) = if lo == hi {
                ("empty-universe", format!("the universe of `{}` is empty", v.name.name))
            } else if lo > hi {
                ("inverted-universe", format!("the universe of `{}` is inverted", v.name.name))
            } else {
                ("non-finite-number", format!("the universe of `{}` overflows in SI units", v.name.name))
            };
            let d = Diagnostic::error(code, msg, v.universe.span.clone(), "needs lo < hi")
                .with_hint("write the universe as `[lo, hi]` with lo < hi");
            self.err(d);
            ok = false;
        }
        let n = self.scale.len();
        let mut terms = Vec::new();
        let mut outside_terms = Vec::new();
        let mut uniform = false;
        match &v.terms {
            TermsDecl::Uniform(_) => {
                uniform = true;
                if ok && self.scale_ok {
                    terms = uniform_partition(lo, hi, n);
                    if terms.iter().any(|t| !(t.a < t.b && t.b < t.c && t.a.is_finite() && t.c.is_finite())) {
                        let d = Diagnostic::error(
                            "non-finite-number",
                            format!("the uniform terms of `{}` overflow", v.name.name),
                            v.universe.span.clone(),
                            "too large",
                        )
                        .with_hint("use a smaller universe");
                        self.err(d);
                        ok = false;
                    }
                }
            }
            TermsDecl::Explicit(defs, braces) => {
                let mut slots: Vec<Option<(Triangle, Span)>> = vec![None; n];
                for def in defs {
                    let id = self.term(&def.name);
                    let vals: Vec<Option<f64>> = def.abc.iter().map(|x| self.finite(x)).collect();
                    let Some(id) = id else {
                        ok = false;
                        continue;
                    };
                    if let Some(Some((_, prev))) = slots.get(id) {
                        let d = Diagnostic::error(
                            "duplicate-term",
                            format!("term `{}` of `{}` is defined twice", def.name.name, v.name.name),
                            def.span.clone(),
                            "second definition",
                        )
                        .with_secondary(prev.clone(), "first definition")
                        .with_hint("define each term once");
                        self.err(d);
                        ok = false;
                        continue;
                    }
                    let (Some(a), Some(b), Some(c)) = (vals[0], vals[1], vals[2]) else {
                        ok = false;
                        continue;
                    };
                    if !(a < b && b < c) {
                        let d = Diagnostic::error(
                            "triangle-order",
                            format!("triangle of `{}` needs a < b < c, found ({a}, {b}, {c})", def.name.name),
                            def.span.clone(),
                            "vertices out of order",
                        )
                        .with_hint("write the left foot, the peak and the right foot in increasing order");
                        self.err(d);
                        ok = false;
                        continue;
                    }
                    let t = Triangle { a: a * factor, b: b * factor, c: c * factor };
                    if let Some(slot) = slots.get_mut(id) {
                        *slot = Some((t, def.span.clone()));
                    }
                }
                if self.scale_ok {
                    let missing: Vec<String> = slots
                        .iter()
                        .zip(&self.scale)
                        .filter(|(s, _)| s.is_none())
                        .map(|(_, t)| t.clone())
                        .collect();
                    if !missing.is_empty() && ok {
                        let d = Diagnostic::error(
                            "missing-term",
                            format!("`{}` defines no triangle for {}", v.name.name, missing.join(", ")),
                            braces.clone(),
                            "incomplete term list",
                        )
                        .with_hint("define one triangle per scale term, or write `uniform`");
                        self.err(d);
                        ok = false;
                    }
                }
                if ok {
                    for (id, slot) in slots.into_iter().enumerate() {
                        if let Some((t, span)) = slot {
                            if t.c <= lo || t.a >= hi {
                                outside_terms.push((id, span));
                            }
                            terms.push(t);
                        }
                    }
                }
            }
        }
        VarInfo {
            var: ir::Variable {
                name: v.name.name.clone(),
                role,
                lo,
                hi,
                unit: v.universe.unit.as_ref().map(|u| u.text.clone()),
                terms,
                uniform,
            },
            dim: si.map(|u| u.dim),
            factor,
            ok: ok && self.scale_ok,
            outside_terms,
            name_span: v.name.span.clone(),
        }
    }

    fn var_lookup(&mut self, id: &Ident, role: Role) -> Option<VarId> {
        let Some(i) = self.vars.iter().position(|v| v.var.name == id.name) else {
            let hint = near_names(
                if role == Role::Input { "input" } else { "output" },
                self.vars.iter().filter(|v| v.var.role == role).map(|v| v.var.name.as_str()),
            );
            let d = Diagnostic::error(
                "unknown-variable",
                format!("unknown variable `{}`", id.name),
                id.span.clone(),
                "not declared",
            )
            .with_hint(format!(
                "declare it with `{} {} in [lo, hi] uniform`; {hint}",
                if role == Role::Input { "input" } else { "output" },
                id.name
            ));
            self.err(d);
            return None;
        };
        let v = &self.vars[i];
        if v.var.role != role {
            let (code, want) = if role == Role::Input {
                ("not-an-input", "an input")
            } else {
                ("not-an-output", "an output")
            };
            let d = Diagnostic::error(
                code,
                format!("`{}` is not {want} variable", id.name),
                id.span.clone(),
                format!("must be {want}"),
            )
            .with_secondary(v.name_span.clone(), "declared here")
            .with_hint("map inputs are `input` variables and the map's result is an `output` variable");
            self.err(d);
            return None;
        }
        Some(i)
    }

    // -----------------------------------------------------------------------------------------
    // Maps.

    fn maps(&mut self, file: &ast::File) {
        let decls: Vec<&ast::MapDecl> = file
            .items
            .iter()
            .filter_map(|i| match i {
                ast::Item::Map(m) => Some(m),
                _ => None,
            })
            .collect();
        // Names first, so that derived maps may name a base declared later.
        let mut index: HashMap<String, usize> = HashMap::new();
        let mut kept: Vec<&ast::MapDecl> = Vec::new();
        for m in decls {
            if let Some(&j) = index.get(&m.name.name) {
                let prev = kept[j].name.span.clone();
                let d = Diagnostic::error(
                    "duplicate-map",
                    format!("map `{}` is declared twice", m.name.name),
                    m.name.span.clone(),
                    "second declaration",
                )
                .with_secondary(prev, "first declared here")
                .with_hint("rename one of them");
                self.err(d);
                continue;
            }
            index.insert(m.name.name.clone(), kept.len());
            kept.push(m);
        }
        self.maps = kept
            .iter()
            .map(|m| MapInfo {
                name: m.name.clone(),
                lowered: None,
                cell_spans: Vec::new(),
                outside_span: None,
            })
            .collect();
        let mut state = vec![Visit::Todo; kept.len()];
        for i in 0..kept.len() {
            self.resolve_map(i, &kept, &index, &mut state, &mut Vec::new());
        }
    }

    fn resolve_map(
        &mut self,
        i: usize,
        decls: &[&ast::MapDecl],
        index: &HashMap<String, usize>,
        state: &mut [Visit],
        stack: &mut Vec<usize>,
    ) -> bool {
        let Some(decl) = decls.get(i).copied() else { return false };
        self.resolve_node(i, &decl.name, &MAP_DERIVATION, state, stack, |this, state, stack| {
            match &decl.head {
                MapHead::Sig { inputs, output } => this.base_map(i, decl, inputs, output),
                MapHead::Base(base) => {
                    let name_of = |k: usize| decls.get(k).map(|m| m.name.name.clone());
                    let found = index.get(&base.name).copied();
                    match this.find_base(&MAP_DERIVATION, base, found, state, stack, decls.len(), name_of) {
                        Some(j) => {
                            this.resolve_map(j, decls, index, state, stack) && this.derived_map(i, j, decl)
                        }
                        None => false,
                    }
                }
            }
        })
    }

    fn base_map(&mut self, i: usize, decl: &ast::MapDecl, inputs: &[Ident; 2], output: &Ident) -> bool {
        let in0 = self.var_lookup(&inputs[0], Role::Input);
        let in1 = self.var_lookup(&inputs[1], Role::Input);
        let out = self.var_lookup(output, Role::Output);
        let mut ok = in0.is_some() && in1.is_some() && out.is_some();
        if in0.is_some() && in0 == in1 {
            let d = Diagnostic::error(
                "same-input-twice",
                format!("map `{}` reads `{}` twice", decl.name.name, inputs[0].name),
                inputs[1].span.clone(),
                "same input again",
            )
            .with_hint("a map has two distinct inputs");
            self.err(d);
            ok = false;
        }
        let n = self.scale.len();
        let mut map = ir::Map {
            name: decl.name.name.clone(),
            inputs: [in0.unwrap_or(0), in1.unwrap_or(0)],
            output: out.unwrap_or(0),
            rules: vec![None; n * n],
            rows_input: 0,
            ops: ir::Operators { and: Op::Min, implication: Op::Min, aggregation: Op::Max },
            defuzz: Defuzz::Exact,
            out_of_range: OutOfRange::Clamp,
            default: None,
            base: None,
        };
        let mut spans = vec![None; n * n];
        let settings_ok = self.settings(&mut map, decl, out, false, i);
        let tables: Vec<&ast::RuleTable> = decl
            .items
            .iter()
            .filter_map(|it| if let MapItem::Rules(t) = it { Some(t) } else { None })
            .collect();
        match tables.as_slice() {
            [] => {
                let d = Diagnostic::error(
                    "missing-rules",
                    format!("map `{}` has no rule table", decl.name.name),
                    decl.name.span.clone(),
                    "no `rules` table",
                )
                .with_hint("add `rules ROWS \\ COLUMNS { ... }` with one row per term");
                self.err(d);
                ok = false;
            }
            [t, rest @ ..] => {
                for extra in rest {
                    let d = Diagnostic::error(
                        "duplicate-setting",
                        format!("map `{}` has two rule tables", decl.name.name),
                        extra.span.clone(),
                        "second table",
                    )
                    .with_secondary(t.span.clone(), "first table")
                    .with_hint("merge them into one table");
                    self.err(d);
                    ok = false;
                }
                let sig_ok = ok;
                let vars_ok = ok
                    && self.vars.get(map.inputs[0]).is_some_and(|v| v.ok)
                    && self.vars.get(map.inputs[1]).is_some_and(|v| v.ok);
                ok &= self.table(&mut map, &mut spans, t, inputs, sig_ok, vars_ok);
            }
        }
        if let Some(info) = self.maps.get_mut(i) {
            info.cell_spans = spans;
        }
        let vars_ok = [map.inputs[0], map.inputs[1], map.output]
            .iter()
            .all(|&v| self.vars.get(v).is_some_and(|x| x.ok));
        let ok = ok && settings_ok && self.scale_ok && vars_ok;
        if ok {
            self.maps[i].lowered = Some(map);
        }
        ok
    }

    fn derived_map(&mut self, i: usize, base: usize, decl: &ast::MapDecl) -> bool {
        let Some(mut map) = self.maps.get(base).and_then(|m| m.lowered.clone()) else { return false };
        let mut spans = self.maps.get(base).map(|m| m.cell_spans.clone()).unwrap_or_default();
        map.name = decl.name.name.clone();
        map.base = self.maps.get(base).map(|m| m.name.name.clone());
        let out = Some(map.output);
        let mut ok = self.settings(&mut map, decl, out, true, i);
        let n = self.scale.len();
        let mut seen: Vec<(usize, Span)> = Vec::new();
        for item in &decl.items {
            match item {
                MapItem::Rules(t) => {
                    let d = Diagnostic::error("rules-in-derived-map", format!("derived map `{}` cannot have a rule table", decl.name.name), t.span.clone(), "table in a derived map")
                        .with_hint("change single cells with `rule VAR is TERM and VAR is TERM -> TERM`, or declare a signature to write a new table");
                    self.err(d);
                    ok = false;
                }
                MapItem::Rule(r) => {
                    let mut pos: [Option<(usize, TermId)>; 2] = [None, None];
                    for (k, (var, term)) in r.ante.iter().enumerate() {
                        let which = map
                            .inputs
                            .iter()
                            .position(|&v| self.vars.get(v).is_some_and(|x| x.var.name == var.name));
                        let t = self.term(term);
                        match which {
                            None => {
                                let names: Vec<String> = map
                                    .inputs
                                    .iter()
                                    .filter_map(|&v| self.vars.get(v).map(|x| x.var.name.clone()))
                                    .collect();
                                let d = Diagnostic::error(
                                    "rule-variable-not-input",
                                    format!("`{}` is not an input of map `{}`", var.name, decl.name.name),
                                    var.span.clone(),
                                    "not an input of this map",
                                )
                                .with_hint(format!("the inputs are {}", names.join(" and ")));
                                self.err(d);
                                ok = false;
                            }
                            Some(w) => {
                                if k == 1 && pos[0].is_some_and(|(p, _)| p == w) {
                                    let d = Diagnostic::error(
                                        "same-input-twice",
                                        format!("the rule names `{}` twice", var.name),
                                        var.span.clone(),
                                        "same input again",
                                    )
                                    .with_hint("name each of the map's two inputs once");
                                    self.err(d);
                                    ok = false;
                                } else if let Some(t) = t {
                                    pos[k] = Some((w, t));
                                }
                            }
                        }
                        if t.is_none() {
                            ok = false;
                        }
                    }
                    let consequent = match &r.out {
                        Cell::Term(id) => match self.term(id) {
                            Some(t) => Some(Some(t)),
                            None => {
                                ok = false;
                                None
                            }
                        },
                        Cell::Empty(_) => Some(None),
                    };
                    if let ([Some((w0, t0)), Some((_, t1))], Some(c)) = (pos, consequent) {
                        let (i0, i1) = if w0 == 0 { (t0, t1) } else { (t1, t0) };
                        let idx = i0 * n + i1;
                        if let Some((_, prev)) = seen.iter().find(|(s, _)| *s == idx) {
                            let d = Diagnostic::error(
                                "duplicate-rule",
                                "this rule is overridden twice",
                                r.span.clone(),
                                "second override",
                            )
                            .with_secondary(prev.clone(), "first override")
                            .with_hint("keep one of the two");
                            self.err(d);
                            ok = false;
                            continue;
                        }
                        seen.push((idx, r.span.clone()));
                        if let Some(slot) = map.rules.get_mut(idx) {
                            *slot = c;
                        }
                        if let Some(slot) = spans.get_mut(idx) {
                            *slot = Some(r.span.clone());
                        }
                    }
                }
                _ => {}
            }
        }
        if let Some(info) = self.maps.get_mut(i) {
            info.cell_spans = spans;
        }
        if ok {
            self.maps[i].lowered = Some(map);
        }
        ok
    }

    /// Applies the settings of a map body; checks duplicates and values.
    fn settings(
        &mut self,
        map: &mut ir::Map,
        decl: &ast::MapDecl,
        out: Option<VarId>,
        derived: bool,
        i: usize,
    ) -> bool {
        let mut ok = true;
        let mut seen: Vec<(&'static str, Span)> = Vec::new();
        for item in &decl.items {
            let (key, span): (&'static str, Span) = match item {
                MapItem::Op { kind: ast::OpKind::And, span, .. } => ("and", span.clone()),
                MapItem::Op { kind: ast::OpKind::Implication, span, .. } => ("implication", span.clone()),
                MapItem::Op { kind: ast::OpKind::Aggregation, span, .. } => ("aggregation", span.clone()),
                MapItem::Defuzz(_, span) => ("defuzzify", span.clone()),
                MapItem::Outside(_, span) => ("outside", span.clone()),
                MapItem::Default(_, span) => ("default", span.clone()),
                MapItem::Rule(r) => {
                    if !derived {
                        let d = Diagnostic::error("rule-in-base-map", "a single-rule override in a map with its own table", r.span.clone(), "override outside a derived map")
                            .with_hint("write the consequent in the table, or derive a map with `map NAME : BASE { rule ... }`");
                        self.err(d);
                        ok = false;
                    }
                    continue;
                }
                MapItem::Rules(_) => continue,
            };
            if let Some((_, prev)) = seen.iter().find(|(k, _)| *k == key) {
                let d = Diagnostic::error(
                    "duplicate-setting",
                    format!("`{key}` is set twice in map `{}`", decl.name.name),
                    span.clone(),
                    "second setting",
                )
                .with_secondary(prev.clone(), "first setting")
                .with_hint("keep one of the two");
                self.err(d);
                ok = false;
                continue;
            }
            seen.push((key, span.clone()));
            match item {
                MapItem::Op { kind, value, .. } => {
                    let (want, op) = match kind {
                        ast::OpKind::Aggregation => ("max", Op::Max),
                        _ => ("min", Op::Min),
                    };
                    if value.name != want {
                        let d = Diagnostic::error("unsupported-operator", format!("`{key} {}` is not supported", value.name), value.span.clone(), format!("only `{want}` is supported"))
                            .with_hint(format!("Mamdani inference: `and min`, `implication min`, `aggregation max`; write `{key} {want}`"));
                        self.err(d);
                        ok = false;
                    }
                    match kind {
                        ast::OpKind::And => map.ops.and = op,
                        ast::OpKind::Implication => map.ops.implication = op,
                        ast::OpKind::Aggregation => map.ops.aggregation = op,
                    }
                }
                MapItem::Defuzz(d, _) => match d {
                    ast::DefuzzAst::Exact => map.defuzz = Defuzz::Exact,
                    ast::DefuzzAst::Samples(n) => match self.count(n, 2.0) {
                        Some(n) => map.defuzz = Defuzz::Samples(n),
                        None => ok = false,
                    },
                    ast::DefuzzAst::Midpoint(n) => match self.count(n, 1.0) {
                        Some(n) => map.defuzz = Defuzz::Midpoint(n),
                        None => ok = false,
                    },
                },
                MapItem::Outside(p, span) => {
                    match p.name.as_str() {
                        "clamp" => map.out_of_range = OutOfRange::Clamp,
                        "extend" => map.out_of_range = OutOfRange::Extend,
                        _ => {
                            let d = Diagnostic::error(
                                "unknown-policy",
                                format!("unknown out-of-range policy `{}`", p.name),
                                p.span.clone(),
                                "not a policy",
                            )
                            .with_hint("write `outside clamp` or `outside extend`");
                            self.err(d);
                            ok = false;
                        }
                    }
                    if let Some(info) = self.maps.get_mut(i) {
                        info.outside_span = Some(span.clone());
                    }
                }
                MapItem::Default(q, _) => {
                    let si = self.unit(q.unit.as_ref());
                    let v = self.finite(&q.number);
                    match (si, v) {
                        (Some(si), Some(v)) => {
                            let want = out.and_then(|o| self.vars.get(o)).and_then(|o| o.dim);
                            if let Some(want) = want {
                                if want != si.dim {
                                    let d = Diagnostic::error("unit-mismatch", format!("the default must be {}, found {}", units::dim_name(want), units::dim_name(si.dim)), q.span.clone(), "wrong dimension")
                                        .with_hint("the default is a value of the map's output variable, in a unit of its dimension");
                                    self.err(d);
                                    ok = false;
                                }
                            }
                            map.default = Some(v * si.factor);
                        }
                        _ => ok = false,
                    }
                }
                MapItem::Rule(_) | MapItem::Rules(_) => {}
            }
        }
        ok
    }

    /// A sample count: a whole number in [min, MAX_SAMPLES].
    fn count(&mut self, n: &ast::Number, min: f64) -> Option<u32> {
        let v = n.value;
        if v.is_finite() && v.fract() == 0.0 && v >= min && v <= MAX_SAMPLES {
            // In range and whole, so the conversion is exact.
            Some(v as u32)
        } else {
            let d = Diagnostic::error(
                "bad-sample-count",
                format!("`{}` is not a valid number of points", n.text),
                n.span.clone(),
                format!("needs a whole number in [{min}, {MAX_SAMPLES}]"),
            )
            .with_hint(format!(
                "the sampled centroids need at least {min} point(s), e.g. `centroid samples 101`"
            ));
            self.err(d);
            None
        }
    }

    /// Checks a rule table and fills `map.rules` in signature order.
    fn table(
        &mut self,
        map: &mut ir::Map,
        spans: &mut [Option<Span>],
        t: &ast::RuleTable,
        inputs: &[Ident; 2],
        sig_ok: bool,
        vars_ok: bool,
    ) -> bool {
        let mut ok = sig_ok;
        // Labels.
        let pos = |id: &Ident| inputs.iter().position(|x| x.name == id.name);
        let (rp, cp) = (pos(&t.rows_var), pos(&t.cols_var));
        for (label, p) in [(&t.rows_var, rp), (&t.cols_var, cp)] {
            if p.is_none() && sig_ok {
                let d = Diagnostic::error(
                    "table-label-not-input",
                    format!(
                        "the table is labelled with `{}`, which is not an input of map `{}`",
                        label.name, map.name
                    ),
                    label.span.clone(),
                    "not an input of this map",
                )
                .with_hint(format!(
                    "label rows and columns with the map's inputs, e.g. `rules {} \\ {}`",
                    inputs[1].name, inputs[0].name
                ));
                self.err(d);
                ok = false;
            }
        }
        if rp.is_some() && rp == cp && sig_ok {
            let d = Diagnostic::error(
                "table-same-labels",
                format!("rows and columns are both labelled `{}`", t.rows_var.name),
                t.cols_var.span.clone(),
                "same variable again",
            )
            .with_hint(format!("one axis is `{}`, the other `{}`", inputs[0].name, inputs[1].name));
            self.err(d);
            ok = false;
        }
        map.rows_input = rp.unwrap_or(0);
        if !self.scale_ok {
            return false;
        }
        // Header.
        let header_ok = self.axis(&t.header, t.header_span.clone(), "column");
        let row_labels: Vec<Ident> = t.rows.iter().map(|r| r.label.clone()).collect();
        let rows_span = match (t.rows.first(), t.rows.last()) {
            (Some(f), Some(l)) => f.span.start..l.span.end,
            _ => t.span.clone(),
        };
        let rows_ok = self.axis(&row_labels, rows_span, "row");
        let n = self.scale.len();
        // Cells.
        let mut written: Vec<Vec<Option<(TermId, Span)>>> = Vec::new();
        let mut cells_ok = true;
        for row in &t.rows {
            if row.cells.len() != t.header.len() {
                let d = Diagnostic::error(
                    "table-shape",
                    format!(
                        "row `{}` has {} cell(s), the header has {} column(s)",
                        row.label.name,
                        row.cells.len(),
                        t.header.len()
                    ),
                    row.span.clone(),
                    "wrong number of cells",
                )
                .with_secondary(t.header_span.clone(), "columns")
                .with_hint("write one cell per column: a term, or `-` for no rule");
                self.err(d);
                cells_ok = false;
            }
            let mut cells = Vec::new();
            for c in &row.cells {
                match c {
                    Cell::Term(id) => match self.term(id) {
                        Some(k) => cells.push(Some((k, id.span.clone()))),
                        None => cells_ok = false,
                    },
                    Cell::Empty(_) => cells.push(None),
                }
            }
            written.push(cells);
        }
        if !(ok && header_ok && rows_ok && cells_ok) {
            return false;
        }
        // Header and rows are exactly the scale in order, every row has n cells.
        for (r, row) in written.iter().enumerate() {
            for (c, cell) in row.iter().enumerate() {
                let (i0, i1) = if map.rows_input == 0 { (r, c) } else { (c, r) };
                if let (Some(slot), Some(sp)) = (map.rules.get_mut(i0 * n + i1), spans.get_mut(i0 * n + i1)) {
                    *slot = cell.as_ref().map(|x| x.0);
                    *sp = Some(cell.as_ref().map_or_else(|| t.rows[r].cells[c].span(), |x| x.1.clone()));
                }
            }
        }
        if vars_ok {
            self.jumps(&written);
        }
        true
    }

    /// Checks that an axis (header row or row labels) lists the scale exactly, in order.
    fn axis(&mut self, labels: &[Ident], span: Span, what: &str) -> bool {
        let mut ok = true;
        let mut ids: Vec<(TermId, &Ident)> = Vec::new();
        for l in labels {
            match self.term(l) {
                None => ok = false,
                Some(k) => {
                    if let Some((_, prev)) = ids.iter().find(|(x, _)| *x == k) {
                        let d = Diagnostic::error(
                            "duplicate-term",
                            format!("{what} `{}` appears twice", l.name),
                            l.span.clone(),
                            "second time",
                        )
                        .with_secondary(prev.span.clone(), "first time")
                        .with_hint(format!(
                            "the {what}s are the scale terms, each once, in order: {}",
                            self.scale.join(" ")
                        ));
                        self.err(d);
                        ok = false;
                    } else {
                        ids.push((k, l));
                    }
                }
            }
        }
        if !ok {
            return false;
        }
        let missing: Vec<String> = self
            .scale
            .iter()
            .enumerate()
            .filter(|(k, _)| !ids.iter().any(|(x, _)| x == k))
            .map(|(_, t)| t.clone())
            .collect();
        if !missing.is_empty() {
            let d = Diagnostic::error(
                "missing-term",
                format!("the table has no {what} for {}", missing.join(", ")),
                span,
                format!("incomplete {what}s"),
            )
            .with_hint(format!(
                "the {what}s are the scale terms, each once, in order: {}",
                self.scale.join(" ")
            ));
            self.err(d);
            return false;
        }
        if let Some(w) = ids.windows(2).find(|w| w[0].0 > w[1].0) {
            let d = Diagnostic::error(
                "header-order",
                format!("{what} `{}` comes after `{}`, against the scale order", w[1].1.name, w[0].1.name),
                w[1].1.span.clone(),
                "out of order",
            )
            .with_hint(format!("write the {what}s in scale order: {}", self.scale.join(" ")));
            self.err(d);
            return false;
        }
        true
    }

    /// Warns about neighbouring cells whose consequents differ by more than two terms.
    fn jumps(&mut self, written: &[Vec<Option<(TermId, Span)>>]) {
        let mut found = Vec::new();
        for (r, row) in written.iter().enumerate() {
            for (c, cell) in row.iter().enumerate() {
                let right = row.get(c + 1).and_then(|x| x.as_ref());
                let below = written.get(r + 1).and_then(|x| x.get(c)).and_then(|x| x.as_ref());
                for (other, dir) in [(right, "horizontally"), (below, "vertically")] {
                    if let (Some((k0, s0)), Some((k1, s1))) = (cell, other) {
                        if k0.abs_diff(*k1) > 2 {
                            found.push((s0.clone(), s1.clone(), *k0, *k1, dir));
                        }
                    }
                }
            }
        }
        for (s0, s1, k0, k1, dir) in found {
            let (t0, t1) = (
                self.scale.get(k0).cloned().unwrap_or_default(),
                self.scale.get(k1).cloned().unwrap_or_default(),
            );
            let d = Diagnostic::warning("rule-jump", format!("neighbouring rules jump from {t0} to {t1} ({dir}, {} terms)", k0.abs_diff(k1)), s1, format!("{t1} next to {t0}"))
                .with_secondary(s0, "neighbour")
                .with_hint("a jump of more than two terms between neighbouring cells makes the map's surface steep; check the table if this is not intended");
            self.err(d);
        }
    }

    /// Checks that need every map: terms outside their universe, `outside extend` without a
    /// default, rules that can never fire, and coverage of the input space.
    fn post_map_checks(&mut self) {
        // Inputs read by some `outside extend` map may have terms outside their universe.
        let extended: Vec<VarId> = self
            .maps
            .iter()
            .filter_map(|m| m.lowered.as_ref())
            .filter(|m| m.out_of_range == OutOfRange::Extend)
            .flat_map(|m| m.inputs)
            .collect();
        let mut outside_errors = Vec::new();
        for v in &self.vars {
            for (t, span) in &v.outside_terms {
                let allowed = v.var.role == Role::Input
                    && extended.contains(
                        &self.vars.iter().position(|x| x.var.name == v.var.name).unwrap_or(usize::MAX),
                    );
                if !allowed {
                    let term = self.scale.get(*t).cloned().unwrap_or_default();
                    outside_errors.push(
                        Diagnostic::error("term-outside-universe", format!("term `{term}` of `{}` has no support inside [{}, {}]", v.var.name, fmt_num(v.var.lo / v.factor), fmt_num(v.var.hi / v.factor)), span.clone(), "outside the universe")
                            .with_hint("move the triangle so that it overlaps the universe; only an input read by an `outside extend` map may have terms outside it"),
                    );
                }
            }
        }
        let outside_failed: Vec<VarId> = self
            .vars
            .iter()
            .enumerate()
            .filter(|(_, v)| !v.outside_terms.is_empty())
            .map(|(i, _)| i)
            .filter(|i| !extended.contains(i) || self.vars[*i].var.role == Role::Output)
            .collect();
        self.diags.extend(outside_errors);
        let n = self.scale.len();
        let mut found = Vec::new();
        for m in &self.maps {
            let Some(map) = &m.lowered else { continue };
            if map.out_of_range == OutOfRange::Extend && map.default.is_none() {
                found.push(
                    Diagnostic::error(
                        "extend-without-default",
                        format!("map `{}` uses `outside extend` but declares no default", map.name),
                        m.outside_span.clone().unwrap_or(m.name.span.clone()),
                        "needs a `default`",
                    )
                    .with_hint("far outside the universe no rule fires; add `default VALUE` for that case"),
                );
                continue;
            }
            if map.inputs.iter().chain([&map.output]).any(|v| outside_failed.contains(v)) {
                continue;
            }
            if map.out_of_range == OutOfRange::Clamp {
                for (k, rule) in map.rules.iter().enumerate() {
                    let (i0, i1) = (k / n.max(1), k % n.max(1));
                    if rule.is_none() {
                        continue;
                    }
                    let dead = [(map.inputs[0], i0), (map.inputs[1], i1)]
                        .iter()
                        .find(|(v, t)| {
                            self.vars.get(*v).is_some_and(|x| x.outside_terms.iter().any(|(o, _)| o == t))
                        })
                        .copied();
                    if let Some((v, t)) = dead {
                        let var = &self.vars[v];
                        let span = m.cell_spans.get(k).cloned().flatten().unwrap_or(m.name.span.clone());
                        found.push(
                            Diagnostic::warning("rule-never-fires", format!("rule can never fire: `{}` is clamped to its universe, where `{}` is zero", var.var.name, self.scale.get(t).cloned().unwrap_or_default()), span, "never fires")
                                .with_hint("this map clamps its inputs; the term is only reachable by `outside extend` maps"),
                        );
                    }
                }
            }
            if map.default.is_none() {
                let (v0, v1) = (&self.vars[map.inputs[0]], &self.vars[map.inputs[1]]);
                if let Some((x0, x1)) = uncovered_point(map, &v0.var, &v1.var, n) {
                    found.push(
                        Diagnostic::error("uncovered-input", format!("no rule of map `{}` fires at {} = {}, {} = {}", map.name, v0.var.name, fmt_num(x0 / v0.factor), v1.var.name, fmt_num(x1 / v1.factor)), m.name.span.clone(), "input space not covered")
                            .with_hint("fill the empty cells (`-`) around that point, or declare `default VALUE` for where no rule fires"),
                    );
                }
            }
        }
        self.diags.extend(found);
    }

    // -----------------------------------------------------------------------------------------
    // Parameters.

    fn params(&mut self, file: &ast::File) {
        for item in &file.items {
            let ast::Item::Params(b) = item else { continue };
            if let Some(prev) = self.blocks.iter().find(|x| x.block.name == b.name.name) {
                let d = Diagnostic::error(
                    "duplicate-block",
                    format!("parameter block `{}` is declared twice", b.name.name),
                    b.name.span.clone(),
                    "second declaration",
                )
                .with_secondary(prev.name_span.clone(), "first declared here")
                .with_hint("rename one of them");
                self.err(d);
                continue;
            }
            let mut info = BlockInfo {
                block: ir::ParamBlock { name: b.name.name.clone(), entries: Vec::new() },
                spans: Vec::new(),
                name_span: b.name.span.clone(),
                failed: Vec::new(),
            };
            let mut seen: Vec<&Ident> = Vec::new();
            for e in &b.entries {
                if let Some(prev) = seen.iter().find(|p| p.name == e.key.name) {
                    let d = Diagnostic::error(
                        "duplicate-parameter",
                        format!("parameter `{}` is defined twice in block `{}`", e.key.name, b.name.name),
                        e.key.span.clone(),
                        "second definition",
                    )
                    .with_secondary(prev.span.clone(), "first definition")
                    .with_hint("keep one of the two");
                    self.err(d);
                    continue;
                }
                seen.push(&e.key);
                match self.param_value(&e.key, &e.value) {
                    Some(v) => {
                        info.block.entries.push(ir::Param { name: e.key.name.clone(), value: v });
                        info.spans.push(e.span.clone());
                    }
                    None => info.failed.push(e.key.name.clone()),
                }
            }
            self.blocks.push(info);
        }
    }

    /// Checks one parameter value against the schema and converts it to SI.
    fn param_value(&mut self, key: &Ident, lit: &ParamLit) -> Option<ParamValue> {
        let Some(spec) = schema::param(&key.name) else {
            let d = Diagnostic::error(
                "unknown-parameter",
                format!("unknown parameter `{}`", key.name),
                key.span.clone(),
                "not in the schema",
            )
            .with_hint(format!(
                "parameters are: {}",
                schema::PARAMS.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
            ));
            self.err(d);
            return None;
        };
        let (unit, numbers): (Option<&ast::Unit>, Vec<&ast::Number>) = match (lit, spec.kind) {
            (ParamLit::Scalar(q), Kind::Scalar) => (q.unit.as_ref(), vec![&q.number]),
            (ParamLit::Range(r), Kind::Range) => (r.unit.as_ref(), vec![&r.lo, &r.hi]),
            (_, kind) => {
                let (want, example) = match kind {
                    Kind::Scalar => ("a single value", format!("`{} = 2 ...`", key.name)),
                    Kind::Range => ("a range", format!("`{} = [lo, hi] ...`", key.name)),
                };
                let d = Diagnostic::error(
                    "param-kind",
                    format!("`{}` takes {want}", key.name),
                    lit.span(),
                    format!("expected {want}"),
                )
                .with_hint(format!("write {example} ({})", spec.paper));
                self.err(d);
                return None;
            }
        };
        let si = self.unit(unit)?;
        if si.dim != spec.dim {
            let d = Diagnostic::error(
                "unit-mismatch",
                format!(
                    "`{}` expects {}, found {}",
                    key.name,
                    units::dim_name(spec.dim),
                    units::dim_name(si.dim)
                ),
                lit.span(),
                format!("expected {}", units::dim_name(spec.dim)),
            )
            .with_hint(format!("{} is {}", spec.paper, units::dim_name(spec.dim)));
            self.err(d);
            return None;
        }
        let mut vals = Vec::new();
        for n in numbers {
            let v = self.finite(n)? * si.factor;
            if !v.is_finite() {
                let d = Diagnostic::error(
                    "non-finite-number",
                    format!("`{}` overflows in SI units", n.text),
                    n.span.clone(),
                    "too large",
                )
                .with_hint("use a smaller value");
                self.err(d);
                return None;
            }
            let bad = match spec.domain {
                Domain::Positive => (v <= 0.0).then_some("must be positive"),
                Domain::NonNegative => (v < 0.0).then_some("must not be negative"),
                Domain::Count => (v.fract() != 0.0 || v < 2.0 || v > f64::from(u32::MAX))
                    .then_some("must be a whole number of at least 2"),
            };
            if let Some(why) = bad {
                let d = Diagnostic::error(
                    "out-of-domain",
                    format!("`{}` {why}, found {}", key.name, n.text),
                    n.span.clone(),
                    why,
                )
                .with_hint(format!("{} {why}", spec.paper));
                self.err(d);
                return None;
            }
            vals.push(v);
        }
        match vals.as_slice() {
            [v] => Some(ParamValue::Scalar(*v)),
            [lo, hi] => {
                if lo > hi {
                    let d = Diagnostic::error(
                        "inverted-range",
                        format!("the range of `{}` is inverted", key.name),
                        lit.span(),
                        "needs lo <= hi",
                    )
                    .with_hint("write the range as `[lo, hi]` with lo <= hi");
                    self.err(d);
                    return None;
                }
                Some(ParamValue::Range(*lo, *hi))
            }
            _ => None,
        }
    }

    // -----------------------------------------------------------------------------------------
    // Variants.

    fn variants(&mut self, file: &ast::File) {
        let mut decls: Vec<&ast::VariantDecl> = Vec::new();
        for item in &file.items {
            let ast::Item::Variant(v) = item else { continue };
            if let Some(prev) = decls.iter().find(|p| p.name.name == v.name.name) {
                let d = Diagnostic::error(
                    "duplicate-variant",
                    format!("variant `{}` is declared twice", v.name.name),
                    v.name.span.clone(),
                    "second declaration",
                )
                .with_secondary(prev.name.span.clone(), "first declared here")
                .with_hint("rename one of them");
                self.err(d);
                continue;
            }
            decls.push(v);
        }
        self.variants = decls.iter().map(|_| VariantInfo { state: None, lowered: None }).collect();
        let mut state = vec![Visit::Todo; decls.len()];
        for i in 0..decls.len() {
            self.resolve_variant(i, &decls, &mut state, &mut Vec::new());
        }
        // Keep declaration order in the program.
    }

    fn resolve_variant(
        &mut self,
        i: usize,
        decls: &[&ast::VariantDecl],
        state: &mut [Visit],
        stack: &mut Vec<usize>,
    ) -> bool {
        let Some(decl) = decls.get(i).copied() else { return false };
        self.resolve_node(i, &decl.name, &VARIANT_DERIVATION, state, stack, |this, state, stack| {
            let parent_state = match &decl.parent {
                None => Some(VState::default()),
                Some(p) => {
                    let name_of = |k: usize| decls.get(k).map(|d| d.name.name.clone());
                    let found = decls.iter().position(|d| d.name.name == p.name);
                    match this.find_base(&VARIANT_DERIVATION, p, found, state, stack, decls.len(), name_of) {
                        Some(j) if this.resolve_variant(j, decls, state, stack) => {
                            this.variants.get(j).and_then(|v| v.state.clone())
                        }
                        _ => None,
                    }
                }
            };
            match parent_state {
                Some(ps) => this.variant(i, decl, ps),
                None => false,
            }
        })
    }

    fn variant(&mut self, i: usize, decl: &ast::VariantDecl, mut st: VState) -> bool {
        let mut ok = true;
        let mut seen: Vec<(String, Span)> = Vec::new();
        for stmt in &decl.stmts {
            let key = match stmt {
                VariantStmt::Use(..) => "use".to_string(),
                VariantStmt::Slot(s, ..) => slot_name(*s).to_string(),
                VariantStmt::Switch(s, ..) => switch_name(*s).to_string(),
                VariantStmt::Fixed(k, ..) => format!("fixed {}", k.name),
                VariantStmt::Set(k, ..) => format!("set {}", k.name),
            };
            if let Some((_, prev)) = seen.iter().find(|(k, _)| *k == key) {
                let d = Diagnostic::error(
                    "duplicate-setting",
                    format!("`{key}` appears twice in variant `{}`", decl.name.name),
                    stmt.span(),
                    "second time",
                )
                .with_secondary(prev.clone(), "first time")
                .with_hint("keep one of the two");
                self.err(d);
                ok = false;
                continue;
            }
            seen.push((key, stmt.span()));
            match stmt {
                VariantStmt::Use(names, span) => {
                    let mut uses: Vec<(usize, Span)> = Vec::new();
                    for n in names {
                        match self.blocks.iter().position(|b| b.block.name == n.name) {
                            None => {
                                let hint = near_names(
                                    "parameter block",
                                    self.blocks.iter().map(|b| b.block.name.as_str()),
                                );
                                let d = Diagnostic::error(
                                    "unknown-block",
                                    format!("unknown parameter block `{}`", n.name),
                                    n.span.clone(),
                                    "no such block",
                                )
                                .with_hint(hint);
                                self.err(d);
                                ok = false;
                            }
                            Some(b) => {
                                if let Some((_, prev)) = uses.iter().find(|(x, _)| *x == b) {
                                    let d = Diagnostic::error(
                                        "duplicate-use",
                                        format!("block `{}` is used twice", n.name),
                                        n.span.clone(),
                                        "second time",
                                    )
                                    .with_secondary(prev.clone(), "first time")
                                    .with_hint("list each block once");
                                    self.err(d);
                                    ok = false;
                                } else {
                                    uses.push((b, n.span.clone()));
                                }
                            }
                        }
                    }
                    st.uses = uses;
                    st.use_span = Some(span.clone());
                }
                VariantStmt::Slot(slot, target, _) => {
                    let k = *slot as usize;
                    match target {
                        None => st.slots[k] = None,
                        Some(name) => match self.maps.iter().position(|m| m.name.name == name.name) {
                            None => {
                                let hint = near_names("map", self.maps.iter().map(|m| m.name.name.as_str()));
                                let d = Diagnostic::error(
                                    "unknown-map",
                                    format!("unknown map `{}`", name.name),
                                    name.span.clone(),
                                    "no such map",
                                )
                                .with_hint(hint);
                                self.err(d);
                                ok = false;
                            }
                            Some(m) => {
                                if self.slot_fits(*slot, m, name) {
                                    st.slots[k] = Some(m);
                                } else {
                                    ok = false;
                                }
                            }
                        },
                    }
                }
                VariantStmt::Switch(sw, on, _) => st.mechanisms[*sw as usize] = *on,
                VariantStmt::Fixed(key, q, _) => match self.fixed_value(key, q) {
                    Some(v) => {
                        st.fixed.retain(|(n, _)| *n != key.name);
                        st.fixed.push((key.name.clone(), v));
                    }
                    None => ok = false,
                },
                VariantStmt::Set(key, lit, span) => match self.param_value(key, lit) {
                    Some(v) => {
                        st.sets.retain(|(n, _, _)| *n != key.name);
                        st.sets.push((key.name.clone(), v, span.clone()));
                    }
                    None => ok = false,
                },
            }
        }
        if !ok {
            return false;
        }
        let Some(values) = self.flatten(decl, &st) else { return false };
        let mut fixed: Vec<(String, f64)> = Vec::new();
        for (name, _) in schema::FIXABLE {
            if let Some((n, v)) = st.fixed.iter().find(|(n, _)| n == name) {
                fixed.push((n.clone(), *v));
            }
        }
        let [tank, recovery, stiffness_adaptation] = st.mechanisms;
        let lowered = ir::Variant {
            name: decl.name.name.clone(),
            parent: decl.parent.as_ref().map(|p| p.name.clone()),
            mafm: st.slots[0],
            dmrfm: st.slots[1],
            rqsfm: st.slots[2],
            mechanisms: ir::Mechanisms { tank, recovery, stiffness_adaptation },
            fixed,
            values,
        };
        if let Some(v) = self.variants.get_mut(i) {
            v.state = Some(st);
            v.lowered = Some(lowered);
        }
        true
    }

    fn slot_fits(&mut self, slot: ast::Slot, m: MapId, name: &Ident) -> bool {
        let Some(map) = self.maps.get(m).and_then(|x| x.lowered.as_ref()) else { return false };
        let (want, what): ([Dim; 3], &str) = match slot {
            ast::Slot::Mafm => ([Dim::FORCE, Dim::FORCE_RATE, Dim::MASS], "(force, force rate) -> mass"),
            ast::Slot::Dmrfm => {
                ([Dim::FORCE, Dim::FORCE_RATE, Dim::NONE], "(force, force rate) -> plain number")
            }
            ast::Slot::Rqsfm => ([Dim::FORCE, Dim::LENGTH, Dim::MASS], "(force, length) -> mass"),
        };
        let have: Vec<Option<Dim>> = [map.inputs[0], map.inputs[1], map.output]
            .iter()
            .map(|&v| self.vars.get(v).and_then(|x| x.dim))
            .collect();
        if have.iter().any(Option::is_none) {
            return false;
        }
        let have: Vec<Dim> = have.into_iter().flatten().collect();
        if have != want {
            let shown = |d: &Dim| units::dim_name(*d);
            let d = Diagnostic::error(
                "map-signature",
                format!(
                    "map `{}` has signature ({}, {}) -> {}, but slot `{}` needs {what}",
                    name.name,
                    shown(&have[0]),
                    shown(&have[1]),
                    shown(&have[2]),
                    slot_name(slot)
                ),
                name.span.clone(),
                "wrong signature for this slot",
            )
            .with_hint(format!(
                "`{}` takes inputs and output with the dimensions {what}, in this order",
                slot_name(slot)
            ));
            self.err(d);
            return false;
        }
        true
    }

    fn fixed_value(&mut self, key: &Ident, q: &ast::Quantity) -> Option<f64> {
        let Some(&(_, dim)) = schema::FIXABLE.iter().find(|(n, _)| *n == key.name) else {
            let d = Diagnostic::error(
                "not-fixable",
                format!("`{}` cannot be fixed", key.name),
                key.span.clone(),
                "not fixable",
            )
            .with_hint(format!(
                "fixable values: {}",
                schema::FIXABLE.iter().map(|f| f.0).collect::<Vec<_>>().join(", ")
            ));
            self.err(d);
            return None;
        };
        let si = self.unit(q.unit.as_ref())?;
        if si.dim != dim {
            let d = Diagnostic::error(
                "unit-mismatch",
                format!("`{}` expects {}, found {}", key.name, units::dim_name(dim), units::dim_name(si.dim)),
                q.span.clone(),
                format!("expected {}", units::dim_name(dim)),
            )
            .with_hint(format!("write the value in a unit of {}", units::dim_name(dim)));
            self.err(d);
            return None;
        }
        let v = self.finite(&q.number)? * si.factor;
        let min_ok = if key.name == "lambda_k3" { v >= 0.0 } else { v > 0.0 };
        if !v.is_finite() || !min_ok {
            let d = Diagnostic::error(
                "out-of-domain",
                format!(
                    "fixed `{}` must be {}, found {}",
                    key.name,
                    if key.name == "lambda_k3" { "non-negative" } else { "positive" },
                    q.number.text
                ),
                q.span.clone(),
                "out of domain",
            )
            .with_hint("masses, dampings and ratios are positive; a stiffness may be zero");
            self.err(d);
            return None;
        }
        Some(v)
    }

    /// Flattens the parameters of a variant in schema order and runs the cross checks.
    fn flatten(&mut self, decl: &ast::VariantDecl, st: &VState) -> Option<Vec<(String, f64)>> {
        let anchor = st.use_span.clone().unwrap_or(decl.name.span.clone());
        let mut ok = true;
        let mut resolved: Vec<Option<(ParamValue, Span)>> = Vec::new();
        for spec in schema::PARAMS {
            if let Some((_, v, span)) = st.sets.iter().find(|(n, _, _)| n == spec.name) {
                resolved.push(Some((*v, span.clone())));
                continue;
            }
            let mut defs: Vec<(ParamValue, Span, String)> = Vec::new();
            for (b, _) in &st.uses {
                let Some(block) = self.blocks.get(*b) else { continue };
                for (e, span) in block.block.entries.iter().zip(&block.spans) {
                    if e.name == spec.name {
                        defs.push((e.value, span.clone(), block.block.name.clone()));
                    }
                }
            }
            let poisoned = st
                .uses
                .iter()
                .any(|(b, _)| self.blocks.get(*b).is_some_and(|x| x.failed.iter().any(|f| f == spec.name)));
            match defs.as_slice() {
                [] if poisoned => {
                    ok = false;
                    resolved.push(None);
                }
                [] => {
                    let d = Diagnostic::error(
                        "missing-parameter",
                        format!("variant `{}` does not define `{}`", decl.name.name, spec.name),
                        anchor.clone(),
                        format!("no used block defines `{}`", spec.name),
                    )
                    .with_hint(format!(
                        "add `{}` ({}) to a used block, or `set {} = ...` in the variant",
                        spec.name, spec.paper, spec.name
                    ));
                    self.err(d);
                    ok = false;
                    resolved.push(None);
                }
                [one] => resolved.push(Some((one.0, one.1.clone()))),
                [first, second, ..] => {
                    let d = Diagnostic::error(
                        "duplicate-parameter",
                        format!(
                            "`{}` is defined in both `{}` and `{}`, used together",
                            spec.name, first.2, second.2
                        ),
                        second.1.clone(),
                        "second definition",
                    )
                    .with_secondary(first.1.clone(), "first definition")
                    .with_secondary(anchor.clone(), "both used here")
                    .with_hint(format!(
                        "define `{}` in one of the used blocks only (or override it with `set`)",
                        spec.name
                    ));
                    self.err(d);
                    ok = false;
                    resolved.push(None);
                }
            }
        }
        if !ok {
            return None;
        }
        let get = |name: &str| -> Option<(ParamValue, Span)> {
            schema::PARAMS
                .iter()
                .position(|p| p.name == name)
                .and_then(|k| resolved.get(k).cloned().flatten())
        };
        let range = |name: &str| match get(name) {
            Some((ParamValue::Range(lo, hi), s)) => Some((lo, hi, s)),
            Some((ParamValue::Scalar(v), s)) => Some((v, v, s)),
            None => None,
        };
        let scalar = |name: &str| match get(name) {
            Some((ParamValue::Scalar(v), s)) => Some((v, s)),
            _ => None,
        };
        let mut cross = Vec::new();
        if let (Some((slo, shi, ss)), Some((mlo, mhi, ms))) = (range("lambda_s"), range("lambda_m3")) {
            if slo < mlo || shi > mhi {
                cross.push(
                    Diagnostic::error(
                        "lambda-s-outside-lambda-m3",
                        format!(
                            "the λ_s range [{slo}, {shi}] kg is not inside the λ_M,3 range [{mlo}, {mhi}] kg"
                        ),
                        ss,
                        "λ_s range",
                    )
                    .with_secondary(ms, "λ_M,3 range")
                    .with_hint(
                        "λ_s is a lower bound on λ_M,3 (Eq. 31): its range must lie inside `lambda_m3`",
                    ),
                );
            }
        }
        if let (Some((tmin, s0)), Some((tmax, s1))) = (scalar("tank_min"), scalar("tank_max")) {
            if tmin >= tmax {
                cross.push(
                    Diagnostic::error(
                        "tank-min-ge-max",
                        format!("tank_min = {tmin} J is not below tank_max = {tmax} J"),
                        s0,
                        "T_min",
                    )
                    .with_secondary(s1, "T_max")
                    .with_hint("the tank's energy band needs T_min < T_max (Table 7)"),
                );
            }
        }
        if let (Some((base, s0)), Some((max, s1))) = (scalar("tau_base"), scalar("tau_max")) {
            if base > max {
                cross.push(
                    Diagnostic::error(
                        "tau-base-gt-max",
                        format!("tau_base = {base} s exceeds tau_max = {max} s"),
                        s0,
                        "τ_base",
                    )
                    .with_secondary(s1, "τ_max")
                    .with_hint("Eq. (53) needs τ_base ≤ τ_max"),
                );
            }
        }
        let inits: [(&str, Bounds); 5] = [
            ("lambda_m3_init", range("lambda_m3")),
            ("r_md_init", range("r_md")),
            ("lambda_s_init", range("lambda_s")),
            (
                "tank_init",
                match (scalar("tank_min"), scalar("tank_max")) {
                    (Some((lo, s)), Some((hi, _))) if lo < hi => Some((lo, hi, s)),
                    _ => None,
                },
            ),
            ("aac_stiffness_init", range("aac_stiffness")),
        ];
        for (name, r) in inits {
            if let (Some((v, vs)), Some((lo, hi, rs))) = (scalar(name), r) {
                if v < lo || v > hi {
                    cross.push(
                        Diagnostic::error(
                            "init-outside-range",
                            format!("`{name}` = {v} is outside its range [{lo}, {hi}] (SI units)"),
                            vs,
                            "initial value",
                        )
                        .with_secondary(rs, "range")
                        .with_hint("an initial value must lie inside the range its parameter is adapted in"),
                    );
                }
            }
        }
        if !cross.is_empty() {
            self.diags.extend(cross);
            return None;
        }
        let mut values = Vec::new();
        for (spec, r) in schema::PARAMS.iter().zip(&resolved) {
            match r {
                Some((ParamValue::Scalar(v), _)) => values.push((spec.name.to_string(), *v)),
                Some((ParamValue::Range(lo, hi), _)) => {
                    values.push((format!("{}_min", spec.name), *lo));
                    values.push((format!("{}_max", spec.name), *hi));
                }
                None => return None,
            }
        }
        Some(values)
    }
}

/// A closed interval with the span that defines it.
type Bounds = Option<(f64, f64, Span)>;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Visit {
    Todo,
    Active,
    Done(bool),
}

/// What differs between the two derivation graphs: names and hints of their diagnostics.
struct Derivation {
    kind: &'static str,
    plural: &'static str,
    unknown_code: &'static str,
    cycle_hint: &'static str,
}

const MAP_DERIVATION: Derivation = Derivation {
    kind: "map",
    plural: "maps",
    unknown_code: "unknown-map",
    cycle_hint: "a derived map must start from a map with its own rule table",
};

const VARIANT_DERIVATION: Derivation = Derivation {
    kind: "variant",
    plural: "variants",
    unknown_code: "unknown-variant",
    cycle_hint: "one variant of the chain must start from nothing (no `: PARENT`)",
};

fn slot_name(s: ast::Slot) -> &'static str {
    match s {
        ast::Slot::Mafm => "mafm",
        ast::Slot::Dmrfm => "dmrfm",
        ast::Slot::Rqsfm => "rqsfm",
    }
}

fn switch_name(s: ast::Switch) -> &'static str {
    match s {
        ast::Switch::Tank => "tank",
        ast::Switch::Recovery => "recovery",
        ast::Switch::StiffnessAdaptation => "stiffness_adaptation",
    }
}

/// The uniform partition of `[lo, hi]` into `n` triangles: peaks at lo + k·(hi − lo)/(n − 1),
/// half-width (hi − lo)/(n − 1), so neighbours cross at ½; the outer halves of the first and
/// last terms lie outside the universe. The end peaks are exactly `lo` and `hi`.
pub fn uniform_partition(lo: f64, hi: f64, n: usize) -> Vec<Triangle> {
    if n < 2 {
        return Vec::new();
    }
    let den = (n - 1) as f64;
    let width = hi - lo;
    let peak = |k: usize| -> f64 {
        match k {
            0 => lo,
            k if k == n - 1 => hi,
            k => lo + (k as f64) * width / den,
        }
    };
    (0..n)
        .map(|k| {
            let a = if k == 0 { lo - width / den } else { peak(k - 1) };
            let c = if k == n - 1 { hi + width / den } else { peak(k + 1) };
            Triangle { a, b: peak(k), c }
        })
        .collect()
}

/// Membership is positive exactly on the open support (a, c).
fn active(t: &Triangle, x: f64) -> bool {
    t.a < x && x < t.c
}

/// The points at which coverage must be tested on one (clamped) universe: every breakpoint of
/// every term inside [lo, hi], both ends, and the midpoint of each elementary interval between
/// consecutive breakpoints (on which the set of active terms is constant).
fn probe_points(v: &ir::Variable) -> Vec<f64> {
    let mut bps: Vec<f64> = vec![v.lo, v.hi];
    for t in &v.terms {
        for x in [t.a, t.b, t.c] {
            if x > v.lo && x < v.hi {
                bps.push(x);
            }
        }
    }
    bps.sort_by(f64::total_cmp);
    bps.dedup();
    let mut pts = bps.clone();
    for w in bps.windows(2) {
        pts.push(0.5 * (w[0] + w[1]));
    }
    pts.sort_by(f64::total_cmp);
    pts
}

/// A point of the clamped input domain where no rule of `map` fires, if there is one. Exact:
/// the set of active terms is constant on each open elementary interval, so testing every
/// breakpoint and one point per interval decides coverage.
pub fn uncovered_point(map: &ir::Map, v0: &ir::Variable, v1: &ir::Variable, n: usize) -> Option<(f64, f64)> {
    let (p0, p1) = (probe_points(v0), probe_points(v1));
    for &x0 in &p0 {
        let a0: Vec<usize> = (0..n).filter(|&i| v0.terms.get(i).is_some_and(|t| active(t, x0))).collect();
        for &x1 in &p1 {
            let fires = a0.iter().any(|&i0| {
                (0..n).any(|i1| {
                    v1.terms.get(i1).is_some_and(|t| active(t, x1))
                        && map.rules.get(i0 * n + i1).is_some_and(Option::is_some)
                })
            });
            if !fires {
                return Some((x0, x1));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = include_str!("../tests/data/small.fz");

    /// Compiles `SMALL` with one textual replacement (which must apply).
    fn with(old: &str, new: &str) -> crate::Compiled {
        assert!(SMALL.contains(old), "`{old}` not in the base");
        crate::compile("small.fz", &SMALL.replacen(old, new, 1))
    }

    fn codes(c: &crate::Compiled) -> Vec<&'static str> {
        c.diagnostics.iter().map(|d| d.code).collect()
    }

    fn errors(c: &crate::Compiled) -> Vec<&'static str> {
        c.diagnostics.iter().filter(|d| d.is_error()).map(|d| d.code).collect()
    }

    fn mu(t: &Triangle, x: f64) -> f64 {
        ((x - t.a) / (t.b - t.a)).min((t.c - x) / (t.c - t.b)).max(0.0)
    }

    #[test]
    fn the_small_base_is_clean() {
        let c = crate::compile("small.fz", SMALL);
        assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics);
        assert!(c.program.is_some());
    }

    #[test]
    fn uniform_partition_peaks_and_crossings() {
        let t = uniform_partition(-5.5, 5.5, 5);
        let peaks: Vec<f64> = t.iter().map(|t| t.b).collect();
        assert_eq!(peaks, [-5.5, -2.75, 0.0, 2.75, 5.5]);
        assert_eq!((t[0].a, t[4].c), (-8.25, 8.25));
        for k in 0..4 {
            assert_eq!(t[k].c, t[k + 1].b);
            assert_eq!(t[k + 1].a, t[k].b);
            let mid = 0.5 * (t[k].b + t[k + 1].b);
            assert!((mu(&t[k], mid) - 0.5).abs() < 1e-12);
            assert!((mu(&t[k + 1], mid) - 0.5).abs() < 1e-12);
        }
        // Memberships sum to one on the universe.
        for i in 0..=110 {
            let x = -5.5 + 0.1 * f64::from(i);
            let sum: f64 = t.iter().map(|t| mu(t, x)).sum();
            assert!((sum - 1.0).abs() < 1e-9, "sum {sum} at {x}");
        }
        let two = uniform_partition(0.0, 2.0, 2);
        assert_eq!(two, [Triangle { a: -2.0, b: 0.0, c: 2.0 }, Triangle { a: 0.0, b: 2.0, c: 4.0 }]);
        assert!(uniform_partition(0.0, 1.0, 1).is_empty());
        let ds = uniform_partition(-0.05, 0.05, 5);
        assert_eq!(ds[1].b, -0.025);
        assert_eq!(ds[4].b, 0.05);
    }

    #[test]
    fn uniform_units_are_converted() {
        let c = with("input  spe in [0, 2e-3] m        uniform", "input  spe in [0, 2] mm uniform");
        let p = c.program.expect("program");
        let v = &p.variables[p.variable("spe").expect("spe")];
        assert_eq!((v.lo, v.hi), (0.0, 0.002));
        assert_eq!(v.unit.as_deref(), Some("mm"));
    }

    fn small_map(rules: Vec<Option<TermId>>) -> ir::Map {
        ir::Map {
            name: "m".into(),
            inputs: [0, 1],
            output: 2,
            rules,
            rows_input: 0,
            ops: ir::Operators { and: Op::Min, implication: Op::Min, aggregation: Op::Max },
            defuzz: Defuzz::Exact,
            out_of_range: OutOfRange::Clamp,
            default: None,
            base: None,
        }
    }

    fn var(terms: Vec<Triangle>, lo: f64, hi: f64) -> ir::Variable {
        ir::Variable { name: "x".into(), role: Role::Input, lo, hi, unit: None, terms, uniform: false }
    }

    #[test]
    fn coverage_full_table_is_covered() {
        let v = var(uniform_partition(-1.0, 1.0, 3), -1.0, 1.0);
        assert_eq!(uncovered_point(&small_map(vec![Some(1); 9]), &v, &v, 3), None);
    }

    #[test]
    fn coverage_finds_a_missing_corner() {
        let v = var(uniform_partition(-1.0, 1.0, 3), -1.0, 1.0);
        let mut rules = vec![Some(1); 9];
        rules[8] = None;
        assert_eq!(uncovered_point(&small_map(rules), &v, &v, 3), Some((1.0, 1.0)));
    }

    #[test]
    fn coverage_finds_a_single_breakpoint() {
        // Only ZE is positive at exactly 0: without the (ZE, ZE) rule, (0, 0) is uncovered
        // although every open interval around it is covered.
        let v = var(uniform_partition(-1.0, 1.0, 3), -1.0, 1.0);
        let mut rules = vec![Some(1); 9];
        rules[4] = None;
        assert_eq!(uncovered_point(&small_map(rules), &v, &v, 3), Some((0.0, 0.0)));
    }

    #[test]
    fn coverage_finds_a_gap_between_supports() {
        let gap = var(
            vec![
                Triangle { a: -1.0, b: 0.0, c: 1.0 },
                Triangle { a: 1.5, b: 2.0, c: 2.5 },
                Triangle { a: 2.0, b: 3.0, c: 4.0 },
            ],
            0.0,
            3.0,
        );
        let full = var(uniform_partition(-1.0, 1.0, 3), -1.0, 1.0);
        let found = uncovered_point(&small_map(vec![Some(0); 9]), &gap, &full, 3).expect("gap");
        assert!(found.0 >= 1.0 && found.0 <= 1.5, "{found:?}");
    }

    #[test]
    fn uncovered_map_with_default_is_accepted() {
        let c = with("        NB | PB  PB  ZE\n", "        NB | -   PB  ZE\n");
        assert_eq!(errors(&c), ["uncovered-input"]);
        let c = crate::compile(
            "small.fz",
            &SMALL.replacen("        NB | PB  PB  ZE\n", "        NB | -   PB  ZE\n", 1).replacen(
                "    defuzzify centroid exact\n",
                "    defuzzify centroid exact\n    default 0 kg\n",
                1,
            ),
        );
        assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics);
        let p = c.program.expect("program");
        assert_eq!(p.maps[0].default, Some(0.0));
        assert_eq!(p.maps[0].rule(0, 0, 3), None);
    }

    #[test]
    fn cross_check_lambda_s_inside_lambda_m3() {
        assert_eq!(
            errors(&with("lambda_s     = [2, 5] kg", "lambda_s     = [1, 5] kg")),
            ["lambda-s-outside-lambda-m3"]
        );
        assert_eq!(
            errors(&with("lambda_s     = [2, 5] kg", "lambda_s     = [2, 11] kg")),
            ["lambda-s-outside-lambda-m3"]
        );
        assert!(errors(&with("lambda_s     = [2, 5] kg", "lambda_s     = [2, 10] kg")).is_empty());
    }

    #[test]
    fn cross_check_tank_band() {
        assert_eq!(errors(&with("tank_min     = 0.2 J", "tank_min     = 10 J")), ["tank-min-ge-max"]);
        assert_eq!(errors(&with("tank_min     = 0.2 J", "tank_min     = 11 J")), ["tank-min-ge-max"]);
        assert!(errors(&with("tank_min     = 0.2 J", "tank_min     = 0 J")).is_empty());
    }

    #[test]
    fn cross_check_tau_order() {
        assert_eq!(errors(&with("tau_base     = 1 s", "tau_base     = 5001 ms")), ["tau-base-gt-max"]);
        assert!(errors(&with("tau_base     = 1 s", "tau_base     = 5 s")).is_empty());
    }

    #[test]
    fn cross_check_initial_values() {
        for (old, new) in [
            ("lambda_m3_init     = 3 kg", "lambda_m3_init     = 1 kg"),
            ("r_md_init          = 1", "r_md_init          = 21"),
            ("lambda_s_init      = 2 kg", "lambda_s_init      = 1900 g"),
            ("tank_init          = 5 J", "tank_init          = 11 J"),
            ("aac_stiffness_init = 1000 N/m", "aac_stiffness_init = 5 N/m"),
        ] {
            assert_eq!(errors(&with(old, new)), ["init-outside-range"], "{new}");
        }
        // The ends of a range are inside it.
        assert!(errors(&with("lambda_m3_init     = 3 kg", "lambda_m3_init     = 10 kg")).is_empty());
    }

    #[test]
    fn set_overrides_and_is_checked() {
        let c = with("    fixed r_md = 1\n", "    fixed r_md = 1\n    set tau_max = 7 s\n");
        let p = c.program.expect("program");
        assert_eq!(p.variant("w").and_then(|v| v.value("tau_max")), Some(7.0));
        assert_eq!(p.variant("v").and_then(|v| v.value("tau_max")), Some(5.0));
        let c = with("    fixed r_md = 1\n", "    fixed r_md = 1\n    set tau_max = 0.5 s\n");
        assert_eq!(errors(&c), ["tau-base-gt-max"]);
        let c = with("    fixed r_md = 1\n", "    fixed r_md = 1\n    set tau_max = 5 kg\n");
        assert_eq!(errors(&c), ["unit-mismatch"]);
    }

    #[test]
    fn fixed_values_are_not_checked_against_ranges() {
        let c = with("fixed r_md = 1", "fixed r_md = 100");
        assert!(errors(&c).is_empty(), "{:?}", c.diagnostics);
        assert_eq!(c.program.and_then(|p| p.variant("w").and_then(|v| v.fixed("r_md"))), Some(100.0));
    }

    #[test]
    fn derived_map_replaces_cells_and_settings() {
        let c = crate::compile(
            "small.fz",
            &format!("{SMALL}\nmap m2 : mafm {{\n    defuzzify centroid samples 101\n    rule dfe is NB and fe is PB -> NB\n}}\n"),
        );
        assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics);
        let p = c.program.expect("program");
        let m2 = &p.maps[p.map("m2").expect("m2")];
        let mafm = &p.maps[p.map("mafm").expect("mafm")];
        assert_eq!(m2.base.as_deref(), Some("mafm"));
        assert_eq!(m2.defuzz, Defuzz::Samples(101));
        // fe = PB (2), dfe = NB (0) in signature order (fe, dfe).
        assert_eq!(mafm.rule(2, 0, 3), Some(1));
        assert_eq!(m2.rule(2, 0, 3), Some(0));
        let changed = m2.rules.iter().zip(&mafm.rules).filter(|(a, b)| a != b).count();
        assert_eq!(changed, 1);
    }

    #[test]
    fn extend_maps_allow_input_terms_outside_the_universe() {
        let src = SMALL.replacen(
            "input  spe in [0, 2e-3] m        uniform",
            "input  spe in [0, 2] mm {\n    NB = (-1, 0, 1)\n    ZE = (0, 1, 2.5)\n    PB = (2, 3, 4)\n}",
            1,
        ) + "\nmap r2 : rqsfm {\n    outside extend\n    default 0 kg\n}\n";
        let c = crate::compile("small.fz", &src);
        assert!(errors(&c).is_empty(), "{:?}", c.diagnostics);
        // rqsfm clamps: its three rules on spe = PB can never fire.
        let never: Vec<_> = c.diagnostics.iter().filter(|d| d.code == "rule-never-fires").collect();
        assert_eq!(never.len(), 3, "{:?}", codes(&c));
        assert!(c.program.is_some());
    }

    #[test]
    fn every_error_is_collected() {
        let src = SMALL
            .replacen("f_contact    = 2 N", "f_contact    = 2 kg", 1)
            .replacen("ZE | NB  ZE  NB", "ZE | NB  ZQ  NB", 1)
            .replacen("input  eps in [-5e6, 5e6] N", "input  eps in [5e6, -5e6] N", 1);
        let c = crate::compile("small.fz", &src);
        let mut e = errors(&c);
        e.sort_unstable();
        assert_eq!(e, ["inverted-universe", "unit-mismatch", "unknown-term"]);
        assert!(c.program.is_none());
    }

    #[test]
    fn brackets_in_comments_do_not_count_as_nesting() {
        let c = crate::compile("small.fz", &format!("// {}\n{SMALL}", "(".repeat(100)));
        assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics);
        let c = crate::compile("small.fz", &format!("{}\n{SMALL}", "(".repeat(100)));
        assert_eq!(errors(&c), ["nesting-too-deep"]);
    }

    #[test]
    fn long_chains_are_reported_not_overflowed() {
        let mut src = SMALL.to_string();
        for k in 0..2000 {
            // Each variant names the next one as its parent: resolution recurses down the chain.
            src.push_str(&format!(
                "variant c{k} : {} {{ tank off }}\n",
                if k == 1999 { "w".to_string() } else { format!("c{}", k + 1) }
            ));
        }
        let c = crate::compile("small.fz", &src);
        assert!(errors(&c).contains(&"derive-too-deep"));
        let unit = format!("N{}", "*N".repeat(20000));
        let c = with("f_contact    = 2 N", &format!("f_contact    = 2 {unit}"));
        assert_eq!(errors(&c), ["unit-overflow"]);
    }

    #[test]
    fn shipped_rules_lower_to_the_hand_built_maps() {
        let c = crate::compile("rules/faac.fz", include_str!("../../rules/faac.fz"));
        let p = c.program.expect("program");
        let hand = crate::testing::shipped_maps();
        assert_eq!(p.scale, hand.scale);
        assert_eq!(p.maps, hand.maps);
        assert_eq!(p.variables.len(), hand.variables.len());
        for (v, h) in p.variables.iter().zip(&hand.variables) {
            assert_eq!(
                (&v.name, v.role, v.lo, v.hi, &v.unit, v.uniform),
                (&h.name, h.role, h.lo, h.hi, &h.unit, h.uniform)
            );
            // The hand-built terms compute b ± h, lowering takes the neighbouring peaks (and
            // puts the end peaks exactly on lo and hi): equal up to rounding.
            let tol = 1e-12 * (v.hi - v.lo);
            for (t, u) in v.terms.iter().zip(&h.terms) {
                for (x, y) in [(t.a, u.a), (t.b, u.b), (t.c, u.c)] {
                    assert!((x - y).abs() <= tol, "{}: {t:?} vs {u:?}", v.name);
                }
            }
            assert_eq!(v.terms.first().map(|t| t.b), Some(v.lo));
            assert_eq!(v.terms.last().map(|t| t.b), Some(v.hi));
        }
    }

    #[test]
    fn line_col_is_one_based() {
        let c = with("f_contact    = 2 N", "f_contact    = 2 kg");
        let src = SMALL.replacen("f_contact    = 2 N", "f_contact    = 2 kg", 1);
        let d = &c.diagnostics[0];
        let (line, col) = d.line_col(&src);
        let expected_line = src.lines().position(|l| l.contains("f_contact")).expect("line") + 1;
        assert_eq!((line, col), (expected_line, 20));
    }
}
