//! MATLAB's `.fis` text format: [`read`] (the files MATLAB writes, old and `Version=2.0`, and
//! fuzzylite's FIS extensions) and [`write`].
//!
//! # Reading
//! Sections `[System]`, `[Input<k>]`, `[Output<k>]`, `[Rules]`; one `Key=value` per line; `'`
//! quotes around strings; lines starting with `%` are comments, and so is text after `#` or
//! `//` (fuzzylite); blank lines ignored. Mapping, as fuzzylite's FisImporter does unless said:
//! - `[System]`: `Name`, the five methods; `Type` must be `mamdani` or `sugeno` and, like
//!   `Version`, `NumInputs`, `NumOutputs`, `NumRules`, is otherwise not used except that the
//!   counts, when given, must match the sections and rules. Method names: MATLAB's (`min`,
//!   `prod`, `max`, `probor`, `sum`, `centroid`, `bisector`, `mom`, `som`, `lom`, `wtaver`,
//!   `wtsum`), fuzzylite's extensions (`bounded_difference`, …) and fuzzylite class names.
//!   A missing method is `none`.
//! - MF types with MATLAB's parameter order, reordered to fuzzylite's (see `notes` §1/§8);
//!   MATLAB's `linsmf [a b]` = `Ramp a b`, `linzmf [a b]` = `Ramp b a`; fuzzylite's `rectmf`,
//!   `rampmf`, `cosinemf`, `spikemf`, `concavemf`, `binarymf`, `discretemf` and class names
//!   (`SemiEllipse`, `Arc`, …) in FLL order; a trailing extra parameter is the height. Parameters
//!   may be separated by spaces or commas.
//! - Extension keys `Enabled=0|1` (inputs, outputs), `Default=`, `LockPrevious=0|1`,
//!   `LockRange=0|1` (outputs).
//! - Rules `i1 … in, o1 … om (w) : c`: 0 = not mentioned, negative = `not`, fraction = hedge
//!   (.01 seldom, .05 somewhat, .2 very, .3 extremely, .4 very very, .99 any), `c` 1 = and,
//!   2 = or; one rule block, activation General. The weight is kept exactly (fuzzylite rounds it
//!   to 3 decimals).
//!
//! MATLAB semantics where fuzzylite's importer differs (the file came from MATLAB):
//! - integral defuzzifiers sample `linspace(min, max, 101)`: [`Sampling::Endpoints`]`(`
//!   [`MATLAB_SAMPLES`]`)` (fuzzylite: 1000 midpoints);
//! - every output's `default` is the midpoint of its range unless `Default=` says otherwise:
//!   MATLAB's evalfis returns the range midpoint when no rule fires ("No rules fired for
//!   Output k. Defuzzified output value set to its mean range value"), for Mamdani and, as far
//!   as we know, Sugeno systems;
//! - Sugeno systems (weighted defuzzifier): the block has no implication and the outputs no
//!   aggregation (a plain sum), i.e. MATLAB's per-rule Σ wᵢzᵢ (/ Σ wᵢ) whatever `ImpMethod` and
//!   `AggMethod` say; the weighted mode is `TakagiSugeno`;
//! - MF names are sanitised like FLL names; a name repeated within a variable (MATLAB allows it,
//!   rules use indices) gets a `_2`, `_3`… suffix and a `duplicate-term` warning (fuzzylite
//!   would send every rule to the first of them).
//!
//! Error codes: `missing-equals`, `unknown-section`, `key-outside-section`, `unknown-key`,
//! `duplicate-key`, `duplicate-section`, `missing-section`, `missing-key`, `count-mismatch`, `invalid-number`,
//! `invalid-flag`, `invalid-range`, `range-order`, `empty-range`, `unknown-method`, `unknown-type`,
//! `mf-syntax`, `mf-index`, `unknown-mf-type`, `mf-parameters`, `non-finite-parameter`,
//! `term-order`, `duplicate-variable`, `rule-syntax`, `rule-arity`, `rule-code`,
//! `rule-connector`, `empty-rule`, `invalid-weight`, `missing-conjunction`,
//! `missing-disjunction`, `type-defuzzifier`, `weighted-term-kind`, `no-output`; warning: `duplicate-term`.
//!
//! Refused as in every reader ([`crate::analysis::checks`]): a rule weight outside [0, 1] or NaN,
//! a file without an output, a weighted defuzzifier on terms that are not all constant/linear
//! or all monotonic; and, FIS only, a defuzzifier that does not fit `Type` (`wtaver`/`wtsum`
//! on a Mamdani system, an integral one on a Sugeno system: MATLAB refuses both), with the
//! `Type` line as the second place.
//!
//! # Writing
//! [`write`] gives `Version=2.0` files; it refuses ([`WriteError`]) what FIS cannot say:
//! several or disabled rule blocks, activations other than General, outputs that do not share
//! one aggregation and defuzzifier, integral sampling other than `Endpoints(101)`, weighted
//! modes other than TakagiSugeno, Mamdani blocks' operators on Sugeno systems, lock-range on
//! inputs, `Function` terms, rules on outputs (chaining), rules mixing `and` and `or`, a
//! variable twice in one rule, hedge combinations without a code. Propositions are written in
//! variable order. fuzzylite-only features (extension MF types, heights, the extension keys)
//! are written as fuzzylite writes them; MATLAB will not read those files.

use std::ops::Range;

use super::fll::{infinity_allowed, lines, make_shape, order_problem, parse_number, sanitize, Piece};
use crate::analysis::checks;
use crate::diag::Diagnostic;
use crate::ir::limits::Size;
use crate::ir::names;
use crate::ir::{
    Activation, Antecedent, Conclusion, Defuzzifier, Hedge, Input, IntegralKind, Output, Proposition, Rule,
    RuleBlock, SNorm, Sampling, Shape, System, TNorm, Term, VarRef, WeightedKind, WeightedMode,
};

pub use crate::ir::names::FIS_SAMPLES as MATLAB_SAMPLES;

fn tnorm(name: &str) -> Option<TNorm> {
    names::by_short(&names::TNORMS, name).or_else(|| names::by_long(&names::TNORMS, name))
}

