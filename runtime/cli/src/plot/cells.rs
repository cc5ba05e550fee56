//! A figure of labelled, coloured cells on a categorical grid (the study draws its sensitivity
//! heat maps and its scenario map with it).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::Figure;

/// One coloured, labelled cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Text drawn in the cell (may be empty; one line per `\n`, centred).
    pub text: String,
    /// Fill colour.
    pub colour: RGBColor,
}

/// One panel: a grid of cells, `cells[row][col]`, row 0 at the bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// Horizontal axis label with unit.
    pub x_label: String,
    /// Vertical axis label with unit.
    pub y_label: String,
    /// One tick label per column.
    pub x_ticks: Vec<String>,
    /// One tick label per row.
    pub y_ticks: Vec<String>,
    /// The cells.
    pub cells: Vec<Vec<Cell>>,
}

/// Panels side by side in rows of `columns`, with a legend of colours.
#[derive(Debug, Clone, PartialEq)]
pub struct CellGrid {
    /// Figure title.
    pub title: String,
    /// The panels.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
    /// Legend entries: label and colour.
    pub legend: Vec<(String, RGBColor)>,
}

/// Panel size in pixels.
const PANEL: (u32, u32) = (420, 360);
/// Line height of a cell's text (pixels).
const LINE: i32 = 13;

fn e<E: std::fmt::Debug>(x: E) -> String {
    format!("{x:?}")
}

impl CellGrid {
    fn rows(&self) -> usize {
        self.panels.len().div_ceil(self.columns.max(1))
    }
}

impl Figure for CellGrid {
    fn size(&self) -> (u32, u32) {
        let cols = u32::try_from(self.columns.clamp(1, self.panels.len().max(1))).unwrap_or(1);
        let rows = u32::try_from(self.rows().max(1)).unwrap_or(1);
        (cols * PANEL.0, rows * PANEL.1 + 80)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e)?;
        let (head, body) = root.split_vertically(80);
        let head = head.titled(&self.title, ("sans-serif", 20)).map_err(e)?;
        draw_legend(&head, &self.legend)?;
        let areas = body.split_evenly((self.rows().max(1), self.columns.clamp(1, self.panels.len().max(1))));
        for (panel, area) in self.panels.iter().zip(&areas) {
            draw_panel(area, panel)?;
        }
        Ok(())
    }
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    legend: &[(String, RGBColor)],
) -> Result<(), String> {
    let mut x = 20;
    for (label, colour) in legend {
        area.draw(&Rectangle::new([(x, 10), (x + 18, 28)], colour.filled())).map_err(e)?;
        area.draw(&Rectangle::new([(x, 10), (x + 18, 28)], BLACK)).map_err(e)?;
        area.draw(&Text::new(label.clone(), (x + 24, 12), ("sans-serif", 14))).map_err(e)?;
        x += 40 + i32::try_from(label.chars().count()).unwrap_or(20) * 8;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), String> {
    let ny = p.cells.len();
    let nx = p.cells.first().map_or(0, Vec::len);
    #[allow(clippy::cast_precision_loss, reason = "small grids")]
    let (fx, fy) = (nx.max(1) as f64, ny.max(1) as f64);
    let tick = |ticks: &[String], v: f64| {
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "cell index of a small grid"
        )]
        let i = (v - 0.5).round().max(0.0) as usize;
        ticks.get(i).cloned().unwrap_or_default()
    };
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 14))
        .margin(8)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..fx, 0.0..fy)
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(nx * 2 + 1)
        .y_labels(ny * 2 + 1)
        .x_label_formatter(&|v| if is_centre(*v) { tick(&p.x_ticks, *v) } else { String::new() })
        .y_label_formatter(&|v| if is_centre(*v) { tick(&p.y_ticks, *v) } else { String::new() })
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style(("sans-serif", 11))
        .draw()
        .map_err(e)?;
    for (j, row) in p.cells.iter().enumerate() {
        for (i, c) in row.iter().enumerate() {
            #[allow(clippy::cast_precision_loss, reason = "small grids")]
            let (x, y) = (i as f64, j as f64);
            chart
                .draw_series([Rectangle::new([(x, y), (x + 1.0, y + 1.0)], c.colour.filled())])
                .map_err(e)?;
            chart
                .draw_series([Rectangle::new([(x, y), (x + 1.0, y + 1.0)], WHITE.stroke_width(1))])
                .map_err(e)?;
            let RGBColor(r, g, b) = c.colour;
            let luminance = 0.299 * f64::from(r) + 0.587 * f64::from(g) + 0.114 * f64::from(b);
            let ink = if luminance < 128.0 { WHITE } else { BLACK };
            let style = TextStyle::from(("sans-serif", 11).into_font()).color(&ink).pos(
                plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Center,
                ),
            );
            let lines: Vec<&str> = c.text.lines().collect();
            #[allow(clippy::cast_possible_truncation, clippy::cast_possible_wrap, reason = "a few lines")]
            let top = -(LINE * (lines.len() as i32 - 1)) / 2;
            chart
                .draw_series(lines.iter().enumerate().map(|(k, line)| {
                    #[allow(
                        clippy::cast_possible_truncation,
                        clippy::cast_possible_wrap,
                        reason = "a few lines"
                    )]
                    let dy = top + LINE * k as i32;
                    EmptyElement::at((x + 0.5, y + 0.5))
                        + Text::new((*line).to_string(), (0, dy), style.clone())
                }))
                .map_err(e)?;
        }
    }
    Ok(())
}

/// Whether `v` is a cell centre (k + 0.5) of the categorical axis, where a tick is labelled.
fn is_centre(v: f64) -> bool {
    ((v - 0.5).round() - (v - 0.5)).abs() < 1e-6
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_cell_centres_are_labelled() {
        assert!(is_centre(0.5) && is_centre(3.5));
        assert!(!is_centre(0.0) && !is_centre(1.0) && !is_centre(1.25));
    }

    #[test]
    fn a_grid_draws_into_both_formats() {
        let cell = |t: &str, c| Cell { text: t.into(), colour: c };
        let panel = Panel {
            title: "claim".into(),
            x_label: "a".into(),
            y_label: "b".into(),
            x_ticks: vec!["1".into(), "10".into()],
            y_ticks: vec!["x".into()],
            cells: vec![vec![cell("holds", GREEN), cell("fails", RED)]],
        };
        let fig = CellGrid {
            title: "t".into(),
            panels: vec![panel.clone(), panel],
            columns: 2,
            legend: vec![("holds".into(), GREEN)],
        };
        assert_eq!(fig.size(), (840, 440));
        let dir = std::env::temp_dir().join(format!("faac-cells-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let [svg, png] = crate::plot::save(&fig, &dir.join("grid")).unwrap();
        assert!(std::fs::read_to_string(&svg).unwrap().contains("holds"));
        assert!(std::fs::metadata(&png).unwrap().len() > 1000);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
