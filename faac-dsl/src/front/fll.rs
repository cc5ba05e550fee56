//! fuzzylite's FLL text format: [`read`] (fuzzylite 6/7 and pyfuzzylite 8 files) and [`write`].
//!
//! # Reading
//! [`read`] returns the [`System`] or every error it found (each [`Diagnostic`] with a stable
//! code, the span of the offending text and a hint); [`read_with_warnings`] also returns the
//! warnings (only `duplicate-term`). Neither panics on any input.
//!
//! What is read, as fuzzylite reads it:
//! - one `key: value` per line, split at the first `:`; `#` starts a comment; blank lines and
//!   indentation are ignored; line ends `\n`, `\r\n` or `\r`;
//! - `Engine:` (and its `description:`), `InputVariable:`, `OutputVariable:`, `RuleBlock:` with
//!   every key of fuzzylite 6/7 and pyfuzzylite 8, and the legacy keys `accumulation:`
//!   (= `aggregation:`), `lock-valid:` (= `lock-previous:`) and `activation: <TNorm>`
//!   (= `implication:`); `description:` is accepted and dropped (the IR has no descriptions);
//! - variable and term names are reduced to `[A-Za-z0-9_.]` (other characters deleted; an empty
//!   name becomes `_`), as fuzzylite does; engine and rule-block names are kept as written;
//! - numbers in C++ stream syntax (`1`, `-0.5`, `.5`, `1e-3`) and exactly `nan`, `inf`,
//!   `-inf` (`+inf` too); booleans exactly `true` / `false`;
//! - every term class with fuzzylite's parameter order and the optional trailing height;
//!   `Function` formulas may name any variable of the file (resolved after the whole file);
//! - a bare integral defuzzifier samples [`DEFAULT_RESOLUTION`] midpoints (fuzzylite 7 and
//!   pyfuzzylite 8; fuzzylite 6 used 100), an explicit resolution `n` is `Midpoint(n)`.
//!
//! Where we are stricter than fuzzylite (each an error, see the codes below):
//! - a rule that does not parse is an error (fuzzylite logs it and keeps the rule unloaded,
//!   so it never fires — a silent change of the controller); so is a rule that names a
//!   variable declared below it (fuzzylite parses rules as it reads them), and a rule that uses
//!   `and` / `or` in a block without `conjunction` / `disjunction` (fuzzylite fails when the rule
//!   fires);
//! - keys given twice in one section (fuzzylite keeps the last), duplicate variable names
//!   (fuzzylite finds the first; duplicate *term* names only warn, see [`read_with_warnings`]), wrong parameter counts (fuzzylite ignores extra
//!   ones), NaN or infinite term parameters except the documented infinite ends
//!   (`Triangle` a = −∞ / c = +∞, `Trapezoid` a, b = −∞ / c, d = +∞, `Binary` direction),
//!   unsorted `Triangle` / `Trapezoid` / `Discrete` points, a range with min > max, an
//!   integral defuzzifier on an output whose range is not finite;
//! - the values [`crate::analysis::checks`] checks for every reader: a rule weight outside
//!   [0, 1] or NaN, a resolution that is not a whole number in [1, `ir::limits::MAX_SAMPLES`], an
//!   activation's rule count that is not a whole number ≥ 1, a NaN or infinite threshold, a
//!   weighted defuzzifier on terms that are neither all Takagi–Sugeno nor all monotonic, a file
//!   without an output variable (fuzzylite accepts each, and computes NaN, garbage or nothing).
//!
//! # Writing
//! [`write`] writes every key explicitly (numbers in Rust's shortest round-trip form, so that
//! they read back exactly; `nan`, `inf`, `-inf`; the resolution always written, so that the
//! file means the same to fuzzylite 6 and 7). Two things of the IR have no FLL spelling:
//! [`Sampling::Endpoints`] and [`Sampling::Exact`]; they are written as fuzzylite's nearest
//! (`Centroid n` resp. `Centroid DEFAULT_RESOLUTION`) followed by a comment pragma
//! `# faac-sampling: endpoints` / `# faac-sampling: exact`, which fuzzylite ignores and
//! [`read`] honours. Names are written as they are: `read(write(s)) == s` holds for systems
//! whose variable and term names are already FLL names (`[A-Za-z0-9_.]+`, not a rule keyword
//! or hedge) and whose engine and block names hold no `#` or line end.
//!
//! Error codes: `missing-colon`, `key-outside-section`, `unknown-key`, `duplicate-key`,
//! `engine-not-first`, `invalid-number`, `invalid-boolean`, `invalid-range`, `range-order`,
//! `infinite-range`, `empty-range`, `duplicate-variable`, `term-syntax`, `unknown-term-class`,
//! `term-parameters`, `non-finite-parameter`, `term-order`, `formula-syntax`,
//! `formula-unknown-name`, `formula-unknown-function`, `formula-arity`, `unknown-norm`,
//! `unknown-defuzzifier`, `defuzzifier-parameters`, `invalid-resolution`, `unknown-pragma`,
//! `unknown-activation`, `activation-parameters`, `rule-syntax`, `unknown-variable`,
//! `variable-declared-later`, `unknown-term`, `unknown-hedge`, `conclusion-not-output`,
//! `missing-conjunction`, `missing-disjunction`, `invalid-weight`, `weighted-term-kind`, `no-output`;
//! warning: `duplicate-term`.

use std::ops::Range;

use super::formula::{self, FormulaErrorKind};
use crate::analysis::checks;
use crate::diag::Diagnostic;
use crate::ir::limits::Size;
use crate::ir::names;
use crate::ir::{
    Activation, Antecedent, Comparison, Conclusion, Defuzzifier, Hedge, Input, IntegralKind, Output,
    Proposition, Rule, RuleBlock, Sampling, Shape, System, Term, VarRef, WeightedKind, WeightedMode,
};

pub use crate::ir::names::FLL_DEFAULT_RESOLUTION as DEFAULT_RESOLUTION;

/// A piece of the source: its text and the byte offset where it starts.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Piece<'a> {
    pub(crate) text: &'a str,
    pub(crate) start: usize,
}

impl<'a> Piece<'a> {
    pub(crate) fn span(&self) -> Range<usize> {
        self.start..self.start + self.text.len()
    }

    pub(crate) fn trim(&self) -> Piece<'a> {
        let lead = self.text.len() - self.text.trim_start().len();
        Piece { text: self.text.trim(), start: self.start + lead }
    }

    pub(crate) fn slice(&self, r: Range<usize>) -> Piece<'a> {
        Piece { text: &self.text[r.clone()], start: self.start + r.start }
    }

    /// The whitespace-separated words.
    pub(crate) fn words(&self) -> Vec<Piece<'a>> {
        self.split_by(char::is_whitespace)
    }

    /// The non-empty pieces between the characters `sep` accepts.
    pub(crate) fn split_by(&self, sep: impl Fn(char) -> bool) -> Vec<Piece<'a>> {
        let mut out = Vec::new();
        let mut start = None;
        for (i, c) in self.text.char_indices() {
            if sep(c) {
                if let Some(s) = start.take() {
                    out.push(self.slice(s..i));
                }
            } else if start.is_none() {
                start = Some(i);
            }
        }
        if let Some(s) = start {
            out.push(self.slice(s..self.text.len()));
        }
        out
    }

    /// The point just after the end.
    pub(crate) fn end_span(&self) -> Range<usize> {
        let e = self.start + self.text.len();
        e..e
    }
}

