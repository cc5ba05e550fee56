//! The sizes of a `.fz` file, counted on its syntax tree before anything is lowered
//! (`ir/limits.rs`): the scale's terms, each variable's terms, the variables, the terms of all
//! variables, the maps, the variables of one signature and the rules of all maps. A rule table
//! counts one rule per cell of its grid (its row variable's terms × its column variable's),
//! which is what lowering allocates for it, whatever cells are written.

use std::collections::HashMap;

use crate::analysis::checks;
use crate::diag::Diagnostic;
use crate::front::fz::ast::{self, Item, MapHead, MapItem, Span, TermsDecl};
use crate::ir::limits::Size;

/// The first size of `file` over its limit, as one diagnostic at the item that exceeds it.
pub(super) fn check(file: &ast::File) -> Result<(), Box<Diagnostic>> {
    let scale = file.items.iter().find_map(|i| if let Item::Scale(s) = i { Some(s) } else { None });
    let scale_len = scale.map_or(0, |s| s.terms.len());
    if let Some(s) = scale {
        over(Size::ScaleTerms, s.terms.len(), |k| s.terms[k].span.clone())?;
    }
    let vars: Vec<&ast::VarDecl> =
        file.items.iter().filter_map(|i| if let Item::Var(v) = i { Some(v) } else { None }).collect();
    over(Size::Variables, vars.len(), |k| vars[k].span.clone())?;
    let mut terms: HashMap<&str, usize> = HashMap::new();
    let mut total = 0;
    for v in &vars {
        let n = match &v.terms {
            TermsDecl::Uniform(_) => scale_len,
            TermsDecl::Explicit(defs, _) => {
                over(Size::TermsPerVariable, defs.len(), |k| defs[k].span.clone())?;
                defs.len()
            }
        };
        total += n;
        over(Size::Terms, total, |_| v.span.clone())?;
        terms.entry(v.name.name.as_str()).or_insert(n);
    }
    let maps: Vec<&ast::MapDecl> =
        file.items.iter().filter_map(|i| if let Item::Map(m) = i { Some(m) } else { None }).collect();
    over(Size::Maps, maps.len(), |k| maps[k].name.span.clone())?;
    let mut rules = 0;
    for m in &maps {
        if let MapHead::Sig { inputs, outputs, .. } = &m.head {
            let sig: Vec<&ast::Ident> = inputs.iter().chain(outputs).collect();
            over(Size::Variables, sig.len(), |k| sig[k].span.clone())?;
        }
        count_rules(&m.items, &terms, &mut rules)?;
    }
    Ok(())
}

/// Adds the rules of `items` (and of their blocks) to `rules`; the diagnostic at the item that
/// takes it over [`Size::Rules`].
fn count_rules(
    items: &[MapItem],
    terms: &HashMap<&str, usize>,
    rules: &mut usize,
) -> Result<(), Box<Diagnostic>> {
    for item in items {
        let (n, span) = match item {
            MapItem::RuleLine(r) => (1, r.span.clone()),
            MapItem::Rule(r) => (1, r.span.clone()),
            MapItem::Rules(t) => {
                let side = |id: &ast::Ident, written: usize| {
                    terms.get(id.name.as_str()).map_or(written, |&n| n.max(written))
                };
                let cols = t.rows.iter().map(|r| r.cells.len()).max().unwrap_or(0).max(t.header.len());
                (side(&t.rows_var, t.rows.len()).saturating_mul(side(&t.cols_var, cols)), t.span.clone())
            }
            MapItem::Block(b) => {
                count_rules(&b.items, terms, rules)?;
                continue;
            }
            _ => continue,
        };
        *rules = rules.saturating_add(n);
        over(Size::Rules, *rules, |_| span.clone())?;
    }
    Ok(())
}

/// `Ok` if `n` items of `what` are within the limit; else the refusal at the first item too
/// many, `at(limit)` (0-based).
fn over(what: Size, n: usize, at: impl Fn(usize) -> Span) -> Result<(), Box<Diagnostic>> {
    checks::size(what, n).map_err(|r| Box::new(r.at(at(what.limit()))))
}
