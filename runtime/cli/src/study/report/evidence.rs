//! The evidence files: `claims.csv` (every claim at every fairness arm, with its interval over
//! seeds, its margin, δ, and its raw and Holm-adjusted verdicts), the fairness arms' files, and
//! the sensitivity study's files (every point; Morris, Sobol' and box tables), with the reader of
//! `sensitivity.csv` that a merge of shards uses.

use serde::Serialize;

use crate::metrics::SegmentMetrics;
use crate::stats::{Failure, Verdict};
use crate::study::analysis::claims::{ClaimRow, CLAIMS};
use crate::study::analysis::fairness::Fairness;
use crate::study::analysis::sensitivity::{
    baseline_verdict, box_fraction, Design, Factor, Kind, PointResult, Sensitivity, Target,
};
use crate::study::analysis::Analyses;
use crate::study::experiments::polishing::PolishRow;
use crate::study::report::files::{parse_f64, MetricRow, OutDir};
use crate::study::setup::options::StudyError;
use crate::study::setup::provenance::Provenance;

/// A number for a CSV cell; empty when absent.
fn cell(x: Option<f64>) -> String {
    x.map_or_else(String::new, |v| v.to_string())
}

/// The columns of `claims.csv` before the provenance.
pub const CLAIMS_HEADER: &[&str] = &[
    "claim",
    "setting",
    "paper",
    "ours",
    "ci_low",
    "ci_high",
    "seeds",
    "margin",
    "delta",
    "verdict",
    "holm_level",
    "holm_low",
    "holm_high",
    "verdict_holm",
    "rival",
    "untracked",
    "statement",
];

/// The cells of one row of `claims.csv`.
pub fn claim_cells(r: &ClaimRow) -> Vec<String> {
    let o = &r.outcome;
    vec![
        r.claim.to_string(),
        r.setting.to_string(),
        cell(o.claim.paper),
        cell(o.ours.map(|e| e.value)),
        cell(o.ours.map(|e| e.interval.low)),
        cell(o.ours.map(|e| e.interval.high)),
        o.seeds().to_string(),
        cell(o.margin.map(|e| e.value)),
        o.claim.delta.to_string(),
        crate::study::analysis::claims::verdict_word(o.verdict).to_string(),
        cell(r.holm.filter(|h| h.tested).map(|h| h.level)),
        cell(r.holm.filter(|h| h.tested).map(|h| h.interval.low)),
        cell(r.holm.filter(|h| h.tested).map(|h| h.interval.high)),
        crate::study::analysis::claims::verdict_word(r.holm.map(|h| h.verdict)).to_string(),
        o.rival.clone().unwrap_or_default(),
        o.untracked.join("; "),
        o.claim.statement.to_string(),
    ]
}

/// Writes the evidence of a run: the fairness arms, `claims.csv` (every claim under every arm)
/// and, when it ran, the global sensitivity.
pub fn write_evidence(an: &Analyses, prov: &Provenance, dir: &mut OutDir) -> Result<(), StudyError> {
    write_fairness(&an.fairness, prov, dir)?;
    write_claims(&an.claim_rows, prov, dir)?;
    if let Some(sens) = &an.sensitivity {
        write_sensitivity(sens, prov, dir)?;
    }
    Ok(())
}

/// `claims.csv`: one row per claim and setting.
pub fn write_claims(rows: &[ClaimRow], prov: &Provenance, dir: &mut OutDir) -> Result<(), StudyError> {
    dir.csv("claims.csv", CLAIMS_HEADER, rows.iter().map(claim_cells).collect(), prov)?;
    #[derive(Serialize)]
    struct Seeds<'a> {
        claim: &'static str,
        setting: &'static str,
        per_seed: &'a [(u64, f64)],
        detail: &'a str,
    }
    let seeds: Vec<Seeds> = rows
        .iter()
        .map(|r| Seeds {
            claim: r.claim,
            setting: r.setting,
            per_seed: &r.outcome.per_seed,
            detail: &r.outcome.detail,
        })
        .collect();
    dir.json("claims.json", &crate::study::report::files::Recorded { provenance: prov, rows: &seeds })
}

/// `fairness.csv` (Table 9 under each arm: arm, controller, seed, metrics) and
/// `fairness_values.csv` (what each rule sets per stiffness).
pub fn write_fairness(f: &Fairness, prov: &Provenance, dir: &mut OutDir) -> Result<(), StudyError> {
    let rows: Vec<FairRow> = f
        .settings
        .iter()
        .flat_map(|s| s.polish.iter().map(move |p| FairRow { setting: s.arm.id, row: p }))
        .collect();
    dir.metrics_csv("fairness.csv", &rows, prov)?;
    let arms = f
        .settings
        .iter()
        .map(|s| {
            vec![
                s.arm.id.to_string(),
                s.arm.label.to_string(),
                s.arm.fixed_at.to_string(),
                s.refused.clone().unwrap_or_default(),
            ]
        })
        .collect();
    dir.csv("fairness_arms.csv", &["setting", "rule", "fixed_at", "refused"], arms, prov)?;
    let values = f
        .values
        .iter()
        .map(|v| {
            vec![
                v.arm.to_string(),
                v.scenario.clone(),
                v.k_e.to_string(),
                v.lambda_d3_init.to_string(),
                v.r_imd.to_string(),
                v.lambda_d_trans.to_string(),
                cell(v.aac_d3.map(|d| d.0)),
                cell(v.aac_d3.map(|d| d.1)),
            ]
        })
        .collect();
    dir.csv(
        "fairness_values.csv",
        &[
            "setting",
            "scenario",
            "k_e",
            "lambda_d3_init",
            "r_imd",
            "lambda_d_trans",
            "aac1_lambda_d3",
            "aac2_lambda_d3",
        ],
        values,
        prov,
    )
}

