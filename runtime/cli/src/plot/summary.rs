//! Figures that summarise rather than follow time: map surfaces ([`Heatmap`]), grouped bars
//! ([`Bars`]) and medians with their spread against a swept value ([`SpreadGrid`]).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::annotate::{draw_note, with_legend, Key, Swatch};
use super::axis::{padded, Axis, Chart, Scale};
use super::palette::colour;
use super::{chart_on, e, fmt_num, Figure};

/// The legend key that explains a log axis's floor, if the axis has one.
fn floor_key(scale: Scale, unit: &str) -> Option<Key> {
    match scale {
        Scale::Log { floor } => Some(Key::new(
            format!("0 and values ≤ {} {unit} drawn at the floor", super::fmt_num(floor)),
            Swatch::Line(BLACK, 1),
        )),
        Scale::Linear => None,
    }
}

/// Draws the floor of a log axis as the thin line its legend key shows.
fn draw_floor<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    scale: Scale,
    (x0, x1): (f64, f64),
) -> Result<(), String> {
    if let Scale::Log { floor } = scale {
        let y = scale.to_axis(floor);
        chart
            .draw_series(std::iter::once(PathElement::new(vec![(x0, y), (x1, y)], BLACK.stroke_width(1))))
            .map_err(e)?;
    }
    Ok(())
}

/// The colour of a heatmap cell without a value.
const NAN_GREY: RGBColor = RGBColor(205, 205, 205);

/// A map surface as a heatmap with a colour bar (the bar is its legend).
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
        (720, 540)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 20)).map_err(e)?;
        let (plot, bar) = body.split_horizontally(560);
        let ny = self.z.len();
        let nx = self.z.first().map_or(0, Vec::len);
        let flat: Vec<f64> = self.z.iter().flatten().copied().collect();
        // Cells without a value (NaN: no rule fired, say) are grey, and the key says so.
        let plot = if flat.iter().any(|v| v.is_nan()) {
            with_legend(&plot, &[Key::new("no value (NaN)", Swatch::Fill(NAN_GREY, 1.0))])?
        } else {
            plot
        };
        let (zmin, zmax) = padded(&flat, 0.0);
        let (x0, x1) = self.x_range;
        let (y0, y1) = self.y_range;
        let x = Axis::linear(self.x_label.as_str(), self.x_range, 5);
        let y = Axis::linear(self.y_label.as_str(), self.y_range, 6);
        let mut chart = chart_on(&plot, &x, &y, 72)?;
        let dx = (x1 - x0) / nx.max(1) as f64;
        let dy = (y1 - y0) / ny.max(1) as f64;
        let colour = |v: f64| {
            if v.is_nan() {
                return NAN_GREY;
            }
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
        if let Some(v) = constant(&flat) {
            draw_note(&mut chart, self.x_range, self.y_range, &format!("constant {}", fmt_num(v)))?;
        }
        let z = Axis::linear(self.z_label.as_str(), (zmin, zmax.max(zmin + 1e-12)), 8);
        let fz = |u: &f64| z.label(*u);
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(10)
            .margin_bottom(46)
            .margin_right(14)
            .y_label_area_size(96)
            .build_cartesian_2d(0.0..1.0, z.range.0..z.range.1)
            .map_err(e)?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(z.desc.as_str())
            .y_labels(z.ticks)
            .y_label_formatter(&fz)
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 13))
            .draw()
            .map_err(e)?;
        let steps = 64;
        let h = (z.range.1 - z.range.0) / f64::from(steps);
        cb.draw_series((0..steps).map(|k| {
            let a = z.range.0 + f64::from(k) * h;
            Rectangle::new([(0.0, a), (1.0, a + h)], colour(a + h / 2.0).filled())
        }))
        .map_err(e)?;
        Ok(())
    }
}

/// The one value of `values` if every one is finite and equal to it.
fn constant(values: &[f64]) -> Option<f64> {
    let first = *values.first()?;
    values.iter().all(|v| v.is_finite() && (v - first).abs() <= 1e-12 * first.abs().max(1.0)).then_some(first)
}

