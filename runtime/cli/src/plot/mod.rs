//! Figures drawn with plotters into SVG and PNG from one description, generic over what they
//! show: time-series grids and stacked profiles ([`ForceGrid`], [`Profile`]), summaries
//! ([`Heatmap`], [`Bars`], [`SpreadGrid`], [`Histograms`]) and labelled categorical cells
//! ([`cells::CellGrid`]). The study (`crate::study::report`) and `faac run` build them from
//! their own data; nothing here knows the study.
//!
//! A figure implements [`Figure`] once, generically over the drawing backend, and [`save`] writes
//! it as `<stem>.svg` and `<stem>.png`. Text uses DejaVu Sans embedded in the binary (crate
//! `dejavu`), so PNGs render the same on a machine without system fonts.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

pub mod annotate;
pub mod axis;
pub mod cells;
mod histograms;
mod summary;

pub use annotate::{Key, Marks, Shade, Swatch, VLine};
pub use axis::{fmt_num, fmt_tick, Scale};
pub use histograms::{HistPanel, Histograms};
pub use summary::{Bars, Heatmap, Spread, SpreadGrid, SpreadPanel};

use annotate::{draw_outside, with_legend};
use axis::{mesh, y_range, Axis, Chart};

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
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    save_as(fig, &svg)?;
    save_as(fig, &png)?;
    Ok([svg, png])
}

/// Writes `fig` to `path`: SVG when its extension is `svg`, otherwise a bitmap in the format
/// of the extension (`png`). [`crate::out_dir::OutDir::write`] gives it a temporary path with
/// the extension of the name it is renamed to.
pub fn save_as(fig: &impl Figure, path: &Path) -> Result<(), PlotError> {
    register_font();
    let err = |message: String| PlotError { path: path.to_path_buf(), message };
    if path.extension().is_some_and(|e| e == "svg") {
        let root = SVGBackend::new(path, fig.size()).into_drawing_area();
        fig.draw(&root).map_err(err)?;
        root.present().map_err(|e| err(e.to_string()))
    } else {
        let root = BitMapBackend::new(path, fig.size()).into_drawing_area();
        fig.draw(&root).map_err(err)?;
        root.present().map_err(|e| err(e.to_string()))
    }
}

/// A plotters error as text.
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

/// Builds the chart of one panel on `area` with the axes `x` and `y` (ranges in axis
/// coordinates) and draws its mesh: the one chart layout of every figure.
pub(crate) fn chart_on<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    x: &Axis,
    y: &Axis,
    y_label_area: u32,
) -> Result<Chart<'a, DB>, String> {
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(38)
        .y_label_area_size(y_label_area)
        .build_cartesian_2d(x.range.0..x.range.1, y.range.0..y.range.1)
        .map_err(e)?;
    mesh(&mut chart, x, y)?;
    Ok(chart)
}

/// A time series decimated to at most `max` points, each value clamped into `(lo, hi)` (what
/// lies outside is annotated by [`draw_outside`]) and non-finite samples left out.
fn clamped(t: &[f64], y: &[f64], max: usize, (lo, hi): (f64, f64)) -> Vec<(f64, f64)> {
    decimate(t, y, max)
        .into_iter()
        .filter(|(_, v)| v.is_finite())
        .map(|(a, v)| (a, v.clamp(lo, hi)))
        .collect()
}

/// The end of a time axis.
fn t_end(t: &[f64]) -> f64 {
    t.last().copied().filter(|v| v.is_finite() && *v > 0.0).unwrap_or(1.0)
}

/// One force-tracking panel: F and F_d over time, with its time marks.
#[derive(Debug, Clone)]
pub struct ForcePanel {
    /// Time (s).
    pub t: Vec<f64>,
    /// Contact force (N).
    pub force: Vec<f64>,
    /// Desired force (N).
    pub force_d: Vec<f64>,
    /// Contact spans, change of F_d, …
    pub marks: Marks,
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
    /// A range shared by every panel (values outside are annotated, see [`y_range`]); else each
    /// panel's own data range.
    pub y_range: Option<(f64, f64)>,
}