fn snorm(name: &str) -> Option<SNorm> {
    names::by_short(&names::SNORMS, name).or_else(|| names::by_long(&names::SNORMS, name))
}

fn defuzzifier(name: &str) -> Option<Defuzzifier> {
    let integral = |kind| Defuzzifier::Integral { kind, sampling: Sampling::Endpoints(MATLAB_SAMPLES) };
    let weighted = |kind| Defuzzifier::Weighted { kind, mode: WeightedMode::TakagiSugeno };
    Some(match name {
        "centroid" | "Centroid" => integral(IntegralKind::Centroid),
        "bisector" | "Bisector" => integral(IntegralKind::Bisector),
        "mom" | "MeanOfMaximum" => integral(IntegralKind::MeanOfMaximum),
        "som" | "SmallestOfMaximum" => integral(IntegralKind::SmallestOfMaximum),
        "lom" | "LargestOfMaximum" => integral(IntegralKind::LargestOfMaximum),
        "wtaver" | "WeightedAverage" => weighted(WeightedKind::Average),
        "wtsum" | "WeightedSum" => weighted(WeightedKind::Sum),
        _ => return None,
    })
}

#[derive(Default)]
struct Var<'a> {
    section: Option<Range<usize>>,
    name: Option<(String, Range<usize>)>,
    range: Option<(f64, f64)>,
    num_mfs: Option<(usize, Range<usize>)>,
    terms: Vec<Term>,
    enabled: bool,
    lock_range: bool,
    lock_previous: bool,
    default: Option<f64>,
    seen: Vec<(String, Range<usize>)>,
    _p: std::marker::PhantomData<&'a ()>,
}

#[derive(Clone, Copy, PartialEq)]
enum Sec {
    None,
    System,
    Input(usize),
    Output(usize),
    Rules,
}

