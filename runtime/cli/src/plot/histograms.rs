//! Histograms of a map input over its universe, the samples clamped at each edge drawn apart
//! (the mechanisms experiment's coverage figure).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{e, fmt_num, Figure};

/// One histogram panel: counts over equal bins of a universe, with the samples clamped at
/// each edge drawn as separate bars outside it.
#[derive(Debug, Clone)]
pub struct HistPanel {
    /// Panel caption (the input and its universe).
    pub caption: String,
    /// Counts per bin over the universe.
    pub counts: Vec<u64>,
    /// Samples below and above the universe.
    pub clamped: (u64, u64),
}

/// Histogram panels side by side, shares of samples on a logarithmic axis.
#[derive(Debug, Clone)]
pub struct Histograms {
    /// Figure title.
    pub title: String,
    /// The panels.
    pub panels: Vec<HistPanel>,
}

impl Figure for Histograms {
    fn size(&self) -> (u32, u32) {
        (420 * self.panels.len().max(1) as u32 + 40, 380)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 20)).map_err(e)?;
        let cells = body.split_evenly((1, self.panels.len().max(1)));
        for (area, p) in cells.iter().zip(&self.panels) {
            let n = p.counts.len() as f64;
            let total = (p.counts.iter().sum::<u64>() + p.clamped.0 + p.clamped.1).max(1) as f64;
            let mut chart = ChartBuilder::on(area)
                .caption(p.caption.as_str(), ("sans-serif", 14))
                .margin(8)
                .x_label_area_size(34)
                .y_label_area_size(50)
                .build_cartesian_2d(-1.5..n + 1.5, (1e-5..1.0).log_scale())
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("bin over the universe (clamped samples at −1 and the right end)")
                .y_desc("share of samples")
                .x_labels(5)
                .x_label_formatter(&|v| fmt_num(*v))
                .y_label_formatter(&|v| fmt_num(*v))
                .label_style(("sans-serif", 11))
                .draw()
                .map_err(e)?;
            let bar = |x: f64, c: u64| (x, c as f64 / total);
            let bars: Vec<(f64, f64)> = p.counts.iter().enumerate().map(|(i, &c)| bar(i as f64, c)).collect();
            chart
                .draw_series(
                    bars.into_iter().filter(|b| b.1 > 0.0).map(|(x, y)| {
                        Rectangle::new([(x + 0.05, 1e-5), (x + 0.95, y)], BLUE.mix(0.7).filled())
                    }),
                )
                .map_err(e)?;
            let edges = [bar(-1.0, p.clamped.0), bar(n, p.clamped.1)];
            chart
                .draw_series(
                    edges.into_iter().filter(|b| b.1 > 0.0).map(|(x, y)| {
                        Rectangle::new([(x + 0.05, 1e-5), (x + 0.95, y)], RED.mix(0.8).filled())
                    }),
                )
                .map_err(e)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_histogram_draws() {
        let hist = Histograms {
            title: "hist".into(),
            panels: vec![HistPanel { caption: "x".into(), counts: vec![0, 5, 10], clamped: (2, 0) }],
        };
        let dir = std::env::temp_dir().join(format!("faac-hist-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let [svg, png] = super::super::save(&hist, &dir.join("hist")).unwrap();
        assert!(std::fs::read_to_string(&svg).unwrap().contains("share of samples"));
        assert!(std::fs::metadata(&png).unwrap().len() > 1000);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
