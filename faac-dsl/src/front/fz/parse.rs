//! Parsing: source text to [`crate::front::fz::ast::File`] with the pest grammar `faac.pest`, and pest
//! errors to friendly [`Diagnostic`]s.

use pest::iterators::Pair;
use pest::Parser as _;

use crate::diag::Diagnostic;
use crate::front::fz::ast::*;

/// The pest parser generated from `faac.pest`.
#[derive(pest_derive::Parser)]
#[grammar = "front/fz/faac.pest"]
struct FzParser;

/// Deepest parenthesis nesting accepted (guards the recursive unit grammar against stack
/// exhaustion on hostile input).
const MAX_NESTING: usize = 32;

/// Parses a whole file.
pub fn parse(source: &str) -> Result<File, Box<Diagnostic>> {
    check_nesting(source)?;
    // A file that parses is parsed once, without the bookkeeping of error detail (pest's default);
    // one that does not is parsed again collecting the tokens tried at the furthest position, for
    // the "expected ..." message. The flag is global and pest reads it when a parse starts, so it
    // is only ever switched on: a parse in another thread never loses its detail.
    let mut pairs = match FzParser::parse(Rule::file, source) {
        Ok(pairs) => pairs,
        Err(_) => {
            pest::set_error_detail(true);
            let err = FzParser::parse(Rule::file, source).err().ok_or_else(|| internal(0..0))?;
            return Err(syntax_error(source, err));
        }
    };
    let file = pairs.next().ok_or_else(|| internal(0..0))?;
    let lines = Lines::new(source);
    let mut items = Vec::new();
    for pair in file.into_inner() {
        let span = span_of(&pair);
        let item = match pair.as_rule() {
            Rule::scale_decl => Item::Scale(scale(pair)),
            Rule::var_decl => Item::Var(var_decl(pair).ok_or_else(|| internal(span))?),
            Rule::map_decl => Item::Map(map_decl(pair).ok_or_else(|| internal(span))?),
            Rule::params_decl => Item::Params(params_decl(pair, &lines).ok_or_else(|| internal(span))?),
            Rule::variant_decl => Item::Variant(variant_decl(pair, &lines).ok_or_else(|| internal(span))?),
            _ => continue,
        };
        items.push(item);
    }
    Ok(File { items })
}

/// The SI factor and dimension of a unit as written (`N*s/m`, `mm`), e.g. to show an SI value in
/// the unit its author wrote ([`crate::ir::Choice::unit`]); `None` unless `text` is one whole,
/// valid unit expression.
pub fn unit_text(text: &str) -> Option<crate::front::fz::units::SiUnit> {
    check_nesting(text).ok()?;
    let pair = FzParser::parse(Rule::unit_expr, text).ok()?.next()?;
    if pair.as_str().len() != text.len() {
        return None;
    }
    crate::front::fz::units::eval(&unit_expr(pair)?).ok()
}

fn internal(span: Span) -> Box<Diagnostic> {
    Box::new(
        Diagnostic::error("internal", "the parser produced an unexpected tree", span, "here")
            .with_hint("this is a bug in faac-dsl; please report it with this file"),
    )
}

fn check_nesting(source: &str) -> Result<(), Box<Diagnostic>> {
    let mut depth = 0usize;
    let mut in_comment = false;
    let mut prev = '\0';
    for (i, ch) in source.char_indices() {
        if in_comment {
            in_comment = !matches!(ch, '\n' | '\r');
            prev = ch;
            continue;
        }
        if prev == '/' && ch == '/' {
            in_comment = true;
            continue;
        }
        prev = ch;
        match ch {
            '(' | '[' | '{' => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Err(Box::new(Diagnostic::error(
                        "nesting-too-deep",
                        format!("brackets nested more than {MAX_NESTING} deep"),
                        i..i + 1,
                        "too deep",
                    )
                    .with_hint(
                        "no construct of the language needs this much nesting; check for unclosed brackets",
                    )));
                }
            }
            ')' | ']' | '}' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    Ok(())
}

/// The span of a pair without the blanks and comments that pest's implicit whitespace leaves at
/// its end (a rule ending in a repetition, like `scale NB NS ...`, swallows them).
fn span_of(pair: &Pair<'_, Rule>) -> Span {
    let s = pair.as_span();
    s.start()..s.start() + trimmed_len(s.as_str())
}

/// Length of `text` without trailing blanks and `//` comments. No token of the language
/// contains `//`, so a `//` on the last line always starts a comment.
fn trimmed_len(text: &str) -> usize {
    let mut t = text.trim_end();
    loop {
        let line_start = t.rfind(['\n', '\r']).map_or(0, |i| i + 1);
        match t.get(line_start..).and_then(|line| line.find("//")) {
            Some(k) => t = t.get(..line_start + k).unwrap_or("").trim_end(),
            None => return t.len(),
        }
    }
}

fn ident(pair: Pair<'_, Rule>) -> Ident {
    let text = pair.as_str();
    let (name, raw) = match text.strip_prefix("r#") {
        Some(name) => (name, true),
        None => (text, false),
    };
    Ident { name: name.to_string(), span: span_of(&pair), raw }
}

