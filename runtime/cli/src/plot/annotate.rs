//! Legends and annotations of every figure, one helper each: the legend strip under a figure's
//! title ([`with_legend`]: one strip per figure, never over data, as few rows as the width
//! allows), the time marks of a panel (shaded spans, dashed lines and events, [`Marks`]) and the
//! notes on values outside a panel's range ([`draw_outside`]) or on a panel that is constant
//! ([`draw_note`]).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{fmt_num, Chart, Outside, YRange};
use super::e;

/// How a legend key shows its series.
#[derive(Debug, Clone, Copy)]
pub enum Swatch {
    /// A line of a colour and width.
    Line(RGBColor, u32),
    /// A dashed line.
    Dashed(RGBColor),
    /// A filled box (shaded span, bar), with its opacity.
    Fill(RGBColor, f64),
    /// A dot on a line (a median with its spread).
    Dot(RGBColor),
    /// A downward triangle on a thin vertical line (an event such as a lift-off).
    Event(RGBColor),
}

/// One legend entry.
#[derive(Debug, Clone)]
pub struct Key {
    /// What it names.
    pub label: String,
    /// How it looks.
    pub swatch: Swatch,
}

impl Key {
    /// A key.
    pub fn new(label: impl Into<String>, swatch: Swatch) -> Self {
        Key { label: label.into(), swatch }
    }
}

const KEY_FONT: u32 = 12;
const KEY_ROW: u32 = 16;
const SWATCH_W: i32 = 18;
const KEY_GAP: u32 = 16;

/// Splits a legend strip off the top of `area`, draws `keys` in it (centred, wrapped onto as
/// many rows as the width needs; a key whose label repeats an earlier one is left out) and
/// returns the area below: the one legend of a figure, drawn once under its title.
pub fn with_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    keys: &[Key],
) -> Result<DrawingArea<DB, Shift>, String> {
    let mut unique: Vec<Key> = Vec::with_capacity(keys.len());
    for k in keys {
        if !unique.iter().any(|u| u.label == k.label) {
            unique.push(k.clone());
        }
    }
    let keys = unique.as_slice();
    if keys.is_empty() {
        return Ok(area.clone());
    }
    let style = TextStyle::from(("sans-serif", KEY_FONT).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let mut widths = Vec::with_capacity(keys.len());
    for k in keys {
        let (w, _) = area.estimate_text_size(&k.label, &style).map_err(e)?;
        widths.push(w + SWATCH_W.unsigned_abs() + 4);
    }
    let (width, _) = area.dim_in_pixel();
    let rows = rows_of(&widths, width.saturating_sub(20));
    #[allow(clippy::cast_possible_truncation, reason = "a few rows")]
    let (strip, rest) = area.split_vertically(rows.len() as u32 * KEY_ROW + 4);
    for (r, row) in rows.iter().enumerate() {
        let row_w: u32 = row.iter().map(|&i| widths[i] + KEY_GAP).sum::<u32>().saturating_sub(KEY_GAP);
        let mut x = i32::try_from(width.saturating_sub(row_w) / 2).unwrap_or(0);
        #[allow(clippy::cast_possible_truncation, clippy::cast_possible_wrap, reason = "a few rows")]
        let y = (r as u32 * KEY_ROW + KEY_ROW / 2 + 2) as i32;
        for &i in row {
            draw_swatch(&strip, keys[i].swatch, x, y)?;
            strip.draw(&Text::new(keys[i].label.clone(), (x + SWATCH_W + 4, y), style.clone())).map_err(e)?;
            x += i32::try_from(widths[i] + KEY_GAP).unwrap_or(0);
        }
    }
    Ok(rest)
}

/// Greedy rows of key indices whose widths (plus gaps) fit in `width`; at least one key a row.
fn rows_of(widths: &[u32], width: u32) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = vec![Vec::new()];
    let mut used = 0;
    for (i, &w) in widths.iter().enumerate() {
        let need = if used == 0 { w } else { used + KEY_GAP + w };
        if need > width && used > 0 {
            rows.push(vec![i]);
            used = w;
        } else {
            rows.last_mut().map(|r| r.push(i)).unwrap_or_default();
            used = need;
        }
    }
    rows
}