/// The lines of `text` (without their ends): `\n`, `\r\n` or a lone `\r` end a line. Found one
/// at a time, so that a file of many short lines costs no list of them.
pub(crate) fn lines(text: &str) -> impl Iterator<Item = Piece<'_>> {
    let b = text.as_bytes();
    let mut start = 0;
    std::iter::from_fn(move || {
        if start >= b.len() {
            return None;
        }
        let from = start;
        let Some(end) = b[from..].iter().position(|&c| c == b'\n' || c == b'\r').map(|k| from + k) else {
            start = b.len();
            return Some(Piece { text: &text[from..], start: from });
        };
        start = end + 1 + usize::from(b[end] == b'\r' && b.get(end + 1) == Some(&b'\n'));
        Some(Piece { text: &text[from..end], start: from })
    })
}

/// A name reduced to fuzzylite's `[A-Za-z0-9_.]` (other characters deleted; empty → `_`).
pub fn sanitize(name: &str) -> String {
    let s: String = name.chars().filter(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == '.').collect();
    if s.is_empty() {
        "_".to_string()
    } else {
        s
    }
}

/// A number in C++ stream syntax, or exactly `nan`, `inf`, `+inf`, `-inf`.
pub fn parse_number(s: &str) -> Option<f64> {
    match s {
        "nan" => return Some(f64::NAN),
        "inf" | "+inf" => return Some(f64::INFINITY),
        "-inf" => return Some(f64::NEG_INFINITY),
        _ => {}
    }
    let body = s.strip_prefix(['+', '-']).unwrap_or(s);
    if body.is_empty() || formula::number_prefix(body) != body.len() {
        return None;
    }
    s.parse::<f64>().ok()
}

/// A table of the IR's names as `(FLL name, value)` pairs.
fn long_names<T: Copy>(table: &[names::Named<T>]) -> Vec<(&'static str, T)> {
    table.iter().map(|e| (e.long, e.value)).collect()
}

fn lookup<T: Copy>(table: &[(&str, T)], name: &str) -> Option<T> {
    table.iter().find(|(n, _)| *n == name).map(|&(_, v)| v)
}

fn list<T>(table: &[(&str, T)]) -> String {
    table.iter().map(|(n, _)| format!("`{n}`")).collect::<Vec<_>>().join(", ")
}

/// The parameters of a shaped term class (excluding the optional height), in FLL order.
pub(crate) fn shape_arity(class: &str) -> Option<usize> {
    Some(match class {
        "Triangle" | "Bell" => 3,
        "Trapezoid" | "GaussianProduct" | "SigmoidDifference" | "SigmoidProduct" | "PiShape" => 4,
        "Rectangle" | "Gaussian" | "Sigmoid" | "ZShape" | "SShape" | "Ramp" | "Cosine" | "Spike"
        | "Concave" | "Binary" | "SemiEllipse" | "Arc" => 2,
        _ => return None,
    })
}

/// The shaped term of class `class` from exactly `shape_arity(class)` parameters.
pub(crate) fn make_shape(class: &str, p: &[f64]) -> Option<Shape> {
    let g = |i: usize| p.get(i).copied().unwrap_or(f64::NAN);
    let (a, b, c, d) = (g(0), g(1), g(2), g(3));
    Some(match class {
        "Triangle" => Shape::Triangle { a, b, c },
        "Trapezoid" => Shape::Trapezoid { a, b, c, d },
        "Rectangle" => Shape::Rectangle { start: a, end: b },
        "Gaussian" => Shape::Gaussian { mean: a, sd: b },
        "GaussianProduct" => Shape::GaussianProduct { mean_a: a, sd_a: b, mean_b: c, sd_b: d },
        "Bell" => Shape::Bell { center: a, width: b, slope: c },
        "Sigmoid" => Shape::Sigmoid { inflection: a, slope: b },
        "SigmoidDifference" => Shape::SigmoidDifference { left: a, rising: b, falling: c, right: d },
        "SigmoidProduct" => Shape::SigmoidProduct { left: a, rising: b, falling: c, right: d },
        "ZShape" => Shape::ZShape { start: a, end: b },
        "SShape" => Shape::SShape { start: a, end: b },
        "PiShape" => Shape::PiShape { bottom_left: a, top_left: b, top_right: c, bottom_right: d },
        "Ramp" => Shape::Ramp { start: a, end: b },
        "Cosine" => Shape::Cosine { center: a, width: b },
        "Spike" => Shape::Spike { center: a, width: b },
        "Concave" => Shape::Concave { inflection: a, end: b },
        "Binary" => Shape::Binary { start: a, direction: b },
        "SemiEllipse" => Shape::SemiEllipse { start: a, end: b },
        "Arc" => Shape::Arc { start: a, end: b },
        _ => return None,
    })
}

/// Which parameters of a term may be infinite (`-1` = −∞ only, `1` = +∞ only, `2` = either),
/// by index in FLL order; everything else must be finite.
pub(crate) fn infinity_allowed(class: &str, i: usize, n: usize) -> i8 {
    match (class, i) {
        ("Triangle", 0) | ("Trapezoid", 0 | 1) => -1,
        ("Triangle", 2) | ("Trapezoid", 2 | 3) => 1,
        ("Binary", 1) if n >= 2 => 2,
        _ => 0,
    }
}

/// The first ordering problem of a term's parameters, as (index, message).
pub(crate) fn order_problem(shape: &Shape) -> Option<(usize, String)> {
    let check = |p: &[f64], what: &str| {
        p.windows(2)
            .position(|w| w[0] > w[1])
            .map(|i| (i + 1, format!("{what} must be in ascending order, but {} > {}", p[i], p[i + 1])))
    };
    match shape {
        Shape::Triangle { a, b, c } => check(&[*a, *b, *c], "a triangle's vertices"),
        Shape::Trapezoid { a, b, c, d } => check(&[*a, *b, *c, *d], "a trapezoid's vertices"),
        Shape::Discrete { points } => {
            let xs: Vec<f64> = points.iter().map(|p| p.0).collect();
            check(&xs, "the x of a discrete term's points").map(|(i, m)| (2 * i, m))
        }
        _ => None,
    }
}

