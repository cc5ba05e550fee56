//! Histograms of a map input over its universe, on the input's physical axis, the samples
//! clamped at each edge drawn apart, just outside it (the mechanisms experiment's coverage
//! figure).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::annotate::{with_legend, Key, Swatch};
use super::axis::{Axis, Scale};
use super::{chart_on, e, Figure};

/// One histogram panel: counts over equal bins of a universe, with the samples clamped at
/// each edge drawn as separate bars outside it.
#[derive(Debug, Clone)]
pub struct HistPanel {
    /// Panel caption (the input and the maps that read it).
    pub caption: String,
    /// The input's axis label with its unit, e.g. "f_e (N)".
    pub x_label: String,
    /// The universe `[lo, hi]` the bins cover, in the axis unit.
    pub range: (f64, f64),
    /// Counts per bin over the universe.
    pub counts: Vec<u64>,
    /// Samples below and above the universe.
    pub clamped: (u64, u64),
    /// A note drawn in the panel (the observed range), if any.
    pub note: Option<String>,
}

/// Histogram panels side by side, shares of samples on a logarithmic axis.
#[derive(Debug, Clone)]
pub struct Histograms {
    /// Figure title.
    pub title: String,
    /// The panels.
    pub panels: Vec<HistPanel>,
    /// The two legend keys (the bins, the clamped bars), when not a map input's universe.
    pub legend: Option<[String; 2]>,
}

/// The smallest share drawn (the floor of the log axis).
const FLOOR: f64 = 1e-5;
const IN_RANGE: RGBColor = RGBColor(31, 119, 180);
const CLAMPED: RGBColor = RGBColor(214, 39, 40);

impl Figure for Histograms {
    fn size(&self) -> (u32, u32) {
        (420 * self.panels.len().max(1) as u32 + 40, 400)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 20)).map_err(e)?;
        let [bins, clamped] = self.legend.clone().unwrap_or_else(|| {
            [
                "share of samples per bin of the universe".into(),
                "clamped below / above the universe (drawn just outside it)".into(),
            ]
        });
        let keys =
            [Key::new(bins, Swatch::Fill(IN_RANGE, 0.7)), Key::new(clamped, Swatch::Fill(CLAMPED, 0.8))];
        let body = with_legend(&body, &keys)?;
        let cells = body.split_evenly((1, self.panels.len().max(1)));
        for (area, p) in cells.iter().zip(&self.panels) {
            draw_panel(area, p)?;
        }
        Ok(())
    }
}

/// One panel: the bins over the universe, one clamped bar a bin wide beyond each edge.
fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &HistPanel) -> Result<(), String> {
    let area = area.titled(&p.caption, ("sans-serif", 14)).map_err(e)?;
    let (lo, hi) = p.range;
    #[allow(clippy::cast_precision_loss, reason = "a few bins")]
    let n = p.counts.len().max(1) as f64;
    let w = (hi - lo) / n;
    let total = (p.counts.iter().sum::<u64>() + p.clamped.0 + p.clamped.1).max(1) as f64;
    let scale = Scale::Log { floor: FLOOR };
    let x = Axis::linear(p.x_label.as_str(), (lo - 1.5 * w, hi + 1.5 * w), 5);
    let y = Axis { scale, ..Axis::linear("share of samples", (scale.to_axis(FLOOR), 0.0), 6) };
    let mut chart = chart_on(&area, &x, &y, 56)?;
    #[allow(clippy::cast_precision_loss, reason = "sample counts")]
    let bar = |x0: f64, c: u64, colour: RGBColor| {
        let share = c as f64 / total;
        (share > 0.0).then(|| {
            Rectangle::new(
                [(x0 + 0.05 * w, y.range.0), (x0 + 0.95 * w, scale.to_axis(share))],
                colour.mix(0.75).filled(),
            )
        })
    };
    #[allow(clippy::cast_precision_loss, reason = "a few bins")]
    let bins = p.counts.iter().enumerate().filter_map(|(i, &c)| bar(lo + i as f64 * w, c, IN_RANGE));
    chart.draw_series(bins).map_err(e)?;
    let edges = [bar(lo - w, p.clamped.0, CLAMPED), bar(hi, p.clamped.1, CLAMPED)];
    chart.draw_series(edges.into_iter().flatten()).map_err(e)?;
    // The universe's edges, so that the clamped bars read as outside it.
    let edge =
        |v: f64| PathElement::new(vec![(v, y.range.0), (v, y.range.1)], BLACK.mix(0.5).stroke_width(1));
    chart.draw_series([edge(lo), edge(hi)]).map_err(e)?;
    if let Some(note) = &p.note {
        let style = TextStyle::from(("sans-serif", 12).into_font()).pos(Pos::new(HPos::Left, VPos::Top));
        let at = EmptyElement::at((x.range.0, y.range.1)) + Text::new(note.clone(), (6, 4), style);
        chart.draw_series(std::iter::once(at)).map_err(e)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_histogram_draws() {
        let hist = Histograms {
            title: "hist".into(),
            panels: vec![HistPanel {
                caption: "x".into(),
                x_label: "f_e (N)".into(),
                range: (-5.5, 5.5),
                counts: vec![0, 5, 10],
                clamped: (2, 0),
                note: Some("observed −6 … 3 N".into()),
            }],
            legend: None,
        };
        let dir = std::env::temp_dir().join(format!("faac-hist-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let [svg, png] = super::super::save(&hist, &dir.join("hist")).unwrap();
        let svg = std::fs::read_to_string(&svg).unwrap();
        assert!(svg.contains("share of samples") && svg.contains("f_e (N)") && svg.contains("observed"));
        let texts = super::super::tests::texts(&svg);
        assert!(
            texts.iter().any(|t| t == "−5") && texts.iter().any(|t| t == "5"),
            "physical ticks: {texts:?}"
        );
        assert!(std::fs::metadata(&png).unwrap().len() > 1000);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
