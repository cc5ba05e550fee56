//! Figures of the study, drawn with plotters into SVG and PNG from one description.
//!
//! A figure implements [`Figure`] once, generically over the drawing backend, and [`save`] writes
//! it as `<stem>.svg` and `<stem>.png`. Text uses DejaVu Sans embedded in the binary (crate
//! `dejavu`), so PNGs render the same on a machine without system fonts.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// Error of drawing or writing a figure.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {path}: {message}")]
pub struct PlotError {
    /// The file being written.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

/// A figure that can draw itself on any plotters backend.
pub trait Figure {
    /// Pixel size (width, height).
    fn size(&self) -> (u32, u32);
    /// Draws the figure on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // A font that fails to parse is a build defect of the embedded asset, not a user error;
        // plotters then falls back to drawing no text, which the PNG check in the tests catches.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Writes `fig` as `<stem>.svg` and `<stem>.png`; returns both paths.
pub fn save(fig: &impl Figure, stem: &Path) -> Result<[PathBuf; 2], PlotError> {
    register_font();
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let err = |path: &Path, message: String| PlotError { path: path.to_path_buf(), message };
    {
        let root = SVGBackend::new(&svg, fig.size()).into_drawing_area();
        fig.draw(&root).map_err(|m| err(&svg, m))?;
        root.present().map_err(|e| err(&svg, e.to_string()))?;
    }
    {
        let root = BitMapBackend::new(&png, fig.size()).into_drawing_area();
        fig.draw(&root).map_err(|m| err(&png, m))?;
        root.present().map_err(|e| err(&png, e.to_string()))?;
    }
    Ok([svg, png])
}

fn e<E: std::fmt::Debug>(x: E) -> String {
    format!("{x:?}")
}

/// Keeps at most `max` points of a polyline, taking the extreme values of each bucket so that
/// spikes stay visible.
pub fn decimate(t: &[f64], y: &[f64], max: usize) -> Vec<(f64, f64)> {
    let n = t.len().min(y.len());
    if n <= max || max < 4 {
        return t.iter().zip(y).map(|(&a, &b)| (a, b)).collect();
    }
    let buckets = max / 2;
    let mut out = Vec::with_capacity(max);
    for k in 0..buckets {
        let lo = k * n / buckets;
        let hi = ((k + 1) * n / buckets).max(lo + 1);
        let (mut imin, mut imax) = (lo, lo);
        for i in lo..hi {
            if y[i] < y[imin] {
                imin = i;
            }
            if y[i] > y[imax] {
                imax = i;
            }
        }
        let (a, b) = if imin <= imax { (imin, imax) } else { (imax, imin) };
        out.push((t[a], y[a]));
        if b != a {
            out.push((t[b], y[b]));
        }
    }
    out
}

fn finite_range(series: &[&[f64]], pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &v in s.iter().filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        return (lo - 1.0, hi + 1.0);
    }
    let p = (hi - lo) * pad;
    (lo - p, hi + p)
}

/// Draws the series labels of `chart` at `pos`, in the one legend style of the study's figures.
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    pos: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(pos)
        .label_font(("sans-serif", 12))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .draw()
        .map_err(e)
}

/// One force-tracking panel: F and F_d over time.
#[derive(Debug, Clone)]
pub struct ForcePanel {
    /// Panel caption.
    pub caption: String,
    /// Time (s).
    pub t: Vec<f64>,
    /// Contact force (N).
    pub force: Vec<f64>,
    /// Desired force (N).
    pub force_d: Vec<f64>,
}

/// A grid of force panels: rows controllers, columns contact stiffnesses (Figs. 4–6).
#[derive(Debug, Clone)]
pub struct ForceGrid {
    /// Figure title.
    pub title: String,
    /// Row labels (controllers).
    pub rows: Vec<String>,
    /// Column labels (stiffnesses).
    pub cols: Vec<String>,
    /// Panels, row-major.
    pub panels: Vec<ForcePanel>,
    /// Common y range, if given; else per panel.
    pub y_range: Option<(f64, f64)>,
}

impl Figure for ForceGrid {
    fn size(&self) -> (u32, u32) {
        (360 * self.cols.len().max(1) as u32 + 60, 260 * self.rows.len().max(1) as u32 + 60)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 22)).map_err(e)?;
        let cells = body.split_evenly((self.rows.len().max(1), self.cols.len().max(1)));
        for (idx, (area, panel)) in cells.iter().zip(&self.panels).enumerate() {
            let (r, c) = (idx / self.cols.len().max(1), idx % self.cols.len().max(1));
            let caption =
                format!("{} · {}", self.rows.get(r).map_or("", |s| s), self.cols.get(c).map_or("", |s| s));
            let t_end = panel.t.last().copied().unwrap_or(1.0).max(1e-9);
            let (y0, y1) =
                self.y_range.unwrap_or_else(|| finite_range(&[&panel.force, &panel.force_d], 0.08));
            let mut chart = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", 15))
                .margin(8)
                .x_label_area_size(34)
                .y_label_area_size(46)
                .build_cartesian_2d(0.0..t_end, y0..y1)
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("time (s)")
                .y_desc("force (N)")
                .x_labels(6)
                .y_labels(6)
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(e)?;
            let clip = |v: f64| v.clamp(y0, y1);
            let f: Vec<(f64, f64)> =
                decimate(&panel.t, &panel.force, 1500).into_iter().map(|(a, b)| (a, clip(b))).collect();
            let fd: Vec<(f64, f64)> = decimate(&panel.t, &panel.force_d, 400);
            chart
                .draw_series(LineSeries::new(fd, RED.stroke_width(2)))
                .map_err(e)?
                .label("F_d")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RED.stroke_width(2)));
            chart
                .draw_series(LineSeries::new(f, BLUE.stroke_width(1)))
                .map_err(e)?
                .label("F")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLUE.stroke_width(2)));
            legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        }
        Ok(())
    }
}