struct Reader<'a> {
    errors: Vec<Diagnostic>,
    warnings: Vec<Diagnostic>,
    system: System,
    section: Section,
    /// Keys seen in the current section, with their spans.
    seen: Vec<(&'static str, Range<usize>)>,
    /// Declaration of every variable: which, where the name is.
    decls: Vec<(VarRef, Range<usize>, &'a str)>,
    /// Function terms to parse once every variable is known.
    formulas: Vec<(VarRef, usize, Piece<'a>)>,
    /// Rules to parse once the file is read: block, text, line start.
    rules: Vec<(usize, Piece<'a>)>,
    /// Where each output's integral defuzzifier was given.
    integral_at: Vec<(usize, Range<usize>)>,
    /// Where each output's weighted defuzzifier was given.
    weighted_at: Vec<(usize, Range<usize>)>,
    /// Where `Engine:` was given.
    engine_at: Option<Range<usize>>,
    /// Where each variable's range was given.
    range_at: Vec<(VarRef, Range<usize>)>,
    /// Terms read so far, of every variable ([`Size::Terms`]).
    terms: usize,
    /// A size limit was reached ([`checks::size`]): the rest of the file is not read.
    full: bool,
}

/// The hint of every refused defuzzifier.
const DEFUZZIFIER_HINT: &str = "write `none`, an integral defuzzifier `Centroid|Bisector|SmallestOfMaximum|\
    MeanOfMaximum|LargestOfMaximum [resolution]` or a weighted one `WeightedAverage|WeightedSum \
    [Automatic|TakagiSugeno|Tsukamoto]`";

#[derive(Debug, Clone, Copy, PartialEq)]
enum Section {
    Start,
    Engine,
    Input(usize),
    Output(usize),
    Block(usize),
}

impl Section {
    fn what(self) -> &'static str {
        match self {
            Section::Start => "before any section",
            Section::Engine => "in `Engine:`",
            Section::Input(_) => "in an `InputVariable:`",
            Section::Output(_) => "in an `OutputVariable:`",
            Section::Block(_) => "in a `RuleBlock:`",
        }
    }

    fn keys(self) -> &'static str {
        match self {
            Section::Start => "`Engine:`, `InputVariable:`, `OutputVariable:`, `RuleBlock:`",
            Section::Engine => "`description:`",
            Section::Input(_) => "`description:`, `enabled:`, `range:`, `lock-range:`, `term:`",
            Section::Output(_) => {
                "`description:`, `enabled:`, `range:`, `lock-range:`, `aggregation:`, `defuzzifier:`, \
                 `default:`, `lock-previous:`, `term:`"
            }
            Section::Block(_) => {
                "`description:`, `enabled:`, `conjunction:`, `disjunction:`, `implication:`, \
                 `activation:`, `rule:`"
            }
        }
    }
}

/// Reads an FLL file: the system, or every error found (see the module docs). Warnings are
/// dropped; [`read_with_warnings`] returns them.
pub fn read(text: &str) -> Result<System, Vec<Diagnostic>> {
    read_with_warnings(text).map(|(s, _)| s).map_err(|e| e.into_iter().filter(Diagnostic::is_error).collect())
}

/// Reads an FLL file: the system and the warnings, or every error and warning found.
///
/// The only warning is `duplicate-term`: a term named like an earlier term of the same variable
/// is dropped (fuzzylite's rules always find the first, so the engine computes the same).
pub fn read_with_warnings(text: &str) -> Result<(System, Vec<Diagnostic>), Vec<Diagnostic>> {
    let mut r = Reader {
        errors: Vec::new(),
        warnings: Vec::new(),
        system: System {
            name: String::new(),
            inputs: Vec::new(),
            outputs: Vec::new(),
            blocks: Vec::new(),
            semantics: crate::ir::Semantics::FUZZYLITE,
        },
        section: Section::Start,
        seen: Vec::new(),
        decls: Vec::new(),
        formulas: Vec::new(),
        rules: Vec::new(),
        integral_at: Vec::new(),
        weighted_at: Vec::new(),
        engine_at: None,
        range_at: Vec::new(),
        terms: 0,
        full: false,
    };
    for line in lines(text) {
        r.line(line);
        if r.full {
            break;
        }
    }
    if r.full {
        return Err(r.errors);
    }
    r.finish();
    if let (true, Err(refusal)) = (r.errors.is_empty(), checks::system(&r.system)) {
        r.refused(refusal, r.engine_at.clone().unwrap_or(0..text.len().min(1)));
    }
    if r.errors.is_empty() {
        Ok((r.system, r.warnings))
    } else {
        r.errors.extend(r.warnings);
        r.errors.sort_by_key(|d| d.span.start);
        Err(r.errors)
    }
}

impl<'a> Reader<'a> {
    fn err(
        &mut self,
        code: &'static str,
        msg: impl Into<String>,
        span: Range<usize>,
        label: &str,
        hint: &str,
    ) {
        self.errors.push(Diagnostic::error(code, msg, span, label).with_hint(hint));
    }

    /// A value one of the shared checks ([`checks`]) refused, at `span`.
    fn refused(&mut self, r: checks::Refusal, span: Range<usize>) {
        self.errors.push(r.at(span));
    }

    /// True if `n` items of `what` are within their limit ([`checks::size`]); else the refusal at
    /// `span`, and the reader stops.
    fn counted(&mut self, what: Size, n: usize, span: Range<usize>) -> bool {
        self.full = self.checked(checks::size(what, n), span).is_none();
        !self.full
    }

    /// `Ok(v)` as it is, or the refusal at `span` and `None`.
    fn checked<T>(&mut self, v: Result<T, checks::Refusal>, span: Range<usize>) -> Option<T> {
        v.map_err(|r| self.refused(r, span)).ok()
    }

    fn line(&mut self, line: Piece<'a>) {
        let (content, comment) = match line.text.find('#') {
            Some(i) => (line.slice(0..i), Some(line.slice(i + 1..line.text.len()).trim())),
            None => (line, None),
        };
        let content = content.trim();
        if content.text.is_empty() {
            return;
        }
        let Some(colon) = content.text.find(':') else {
            self.err(
                "missing-colon",
                format!("expected `key: value`, found `{}`", content.text),
                content.span(),
                "no `:` in this line",
                "every line of an FLL file is `key: value` (or a `#` comment)",
            );
            return;
        };
        let key = content.slice(0..colon).trim();
        let value = content.slice(colon + 1..content.text.len()).trim();
        self.key_value(key, value, comment);
    }

    fn open(&mut self, section: Section) {
        self.section = section;
        self.seen.clear();
    }

    /// Records `key` in the current section; false (and an error) if it was already given.
    fn once(&mut self, canonical: &'static str, key: Piece<'a>) -> bool {
        if let Some((_, first)) = self.seen.iter().find(|(k, _)| *k == canonical).cloned() {
            self.errors.push(
                Diagnostic::error(
                    "duplicate-key",
                    format!("`{canonical}` is given twice in this section"),
                    key.span(),
                    "given again here",
                )
                .with_secondary(first, "first given here")
                .with_hint("give each key once per section (fuzzylite would silently keep the last)"),
            );
            return false;
        }
        self.seen.push((canonical, key.span()));
        true
    }

    /// Declares `var` under `name` (`written` as in the file, at `at`); false (and an error)
    /// if a variable already has the name.
    fn declare(&mut self, var: VarRef, name: &str, written: &'a str, at: Range<usize>) -> bool {
        let clash =
            self.decls.iter().find(|(v, _, _)| self.var_name(*v) == name).map(|(_, s, w)| (s.clone(), *w));
        if let Some((first, first_written)) = clash {
            self.errors.push(checks::duplicate_variable(name, [first_written, written], at, first));
            return false;
        }
        self.decls.push((var, at, written));
        true
    }

    fn var_name(&self, v: VarRef) -> &str {
        match v {
            VarRef::Input(i) => &self.system.inputs[i].name,
            VarRef::Output(i) => &self.system.outputs[i].name,
        }
    }

    /// `Engine: NAME # faac-semantics: exact|fuzzylite|matlab`: the semantics of a system that
    /// `back::fll::write` wrote from a map that did not have fuzzylite's (fuzzylite ignores the
    /// comment; a file without it has fuzzylite's semantics).
    fn semantics_pragma(&mut self, name: &str, at: Range<usize>) {
        match crate::ir::Semantics::named(name) {
            Some(s) => self.system.semantics = s,
            None => self.err(
                "unknown-pragma",
                format!("unknown semantics `{name}` in `faac-semantics:`"),
                at,
                "not a semantics",
                "write `# faac-semantics: exact`, `fuzzylite` or `matlab` after `Engine: NAME`",
            ),
        }
    }

    fn key_value(&mut self, key: Piece<'a>, value: Piece<'a>, comment: Option<Piece<'a>>) {
        match key.text {
            "Engine" => {
                if self.section != Section::Start {
                    self.err(
                        "engine-not-first",
                        "`Engine:` must come before every variable and rule block",
                        key.span(),
                        "too late",
                        "an FLL file describes one engine: put `Engine: <name>` on its first line",
                    );
                    return;
                }
                self.system.name = value.text.to_string();
                self.engine_at = Some(key.start..value.start + value.text.len());
                if let Some(p) = comment.and_then(|c| c.text.strip_prefix("faac-semantics:")) {
                    self.semantics_pragma(p.trim(), comment.map_or(key.span(), |c| c.span()));
                }
                self.open(Section::Engine);
            }
            "InputVariable" | "OutputVariable"
                if !self.counted(
                    Size::Variables,
                    self.system.inputs.len() + self.system.outputs.len() + 1,
                    key.start..value.end_span().end,
                ) => {}
            "InputVariable" => {
                let i = self.system.inputs.len();
                let name = sanitize(value.text);
                let at = if value.text.is_empty() { key.span() } else { value.span() };
                self.system.inputs.push(Input { name: String::new(), ..Input::default() });
                if self.declare(VarRef::Input(i), &name, value.text, at) {
                    self.system.inputs[i].name = name;
                }
                self.open(Section::Input(i));
            }
            "OutputVariable" => {
                let i = self.system.outputs.len();
                let name = sanitize(value.text);
                let at = if value.text.is_empty() { key.span() } else { value.span() };
                self.system.outputs.push(Output { name: String::new(), ..Output::default() });
                if self.declare(VarRef::Output(i), &name, value.text, at) {
                    self.system.outputs[i].name = name;
                }
                self.open(Section::Output(i));
            }
            "RuleBlock" => {
                let i = self.system.blocks.len();
                self.system.blocks.push(RuleBlock { name: value.text.to_string(), ..RuleBlock::default() });
                self.open(Section::Block(i));
            }
            "description" if self.section != Section::Start => {}
            _ => self.section_key(key, value, comment),
        }
    }

    fn section_key(&mut self, key: Piece<'a>, value: Piece<'a>, comment: Option<Piece<'a>>) {
        let section = self.section;
        let Some(canonical) = self.canonical_key(section, key, value) else { return };
        if canonical != "term" && canonical != "rule" && !self.once(canonical, key) {
            return;
        }
        self.apply_key(section, canonical, key, value, comment);
    }

    /// The canonical name of a section's key (aliases folded, the legacy `activation: <TNorm>`
    /// read as `implication`), or `None` after a diagnostic for a key out of place.
    fn canonical_key(&mut self, section: Section, key: Piece<'a>, value: Piece<'a>) -> Option<&'static str> {
        let canonical: &'static str = match (section, key.text) {
            (Section::Input(_) | Section::Output(_), "range") => "range",
            (Section::Input(_) | Section::Output(_) | Section::Block(_), "enabled") => "enabled",
            (Section::Input(_) | Section::Output(_), "lock-range") => "lock-range",
            (Section::Input(_) | Section::Output(_), "term") => "term",
            (Section::Output(_), "aggregation" | "accumulation") => "aggregation",
            (Section::Output(_), "defuzzifier") => "defuzzifier",
            (Section::Output(_), "default") => "default",
            (Section::Output(_), "lock-previous" | "lock-valid") => "lock-previous",
            (Section::Block(_), "conjunction") => "conjunction",
            (Section::Block(_), "disjunction") => "disjunction",
            (Section::Block(_), "implication") => "implication",
            (Section::Block(_), "activation") => "activation",
            (Section::Block(_), "rule") => "rule",
            (Section::Start, _) => {
                self.err(
                    "key-outside-section",
                    format!("`{}:` before any section", key.text),
                    key.span(),
                    "not in a section",
                    "start the file with `Engine: <name>`, then `InputVariable:`, `OutputVariable:` and \
                     `RuleBlock:` sections",
                );
                return None;
            }
            _ => {
                self.err(
                    "unknown-key",
                    format!("unknown key `{}` {}", key.text, section.what()),
                    key.span(),
                    "unknown here",
                    &format!("the keys {} are {}", section.what(), section.keys()),
                );
                return None;
            }
        };
        // The implication given by the legacy `activation: <TNorm>` counts as `implication`.
        if canonical == "activation" && names::by_long(&names::TNORMS, value.text).is_some() {
            Some("implication")
        } else {
            Some(canonical)
        }
    }

    /// Stores the value of the key `canonical` (checked once) into the section's item.
    fn apply_key(
        &mut self,
        section: Section,
        canonical: &'static str,
        key: Piece<'a>,
        value: Piece<'a>,
        comment: Option<Piece<'a>>,
    ) {
        match canonical {
            "range" => self.range(value),
            "enabled" => {
                if let Some(b) = self.boolean(value) {
                    match section {
                        Section::Input(i) => self.system.inputs[i].enabled = b,
                        Section::Output(i) => self.system.outputs[i].enabled = b,
                        Section::Block(i) => self.system.blocks[i].enabled = b,
                        _ => {}
                    }
                }
            }
            "lock-range" => {
                if let Some(b) = self.boolean(value) {
                    match section {
                        Section::Input(i) => self.system.inputs[i].lock_range = b,
                        Section::Output(i) => self.system.outputs[i].lock_range = b,
                        _ => {}
                    }
                }
            }
            "lock-previous" => {
                if let (Some(b), Section::Output(i)) = (self.boolean(value), section) {
                    self.system.outputs[i].lock_previous = b;
                }
            }
            "default" => {
                if let (Some(v), Section::Output(i)) = (self.number(value), section) {
                    self.system.outputs[i].default = v;
                }
            }
            "term" => self.term(value),
            "aggregation" => {
                if let (Some(s), Section::Output(i)) =
                    (self.norm(value, &long_names(&names::SNORMS), "an S-norm"), section)
                {
                    self.system.outputs[i].aggregation = s;
                }
            }
            "conjunction" | "implication" => {
                let v = if key.text == "activation" { value.words()[0] } else { value };
                if let (Some(t), Section::Block(i)) =
                    (self.norm(v, &long_names(&names::TNORMS), "a T-norm"), section)
                {
                    if canonical == "conjunction" {
                        self.system.blocks[i].conjunction = t;
                    } else {
                        self.system.blocks[i].implication = t;
                    }
                }
            }
            "disjunction" => {
                if let (Some(s), Section::Block(i)) =
                    (self.norm(value, &long_names(&names::SNORMS), "an S-norm"), section)
                {
                    self.system.blocks[i].disjunction = s;
                }
            }
            "defuzzifier" => {
                if let Section::Output(i) = section {
                    self.defuzzifier(i, value, comment);
                }
            }
            "activation" => {
                if let (Some(a), Section::Block(i)) = (self.activation(value), section) {
                    self.system.blocks[i].activation = a;
                }
            }
            "rule" => {
                if let Section::Block(i) = section {
                    if self.counted(Size::Rules, self.rules.len() + 1, key.start..value.end_span().end) {
                        self.rules.push((i, value));
                    }
                }
            }
            _ => {}
        }
    }

    fn number(&mut self, p: Piece<'a>) -> Option<f64> {
        let v = parse_number(p.text);
        if v.is_none() {
            let (span, label) = if p.text.is_empty() {
                (p.end_span(), "a number is missing here")
            } else {
                (p.span(), "not a number")
            };
            self.err(
                "invalid-number",
                format!("expected a number, found `{}`", p.text),
                span,
                label,
                "numbers are written like `1`, `-0.5`, `.5`, `1e-3`, or exactly `nan`, `inf`, `-inf`",
            );
        }
        v
    }

    fn boolean(&mut self, p: Piece<'a>) -> Option<bool> {
        match p.text {
            "true" => Some(true),
            "false" => Some(false),
            _ => {
                let span = if p.text.is_empty() { p.end_span() } else { p.span() };
                self.err(
                    "invalid-boolean",
                    format!("expected `true` or `false`, found `{}`", p.text),
                    span,
                    "not a boolean",
                    "booleans are exactly `true` or `false` (lowercase)",
                );
                None
            }
        }
    }

    fn norm<T: Copy>(&mut self, p: Piece<'a>, table: &[(&str, T)], what: &str) -> Option<Option<T>> {
        if p.text == "none" || p.text.is_empty() {
            return Some(None);
        }
        if let Some(v) = lookup(table, p.text) {
            return Some(Some(v));
        }
        self.err(
            "unknown-norm",
            format!("`{}` is not {what}", p.text),
            p.span(),
            "unknown operator",
            &format!("write `none` or one of {} (case-sensitive)", list(table)),
        );
        None
    }

    fn range(&mut self, value: Piece<'a>) {
        let words = value.words();
        if words.len() != 2 {
            let span = if value.text.is_empty() { value.end_span() } else { value.span() };
            self.err(
                "invalid-range",
                format!("a range is two numbers, found {}", words.len()),
                span,
                "expected `<min> <max>`",
                "write `range: <min> <max>`, e.g. `range: 0 1`",
            );
            return;
        }
        let (Some(lo), Some(hi)) = (self.number(words[0]), self.number(words[1])) else { return };
        if self.checked(checks::range(lo, hi, "range: <min> <max>"), value.span()).is_none() {
            return;
        }
        match self.section {
            Section::Input(i) => {
                self.system.inputs[i].lo = lo;
                self.system.inputs[i].hi = hi;
                self.range_at.push((VarRef::Input(i), value.span()));
            }
            Section::Output(i) => {
                self.system.outputs[i].lo = lo;
                self.system.outputs[i].hi = hi;
                self.range_at.push((VarRef::Output(i), value.span()));
            }
            _ => {}
        }
    }

    fn term(&mut self, value: Piece<'a>) {
        let var = match self.section {
            Section::Input(i) => VarRef::Input(i),
            Section::Output(i) => VarRef::Output(i),
            _ => return,
        };
        let words = value.words();
        if words.len() < 2 {
            let span = if value.text.is_empty() { value.end_span() } else { value.span() };
            self.err(
                "term-syntax",
                "a term is a name, a class and its parameters",
                span,
                "expected `<name> <Class> <parameters>`",
                "write e.g. `term: low Triangle 0 0.25 0.5`",
            );
            return;
        }
        let name = sanitize(words[0].text);
        let class = words[1];
        let terms = match var {
            VarRef::Input(i) => &self.system.inputs[i].terms,
            VarRef::Output(i) => &self.system.outputs[i].terms,
        };
        if terms.iter().any(|t| t.name == name) {
            let var_name = self.var_name(var).to_string();
            self.warnings.push(
                Diagnostic::warning(
                    "duplicate-term",
                    if words[0].text == name {
                        format!("`{var_name}` already has a term named `{name}`: this one is dropped")
                    } else {
                        let raw = words[0].text;
                        format!("`{var_name}` already has a term named `{name}` (`{raw}` once sanitised): this one is dropped")
                    },
                    words[0].span(),
                    "dropped",
                )
                .with_hint(
                    "fuzzylite's rules can only ever name the first term of a name, so dropping the later \
                     ones changes nothing; rename the term if it was meant to be used",
                ),
            );
            return;
        }
        let term_index = terms.len();
        if !self.counted(Size::TermsPerVariable, term_index + 1, words[0].span())
            || !self.counted(Size::Terms, self.terms + 1, words[0].span())
        {
            return;
        }
        self.terms += 1;
        let params = &words[2..];
        let shape = if class.text == "Function" {
            let rest = value.slice(class.start + class.text.len() - value.start..value.text.len()).trim();
            self.formulas.push((var, term_index, rest));
            // A placeholder until every variable is known (see `finish`).
            Some((Shape::Constant { value: 0.0 }, 1.0))
        } else {
            self.shaped(class, params, value)
        };
        let Some((shape, height)) = shape else { return };
        let term = Term { name, shape, height };
        match var {
            VarRef::Input(i) => self.system.inputs[i].terms.push(term),
            VarRef::Output(i) => self.system.outputs[i].terms.push(term),
        }
    }

    fn shaped(&mut self, class: Piece<'a>, params: &[Piece<'a>], value: Piece<'a>) -> Option<(Shape, f64)> {
        let mut nums = Vec::with_capacity(params.len());
        let mut ok = true;
        for p in params {
            match self.number(*p) {
                Some(v) => nums.push(v),
                None => ok = false,
            }
        }
        if !ok {
            return None;
        }
        let params_span = match (params.first(), params.last()) {
            (Some(f), Some(l)) => f.start..l.start + l.text.len(),
            _ => value.end_span(),
        };
        let count_error = |this: &mut Self, want: &str| {
            this.err(
                "term-parameters",
                format!("`{}` takes {want}, found {}", class.text, nums.len()),
                params_span.clone(),
                "wrong number of parameters",
                &format!("write `term: <name> {} <parameters>` with {want}", class.text),
            );
        };
        let (shape, height) = match class.text {
            "Constant" => {
                if nums.len() != 1 {
                    count_error(self, "one value");
                    return None;
                }
                (Shape::Constant { value: nums[0] }, 1.0)
            }
            "Linear" => (Shape::Linear { coefficients: nums.clone() }, 1.0),
            "Discrete" => {
                if nums.len() < 2 {
                    count_error(self, "at least one point `x y` (and optionally a height)");
                    return None;
                }
                let height = if nums.len() % 2 == 1 { nums[nums.len() - 1] } else { 1.0 };
                let points = nums.chunks_exact(2).map(|c| (c[0], c[1])).collect();
                (Shape::Discrete { points }, height)
            }
            c => match shape_arity(c) {
                Some(k) => {
                    if nums.len() != k && nums.len() != k + 1 {
                        count_error(self, &format!("{k} parameters (and optionally a height)"));
                        return None;
                    }
                    let height = if nums.len() == k + 1 { nums[k] } else { 1.0 };
                    (make_shape(c, &nums[..k])?, height)
                }
                None => {
                    self.err(
                        "unknown-term-class",
                        format!("unknown term class `{c}`"),
                        class.span(),
                        "not a term class",
                        "the classes are Triangle, Trapezoid, Rectangle, Gaussian, GaussianProduct, Bell, \
                         Sigmoid, SigmoidDifference, SigmoidProduct, ZShape, SShape, PiShape, Ramp, Cosine, \
                         Spike, Concave, Binary, SemiEllipse, Arc, Discrete, Constant, Linear, Function \
                         (case-sensitive)",
                    );
                    return None;
                }
            },
        };
        let n = nums.len();
        for (i, v) in nums.iter().enumerate() {
            let allowed = infinity_allowed(class.text, i, n);
            let is_height = height_index(class.text, n) == Some(i);
            let fine = v.is_finite()
                || (!is_height
                    && ((allowed == -1 && *v == f64::NEG_INFINITY)
                        || (allowed == 1 && *v == f64::INFINITY)
                        || (allowed == 2 && v.is_infinite())));
            if !fine {
                self.err(
                    "non-finite-parameter",
                    format!("`{}` cannot take `{}` here", class.text, params[i].text),
                    params[i].span(),
                    "not a finite number",
                    "term parameters must be finite, except a Triangle's or Trapezoid's outer ends (-inf on \
                     the left, inf on the right) and a Binary's direction",
                );
                return None;
            }
        }
        if let Some((i, msg)) = order_problem(&shape) {
            self.err(
                "term-order",
                msg,
                params[i].span(),
                "out of order",
                "sort the points in ascending order",
            );
            return None;
        }
        Some((shape, height))
    }

    fn defuzzifier(&mut self, out: usize, value: Piece<'a>, comment: Option<Piece<'a>>) {
        let words = value.words();
        let Some(name) = words.first() else {
            self.system.outputs[out].defuzzifier = None;
            return;
        };
        let pragma = comment.and_then(|c| {
            c.text.strip_prefix("faac-sampling:").map(|rest| {
                let off = c.text.len() - rest.len();
                c.slice(off..c.text.len()).trim()
            })
        });
        if name.text == "none" && words.len() == 1 {
            self.system.outputs[out].defuzzifier = None;
            return;
        }
        if let Some(kind) = names::by_long(&names::INTEGRALS, name.text) {
            self.integral_defuzzifier(out, kind, value, &words, pragma);
        } else {
            self.weighted_defuzzifier(out, value, &words);
        }
    }

    /// `Centroid|Bisector|…|LargestOfMaximum [resolution]`, with its `# faac-sampling:` pragma.
    fn integral_defuzzifier(
        &mut self,
        out: usize,
        kind: IntegralKind,
        value: Piece<'a>,
        words: &[Piece<'a>],
        pragma: Option<Piece<'a>>,
    ) {
        let name = words[0];
        if words.len() > 2 {
            let span = words[2].start..value.start + value.text.len();
            self.err(
                "defuzzifier-parameters",
                format!("`{}` takes at most a resolution", name.text),
                span,
                "unexpected",
                DEFUZZIFIER_HINT,
            );
            return;
        }
        let n = match words.get(1) {
            None => DEFAULT_RESOLUTION,
            Some(w) => {
                let min = if pragma.is_some_and(|p| p.text == "endpoints") { 2 } else { 1 };
                let v = parse_number(w.text).unwrap_or(f64::NAN);
                match self.checked(checks::resolution(v, w.text, min), w.span()) {
                    Some(n) => n,
                    None => return,
                }
            }
        };
        let sampling = match pragma.map(|p| p.text) {
            None => Sampling::Midpoint(n),
            Some("endpoints") if n >= 2 => Sampling::Endpoints(n),
            Some("exact") if matches!(kind, IntegralKind::Centroid | IntegralKind::Bisector) => {
                Sampling::Exact
            }
            Some(_) => {
                let p = pragma.unwrap_or(value);
                self.err(
                    "unknown-pragma",
                    format!("`faac-sampling: {}` does not apply to `{}`", p.text, value.text),
                    p.span(),
                    "unknown sampling",
                    "`# faac-sampling: endpoints` (resolution ≥ 2) or `# faac-sampling: exact` (Centroid \
                     and Bisector only) follow an integral defuzzifier; other comments must not start with \
                     `faac-sampling:`",
                );
                return;
            }
        };
        self.system.outputs[out].defuzzifier = Some(Defuzzifier::Integral { kind, sampling });
        self.integral_at.push((out, value.span()));
    }

    /// `WeightedAverage|WeightedSum [Automatic|TakagiSugeno|Tsukamoto]`.
    fn weighted_defuzzifier(&mut self, out: usize, value: Piece<'a>, words: &[Piece<'a>]) {
        let name = words[0];
        let kind = match name.text {
            "WeightedAverage" => WeightedKind::Average,
            "WeightedSum" => WeightedKind::Sum,
            _ => {
                self.err(
                    "unknown-defuzzifier",
                    format!("unknown defuzzifier `{}`", name.text),
                    name.span(),
                    "not a defuzzifier",
                    DEFUZZIFIER_HINT,
                );
                return;
            }
        };
        let mode = match words.get(1).map(|w| w.text) {
            None | Some("Automatic") => WeightedMode::Automatic,
            Some("TakagiSugeno") => WeightedMode::TakagiSugeno,
            Some("Tsukamoto") => WeightedMode::Tsukamoto,
            Some(_) => WeightedMode::Automatic,
        };
        let bad = match words.get(1) {
            Some(w) if !matches!(w.text, "Automatic" | "TakagiSugeno" | "Tsukamoto") => Some(w.span()),
            _ if words.len() > 2 => Some(words[2].start..value.start + value.text.len()),
            _ => None,
        };
        if let Some(span) = bad {
            self.err(
                "defuzzifier-parameters",
                format!("`{}` takes at most a type: `Automatic`, `TakagiSugeno` or `Tsukamoto`", name.text),
                span,
                "unexpected",
                DEFUZZIFIER_HINT,
            );
            return;
        }
        self.system.outputs[out].defuzzifier = Some(Defuzzifier::Weighted { kind, mode });
        self.weighted_at.push((out, value.span()));
    }

    fn activation(&mut self, value: Piece<'a>) -> Option<Activation> {
        let words = value.words();
        let Some(name) = words.first() else { return Some(Activation::General) };
        let args = &words[1..];
        let hint = "write `General`, `First [n [threshold]]`, `Last [n [threshold]]`, `Highest [n]`, \
                    `Lowest [n]`, `Proportional` or `Threshold [<|<=|==|!=|>=|>] [value]`";
        let max_args = match name.text {
            "General" | "Proportional" | "none" => 0,
            "Highest" | "Lowest" => 1,
            "First" | "Last" | "Threshold" => 2,
            _ => {
                self.err(
                    "unknown-activation",
                    format!("unknown activation method `{}`", name.text),
                    name.span(),
                    "not an activation method",
                    hint,
                );
                return None;
            }
        };
        if args.len() > max_args {
            let span = args[max_args].start..value.start + value.text.len();
            self.err(
                "activation-parameters",
                format!("`{}` takes at most {max_args} parameter(s)", name.text),
                span,
                "unexpected",
                hint,
            );
            return None;
        }
        let count = |this: &mut Self, i: usize| -> Option<u32> {
            let Some(w) = args.get(i) else { return Some(1) };
            let v = parse_number(w.text).unwrap_or(f64::NAN);
            this.checked(checks::rule_count(v, w.text), w.span())
        };
        let threshold = |this: &mut Self, w: Piece<'a>| -> Option<f64> {
            let v = this.number(w)?;
            this.checked(checks::threshold(v, w.text), w.span())
        };
        Some(match name.text {
            "General" | "none" => Activation::General,
            "Proportional" => Activation::Proportional,
            "Highest" => Activation::Highest { n: count(self, 0)? },
            "Lowest" => Activation::Lowest { n: count(self, 0)? },
            "First" | "Last" => {
                let n = count(self, 0)?;
                let threshold = match args.get(1) {
                    Some(w) => threshold(self, *w)?,
                    None => 0.0,
                };
                if name.text == "First" {
                    Activation::First { n, threshold }
                } else {
                    Activation::Last { n, threshold }
                }
            }
            _ => {
                let (op, v) = match args {
                    [] => (Comparison::GreaterOrEqual, None),
                    [v] if names::by_long(&names::COMPARISONS, v.text).is_none() => {
                        (Comparison::GreaterOrEqual, Some(*v))
                    }
                    [op, rest @ ..] => match names::by_long(&names::COMPARISONS, op.text) {
                        Some(c) => (c, rest.first().copied()),
                        None => {
                            self.err(
                                "activation-parameters",
                                format!("`{}` is not a comparison", op.text),
                                op.span(),
                                "expected <, <=, ==, !=, >= or >",
                                hint,
                            );
                            return None;
                        }
                    },
                };
                let value = match v {
                    Some(w) => threshold(self, w)?,
                    None => 0.0,
                };
                Activation::Threshold { op, value }
            }
        })
    }

    fn finish(&mut self) {
        // Function formulas, now that every variable is known.
        let formulas = std::mem::take(&mut self.formulas);
        for (var, term, text) in formulas {
            let sys = &self.system;
            let resolve = |name: &str| sys.var(name);
            match formula::parse(text.text, &resolve) {
                Ok(f) => {
                    let terms = match var {
                        VarRef::Input(i) => &mut self.system.inputs[i].terms,
                        VarRef::Output(i) => &mut self.system.outputs[i].terms,
                    };
                    if let Some(t) = terms.get_mut(term) {
                        t.shape = Shape::Function { formula: f };
                    }
                }
                Err(e) => {
                    let code = match e.kind {
                        FormulaErrorKind::Syntax => "formula-syntax",
                        FormulaErrorKind::UnknownName => "formula-unknown-name",
                        FormulaErrorKind::UnknownFunction => "formula-unknown-function",
                        FormulaErrorKind::Arity => "formula-arity",
                    };
                    let start = text.start + e.offset.min(text.text.len());
                    let end = (start + e.len).min(text.start + text.text.len());
                    let hint = match e.kind {
                        FormulaErrorKind::UnknownName => {
                            "a formula may use `x`, numbers and the names of the file's variables \
                             (case-sensitive)"
                        }
                        FormulaErrorKind::UnknownFunction | FormulaErrorKind::Arity => {
                            "the functions are abs acos asin atan atan2(y, x) ceil cos cosh eq(a, b) exp fabs \
                             floor fmod(a, b) ge(a, b) gt(a, b) le(a, b) log log10 lt(a, b) max(a, b) min(a, b) \
                             neq(a, b) pow(a, b) round sin sinh sqrt tan tanh acosh asinh atanh log1p"
                        }
                        FormulaErrorKind::Syntax => {
                            "formulas use numbers, `x`, variable names, `^ * / % + -`, `and`, `or`, `!`, `~` \
                             (negation) and parentheses"
                        }
                    };
                    self.err(code, format!("in a Function term: {}", e.message), start..end, "here", hint);
                }
            }
        }
        // Integral defuzzifiers need a finite, non-empty range.
        for (out, span) in std::mem::take(&mut self.integral_at) {
            let o = &self.system.outputs[out];
            let finite = o.lo.is_finite() && o.hi.is_finite();
            if !finite || o.lo >= o.hi {
                let name = o.name.clone();
                let (code, what) =
                    if finite { ("empty-range", "empty") } else { ("infinite-range", "not finite") };
                let mut d = Diagnostic::error(
                    code,
                    format!("`{name}` has an integral defuzzifier but its range is {what}"),
                    span,
                    "needs a finite range with min < max",
                )
                .with_hint(
                    "give the output a finite `range: <min> <max>` with min < max: an integral defuzzifier samples it",
                );
                if let Some((_, r)) = self.range_at.iter().find(|(v, _)| *v == VarRef::Output(out)) {
                    d = d.with_secondary(r.clone(), "the range");
                }
                self.errors.push(d);
            }
        }
        // Weighted defuzzifiers need terms they are defined for.
        for (out, span) in std::mem::take(&mut self.weighted_at) {
            let o = &self.system.outputs[out];
            if let Some(why) = checks::weighted_terms(o) {
                let r = checks::weighted_refusal(o, why);
                self.refused(r, span);
            }
        }
        // Rules.
        for (block, text) in std::mem::take(&mut self.rules) {
            if let Some(rule) = self.rule(block, text) {
                self.system.blocks[block].rules.push(rule);
            }
        }
    }

    fn rule(&mut self, block: usize, text: Piece<'a>) -> Option<Rule> {
        let toks = rule_tokens(text);
        let mut p = RuleParser { reader: self, toks: &toks, pos: 0, block, line: text, depth: 0, props: 0 };
        p.rule()
    }
}

