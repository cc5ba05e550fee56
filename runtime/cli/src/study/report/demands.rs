//! The report's tables of what each scenario demands along the normal against F_d/λ_D,3
//! (`analysis::demands`).

use crate::report::Report;
use crate::study::analysis::demands::Demands;
use crate::study::setup::scenarios::controller_label;

/// The tables: each scenario's normal-velocity demand beside what each controller of FAAC's
/// family can give at its lowest damping (literal and under the fairness rule), and the
/// controllers' F_d/λ_D,3 at their bounds.
pub fn demands_section(r: &mut Report, d: &Demands) {
    r.para(
        "Along the normal FAAC's family sets λ_K,3 = 0 in contact (Algorithm 2), so it is a damper driven by the \
         force error and moves at most about F_d/λ_D,3 before the force error reaches F_d (the tool about to \
         leave the surface). Where that is below what the surface demands under the feed, it cannot follow the \
         surface, whatever its maps do. AAC's stiffness pulls it towards the taught path instead.",
    );
    let mut header: Vec<String> =
        ["scenario", "F_d (N)", "demand up (mm/s)", "demand down (mm/s)"].map(String::from).to_vec();
    header.extend(
        d.followers.iter().map(|f| format!("{} ({}) follows?", controller_label(&f.controller), f.setting)),
    );
    let rows = d
        .scenarios
        .iter()
        .map(|s| {
            let mut row = vec![
                s.scenario.clone(),
                format!("{:.0}", s.f_d),
                format!("{:.2}", s.rise * 1e3),
                format!("{:.2}", s.fall * 1e3),
            ];
            row.extend(s.follows.iter().map(|&yes| if yes { "yes" } else { "no" }.to_string()));
            row
        })
        .collect();
    r.table("Normal velocity each scenario demands, against F_d/λ_D,3 at the lowest damping", header, rows);
    let rows = d
        .bounds
        .iter()
        .map(|b| {
            let (lo, hi) = b.range;
            let f = d.force;
            vec![
                format!("{} (`{}`, {})", controller_label(&b.controller), b.controller, b.setting),
                format!("{lo:.0} … {hi:.0}"),
                format!("{:.3} … {:.3}", f / hi * 1e3, f / lo * 1e3),
                if b.stiffness_adaptation { "its stiffness pulls it towards the taught path" } else { "" }
                    .to_string(),
            ]
        })
        .collect();
    r.table(
        format!("F_d/λ_D,3 at the bounds, F_d = {} N", d.force),
        ["controller", "λ_D,3 range (N·s/m)", "F_d/λ_D,3 (mm/s)", "note"].map(String::from).to_vec(),
        rows,
    );
}