fn draw_swatch<DB: DrawingBackend>(
    a: &DrawingArea<DB, Shift>,
    s: Swatch,
    x: i32,
    y: i32,
) -> Result<(), String> {
    let x1 = x + SWATCH_W;
    match s {
        Swatch::Line(c, w) => a.draw(&PathElement::new(vec![(x, y), (x1, y)], c.stroke_width(w))),
        Swatch::Dashed(c) => a
            .draw(&PathElement::new(vec![(x, y), (x + 7, y)], c.stroke_width(2)))
            .and_then(|()| a.draw(&PathElement::new(vec![(x + 11, y), (x1, y)], c.stroke_width(2)))),
        Swatch::Fill(c, alpha) => a.draw(&Rectangle::new([(x, y - 6), (x1, y + 6)], c.mix(alpha).filled())),
        Swatch::Dot(c) => a
            .draw(&PathElement::new(vec![(x, y), (x1, y)], c.stroke_width(1)))
            .and_then(|()| a.draw(&Circle::new((x + SWATCH_W / 2, y), 3, c.filled()))),
        Swatch::Event(c) => {
            let xm = x + SWATCH_W / 2;
            a.draw(&PathElement::new(vec![(xm, y - 6), (xm, y + 7)], c.stroke_width(1))).and_then(|()| {
                a.draw(&Polygon::new(vec![(xm - 5, y - 6), (xm + 5, y - 6), (xm, y + 2)], c.filled()))
            })
        }
    }
    .map_err(e)
}

/// Shaded spans of the x axis that mean one thing (e.g. "in contact"), with their key.
#[derive(Debug, Clone)]
pub struct Shade {
    /// Legend label.
    pub label: String,
    /// (from, to) in x axis units.
    pub spans: Vec<(f64, f64)>,
}

/// A dashed vertical line at an event (a change of F_d, the end of a dwell), with its key.
#[derive(Debug, Clone)]
pub struct VLine {
    /// Legend label.
    pub label: String,
    /// Where, in x axis units.
    pub x: f64,
}

/// Events of one kind at several times (each lift-off of a run), drawn as a thin line with a
/// downward triangle on the top edge, with their key (which counts them).
#[derive(Debug, Clone)]
pub struct Events {
    /// Legend label (the key adds the count).
    pub label: String,
    /// When, in x axis units.
    pub xs: Vec<f64>,
}

/// The time marks of a panel: shaded spans under the data, dashed lines and events over it.
#[derive(Debug, Clone, Default)]
pub struct Marks {
    /// Shaded spans, one colour per entry.
    pub shades: Vec<Shade>,
    /// Dashed lines, one colour per entry.
    pub lines: Vec<VLine>,
    /// Events, one colour per entry.
    pub events: Vec<Events>,
}

const SHADE_COLOURS: [RGBColor; 2] = [RGBColor(46, 160, 67), RGBColor(255, 160, 0)];
const SHADE_ALPHA: f64 = 0.14;
const LINE_COLOURS: [RGBColor; 3] = [RGBColor(60, 60, 60), RGBColor(200, 100, 0), RGBColor(130, 40, 170)];
const EVENT_COLOURS: [RGBColor; 2] = [RGBColor(200, 0, 0), RGBColor(120, 0, 160)];

impl Marks {
    /// The legend keys of the marks, in drawing order.
    pub fn keys(&self) -> Vec<Key> {
        let shades = self.shades.iter().enumerate().filter(|(_, s)| !s.spans.is_empty()).map(|(i, s)| {
            Key::new(s.label.clone(), Swatch::Fill(SHADE_COLOURS[i % SHADE_COLOURS.len()], SHADE_ALPHA * 2.0))
        });
        let lines =
            self.lines.iter().enumerate().map(|(i, l)| {
                Key::new(l.label.clone(), Swatch::Dashed(LINE_COLOURS[i % LINE_COLOURS.len()]))
            });
        let events = self.events.iter().enumerate().filter(|(_, e)| !e.xs.is_empty()).map(|(i, e)| {
            Key::new(
                format!("{} ({})", e.label, e.xs.len()),
                Swatch::Event(EVENT_COLOURS[i % EVENT_COLOURS.len()]),
            )
        });
        shades.chain(lines).chain(events).collect()
    }

    /// These marks and `other`'s, in that order.
    #[must_use]
    pub fn and(&self, other: &Marks) -> Marks {
        let mut m = self.clone();
        m.shades.extend(other.shades.iter().cloned());
        m.lines.extend(other.lines.iter().cloned());
        m.events.extend(other.events.iter().cloned());
        m
    }

    /// Draws the shaded spans across the y range `(y0, y1)` (before the data, so under it).
    pub fn draw_under<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        (y0, y1): (f64, f64),
    ) -> Result<(), String> {
        for (i, s) in self.shades.iter().enumerate() {
            let c = SHADE_COLOURS[i % SHADE_COLOURS.len()].mix(SHADE_ALPHA).filled();
            chart
                .draw_series(s.spans.iter().map(|&(a, b)| Rectangle::new([(a, y0), (b, y1)], c)))
                .map_err(e)?;
        }
        Ok(())
    }

    /// Draws the dashed lines across `(y0, y1)` (after the data, so over it).
    pub fn draw_over<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        (y0, y1): (f64, f64),
    ) -> Result<(), String> {
        for (i, l) in self.lines.iter().enumerate() {
            let c = LINE_COLOURS[i % LINE_COLOURS.len()].stroke_width(2);
            chart.draw_series(DashedLineSeries::new(vec![(l.x, y0), (l.x, y1)], 6, 4, c)).map_err(e)?;
        }
        for (i, ev) in self.events.iter().enumerate() {
            let c = EVENT_COLOURS[i % EVENT_COLOURS.len()];
            chart
                .draw_series(
                    ev.xs
                        .iter()
                        .map(|&x| PathElement::new(vec![(x, y0), (x, y1)], c.mix(0.7).stroke_width(1))),
                )
                .map_err(e)?;
            chart
                .draw_series(ev.xs.iter().map(|&x| {
                    EmptyElement::at((x, y1)) + Polygon::new(vec![(-5, 0), (5, 0), (0, 8)], c.filled())
                }))
                .map_err(e)?;
        }
        Ok(())
    }
}

