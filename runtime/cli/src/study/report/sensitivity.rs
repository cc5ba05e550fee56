//! The report's sections on the open choices: the factors, how far each claim survives them
//! (sensitivity), and which controller ranks first over the scenario map; with their figures
//! and data files.

use std::path::PathBuf;

use plotters::style::RGBColor;

use crate::plot::cells::{Cell, CellGrid, Panel};
use crate::plot::{fmt_num, palette, pretty_unit, save, PlotError};
use crate::report::Report;
use crate::stats::Verdict;
use crate::study::analysis::claims::CLAIMS;
use crate::study::analysis::scenario_map::{per_controller, ranked, Cell as MapCell};
use crate::study::analysis::sensitivity::{
    baseline_verdict, box_fraction, declared_unit, Kind, Sensitivity, Target,
};
use crate::study::setup::scenarios::controller_label;
use faac_dsl::ir::Choice;

const HOLDS: RGBColor = RGBColor(120, 190, 120);
const FAILS: RGBColor = RGBColor(220, 110, 100);
const UNDECIDED: RGBColor = RGBColor(200, 200, 200);
const UNTRACKED: RGBColor = RGBColor(150, 40, 40);
const INCONCLUSIVE: RGBColor = RGBColor(240, 210, 100);

/// An SI value of choice `c` in the unit it was written in, with that unit.
fn shown(c: &Choice, si: f64) -> String {
    value(c.in_written_unit(si), &c.unit)
}

/// A value with its unit, as the figures print numbers ([`fmt_num`]) and units ([`pretty_unit`]).
pub fn value(v: f64, unit: &str) -> String {
    let s = fmt_num(v);
    if unit.is_empty() {
        s
    } else {
        format!("{s} {}", pretty_unit(unit))
    }
}

/// A fraction as a percentage.
fn pct(x: f64) -> String {
    format!("{:.0} %", 100.0 * x)
}

/// A box fraction with its Wilson interval and the points counted apart, for a table cell.
pub fn box_cell(s: &Sensitivity, c: usize) -> String {
    let Some(b) = box_fraction(s, c) else { return "— (no box run)".into() };
    let apart = |n: u64, what: &str| if n > 0 { format!(", {n} {what}") } else { String::new() };
    let frac = b.fraction.map_or("—".into(), |f| {
        format!("{} [{}, {}]", pct(f.value), pct(f.interval.low), pct(f.interval.high))
    });
    format!(
        "{frac} ({} of {} decided{}{}{})",
        b.holds,
        b.holds + b.fails,
        apart(b.untracked, "fails by not tracking"),
        apart(b.inconclusive, "inconclusive apart"),
        apart(b.undecided, "undecided apart")
    )
}

/// An estimate as `v [lo, hi]` with `d` decimals.
fn est(e: &crate::stats::Estimate, d: usize) -> String {
    format!("{:.d$} [{:.d$}, {:.d$}]", e.value, e.interval.low, e.interval.high)
}

/// The factors table, the Morris and Sobol' tables, the box fractions and the grid.
pub fn sensitivity_section(r: &mut Report, s: &Sensitivity, full: bool) {
    r.heading(2, "Open choices: global sensitivity of each claim");
    let count = |k: Kind| s.points.iter().filter(|p| p.kind == k).count();
    let oat = s.points.iter().filter(|p| matches!(p.kind, Kind::OneAtATime(_) | Kind::Baseline)).count();
    r.para(format!(
        "Every value the paper does not state is a factor with a plausible range (the rules' `choice [lo, hi]` \
         and the scenario's open values). {} points were run ({}): {oat} at the declared values or one factor at a time ({}), \
         {} on {} Morris trajectories, {} of the Saltelli design (N = {}) over the {} factors Morris ranks \
         first, {} box points of a scrambled Sobol' sequence over every factor, {} on the grid. At each point \
         AAC 1, AAC 2, FAAC-M and FAAC were rebuilt and the polishing pass and the Figs. 4–6 cases re-run on \
         the study's seeds; each claim's verdict and margin are those of the claims at the declared values. \
         λ_s(0) is drawn over the feasible part of its range, [2 kg, min(5 kg, λ_M,3(0))], so no point is \
         refused ({} were).",
        s.points.len(),
        if full { "`--sensitivity`" } else { "the main job's small part; `faac study --sensitivity` runs the full design" },
        if s.design.oat_levels == 0 {
            "no one-at-a-time lines: the declared point alone".to_string()
        } else {
            format!("{} values per factor", s.design.oat_levels)
        },
        count(Kind::Morris),
        s.design.morris_r,
        count(Kind::Sobol),
        s.design.sobol_n,
        s.sobol_factors.len(),
        count(Kind::Box),
        count(Kind::Grid),
        s.points.iter().filter(|p| p.refused.is_some()).count(),
    ));
    factors_table(r, s);
    morris_table(r, s);
    sobol_table(r, s);
    let rows = CLAIMS
        .iter()
        .enumerate()
        .map(|(c, claim)| {
            vec![
                format!("`{}`", claim.id),
                crate::study::analysis::claims::verdict_word(baseline_verdict(s, c)).into(),
                box_cell(s, c),
            ]
        })
        .collect();
    r.table(
        "Each claim at the declared values and over the box (fraction where it holds among decided points, 95 % Wilson interval; a winner that does not track counts as a fail; inconclusive points counted apart)",
        ["claim", "at the declared values", "fraction of the box where it holds"].map(String::from).to_vec(),
        rows,
    );
    if let Some((a, b)) = s.grid {
        r.figure(
            format!(
                "Each comparison over the two factors of largest total-order Sobol' index ({}, {}); green holds, \
                 red fails, dark red fails because the winner does not track, yellow inconclusive, grey undecided; \
                 ● marks the declared values.",
                s.factors[a].choice.name, s.factors[b].choice.name
            ),
            "plots/sensitivity_grid",
        );
    }
}