fn number(pair: Pair<'_, Rule>) -> Number {
    let text = pair.as_str().to_string();
    let lower = text.to_ascii_lowercase();
    let unsigned = lower.trim_start_matches(['+', '-']);
    let negative = lower.starts_with('-');
    let value = if unsigned.starts_with("nan") {
        f64::NAN
    } else if unsigned.starts_with("inf") {
        if negative {
            f64::NEG_INFINITY
        } else {
            f64::INFINITY
        }
    } else {
        // The grammar only admits Rust-parsable decimal forms; a failure is still not a panic.
        text.parse::<f64>().unwrap_or(f64::NAN)
    };
    Number { value, text, span: span_of(&pair) }
}

fn unit(pair: Pair<'_, Rule>) -> Option<Unit> {
    let expr_pair = pair.into_inner().next()?;
    let span = span_of(&expr_pair);
    let text = expr_pair.as_str().to_string();
    Some(Unit { expr: unit_expr(expr_pair)?, text, span })
}

fn unit_expr(pair: Pair<'_, Rule>) -> Option<UnitExpr> {
    let span = span_of(&pair);
    let mut inner = pair.into_inner();
    let first = unit_factor(inner.next()?)?;
    let mut rest = Vec::new();
    while let Some(op) = inner.next() {
        rest.push((op.as_str() == "/", unit_factor(inner.next()?)?));
    }
    if rest.is_empty() {
        Some(first)
    } else {
        Some(UnitExpr::Chain(Box::new(first), rest, span))
    }
}

fn unit_factor(pair: Pair<'_, Rule>) -> Option<UnitExpr> {
    let mut inner = pair.into_inner();
    let atom = inner.next()?;
    let base = unit_atom(atom)?;
    match inner.next() {
        Some(power) => Some(UnitExpr::Pow(Box::new(base), number(power))),
        None => Some(base),
    }
}

fn unit_atom(pair: Pair<'_, Rule>) -> Option<UnitExpr> {
    let inner = pair.into_inner().next()?;
    match inner.as_rule() {
        Rule::unit_name => Some(UnitExpr::Name(ident(inner))),
        Rule::unit_one => Some(UnitExpr::One(span_of(&inner))),
        Rule::unit_expr => unit_expr(inner),
        _ => None,
    }
}

fn quantity(pair: Pair<'_, Rule>) -> Option<Quantity> {
    let span = span_of(&pair);
    let mut inner = pair.into_inner();
    let number = number(inner.next()?);
    let unit = match inner.next() {
        Some(u) => Some(unit(u)?),
        None => None,
    };
    Some(Quantity { number, unit, span })
}

fn range(pair: Pair<'_, Rule>) -> Option<RangeLit> {
    let span = span_of(&pair);
    let mut inner = pair.into_inner();
    let lo = number(inner.next()?);
    let hi = number(inner.next()?);
    let unit = match inner.next() {
        Some(u) => Some(unit(u)?),
        None => None,
    };
    Some(RangeLit { lo, hi, unit, span })
}

fn scale(pair: Pair<'_, Rule>) -> ScaleDecl {
    let span = span_of(&pair);
    let terms = pair.into_inner().filter(|p| p.as_rule() == Rule::ident).map(ident).collect();
    ScaleDecl { terms, span }
}

fn var_decl(pair: Pair<'_, Rule>) -> Option<VarDecl> {
    let span = span_of(&pair);
    let mut inner = pair.into_inner();
    let role_pair = inner.next()?;
    let role = if role_pair.as_str() == "input" { RoleAst::Input } else { RoleAst::Output };
    let name = ident(inner.next()?);
    let _kw_in = inner.next()?;
    let universe = range(inner.next()?)?;
    let terms_pair = inner.next()?;
    let terms = match terms_pair.as_rule() {
        Rule::kw_uniform => TermsDecl::Uniform(span_of(&terms_pair)),
        _ => {
            let tspan = span_of(&terms_pair);
            let mut defs = Vec::new();
            for def in terms_pair.into_inner() {
                defs.push(term_def(def)?);
            }
            TermsDecl::Explicit(defs, tspan)
        }
    };
    Some(VarDecl { role, name, universe, terms, span })
}

fn cell(pair: Pair<'_, Rule>) -> Option<Cell> {
    let inner = pair.into_inner().next()?;
    match inner.as_rule() {
        Rule::no_rule => Some(Cell::Empty(span_of(&inner))),
        _ => Some(Cell::Term(ident(inner.into_inner().next()?))),
    }
}

