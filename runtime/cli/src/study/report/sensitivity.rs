//! The report's sections on the open choices: the factors, how far each claim survives them
//! (sensitivity), and which controller ranks first over the scenario map; with their figures
//! and data files.

use std::path::PathBuf;

use plotters::style::RGBColor;

use crate::plot::cells::{Cell, CellGrid, Panel};
use crate::plot::{fmt_num, save, PlotError};
use crate::report::Report;
use crate::study::analysis::claims::CLAIMS;
use crate::study::analysis::scenario_map::Cell as MapCell;
use crate::study::analysis::sensitivity::{summarise, ClaimSummary, Kind, Sensitivity, Target};
use crate::study::setup::scenarios::controller_label;
use faac_dsl::ir::Choice;

const HOLDS: RGBColor = RGBColor(120, 190, 120);
const FAILS: RGBColor = RGBColor(220, 110, 100);
const UNDECIDED: RGBColor = RGBColor(200, 200, 200);

/// An SI value of choice `c` in the unit it was written in, with that unit.
fn shown(c: &Choice, si: f64) -> String {
    value(c.in_written_unit(si), &c.unit)
}

/// A value with its unit, as the figures print numbers ([`fmt_num`]).
pub fn value(v: f64, unit: &str) -> String {
    let s = fmt_num(v);
    if unit.is_empty() {
        s
    } else {
        format!("{s} {unit}")
    }
}

fn pct(f: Option<f64>) -> String {
    f.map_or_else(|| "—".into(), |x| format!("{:.0} %", 100.0 * x))
}

fn word(v: Option<bool>) -> &'static str {
    match v {
        Some(true) => "holds",
        Some(false) => "fails",
        None => "undecided",
    }
}

/// The factors table and the per-claim sensitivity table.
pub fn sensitivity_section(r: &mut Report, s: &Sensitivity, full: bool) {
    r.heading(2, "Open choices and how far each claim survives them");
    let refused = s.points.iter().filter(|p| p.refused.is_some()).count();
    r.para(format!(
        "Every value the paper does not state is a factor with a plausible range (the rules' `choice [lo, hi]` \
         and the scenario's open values). {} points were run ({}: {} values per factor one at a time{}{}); \
         at each, AAC 1, AAC 2, FAAC-M and FAAC were rebuilt and the polishing pass and the Figs. 4–6 cases \
         re-run. {refused} points were refused by the controller's checks.{}",
        s.points.len(),
        if full { "`--sensitivity`" } else { "the main job's small part; `faac study --sensitivity` runs the full design" },
        s.design.levels,
        s.grid.map_or(String::new(), |(a, b)| format!(
            ", the two most influential ({}, {}) jointly on a {}×{} grid",
            s.factors[a].choice.name, s.factors[b].choice.name, s.design.levels, s.design.levels
        )),
        if s.design.box_points > 0 { format!(", {} Latin-hypercube points over the whole box", s.design.box_points) } else { String::new() },
        if refused > 0 { " See `sensitivity.csv` for their reasons." } else { "" }
    ));
    r.table(
        "Factors (open choices)",
        ["factor", "where", "declared", "range", "spacing", "claims flipped", "why this range"]
            .map(String::from)
            .to_vec(),
        s.factors
            .iter()
            .zip(&s.influence)
            .map(|(f, n)| {
                let c = &f.choice;
                vec![
                    format!("`{}`", c.name),
                    match f.target {
                        Target::Rules => format!("rules, `{}`", c.block),
                        Target::Scenario => "scenario".into(),
                    },
                    shown(c, c.value),
                    format!("[{}, {}]", shown(c, c.lo), shown(c, c.hi)),
                    if c.log { "log" } else { "linear" }.into(),
                    n.to_string(),
                    c.reason.clone(),
                ]
            })
            .collect(),
    );
    let rows = summarise(s)
        .iter()
        .zip(&CLAIMS)
        .map(|(cs, claim)| {
            let deciding = deciding_cell(s, cs);
            vec![
                claim.statement.to_string(),
                word(cs.baseline).into(),
                if cs.box_decided > 0 {
                    format!("{} ({} of {})", pct(cs.box_fraction()), cs.box_holds, cs.box_decided)
                } else {
                    "— (no box run)".into()
                },
                deciding,
            ]
        })
        .collect();
    r.table(
        "Claims against the open choices",
        [
            "claim",
            "at the declared values",
            "fraction of the box where it holds",
            "deciding choices (one at a time)",
        ]
        .map(String::from)
        .to_vec(),
        rows,
    );
    if let Some((a, b)) = s.grid {
        if s.influence[a] == 0 {
            r.para(format!(
                "No factor flips a claim when moved alone; the grid takes the first two factors ({}, {}) to show \
                 whether moving two at once does.",
                s.factors[a].choice.name, s.factors[b].choice.name
            ));
        }
        r.figure("Each claim over the two most influential choices (green holds, red fails, grey undecided or refused).", "plots/sensitivity_grid");
    }
}