/// A grouped bar chart: one group per label, one bar per series. A series that is 0 in every
/// group gets no bars: its legend key says "0 for every variant".
#[derive(Debug, Clone)]
pub struct Bars {
    /// Figure title.
    pub title: String,
    /// Group labels (variants).
    pub groups: Vec<String>,
    /// Series: (name, one value per group); NaN is drawn as "n/a".
    pub series: Vec<(String, Vec<f64>)>,
    /// Value axis label with unit.
    pub y_label: String,
    /// Unit of the values, for the floor note of a log axis.
    pub unit: String,
    /// Linear or log value axis.
    pub scale: Scale,
    /// Counts: label whole numbers only.
    pub integer: bool,
}

impl Figure for Bars {
    fn size(&self) -> (u32, u32) {
        (130 * self.groups.len().max(1) as u32 + 140, 480)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 20)).map_err(e)?;
        let zero = |vals: &[f64]| constant(vals) == Some(0.0);
        let mut keys: Vec<Key> = self
            .series
            .iter()
            .enumerate()
            .map(|(s, (n, v))| {
                if zero(v) {
                    Key::new(format!("{n}: 0 for every variant"), Swatch::Fill(colour(s), 0.25))
                } else {
                    Key::new(n.clone(), Swatch::Fill(colour(s), 0.85))
                }
            })
            .collect();
        keys.extend(floor_key(self.scale, &self.unit));
        let body = with_legend(&body, &keys)?;
        let drawn: Vec<(usize, &[f64])> = self
            .series
            .iter()
            .enumerate()
            .filter(|(_, (_, v))| !zero(v))
            .map(|(s, (_, v))| (s, v.as_slice()))
            .collect();
        let values: Vec<&[f64]> = drawn.iter().map(|(_, v)| *v).collect();
        let y_range = match self.scale {
            Scale::Linear => (0.0, padded(&values.concat(), 0.0).1.max(1e-9) * 1.1),
            Scale::Log { .. } => self.scale.range(&values, 0.05),
        };
        let n = self.groups.len().max(1);
        let x = Axis::linear("variant", (0.0, n as f64), 0);
        let y = Axis {
            integer: self.integer,
            scale: self.scale,
            ..Axis::linear(self.y_label.as_str(), y_range, 8)
        };
        let mut chart = chart_on(&body, &x, &y, 72)?;
        // One label under the centre of each group (tick labels would be thinned by plotters).
        let centred = |v| TextStyle::from(("sans-serif", 12).into_font()).pos(Pos::new(HPos::Center, v));
        for (g, name) in self.groups.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(g as f64 + 0.5, y_range.0));
            root.draw(&Text::new(name.clone(), (px, py + 6), centred(VPos::Top))).map_err(e)?;
        }
        draw_floor(&mut chart, self.scale, x.range)?;
        let w = 0.8 / drawn.len().max(1) as f64;
        for (k, (s, vals)) in drawn.iter().enumerate() {
            let col = colour(*s);
            for (g, &v) in vals.iter().enumerate() {
                let xa = g as f64 + 0.1 + k as f64 * w;
                // A missing value reads "n/a", a zero "0", so that neither looks like the other.
                if !v.is_finite() || v == 0.0 {
                    let note = if v.is_finite() { "0" } else { "n/a" };
                    let at = EmptyElement::at((xa + w * 0.45, y_range.0))
                        + Text::new(note, (0, -4), centred(VPos::Bottom));
                    chart.draw_series(std::iter::once(at)).map_err(e)?;
                    continue;
                }
                let top = self.scale.to_axis(v).max(y_range.0);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(xa, y_range.0), (xa + w * 0.9, top)],
                        col.mix(0.85).filled(),
                    )))
                    .map_err(e)?;
            }
        }
        Ok(())
    }
}