fn term_def(def: Pair<'_, Rule>) -> Option<TermDef> {
    let span = span_of(&def);
    let mut d = def.into_inner();
    let name = ident(d.next()?);
    let shape_pair = d.next()?;
    let shape = match shape_pair.as_rule() {
        Rule::tri_short => {
            let mut n = shape_pair.into_inner();
            ShapeAst::Short([number(n.next()?), number(n.next()?), number(n.next()?)])
        }
        _ => {
            let mut c = shape_pair.into_inner();
            let name = ident(c.next()?);
            let args_pair = c.next()?;
            let args_span = span_of(&args_pair);
            let mut args = Vec::new();
            for a in args_pair.into_inner() {
                let a = a.into_inner().next()?;
                let aspan = span_of(&a);
                args.push(match a.as_rule() {
                    Rule::number => Arg::Num(number(a)),
                    Rule::point => {
                        let mut xy = a.into_inner();
                        Arg::Point(number(xy.next()?), number(xy.next()?), aspan)
                    }
                    _ => Arg::Str(a.into_inner().next()?.as_str().to_string(), aspan),
                });
            }
            ShapeAst::Ctor { name, args, args_span }
        }
    };
    let height = match d.next() {
        Some(h) => Some(number(h.into_inner().nth(1)?)),
        None => None,
    };
    Some(TermDef { name, shape, height, span })
}

fn map_decl(pair: Pair<'_, Rule>) -> Option<MapDecl> {
    let span = span_of(&pair);
    let mut inner = pair.into_inner();
    let _kw = inner.next()?;
    let name = ident(inner.next()?);
    let head_pair = inner.next()?;
    let head = match head_pair.as_rule() {
        Rule::map_sig => {
            let mut inputs = Vec::new();
            let mut outputs = Vec::new();
            let mut outputs_paren = false;
            for p in head_pair.into_inner() {
                match p.as_rule() {
                    Rule::ident => inputs.push(ident(p)),
                    _ => {
                        outputs_paren = true;
                        outputs.extend(p.into_inner().map(ident));
                    }
                }
            }
            if !outputs_paren {
                outputs.push(inputs.pop()?);
            }
            MapHead::Sig { inputs, outputs, outputs_paren }
        }
        _ => MapHead::Base(ident(head_pair.into_inner().next()?)),
    };
    let mut items = Vec::new();
    for item in inner {
        if let Some(parsed) = map_item(item)? {
            items.push(parsed);
        }
    }
    Some(MapDecl { name, head, items, span })
}

/// One statement of a map body, of a rule block or of per-variable settings; `Some(None)` for a
/// pair that is no statement.
fn map_item(item: Pair<'_, Rule>) -> Option<Option<MapItem>> {
    let ispan = span_of(&item);
    let parsed = match item.as_rule() {
        Rule::op_setting => op_setting(item, ispan)?,
        Rule::defuzz_setting => MapItem::Defuzz(defuzz_setting(item.into_inner().next()?)?, ispan),
        Rule::outside_setting => MapItem::Outside(ident(item.into_inner().next()?), ispan),
        Rule::semantics_setting => MapItem::Semantics(ident(item.into_inner().next()?), ispan),
        Rule::default_setting => MapItem::Default(quantity(item.into_inner().next()?)?, ispan),
        Rule::lock_setting => MapItem::Lock(ident(item.into_inner().next()?), ispan),
        Rule::activation_setting => activation_setting(item, ispan)?,
        Rule::var_settings => {
            let mut i = item.into_inner();
            let role = if i.next()?.as_str() == "input" { RoleAst::Input } else { RoleAst::Output };
            let name = ident(i.next()?);
            MapItem::VarSettings(VarSettings { role, name, items: nested_items(i)?, span: ispan })
        }
        Rule::block_decl => {
            let mut i = item.into_inner();
            let name = ident(i.next()?);
            MapItem::Block(BlockAst { name, items: nested_items(i)?, span: ispan })
        }
        Rule::rule_line => MapItem::RuleLine(rule_line(item)?),
        Rule::rules_table => MapItem::Rules(rules_table(item, ispan)?),
        Rule::rule_override => rule_override(item, ispan)?,
        _ => return Some(None),
    };
    Some(Some(parsed))
}

/// `and min`, `or max`, `implication min`, `aggregation max`.
fn op_setting(item: Pair<'_, Rule>, span: std::ops::Range<usize>) -> Option<MapItem> {
    let mut i = item.into_inner();
    let kind = match i.next()?.as_str() {
        "and" => OpKind::And,
        "or" => OpKind::Or,
        "implication" => OpKind::Implication,
        _ => OpKind::Aggregation,
    };
    Some(MapItem::Op { kind, value: ident(i.next()?), span })
}

/// The body of `defuzzify ...`: `none`, `weighted KIND [MODE]`, or `KIND [SAMPLING]`.
fn defuzz_setting(d: Pair<'_, Rule>) -> Option<DefuzzAst> {
    Some(match d.as_rule() {
        Rule::defuzz_none => DefuzzAst::None(span_of(&d)),
        Rule::defuzz_weighted => {
            let mut w = d.into_inner().skip(1);
            let kind = ident(w.next()?);
            DefuzzAst::Weighted { kind, mode: w.next().map(ident) }
        }
        _ => {
            let mut w = d.into_inner();
            let kind = ident(w.next()?);
            let sampling = match w.next() {
                None => None,
                Some(s) => Some(match s.as_rule() {
                    Rule::defuzz_exact => SamplingAst::Exact(span_of(&s)),
                    Rule::defuzz_samples => SamplingAst::Samples(number(s.into_inner().next()?)),
                    _ => SamplingAst::Midpoint(number(s.into_inner().next()?)),
                }),
            };
            DefuzzAst::Integral { kind, sampling }
        }
    })
}