/// A polishing row of one fairness arm.
struct FairRow<'a> {
    setting: &'static str,
    row: &'a PolishRow,
}

impl MetricRow for FairRow<'_> {
    const KEYS: &'static [&'static str] = &["setting", "controller", "seed"];
    fn keys(&self) -> Vec<String> {
        vec![self.setting.to_string(), self.row.controller.clone(), self.row.seed.to_string()]
    }
    fn metrics(&self) -> &SegmentMetrics {
        &self.row.m
    }
}

/// `sensitivity.csv` (one row per point), `sensitivity_morris.csv`, `sensitivity_sobol.csv`,
/// `sensitivity_box.csv` and `sensitivity_summary.json`.
pub fn write_sensitivity(s: &Sensitivity, prov: &Provenance, dir: &mut OutDir) -> Result<(), StudyError> {
    dir.points_csv("sensitivity.csv", &s.factors, &s.points, prov)?;
    write_indices(s, prov, dir)?;
    write_sensitivity_summary(s, prov, dir)
}

fn write_indices(s: &Sensitivity, prov: &Provenance, dir: &mut OutDir) -> Result<(), StudyError> {
    let mut morris = Vec::new();
    for (claim, row) in CLAIMS.iter().zip(&s.morris) {
        let Ok(row) = row else { continue };
        for (f, m) in s.factors.iter().zip(row) {
            morris.push(vec![
                claim.id.to_string(),
                f.choice.name.clone(),
                m.mu.to_string(),
                m.mu_star.value.to_string(),
                m.mu_star.interval.low.to_string(),
                m.mu_star.interval.high.to_string(),
                m.sigma.to_string(),
            ]);
        }
    }
    if !s.morris.is_empty() {
        dir.csv(
            "sensitivity_morris.csv",
            &["claim", "factor", "mu", "mu_star", "mu_star_low", "mu_star_high", "sigma"],
            morris,
            prov,
        )?;
    }
    let mut sobol = Vec::new();
    for (claim, row) in CLAIMS.iter().zip(&s.sobol) {
        let Ok(row) = row else { continue };
        for (&i, x) in s.sobol_factors.iter().zip(row) {
            sobol.push(vec![
                claim.id.to_string(),
                s.factors[i].choice.name.clone(),
                x.first.value.to_string(),
                x.first.interval.low.to_string(),
                x.first.interval.high.to_string(),
                x.total.value.to_string(),
                x.total.interval.low.to_string(),
                x.total.interval.high.to_string(),
            ]);
        }
    }
    if !s.sobol.is_empty() {
        dir.csv(
            "sensitivity_sobol.csv",
            &["claim", "factor", "s1", "s1_low", "s1_high", "st", "st_low", "st_high"],
            sobol,
            prov,
        )?;
    }
    let boxes: Vec<Vec<String>> = (0..CLAIMS.len())
        .filter_map(|c| {
            let b = box_fraction(s, c)?;
            Some(vec![
                CLAIMS[c].id.to_string(),
                crate::study::analysis::claims::verdict_word(baseline_verdict(s, c)).to_string(),
                b.holds.to_string(),
                b.fails.to_string(),
                b.untracked.to_string(),
                b.inconclusive.to_string(),
                b.undecided.to_string(),
                cell(b.fraction.map(|e| e.value)),
                cell(b.fraction.map(|e| e.interval.low)),
                cell(b.fraction.map(|e| e.interval.high)),
            ])
        })
        .collect();
    if !boxes.is_empty() {
        dir.csv(
            "sensitivity_box.csv",
            &[
                "claim",
                "declared",
                "holds",
                "fails",
                "fails_not_tracking",
                "inconclusive",
                "undecided",
                "fraction",
                "wilson_low",
                "wilson_high",
            ],
            boxes,
            prov,
        )?;
    }
    Ok(())
}