fn height_index(class: &str, n: usize) -> Option<usize> {
    match class {
        "Constant" | "Linear" => None,
        "Discrete" => (n % 2 == 1).then(|| n - 1),
        c => shape_arity(c).filter(|&k| n == k + 1),
    }
}

/// The words of a rule, with `(` and `)` split off as words of their own.
fn rule_tokens(text: Piece<'_>) -> Vec<Piece<'_>> {
    let mut out = Vec::new();
    for w in text.words() {
        let mut start = 0;
        for (i, c) in w.text.char_indices() {
            if c == '(' || c == ')' {
                if start < i {
                    out.push(w.slice(start..i));
                }
                out.push(w.slice(i..i + 1));
                start = i + 1;
            }
        }
        if start < w.text.len() {
            out.push(w.slice(start..w.text.len()));
        }
    }
    out
}

const RULE_HINT: &str =
    "a rule is `if <VAR> is [HEDGE…] <TERM> [and|or …] then <OUTPUT> is [HEDGE…] <TERM> [and …] [with <weight>]`";

struct RuleParser<'r, 'a> {
    reader: &'r mut Reader<'a>,
    toks: &'r [Piece<'a>],
    pos: usize,
    block: usize,
    line: Piece<'a>,
    depth: usize,
    /// Propositions read so far in the antecedent ([`checks::rule_propositions`]).
    props: usize,
}