/// `activation KIND [OP] [ARGS...]`.
fn activation_setting(item: Pair<'_, Rule>, span: std::ops::Range<usize>) -> Option<MapItem> {
    let mut i = item.into_inner();
    let kind = ident(i.next()?);
    let mut op = None;
    let mut args = Vec::new();
    for p in i {
        match p.as_rule() {
            Rule::cmp_op => op = Some((p.as_str().to_string(), span_of(&p))),
            _ => args.push(number(p)),
        }
    }
    Some(MapItem::Activation(ActivationAst { kind, op, args, span }))
}

/// The map items nested in an `input X { ... }` / `output Y { ... }` or `block NAME { ... }`.
fn nested_items(pairs: pest::iterators::Pairs<'_, Rule>) -> Option<Vec<MapItem>> {
    let mut items = Vec::new();
    for p in pairs {
        if let Some(x) = map_item(p)? {
            items.push(x);
        }
    }
    Some(items)
}

/// `rules ROWS \ COLUMNS { header; rows }`.
fn rules_table(item: Pair<'_, Rule>, span: std::ops::Range<usize>) -> Option<RuleTable> {
    let mut t = item.into_inner();
    let _kw = t.next()?;
    let rows_var = ident(t.next()?);
    let cols_var = ident(t.next()?);
    let header_pair = t.next()?;
    let header_span = span_of(&header_pair);
    let header =
        header_pair.into_inner().map(|h| h.into_inner().next().map(ident)).collect::<Option<Vec<_>>>()?;
    let mut rows = Vec::new();
    for row in t {
        let rspan = span_of(&row);
        let mut r = row.into_inner();
        let label = ident(r.next()?);
        let cells = r.map(cell).collect::<Option<Vec<_>>>()?;
        rows.push(TableRow { label, cells, span: rspan });
    }
    Some(RuleTable { rows_var, cols_var, header, header_span, rows, span })
}

/// `rule A is X and B is Y -> Z`.
fn rule_override(item: Pair<'_, Rule>, span: std::ops::Range<usize>) -> Option<MapItem> {
    let mut r =
        item.into_inner().filter(|p| !matches!(p.as_rule(), Rule::kw_rule | Rule::kw_is | Rule::kw_and));
    let v0 = ident(r.next()?);
    let t0 = ident(r.next()?);
    let v1 = ident(r.next()?);
    let t1 = ident(r.next()?);
    let out = cell(r.next()?)?;
    Some(MapItem::Rule(RuleOverride { ante: [(v0, t0), (v1, t1)], out, span }))
}

fn rule_line(pair: Pair<'_, Rule>) -> Option<RuleLine> {
    let span = span_of(&pair);
    let mut antecedent = None;
    let mut conclusions = Vec::new();
    let mut weight = None;
    let mut after_with = false;
    for p in pair.into_inner() {
        match p.as_rule() {
            Rule::antecedent => antecedent = Some(ante(p)?),
            Rule::conclusion => conclusions.push(proposition(p)?),
            Rule::kw_with => after_with = true,
            Rule::number if after_with => weight = Some(number(p)),
            _ => {}
        }
    }
    Some(RuleLine { antecedent: antecedent?, conclusions, weight, span })
}

/// An `antecedent` or `conjunction` pair: its operands joined by its connective.
fn ante(pair: Pair<'_, Rule>) -> Option<AnteAst> {
    let is_or = pair.as_rule() == Rule::antecedent;
    let mut operands = Vec::new();
    let mut ops = Vec::new();
    for p in pair.into_inner() {
        match p.as_rule() {
            Rule::kw_or | Rule::kw_and => ops.push(span_of(&p)),
            Rule::proposition => operands.push(AnteAst::Prop(proposition(p)?)),
            _ => operands.push(ante(p)?),
        }
    }
    if operands.len() == 1 {
        return operands.pop();
    }
    Some(if is_or { AnteAst::Or(operands, ops) } else { AnteAst::And(operands, ops) })
}

fn proposition(pair: Pair<'_, Rule>) -> Option<PropAst> {
    let span = span_of(&pair);
    let mut var = None;
    let mut hedges = Vec::new();
    let mut term = None;
    let mut term_span = span.clone();
    for p in pair.into_inner() {
        match p.as_rule() {
            Rule::ident if var.is_none() => var = Some(ident(p)),
            Rule::ident => {
                term_span = span_of(&p);
                term = Some(ident(p));
            }
            Rule::kw_any => term_span = span_of(&p),
            Rule::prefix_not => hedges.push(HedgeAst::Not),
            Rule::hedge => hedges.push(match p.as_str() {
                "not" => HedgeAst::Not,
                "very" => HedgeAst::Very,
                "somewhat" => HedgeAst::Somewhat,
                "extremely" => HedgeAst::Extremely,
                _ => HedgeAst::Seldom,
            }),
            _ => {}
        }
    }
    Some(PropAst { var: var?, hedges, term, term_span, span })
}