/// The median of a swept point and its spread (e.g. over noise seeds).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// The swept value (e.g. k_e).
    pub x: f64,
    /// Smallest value.
    pub lo: f64,
    /// Median.
    pub mid: f64,
    /// Largest value.
    pub hi: f64,
}

/// One panel of a [`SpreadGrid`]: a line of [`Spread`]s per name.
#[derive(Debug, Clone)]
pub struct SpreadPanel {
    /// Panel caption (e.g. the sensing case).
    pub caption: String,
    /// One line per name of the grid, in its order; points without a finite median are left out.
    pub lines: Vec<Vec<Spread>>,
}

/// Panels side by side of medians (dots on lines) with their spread (whiskers) against a
/// swept value, one colour per name, the panels on one shared y axis.
#[derive(Debug, Clone)]
pub struct SpreadGrid {
    /// Figure title.
    pub title: String,
    /// Names of the lines (controllers).
    pub names: Vec<String>,
    /// Panels, left to right.
    pub panels: Vec<SpreadPanel>,
    /// Horizontal axis label and scale.
    pub x_label: String,
    /// Horizontal scale.
    pub x_scale: Scale,
    /// Vertical axis label.
    pub y_label: String,
    /// Vertical scale.
    pub y_scale: Scale,
    /// Unit of the values, for the floor note of a log axis.
    pub unit: String,
}

impl SpreadGrid {
    /// The shared axes: every point of every panel inside.
    fn axes(&self) -> (Axis, Axis) {
        let pts: Vec<Spread> = self.panels.iter().flat_map(|p| p.lines.iter().flatten().copied()).collect();
        let xs: Vec<f64> = pts.iter().map(|p| p.x).collect();
        let ys: Vec<f64> = pts.iter().flat_map(|p| [p.lo, p.mid, p.hi]).collect();
        let x_range = self.x_scale.range(&[&xs], 0.06);
        let y_range = self.y_scale.range(&[&ys], 0.06);
        let x = Axis { scale: self.x_scale, ..Axis::linear(self.x_label.as_str(), x_range, 8) };
        let y = Axis { scale: self.y_scale, ..Axis::linear(self.y_label.as_str(), y_range, 8) };
        (x, y)
    }
}

impl Figure for SpreadGrid {
    fn size(&self) -> (u32, u32) {
        (440 * self.panels.len().max(1) as u32 + 20, 500)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 20)).map_err(e)?;
        let (x, y) = self.axes();
        let n = self.names.len().max(1);
        // Lines side by side around each x, so that equal results stay visible.
        let dodge = |i: usize| (x.range.1 - x.range.0) * 0.007 * (i as f64 - (n - 1) as f64 / 2.0);
        let mut keys: Vec<Key> =
            self.names.iter().enumerate().map(|(i, m)| Key::new(m.clone(), Swatch::Dot(colour(i)))).collect();
        keys.extend(floor_key(self.y_scale, &self.unit));
        let body = with_legend(&body, &keys)?;
        for (area, panel) in body.split_evenly((1, self.panels.len().max(1))).iter().zip(&self.panels) {
            let area = area.titled(&panel.caption, ("sans-serif", 15)).map_err(e)?;
            let mut chart = chart_on(&area, &x, &y, 64)?;
            draw_floor(&mut chart, y.scale, x.range)?;
            for (i, line) in panel.lines.iter().enumerate() {
                let c = colour(i);
                let at = |p: &Spread, v: f64| (x.scale.to_axis(p.x) + dodge(i), y.scale.to_axis(v));
                chart
                    .draw_series(LineSeries::new(line.iter().map(|p| at(p, p.mid)), c.stroke_width(1)))
                    .map_err(e)?;
                chart
                    .draw_series(
                        line.iter()
                            .map(|p| PathElement::new(vec![at(p, p.lo), at(p, p.hi)], c.stroke_width(2))),
                    )
                    .map_err(e)?;
                chart
                    .draw_series(line.iter().map(|p| Circle::new(at(p, p.mid), 3, c.filled())))
                    .map_err(e)?;
            }
        }
        Ok(())
    }
}
