//! General variables and maps: variables with terms of their own (any shapes), maps with any
//! number of inputs and outputs, operators, activations, defuzzifiers, rule lines and rule
//! blocks, lowered into [`fuzzy::System`]s.
//!
//! Which declarations are general: a variable with any term written with a constructor
//! (`gaussian(...)`, `triangle(...)`) or a height, or with explicit terms in a file without a
//! scale; a map whose signature is not two inputs and one output, that reads a general
//! variable, or that uses anything the FAAC maps cannot (`or`, an operator other than
//! min/min/max, a defuzzifier other than `centroid`, `activation`, `lock`, per-variable
//! settings, `block`, rule lines, `default nan`). Everything else is lowered as before.

use super::error::{
    Duplicated, FuzzyError, LowerError, MapError, Quantity, TableError, UniverseFault, ValueError,
};
use super::faac::FaacVar;
use super::settings::setting_key;
use super::terms::RESERVED_TERM_NAMES;
use super::{Lowerer, VarInfo};
use crate::front::fz::ast::{
    self, AnteAst, Cell, HedgeAst, Ident, MapHead, MapItem, PropAst, ShapeAst, Span, TermsDecl,
};
use crate::ir::names::{self, COMPARISONS, INTEGRALS, SNORMS, TNORMS};
use crate::ir::{
    Activation, Antecedent, Conclusion, Defuzzifier, Hedge, Input, IntegralKind, Output, Proposition, Rule,
    RuleBlock, SNorm, Sampling, Shape, System, TNorm, Term, VarRef, WeightedKind, WeightedMode,
};
use crate::ir::{Role, VarId};

/// The activation methods by name.
const ACTIVATIONS: [&str; 7] = ["general", "first", "last", "highest", "lowest", "proportional", "threshold"];

/// True if a variable declaration is general (see the module docs).
pub(super) fn is_general_var(v: &ast::VarDecl, has_scale: bool) -> bool {
    match &v.terms {
        TermsDecl::Uniform(_) => false,
        TermsDecl::Explicit(defs, _) => !has_scale || defs.iter().any(|d| d.shorthand().is_none()),
    }
}

/// The map-level settings of a block or map: operators and activation.
#[derive(Clone, Copy)]
struct BlockOps {
    conjunction: Option<TNorm>,
    disjunction: Option<SNorm>,
    implication: Option<TNorm>,
    activation: Activation,
}

/// A map during general lowering.
struct Ctx {
    map: String,
    ins: Vec<VarId>,
    outs: Vec<VarId>,
    system: System,
    ok: bool,
}

impl Lowerer {
    /// Lowers a general variable: its universe (infinite ends allowed) and its terms.
    pub(super) fn general_variable(&mut self, v: &ast::VarDecl) -> VarInfo {
        let role = if v.role == ast::RoleAst::Input { Role::Input } else { Role::Output };
        let si = self.unit(v.universe.unit.as_ref());
        let factor = si.map_or(1.0, |u| u.factor);
        let mut ok = si.is_some();
        let mut end = |this: &mut Self, n: &ast::Number| {
            if n.value.is_nan() {
                this.report(ValueError::NonFinite { text: n.text.clone(), span: n.span.clone() });
                ok = false;
            }
            n.value * factor
        };
        let (lo, hi) = (end(self, &v.universe.lo), end(self, &v.universe.hi));
        // lo == hi is allowed: the range of an input or of a weighted output is never used (an
        // integral defuzzifier needs lo < hi: `check_defuzzifier`).
        if ok && lo > hi {
            let fault = UniverseFault::Inverted;
            let (variable, span) = (v.name.name.clone(), v.universe.span.clone());
            self.report(ValueError::Universe { variable, fault, span });
            ok = false;
        }
        let mut terms: Vec<Term> = Vec::new();
        let mut spans: Vec<Span> = Vec::new();
        let mut formulas = Vec::new();
        if let TermsDecl::Explicit(defs, _) = &v.terms {
            for def in defs {
                if !def.name.raw && RESERVED_TERM_NAMES.contains(&def.name.name.as_str()) {
                    self.report(FuzzyError::ReservedTermName {
                        term: def.name.name.clone(),
                        span: def.name.span.clone(),
                    });
                    ok = false;
                    continue;
                }
                if let Some(k) = terms.iter().position(|t| t.name == def.name.name) {
                    let what =
                        Duplicated::Triangle { term: def.name.name.clone(), variable: v.name.name.clone() };
                    let first = spans[k].clone();
                    self.duplicate(what, &first, &def.span);
                    ok = false;
                    continue;
                }
                match self.general_term(def, factor) {
                    Some(t) => {
                        if let (Shape::Function { .. }, ShapeAst::Ctor { args, .. }) = (&t.shape, &def.shape)
                        {
                            if let Some(ast::Arg::Str(text, span)) = args.first() {
                                formulas.push((terms.len(), span.start + 1, text.clone()));
                            }
                        }
                        terms.push(t);
                        spans.push(def.span.clone());
                    }
                    None => ok = false,
                }
            }
        }
        VarInfo {
            var: FaacVar {
                name: v.name.name.clone(),
                role,
                lo,
                hi,
                unit: v.universe.unit.as_ref().map(|u| u.text.clone()),
                terms: Vec::new(),
                uniform: false,
            },
            dim: si.map(|u| u.dim),
            factor,
            ok,
            outside_terms: Vec::new(),
            name_span: v.name.span.clone(),
            general: true,
            fterms: terms,
            formulas,
        }
    }

