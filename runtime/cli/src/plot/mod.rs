//! Figures drawn with plotters into SVG and PNG from one description, generic over what they
//! show: time-series grids and stacked profiles ([`ForceGrid`], [`Profile`]), summaries
//! ([`Heatmap`], [`Bars`], [`SpreadGrid`], [`Histograms`]), labelled categorical cells
//! ([`cells::CellGrid`]) and named curves in stacked panels ([`Curves`]: a fuzzy system's terms). The study (`crate::study::report`) and `faac run` build them from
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
mod curves;
mod histograms;
pub mod palette;
mod summary;

pub use annotate::{Events, Key, Marks, Shade, Swatch, VLine};
pub use axis::{fmt_num, fmt_tick, pretty_unit, Scale};
pub use curves::{CurvePanel, Curves};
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

impl ForceGrid {
    /// The figure's one legend: F, F_d and every mark any panel shows.
    fn keys(&self) -> Vec<Key> {
        let mut keys = vec![Key::new("F", Swatch::Line(BLUE, 2)), Key::new("F_d", Swatch::Line(RED, 2))];
        keys.extend(self.panels.iter().flat_map(|p| p.marks.keys()));
        keys
    }
}

impl Figure for ForceGrid {
    fn size(&self) -> (u32, u32) {
        (430 * self.cols.len().max(1) as u32 + 20, 280 * self.rows.len().max(1) as u32 + 76)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 22)).map_err(e)?;
        let body = with_legend(&body, &self.keys())?;
        let ncols = self.cols.len().max(1);
        let cells = body.split_evenly((self.rows.len().max(1), ncols));
        for (idx, (cell, panel)) in cells.iter().zip(&self.panels).enumerate() {
            let (r, c) = (idx / ncols, idx % ncols);
            let caption =
                format!("{} · {}", self.rows.get(r).map_or("", |s| s), self.cols.get(c).map_or("", |s| s));
            let area = cell.titled(&caption, ("sans-serif", 15)).map_err(e)?;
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
    /// Axis label with unit, e.g. "mass λ_M,3 (kg)"; the legend names the series by the label
    /// without its unit.
    pub label: String,
    /// Values, one per time sample.
    pub values: Vec<f64>,
    /// A reference drawn red (e.g. F_d), with its legend name, if any.
    pub reference: Option<(String, Vec<f64>)>,
    /// The value axis: linear, or log where [`Series::log_when_spanning`] chose it.
    pub scale: Scale,
    /// Marks of this panel only (e.g. the lift-offs on the force panel), beside the profile's.
    pub marks: Marks,
}

impl Series {
    /// A series on a linear axis, without reference or marks of its own.
    pub fn new(label: impl Into<String>, values: Vec<f64>) -> Self {
        Series { label: label.into(), values, reference: None, scale: Scale::Linear, marks: Marks::default() }
    }

    /// The series with a reference line drawn red (e.g. F_d).
    #[must_use]
    pub fn with_reference(mut self, name: impl Into<String>, values: Vec<f64>) -> Self {
        self.reference = Some((name.into(), values));
        self
    }

    /// The series with marks of its own panel.
    #[must_use]
    pub fn with_marks(mut self, marks: Marks) -> Self {
        self.marks = marks;
        self
    }

    /// The series on a log axis when its values are all positive and the largest is 20 times
    /// the smallest or more ([`Scale::for_values_spanning`]), so that a quantity that moves by
    /// orders of magnitude (the damping λ_D,3, 4·10⁵ N·s/m before contact, 4·10³ in it) shows
    /// its in-contact range instead of a flat line at the bottom; else linear. (Twenty, not the
    /// hundred of the summary figures: a profile panel is short, and a linear axis over a
    /// factor of 20 already squeezes the smaller values into the bottom twentieth.)
    #[must_use]
    pub fn log_when_spanning(mut self) -> Self {
        let finite = self.values.iter().filter(|v| v.is_finite());
        if finite.clone().all(|v| *v > 0.0) {
            self.scale = Scale::for_values_spanning(finite.copied(), LOG_PROFILE_RATIO);
        }
        self
    }

