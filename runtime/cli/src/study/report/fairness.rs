//! The report's fairness section: the arms, what each rule sets, the commit at which each was
//! fixed, Table 9 and every claim under each arm (`analysis::fairness`).

use crate::plot::axis::fmt_num;
use crate::report::Report;
use crate::study::analysis::claims::{estimate, verdict_word, ClaimRow, CLAIMS};
use crate::study::analysis::fairness::Fairness;
use crate::study::analysis::tuning::{Tuned, BUDGET};
use crate::study::experiments::polishing::PolishRow;
use crate::study::setup::bench::POLISH_CONTROLLERS;
use crate::study::setup::scenarios::controller_label;

/// One Table 9 metric: name, its value in a row, decimals.
pub(crate) type Table9Metric = (&'static str, fn(&PolishRow) -> f64, usize);

/// A controller's mean (with its interval) of `metric` over the seeds of `rows`, for a cell.
pub fn mean_cell(rows: &[PolishRow], c: &str, metric: fn(&PolishRow) -> f64, d: usize) -> String {
    let mine: Vec<&PolishRow> = rows.iter().filter(|p| p.controller == c).collect();
    if mine.is_empty() {
        return "—".into();
    }
    if mine.iter().any(|p| p.m.diverged) {
        return "diverged".into();
    }
    if mine.iter().any(|p| p.m.first_contact.is_none()) {
        return "no contact".into();
    }
    let xs: Vec<f64> = mine.iter().map(|p| metric(p)).collect();
    estimate(&xs).map_or("—".into(), |e| {
        if e.interval.width() > 0.0 {
            format!("{:.d$} [{:.d$}, {:.d$}]", e.value, e.interval.low, e.interval.high)
        } else {
            format!("{:.d$}", e.value)
        }
    })
}

/// The section: the arms and their commits, what the rules set, Table 9 and every claim per arm.
pub fn fairness_section(r: &mut Report, f: &Fairness, rows: &[ClaimRow], tuning: &[Tuned]) {
    r.heading(2, "Fairness: the claims under five arms");
    r.para(
        "The paper leaves the contact-axis dampings of FAAC and FAAC-M open and states AAC's. Each arm below \
         sets the open values by one declared rule, the same for every controller it names, fixed and \
         committed before any run that used it (column `fixed at`); nothing in an arm is chosen per \
         controller or by outcome. (e), an equal tuning budget, runs under `--sensitivity` only (it is not part of the main job).",
    );
    r.table(
        "The arms",
        ["arm", "rule", "fixed at (commit)", "ran"].map(String::from).to_vec(),
        f.settings
            .iter()
            .map(|s| {
                vec![
                    format!("`{}`", s.arm.id),
                    s.arm.label.to_string(),
                    format!("`{}`", s.arm.fixed_at),
                    s.refused.as_ref().map_or("yes".into(), |w| format!("refused: {w}")),
                ]
            })
            .collect(),
    );
    if !f.values.is_empty() {
        r.table(
            "What the rules set",
            [
                "arm",
                "scenario",
                "k_e used (N/m)",
                "λ_D,3(0) (N·s/m)",
                "r_IMD (1/s)",
                "λ_D across (N·s/m)",
                "AAC 1 / AAC 2 λ_D,3 (N·s/m)",
            ]
            .map(String::from)
            .to_vec(),
            f.values
                .iter()
                .map(|v| {
                    vec![
                        format!("`{}`", v.arm),
                        v.scenario.clone(),
                        fmt_num(v.k_e),
                        fmt_num(v.lambda_d3_init),
                        fmt_num(v.r_imd),
                        fmt_num(v.lambda_d_trans),
                        v.aac_d3.map_or("as stated (1000 / 6000)".into(), |(a, b)| {
                            format!("{} / {}", fmt_num(a), fmt_num(b))
                        }),
                    ]
                })
                .collect(),
        );
    }
    if !tuning.is_empty() {
        r.table(
            format!(
                "Arm (e): each controller's search ({} candidates each, every candidate on the same {} noise seeds of the tuning panel; objective: mean over the seeds of force STD + 10 N per contact loss + 20 N when not tracking + 1000 N when diverged)",
                BUDGET,
                tuning.first().map_or(0, |t| t.seeds)
            ),
            ["controller", "objective, declared → tuned", "values chosen"].map(String::from).to_vec(),
            tuning
                .iter()
                .map(|t| {
                    vec![
                        controller_label(&t.controller).to_string(),
                        format!(
                            "{:.2} → {:.2} ({} candidates × {} seeds)",
                            t.declared_objective, t.objective, t.runs, t.seeds
                        ),
                        t.values.iter().map(|(n, v)| format!("`{n}` = {}", fmt_num(*v))).collect::<Vec<_>>().join(", "),
                    ]
                })
                .collect(),
        );
    }
    table9_by_arm(r, f);
    claims_by_arm(r, f, rows);
}

fn table9_by_arm(r: &mut Report, f: &Fairness) {
    let metrics: [Table9Metric; 4] = [
        ("min. force (N)", |p| p.m.min_force, 1),
        ("max. force (N)", |p| p.m.max_force, 1),
        ("force STD (N)", |p| p.m.force_std, 2),
        ("# of jumping", |p| f64::from(p.m.contact_losses), 1),
    ];
    let mut header = vec!["arm".to_string(), "metric".to_string()];
    header.extend(POLISH_CONTROLLERS.iter().map(|c| controller_label(c).to_string()));
    let mut rows = Vec::new();
    for s in &f.settings {
        for (name, metric, d) in metrics {
            let mut row = vec![format!("`{}`", s.arm.id), name.to_string()];
            row.extend(POLISH_CONTROLLERS.iter().map(|c| mean_cell(&s.polish, c, metric, d)));
            rows.push(row);
        }
    }
    r.table(
        "Table 9 (polishing pass, simulation) under each arm: mean over the seeds [95 % interval]",
        header,
        rows,
    );
}

fn claims_by_arm(r: &mut Report, f: &Fairness, rows: &[ClaimRow]) {
    let mut header = vec!["claim".to_string()];
    header.extend(f.settings.iter().map(|s| format!("`{}`", s.arm.id)));
    let table = CLAIMS
        .iter()
        .map(|c| {
            let mut row = vec![format!("`{}`", c.id)];
            row.extend(f.settings.iter().map(|s| {
                if let Some(why) = &s.refused {
                    return format!("refused: {why}");
                }
                rows.iter().find(|x| x.claim == c.id && x.setting == s.arm.id).map_or("—".into(), |x| {
                    let raw = verdict_word(x.outcome.verdict);
                    let holm = verdict_word(x.holm.map(|h| h.verdict));
                    let m = x.outcome.margin.map_or(String::new(), |m| format!(" ({:+.2})", m.value));
                    if raw == holm {
                        format!("{raw}{m}")
                    } else {
                        format!("{raw}{m}; Holm: {holm}")
                    }
                })
            }));
            row
        })
        .collect();
    r.table(
        "Every claim under each arm: verdict (mean margin; for a value, ours − paper), and the Holm-adjusted verdict where it differs",
        header,
        table,
    );
}