impl OutDir<'_> {
    /// Writes sensitivity points as CSV: design, the factor moved, every factor's value, every
    /// claim's verdict (its label, empty when undecided), every claim's margin, the refusal;
    /// then the provenance.
    pub fn points_csv(
        &mut self,
        rel: &str,
        factors: &[Factor],
        points: &[PointResult],
        prov: &Provenance,
    ) -> Result<(), StudyError> {
        let mut header: Vec<String> = vec!["design".into(), "factor_moved".into()];
        header.extend(factors.iter().map(|f| f.choice.name.clone()));
        header.extend(CLAIMS.iter().map(|c| c.id.to_string()));
        header.extend(CLAIMS.iter().map(|c| format!("margin_{}", c.id)));
        header.push("refused".into());
        let header: Vec<&str> = header.iter().map(String::as_str).collect();
        let rows = points.iter().map(|p| point_cells(factors, p)).collect();
        self.csv(rel, &header, rows, prov)
    }
}

fn point_cells(factors: &[Factor], p: &PointResult) -> Vec<String> {
    let moved = match p.kind {
        Kind::OneAtATime(i) => factors[i].choice.name.clone(),
        _ => String::new(),
    };
    let mut row = vec![p.kind.name().to_string(), moved];
    row.extend(p.values.iter().map(f64::to_string));
    row.extend(
        (0..CLAIMS.len()).map(|c| p.verdicts.get(c).copied().flatten().map_or("", |v| v.label()).to_string()),
    );
    row.extend((0..CLAIMS.len()).map(|c| p.margins.get(c).map_or_else(String::new, f64::to_string)));
    row.push(p.refused.clone().unwrap_or_default());
    row
}

/// A verdict's label read back.
fn parse_verdict(label: &str) -> Result<Option<Verdict>, String> {
    Ok(Some(match label {
        "" => return Ok(None),
        "holds" => Verdict::Holds,
        "inconclusive" => Verdict::Inconclusive,
        "fails" => Verdict::Fails(Failure::BelowDelta),
        "fails (does not track)" => Verdict::NOT_TRACKING,
        other => return Err(format!("verdict `{other}`")),
    }))
}

/// Parses a row of [`OutDir::points_csv`] back (the provenance columns are ignored).
pub fn parse_point(factors: &[Factor], row: &[String]) -> Result<PointResult, String> {
    let (nf, nc) = (factors.len(), CLAIMS.len());
    if row.len() < 3 + nf + 2 * nc {
        return Err(format!(
            "a sensitivity row has {} cells, expected at least {}",
            row.len(),
            3 + nf + 2 * nc
        ));
    }
    let kind = match row[0].as_str() {
        "baseline" => Kind::Baseline,
        "morris" => Kind::Morris,
        "box" => Kind::Box,
        "sobol" => Kind::Sobol,
        "grid" => Kind::Grid,
        "one_at_a_time" => Kind::OneAtATime(
            factors
                .iter()
                .position(|f| f.choice.name == row[1])
                .ok_or_else(|| format!("unknown factor `{}`", row[1]))?,
        ),
        other => return Err(format!("unknown design `{other}`")),
    };
    let values = row[2..2 + nf].iter().map(|c| parse_f64(c)).collect::<Result<_, _>>()?;
    let refused = Some(row[2 + nf + 2 * nc].clone()).filter(|r| !r.is_empty());
    let (verdicts, margins) = if refused.is_some() {
        (Vec::new(), Vec::new())
    } else {
        (
            row[2 + nf..2 + nf + nc].iter().map(|c| parse_verdict(c)).collect::<Result<_, _>>()?,
            row[2 + nf + nc..2 + nf + 2 * nc].iter().map(|c| parse_f64(c)).collect::<Result<_, _>>()?,
        )
    };
    Ok(PointResult { kind, values, verdicts, margins, refused })
}

fn write_sensitivity_summary(s: &Sensitivity, prov: &Provenance, dir: &mut OutDir) -> Result<(), StudyError> {
    #[derive(Serialize)]
    struct FactorRow<'a> {
        name: &'a str,
        target: Target,
        block: &'a str,
        value: f64,
        lo: f64,
        hi: f64,
        log: bool,
        unit: &'a str,
        capped_by: Option<&'a str>,
        reason: &'a str,
    }
    #[derive(Serialize)]
    struct Summary<'a> {
        provenance: &'a Provenance,
        design: Design,
        factors: Vec<FactorRow<'a>>,
        sobol_factors: Vec<&'a str>,
        grid: Option<(&'a str, &'a str)>,
        replaced: &'a [usize],
    }
    let factors = s
        .factors
        .iter()
        .map(|f| FactorRow {
            name: &f.choice.name,
            target: f.target,
            block: &f.choice.block,
            value: f.choice.value,
            lo: f.choice.lo,
            hi: f.choice.hi,
            log: f.choice.log,
            unit: &f.choice.unit,
            capped_by: f.capped_by.map(|j| s.factors[j].choice.name.as_str()),
            reason: &f.choice.reason,
        })
        .collect();
    let name = |i: usize| s.factors[i].choice.name.as_str();
    dir.json(
        "sensitivity_summary.json",
        &Summary {
            provenance: prov,
            design: s.design,
            factors,
            sobol_factors: s.sobol_factors.iter().map(|&i| name(i)).collect(),
            grid: s.grid.map(|(a, b)| (name(a), name(b))),
            replaced: &s.replaced,
        },
    )
}