    /// The legend name: the label without a trailing " (unit)".
    fn key(&self) -> &str {
        self.label.rsplit_once(" (").map_or(self.label.as_str(), |(name, _)| name)
    }

    /// The unit of the label, the text in its trailing parentheses.
    fn unit(&self) -> &str {
        self.label.rsplit_once(" (").and_then(|(_, u)| u.strip_suffix(')')).unwrap_or("")
    }

    /// The one value of a series that never changes (every sample finite and equal, no
    /// reference): such a series gets no panel, only a line in the figure's note.
    fn constant(&self) -> Option<f64> {
        let first = *self.values.first()?;
        let same = |v: &f64| v.is_finite() && (v - first).abs() <= 1e-12 * first.abs().max(1.0);
        (self.reference.is_none() && self.values.iter().all(same)).then_some(first)
    }
}

/// Stacked panels sharing the time axis (Fig. 8: force, desired stiffness, mass, damping, …).
/// A series that never changes gets no panel: the note under the panels gives its value.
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

/// The ratio of largest to smallest value from which [`Series::log_when_spanning`] draws a
/// profile panel on a log axis.
const LOG_PROFILE_RATIO: f64 = 20.0;

/// Height of a profile panel, of its legend strip and of the note of its constant series.
const PROFILE_PANEL: u32 = 190;
const PROFILE_NOTE: u32 = 24;

impl Profile {
    /// The series that get a panel, and the note on those that are constant.
    fn split(&self) -> (Vec<&Series>, Option<String>) {
        let constant: Vec<String> = self
            .series
            .iter()
            .filter_map(|s| s.constant().map(|v| format!("{} = {} {}", s.key(), fmt_num(v), s.unit())))
            .map(|t| t.trim_end().to_string())
            .collect();
        let shown = self.series.iter().filter(|s| s.constant().is_none()).collect();
        let note = (!constant.is_empty()).then(|| format!("Constant over the run: {}.", constant.join("; ")));
        (shown, note)
    }

    /// The figure's one legend: the first panel's series, every reference, every mark.
    fn keys(&self, shown: &[&Series]) -> Vec<Key> {
        let mut keys: Vec<Key> =
            shown.first().map(|s| Key::new(s.key(), Swatch::Line(BLUE, 2))).into_iter().collect();
        keys.extend(
            shown
                .iter()
                .filter_map(|s| s.reference.as_ref())
                .map(|(n, _)| Key::new(n.clone(), Swatch::Line(RED, 2))),
        );
        keys.extend(self.marks.keys());
        keys.extend(shown.iter().flat_map(|s| s.marks.keys()));
        keys
    }
}

impl Figure for Profile {
    fn size(&self) -> (u32, u32) {
        let (shown, note) = self.split();
        let note = if note.is_some() { PROFILE_NOTE } else { 0 };
        (900, PROFILE_PANEL * shown.len().max(1) as u32 + 70 + note)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e)?;
        let (shown, note) = self.split();
        let body = root.titled(&self.title, ("sans-serif", 20)).map_err(e)?;
        let mut body = with_legend(&body, &self.keys(&shown))?;
        if let Some(note) = &note {
            let h = body.dim_in_pixel().1;
            let (top, bottom) = body.split_vertically(h.saturating_sub(PROFILE_NOTE));
            let style =
                TextStyle::from(("sans-serif", 13).into_font()).pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Left,
                    plotters::style::text_anchor::VPos::Center,
                ));
            let at = (14, i32::try_from(PROFILE_NOTE / 2).unwrap_or(12));
            bottom.draw(&Text::new(note.clone(), at, style)).map_err(e)?;
            body = top;
        }
        let rows = body.split_evenly((shown.len().max(1), 1));
        let xs = (0.0, t_end(&self.t));
        for (k, (area, s)) in rows.iter().zip(&shown).enumerate() {
            let marks = self.marks.and(&s.marks);
            let last = k + 1 == shown.len();
            let x = Axis::linear(if last { "time (s)" } else { "" }, xs, 10);
            profile_panel(area, &self.t, s, &marks, &x)?;
        }
        Ok(())
    }
}