    /// Why a map declaration is general, or `None` if it is FAAC-form.
    pub(super) fn general_reason(&self, m: &ast::MapDecl) -> Option<String> {
        let MapHead::Sig { inputs, outputs, outputs_paren } = &m.head else { return None };
        if inputs.len() != 2 {
            return Some(format!("it has {} input(s)", inputs.len()));
        }
        if outputs.len() != 1 || *outputs_paren {
            return Some(format!("it has {} output(s) in parentheses", outputs.len()));
        }
        for id in inputs.iter().chain(outputs) {
            if let Some(v) = self.var_index.get(&id.name).and_then(|i| self.vars.get(i)) {
                if v.general {
                    return Some(format!("`{}` has terms of its own", id.name));
                }
            }
        }
        for item in &m.items {
            let why = match item {
                MapItem::Op { kind: ast::OpKind::Or, .. } => Some("it declares `or`".to_string()),
                MapItem::Op { kind: ast::OpKind::Aggregation, value, .. } if value.name != "max" => {
                    Some(format!("it declares `aggregation {}`", value.name))
                }
                MapItem::Op { kind, value, .. }
                    if *kind != ast::OpKind::Aggregation && value.name != "min" =>
                {
                    let key = if *kind == ast::OpKind::And { "and" } else { "implication" };
                    Some(format!("it declares `{key} {}`", value.name))
                }
                MapItem::Defuzz(ast::DefuzzAst::Integral { kind, .. }, _) if kind.name == "centroid" => None,
                MapItem::Defuzz(..) => Some("its defuzzifier is not `centroid`".to_string()),
                MapItem::Default(q, _) if q.number.value.is_nan() => {
                    Some("it declares `default nan`".to_string())
                }
                MapItem::Activation(_) => Some("it declares `activation`".to_string()),
                MapItem::Lock(..) => Some("it declares `lock`".to_string()),
                MapItem::VarSettings(_) => Some("it has per-variable settings".to_string()),
                MapItem::Block(_) => Some("it has rule blocks".to_string()),
                MapItem::RuleLine(_) => Some("it has rule lines".to_string()),
                _ => None,
            };
            if why.is_some() {
                return why;
            }
        }
        None
    }

    /// Lowers every general map into its system.
    pub(super) fn general_maps(&mut self, file: &ast::File) {
        let decls: Vec<&ast::MapDecl> = file
            .items
            .iter()
            .filter_map(|i| if let ast::Item::Map(m) = i { Some(m) } else { None })
            .collect();
        for i in 0..self.maps.len() {
            if self.maps[i].general.is_none() {
                continue;
            }
            let Some(decl) = self
                .map_index
                .get(&self.maps[i].name.name)
                .and_then(|k| decls.iter().find(|d| d.name.span == self.maps[k].name.span))
            else {
                continue;
            };
            let system = self.general_map(decl);
            self.maps[i].system = system;
        }
    }

    /// The general view of variable `v`: its terms as [`Term`]s (the scale's triangles for a
    /// FAAC-form variable).
    fn fterms(&self, v: VarId) -> Vec<Term> {
        self.vars.get(v).map(|x| x.fterms.clone()).unwrap_or_default()
    }

    /// Lowers one general map.
    fn general_map(&mut self, decl: &ast::MapDecl) -> Option<System> {
        let MapHead::Sig { inputs, outputs, .. } = &decl.head else { return None };
        let map = decl.name.name.clone();
        let (ins, outs) = self.signature(&map, inputs, outputs)?;
        let system = self.default_system(&map, &ins, &outs);
        let mut cx = Ctx { map, ins, outs, system, ok: true };
        cx.ok &= self.resolve_formulas(&mut cx);
        // Where each output's defuzzifier is set (the output's name in the signature if not).
        let mut defuzz_spans: Vec<Span> = outputs.iter().map(|o| o.span.clone()).collect();
        let mut ops = BlockOps {
            conjunction: Some(TNorm::Minimum),
            disjunction: Some(SNorm::Maximum),
            implication: Some(TNorm::Minimum),
            activation: Activation::General,
        };
        self.map_settings(&mut cx, decl, &mut ops, &mut defuzz_spans);
        // Per-variable settings.
        for item in &decl.items {
            let MapItem::VarSettings(vs) = item else { continue };
            cx.ok &= self.var_settings(&mut cx, vs, &mut defuzz_spans);
        }
        // Rule blocks: the map-level rules first, then each `block`.
        let top: Vec<&MapItem> =
            decl.items.iter().filter(|i| matches!(i, MapItem::RuleLine(_) | MapItem::Rules(_))).collect();
        if !top.is_empty() {
            let b = self.block(&mut cx, String::new(), ops, &top);
            cx.system.blocks.push(b);
        }
        self.named_blocks(&mut cx, decl, ops);
        if cx.system.blocks.iter().all(|b| b.rules.is_empty()) && cx.ok {
            self.report(FuzzyError::NoRules { map: cx.map.clone(), span: decl.name.span.clone() });
            cx.ok = false;
        }
        if cx.ok {
            for (k, span) in defuzz_spans.iter().enumerate() {
                cx.ok &= self.check_defuzzifier(&cx, k, span.clone());
            }
        }
        cx.ok.then_some(cx.system)
    }

