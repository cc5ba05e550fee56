//! The report's "Mechanisms" section and the rows of its CSV files: the scenarios, the
//! mechanism activity table, how each ablation differs from `faac`, the universe coverage
//! table and its warnings (`experiments::mechanisms`, `analysis::mechanisms`).

use crate::report::Report;
use crate::stats::Estimate;
use crate::study::analysis::mechanisms::{
    ActivitySummary, Mechanisms, EDGE_WARN, RANGE_WARN, SUMMARY_COLUMNS,
};
use crate::study::experiments::mechanisms::{share_of, ActivityRow, CoverageRow, MechRuns};

fn pct(v: f64) -> String {
    format!("{:.1}", 100.0 * v)
}

fn strings(xs: &[&str]) -> Vec<String> {
    xs.iter().map(|s| (*s).to_string()).collect()
}

/// Header of the per-run activity CSV.
pub const ACTIVITY_HEADER: &[&str] = &[
    "scenario",
    "variant",
    "seed",
    "in contact %",
    "MAFM ≠ 0 %",
    "DMRFM ≠ 0 %",
    "RQ-SFM ≠ 0 %",
    "RQ-SFM > 0 %",
    "adaptive % (all)",
    "gate closed % (adaptive)",
    "η_T < 1 % (adaptive)",
    "recovery % (in contact)",
    "recovery % (all)",
    "λ_s range (kg)",
    "max force (N)",
    "ss STD (N)",
    "contact losses",
];

/// One activity row's cells; shares of in-contact samples unless marked "all".
pub fn activity_cells(r: &ActivityRow) -> Vec<String> {
    let a = &r.activity;
    vec![
        r.scenario.clone(),
        r.controller.clone(),
        r.seed.to_string(),
        pct(share_of(a.in_contact, a.samples)),
        pct(a.mafm),
        pct(a.dmrfm),
        pct(a.rqsfm),
        pct(a.rqsfm_up),
        pct(share_of(a.adaptive, a.samples)),
        pct(a.gate_closed),
        pct(a.eta_below_one),
        pct(a.recovery_in_contact),
        pct(a.recovery),
        format!("{:.3}–{:.3}", a.lambda_s.0, a.lambda_s.1),
        if r.m.diverged { "diverged".into() } else { format!("{:.2}", r.m.max_force) },
        format!("{:.3}", r.m.ss_std),
        r.m.contact_losses.to_string(),
    ]
}

/// An estimate over the seeds as `mean [low, high]` (`scale` times, `d` decimals; the mean
/// alone when every seed agrees), "—" when no seed gave a finite value.
pub fn seeds_cell(e: Option<&Estimate>, scale: f64, d: usize) -> String {
    e.map_or("—".into(), |e| {
        let (v, lo, hi) = (scale * e.value, scale * e.interval.low, scale * e.interval.high);
        if e.interval.width() > 0.0 {
            format!("{v:.d$} [{lo:.d$}, {hi:.d$}]")
        } else {
            format!("{v:.d$}")
        }
    })
}

/// Header of the activity table over the seeds (report and CSV).
pub fn summary_header() -> Vec<String> {
    let mut h: Vec<String> = ["scenario", "variant", "seeds"].iter().map(|s| (*s).to_string()).collect();
    h.extend(SUMMARY_COLUMNS.iter().map(|(n, _, _)| (*n).to_string()));
    h.push("λ_s range (kg)".into());
    h
}

/// One summary's cells: each column's mean over the seeds [95 % interval].
pub fn summary_cells(s: &ActivitySummary) -> Vec<String> {
    let mut v = vec![s.scenario.clone(), s.controller.clone(), s.seeds.to_string()];
    for ((_, share, _), e) in SUMMARY_COLUMNS.iter().zip(&s.values) {
        v.push(if *share { seeds_cell(e.as_ref(), 100.0, 1) } else { seeds_cell(e.as_ref(), 1.0, 3) });
    }
    v.push(format!("{:.3}–{:.3}", s.lambda_s.0, s.lambda_s.1));
    if s.diverged > 0 {
        v[1] = format!("{} (diverged at {} of {} seeds)", s.controller, s.diverged, s.seeds);
    }
    v
}