/// One panel of a [`Profile`]: the series (and its reference) on its own value axis.
fn profile_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    t: &[f64],
    s: &Series,
    marks: &Marks,
    x: &Axis,
) -> Result<(), String> {
    let refs: Vec<&[f64]> =
        std::iter::once(s.values.as_slice()).chain(s.reference.as_ref().map(|(_, r)| r.as_slice())).collect();
    let (yr, y) = match s.scale {
        Scale::Linear => {
            let yr = y_range(t, &refs, None, 0.08);
            let y = Axis::linear(s.label.as_str(), (yr.lo, yr.hi), 5);
            (yr, y)
        }
        Scale::Log { .. } => {
            let range = s.scale.range(&refs, 0.05);
            let yr = axis::YRange { lo: range.0, hi: range.1, outside: Vec::new() };
            (yr, Axis { scale: s.scale, ..Axis::linear(s.label.as_str(), range, 6) })
        }
    };
    let ys = (yr.lo, yr.hi);
    let on_axis = |v: &[f64]| -> Vec<f64> {
        v.iter().map(|&a| if a.is_finite() { s.scale.to_axis(a) } else { a }).collect()
    };
    let mut chart = chart_on(area, x, &y, 72)?;
    marks.draw_under(&mut chart, ys)?;
    if let Some((_, r)) = &s.reference {
        chart
            .draw_series(LineSeries::new(clamped(t, &on_axis(r), 400, ys), RED.stroke_width(2)))
            .map_err(e)?;
    }
    chart.draw_series(LineSeries::new(clamped(t, &on_axis(&s.values), 2000, ys), BLUE)).map_err(e)?;
    marks.draw_over(&mut chart, ys)?;
    draw_outside(&mut chart, &yr, x.range, "", "s")?;
    Ok(())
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
    pub(super) fn texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| t.split_once('>').and_then(|(_, rest)| rest.split_once("</text>")))
            .map(|(text, _)| text.trim().to_string())
            .collect()
    }

    #[test]
    fn a_profile_panel_goes_log_from_a_factor_of_twenty() {
        // The polishing pass's λ_D,3: 4·10⁵ N·s/m out of contact, 4·10³ in it (a ratio just
        // under 100).
        let d = Series::new("damping λ_D,3 (N·s/m)", vec![4000.0, 399_946.0]).log_when_spanning();
        assert_eq!(d.scale, Scale::Log { floor: 1000.0 });
        assert_eq!(Series::new("x", vec![1.0, 19.0]).log_when_spanning().scale, Scale::Linear);
        assert_eq!(
            Series::new("x", vec![0.0, 1e5]).log_when_spanning().scale,
            Scale::Linear,
            "a zero stays linear"
        );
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
            events: vec![Events { label: "lift-off".into(), xs: vec![0.5] }],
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
            series: vec![
                Series::new("force (N)", f).with_reference("F_d", vec![20.0; 500]),
                Series::new("stiffness λ_K,3 (N/m)", vec![0.0; 500]),
                Series::new(
                    "damping λ_D,3 (N·s/m)",
                    t.iter().map(|x| 4e5 * (-x * 5.0).exp() + 100.0).collect(),
                )
                .log_when_spanning(),
            ],
            marks,
        };
        assert_eq!(profile.size().1, 2 * PROFILE_PANEL + 70 + PROFILE_NOTE, "two panels and a note");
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
        assert!(has("grid.svg", "lift-off (1)"), "events are counted in their key");
        let grid_texts = texts(&std::fs::read_to_string(dir.join("grid.svg")).unwrap());
        assert_eq!(
            grid_texts.iter().filter(|t| *t == "F_d change").count(),
            1,
            "one legend for the figure, not one per panel"
        );
        assert!(
            has("profile.svg", "Constant over the run: stiffness λ_K,3 = 0 N/m."),
            "a constant series is stated"
        );
        assert!(has("profile.svg", "10⁵") && has("profile.svg", "10³"), "the damping on a log axis");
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
