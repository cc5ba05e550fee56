//! The paper's claims as tests on measured results: Table 9's ranking and contact losses
//! (polishing pass, §5) and the per-case statements of §4.8 (Figs. 4–6). The report's claims
//! section and the sensitivity study both evaluate them here, so a verdict has one definition.

use crate::study::experiments::figs::FigRow;
use crate::study::experiments::polishing::PolishRow;
use crate::study::setup::bench::POLISH_CONTROLLERS;
use crate::study::setup::scenarios::controller_label;

/// One claim of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Claim {
    /// Short identifier (column names, file names).
    pub id: &'static str,
    /// The claim as the paper makes it, and where.
    pub statement: &'static str,
}

/// Every claim, in report order.
pub const CLAIMS: [Claim; 7] = [
    Claim { id: "t9_std", statement: "Table 9: FAAC has the lowest force STD of AAC 1, AAC 2, FAAC-M and FAAC" },
    Claim { id: "t9_min", statement: "Table 9: FAAC has the highest minimum force of the four" },
    Claim { id: "t9_faac_contact", statement: "Table 9: FAAC never loses contact (0 jumps)" },
    Claim { id: "t9_aac_losses", statement: "Table 9: both AAC settings lose contact (AAC 1: 2, AAC 2: 1 jumps)" },
    Claim {
        id: "a_overshoot",
        statement: "§4.8 Case A: AAC overshoots more than FAAC (worst overshoot over the stiffnesses)",
    },
    Claim {
        id: "b_noise",
        statement: "§4.8 Case B: AAC is more sensitive to noise than FAAC (worst steady-state STD after the F_d change)",
    },
    Claim {
        id: "c_faac_m",
        statement: "§4.8 Case C: FAAC-M overshoots or goes unstable where FAAC does not",
    },
];

/// A claim's verdict on one set of results: `None` when the results lack what it needs (a
/// controller or a case not run, or nothing finite to compare); with the numbers it rests on.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// The claim.
    pub claim: Claim,
    /// Holds, fails, or cannot be decided.
    pub holds: Option<bool>,
    /// The measured values the verdict rests on.
    pub detail: String,
}

/// Every claim's verdict on the Figs. 4–6 rows `figs` and the polishing rows `polish`.
pub fn evaluate(figs: &[FigRow], polish: &[PolishRow]) -> Vec<Verdict> {
    let four: Vec<&PolishRow> =
        POLISH_CONTROLLERS.iter().filter_map(|c| polish.iter().find(|p| p.controller == *c)).collect();
    let verdicts = [
        polish_extreme(&four, |p| p.m.force_std, false),
        polish_extreme(&four, |p| p.m.min_force, true),
        faac_contact(&four),
        aac_losses(&four),
        case_a(figs),
        case_b(figs),
        case_c(figs),
    ];
    CLAIMS.iter().zip(verdicts).map(|(c, (holds, detail))| Verdict { claim: *c, holds, detail }).collect()
}

type Outcome = (Option<bool>, String);