struct Reader<'a> {
    errors: Vec<Diagnostic>,
    warnings: Vec<Diagnostic>,
    sec: Sec,
    name: String,
    methods: [Option<(&'a str, Range<usize>)>; 5],
    /// `Type` (`mamdani`, `sugeno`) and where it is written.
    kind: Option<(&'a str, Range<usize>)>,
    counts: [Option<(usize, Range<usize>)>; 3],
    system_seen: Vec<(String, Range<usize>)>,
    system_at: Option<Range<usize>>,
    rules_at: Option<Range<usize>>,
    inputs: Vec<Var<'a>>,
    outputs: Vec<Var<'a>>,
    rules: Vec<Piece<'a>>,
    /// Membership functions read so far, of every variable ([`Size::Terms`]).
    terms: usize,
    /// A size limit was reached ([`checks::size`]): the rest of the file is not read.
    full: bool,
}

fn err(
    code: &'static str,
    msg: impl Into<String>,
    span: Range<usize>,
    label: &str,
    hint: &str,
) -> Diagnostic {
    Diagnostic::error(code, msg, span, label).with_hint(hint)
}

fn number(p: Piece<'_>) -> Result<f64, Box<Diagnostic>> {
    let lower = p.text.to_ascii_lowercase();
    let t = match lower.as_str() {
        "nan" | "inf" | "-inf" | "+inf" => lower.as_str(),
        _ => p.text,
    };
    parse_number(t).ok_or_else(|| {
        Box::new({
            let span = if p.text.is_empty() { p.end_span() } else { p.span() };
            err(
                "invalid-number",
                format!("expected a number, found `{}`", p.text),
                span,
                "not a number",
                "numbers are written like `1`, `-0.5`, `1e-3`, `Inf`, `-Inf`, `NaN`",
            )
        })
    })
}

fn unquote(p: Piece<'_>) -> Piece<'_> {
    let p = p.trim();
    if p.text.len() >= 2 && p.text.starts_with('\'') && p.text.ends_with('\'') {
        p.slice(1..p.text.len() - 1)
    } else {
        p
    }
}

/// Reads a FIS file: the system, or every error found. Warnings are dropped;
/// [`read_with_warnings`] returns them.
pub fn read(text: &str) -> Result<System, Vec<Diagnostic>> {
    read_with_warnings(text).map(|(s, _)| s).map_err(|e| e.into_iter().filter(Diagnostic::is_error).collect())
}

/// Reads a FIS file: the system and the warnings (`duplicate-term`), or every error and warning.
pub fn read_with_warnings(text: &str) -> Result<(System, Vec<Diagnostic>), Vec<Diagnostic>> {
    let mut r = Reader {
        errors: Vec::new(),
        warnings: Vec::new(),
        sec: Sec::None,
        name: String::new(),
        methods: Default::default(),
        kind: None,
        counts: Default::default(),
        system_seen: Vec::new(),
        system_at: None,
        rules_at: None,
        inputs: Vec::new(),
        outputs: Vec::new(),
        rules: Vec::new(),
        terms: 0,
        full: false,
    };
    for line in lines(text) {
        r.line(line);
        if r.full {
            return Err(r.errors);
        }
    }
    let system = r.finish(text);
    match system {
        Some(s) if r.errors.is_empty() => Ok((s, r.warnings)),
        _ => {
            r.errors.extend(r.warnings);
            r.errors.sort_by_key(|d| d.span.start);
            Err(r.errors)
        }
    }
}

impl<'a> Reader<'a> {
    fn line(&mut self, line: Piece<'a>) {
        let mut content = line.trim();
        if content.text.starts_with('%') {
            return;
        }
        for marker in ["#", "//"] {
            if let Some(i) = content.text.find(marker) {
                content = content.slice(0..i);
            }
        }
        let content = content.trim();
        if content.text.is_empty() {
            return;
        }
        if content.text.starts_with('[') && content.text.ends_with(']') && !content.text.contains('=') {
            self.section(content);
            return;
        }
        if self.sec == Sec::Rules {
            if self.counted(Size::Rules, self.rules.len() + 1, content.span()) {
                self.rules.push(content);
            }
            return;
        }
        let Some(eq) = content.text.find('=') else {
            self.errors.push(err(
                "missing-equals",
                format!("expected `Key=value`, found `{}`", content.text),
                content.span(),
                "no `=` in this line",
                "every line of a FIS section is `Key=value`; rules go in `[Rules]`",
            ));
            return;
        };
        let key = content.slice(0..eq).trim();
        let value = content.slice(eq + 1..content.text.len()).trim();
        self.key(key, value);
    }

    /// True if `n` items of `what` are within their limit ([`checks::size`]); else the refusal at
    /// `span`, and the reader stops.
    fn counted(&mut self, what: Size, n: usize, span: Range<usize>) -> bool {
        if let Err(r) = checks::size(what, n) {
            self.errors.push(r.at(span));
            self.full = true;
        }
        !self.full
    }

    fn section(&mut self, p: Piece<'a>) {
        let name = &p.text[1..p.text.len() - 1];
        let index = |prefix: &str| -> Option<usize> {
            let n = name.strip_prefix(prefix)?;
            if n.is_empty() || !n.bytes().all(|b| b.is_ascii_digit()) || n.len() > 3 {
                return None;
            }
            n.parse::<usize>().ok().filter(|&k| k >= 1)
        };
        let dup = |this: &mut Self, first: Option<Range<usize>>| {
            if let Some(first) = first {
                this.errors.push(
                    err(
                        "duplicate-section",
                        format!("`{}` appears twice", p.text),
                        p.span(),
                        "again here",
                        "give each section once",
                    )
                    .with_secondary(first, "first here"),
                );
                true
            } else {
                false
            }
        };
        if name == "System" {
            if !dup(self, self.system_at.clone()) {
                self.system_at = Some(p.span());
            }
            self.sec = Sec::System;
        } else if name == "Rules" {
            if !dup(self, self.rules_at.clone()) {
                self.rules_at = Some(p.span());
            }
            self.sec = Sec::Rules;
        } else if let Some(k) = index("Input").or_else(|| index("Output")) {
            let output = name.starts_with('O');
            let (ins, outs) = (self.inputs.len(), self.outputs.len());
            let n = if output { ins + outs.max(k) } else { ins.max(k) + outs };
            if !self.counted(Size::Variables, n, p.span()) {
                return;
            }
            let vars = if output { &mut self.outputs } else { &mut self.inputs };
            while vars.len() < k {
                vars.push(Var { enabled: true, ..Var::default() });
            }
            let first = vars[k - 1].section.clone();
            if !dup(self, first) {
                let vars = if output { &mut self.outputs } else { &mut self.inputs };
                vars[k - 1].section = Some(p.span());
            }
            self.sec = if output { Sec::Output(k - 1) } else { Sec::Input(k - 1) };
        } else {
            self.errors.push(err(
                "unknown-section",
                format!("unknown section `{}`", p.text),
                p.span(),
                "not a FIS section",
                "the sections are `[System]`, `[Input1]`…, `[Output1]`…, `[Rules]`",
            ));
            self.sec = Sec::None;
        }
    }

    fn key(&mut self, key: Piece<'a>, value: Piece<'a>) {
        match self.sec {
            Sec::None | Sec::Rules => {
                self.errors.push(err(
                    "key-outside-section",
                    format!("`{}` outside a section", key.text),
                    key.span(),
                    "not in a section",
                    "a FIS file starts with `[System]`; keys belong to `[System]`, `[Input<k>]` or `[Output<k>]`",
                ));
            }
            Sec::System => self.system_key(key, value),
            Sec::Input(i) => self.var_key(false, i, key, value),
            Sec::Output(i) => self.var_key(true, i, key, value),
        }
    }

    fn once(seen: &mut Vec<(String, Range<usize>)>, key: Piece<'_>) -> Option<Diagnostic> {
        if let Some((_, first)) = seen.iter().find(|(k, _)| k == key.text) {
            return Some(
                err(
                    "duplicate-key",
                    format!("`{}` is given twice in this section", key.text),
                    key.span(),
                    "again here",
                    "give each key once per section",
                )
                .with_secondary(first.clone(), "first here"),
            );
        }
        seen.push((key.text.to_string(), key.span()));
        None
    }

    fn count(&mut self, value: Piece<'a>) -> Option<usize> {
        match number(value) {
            Ok(v) if v >= 0.0 && v.fract() == 0.0 && v < 1e9 => Some(v as usize),
            Ok(_) => {
                self.errors.push(err(
                    "invalid-number",
                    format!("`{}` is not a count", value.text),
                    value.span(),
                    "expected a whole number ≥ 0",
                    "counts are whole numbers, e.g. `NumInputs=2`",
                ));
                None
            }
            Err(d) => {
                self.errors.push(*d);
                None
            }
        }
    }

    fn system_key(&mut self, key: Piece<'a>, value: Piece<'a>) {
        if let Some(d) = Self::once(&mut self.system_seen, key) {
            self.errors.push(d);
            return;
        }
        let v = unquote(value);
        let method = |i: usize| i;
        match key.text {
            "Name" => self.name = v.text.to_string(),
            "Type" => {
                self.kind = Some((v.text, key.start..v.start + v.text.len()));
                if !matches!(v.text, "mamdani" | "sugeno") {
                    self.errors.push(err(
                        "unknown-type",
                        format!("unknown FIS type `{}`", v.text),
                        v.span(),
                        "not a type-1 FIS type",
                        "`Type` is `'mamdani'` or `'sugeno'` (type-2 systems are not supported)",
                    ));
                }
            }
            "Version" => {}
            "NumInputs" | "NumOutputs" | "NumRules" => {
                let i = match key.text {
                    "NumInputs" => 0,
                    "NumOutputs" => 1,
                    _ => 2,
                };
                if let Some(n) = self.count(value) {
                    self.counts[i] = Some((n, value.span()));
                }
            }
            "AndMethod" => self.methods[method(0)] = Some((v.text, v.span())),
            "OrMethod" => self.methods[1] = Some((v.text, v.span())),
            "ImpMethod" => self.methods[2] = Some((v.text, v.span())),
            "AggMethod" => self.methods[3] = Some((v.text, v.span())),
            "DefuzzMethod" => self.methods[4] = Some((v.text, v.span())),
            _ => self.errors.push(err(
                "unknown-key",
                format!("unknown key `{}` in `[System]`", key.text),
                key.span(),
                "unknown here",
                "the keys of `[System]` are Name, Type, Version, NumInputs, NumOutputs, NumRules, AndMethod, \
                 OrMethod, ImpMethod, AggMethod, DefuzzMethod",
            )),
        }
    }

    fn flag(&mut self, value: Piece<'a>) -> Option<bool> {
        match unquote(value).text {
            "0" | "false" => Some(false),
            "1" | "true" => Some(true),
            _ => {
                self.errors.push(err(
                    "invalid-flag",
                    format!("expected `0` or `1`, found `{}`", value.text),
                    value.span(),
                    "not a flag",
                    "the flags `Enabled`, `LockPrevious`, `LockRange` are `0` or `1`",
                ));
                None
            }
        }
    }

    fn var_key(&mut self, output: bool, i: usize, key: Piece<'a>, value: Piece<'a>) {
        let seen = if output { &mut self.outputs[i].seen } else { &mut self.inputs[i].seen };
        if let Some(d) = Self::once(seen, key) {
            self.errors.push(d);
            return;
        }
        let mf_index =
            key.text.strip_prefix("MF").filter(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()));
        let set_flag = |this: &mut Self, f: &dyn Fn(&mut Var<'a>, bool)| {
            if let Some(b) = this.flag(value) {
                let var = if output { &mut this.outputs[i] } else { &mut this.inputs[i] };
                f(var, b);
            }
        };
        match key.text {
            "Name" => {
                let v = unquote(value);
                let var = if output { &mut self.outputs[i] } else { &mut self.inputs[i] };
                var.name = Some((sanitize(v.text), if v.text.is_empty() { value.span() } else { v.span() }));
            }
            "Range" => self.range(output, i, value),
            "NumMFs" => {
                if let Some(n) = self.count(value) {
                    let var = if output { &mut self.outputs[i] } else { &mut self.inputs[i] };
                    var.num_mfs = Some((n, value.span()));
                }
            }
            "Enabled" => set_flag(self, &|v, b| v.enabled = b),
            "LockRange" if output => set_flag(self, &|v, b| v.lock_range = b),
            "LockPrevious" if output => set_flag(self, &|v, b| v.lock_previous = b),
            "Default" if output => match number(unquote(value)) {
                Ok(d) => self.outputs[i].default = Some(d),
                Err(d) => self.errors.push(*d),
            },
            _ if mf_index.is_some() => self.mf(output, i, key, mf_index.unwrap_or(""), value),
            _ => self.errors.push(err(
                "unknown-key",
                format!(
                    "unknown key `{}` in `[{}{}]`",
                    key.text,
                    if output { "Output" } else { "Input" },
                    i + 1
                ),
                key.span(),
                "unknown here",
                if output {
                    "the keys of an output are Name, Range, NumMFs, MF<k>, and fuzzylite's Enabled, Default, \
                     LockPrevious, LockRange"
                } else {
                    "the keys of an input are Name, Range, NumMFs, MF<k>, and fuzzylite's Enabled"
                },
            )),
        }
    }

    fn range(&mut self, output: bool, i: usize, value: Piece<'a>) {
        let inner = value.text.strip_prefix('[').and_then(|t| t.strip_suffix(']'));
        let words = match inner {
            Some(_) => split_params(value.slice(1..value.text.len() - 1)),
            None => Vec::new(),
        };
        if words.len() != 2 {
            let span = if value.text.is_empty() { value.end_span() } else { value.span() };
            self.errors.push(err(
                "invalid-range",
                format!("a range is `[min max]`, found `{}`", value.text),
                span,
                "expected two numbers in brackets",
                "write e.g. `Range=[0 10]`",
            ));
            return;
        }
        let (lo, hi) = match (number(words[0]), number(words[1])) {
            (Ok(a), Ok(b)) => (a, b),
            (a, b) => {
                self.errors.extend(a.err().map(|d| *d));
                self.errors.extend(b.err().map(|d| *d));
                return;
            }
        };
        if let Err(r) = checks::range(lo, hi, "Range=[min max]") {
            self.errors.push(r.at(value.span()));
            return;
        }
        let var = if output { &mut self.outputs[i] } else { &mut self.inputs[i] };
        var.range = Some((lo, hi));
    }

    fn mf(&mut self, output: bool, i: usize, key: Piece<'a>, index: &str, value: Piece<'a>) {
        let n_terms = if output { self.outputs[i].terms.len() } else { self.inputs[i].terms.len() };
        if index.parse::<usize>().ok() != Some(n_terms + 1) {
            self.errors.push(err(
                "mf-index",
                format!("expected `MF{}` here, found `{}`", n_terms + 1, key.text),
                key.span(),
                "out of sequence",
                "number the membership functions MF1, MF2, … in order",
            ));
            return;
        }
        if !self.counted(Size::TermsPerVariable, n_terms + 1, key.span())
            || !self.counted(Size::Terms, self.terms + 1, key.span())
        {
            return;
        }
        self.terms += 1;
        // A placeholder keeps the later MFs' indices (and the rules' codes) right when this one
        // fails; it is replaced below, and never escapes since any error fails the whole read.
        let placeholder = Term { name: String::new(), shape: Shape::Constant { value: 0.0 }, height: 1.0 };
        if output {
            self.outputs[i].terms.push(placeholder);
        } else {
            self.inputs[i].terms.push(placeholder);
        }
        let hint = "a membership function is `MF<k>='name':'type',[p1 p2 …]`";
        // 'name':'type',[params]
        let Some(colon) = value.text.find(':') else {
            self.errors.push(err(
                "mf-syntax",
                "no `:` between the name and the type",
                value.span(),
                "expected `:`",
                hint,
            ));
            return;
        };
        let name = unquote(value.slice(0..colon));
        let rest = value.slice(colon + 1..value.text.len());
        let Some(comma) = rest.text.find(',') else {
            self.errors.push(err(
                "mf-syntax",
                "no `,` between the type and the parameters",
                rest.span(),
                "expected `,`",
                hint,
            ));
            return;
        };
        let ty = unquote(rest.slice(0..comma));
        let params = rest.slice(comma + 1..rest.text.len()).trim();
        let Some(inner) = params.text.strip_prefix('[').and_then(|t| t.strip_suffix(']')).map(|t| t.len())
        else {
            let span = if params.text.is_empty() { params.end_span() } else { params.span() };
            self.errors.push(err(
                "mf-syntax",
                "the parameters must be in brackets",
                span,
                "expected `[…]`",
                hint,
            ));
            return;
        };
        let words = split_params(params.slice(1..1 + inner));
        let mut nums = Vec::new();
        for w in &words {
            match number(*w) {
                Ok(v) => nums.push(v),
                Err(d) => {
                    self.errors.push(*d);
                    return;
                }
            }
        }
        let Some(shape) = self.shape(ty, &nums, &words, params) else { return };
        let var = if output { &mut self.outputs[i] } else { &mut self.inputs[i] };
        let (name_s, warning) = unique_term_name(&var.terms[..var.terms.len() - 1], name);
        self.warnings.extend(warning);
        var.terms.pop();
        var.terms.push(Term { name: name_s, shape: shape.0, height: shape.1 });
    }

    fn shape(
        &mut self,
        ty: Piece<'a>,
        nums: &[f64],
        words: &[Piece<'a>],
        params: Piece<'a>,
    ) -> Option<(Shape, f64)> {
        let count_err = |this: &mut Self, want: String| {
            this.errors.push(err(
                "mf-parameters",
                format!("`{}` takes {want}, found {}", ty.text, nums.len()),
                params.span(),
                "wrong number of parameters",
                &format!("give `{}` {want}", ty.text),
            ));
        };
        let (shape, height, class) = match ty.text {
            "constant" | "Constant" => {
                if nums.len() != 1 {
                    count_err(self, "one value".into());
                    return None;
                }
                (Shape::Constant { value: nums[0] }, 1.0, "Constant")
            }
            "linear" | "Linear" => (Shape::Linear { coefficients: nums.to_vec() }, 1.0, "Linear"),
            "discretemf" | "Discrete" => {
                if nums.len() < 2 {
                    count_err(self, "at least one point `x y`".into());
                    return None;
                }
                let h = if nums.len() % 2 == 1 { nums[nums.len() - 1] } else { 1.0 };
                (
                    Shape::Discrete { points: nums.chunks_exact(2).map(|c| (c[0], c[1])).collect() },
                    h,
                    "Discrete",
                )
            }
            t => {
                let Some((class, perm)) = names::fis_mf_type(t) else {
                    self.errors.push(err(
                        "unknown-mf-type",
                        format!("unknown membership function type `{t}`"),
                        ty.span(),
                        "not a known type",
                        "the types are trimf trapmf gaussmf gauss2mf gbellmf sigmf dsigmf psigmf zmf smf pimf \
                         linsmf linzmf constant linear, fuzzylite's rectmf rampmf cosinemf spikemf concavemf \
                         binarymf discretemf, and fuzzylite class names (MATLAB custom functions cannot be read)",
                    ));
                    return None;
                };
                let k = perm.len();
                if nums.len() != k && nums.len() != k + 1 {
                    count_err(self, format!("{k} parameters"));
                    return None;
                }
                let fll: Vec<f64> = perm.iter().map(|&j| nums[j]).collect();
                let h = if nums.len() == k + 1 { nums[k] } else { 1.0 };
                (make_shape(class, &fll)?, h, class)
            }
        };
        self.check_shape(ty, &shape, height, class, words, params)?;
        Some((shape, height))
    }

    /// A read shape's parameters finite (but the documented infinite ends), its height finite and
    /// its points in order; otherwise one diagnostic.
    fn check_shape(
        &mut self,
        ty: Piece<'a>,
        shape: &Shape,
        height: f64,
        class: &str,
        words: &[Piece<'a>],
        params: Piece<'a>,
    ) -> Option<()> {
        // Finite parameters, except the documented infinite ends (indices in FIS order → the
        // checks are on the FLL order, so map back through the shape's own parameters).
        let fll_params = names::shape_params(shape);
        let n = fll_params.len() + usize::from(height.to_bits() != 1.0f64.to_bits());
        for (j, v) in fll_params.iter().enumerate() {
            let allowed = infinity_allowed(class, j, n);
            let fine = v.is_finite()
                || (allowed == -1 && *v == f64::NEG_INFINITY)
                || (allowed == 1 && *v == f64::INFINITY)
                || (allowed == 2 && v.is_infinite());
            if !fine {
                let at = words.iter().find(|w| number(**w).is_ok_and(|x| x.to_bits() == v.to_bits()));
                self.errors.push(err(
                    "non-finite-parameter",
                    format!("`{}` cannot take `{}` here", ty.text, names::number(*v)),
                    at.map_or_else(|| params.span(), |w| w.span()),
                    "not a finite number",
                    "parameters must be finite, except a triangle's or trapezoid's outer ends (-Inf on the left, \
                     Inf on the right) and a binary's direction",
                ));
                return None;
            }
        }
        if !height.is_finite() {
            self.errors.push(err(
                "non-finite-parameter",
                format!("the height of `{}` must be finite", ty.text),
                words.last().map_or_else(|| params.span(), |w| w.span()),
                "not a finite number",
                "the optional last parameter is the height (fuzzylite); make it finite",
            ));
            return None;
        }
        if let Some((_, msg)) = order_problem(shape) {
            self.errors.push(err(
                "term-order",
                msg,
                params.span(),
                "out of order",
                "sort the points in ascending order",
            ));
            return None;
        }
        Some(())
    }

    fn finish(&mut self, text: &str) -> Option<System> {
        self.check_system_section(text);
        let mut system = System {
            name: self.name.clone(),
            inputs: Vec::new(),
            outputs: Vec::new(),
            blocks: Vec::new(),
            semantics: crate::ir::Semantics::MATLAB,
        };
        let decls = self.variables(&mut system, text);
        self.check_counts(&system);
        let (t, s, defuzz) = self.methods();
        let weighted = matches!(defuzz, Some(Defuzzifier::Weighted { .. }));
        self.set_defuzzifier(&mut system, &decls, defuzz, if weighted { None } else { s[1] });
        self.check_defuzzifier(&system, defuzz);
        let block = self.rule_block(&system, t, s, weighted);
        system.blocks.push(block);
        // Only when nothing else is wrong: an output section that failed to read is not pushed.
        if let (true, Err(r)) = (self.errors.is_empty(), checks::system(&system)) {
            let at = self.system_at.clone().unwrap_or(0..text.len().min(1));
            self.errors.push(r.at(at));
        }
        Some(system)
    }

    /// The defuzzifier must be one of the system's type (MATLAB: `wtaver`/`wtsum` for Sugeno,
    /// the integral ones for Mamdani), and a weighted one must fit the terms of every output
    /// (`analysis::checks::weighted_terms`). One diagnostic: a type mismatch hides the terms.
    fn check_defuzzifier(&mut self, system: &System, defuzz: Option<Defuzzifier>) {
        let Some((_, at)) = self.methods[4].clone() else { return };
        let weighted = matches!(defuzz, Some(Defuzzifier::Weighted { .. }));
        if let Some((kind, kind_at)) = self.kind.clone() {
            let fits = match kind {
                "mamdani" => !weighted,
                "sugeno" => weighted,
                _ => true,
            };
            if !fits {
                let (want, hint) = if weighted {
                    ("an integral defuzzifier", "a Mamdani system defuzzifies with centroid, bisector, mom, som or lom; a weighted average of its membership functions is not defined (write `Type='sugeno'` with constant or linear output MFs for that)")
                } else {
                    ("a weighted defuzzifier", "a Sugeno system defuzzifies with wtaver or wtsum over constant or linear output MFs; write `Type='mamdani'` for an integral defuzzifier")
                };
                self.errors.push(
                    err(
                        "type-defuzzifier",
                        format!(
                            "a `{kind}` system needs {want}, not `{}`",
                            self.methods[4].as_ref().map_or("", |m| m.0)
                        ),
                        at,
                        "does not fit the type",
                        hint,
                    )
                    .with_secondary(kind_at, "the type"),
                );
                return;
            }
        }
        for o in &system.outputs {
            if let Some(why) = checks::weighted_terms(o) {
                let r = checks::weighted_refusal(o, why);
                self.errors.push(r.at(at.clone()));
                return;
            }
        }
    }

    /// The `[System]` section must be there.
    fn check_system_section(&mut self, text: &str) {
        if self.system_at.is_none() {
            self.errors.push(err(
                "missing-section",
                "the file has no `[System]` section",
                0..text.len().min(1),
                "expected `[System]`",
                "a FIS file starts with `[System]`, `Name=…`, `Type=…`, the methods",
            ));
        }
    }

    /// Every `[InputK]` and `[OutputK]` section into `system` (each present, named, with a range);
    /// returns every variable's name and where it is declared.
    fn variables(&mut self, system: &mut System, text: &str) -> Vec<(String, Range<usize>)> {
        let eof = text.len()..text.len();
        let mut decls: Vec<(String, Range<usize>)> = Vec::new();
        for output in [false, true] {
            let vars = std::mem::take(if output { &mut self.outputs } else { &mut self.inputs });
            let what = if output { "Output" } else { "Input" };
            for (k, v) in vars.into_iter().enumerate() {
                let Some(sec) = v.section.clone() else {
                    self.errors.push(err(
                        "missing-section",
                        format!("`[{what}{}]` is missing", k + 1),
                        eof.clone(),
                        "expected here or earlier",
                        "number the sections without gaps: [Input1], [Input2], …",
                    ));
                    continue;
                };
                let (name, at) = v.name.clone().unwrap_or_else(|| ("_".to_string(), sec.clone()));
                if v.name.is_none() {
                    self.errors.push(err(
                        "missing-key",
                        format!("`[{what}{}]` has no `Name`", k + 1),
                        sec.clone(),
                        "no name",
                        "add `Name='…'`",
                    ));
                }
                if let Some((_, first)) = decls.iter().find(|(n, _)| *n == name) {
                    let written = |s: &Range<usize>| text.get(s.clone()).unwrap_or("").trim_matches('\'');
                    let d = checks::duplicate_variable(
                        &name,
                        [written(first), written(&at)],
                        at.clone(),
                        first.clone(),
                    );
                    self.errors.push(d);
                }
                decls.push((name.clone(), at));
                let Some((lo, hi)) = v.range else {
                    self.errors.push(err(
                        "missing-key",
                        format!("`[{what}{}]` has no `Range`", k + 1),
                        sec.clone(),
                        "no range",
                        "add `Range=[min max]`",
                    ));
                    continue;
                };
                if let Some((n, span)) = v.num_mfs.clone() {
                    if n != v.terms.len() {
                        self.errors.push(err(
                            "count-mismatch",
                            format!("`NumMFs` says {n}, but {} are given", v.terms.len()),
                            span,
                            "does not match",
                            "make `NumMFs` the number of MF<k> lines",
                        ));
                    }
                }
                if output {
                    system.outputs.push(Output {
                        name,
                        lo,
                        hi,
                        enabled: v.enabled,
                        lock_range: v.lock_range,
                        lock_previous: v.lock_previous,
                        default: v.default.unwrap_or(0.5 * (lo + hi)),
                        aggregation: None,
                        defuzzifier: None,
                        terms: v.terms,
                    });
                } else {
                    system.inputs.push(Input {
                        name,
                        lo,
                        hi,
                        enabled: v.enabled,
                        lock_range: false,
                        terms: v.terms,
                    });
                }
            }
        }
        decls
    }

    /// `NumInputs` and `NumOutputs` match the sections given.
    fn check_counts(&mut self, system: &System) {
        for (i, n) in [(0, system.inputs.len()), (1, system.outputs.len())] {
            if let Some((want, span)) = self.counts[i].clone() {
                if want != n {
                    self.errors.push(err(
                        "count-mismatch",
                        format!("the count says {want}, but {n} sections are given"),
                        span,
                        "does not match",
                        "make the count the number of sections",
                    ));
                }
            }
        }
    }

    /// The `[System]` methods: the T-norms (and, implication), the S-norms (or, aggregation) and
    /// the defuzzifier; an unknown one is an error.
    #[allow(clippy::type_complexity, reason = "the three method slots, in the file's order")]
    fn methods(&mut self) -> ([Option<TNorm>; 2], [Option<SNorm>; 2], Option<Defuzzifier>) {
        let method_err = |this: &mut Self, name: &str, span: Range<usize>, what: &str| {
            this.errors.push(err(
                "unknown-method",
                format!("unknown {what} `{name}`"),
                span,
                "unknown method",
                "the methods are min prod (and, implication), max probor sum (or, aggregation), centroid \
                 bisector mom som lom wtaver wtsum (defuzzification), fuzzylite's extensions such as \
                 einstein_product, and fuzzylite class names; MATLAB custom functions cannot be read",
            ));
        };
        let mut t = [None, None];
        for (slot, idx) in [(0usize, 0usize), (1, 2)] {
            if let Some((name, span)) = self.methods[idx].clone() {
                match tnorm(name) {
                    Some(v) => t[slot] = Some(v),
                    None => method_err(self, name, span, "T-norm"),
                }
            }
        }
        let mut s = [None, None];
        for (slot, idx) in [(0usize, 1usize), (1, 3)] {
            if let Some((name, span)) = self.methods[idx].clone() {
                match snorm(name) {
                    Some(v) => s[slot] = Some(v),
                    None => method_err(self, name, span, "S-norm"),
                }
            }
        }
        let mut defuzz = None;
        if let Some((name, span)) = self.methods[4].clone() {
            match defuzzifier(name) {
                Some(d) => defuzz = Some(d),
                None => method_err(self, name, span, "defuzzifier"),
            }
        }
        (t, s, defuzz)
    }

    /// Every output gets the defuzzifier and the aggregation; an integral defuzzifier needs a
    /// non-empty range.
    fn set_defuzzifier(
        &mut self,
        system: &mut System,
        decls: &[(String, Range<usize>)],
        defuzz: Option<Defuzzifier>,
        aggregation: Option<SNorm>,
    ) {
        for o in &mut system.outputs {
            o.defuzzifier = defuzz;
            o.aggregation = aggregation;
            if matches!(defuzz, Some(Defuzzifier::Integral { .. })) && o.lo >= o.hi {
                let at = decls
                    .iter()
                    .rev()
                    .find(|(n, _)| *n == o.name)
                    .map(|(_, at)| at.clone())
                    .unwrap_or_default();
                self.errors.push(err(
                    "empty-range",
                    format!(
                        "output `{}` has an empty range, which an integral defuzzifier cannot sample",
                        o.name
                    ),
                    at,
                    "empty range",
                    "give the output a range `[min max]` with min < max",
                ));
            }
        }
    }

    /// The one rule block: the methods and every `[Rules]` line; `NumRules` must match.
    fn rule_block(
        &mut self,
        system: &System,
        t: [Option<TNorm>; 2],
        s: [Option<SNorm>; 2],
        weighted: bool,
    ) -> RuleBlock {
        let mut block = RuleBlock {
            name: String::new(),
            enabled: true,
            conjunction: t[0],
            disjunction: s[0],
            implication: if weighted { None } else { t[1] },
            activation: Activation::General,
            rules: Vec::new(),
        };
        for line in std::mem::take(&mut self.rules) {
            if let Some(rule) = self.rule(system, &block, line) {
                block.rules.push(rule);
            }
        }
        if let Some((want, span)) = self.counts[2].clone() {
            let n = block.rules.len();
            if want != n && self.errors.is_empty() {
                self.errors.push(err(
                    "count-mismatch",
                    format!("`NumRules` says {want}, but {n} rules are given"),
                    span,
                    "does not match",
                    "make `NumRules` the number of lines in `[Rules]`",
                ));
            }
        }
        block
    }

    fn rule(&mut self, system: &System, block: &RuleBlock, line: Piece<'a>) -> Option<Rule> {
        let hint =
            "a rule is `i1 … in, o1 … om (weight) : connector` (MF indices, 0 = not mentioned, negative = \
                    not; connector 1 = and, 2 = or)";
        let Some(comma) = line.text.find(',') else {
            self.errors.push(err(
                "rule-syntax",
                "no `,` between the input and the output codes",
                line.span(),
                "expected `,`",
                hint,
            ));
            return None;
        };
        let Some(colon) = line.text.find(':').filter(|&c| c > comma) else {
            self.errors.push(err(
                "rule-syntax",
                "no `:` before the connector",
                line.end_span(),
                "expected `: <connector>`",
                hint,
            ));
            return None;
        };
        let ins = line.slice(0..comma);
        let mid = line.slice(comma + 1..colon);
        let conn = line.slice(colon + 1..line.text.len()).trim();
        let (outs, weight) = self.rule_weight(mid, hint)?;
        let in_codes = split_params(ins);
        let out_codes = split_params(outs);
        for (codes, n, what, span) in [
            (&in_codes, system.inputs.len(), "input", ins.span()),
            (&out_codes, system.outputs.len(), "output", outs.span()),
        ] {
            if codes.len() != n {
                self.errors.push(err(
                    "rule-arity",
                    format!("expected {n} {what} code(s), found {}", codes.len()),
                    span,
                    "wrong number of codes",
                    hint,
                ));
                return None;
            }
        }
        let or = self.rule_connector(conn, hint)?;
        let mut props = Vec::new();
        for (i, w) in in_codes.iter().enumerate() {
            let (term, hedges) = self.code(*w, system.inputs[i].terms.len(), true)?;
            if let Some(term) = term {
                props.push(Antecedent::Prop(Proposition { var: VarRef::Input(i), hedges, term }));
            }
        }
        let mut conclusions = Vec::new();
        for (i, w) in out_codes.iter().enumerate() {
            let (term, hedges) = self.code(*w, system.outputs[i].terms.len(), false)?;
            if let Some(Some(term)) = term {
                conclusions.push(Conclusion { output: i, hedges, term });
            }
        }
        if props.is_empty() || conclusions.is_empty() {
            let what = if props.is_empty() { "input" } else { "output" };
            self.errors.push(err(
                "empty-rule",
                format!("every {what} code of this rule is 0"),
                line.span(),
                "empty rule",
                "a rule needs at least one input and one output code ≠ 0 (fuzzylite would silently drop it)",
            ));
            return None;
        }
        if let Err(r) = checks::rule_propositions(props.len()) {
            self.errors.push(r.at(line.span()));
            return None;
        }
        if props.len() > 1 {
            self.connector_method(block, or, conn)?;
        }
        let mut it = props.into_iter();
        let first = it.next()?;
        let antecedent = it.fold(first, |acc, p| {
            if or {
                Antecedent::Or(Box::new(acc), Box::new(p))
            } else {
                Antecedent::And(Box::new(acc), Box::new(p))
            }
        });
        Some(Rule { antecedent, conclusions, weight })
    }

    /// A rule's connector: `1` (and, `false`) or `2` (or, `true`).
    fn rule_connector(&mut self, conn: Piece<'a>, hint: &str) -> Option<bool> {
        match conn.text {
            "1" => Some(false),
            "2" => Some(true),
            _ => {
                let span = if conn.text.is_empty() { conn.end_span() } else { conn.span() };
                self.errors.push(err(
                    "rule-connector",
                    format!("the connector must be 1 (and) or 2 (or), found `{}`", conn.text),
                    span,
                    "expected 1 or 2",
                    hint,
                ));
                None
            }
        }
    }

    /// A rule's `outputs (weight)` part: the output codes and the weight (1 when none is given).
    fn rule_weight(&mut self, mid: Piece<'a>, hint: &str) -> Option<(Piece<'a>, f64)> {
        match (mid.text.find('('), mid.text.rfind(')')) {
            (Some(o), Some(c)) if o < c && mid.text[c + 1..].trim().is_empty() => {
                let w = mid.slice(o + 1..c).trim();
                match number(w) {
                    Ok(v) => match checks::weight(v, w.text) {
                        Ok(v) => Some((mid.slice(0..o), v)),
                        Err(r) => {
                            self.errors.push(r.at(w.span()));
                            None
                        }
                    },
                    Err(_) => {
                        let span = if w.text.is_empty() { w.end_span() } else { w.span() };
                        self.errors.push(err(
                            "invalid-weight",
                            format!("`{}` is not a weight", w.text),
                            span,
                            "expected a number",
                            "the weight is a number in parentheses, e.g. `(1)`",
                        ));
                        None
                    }
                }
            }
            (None, None) => Some((mid, 1.0)),
            _ => {
                self.errors.push(err(
                    "rule-syntax",
                    "the weight must be `(w)` after the output codes",
                    mid.span(),
                    "expected `(weight)`",
                    hint,
                ));
                None
            }
        }
    }

    /// A rule that connects several propositions needs the system's method for its connector.
    fn connector_method(&mut self, block: &RuleBlock, or: bool, conn: Piece<'a>) -> Option<()> {
        let (missing, code, h) = if or {
            (
                block.disjunction.is_none(),
                "missing-disjunction",
                "give `[System]` an `OrMethod`, e.g. `OrMethod='max'`",
            )
        } else {
            (
                block.conjunction.is_none(),
                "missing-conjunction",
                "give `[System]` an `AndMethod`, e.g. `AndMethod='min'`",
            )
        };
        if missing {
            let span = if conn.text.is_empty() { conn.end_span() } else { conn.span() };
            self.errors.push(err(
                code,
                "this rule connects its propositions, but the system has no such method",
                span,
                "no method for this connector",
                h,
            ));
            return None;
        }
        Some(())
    }

    /// A rule code: `None` = 0 (not mentioned); `Some(None)` = `any`; `Some(Some(k))` = term k.
    #[allow(clippy::type_complexity)]
    fn code(
        &mut self,
        w: Piece<'a>,
        n_terms: usize,
        antecedent: bool,
    ) -> Option<(Option<Option<usize>>, Vec<Hedge>)> {
        let hint =
            "a code is the 1-based MF index, negative for `not`, with an optional hedge fraction: .01 \
                    seldom, .05 somewhat, .2 very, .3 extremely, .4 very very, .99 any (inputs only)";
        let v = match number(w) {
            Ok(v) if v.is_finite() && v.abs() < 1e9 => v,
            _ => {
                self.errors.push(err(
                    "rule-code",
                    format!("`{}` is not a rule code", w.text),
                    w.span(),
                    "not a code",
                    hint,
                ));
                return None;
            }
        };
        if v == 0.0 {
            return Some((None, Vec::new()));
        }
        let mut hedges = Vec::new();
        if v < 0.0 {
            hedges.push(Hedge::Not);
        }
        let a = v.abs();
        let k = a.trunc();
        let frac = a - k;
        let bad = |this: &mut Self, msg: String| {
            this.errors.push(err("rule-code", msg, w.span(), "invalid code", hint));
            None
        };
        if (frac - 0.99).abs() < 1e-6 {
            if !antecedent {
                return bad(self, format!("`{}`: `any` (.99) cannot be concluded", w.text));
            }
            return Some((Some(None), hedges));
        }
        if frac.abs() > 1e-6 {
            match names::FIS_HEDGE_CODES.iter().find(|(f, _)| (frac - f).abs() < 1e-6) {
                Some((_, h)) => hedges.extend_from_slice(h),
                None => return bad(self, format!("`{}` has no hedge fraction", w.text)),
            }
        }
        let k = k as usize;
        if k == 0 || k > n_terms {
            return bad(self, format!("`{}` names MF {k}, but the variable has {n_terms}", w.text));
        }
        Some((Some(Some(k - 1)), hedges))
    }
}

/// The numbers of a bracket or rule part, separated by spaces and/or commas.
/// The sanitised name of the membership function `name`, unique among the variable's `earlier`
/// terms: a name taken gets the first free `_2`, `_3`… suffix and a `duplicate-term` warning.
fn unique_term_name(earlier: &[Term], name: Piece<'_>) -> (String, Option<Diagnostic>) {
    let base = sanitize(name.text);
    let taken: std::collections::HashSet<&str> = earlier.iter().map(|t| t.name.as_str()).collect();
    if !taken.contains(base.as_str()) {
        return (base, None);
    }
    let k = (2..).find(|k| !taken.contains(format!("{base}_{k}").as_str())).unwrap_or(2);
    let renamed = format!("{base}_{k}");
    let warning = Diagnostic::warning(
        "duplicate-term",
        format!("this variable already has a membership function named `{base}`: renamed `{renamed}`"),
        name.span(),
        "renamed",
    )
    .with_hint("term names must be unique; rename the membership function in MATLAB to choose the name");
    (renamed, Some(warning))
}

fn split_params(p: Piece<'_>) -> Vec<Piece<'_>> {
    p.split_by(|c| c.is_whitespace() || c == ',')
}