fn param_lit(pair: Pair<'_, Rule>) -> Option<ParamLit> {
    let inner = pair.into_inner().next()?;
    match inner.as_rule() {
        Rule::range => Some(ParamLit::Range(range(inner)?)),
        _ => Some(ParamLit::Scalar(quantity(inner)?)),
    }
}

fn params_decl(pair: Pair<'_, Rule>, lines: &Lines<'_>) -> Option<ParamsDecl> {
    let span = span_of(&pair);
    let mut inner = pair.into_inner();
    let _kw = inner.next()?;
    let name = ident(inner.next()?);
    let mut entries = Vec::new();
    for e in inner {
        let espan = span_of(&e);
        let mut i = e.into_inner();
        let key = ident(i.next()?);
        let value = param_lit(i.next()?)?;
        let choice = match i.next() {
            Some(c) => Some(choice(c, lines, &key)?),
            None => None,
        };
        entries.push(ParamEntry { key, value, choice, span: espan });
    }
    Some(ParamsDecl { name, entries, span })
}

/// `choice [lo, hi] SPACING?` after the value of parameter `key`, from its `choice_range` pair,
/// with the parameter's line and the reason read from the comments above it.
fn choice(pair: Pair<'_, Rule>, lines: &Lines<'_>, key: &Ident) -> Option<ChoiceLit> {
    let whole = span_of(&pair);
    let mut inner = pair.into_inner();
    let (lo, hi) = (number(inner.next()?), number(inner.next()?));
    let mut unit_lit = None;
    let mut spacing = None;
    for p in inner {
        if p.as_rule() == Rule::choice_spacing {
            let s = if p.as_str() == "log" { Spacing::Log } else { Spacing::Lin };
            spacing = Some((s, span_of(&p)));
        } else {
            unit_lit = Some(unit(p)?);
        }
    }
    // The keyword is silent in the grammar: it is the last `choice` before the `[` (only blanks
    // and comments stand between them).
    let before = lines.source.get(..whole.start).unwrap_or("");
    let start = before.rfind("choice").unwrap_or(whole.start);
    let close =
        lines.source.get(hi.span.end..).and_then(|t| t.find(']')).map_or(whole.end, |k| hi.span.end + k + 1);
    let line = lines.index(key.span.start);
    Some(ChoiceLit {
        lo,
        hi,
        unit: unit_lit,
        spacing,
        span: start..whole.end,
        range_span: whole.start..close,
        line: line + 1,
        reason: lines.reason(line),
    })
}

/// The source as lines (a line ends at `\n`, `\r\n` or a lone `\r`), for what the parser reads
/// around a construct rather than in it: the line of a parameter and the comments above it
/// (which the grammar skips).
struct Lines<'a> {
    source: &'a str,
    /// Byte offset of the start of each line.
    starts: Vec<usize>,
}

impl<'a> Lines<'a> {
    fn new(source: &'a str) -> Self {
        let bytes = source.as_bytes();
        let mut starts = vec![0];
        for (i, &b) in bytes.iter().enumerate() {
            if b == b'\n' || (b == b'\r' && bytes.get(i + 1) != Some(&b'\n')) {
                starts.push(i + 1);
            }
        }
        Lines { source, starts }
    }

    /// The 0-based line of byte `pos`.
    fn index(&self, pos: usize) -> usize {
        self.starts.partition_point(|&s| s <= pos).saturating_sub(1)
    }

    /// The text of line `i`, without its line end.
    fn text(&self, i: usize) -> &'a str {
        let start = self.starts.get(i).copied().unwrap_or(self.source.len());
        let end = self.starts.get(i + 1).copied().unwrap_or(self.source.len());
        self.source.get(start..end).unwrap_or("").trim_end_matches(['\n', '\r'])
    }

    /// The reason of a choice on line `i`: the last `// CHOICE` paragraph of the comment block
    /// directly above line `i`, or above the group of entry lines directly above it (a blank
    /// line or a brace ends the search), its lines joined with spaces, without `//` and the
    /// `CHOICE:` prefix; empty if there is none.
    fn reason(&self, i: usize) -> String {
        let is_comment = |k: usize| self.text(k).trim_start().starts_with("//");
        let mut k = i;
        loop {
            if k == 0 {
                return String::new();
            }
            k -= 1;
            if is_comment(k) {
                break;
            }
            let code = self.text(k).split("//").next().unwrap_or("").trim();
            if code.is_empty() || code.contains(['{', '}']) {
                return String::new();
            }
        }
        let end = k;
        while k > 0 && is_comment(k - 1) {
            k -= 1;
        }
        let block: Vec<&str> =
            (k..=end).map(|j| self.text(j).trim_start().trim_start_matches('/').trim()).collect();
        let Some(first) = block.iter().rposition(|l| l.starts_with("CHOICE")) else { return String::new() };
        let text = block[first..].iter().filter(|l| !l.is_empty()).copied().collect::<Vec<_>>().join(" ");
        let text = text.strip_prefix("CHOICE").unwrap_or(&text).trim_start();
        text.strip_prefix(':').unwrap_or(text).trim().to_string()
    }
}

