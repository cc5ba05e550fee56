//! Named curves over one axis, one panel per group ([`Curves`]): a fuzzy system's terms, one
//! panel per variable (`faac plot`), or a one-input map's outputs.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::annotate::{with_legend, Key, Swatch};
use super::axis::{padded, Axis};
use super::palette::colour;
use super::{chart_on, e, Figure};

/// One panel: curves over a shared horizontal axis, each named in the panel's legend.
#[derive(Debug, Clone)]
pub struct CurvePanel {
    /// The panel's caption.
    pub caption: String,
    /// Horizontal axis label.
    pub x_label: String,
    /// Horizontal range.
    pub x_range: (f64, f64),
    /// `(name, points)`; points need not be uniform; non-finite values are left out (the
    /// line breaks there).
    pub curves: Vec<(String, Vec<(f64, f64)>)>,
    /// Vertical markers: `(name, x)`, drawn dashed (a constant consequent, a held value).
    pub marks: Vec<(String, f64)>,
    /// A fixed vertical range (membership degrees: `[0, 1]`); else the data's.
    pub y_range: Option<(f64, f64)>,
    /// A line under the caption (what is not drawn, and why).
    pub note: Option<String>,
}

/// Panels of curves stacked top to bottom.
#[derive(Debug, Clone)]
pub struct Curves {
    /// Figure title.
    pub title: String,
    /// Vertical axis label, shared by the panels.
    pub y_label: String,
    /// The panels.
    pub panels: Vec<CurvePanel>,
}

/// The pieces of a curve between non-finite values.
fn pieces(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for &(x, y) in points {
        if x.is_finite() && y.is_finite() {
            out.last_mut().map(|p| p.push((x, y))).unwrap_or_default();
        } else if out.last().is_some_and(|p| !p.is_empty()) {
            out.push(Vec::new());
        }
    }
    out.retain(|p| !p.is_empty());
    out
}

impl Figure for Curves {
    fn size(&self) -> (u32, u32) {
        (820, 250 * self.panels.len().max(1) as u32 + 50)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 20)).map_err(e)?;
        let rows = body.split_evenly((self.panels.len().max(1), 1));
        for (area, p) in rows.iter().zip(&self.panels) {
            let area = area.titled(&p.caption, ("sans-serif", 15)).map_err(e)?;
            let area = match &p.note {
                Some(note) => area.titled(note, ("sans-serif", 12)).map_err(e)?,
                None => area,
            };
            let mut keys: Vec<Key> = p
                .curves
                .iter()
                .enumerate()
                .map(|(i, (n, _))| Key::new(n.clone(), Swatch::Line(colour(i), 2)))
                .collect();
            let first_mark = p.curves.len();
            keys.extend(
                p.marks
                    .iter()
                    .enumerate()
                    .map(|(i, (n, _))| Key::new(n.clone(), Swatch::Dashed(colour(first_mark + i)))),
            );
            let area = with_legend(&area, &keys)?;
            let ys: Vec<f64> = p.curves.iter().flat_map(|(_, pts)| pts.iter().map(|q| q.1)).collect();
            let y_range = p.y_range.unwrap_or_else(|| padded(&ys, 0.05));
            let x = Axis::linear(p.x_label.as_str(), p.x_range, 8);
            let y = Axis::linear(self.y_label.as_str(), y_range, 5);
            let mut chart = chart_on(&area, &x, &y, 60)?;
            for (i, (_, pts)) in p.curves.iter().enumerate() {
                let inside: Vec<(f64, f64)> =
                    pts.iter().map(|&(a, b)| (a, b.clamp(y_range.0, y_range.1))).collect();
                for piece in pieces(&inside) {
                    chart.draw_series(LineSeries::new(piece, colour(i).stroke_width(2))).map_err(e)?;
                }
            }
            for (k, (_, at)) in p.marks.iter().enumerate() {
                let c = colour(first_mark + k);
                let (lo, hi) = y_range;
                let dashes = (0..20).map(|j| {
                    let a = lo + (hi - lo) * f64::from(j) / 20.0;
                    PathElement::new(vec![(*at, a), (*at, a + (hi - lo) / 40.0)], c.stroke_width(2))
                });
                chart.draw_series(dashes).map_err(e)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_curve_breaks_at_non_finite_values() {
        let p = pieces(&[(0.0, 1.0), (1.0, f64::NAN), (2.0, 2.0), (3.0, 3.0), (4.0, f64::INFINITY)]);
        assert_eq!(p, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }
}