fn factors_table(r: &mut Report, s: &Sensitivity) {
    r.table(
        "Factors (open choices)",
        ["factor", "where", "declared", "range", "spacing", "why this range"].map(String::from).to_vec(),
        s.factors
            .iter()
            .map(|f| {
                let c = &f.choice;
                let range = match f.capped_by {
                    Some(j) => {
                        format!("[{}, min({}, {})]", shown(c, c.lo), shown(c, c.hi), s.factors[j].choice.name)
                    }
                    None => format!("[{}, {}]", shown(c, c.lo), shown(c, c.hi)),
                };
                vec![
                    format!("`{}`", c.name),
                    match f.target {
                        Target::Rules => format!("rules, `{}`", c.block),
                        Target::Scenario => "scenario".into(),
                    },
                    shown(c, c.value),
                    range,
                    if c.log { "log" } else { "linear" }.into(),
                    c.reason.clone(),
                ]
            })
            .collect(),
    );
}

/// Per comparison claim, the three factors of largest μ* (bootstrap interval) and their σ; every
/// claim and factor in `sensitivity_morris.csv`.
fn morris_table(r: &mut Report, s: &Sensitivity) {
    if s.morris.is_empty() {
        return;
    }
    let mut rows = Vec::new();
    for ((c, claim), row) in CLAIMS.iter().enumerate().zip(&s.morris) {
        if claim.is_value() {
            continue;
        }
        let cell = match row {
            Err(why) => why.clone(),
            Ok(idx) => {
                let mut order: Vec<usize> = (0..idx.len()).collect();
                order.sort_by(|&a, &b| idx[b].mu_star.value.total_cmp(&idx[a].mu_star.value));
                order
                    .iter()
                    .take(3)
                    .map(|&i| {
                        format!(
                            "`{}` μ* {}, σ {:.2}",
                            s.factors[i].choice.name,
                            est(&idx[i].mu_star, 2),
                            idx[i].sigma
                        )
                    })
                    .collect::<Vec<_>>()
                    .join("; ")
            }
        };
        let unit = if claim.unit.is_empty() { "count".into() } else { claim.unit.to_string() };
        rows.push(vec![format!("`{}`", claim.id), unit, cell, s.replaced[c].to_string()]);
    }
    r.table(
        format!(
            "Morris screening ({} trajectories, {} levels, Campolongo's selection): the three factors of largest μ* per comparison, μ* with its 95 % bootstrap interval over trajectories, in the margin's unit per unit of the factor's [0, 1] range",
            s.design.morris_r, s.design.morris_levels
        ),
        ["claim", "unit", "largest μ* (interval), σ", "margins not finite (replaced by the worst)"].map(String::from).to_vec(),
        rows,
    );
}