fn variant_decl(pair: Pair<'_, Rule>, lines: &Lines<'_>) -> Option<VariantDecl> {
    let span = span_of(&pair);
    let mut inner = pair.into_inner().peekable();
    let _kw = inner.next()?;
    let name = ident(inner.next()?);
    let mut parent = None;
    if inner.peek().map(|p| p.as_rule()) == Some(Rule::variant_parent) {
        parent = Some(ident(inner.next()?.into_inner().next()?));
    }
    let mut stmts = Vec::new();
    let mut choices = Vec::new();
    for s in inner {
        let sspan = span_of(&s);
        let stmt = match s.as_rule() {
            Rule::use_stmt => VariantStmt::Use(
                s.into_inner().filter(|p| p.as_rule() == Rule::ident).map(ident).collect(),
                sspan,
            ),
            Rule::slot_stmt => {
                let mut i = s.into_inner();
                let slot = match i.next()?.as_str() {
                    "mafm" => Slot::Mafm,
                    "dmrfm" => Slot::Dmrfm,
                    _ => Slot::Rqsfm,
                };
                let target = i.next()?;
                let map = if target.as_rule() == Rule::ident { Some(ident(target)) } else { None };
                VariantStmt::Slot(slot, map, sspan)
            }
            Rule::switch_stmt => {
                let mut i = s.into_inner();
                let sw = match i.next()?.as_str() {
                    "tank" => Switch::Tank,
                    "recovery" => Switch::Recovery,
                    "eps_measured" => Switch::EpsMeasured,
                    _ => Switch::StiffnessAdaptation,
                };
                let on = i.next()?.as_rule() == Rule::on;
                VariantStmt::Switch(sw, on, sspan)
            }
            Rule::fixed_stmt => {
                let mut i = s.into_inner().filter(|p| p.as_rule() != Rule::kw_fixed);
                let key = ident(i.next()?);
                let value = quantity(i.next()?)?;
                if let Some(c) = i.next() {
                    choices.push(("fixed", choice(c, lines, &key)?));
                }
                VariantStmt::Fixed(key, value, sspan)
            }
            Rule::set_stmt => {
                let mut i = s.into_inner().filter(|p| p.as_rule() != Rule::kw_set);
                let key = ident(i.next()?);
                let value = param_lit(i.next()?)?;
                if let Some(c) = i.next() {
                    choices.push(("set", choice(c, lines, &key)?));
                }
                VariantStmt::Set(key, value, sspan)
            }
            _ => continue,
        };
        stmts.push(stmt);
    }
    Some(VariantDecl { name, parent, stmts, choices, span })
}

