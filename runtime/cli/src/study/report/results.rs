//! The report's first screen: every claim with the paper's number, ours with its 95 % interval
//! over seeds, the verdict (and Holm's), and the fraction of the box of open choices in which it
//! holds; then the claims whose winner does not track, named, and how many verdicts could have
//! come out by chance.

use crate::report::Report;
use crate::study::analysis::claims::{holm_changes, verdict_word, ClaimRow, Outcome, CLAIMS};
use crate::study::analysis::fairness::LITERAL;
use crate::study::analysis::sensitivity::Sensitivity;
use crate::study::report::sensitivity::box_cell;

/// A number with the claim's unit.
fn with_unit(x: f64, unit: &str) -> String {
    if unit.is_empty() {
        format!("{x:.2}")
    } else {
        format!("{x:.2} {unit}")
    }
}

/// Ours: the mean with its interval (one run: the noise-free Case A; a zero-width interval over
/// several seeds: the same value at every seed).
fn ours_cell(o: &Outcome) -> String {
    let Some(e) = o.ours else {
        return o.untracked.first().map_or("—".into(), |w| format!("— ({w})"));
    };
    let u = o.claim.unit;
    let iv = if o.seeds() <= 1 {
        " (one noise-free run)".into()
    } else if e.interval.width() > 0.0 {
        format!(" [{:.2}, {:.2}]", e.interval.low, e.interval.high)
    } else {
        format!(" (the same at all {} seeds)", o.seeds())
    };
    let vs = o
        .rival
        .as_deref()
        .map_or(String::new(), |r| format!(" vs {}", crate::study::setup::scenarios::controller_label(r)));
    format!("{}{iv}{vs}", with_unit(e.value, u))
}

/// The first screen's results table and what follows it, for the literal arm; the box column
/// from `sensitivity` when it ran.
pub fn results_section(r: &mut Report, rows: &[ClaimRow], sensitivity: Option<&Sensitivity>) {
    r.heading(2, "Results: the paper's claims against this simulation");
    let literal: Vec<&ClaimRow> = rows.iter().filter(|x| x.setting == LITERAL.id).collect();
    let seeds = literal.iter().map(|x| x.outcome.seeds()).max().unwrap_or(0);
    r.para(format!(
        "Each claim of Table 9 and §4.8, measured on the rules as written (arm `literal`) over {seeds} paired \
         noise seeds. A comparison's number is its margin (positive in the paper's favour) against the rival \
         shown; a value's is ours against the paper's. **holds**: the 95 % interval clears the smallest \
         meaningful difference δ (for a value: lies within ±δ of the paper's number); **fails**: it lies \
         beyond δ the other way, or the winner does not track; **inconclusive**: it straddles δ. δ is 0.5 N for \
         forces, 2.5 points for overshoots, 0.5 for counts (docs/study.md)."
    ));
    let table = literal
        .iter()
        .map(|x| {
            let o = &x.outcome;
            let c = CLAIMS.iter().position(|c| c.id == x.claim).unwrap_or(0);
            vec![
                o.claim.statement.to_string(),
                o.claim.paper.map_or("—".into(), |p| with_unit(p, o.claim.unit)),
                ours_cell(o),
                format!("**{}**", verdict_word(o.verdict)),
                verdict_word(x.holm.map(|h| h.verdict)).to_string(),
                sensitivity.map_or("— (`--sensitivity`)".into(), |s| box_cell(s, c)),
            ]
        })
        .collect();
    r.table(
        "Results",
        [
            "claim",
            "paper",
            "ours (95 % interval)",
            "verdict",
            "Holm-adjusted",
            "fraction of the box where it holds (95 % Wilson)",
        ]
        .map(String::from)
        .to_vec(),
        table,
    );
    let named: Vec<String> = literal
        .iter()
        .filter(|x| !x.outcome.untracked.is_empty())
        .map(|x| format!("`{}`: {}", x.claim, x.outcome.untracked.join("; ")))
        .collect();
    if !named.is_empty() {
        r.para(format!("Not tracking (a fail, or a rival's lost pairing): {}.", named.join(" · ")));
    }
    let (changed, tested) = holm_changes(rows);
    let counts =
        |word: &str| literal.iter().filter(|x| verdict_word(x.outcome.verdict).starts_with(word)).count();
    r.para(format!(
        "At the literal values {} claims hold, {} fail ({} because the winner does not track) and {} are \
         inconclusive, of {}. Over all {} claim × arm cells, {tested} rest on replicated runs and were tested \
         together; Holm's step-down adjustment at a family-wise 5 % turns {changed} of their verdicts \
         inconclusive: that many could have come out by chance.",
        counts("holds"),
        counts("fails"),
        counts("fails (does"),
        counts("inconclusive"),
        literal.len(),
        rows.len()
    ));
}