fn listing(four: &[&PolishRow], cell: impl Fn(&PolishRow) -> String) -> String {
    four.iter()
        .map(|p| format!("{} {}", controller_label(&p.controller), cell(p)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// FAAC extreme (highest when `highest`, else lowest) in `metric` among the polishing four;
/// a diverged run never ranks first, and a tie is no ranking (the paper's claim is strict: when
/// every controller loses contact, each has minimum force 0 and none has the highest).
fn polish_extreme(four: &[&PolishRow], metric: fn(&PolishRow) -> f64, highest: bool) -> Outcome {
    let detail =
        listing(four, |p| if p.m.diverged { "diverged".into() } else { format!("{:.2} N", metric(p)) });
    let Some(faac) = four.iter().find(|p| p.controller == "faac") else { return (None, detail) };
    if four.len() < 2 || faac.m.diverged || !metric(faac).is_finite() {
        return (if faac.m.diverged { Some(false) } else { None }, detail);
    }
    let f = metric(faac);
    let beaten = four.iter().filter(|p| p.controller != "faac" && !p.m.diverged).any(|p| {
        let x = metric(p);
        x.is_finite() && if highest { x >= f } else { x <= f }
    });
    (Some(!beaten), detail)
}

fn faac_contact(four: &[&PolishRow]) -> Outcome {
    let detail = listing(four, |p| format!("{} jumps", p.m.contact_losses));
    let faac = four.iter().find(|p| p.controller == "faac");
    (faac.map(|p| p.m.contact_losses == 0 && !p.m.diverged && p.m.first_contact.is_some()), detail)
}

fn aac_losses(four: &[&PolishRow]) -> Outcome {
    let detail = listing(four, |p| format!("{} jumps", p.m.contact_losses));
    let aacs: Vec<_> = four.iter().filter(|p| p.controller.starts_with("aac")).collect();
    if aacs.len() < 2 {
        return (None, detail);
    }
    (Some(aacs.iter().all(|p| p.m.contact_losses > 0)), detail)
}

/// The worst (largest) value of `metric` over the rows of `case` and `controller` that pass
/// `keep`; NaN when none.
fn worst(
    figs: &[FigRow],
    case: &str,
    controller: &str,
    keep: fn(&FigRow) -> bool,
    metric: fn(&FigRow) -> f64,
) -> f64 {
    figs.iter()
        .filter(|f| f.case == case && f.controller == controller && keep(f))
        .map(metric)
        .fold(f64::NAN, f64::max)
}

fn case_a(figs: &[FigRow]) -> Outcome {
    let w = |c| worst(figs, "A", c, |_| true, |f| f.m.overshoot_pct);
    let (aac, faac) = (w("aac1"), w("faac"));
    let detail = format!("worst overshoot AAC {aac:.1} %, FAAC {faac:.1} %");
    ((aac.is_finite() && faac.is_finite()).then_some(aac > faac), detail)
}

fn case_b(figs: &[FigRow]) -> Outcome {
    let w = |c| worst(figs, "B", c, |f| f.segment == 2, |f| f.m.ss_std);
    let (aac, faac) = (w("aac1"), w("faac"));
    let detail = format!("worst steady-state STD after the change: AAC {aac:.2} N, FAAC {faac:.2} N");
    ((aac.is_finite() && faac.is_finite()).then_some(aac > faac), detail)
}

fn case_c(figs: &[FigRow]) -> Outcome {
    if !figs.iter().any(|f| f.case == "C") {
        return (None, "Case C not run".into());
    }
    let w = |c| worst(figs, "C", c, |_| true, |f| f.m.overshoot_pct);
    let div = |c: &str| figs.iter().filter(|f| f.case == "C" && f.controller == c && f.m.diverged).count();
    let (m, f) = (w("faac_m"), w("faac"));
    let detail = format!(
        "worst overshoot FAAC-M {m:.1} %, FAAC {f:.1} %; diverged runs FAAC-M {}, FAAC {}",
        div("faac_m"),
        div("faac")
    );
    (Some(m > f || div("faac_m") > div("faac")), detail)
}

/// "reproduced", "NOT reproduced" or "undecided".
pub fn verdict_word(holds: Option<bool>) -> &'static str {
    match holds {
        Some(true) => "reproduced",
        Some(false) => "NOT reproduced",
        None => "undecided",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::{segment, SegmentSpec};

    fn row(c: &str, force: &[f64]) -> PolishRow {
        let spec = SegmentSpec { f_d: 20.0, f_contact: 1.0, steady_fraction: 0.25, diverge_force: 1000.0 };
        PolishRow { controller: c.into(), m: segment(force, 0.002, &spec) }
    }

    #[test]
    fn a_tie_is_no_ranking_and_a_strict_lead_is() {
        // Every controller loses contact once: minimum 0 for all, the same STD.
        let lost = [20.0, 20.0, 0.0, 20.0];
        let mut four: Vec<PolishRow> = POLISH_CONTROLLERS.iter().map(|c| row(c, &lost)).collect();
        let v = evaluate(&[], &four);
        assert_eq!((v[0].claim.id, v[0].holds), ("t9_std", Some(false)));
        assert_eq!((v[1].claim.id, v[1].holds), ("t9_min", Some(false)));
        assert_eq!((v[3].claim.id, v[3].holds), ("t9_aac_losses", Some(true)));
        // FAAC alone stays near F_d: it leads both rankings and keeps contact.
        four[3] = row("faac", &[20.0, 19.0, 21.0, 20.0]);
        let v = evaluate(&[], &four);
        assert_eq!(v[0].holds, Some(true), "{}", v[0].detail);
        assert_eq!(v[1].holds, Some(true), "{}", v[1].detail);
        assert_eq!(v[2].holds, Some(true), "{}", v[2].detail);
    }
}