/// Header of the coverage table (report and CSV).
pub const COVERAGE_HEADER: &[&str] = &[
    "scenario",
    "input",
    "universe",
    "samples",
    "below lo %",
    "above hi %",
    "observed min",
    "observed max",
    "range / universe %",
];

/// One coverage row's cells.
pub fn coverage_cells(r: &CoverageRow) -> Vec<String> {
    vec![
        r.scenario.clone(),
        r.input.clone(),
        format!("[{}, {}]", r.lo, r.hi),
        r.c.samples.to_string(),
        pct(r.c.below),
        pct(r.c.above),
        format!("{:.4e}", r.c.min),
        format!("{:.4e}", r.c.max),
        format!("{:.4}", 100.0 * r.c.range_share),
    ]
}

/// The "Mechanisms" section: the runs `m` and what they say together, `found`.
pub fn mechanisms_section(r: &mut Report, m: &MechRuns, found: &Mechanisms) {
    r.heading(2, "Mechanisms");
    r.para(
        "Scenarios chosen to exercise every mechanism (values and sources in docs/study.md), run for `faac` and \
         its ablations. Shares are of the samples in contact (‖F'_ext,3‖ > F_contact) unless marked \"all\" \
         or \"adaptive\" (the samples with a force command or recovery running, in contact or not, where the \
         tank gates act); a map's output counts as non-zero above 10⁻¹² of its output universe's width; a gate \
         is closed when β'_r, β'_f (Eq. 46, as integrated) or β_m (Eq. 45) is below 1. Force metrics are over \
         the whole run, from the re-application of F_d in `release`, and from the end of the dwell in \
         `table9_nominal`.",
    );
    let rows = m.scenarios.iter().map(|(n, d)| vec![format!("`{n}`"), d.clone()]).collect();
    r.table("Mechanisms scenarios", strings(&["scenario", "what"]), rows);
    let seeds = &m.seeds;
    r.para(format!(
        "Every scenario runs on the study's {} paired noise seeds ({}–{}; every variant at a seed sees the same \
         noise sequence). The activity table gives each quantity's mean over the seeds with its 95 % Student-t \
         interval in brackets (the mean alone where every seed agrees); `mechanisms_activity.csv` holds every \
         run, `mechanisms_activity_summary.csv` this table.",
        seeds.len(),
        seeds.first().copied().unwrap_or(0),
        seeds.last().copied().unwrap_or(0)
    ));
    let rows = found.summary.iter().map(summary_cells).collect();
    r.table(
        "Mechanism activity per variant and scenario, mean over the seeds [95 % interval] (this project, simulation)",
        summary_header(),
        rows,
    );
    // A metric that is not defined in a run (NaN: a settling time never reached).
    let reached = |v: f64| if v.is_nan() { "— (never reached)".to_string() } else { format!("{v:.4}") };
    r.heading(3, "Does each ablation differ from faac?");
    for d in &found.diffs {
        r.para(match (&d.largest, &d.why_not) {
            (Some((sc, metric, a, b)), _) => format!(
                "`{}` differs from `faac` in {} of {} scenarios (at some seed, paired); largest in `{sc}`: {metric} {} (faac) vs {}.",
                d.controller,
                d.scenarios_differing,
                m.scenarios.len(),
                reached(*a),
                reached(*b)
            ),
            (None, why) => format!(
                "`{}` does NOT differ from `faac` in any scenario's metrics at any seed: {}.",
                d.controller,
                why.as_deref().unwrap_or("no reason computed")
            ),
        });
    }
    r.heading(3, "Universe coverage of the map inputs (faac)");
    let rows = m.coverage.iter().map(coverage_cells).collect();
    r.table(
        "Map inputs against their universes, samples in which the maps ran",
        strings(COVERAGE_HEADER),
        rows,
    );
    if found.warnings.is_empty() {
        r.para("No coverage warnings.");
    } else {
        r.para(format!(
            "**Coverage warnings** (more than {:.0} % of samples at an edge, or an observed range under {:.0} % of the universe):",
            100.0 * EDGE_WARN,
            100.0 * RANGE_WARN
        ));
        r.list(found.warnings.iter().cloned());
    }
    r.figure(
        "Map inputs over their universes, pooled over the scenarios (faac).",
        "plots/mechanisms_coverage",
    );
}