/// A human description of what a grammar rule stands for, used in "expected ..." messages.
fn describe(rule: Rule) -> &'static str {
    match rule {
        Rule::EOI => "end of file",
        Rule::ident | Rule::variant_parent => "a name",
        Rule::keyword => "a keyword",
        Rule::number | Rule::unit_power => "a number",
        Rule::unit
        | Rule::unit_expr
        | Rule::unit_factor
        | Rule::unit_atom
        | Rule::unit_name
        | Rule::unit_one
        | Rule::unit_stop => "a unit",
        Rule::unit_op => "`*`, `·` or `/`",
        Rule::quantity | Rule::param_value => "a value",
        Rule::range => "a range `[lo, hi]`",
        Rule::scale_decl | Rule::kw_scale => "`scale`",
        Rule::var_decl | Rule::var_role => "a variable (`input`, `output`)",
        Rule::kw_input => "`input`",
        Rule::kw_output => "`output`",
        Rule::kw_in => "`in`",
        Rule::kw_uniform => "`uniform`",
        Rule::term_defs => "`{` and term definitions",
        Rule::term_def => "a term definition `TERM = (a, b, c)`",
        Rule::tri_short => "a triangle `(a, b, c)`",
        Rule::term_ctor => "a term shape `SHAPE(args)`",
        Rule::ctor_args => "arguments `(a, b, ...)`",
        Rule::ctor_arg => "a number, a point `(x, y)` or a string",
        Rule::point => "a point `(x, y)`",
        Rule::string | Rule::string_text => "a string `\"...\"`",
        Rule::term_height | Rule::kw_height => "`height`",
        Rule::map_outs => "the outputs `(out0, out1, ...)`",
        Rule::defuzz_integral => "a defuzzifier (`centroid`, `bisector`, `som`, `mom`, `lom`)",
        Rule::defuzz_weighted | Rule::kw_weighted => "`weighted`",
        Rule::weighted_mode => "`takagi_sugeno`, `tsukamoto` or `automatic`",
        Rule::defuzz_none => "`none`",
        Rule::activation_setting => "`activation`",
        Rule::cmp_op => "a comparison (`<`, `<=`, `==`, `!=`, `>=`, `>`)",
        Rule::lock_setting => "`lock`",
        Rule::var_settings => "per-variable settings `output NAME { ... }`",
        Rule::block_decl => "`block`",
        Rule::rule_line | Rule::kw_if => "a rule `if ... then ...`",
        Rule::antecedent | Rule::conjunction => "an antecedent `VAR is TERM`",
        Rule::proposition | Rule::conclusion => "a proposition `VAR is TERM`",
        Rule::hedge => "a hedge (`not`, `very`, `somewhat`, `extremely`, `seldom`)",
        Rule::kw_any => "`any`",
        Rule::prefix_not => "`not`",
        Rule::kw_then => "`then`",
        Rule::kw_or => "`or`",
        Rule::kw_with => "`with`",
        Rule::map_decl | Rule::kw_map => "`map`",
        Rule::map_sig => "a signature `(in0, in1) -> out`",
        Rule::map_base => "`: BASE`",
        Rule::op_setting | Rule::op_kind => "an operator setting (`and`, `or`, `implication`, `aggregation`)",
        Rule::kw_and => "`and`",
        Rule::defuzz_setting => "`defuzzify`",
        Rule::defuzz_exact => "`exact`",
        Rule::defuzz_samples => "`samples N`",
        Rule::defuzz_midpoint => "`midpoint N`",
        Rule::outside_setting => "`outside`",
        Rule::default_setting => "`default`",
        Rule::rules_table | Rule::kw_rules => "`rules`",
        Rule::table_header | Rule::header_term => "the header row of column terms",
        Rule::table_row => "a table row `TERM | cells`",
        Rule::table_cell | Rule::cell_term | Rule::no_rule => "a term or `-`",
        Rule::rule_override | Rule::kw_rule => "`rule`",
        Rule::kw_is => "`is`",
        Rule::params_decl | Rule::kw_params => "`params`",
        Rule::param_entry => "a parameter `key = value`",
        Rule::variant_decl | Rule::kw_variant => "`variant`",
        Rule::use_stmt | Rule::kw_use => "`use`",
        Rule::slot_stmt | Rule::slot_name => "a map slot (`mafm`, `dmrfm`, `rqsfm`)",
        Rule::switch_stmt | Rule::switch_name => {
            "a mechanism (`tank`, `recovery`, `stiffness_adaptation`, `eps_measured`)"
        }
        Rule::on => "`on`",
        Rule::off => "`off`",
        Rule::fixed_stmt | Rule::kw_fixed => "`fixed`",
        Rule::set_stmt | Rule::kw_set => "`set`",
        Rule::choice_range => "a range `[lo, hi]`",
        Rule::choice_spacing => "`log` or `lin`",
        Rule::file => "a declaration",
        _ => "something else",
    }
}

/// A literal token as an "expected ..." message shows it: the unit operators as the one
/// description of `unit_op` (so that `*`, `/` and `·` are not listed twice), the `_` that may
/// start a name as "a name".
fn describe_token(token: &str) -> String {
    match token {
        "*" | "/" | "·" => describe(Rule::unit_op).to_string(),
        "_" | "r#" => describe(Rule::ident).to_string(),
        _ => format!("`{token}`"),
    }
}

/// The furthest position the parser reached and what it expected there, each description once,
/// in the order found.
fn furthest(err: &pest::error::Error<Rule>) -> (usize, Vec<String>) {
    let mut pos = match err.location {
        pest::error::InputLocation::Pos(p) => p,
        pest::error::InputLocation::Span((s, _)) => s,
    };
    let mut expected: Vec<String> = Vec::new();
    let mut push = |d: String| {
        if !expected.contains(&d) {
            expected.push(d);
        }
    };
    match err.parse_attempts() {
        Some(a) if a.max_position >= pos => {
            pos = a.max_position;
            for stack in a.call_stacks() {
                if let Some(r) = stack.deepest.get_rule() {
                    if !matches!(r, Rule::keyword) {
                        push(describe(*r).to_string());
                    }
                }
            }
            for t in a.expected_tokens() {
                let token = t.to_string();
                let blank = token.chars().all(|c| c.is_whitespace() || c == '\u{feff}');
                if !blank && token != "//" && !token.contains("..") && token != "BUILTIN_RULE" {
                    push(describe_token(&token));
                }
            }
        }
        _ => {
            if let pest::error::ErrorVariant::ParsingError { positives, .. } = &err.variant {
                for r in positives {
                    push(describe(*r).to_string());
                }
            }
        }
    }
    (pos, expected)
}

/// What stands at the position where parsing failed.
enum Found {
    /// A keyword where a name is expected (`params in {`), with its span.
    Keyword(Span),
    /// Nothing but blanks and comments up to the end of the file.
    EndOfFile,
    /// Nothing but blanks or a comment up to the end of the line, in a construct that may not
    /// cross a line end (a unit, a table row).
    EndOfLine,
    /// Some text, with its span: up to the next blank.
    Text(Span),
}