/// The "deciding choices" cell of a claim: each choice whose one-at-a-time line flips it, with
/// the values at which the claim holds.
fn deciding_cell(s: &Sensitivity, cs: &ClaimSummary) -> String {
    if cs.deciding.is_empty() {
        "none (holds or fails along every line alike)".to_string()
    } else {
        cs.deciding
            .iter()
            .map(|(name, holds)| {
                let Some(c) = s.factors.iter().find(|f| &f.choice.name == name).map(|f| &f.choice) else {
                    return format!("`{name}`");
                };
                let lo = holds.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = holds.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                if lo == hi {
                    format!("`{name}` (holds at {})", shown(c, lo))
                } else {
                    format!("`{name}` (holds at {} … {})", shown(c, lo), shown(c, hi))
                }
            })
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// A choice's name with its unit, for an axis.
fn axis_label(c: &Choice) -> String {
    if c.unit.is_empty() {
        c.name.clone()
    } else {
        format!("{} ({})", c.name, c.unit)
    }
}

/// The heat maps of the joint grid: one panel per claim.
pub fn grid_figure(s: &Sensitivity, root: &std::path::Path) -> Result<Option<Vec<PathBuf>>, PlotError> {
    let Some((a, b)) = s.grid else { return Ok(None) };
    let (fa, fb) = (&s.factors[a].choice, &s.factors[b].choice);
    let xs = fa.samples(s.design.levels);
    let ys = fb.samples(s.design.levels);
    let grid: Vec<_> = s.points.iter().filter(|p| p.kind == Kind::Grid).collect();
    let panels = CLAIMS
        .iter()
        .enumerate()
        .map(|(c, claim)| Panel {
            title: claim.id.to_string(),
            x_label: axis_label(fa),
            y_label: axis_label(fb),
            x_ticks: xs.iter().map(|&v| value(fa.in_written_unit(v), "")).collect(),
            y_ticks: ys.iter().map(|&v| value(fb.in_written_unit(v), "")).collect(),
            cells: ys
                .iter()
                .enumerate()
                .map(|(j, _)| {
                    (0..xs.len())
                        .map(|i| {
                            let v =
                                grid.get(j * xs.len() + i).and_then(|p| p.verdicts.get(c).copied().flatten());
                            let colour = match v {
                                Some(true) => HOLDS,
                                Some(false) => FAILS,
                                None => UNDECIDED,
                            };
                            Cell { text: String::new(), colour }
                        })
                        .collect()
                })
                .collect(),
        })
        .collect();
    let fig = CellGrid {
        title: "Claims over the two most influential open choices".into(),
        panels,
        columns: 4,
        legend: vec![
            ("holds".into(), HOLDS),
            ("fails".into(), FAILS),
            ("undecided / refused".into(), UNDECIDED),
        ],
    };
    let stem = PathBuf::from("plots/sensitivity_grid");
    save(&fig, &root.join(&stem))?;
    Ok(Some(vec![stem.with_extension("svg"), stem.with_extension("png")]))
}

/// The scenario map's colour of a controller.
fn controller_colour(name: Option<&str>) -> RGBColor {
    match name {
        Some("aac1") => RGBColor(230, 159, 0),
        Some("aac2") => RGBColor(240, 200, 90),
        Some("faac_m") => RGBColor(86, 180, 233),
        Some("faac") => RGBColor(0, 114, 178),
        _ => UNDECIDED,
    }
}

/// The scenario map's figure: lip on and lip off, feed × crown, the first-ranked controller.
pub fn scenario_figure(cells: &[MapCell], root: &std::path::Path) -> Result<Vec<PathBuf>, PlotError> {
    let feeds = axis(cells.iter().map(|c| c.feed));
    let crowns = axis(cells.iter().map(|c| c.crown));
    let panel = |lip: bool| Panel {
        title: if lip { "with the wheel-arch lip" } else { "without the lip" }.into(),
        x_label: "feed (mm/s)".into(),
        y_label: "crown height (mm)".into(),
        x_ticks: feeds.iter().map(|f| value(f * 1e3, "")).collect(),
        y_ticks: crowns.iter().map(|c| value(c * 1e3, "")).collect(),
        cells: crowns
            .iter()
            .map(|&crown| {
                feeds
                    .iter()
                    .map(|&feed| {
                        let first = cells
                            .iter()
                            .find(|c| c.lip == lip && c.crown == crown && c.feed == feed)
                            .and_then(|c| c.first.as_deref());
                        Cell {
                            text: first.map_or("—", controller_label).to_string(),
                            colour: controller_colour(first),
                        }
                    })
                    .collect()
            })
            .collect(),
    };
    let fig = CellGrid {
        title: "Polishing pass: the controller that ranks first (fewest losses, then lowest force STD)"
            .into(),
        panels: vec![panel(true), panel(false)],
        columns: 2,
        legend: ["aac1", "aac2", "faac_m", "faac"]
            .iter()
            .map(|c| (controller_label(c).to_string(), controller_colour(Some(c))))
            .collect(),
    };
    let stem = PathBuf::from("plots/scenario_map");
    save(&fig, &root.join(&stem))?;
    Ok(vec![stem.with_extension("svg"), stem.with_extension("png")])
}

/// The distinct values of an axis, ascending.
fn axis(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// The scenario map's table.
pub fn scenario_section(r: &mut Report, cells: &[MapCell]) {
    r.heading(2, "Scenario map: who ranks first on the polishing pass");
    r.para(
        "Feed speed × crown height, with the wheel-arch lip on the path and without it; every other value as \
         declared. Ranking: a diverged run last, then fewer contact losses, then the lower force STD.",
    );
    let rows = cells
        .iter()
        .map(|c| {
            let mut row = vec![
                if c.lip { "on" } else { "off" }.to_string(),
                value(c.feed * 1e3, "mm/s"),
                value(c.crown * 1e3, "mm"),
                c.first.as_deref().map_or("—", controller_label).to_string(),
            ];
            row.extend(c.rows.iter().map(|p| {
                if p.m.diverged {
                    "diverged".into()
                } else {
                    format!("{:.2} N, {} jumps", p.m.force_std, p.m.contact_losses)
                }
            }));
            row
        })
        .collect();
    let mut header: Vec<String> = ["lip", "feed", "crown", "first"].map(String::from).to_vec();
    header.extend(cells.first().map_or(Vec::new(), |c| {
        c.rows.iter().map(|p| format!("{} (STD, jumps)", controller_label(&p.controller))).collect()
    }));
    r.table("Scenario map", header, rows);
    r.figure("Scenario map: the first-ranked controller per cell.", "plots/scenario_map");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_carry_their_unit() {
        assert_eq!(value(6000.0, "N*s/m"), "6000 N*s/m");
        assert_eq!(value(0.05, "m"), "0.05 m");
        assert_eq!(value(0.0, ""), "0");
    }
}