impl Figure for ForceGrid {
    fn size(&self) -> (u32, u32) {
        (430 * self.cols.len().max(1) as u32 + 20, 300 * self.rows.len().max(1) as u32 + 50)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 22)).map_err(e)?;
        let ncols = self.cols.len().max(1);
        let cells = body.split_evenly((self.rows.len().max(1), ncols));
        for (idx, (cell, panel)) in cells.iter().zip(&self.panels).enumerate() {
            let (r, c) = (idx / ncols, idx % ncols);
            let caption =
                format!("{} · {}", self.rows.get(r).map_or("", |s| s), self.cols.get(c).map_or("", |s| s));
            let area = cell.titled(&caption, ("sans-serif", 15)).map_err(e)?;
            let mut keys = vec![Key::new("F", Swatch::Line(BLUE, 2)), Key::new("F_d", Swatch::Line(RED, 2))];
            keys.extend(panel.marks.keys());
            let area = with_legend(&area, &keys)?;
            let yr = y_range(&panel.t, &[&panel.force, &panel.force_d], self.y_range, 0.08);
            let xs = (0.0, t_end(&panel.t));
            let ys = (yr.lo, yr.hi);
            let mut chart =
                chart_on(&area, &Axis::linear("time (s)", xs, 6), &Axis::linear("force (N)", ys, 6), 48)?;
            panel.marks.draw_under(&mut chart, ys)?;
            chart
                .draw_series(LineSeries::new(clamped(&panel.t, &panel.force_d, 400, ys), RED.stroke_width(2)))
                .map_err(e)?;
            chart
                .draw_series(LineSeries::new(clamped(&panel.t, &panel.force, 1500, ys), BLUE.stroke_width(1)))
                .map_err(e)?;
            panel.marks.draw_over(&mut chart, ys)?;
            draw_outside(&mut chart, &yr, xs, "N", "s")?;
        }
        Ok(())
    }
}

/// One labelled time series of a profile.
#[derive(Debug, Clone)]
pub struct Series {
    /// Axis label with unit, e.g. "mass λ_M3 (kg)"; the legend names the series by the label
    /// without its unit.
    pub label: String,
    /// Values, one per time sample.
    pub values: Vec<f64>,
    /// A reference drawn red (e.g. F_d), with its legend name, if any.
    pub reference: Option<(String, Vec<f64>)>,
}

impl Series {
    /// The legend name: the label without a trailing " (unit)".
    fn key(&self) -> &str {
        self.label.rsplit_once(" (").map_or(self.label.as_str(), |(name, _)| name)
    }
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
    /// Time marks drawn on every panel (contact spans, end of dwell, …).
    pub marks: Marks,
}