impl Found {
    /// What stands at `pos` (a char boundary) of `source`; `name_expected` if a name is one of
    /// the things expected there.
    fn at(source: &str, pos: usize, name_expected: bool) -> Found {
        let is_ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
        let before = source.get(..pos).unwrap_or("");
        let after = source.get(pos..).unwrap_or("");
        let start = before.rfind(|c: char| !is_ident(c)).map_or(0, |i| i + 1);
        let end = pos + after.find(|c: char| !is_ident(c)).unwrap_or(after.len());
        let word = source.get(start..end).unwrap_or("");
        if name_expected && !word.is_empty() && FzParser::parse(Rule::keyword, word).is_ok() {
            return Found::Keyword(start..end);
        }
        let blank = |l: &str| {
            let l = l.trim();
            l.is_empty() || l.starts_with("//")
        };
        if after.split(['\n', '\r']).all(blank) {
            return Found::EndOfFile;
        }
        let line = after.trim_start_matches([' ', '\t']);
        if line.starts_with(['\n', '\r']) || line.starts_with("//") {
            return Found::EndOfLine;
        }
        let len = after.find(char::is_whitespace).unwrap_or(after.len());
        let len = if len == 0 { after.chars().next().map_or(0, char::len_utf8) } else { len };
        Found::Text(pos..pos + len)
    }
}

/// Converts a pest error into a diagnostic with a friendly "expected ..." message: what was
/// expected (each thing once), what was found (a keyword, the end of the line or file, or the
/// text, its control characters escaped), and a hint for the likely mistake.
fn syntax_error(source: &str, err: pest::error::Error<Rule>) -> Box<Diagnostic> {
    let (pos, expected) = furthest(&err);
    let pos = pos.min(source.len());
    let pos = (0..=pos).rev().find(|&p| source.is_char_boundary(p)).unwrap_or(0);
    let name = describe(Rule::ident);
    let found = Found::at(source, pos, expected.iter().any(|e| e == name));
    let (span, found_desc, found_text) = match &found {
        Found::Keyword(span) => {
            let word = source.get(span.clone()).unwrap_or("");
            (span.clone(), format!("the keyword `{word}`"), word)
        }
        Found::EndOfFile => (pos..pos, "end of file".to_string(), ""),
        Found::EndOfLine => (pos..pos, "the end of the line".to_string(), ""),
        Found::Text(span) => {
            let text = source.get(span.clone()).unwrap_or("");
            (span.clone(), format!("`{}`", crate::diag::escape_controls(text)), text)
        }
    };
    // Tokens tried inside a negative lookahead (`!keyword`) show up too: drop the text found.
    let found_tok = format!("`{found_text}`");
    let expected: Vec<String> = expected.into_iter().filter(|e| *e != found_tok).collect();
    let what = match expected.split_last() {
        None => "something else".to_string(),
        Some((last, [])) => last.clone(),
        Some((last, first)) => format!("{} or {}", first.join(", "), last),
    };
    let unit_expected = expected.iter().any(|e| e == describe(Rule::unit));
    let hint = match &found {
        Found::Keyword(_) => {
            format!(
                "`{found_text}` is a keyword of the language and cannot be a plain name; write it raw, \
                 `r#{found_text}`, or choose another name"
            )
        }
        Found::EndOfLine if unit_expected => {
            "a unit is written whole on the line of its number, e.g. `2000 N/m/N/s`".to_string()
        }
        Found::Text(_) if unit_expected && !found_text.starts_with(|c: char| c.is_ascii()) => {
            format!("units are written with ASCII names; {}", crate::front::fz::units::known_units())
        }
        _ if expected.iter().any(|e| e == "`->`") => {
            "a map's signature is written `map NAME(in0, in1) -> out`".to_string()
        }
        _ if expected.iter().any(|e| e == "`}`") => "every `{` needs a matching `}`".to_string(),
        _ if found_text.contains('\\') => {
            "a rule table is written `rules ROWS \\ COLUMNS { ... }`".to_string()
        }
        _ => "see rules/faac.fz for the language by example".to_string(),
    };
    let d = Diagnostic::error(
        "syntax",
        format!("expected {what}, found {found_desc}"),
        span,
        format!("expected {what}"),
    );
    Box::new(d.with_hint(hint))
}

#[cfg(test)]
mod tests {
    use super::{trimmed_len, unit_text};

    #[test]
    fn a_unit_as_written_gives_its_si_factor() {
        assert_eq!(unit_text("mm").map(|u| u.factor), Some(1e-3));
        assert_eq!(unit_text("N*s/m").map(|u| u.dim), Some(crate::ir::schema::Dim::DAMPING));
        assert_eq!(unit_text("N/m/N/s").map(|u| u.dim), Some(crate::ir::schema::Dim::STIFFNESS_GAIN));
        for bad in
            ["", "mm x", "furlong", "((((((((((((((((((((((((((((((((((m))))))))))))))))))))))))))))))))))"]
        {
            assert!(unit_text(bad).is_none(), "{bad}");
        }
    }

    #[test]
    fn trailing_blanks_and_comments_are_trimmed() {
        assert_eq!(trimmed_len("scale A B  \n\n"), 9);
        assert_eq!(trimmed_len("scale A B // five terms\n  // more\n"), 9);
        assert_eq!(trimmed_len("x = 2 N"), 7);
        assert_eq!(trimmed_len("// only a comment"), 0);
    }
}