/// Per comparison claim and Sobol' factor, S₁ and S_T with their bootstrap intervals, and the
/// intervals' median width.
fn sobol_table(r: &mut Report, s: &Sensitivity) {
    if s.sobol.is_empty() {
        return;
    }
    let mut widths = Vec::new();
    let mut rows = Vec::new();
    for (claim, row) in CLAIMS.iter().zip(&s.sobol) {
        if claim.is_value() {
            continue;
        }
        let mut cells = vec![format!("`{}`", claim.id)];
        match row {
            Err(why) => cells.extend(s.sobol_factors.iter().map(|_| why.clone())),
            Ok(idx) => cells.extend(idx.iter().map(|x| {
                widths.push(x.first.interval.width());
                widths.push(x.total.interval.width());
                format!("S₁ {}; S_T {}", est(&x.first, 2), est(&x.total, 2))
            })),
        }
        rows.push(cells);
    }
    widths.sort_by(f64::total_cmp);
    let median = widths.get(widths.len() / 2).copied().unwrap_or(f64::NAN);
    let mut header = vec!["claim".to_string()];
    header.extend(s.sobol_factors.iter().map(|&i| format!("`{}`", s.factors[i].choice.name)));
    r.table(
        format!(
            "Sobol' indices of each comparison's margin over the {} factors Morris ranks first (Saltelli design, N = {}, {} runs; first order S₁ and Jansen total order S_T, 95 % bootstrap intervals over the rows; the median interval width is {:.2})",
            s.sobol_factors.len(),
            s.design.sobol_n,
            s.design.sobol_n * (s.sobol_factors.len() + 2),
            median
        ),
        header,
        rows,
    );
}

/// A choice's name with its unit, for an axis.
fn axis_label(c: &Choice) -> String {
    if c.unit.is_empty() {
        c.name.clone()
    } else {
        format!("{} ({})", c.name, pretty_unit(&c.unit))
    }
}

/// The colour of a verdict in the grid.
fn verdict_colour(v: Option<Verdict>) -> RGBColor {
    match v {
        Some(Verdict::Holds) => HOLDS,
        Some(Verdict::NOT_TRACKING) => UNTRACKED,
        Some(Verdict::Fails(_)) => FAILS,
        Some(Verdict::Inconclusive) => INCONCLUSIVE,
        None => UNDECIDED,
    }
}

/// The heat maps of the joint grid: one panel per comparison claim, the declared point marked.
pub fn grid_figure(s: &Sensitivity, root: &std::path::Path) -> Result<Option<Vec<PathBuf>>, PlotError> {
    let Some((a, b)) = s.grid else { return Ok(None) };
    let (fa, fb) = (&s.factors[a].choice, &s.factors[b].choice);
    let n = s.design.levels.max(2);
    let declared = declared_unit(&s.factors);
    let grid: Vec<_> = s.points.iter().filter(|p| p.kind == Kind::Grid).collect();
    #[allow(
        clippy::cast_precision_loss,
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "small grids"
    )]
    let nearest = |u: f64| (u * (n - 1) as f64).round() as usize;
    let (dx, dy) = (nearest(declared[a]), nearest(declared[b]));
    let ticks = |i: usize, c: &Choice| -> Vec<String> {
        let mut seen = Vec::new();
        for p in &grid {
            let v = value(c.in_written_unit(p.values[i]), "");
            if !seen.contains(&v) {
                seen.push(v);
            }
        }
        seen
    };
    let panels = CLAIMS
        .iter()
        .enumerate()
        .filter(|(_, c)| !c.is_value())
        .map(|(c, claim)| Panel {
            title: claim.id.to_string(),
            x_label: axis_label(fa),
            y_label: axis_label(fb),
            x_ticks: ticks(a, fa).into_iter().take(n).collect(),
            y_ticks: (0..n)
                .map(|j| {
                    grid.get(j * n).map_or(String::new(), |p| value(fb.in_written_unit(p.values[b]), ""))
                })
                .collect(),
            cells: (0..n)
                .map(|j| {
                    (0..n)
                        .map(|i| Cell {
                            text: if (i, j) == (dx, dy) { "●".into() } else { String::new() },
                            colour: verdict_colour(
                                grid.get(j * n + i).and_then(|p| p.verdicts.get(c).copied().flatten()),
                            ),
                        })
                        .collect()
                })
                .collect(),
        })
        .collect();
    let fig = CellGrid {
        title: "Each comparison over the two factors of largest total-order index (● the declared values)"
            .into(),
        panels,
        columns: 4,
        legend: vec![
            ("holds".into(), HOLDS),
            ("fails".into(), FAILS),
            ("fails (does not track)".into(), UNTRACKED),
            ("inconclusive".into(), INCONCLUSIVE),
            ("undecided".into(), UNDECIDED),
        ],
    };
    let stem = PathBuf::from("plots/sensitivity_grid");
    save(&fig, &root.join(&stem))?;
    Ok(Some(vec![stem.with_extension("svg"), stem.with_extension("png")]))
}