/// One labelled time series of a profile.
#[derive(Debug, Clone)]
pub struct Series {
    /// Axis label with unit, e.g. "mass λ_M,3 (kg)".
    pub label: String,
    /// Values, one per time sample.
    pub values: Vec<f64>,
    /// A reference line drawn dashed-red (e.g. F_d), if any.
    pub reference: Option<Vec<f64>>,
}

/// Stacked panels sharing the time axis (Fig. 8: force, desired stiffness, mass, damping).
#[derive(Debug, Clone)]
pub struct Profile {
    /// Figure title.
    pub title: String,
    /// Time (s).
    pub t: Vec<f64>,
    /// Panels, top to bottom.
    pub series: Vec<Series>,
}

impl Figure for Profile {
    fn size(&self) -> (u32, u32) {
        (900, 180 * self.series.len().max(1) as u32 + 50)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 20)).map_err(e)?;
        let rows = body.split_evenly((self.series.len().max(1), 1));
        let t_end = self.t.last().copied().unwrap_or(1.0).max(1e-9);
        for (area, s) in rows.iter().zip(&self.series) {
            let refs: Vec<&[f64]> =
                std::iter::once(s.values.as_slice()).chain(s.reference.as_deref()).collect();
            let (y0, y1) = finite_range(&refs, 0.08);
            let mut chart = ChartBuilder::on(area)
                .margin(6)
                .x_label_area_size(30)
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..t_end, y0..y1)
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("time (s)")
                .y_desc(s.label.as_str())
                .x_labels(10)
                .y_labels(5)
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(e)?;
            if let Some(r) = &s.reference {
                chart
                    .draw_series(LineSeries::new(decimate(&self.t, r, 400), RED.stroke_width(2)))
                    .map_err(e)?;
            }
            chart.draw_series(LineSeries::new(decimate(&self.t, &s.values, 2000), BLUE)).map_err(e)?;
        }
        Ok(())
    }
}

/// A map surface as a heatmap with a colour bar.
#[derive(Debug, Clone)]
pub struct Heatmap {
    /// Figure title.
    pub title: String,
    /// Horizontal axis label with unit.
    pub x_label: String,
    /// Vertical axis label with unit.
    pub y_label: String,
    /// Horizontal range.
    pub x_range: (f64, f64),
    /// Vertical range.
    pub y_range: (f64, f64),
    /// Values `z[j][i]` at x index i, y index j on a uniform grid over the ranges.
    pub z: Vec<Vec<f64>>,
    /// Label of the value with unit.
    pub z_label: String,
}

impl Figure for Heatmap {
    fn size(&self) -> (u32, u32) {
        (640, 520)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 20)).map_err(e)?;
        let (plot, bar) = body.split_horizontally(540);
        let ny = self.z.len();
        let nx = self.z.first().map_or(0, Vec::len);
        let flat: Vec<f64> = self.z.iter().flatten().copied().collect();
        let (zmin, zmax) = finite_range(&[&flat], 0.0);
        let (x0, x1) = self.x_range;
        let (y0, y1) = self.y_range;
        let mut chart = ChartBuilder::on(&plot)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(e)?;
        let dx = (x1 - x0) / nx.max(1) as f64;
        let dy = (y1 - y0) / ny.max(1) as f64;
        let colour = |v: f64| {
            let u = if zmax > zmin { ((v - zmin) / (zmax - zmin)).clamp(0.0, 1.0) } else { 0.5 };
            ViridisRGB::get_color(u)
        };
        chart
            .draw_series(self.z.iter().enumerate().flat_map(|(j, row)| {
                row.iter().enumerate().map(move |(i, &v)| {
                    let xa = x0 + i as f64 * dx;
                    let ya = y0 + j as f64 * dy;
                    Rectangle::new([(xa, ya), (xa + dx, ya + dy)], colour(v).filled())
                })
            }))
            .map_err(e)?;
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(10)
            .margin_bottom(50)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, zmin..zmax.max(zmin + 1e-12))
            .map_err(e)?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(self.z_label.as_str())
            .label_style(("sans-serif", 11))
            .draw()
            .map_err(e)?;
        let steps = 64;
        let h = (zmax - zmin) / steps as f64;
        cb.draw_series((0..steps).map(|k| {
            let a = zmin + k as f64 * h;
            Rectangle::new([(0.0, a), (1.0, a + h)], colour(a + h / 2.0).filled())
        }))
        .map_err(e)?;
        Ok(())
    }
}

