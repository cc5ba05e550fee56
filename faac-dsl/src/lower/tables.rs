//! Rule tables: labels, header and row order, shape, cells and jumps between neighbours.

use super::Lowerer;
use crate::ast::{self, Cell, Ident, Span};
use crate::diag::Diagnostic;
use crate::ir::{self, TermId};

impl Lowerer {
    /// Checks a rule table and fills `map.rules` in signature order.
    pub(super) fn table(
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
    pub(super) fn axis(&mut self, labels: &[Ident], span: Span, what: &str) -> bool {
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
    pub(super) fn jumps(&mut self, written: &[Vec<Option<(TermId, Span)>>]) {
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
}