    /// The signature's variables, inputs then outputs; `None` (reported) if one is unknown,
    /// named twice, or itself faulty.
    fn signature(
        &mut self,
        map: &str,
        inputs: &[Ident],
        outputs: &[Ident],
    ) -> Option<(Vec<VarId>, Vec<VarId>)> {
        let mut ok = true;
        let mut ins = Vec::new();
        let mut outs = Vec::new();
        for (ids, role, list) in [(inputs, Role::Input, &mut ins), (outputs, Role::Output, &mut outs)] {
            for id in ids {
                match self.var_lookup(id, role) {
                    Some(v) if list.contains(&v) => {
                        let (map, input, span) = (map.to_string(), id.name.clone(), id.span.clone());
                        self.report(MapError::SignatureInputTwice { map, input, span });
                        ok = false;
                    }
                    Some(v) => list.push(v),
                    None => ok = false,
                }
            }
        }
        if !ok || ins.iter().chain(&outs).any(|&v| !self.vars[v].ok) {
            return None;
        }
        Some((ins, outs))
    }

    /// The map's system before its settings: inputs clamped, outputs with the defaults (max
    /// aggregation, exact centroid, NaN default), no blocks.
    fn default_system(&self, map: &str, ins: &[VarId], outs: &[VarId]) -> System {
        System {
            name: map.to_string(),
            inputs: ins
                .iter()
                .map(|&v| {
                    let x = &self.vars[v];
                    Input {
                        name: x.var.name.clone(),
                        lo: x.var.lo,
                        hi: x.var.hi,
                        enabled: true,
                        lock_range: true,
                        terms: self.fterms(v),
                    }
                })
                .collect(),
            outputs: outs
                .iter()
                .map(|&v| {
                    let x = &self.vars[v];
                    Output {
                        name: x.var.name.clone(),
                        lo: x.var.lo,
                        hi: x.var.hi,
                        enabled: true,
                        lock_range: false,
                        lock_previous: false,
                        default: f64::NAN,
                        aggregation: Some(SNorm::Maximum),
                        defuzzifier: Some(Defuzzifier::Integral {
                            kind: IntegralKind::Centroid,
                            sampling: Sampling::Exact,
                        }),
                        terms: self.fterms(v),
                    }
                })
                .collect(),
            blocks: Vec::new(),
            semantics: crate::ir::Semantics::FUZZYLITE,
        }
    }