/// A grouped bar chart: one group per label, one bar per series.
#[derive(Debug, Clone)]
pub struct Bars {
    /// Figure title.
    pub title: String,
    /// Group labels (variants).
    pub groups: Vec<String>,
    /// Series: (name, one value per group).
    pub series: Vec<(String, Vec<f64>)>,
    /// Value axis label with unit.
    pub y_label: String,
}

impl Figure for Bars {
    fn size(&self) -> (u32, u32) {
        (120 * self.groups.len().max(1) as u32 + 200, 460)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 20)).map_err(e)?;
        let all: Vec<f64> = self.series.iter().flat_map(|(_, v)| v.iter().copied()).collect();
        let ymax = all.iter().copied().filter(|v| v.is_finite()).fold(0.0, f64::max).max(1e-9) * 1.15;
        let n = self.groups.len().max(1);
        let k = self.series.len().max(1);
        let mut chart = ChartBuilder::on(&body)
            .margin(10)
            .x_label_area_size(60)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..n as f64, 0.0..ymax)
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .x_desc("variant")
            .y_desc(self.y_label.as_str())
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(e)?;
        // One label under the centre of each group (tick labels would be thinned by plotters).
        let label_style =
            TextStyle::from(("sans-serif", 12).into_font()).pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ));
        for (g, name) in self.groups.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(g as f64 + 0.5, 0.0));
            root.draw(&Text::new(name.clone(), (px, py + 6), label_style.clone())).map_err(e)?;
        }
        let palette = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
        for (s, (name, values)) in self.series.iter().enumerate() {
            let col = palette[s % palette.len()];
            let w = 0.8 / k as f64;
            chart
                .draw_series(values.iter().enumerate().map(move |(g, &v)| {
                    let xa = g as f64 + 0.1 + s as f64 * w;
                    let v = if v.is_finite() { v } else { 0.0 };
                    Rectangle::new([(xa, 0.0), (xa + w * 0.9, v)], col.mix(0.8).filled())
                }))
                .map_err(e)?
                .label(name.as_str())
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], col.filled()));
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    }
}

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
    fn decimation_keeps_extremes() {
        let t: Vec<f64> = (0..10_000).map(|i| i as f64).collect();
        let mut y = vec![0.0; 10_000];
        y[5_555] = 7.0;
        y[1_234] = -3.0;
        let d = decimate(&t, &y, 100);
        assert!(d.len() <= 100);
        assert!(d.contains(&(5555.0, 7.0)));
        assert!(d.contains(&(1234.0, -3.0)));
    }

    #[test]
    fn every_figure_renders_svg_with_text_and_png() {
        let dir = std::env::temp_dir().join(format!("faac-plot-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t: Vec<f64> = (0..500).map(|i| i as f64 * 0.002).collect();
        let f: Vec<f64> = t.iter().map(|x| 20.0 * (1.0 - (-x * 10.0).exp())).collect();
        let panel =
            ForcePanel { caption: String::new(), t: t.clone(), force: f.clone(), force_d: vec![20.0; 500] };
        let grid = ForceGrid {
            title: "grid".into(),
            rows: vec!["a".into()],
            cols: vec!["k1".into(), "k2".into()],
            panels: vec![panel.clone(), panel],
            y_range: None,
        };
        let profile = Profile {
            title: "profile".into(),
            t: t.clone(),
            series: vec![Series { label: "force (N)".into(), values: f, reference: Some(vec![20.0; 500]) }],
        };
        let heat = Heatmap {
            title: "heat".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_range: (-1.0, 1.0),
            y_range: (0.0, 2.0),
            z: vec![vec![0.0, 1.0], vec![2.0, 3.0]],
            z_label: "z".into(),
        };
        let bars = Bars {
            title: "bars".into(),
            groups: vec!["v1".into(), "v2".into()],
            series: vec![("A".into(), vec![1.0, 2.0])],
            y_label: "N".into(),
        };
        let hist = Histograms {
            title: "hist".into(),
            panels: vec![HistPanel { caption: "x".into(), counts: vec![0, 5, 10], clamped: (2, 0) }],
        };
        for (name, paths) in [
            ("hist", save(&hist, &dir.join("hist")).unwrap()),
            ("grid", save(&grid, &dir.join("grid")).unwrap()),
            ("profile", save(&profile, &dir.join("profile")).unwrap()),
            ("heat", save(&heat, &dir.join("heat")).unwrap()),
            ("bars", save(&bars, &dir.join("bars")).unwrap()),
        ] {
            let svg = std::fs::read_to_string(&paths[0]).unwrap();
            assert!(svg.contains("<svg") && svg.contains("<text"), "{name}: svg without text");
            let png = std::fs::read(&paths[1]).unwrap();
            assert_eq!(&png[1..4], b"PNG", "{name}: not a png");
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