/// The scenario map's colour of a controller: its declared variant's colour in every figure
/// ([`palette::colour`] of its index among `variants`).
fn controller_colour(name: Option<&str>, variants: &[String]) -> RGBColor {
    name.and_then(|n| variants.iter().position(|v| v == n)).map_or(UNDECIDED, palette::colour)
}

/// How far the first-ranked controller of a cell leads the runner-up over the seeds, by the
/// rule that ranked them: "others diverged", "by N loss(es) (mean)" or "by x N STD (mean)", and
/// over whom; `None` with fewer than two controllers.
pub fn margin(rows: &[crate::study::experiments::polishing::PolishRow]) -> Option<(String, String)> {
    let r = ranked(rows);
    let (w, u) = (r.first()?, r.get(1)?);
    let by = if w.diverged {
        "all diverged".to_string()
    } else if u.diverged {
        "others diverged".to_string()
    } else if u.losses > w.losses {
        let n = u.losses - w.losses;
        format!("by {} loss{} (mean)", fmt_num(n), if n == 1.0 { "" } else { "es" })
    } else {
        format!("by {} N STD (mean)", fmt_num(u.std - w.std))
    };
    Some((by, format!("over {}", controller_label(&u.controller))))
}

/// The scenario map's figure: lip on and lip off, feed × crown, the first-ranked controller and
/// its margin to the runner-up in each cell.
pub fn scenario_figure(
    cells: &[MapCell],
    variants: &[String],
    root: &std::path::Path,
) -> Result<Vec<PathBuf>, PlotError> {
    let feeds = axis(cells.iter().map(|c| c.feed));
    let crowns = axis(cells.iter().map(|c| c.crown));
    let cell_at = |lip: bool, crown: f64, feed: f64| {
        let Some(c) = cells.iter().find(|c| c.lip == lip && c.crown == crown && c.feed == feed) else {
            return Cell { text: "—".into(), colour: UNDECIDED };
        };
        let first = c.first.as_deref();
        let mut text = first.map_or("—", controller_label).to_string();
        if let Some((by, over)) = margin(&c.rows) {
            text = format!("{text}\n{by}\n{over}");
        }
        Cell { text, colour: controller_colour(first, variants) }
    };
    let panel = |lip: bool| Panel {
        title: if lip { "with the wheel-arch lip" } else { "without the lip" }.into(),
        x_label: "feed (mm/s)".into(),
        y_label: "crown height (mm)".into(),
        x_ticks: feeds.iter().map(|f| value(f * 1e3, "")).collect(),
        y_ticks: crowns.iter().map(|c| value(c * 1e3, "")).collect(),
        cells: crowns
            .iter()
            .map(|&crown| feeds.iter().map(|&feed| cell_at(lip, crown, feed)).collect())
            .collect(),
    };
    let ranked_names: Vec<&str> =
        cells.first().map_or(Vec::new(), |c| c.rows.iter().map(|r| r.controller.as_str()).collect());
    let fig = CellGrid {
        // Short enough for the figure's width; the report's caption states the ranking rule.
        title: "Polishing pass: who ranks first, and by how much".into(),
        panels: vec![panel(true), panel(false)],
        columns: 2,
        legend: ranked_names
            .iter()
            .map(|c| (controller_label(c).to_string(), controller_colour(Some(c), variants)))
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
         declared; every cell on the study's seeds. Ranking over the seeds: a controller that diverged at any \
         seed last, then fewer mean contact losses, then the lower mean force STD.",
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
            row.extend(per_controller(&c.rows).iter().map(|p| {
                if p.diverged {
                    "diverged".into()
                } else {
                    format!("{:.2} N, {:.1} jumps", p.std, p.losses)
                }
            }));
            row
        })
        .collect();
    let mut header: Vec<String> = ["lip", "feed", "crown", "first"].map(String::from).to_vec();
    header.extend(cells.first().map_or(Vec::new(), |c| {
        per_controller(&c.rows)
            .iter()
            .map(|p| format!("{} (mean STD, mean jumps)", controller_label(&p.controller)))
            .collect()
    }));
    r.table("Scenario map", header, rows);
    r.figure(
        "Scenario map: the first-ranked controller per cell (a diverged run last, then fewest contact \
         losses, then lowest force STD) and its margin over the runner-up.",
        "plots/scenario_map",
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_carry_their_unit() {
        assert_eq!(value(6000.0, "N*s/m"), "6000 N·s/m");
        assert_eq!(value(0.05, "m"), "0.05 m");
        assert_eq!(value(0.0, ""), "0");
    }
}
