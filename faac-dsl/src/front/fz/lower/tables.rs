//! Rule tables: labels, header and row order, shape, cells and jumps between neighbours.

use super::error::{Axis, Direction, Duplicated, TableError};
use super::faac::FaacMap;
use super::Lowerer;
use crate::front::fz::ast::{self, Cell, Ident, Span};
use crate::ir::TermId;

/// A row of a rule table as written: each cell's term with its span, `None` for `-`.
type Row = Vec<Option<(TermId, Span)>>;

impl Lowerer {
    /// Checks a rule table and fills `map.rules` in signature order. `sig_ok`: the map's
    /// signature is valid; `vars_ok`: so are its inputs (then jumps between cells are reported).
    pub(super) fn table(
        &mut self,
        map: &mut FaacMap,
        spans: &mut [Option<Span>],
        t: &ast::RuleTable,
        inputs: &[Ident; 2],
        sig_ok: bool,
        vars_ok: bool,
    ) -> bool {
        let labels_ok = self.table_labels(map, t, inputs, sig_ok);
        if !self.scale_ok {
            return false;
        }
        let header_ok = self.axis(&t.header, t.header_span.clone(), Axis::Column);
        let row_labels: Vec<Ident> = t.rows.iter().map(|r| r.label.clone()).collect();
        let rows_span = match (t.rows.first(), t.rows.last()) {
            (Some(f), Some(l)) => f.span.start..l.span.end,
            _ => t.span.clone(),
        };
        let rows_ok = self.axis(&row_labels, rows_span, Axis::Row);
        let (written, cells_ok) = self.table_cells(t);
        if !(labels_ok && header_ok && rows_ok && cells_ok) {
            return false;
        }
        self.fill_rules(map, spans, t, &written);
        if vars_ok {
            self.jumps(&written);
        }
        true
    }

    /// Checks that rows and columns are labelled with the map's two inputs and sets
    /// `map.rows_input`; the labels are checked only if the signature is valid (`sig_ok`).
    fn table_labels(
        &mut self,
        map: &mut FaacMap,
        t: &ast::RuleTable,
        inputs: &[Ident; 2],
        sig_ok: bool,
    ) -> bool {
        let mut ok = sig_ok;
        let pos = |id: &Ident| inputs.iter().position(|x| x.name == id.name);
        let (rp, cp) = (pos(&t.rows_var), pos(&t.cols_var));
        for (label, p) in [(&t.rows_var, rp), (&t.cols_var, cp)] {
            if p.is_none() && sig_ok {
                self.report(TableError::LabelNotInput {
                    label: label.name.clone(),
                    map: map.name.clone(),
                    inputs: [inputs[0].name.clone(), inputs[1].name.clone()],
                    span: label.span.clone(),
                });
                ok = false;
            }
        }
        if rp.is_some() && rp == cp && sig_ok {
            self.report(TableError::SameLabels {
                label: t.rows_var.name.clone(),
                inputs: [inputs[0].name.clone(), inputs[1].name.clone()],
                span: t.cols_var.span.clone(),
            });
            ok = false;
        }
        map.rows_input = rp.unwrap_or(0);
        ok
    }

    /// The cells of the table as written (row by row: the term with its span, `None` for `-`),
    /// and whether every row has one cell per column and every cell is a term of the scale or `-`.
    fn table_cells(&mut self, t: &ast::RuleTable) -> (Vec<Row>, bool) {
        let mut written = Vec::new();
        let mut cells_ok = true;
        for row in &t.rows {
            if row.cells.len() != t.header.len() {
                self.report(TableError::Shape {
                    row: row.label.name.clone(),
                    cells: row.cells.len(),
                    columns: t.header.len(),
                    span: row.span.clone(),
                    header: t.header_span.clone(),
                });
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
        (written, cells_ok)
    }

    /// Copies the checked cells (header and rows exactly the scale in order, every row with one
    /// cell per term) into `map.rules` in signature order, with the span of each cell.
    fn fill_rules(&self, map: &mut FaacMap, spans: &mut [Option<Span>], t: &ast::RuleTable, written: &[Row]) {
        let n = self.scale.len();
        for (r, row) in written.iter().enumerate() {
            for (c, cell) in row.iter().enumerate() {
                let (i0, i1) = if map.rows_input == 0 { (r, c) } else { (c, r) };
                if let (Some(slot), Some(sp)) = (map.rules.get_mut(i0 * n + i1), spans.get_mut(i0 * n + i1)) {
                    *slot = cell.as_ref().map(|x| x.0);
                    *sp = Some(cell.as_ref().map_or_else(|| t.rows[r].cells[c].span(), |x| x.1.clone()));
                }
            }
        }
    }

    /// Checks that an axis (header row or row labels) lists the scale exactly, in order.
    fn axis(&mut self, labels: &[Ident], span: Span, axis: Axis) -> bool {
        let mut ok = true;
        let mut ids: Vec<(TermId, &Ident)> = Vec::new();
        for l in labels {
            match self.term(l) {
                None => ok = false,
                Some(k) => {
                    if let Some((_, prev)) = ids.iter().find(|(x, _)| *x == k) {
                        let what =
                            Duplicated::AxisTerm { axis, term: l.name.clone(), scale: self.scale.clone() };
                        let first = prev.span.clone();
                        self.duplicate(what, &first, &l.span);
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
            self.report(TableError::AxisMissing { axis, missing, scale: self.scale.clone(), span });
            return false;
        }
        if let Some(w) = ids.windows(2).find(|w| w[0].0 > w[1].0) {
            self.report(TableError::AxisOrder {
                axis,
                term: w[1].1.name.clone(),
                after: w[0].1.name.clone(),
                scale: self.scale.clone(),
                span: w[1].1.span.clone(),
            });
            return false;
        }
        true
    }

    /// Warns about neighbouring cells whose consequents differ by more than two terms.
    fn jumps(&mut self, written: &[Row]) {
        let mut found = Vec::new();
        for (r, row) in written.iter().enumerate() {
            for (c, cell) in row.iter().enumerate() {
                let right = row.get(c + 1).and_then(|x| x.as_ref());
                let below = written.get(r + 1).and_then(|x| x.get(c)).and_then(|x| x.as_ref());
                for (other, dir) in [(right, Direction::Horizontally), (below, Direction::Vertically)] {
                    if let (Some((k0, s0)), Some((k1, s1))) = (cell, other) {
                        if k0.abs_diff(*k1) > 2 {
                            found.push((s0.clone(), s1.clone(), *k0, *k1, dir));
                        }
                    }
                }
            }
        }
        for (first, second, k0, k1, direction) in found {
            let (from, to) = (
                self.scale.get(k0).cloned().unwrap_or_default(),
                self.scale.get(k1).cloned().unwrap_or_default(),
            );
            self.report(TableError::Jump { from, to, direction, distance: k0.abs_diff(k1), first, second });
        }
    }
}