impl Figure for Profile {
    fn size(&self) -> (u32, u32) {
        (900, 200 * self.series.len().max(1) as u32 + 50)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 20)).map_err(e)?;
        let rows = body.split_evenly((self.series.len().max(1), 1));
        let xs = (0.0, t_end(&self.t));
        for (area, s) in rows.iter().zip(&self.series) {
            let mut keys = vec![Key::new(s.key(), Swatch::Line(BLUE, 2))];
            keys.extend(s.reference.iter().map(|(name, _)| Key::new(name.clone(), Swatch::Line(RED, 2))));
            keys.extend(self.marks.keys());
            let area = with_legend(area, &keys)?;
            let refs: Vec<&[f64]> = std::iter::once(s.values.as_slice())
                .chain(s.reference.as_ref().map(|(_, r)| r.as_slice()))
                .collect();
            let yr = y_range(&self.t, &refs, None, 0.08);
            let ys = (yr.lo, yr.hi);
            let mut chart = chart_on(
                &area,
                &Axis::linear("time (s)", xs, 10),
                &Axis::linear(s.label.as_str(), ys, 5),
                72,
            )?;
            self.marks.draw_under(&mut chart, ys)?;
            if let Some((_, r)) = &s.reference {
                chart
                    .draw_series(LineSeries::new(clamped(&self.t, r, 400, ys), RED.stroke_width(2)))
                    .map_err(e)?;
            }
            chart.draw_series(LineSeries::new(clamped(&self.t, &s.values, 2000, ys), BLUE)).map_err(e)?;
            self.marks.draw_over(&mut chart, ys)?;
            draw_outside(&mut chart, &yr, xs, "", "s")?;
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

    /// The text elements of an SVG file, trimmed.
    fn texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| t.split_once('>').and_then(|(_, rest)| rest.split_once("</text>")))
            .map(|(text, _)| text.trim().to_string())
            .collect()
    }

    #[test]
    fn every_figure_renders_svg_with_text_and_png() {
        let dir = std::env::temp_dir().join(format!("faac-plot-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t: Vec<f64> = (0..500).map(|i| i as f64 * 0.002).collect();
        let f: Vec<f64> = t.iter().map(|x| 20.0 * (1.0 - (-x * 10.0).exp())).collect();
        let marks = Marks {
            shades: vec![Shade { label: "in contact".into(), spans: vec![(0.1, 0.5), (0.6, 0.998)] }],
            lines: vec![VLine { label: "F_d change".into(), x: 0.5 }],
        };
        let mut peaked = f.clone();
        peaked[40] = 412.0;
        let panel =
            ForcePanel { t: t.clone(), force: peaked, force_d: vec![20.0; 500], marks: marks.clone() };
        let grid = ForceGrid {
            title: "grid".into(),
            rows: vec!["a".into()],
            cols: vec!["k1".into(), "k2".into()],
            panels: vec![panel.clone(), panel],
            y_range: Some((0.0, 40.0)),
        };
        let profile = Profile {
            title: "profile".into(),
            t: t.clone(),
            series: vec![Series {
                label: "force (N)".into(),
                values: f,
                reference: Some(("F_d".into(), vec![20.0; 500])),
            }],
            marks,
        };
        let heat = Heatmap {
            title: "heat".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_range: (-5e6, 5e6),
            y_range: (0.0, 2e-3),
            z: vec![vec![0.0, 1.0], vec![2.0, 3.0]],
            z_label: "z".into(),
        };
        let bars = Bars {
            title: "bars".into(),
            groups: vec!["v1".into(), "v2".into()],
            series: vec![("A".into(), vec![0.0, 1200.0]), ("B".into(), vec![f64::NAN, 0.5])],
            y_label: "overshoot (%)".into(),
            unit: "%".into(),
            scale: Scale::for_values([0.0, 1200.0, 0.5]),
            integer: false,
        };
        let spread = SpreadGrid {
            title: "spread".into(),
            names: vec!["a".into(), "b".into()],
            panels: vec![SpreadPanel {
                caption: "Case A".into(),
                lines: vec![
                    vec![
                        Spread { x: 1e3, lo: 1.0, mid: 2.0, hi: 3.0 },
                        Spread { x: 1e6, lo: 0.0, mid: 0.01, hi: 50.0 },
                    ],
                    vec![],
                ],
            }],
            x_label: "k_e (N/m)".into(),
            x_scale: Scale::for_values([1e3, 1e6]),
            y_label: "STD (N)".into(),
            y_scale: Scale::for_values([0.0, 0.01, 50.0]),
            unit: "N".into(),
        };
        for (name, paths) in [
            ("grid", save(&grid, &dir.join("grid")).unwrap()),
            ("profile", save(&profile, &dir.join("profile")).unwrap()),
            ("heat", save(&heat, &dir.join("heat")).unwrap()),
            ("bars", save(&bars, &dir.join("bars")).unwrap()),
            ("spread", save(&spread, &dir.join("spread")).unwrap()),
        ] {
            let svg = std::fs::read_to_string(&paths[0]).unwrap();
            assert!(svg.contains("<svg") && svg.contains("<text"), "{name}: svg without text");
            for t in texts(&svg) {
                assert!(
                    !t.ends_with(".0") && t != "-0" && t != "−0" && !t.contains("0000"),
                    "{name}: tick {t}"
                );
            }
            let png = std::fs::read(&paths[1]).unwrap();
            assert_eq!(&png[1..4], b"PNG", "{name}: not a png");
        }
        let has = |file: &str, text: &str| {
            texts(&std::fs::read_to_string(dir.join(file)).unwrap()).iter().any(|t| t == text)
        };
        assert!(has("grid.svg", "peak 412 N at 0.08 s"), "the clipped peak is annotated");
        assert!(has("grid.svg", "F_d change") && has("grid.svg", "in contact"), "the marks have legend keys");
        assert!(has("heat.svg", "−4·10⁶") && has("heat.svg", "5·10⁻⁴"), "scientific ticks on a ±5·10⁶ axis");
        assert!(
            has("bars.svg", "0.1")
                && has("bars.svg", "1000")
                && has("bars.svg", "n/a")
                && has("bars.svg", "0"),
            "log ticks by decade; NaN as n/a, a zero as 0 (no 0 tick on a log axis)"
        );
        assert!(has("spread.svg", "10⁶") && has("spread.svg", "0 and values ≤ 0.01 N drawn at the floor"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
