//! The report's fairness section: the rule, what it sets, Table 9 and every claim under each
//! setting (`analysis::fairness`).

use crate::plot::axis::fmt_num;
use crate::report::Report;
use crate::study::analysis::claims::{verdict_word, CLAIMS};
use crate::study::analysis::fairness::Fairness;
use crate::study::setup::bench::POLISH_CONTROLLERS;
use crate::study::setup::scenarios::controller_label;

/// The report's section: the rule, what it sets, Table 9 and every claim under each setting.
pub fn fairness_section(r: &mut Report, f: &Fairness) {
    r.heading(2, "One fairness rule, beside the literal choices");
    r.para(
        "The rule: every open contact-axis damping is critical (ζ = 1) at the scenario's nominal contact \
         stiffness, from the controller's own initial mass and its stiffness in contact: λ_D,3(0) = \
         2·√(λ_M,3(0)·(K + k_e)), with K = 0 for FAAC's family (Algorithm 2); across the contact, where nothing \
         is touched, λ_D = 2·√(λ_M·λ_K). The paper states AAC 1's and AAC 2's (M, D) (§5.1), so the rule leaves \
         them; it sets only open values, the same way for every controller that has one, and ζ = 1 was fixed \
         before any run. AAC's Δ_r is not a controller value at all: it comes from each scenario (the taught \
         path lies twice the deepest contact inside the surface, `teach_ratio`), and the first setting shows \
         the rules' own `aac_ref_offset` instead.",
    );
    if !f.values.is_empty() {
        r.table(
            "What the rule sets",
            ["scenario", "nominal k_e (N/m)", "λ_D,3(0) (N·s/m)", "r_IMD (1/s)", "λ_D across (N·s/m)"]
                .map(String::from)
                .to_vec(),
            f.values
                .iter()
                .map(|v| {
                    vec![
                        v.scenario.clone(),
                        fmt_num(v.k_e),
                        fmt_num(v.lambda_d3_init),
                        fmt_num(v.r_imd),
                        fmt_num(v.lambda_d_trans),
                    ]
                })
                .collect(),
        );
    }
    let mut header = vec!["controller".to_string()];
    header.extend(f.settings.iter().map(|s| format!("`{}`: STD / min (N) / jumps", s.id)));
    let rows = POLISH_CONTROLLERS
        .iter()
        .map(|c| {
            let mut row = vec![controller_label(c).to_string()];
            row.extend(f.settings.iter().map(|s| {
                s.polish.iter().find(|p| p.controller == *c).map_or_else(
                    || "—".to_string(),
                    |p| {
                        if p.m.diverged {
                            "diverged".to_string()
                        } else {
                            format!("{:.2} / {:.1} / {}", p.m.force_std, p.m.min_force, p.m.contact_losses)
                        }
                    },
                )
            }));
            row
        })
        .collect();
    r.table("Table 9 (polishing pass, simulation) under each setting", header, rows);
    let mut header = vec!["claim".to_string()];
    header.extend(f.settings.iter().map(|s| format!("`{}`", s.id)));
    let rows = CLAIMS
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let mut row = vec![c.statement.to_string()];
            row.extend(f.settings.iter().map(|s| {
                s.refused.as_ref().map_or_else(
                    || s.verdicts.get(i).map_or("—", |v| verdict_word(v.holds)).to_string(),
                    |why| format!("refused: {why}"),
                )
            }));
            row
        })
        .collect();
    r.table("The paper's claims under each setting", header, rows);
    r.para(f.settings.iter().map(|s| format!("`{}`: {}.", s.id, s.label)).collect::<Vec<_>>().join(" "));
}