impl<'a> RuleParser<'_, 'a> {
    fn peek(&self) -> Option<&'a str> {
        self.toks.get(self.pos).map(|t| t.text)
    }

    fn here(&self) -> Range<usize> {
        self.toks.get(self.pos).map_or_else(|| self.line.end_span(), |t| t.span())
    }

    fn syntax<T>(&mut self, msg: impl Into<String>, label: &str) -> Option<T> {
        let span = self.here();
        self.reader.err("rule-syntax", msg, span, label, RULE_HINT);
        None
    }

    fn rule(&mut self) -> Option<Rule> {
        if self.peek() != Some("if") {
            return self.syntax("a rule starts with `if`", "expected `if`");
        }
        self.pos += 1;
        let antecedent = self.or()?;
        if self.peek() != Some("then") {
            let found = self.peek().map_or("the end of the rule".to_string(), |t| format!("`{t}`"));
            return self.syntax(format!("expected `and`, `or` or `then`, found {found}"), "expected `then`");
        }
        self.pos += 1;
        let mut conclusions = vec![self.conclusion()?];
        while self.peek() == Some("and") {
            self.pos += 1;
            conclusions.push(self.conclusion()?);
        }
        let mut weight = 1.0;
        if self.peek() == Some("with") {
            self.pos += 1;
            let Some(w) = self.toks.get(self.pos).copied() else {
                return self.syntax("`with` needs a weight", "expected a number");
            };
            match parse_number(w.text) {
                Some(v) => weight = self.reader.checked(checks::weight(v, w.text), w.span())?,
                None => {
                    self.reader.err(
                        "invalid-weight",
                        format!("`{}` is not a weight", w.text),
                        w.span(),
                        "expected a number",
                        "a rule's weight is a number, e.g. `with 0.5`",
                    );
                    return None;
                }
            }
            self.pos += 1;
        }
        if self.pos < self.toks.len() {
            let found = self.peek().unwrap_or("");
            return self.syntax(format!("unexpected `{found}` after the conclusions"), "unexpected");
        }
        Some(Rule { antecedent, conclusions, weight })
    }

    fn or(&mut self) -> Option<Antecedent> {
        let mut lhs = self.and()?;
        while self.peek() == Some("or") {
            let at = self.here();
            self.pos += 1;
            let rhs = self.and()?;
            if self.reader.system.blocks[self.block].disjunction.is_none() {
                self.reader.err(
                    "missing-disjunction",
                    "this rule uses `or`, but its rule block has no disjunction",
                    at,
                    "needs `disjunction:`",
                    "give the rule block an S-norm, e.g. `disjunction: Maximum`",
                );
                return None;
            }
            lhs = Antecedent::Or(Box::new(lhs), Box::new(rhs));
        }
        Some(lhs)
    }

    fn and(&mut self) -> Option<Antecedent> {
        let mut lhs = self.atom()?;
        while self.peek() == Some("and") {
            let at = self.here();
            self.pos += 1;
            let rhs = self.atom()?;
            if self.reader.system.blocks[self.block].conjunction.is_none() {
                self.reader.err(
                    "missing-conjunction",
                    "this rule uses `and`, but its rule block has no conjunction",
                    at,
                    "needs `conjunction:`",
                    "give the rule block a T-norm, e.g. `conjunction: Minimum`",
                );
                return None;
            }
            lhs = Antecedent::And(Box::new(lhs), Box::new(rhs));
        }
        Some(lhs)
    }

    fn atom(&mut self) -> Option<Antecedent> {
        if self.peek() == Some("(") {
            self.depth += 1;
            if self.depth > 100 {
                return self.syntax("the rule nests too deeply", "too deep");
            }
            self.pos += 1;
            let inner = self.or()?;
            if self.peek() != Some(")") {
                let found = self.peek().map_or("the end of the rule".to_string(), |t| format!("`{t}`"));
                return self.syntax(format!("expected `)`, found {found}"), "expected `)`");
            }
            self.pos += 1;
            self.depth -= 1;
            return Some(inner);
        }
        self.props += 1;
        if let Err(r) = checks::rule_propositions(self.props) {
            let span = self.here();
            self.reader.refused(r, span);
            return None;
        }
        let (var, hedges, term) = self.proposition(false)?;
        Some(Antecedent::Prop(Proposition { var, hedges, term }))
    }

    fn conclusion(&mut self) -> Option<Conclusion> {
        let var_tok = self.toks.get(self.pos).copied();
        let (var, hedges, term) = self.proposition(true)?;
        let VarRef::Output(output) = var else {
            let name = var_tok.map_or("", |t| t.text);
            let span = var_tok.map_or_else(|| self.line.end_span(), |t| t.span());
            self.reader.err(
                "conclusion-not-output",
                format!("`{name}` is an input: a rule can only conclude on outputs"),
                span,
                "an input",
                "after `then` name an output variable",
            );
            return None;
        };
        let term = term?;
        Some(Conclusion { output, hedges, term })
    }

    /// `VAR is HEDGE* TERM` (or `any` in antecedents).
    fn proposition(&mut self, conclusion: bool) -> Option<(VarRef, Vec<Hedge>, Option<usize>)> {
        let Some(var_tok) = self.toks.get(self.pos).copied() else {
            return self.syntax("expected a variable", "a proposition is missing here");
        };
        if matches!(var_tok.text, "if" | "then" | "is" | "and" | "or" | "with" | "(" | ")") {
            return self
                .syntax(format!("expected a variable, found `{}`", var_tok.text), "expected a variable");
        }
        self.pos += 1;
        if self.peek() != Some("is") {
            let found = self.peek().map_or("the end of the rule".to_string(), |t| format!("`{t}`"));
            return self.syntax(format!("expected `is` after the variable, found {found}"), "expected `is`");
        }
        self.pos += 1;
        let start = self.pos;
        let stops: &[&str] = if conclusion { &["and", "with"] } else { &["and", "or", "then", "(", ")"] };
        while let Some(t) = self.peek() {
            let next_is = self.toks.get(self.pos + 1).is_some_and(|n| n.text == "is");
            if stops.contains(&t) || t == "then" || t == "if" || t == "is" || (next_is && self.pos > start) {
                break;
            }
            self.pos += 1;
        }
        let words = &self.toks[start..self.pos];
        let Some((last, hedge_words)) = words.split_last() else {
            return self.syntax("expected a term after `is`", "a term is missing here");
        };
        let var = self.variable(var_tok)?;
        let hedges = self.hedges(hedge_words)?;
        if last.text == "any" && !conclusion {
            return Some((var, hedges, None));
        }
        let terms = self.reader.system.var_terms(var);
        match terms.iter().position(|t| t.name == last.text) {
            Some(t) => Some((var, hedges, Some(t))),
            None => {
                let list: Vec<&str> = terms.iter().map(|t| t.name.as_str()).collect();
                let msg = if last.text == "any" {
                    "`any` cannot be concluded".to_string()
                } else {
                    format!("`{}` has no term named `{}`", var_tok.text, last.text)
                };
                let hint = format!(
                    "the terms of `{}` are {}",
                    var_tok.text,
                    if list.is_empty() { "none".to_string() } else { list.join(", ") }
                );
                self.reader.err("unknown-term", msg, last.span(), "unknown term", &hint);
                None
            }
        }
    }

    /// The variable a proposition names, declared above the rule.
    fn variable(&mut self, var_tok: Piece<'a>) -> Option<VarRef> {
        let Some(var) = self.reader.system.var(var_tok.text) else {
            let known: Vec<String> =
                self.reader.decls.iter().map(|(v, _, _)| self.reader.var_name(*v).to_string()).collect();
            self.reader.err(
                "unknown-variable",
                format!("no variable is named `{}`", var_tok.text),
                var_tok.span(),
                "unknown variable",
                &format!(
                    "the variables are {} (names are case-sensitive)",
                    if known.is_empty() { "none".to_string() } else { known.join(", ") }
                ),
            );
            return None;
        };
        let declared = self.reader.decls.iter().find(|(v, _, _)| *v == var).map(|(_, s, _)| s.clone());
        if let Some(decl) = declared {
            if decl.start > var_tok.start {
                self.reader.errors.push(
                    Diagnostic::error(
                        "variable-declared-later",
                        format!("`{}` is declared below this rule", var_tok.text),
                        var_tok.span(),
                        "not declared yet",
                    )
                    .with_secondary(decl, "declared here")
                    .with_hint(
                        "fuzzylite reads a rule when it reaches it and drops rules naming later variables: \
                         declare the variable above the rule block",
                    ),
                );
                return None;
            }
        }
        Some(var)
    }

    /// The hedges before a proposition's term.
    fn hedges(&mut self, hedge_words: &[Piece<'a>]) -> Option<Vec<Hedge>> {
        let mut hedges = Vec::with_capacity(hedge_words.len());
        for h in hedge_words {
            match names::by_long(&names::HEDGES, h.text) {
                Some(h) => hedges.push(h),
                None => {
                    let msg = if h.text == "any" {
                        "`any` must be the last word of a proposition".to_string()
                    } else {
                        format!("`{}` is not a hedge", h.text)
                    };
                    self.reader.err(
                        "unknown-hedge",
                        msg,
                        h.span(),
                        "not a hedge",
                        "the hedges are `not`, `very`, `somewhat`, `extremely`, `seldom` (and `any` in place of a \
                         term); a term name is one word",
                    );
                    return None;
                }
            }
        }
        Some(hedges)
    }
}