/// The spans of consecutive samples `i` of `t` where `on(i)` holds, as (first, last) times.
pub fn spans(t: &[f64], on: impl Fn(usize) -> bool) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, &ti) in t.iter().enumerate() {
        match (on(i), start) {
            (true, None) => start = Some(ti),
            (false, Some(s)) => {
                out.push((s, ti));
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(s), Some(&end)) = (start, t.last()) {
        out.push((s, end));
    }
    out
}

/// The note on a value outside the range: "peak 137 N at 0.036 s", "min −3 N at 1.2 s",
/// "not finite from 2.5 s".
pub fn outside_note(o: &Outside, r: &YRange, y_unit: &str, x_unit: &str) -> String {
    if !o.value.is_finite() {
        format!("not finite from {} {x_unit}", fmt_num(o.x))
    } else if o.value > r.hi {
        format!("peak {} {y_unit} at {} {x_unit}", fmt_num(o.value), fmt_num(o.x))
    } else {
        format!("min {} {y_unit} at {} {x_unit}", fmt_num(o.value), fmt_num(o.x))
    }
}

/// Marks each value of `r.outside` on the edge it passed (a triangle at its x) and writes its
/// note ([`outside_note`]) beside it, inside the panel, one line per note.
pub fn draw_outside<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    r: &YRange,
    (x0, x1): (f64, f64),
    y_unit: &str,
    x_unit: &str,
) -> Result<(), String> {
    let colour = RGBColor(180, 0, 0);
    for (k, o) in r.outside.iter().enumerate() {
        let top = !o.value.is_finite() || o.value > r.hi;
        let y = if top { r.hi } else { r.lo };
        let left = o.x < x0 + 0.6 * (x1 - x0);
        let anchor =
            Pos::new(if left { HPos::Left } else { HPos::Right }, if top { VPos::Top } else { VPos::Bottom });
        let style = TextStyle::from(("sans-serif", 12).into_font()).color(&colour).pos(anchor);
        let dx = if left { 8 } else { -8 };
        #[allow(clippy::cast_possible_truncation, clippy::cast_possible_wrap, reason = "a few notes")]
        let dy = if top { 3 + 14 * k as i32 } else { -3 - 14 * k as i32 };
        let note = outside_note(o, r, y_unit, x_unit);
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((o.x, y))
                    + TriangleMarker::new((0, if top { 4 } else { -4 }), 5, colour.filled())
                    + Text::new(note, (dx, dy), style),
            ))
            .map_err(e)?;
    }
    Ok(())
}

/// Writes `note` in the middle of a chart's plotting area (a panel that is constant, a series
/// that is zero everywhere), in grey italics-free text, so that an empty-looking panel says why.
pub fn draw_note<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    note: &str,
) -> Result<(), String> {
    let style = TextStyle::from(("sans-serif", 14).into_font())
        .color(&RGBColor(90, 90, 90))
        .pos(Pos::new(HPos::Center, VPos::Center));
    chart
        .draw_series(std::iter::once(Text::new(note.to_string(), ((x0 + x1) / 2.0, (y0 + y1) / 2.0), style)))
        .map_err(e)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spans_cover_the_runs_where_the_condition_holds() {
        let t: Vec<f64> = (0..10).map(f64::from).collect();
        let on = [false, true, true, false, false, true, false, true, true, true];
        assert_eq!(spans(&t, |i| on[i]), vec![(1.0, 3.0), (5.0, 6.0), (7.0, 9.0)]);
        assert!(spans(&t, |_| false).is_empty());
    }

    #[test]
    fn legend_rows_wrap_and_keep_a_key_per_row_at_least() {
        assert_eq!(rows_of(&[50, 50, 50], 200), vec![vec![0, 1, 2]]);
        assert_eq!(rows_of(&[50, 50, 50], 120), vec![vec![0, 1], vec![2]]);
        assert_eq!(rows_of(&[300, 50], 100), vec![vec![0], vec![1]], "a wide key gets its own row");
    }
}