    /// The map-level settings: operators and activation into `ops`, output settings into the
    /// system (their spans into `defuzz_spans`), `outside` into the inputs.
    fn map_settings(
        &mut self,
        cx: &mut Ctx,
        decl: &ast::MapDecl,
        ops: &mut BlockOps,
        defuzz_spans: &mut [Span],
    ) {
        // Map-level settings.
        let mut seen: Vec<(&'static str, Span)> = Vec::new();
        for item in &decl.items {
            if !self.first_time(&mut seen, item, &cx.map) {
                cx.ok = false;
                continue;
            }
            let all_in: Vec<usize> = (0..cx.ins.len()).collect();
            let all_out: Vec<usize> = (0..cx.outs.len()).collect();
            match item {
                MapItem::Op { kind, value, .. } => match kind {
                    ast::OpKind::And => cx.ok &= self.tnorm(value).map(|t| ops.conjunction = t).is_some(),
                    ast::OpKind::Or => cx.ok &= self.snorm(value).map(|s| ops.disjunction = s).is_some(),
                    ast::OpKind::Implication => {
                        cx.ok &= self.tnorm(value).map(|t| ops.implication = t).is_some()
                    }
                    ast::OpKind::Aggregation => {
                        cx.ok &= self.output_setting(cx, &all_out, item, defuzz_spans)
                    }
                },
                MapItem::Activation(a) => cx.ok &= self.activation(a).map(|a| ops.activation = a).is_some(),
                MapItem::Defuzz(..) | MapItem::Default(..) | MapItem::Lock(..) => {
                    cx.ok &= self.output_setting(cx, &all_out, item, defuzz_spans);
                }
                MapItem::Outside(p, _) => cx.ok &= self.outside(cx, &all_in, p),
                MapItem::Semantics(id, _) => match self.semantics(id) {
                    Some(s) => cx.system.semantics = s,
                    None => cx.ok = false,
                },
                MapItem::Rule(r) => {
                    self.report(MapError::RuleInBaseMap { span: r.span.clone() });
                    cx.ok = false;
                }
                _ => {}
            }
        }
    }

    /// Each `block NAME { ... }`: its operators over the map's `ops`, its rules.
    fn named_blocks(&mut self, cx: &mut Ctx, decl: &ast::MapDecl, ops: BlockOps) {
        let mut names: Vec<&Ident> = Vec::new();
        for item in &decl.items {
            let MapItem::Block(b) = item else { continue };
            if let Some(first) = names.iter().find(|n| n.name == b.name.name) {
                let (name, first, span) = (b.name.name.clone(), first.span.clone(), b.name.span.clone());
                self.report(FuzzyError::DuplicateBlock { name, first, span });
                cx.ok = false;
                continue;
            }
            names.push(&b.name);
            let mut bops = ops;
            let mut seen: Vec<(&'static str, Span)> = Vec::new();
            for it in &b.items {
                if !self.first_time(&mut seen, it, &cx.map) {
                    cx.ok = false;
                    continue;
                }
                match it {
                    MapItem::Op { kind: ast::OpKind::And, value, .. } => {
                        cx.ok &= self.tnorm(value).map(|t| bops.conjunction = t).is_some()
                    }
                    MapItem::Op { kind: ast::OpKind::Or, value, .. } => {
                        cx.ok &= self.snorm(value).map(|s| bops.disjunction = s).is_some()
                    }
                    MapItem::Op { kind: ast::OpKind::Implication, value, .. } => {
                        cx.ok &= self.tnorm(value).map(|t| bops.implication = t).is_some()
                    }
                    MapItem::Op { span, .. } => {
                        let hint = "aggregation belongs to the outputs: write it in the map or in `output NAME { ... }`";
                        self.report(FuzzyError::MisplacedSetting {
                            key: "aggregation".into(),
                            hint,
                            span: span.clone(),
                        });
                        cx.ok = false;
                    }
                    MapItem::Activation(a) => {
                        cx.ok &= self.activation(a).map(|a| bops.activation = a).is_some()
                    }
                    _ => {}
                }
            }
            let rules: Vec<&MapItem> =
                b.items.iter().filter(|i| matches!(i, MapItem::RuleLine(_) | MapItem::Rules(_))).collect();
            let block = self.block(cx, b.name.name.clone(), bops, &rules);
            cx.system.blocks.push(block);
        }
    }

    /// Parses the formulas of the map's `function` terms again, their names now resolved
    /// against the map's variables (inputs, then outputs, by their real names); false
    /// (reported) if one names something else.
    fn resolve_formulas(&mut self, cx: &mut Ctx) -> bool {
        let s = &cx.system;
        let names: Vec<String> =
            s.inputs.iter().map(|v| v.name.clone()).chain(s.outputs.iter().map(|v| v.name.clone())).collect();
        let n_in = s.inputs.len();
        let resolve = |name: &str| {
            let k = names.iter().position(|n| n == name)?;
            Some(if k < n_in { VarRef::Input(k) } else { VarRef::Output(k - n_in) })
        };
        let mut ok = true;
        let vars: Vec<(VarRef, VarId)> = cx
            .ins
            .iter()
            .enumerate()
            .map(|(k, &v)| (VarRef::Input(k), v))
            .chain(cx.outs.iter().enumerate().map(|(k, &v)| (VarRef::Output(k), v)))
            .collect();
        for (at, v) in vars {
            for (t, start, text) in self.vars[v].formulas.clone() {
                let terms = match at {
                    VarRef::Input(k) => &mut cx.system.inputs[k].terms,
                    VarRef::Output(k) => &mut cx.system.outputs[k].terms,
                };
                let Some(Term { shape: Shape::Function { formula }, .. }) = terms.get_mut(t) else {
                    continue;
                };
                match crate::front::formula::parse(&text, &resolve) {
                    Ok(f) => *formula = f,
                    Err(e) => {
                        let span = start + e.offset..start + e.offset + e.len;
                        self.report(FuzzyError::BadFormula { error: e, span, vars: names.clone() });
                        ok = false;
                    }
                }
            }
        }
        ok
    }

    /// Records the setting `item` in `seen`; false (reported) if it was already set.
    fn first_time(&mut self, seen: &mut Vec<(&'static str, Span)>, item: &MapItem, map: &str) -> bool {
        let Some((key, span)) = setting_key(item) else { return true };
        if let Some((_, prev)) = seen.iter().find(|(k, _)| *k == key) {
            let first = prev.clone();
            self.duplicate(Duplicated::MapSetting { key, map: map.to_string() }, &first, &span);
            return false;
        }
        seen.push((key, span));
        true
    }

    /// A t-norm by name (`Some(None)` for `none`).
    fn tnorm(&mut self, id: &Ident) -> Option<Option<TNorm>> {
        if id.name == "none" {
            return Some(None);
        }
        match names::by_short(&TNORMS, &id.name) {
            Some(t) => Some(Some(t)),
            None => {
                let known = TNORMS.iter().map(|n| n.short.to_string()).chain(["none".to_string()]).collect();
                self.report(FuzzyError::UnknownName {
                    what: "t-norm",
                    name: id.name.clone(),
                    span: id.span.clone(),
                    known,
                });
                None
            }
        }
    }

    /// An s-norm by name (`Some(None)` for `none`).
    fn snorm(&mut self, id: &Ident) -> Option<Option<SNorm>> {
        if id.name == "none" {
            return Some(None);
        }
        match names::by_short(&SNORMS, &id.name) {
            Some(s) => Some(Some(s)),
            None => {
                let known = SNORMS.iter().map(|n| n.short.to_string()).chain(["none".to_string()]).collect();
                self.report(FuzzyError::UnknownName {
                    what: "s-norm",
                    name: id.name.clone(),
                    span: id.span.clone(),
                    known,
                });
                None
            }
        }
    }

    /// `activation ...`.
    fn activation(&mut self, a: &ast::ActivationAst) -> Option<Activation> {
        let form = |kind: &str| -> &'static str {
            match kind {
                "first" | "last" => "N [THRESHOLD]",
                "highest" | "lowest" => "N",
                "threshold" => "OP VALUE",
                _ => "",
            }
        };
        let bad = |this: &mut Self| {
            let kind = a.kind.name.clone();
            let why = format!("`activation {kind}` takes `{}`", form(&kind))
                .replace(" ``", " no arguments")
                .replace("``", "");
            this.report(FuzzyError::UnknownName {
                what: "activation",
                name: format!("{} (with these arguments)", a.kind.name),
                span: a.span.clone(),
                known: vec![why],
            });
            None
        };
        // The one check of every reader: the same refusal as FLL's `First 0`.
        let count =
            |this: &mut Self, n: &ast::Number| match crate::analysis::checks::rule_count(n.value, &n.text) {
                Ok(k) => Some(k),
                Err(refusal) => {
                    this.report(FuzzyError::Refused { refusal, span: n.span.clone() });
                    None
                }
            };
        let args = &a.args;
        let activation = match (a.kind.name.as_str(), &a.op, args.as_slice()) {
            ("general", None, []) => Activation::General,
            ("proportional", None, []) => Activation::Proportional,
            ("first" | "last", None, [n, rest @ ..]) if rest.len() <= 1 => {
                let n = count(self, n)?;
                let threshold = match rest.first() {
                    Some(t) => self.finite(t)?,
                    None => 0.0,
                };
                if a.kind.name == "first" {
                    Activation::First { n, threshold }
                } else {
                    Activation::Last { n, threshold }
                }
            }
            ("highest", None, [n]) => Activation::Highest { n: count(self, n)? },
            ("lowest", None, [n]) => Activation::Lowest { n: count(self, n)? },
            ("threshold", Some((op, _)), [v]) => {
                let op = names::by_short(&COMPARISONS, op)?;
                Activation::Threshold { op, value: self.finite(v)? }
            }
            (kind, _, _) if ACTIVATIONS.contains(&kind) => return bad(self),
            _ => {
                let known = ACTIVATIONS.iter().map(|s| s.to_string()).collect();
                let (name, span) = (a.kind.name.clone(), a.kind.span.clone());
                self.report(FuzzyError::UnknownName { what: "activation", name, span, known });
                return None;
            }
        };
        Some(activation)
    }

    /// `outside clamp|extend` on the inputs `which`.
    fn outside(&mut self, cx: &mut Ctx, which: &[usize], p: &Ident) -> bool {
        let lock = match p.name.as_str() {
            "clamp" => true,
            "extend" => false,
            _ => {
                let known = vec!["clamp".to_string(), "extend".to_string()];
                self.unknown(super::error::NameKind::Policy, p, known);
                return false;
            }
        };
        for &k in which {
            cx.system.inputs[k].lock_range = lock;
        }
        true
    }

    /// An output setting (`aggregation`, `defuzzify`, `default`, `lock`) on the outputs `which`.
    fn output_setting(&mut self, cx: &mut Ctx, which: &[usize], item: &MapItem, spans: &mut [Span]) -> bool {
        match item {
            MapItem::Op { value, .. } => {
                let Some(s) = self.snorm(value) else { return false };
                for &k in which {
                    cx.system.outputs[k].aggregation = s;
                }
            }
            MapItem::Defuzz(d, span) => {
                let Some(d) = self.defuzz(d) else { return false };
                for &k in which {
                    cx.system.outputs[k].defuzzifier = d;
                    spans[k] = span.clone();
                }
            }
            MapItem::Default(q, _) => {
                let Some(si) = self.unit(q.unit.as_ref()) else { return false };
                if q.number.value.is_infinite() {
                    self.report(ValueError::NonFinite {
                        text: q.number.text.clone(),
                        span: q.number.span.clone(),
                    });
                    return false;
                }
                for &k in which {
                    if let Some(want) = self.vars.get(cx.outs[k]).and_then(|o| o.dim) {
                        if want != si.dim && !q.number.value.is_nan() {
                            let (found, span) = (si.dim, q.span.clone());
                            self.report(LowerError::UnitMismatch {
                                of: Quantity::Default,
                                want,
                                found,
                                span,
                            });
                            return false;
                        }
                    }
                    cx.system.outputs[k].default = q.number.value * si.factor;
                }
            }
            MapItem::Lock(l, _) => {
                let previous = match l.name.as_str() {
                    "previous" => true,
                    "range" => false,
                    _ => {
                        let known = vec!["previous".to_string(), "range".to_string()];
                        let (name, span) = (l.name.clone(), l.span.clone());
                        self.report(FuzzyError::UnknownName { what: "lock", name, span, known });
                        return false;
                    }
                };
                for &k in which {
                    if previous {
                        cx.system.outputs[k].lock_previous = true;
                    } else {
                        cx.system.outputs[k].lock_range = true;
                    }
                }
            }
            _ => {}
        }
        true
    }

    /// `defuzzify ...` (`Some(None)` for `none`).
    fn defuzz(&mut self, d: &ast::DefuzzAst) -> Option<Option<Defuzzifier>> {
        match d {
            ast::DefuzzAst::None(_) => Some(None),
            ast::DefuzzAst::Integral { kind, sampling } => {
                let Some(k) = names::by_short(&INTEGRALS, &kind.name) else {
                    let known = INTEGRALS
                        .iter()
                        .map(|n| n.short.to_string())
                        .chain(["weighted average".into(), "weighted sum".into(), "none".into()])
                        .collect();
                    self.report(FuzzyError::UnknownName {
                        what: "defuzzifier",
                        name: kind.name.clone(),
                        span: kind.span.clone(),
                        known,
                    });
                    return None;
                };
                let sampling = match sampling {
                    None | Some(ast::SamplingAst::Exact(_)) => Sampling::Exact,
                    Some(ast::SamplingAst::Samples(n)) => Sampling::Endpoints(self.count(n, 2.0)?),
                    Some(ast::SamplingAst::Midpoint(n)) => Sampling::Midpoint(self.count(n, 1.0)?),
                };
                Some(Some(Defuzzifier::Integral { kind: k, sampling }))
            }
            ast::DefuzzAst::Weighted { kind, mode } => {
                let k = match kind.name.as_str() {
                    "average" => WeightedKind::Average,
                    "sum" => WeightedKind::Sum,
                    _ => {
                        let known = vec!["weighted average".to_string(), "weighted sum".to_string()];
                        let (name, span) = (format!("weighted {}", kind.name), kind.span.clone());
                        self.report(FuzzyError::UnknownName { what: "defuzzifier", name, span, known });
                        return None;
                    }
                };
                let mode = match mode.as_ref().map(|m| m.name.as_str()) {
                    Some("takagi_sugeno") => WeightedMode::TakagiSugeno,
                    Some("tsukamoto") => WeightedMode::Tsukamoto,
                    _ => WeightedMode::Automatic,
                };
                Some(Some(Defuzzifier::Weighted { kind: k, mode }))
            }
        }
    }

    /// `output NAME { ... }` / `input NAME { ... }`.
    fn var_settings(&mut self, cx: &mut Ctx, vs: &ast::VarSettings, spans: &mut [Span]) -> bool {
        let (list, role) =
            if vs.role == ast::RoleAst::Input { (&cx.ins, Role::Input) } else { (&cx.outs, Role::Output) };
        let Some(k) = list.iter().position(|&v| self.vars[v].var.name == vs.name.name) else {
            let vars = list.iter().map(|&v| self.vars[v].var.name.clone()).collect();
            let (variable, map, span) = (vs.name.name.clone(), cx.map.clone(), vs.name.span.clone());
            let _ = role;
            self.report(FuzzyError::NotInSignature { variable, map, vars, span });
            return false;
        };
        let mut ok = true;
        let mut seen: Vec<(&'static str, Span)> = Vec::new();
        for item in &vs.items {
            if !self.first_time(&mut seen, item, &cx.map) {
                ok = false;
                continue;
            }
            let allowed = matches!(
                (vs.role, item),
                (ast::RoleAst::Input, MapItem::Outside(..))
                    | (ast::RoleAst::Output, MapItem::Op { kind: ast::OpKind::Aggregation, .. })
                    | (ast::RoleAst::Output, MapItem::Defuzz(..) | MapItem::Default(..) | MapItem::Lock(..))
            );
            if !allowed {
                let (key, span) = setting_key(item).unwrap_or(("this", vs.span.clone()));
                let hint = if vs.role == ast::RoleAst::Input {
                    "an input's settings are `outside clamp|extend`"
                } else {
                    "an output's settings are `aggregation`, `defuzzify`, `default` and `lock previous|range`"
                };
                self.report(FuzzyError::MisplacedSetting { key: key.to_string(), hint, span });
                ok = false;
                continue;
            }
            ok &= match item {
                MapItem::Outside(p, _) => self.outside(cx, &[k], p),
                _ => self.output_setting(cx, &[k], item, spans),
            };
        }
        ok
    }

    /// A rule block from its rule lines and matrices.
    fn block(&mut self, cx: &mut Ctx, name: String, ops: BlockOps, items: &[&MapItem]) -> RuleBlock {
        let mut rules = Vec::new();
        for item in items {
            match item {
                MapItem::RuleLine(r) => {
                    if let Some(rule) = self.rule_line(cx, &ops, r) {
                        rules.push(rule);
                    } else {
                        cx.ok = false;
                    }
                }
                MapItem::Rules(t) => match self.matrix(cx, t) {
                    Some(rs) => rules.extend(rs),
                    None => cx.ok = false,
                },
                _ => {}
            }
        }
        RuleBlock {
            name,
            enabled: true,
            conjunction: ops.conjunction,
            disjunction: ops.disjunction,
            implication: ops.implication,
            activation: ops.activation,
            rules,
        }
    }

    /// The names of the map's variables, inputs then outputs.
    fn map_vars(&self, cx: &Ctx) -> Vec<String> {
        cx.ins.iter().chain(&cx.outs).map(|&v| self.vars[v].var.name.clone()).collect()
    }

    /// A term of a variable of the map by name (reported if unknown).
    fn term_of(&mut self, terms: &[Term], variable: &str, id: &Ident) -> Option<usize> {
        let found = terms.iter().position(|t| t.name == id.name);
        if found.is_none() {
            let known = super::listing(terms.iter().map(|t| t.name.clone()));
            let (term, variable, span) = (id.name.clone(), variable.to_string(), id.span.clone());
            self.report(FuzzyError::UnknownTerm { term, variable, known, span });
        }
        found
    }

    /// `if ... then ... [with W]`.
    fn rule_line(&mut self, cx: &Ctx, ops: &BlockOps, r: &ast::RuleLine) -> Option<Rule> {
        if let Err(refusal) = crate::analysis::checks::rule_propositions(propositions(&r.antecedent)) {
            self.report(FuzzyError::Refused { refusal, span: r.span.clone() });
            return None;
        }
        let antecedent = self.antecedent(cx, ops, &r.antecedent);
        let mut conclusions = Vec::new();
        let mut ok = antecedent.is_some();
        for c in &r.conclusions {
            match self.conclusion(cx, c) {
                Some(c) => conclusions.push(c),
                None => ok = false,
            }
        }
        let weight = match &r.weight {
            None => 1.0,
            Some(w) if crate::analysis::checks::weight(w.value, &w.text).is_ok() => w.value,
            Some(w) => {
                self.report(FuzzyError::WeightOutOfRange { text: w.text.clone(), span: w.span.clone() });
                return None;
            }
        };
        if !ok {
            return None;
        }
        Some(Rule { antecedent: antecedent?, conclusions, weight })
    }

    fn antecedent(&mut self, cx: &Ctx, ops: &BlockOps, a: &AnteAst) -> Option<Antecedent> {
        match a {
            AnteAst::Prop(p) => self.proposition(cx, p).map(Antecedent::Prop),
            AnteAst::And(xs, spans) | AnteAst::Or(xs, spans) => {
                let is_and = matches!(a, AnteAst::And(..));
                let declared = if is_and { ops.conjunction.is_some() } else { ops.disjunction.is_some() };
                let mut parts = Vec::new();
                for x in xs {
                    parts.push(self.antecedent(cx, ops, x));
                }
                if !declared {
                    let key = if is_and { "and" } else { "or" };
                    let why = format!("the rule uses `{key}` but the block declares `{key} none`");
                    self.report(FuzzyError::MissingOperator {
                        key,
                        why,
                        span: spans.first().cloned().unwrap_or_default(),
                    });
                    return None;
                }
                let mut it = parts.into_iter();
                let mut acc = it.next()??;
                for p in it {
                    let p = p?;
                    acc = if is_and {
                        Antecedent::And(Box::new(acc), Box::new(p))
                    } else {
                        Antecedent::Or(Box::new(acc), Box::new(p))
                    };
                }
                Some(acc)
            }
        }
    }

    fn proposition(&mut self, cx: &Ctx, p: &PropAst) -> Option<Proposition> {
        let var = if let Some(k) = cx.ins.iter().position(|&v| self.vars[v].var.name == p.var.name) {
            VarRef::Input(k)
        } else if let Some(k) = cx.outs.iter().position(|&v| self.vars[v].var.name == p.var.name) {
            VarRef::Output(k)
        } else {
            let vars = self.map_vars(cx);
            let (variable, map, span) = (p.var.name.clone(), cx.map.clone(), p.var.span.clone());
            self.report(FuzzyError::NotInSignature { variable, map, vars, span });
            return None;
        };
        let term = match &p.term {
            None => None,
            Some(t) => {
                let terms = cx.system.var_terms(var).to_vec();
                Some(self.term_of(&terms, &p.var.name, t)?)
            }
        };
        Some(Proposition { var, hedges: hedges(&p.hedges), term })
    }

    fn conclusion(&mut self, cx: &Ctx, c: &PropAst) -> Option<Conclusion> {
        let Some(k) = cx.outs.iter().position(|&v| self.vars[v].var.name == c.var.name) else {
            if cx.ins.iter().any(|&v| self.vars[v].var.name == c.var.name) {
                let outputs = cx.outs.iter().map(|&v| self.vars[v].var.name.clone()).collect();
                self.report(FuzzyError::ConclusionNotOutput {
                    variable: c.var.name.clone(),
                    outputs,
                    span: c.var.span.clone(),
                });
            } else {
                let vars = self.map_vars(cx);
                let (variable, map, span) = (c.var.name.clone(), cx.map.clone(), c.var.span.clone());
                self.report(FuzzyError::NotInSignature { variable, map, vars, span });
            }
            return None;
        };
        let t = c.term.as_ref()?;
        let terms = cx.system.outputs[k].terms.clone();
        let term = self.term_of(&terms, &c.var.name, t)?;
        Some(Conclusion { output: k, hedges: hedges(&c.hedges), term })
    }

    /// A labelled matrix of a two-input, one-output general map: its rules in signature order
    /// (row-major over the first input's terms, then the second's), as [`crate::ir::from_map`]
    /// orders a FAAC map's.
    fn matrix(&mut self, cx: &Ctx, t: &ast::RuleTable) -> Option<Vec<Rule>> {
        if cx.ins.len() != 2 || cx.outs.len() != 1 {
            self.report(FuzzyError::MatrixShape { map: cx.map.clone(), span: t.span.clone() });
            return None;
        }
        let names: [String; 2] =
            [self.vars[cx.ins[0]].var.name.clone(), self.vars[cx.ins[1]].var.name.clone()];
        let pos = |id: &Ident| names.iter().position(|n| *n == id.name);
        let (Some(rp), Some(cp)) = (pos(&t.rows_var), pos(&t.cols_var)) else {
            let label = if pos(&t.rows_var).is_none() { &t.rows_var } else { &t.cols_var };
            let (label, map, span) = (label.name.clone(), cx.map.clone(), label.span.clone());
            self.report(TableError::LabelNotInput { label, map, inputs: names.clone(), span });
            return None;
        };
        if rp == cp {
            let (label, span) = (t.cols_var.name.clone(), t.cols_var.span.clone());
            self.report(TableError::SameLabels { label, inputs: names.clone(), span });
            return None;
        }
        let rterms = cx.system.inputs[rp].terms.clone();
        let cterms = cx.system.inputs[cp].terms.clone();
        let oterms = cx.system.outputs[0].terms.clone();
        let oname = cx.system.outputs[0].name.clone();
        let mut ok = true;
        let mut cols: Vec<(usize, Span)> = Vec::new();
        for h in &t.header {
            let Some(c) = self.term_of(&cterms, &names[cp], h) else {
                ok = false;
                continue;
            };
            if let Some((_, first)) = cols.iter().find(|(k, _)| *k == c) {
                let scale = cterms.iter().map(|t| t.name.clone()).collect();
                let what =
                    Duplicated::AxisTerm { axis: super::error::Axis::Column, term: h.name.clone(), scale };
                let first = first.clone();
                self.duplicate(what, &first, &h.span);
                ok = false;
            }
            cols.push((c, h.span.clone()));
        }
        let mut grid = vec![None; rterms.len() * cterms.len()];
        let mut rows: Vec<(usize, Span)> = Vec::new();
        for row in &t.rows {
            let r = self.term_of(&rterms, &names[rp], &row.label);
            if let Some((_, first)) = rows.iter().find(|(k, _)| Some(*k) == r) {
                let scale = rterms.iter().map(|t| t.name.clone()).collect();
                let what = Duplicated::AxisTerm {
                    axis: super::error::Axis::Row,
                    term: row.label.name.clone(),
                    scale,
                };
                let first = first.clone();
                self.duplicate(what, &first, &row.label.span);
                ok = false;
            }
            if row.cells.len() != t.header.len() {
                self.report(TableError::Shape {
                    row: row.label.name.clone(),
                    cells: row.cells.len(),
                    columns: t.header.len(),
                    span: row.span.clone(),
                    header: t.header_span.clone(),
                });
                ok = false;
                continue;
            }
            let Some(r) = r else {
                ok = false;
                continue;
            };
            rows.push((r, row.label.span.clone()));
            for (cell, (c, _)) in row.cells.iter().zip(cols.clone()) {
                if let Cell::Term(id) = cell {
                    match self.term_of(&oterms, &oname, id) {
                        Some(k) => grid[r * cterms.len() + c] = Some(k),
                        None => ok = false,
                    }
                }
            }
        }
        if !ok {
            return None;
        }
        let (n0, n1) = (cx.system.inputs[0].terms.len(), cx.system.inputs[1].terms.len());
        let rules = matrix_rules((n0, n1), rp == 0, cterms.len(), &grid);
        Some(rules)
    }

    /// The checks of output `k`'s defuzzifier against its terms and operators; `span` is where
    /// the defuzzifier is set.
    fn check_defuzzifier(&mut self, cx: &Ctx, k: usize, span: Span) -> bool {
        let out = &cx.system.outputs[k];
        let name = out.name.clone();
        let blocks: Vec<&RuleBlock> = cx
            .system
            .blocks
            .iter()
            .filter(|b| b.rules.iter().any(|r| r.conclusions.iter().any(|c| c.output == k)))
            .collect();
        match out.defuzzifier {
            None => true,
            Some(Defuzzifier::Integral { kind, sampling }) => {
                // A `function` is a membership function of x here (as in fuzzylite); `constant`
                // and `linear` do not depend on x.
                if let Some(t) = out
                    .terms
                    .iter()
                    .find(|t| matches!(t.shape, Shape::Constant { .. } | Shape::Linear { .. }))
                {
                    self.report(FuzzyError::IntegralOnFunctions { output: name, term: t.name.clone(), span });
                    return false;
                }
                if !(out.lo.is_finite() && out.hi.is_finite()) {
                    self.report(FuzzyError::InfiniteRange { output: name, span });
                    return false;
                }
                if out.lo >= out.hi {
                    self.report(FuzzyError::EmptyRange { output: name, span });
                    return false;
                }
                if out.aggregation.is_none() {
                    let why = format!("output `{name}` has an integral defuzzifier but `aggregation none`");
                    self.report(FuzzyError::MissingOperator { key: "aggregation", why, span });
                    return false;
                }
                if blocks.iter().any(|b| b.implication.is_none()) {
                    let why = format!("a block concludes on `{name}`, which has an integral defuzzifier, but declares `implication none`");
                    self.report(FuzzyError::MissingOperator { key: "implication", why, span });
                    return false;
                }
                if sampling != Sampling::Exact {
                    return true;
                }
                let _ = kind;
                match crate::analysis::exact::support(&cx.system, k) {
                    Ok(()) => true,
                    Err(why) => {
                        self.report(FuzzyError::ExactNotSupported { output: name, why, span });
                        false
                    }
                }
            }
            Some(Defuzzifier::Weighted { .. }) => match crate::analysis::checks::weighted_terms(out) {
                Some(why) => {
                    self.report(FuzzyError::WeightedTerms { output: name, why: why.to_string(), span });
                    false
                }
                None => true,
            },
        }
    }
}

/// The IR's hedges.
fn hedges(hs: &[HedgeAst]) -> Vec<Hedge> {
    hs.iter()
        .map(|h| match h {
            HedgeAst::Not => Hedge::Not,
            HedgeAst::Very => Hedge::Very,
            HedgeAst::Somewhat => Hedge::Somewhat,
            HedgeAst::Extremely => Hedge::Extremely,
            HedgeAst::Seldom => Hedge::Seldom,
        })
        .collect()
}

/// The rules of a checked matrix in signature order: for each pair of the inputs' terms
/// (`n.0` × `n.1`, row-major), the cell's output term if the cell has one. `rows_first`: the
/// table's rows are the first input; `grid` is row-major over the table with `cols` columns.
fn matrix_rules(n: (usize, usize), rows_first: bool, cols: usize, grid: &[Option<usize>]) -> Vec<Rule> {
    let prop = |input: usize, term: usize| {
        Antecedent::Prop(Proposition { var: VarRef::Input(input), hedges: Vec::new(), term: Some(term) })
    };
    let mut rules = Vec::new();
    for i0 in 0..n.0 {
        for i1 in 0..n.1 {
            let (r, c) = if rows_first { (i0, i1) } else { (i1, i0) };
            if let Some(k) = grid[r * cols + c] {
                rules.push(Rule {
                    antecedent: Antecedent::And(Box::new(prop(0, i0)), Box::new(prop(1, i1))),
                    conclusions: vec![Conclusion { output: 0, hedges: Vec::new(), term: k }],
                    weight: 1.0,
                });
            }
        }
    }
    rules
}

/// The propositions of an antecedent, counted without recursion (its nesting is the parser's).
fn propositions(a: &AnteAst) -> usize {
    let (mut stack, mut n) = (vec![a], 0usize);
    while let Some(a) = stack.pop() {
        match a {
            AnteAst::Prop(_) => n += 1,
            AnteAst::And(xs, _) | AnteAst::Or(xs, _) => stack.extend(xs),
        }
    }
    n
}
