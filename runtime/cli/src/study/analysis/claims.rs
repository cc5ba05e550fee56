//! The paper's claims as tests on measured results, over seeds: every number of Table 9
//! (polishing pass, §5) and every ranking drawn from it, and the per-case statements of §4.8
//! (Figs. 4–6). The one place a claim and its verdict are defined: the report's first screen,
//! `claims.csv`, the fairness arms and the sensitivity study all evaluate them here
//! (docs/study.md, "The claims", which also fixes every δ and its reason).
//!
//! Two kinds of claim:
//! - a **value**: one number (a Table 9 cell, or a count the paper says is 0). Per seed, ours;
//!   the judged difference is `d = ours − paper`; it holds when d's 95 % interval lies inside
//!   (−δ, δ), fails when it lies wholly outside [−δ, δ], is inconclusive otherwise;
//! - a **comparison**: a subject better than each rival on one quantity. Per seed and rival, the
//!   paired margin (the rival's value minus the subject's when lower is better); each pairing is
//!   judged by [`stats::verdict::verdict`] against δ; the claim takes the worst pairing
//!   (fails < inconclusive < holds) and shows that pairing's numbers. A rival that does not
//!   reach contact or diverges at some seed loses its pairing; a subject that does not track
//!   fails the claim ([`Verdict::NOT_TRACKING`]).

use serde::Serialize;

use crate::stats::interval::{mean_t, Summary};
use crate::stats::multiple::{p_two_sided, step_down_alphas};
use crate::stats::verdict::{verdict as against_delta, Failure};
use crate::stats::{Estimate, Interval, Verdict, LEVEL};
use crate::study::experiments::figs::FigRow;
use crate::study::experiments::polishing::PolishRow;
use crate::study::setup::scenarios::controller_label;

/// δ of a force quantity (N): 2.5 % of F_d = 20 N, above the sensor's 0.4 N noise-free
/// resolution (docs/study.md).
pub const DELTA_FORCE: f64 = 0.5;
/// δ of an overshoot (percentage points of F_d): the same 2.5 % of F_d.
pub const DELTA_OVERSHOOT: f64 = 2.5;
/// δ of a count (contact losses, diverged runs): half an event per run.
pub const DELTA_COUNT: f64 = 0.5;
/// The tracking tolerance: the mean steady-state error within this fraction of F_d.
pub const TRACKING_TOLERANCE: f64 = 0.05;

/// A Table 9 quantity of the polishing pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Metric {
    /// Minimum force after first contact (N); higher is better.
    Min,
    /// Maximum force after first contact (N); lower is better.
    Max,
    /// Force STD after first contact (N); lower is better.
    Std,
    /// Contact losses ("# of jumping"); lower is better.
    Jumps,
}

impl Metric {
    fn of(self, p: &PolishRow) -> f64 {
        match self {
            Metric::Min => p.m.min_force,
            Metric::Max => p.m.max_force,
            Metric::Std => p.m.force_std,
            Metric::Jumps => f64::from(p.m.contact_losses),
        }
    }

    fn higher_is_better(self) -> bool {
        self == Metric::Min
    }
}

/// A Figs. 4–6 quantity: the worst (largest) over the case's stiffnesses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum CaseMetric {
    /// Overshoot (% of F_d), over both segments.
    Overshoot,
    /// Steady-state force STD (N) after the change of F_d (segment 2).
    SteadyStd,
}

/// How a claim is measured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Test {
    /// A Table 9 value of one controller.
    Table9(Metric, &'static str),
    /// The subject better on `metric` in the polishing pass than each rival.
    Polish { metric: Metric, subject: &'static str, rivals: &'static [&'static str], worse: bool },
    /// The subject better on `metric` in sensing case `case` than each rival (lower is better).
    Case { case: &'static str, metric: CaseMetric, subject: &'static str, rivals: &'static [&'static str] },
    /// The number of diverged runs of `controllers` in sensing case `case` (a value).
    Diverged { case: &'static str, controllers: &'static [&'static str] },
}

/// One claim of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Claim {
    /// Short identifier (column names, file names).
    pub id: &'static str,
    /// The claim as the paper makes it, and where.
    pub statement: &'static str,
    /// How it is measured.
    pub test: Test,
    /// The paper's number: a value, or the margin its Table 9 shows; `None` where §4.8 gives none.
    pub paper: Option<f64>,
    /// The smallest meaningful difference δ.
    pub delta: f64,
    /// The unit of the measured quantity, as printed.
    pub unit: &'static str,
}

impl Claim {
    /// Whether the claim is a value (judged by equivalence with the paper's number).
    pub fn is_value(&self) -> bool {
        matches!(self.test, Test::Table9(..) | Test::Diverged { .. })
    }
}

const AACS: &[&str] = &["aac1", "aac2"];
const NOT_FAAC: &[&str] = &["aac1", "aac2", "faac_m"];
const NOT_AAC2: &[&str] = &["aac1", "faac_m", "faac"];

const fn t9(id: &'static str, statement: &'static str, m: Metric, c: &'static str, paper: f64) -> Claim {
    let (delta, unit) = if matches!(m, Metric::Jumps) { (DELTA_COUNT, "") } else { (DELTA_FORCE, "N") };
    Claim { id, statement, test: Test::Table9(m, c), paper: Some(paper), delta, unit }
}

const fn polish(
    id: &'static str,
    statement: &'static str,
    metric: Metric,
    subject: &'static str,
    rivals: &'static [&'static str],
    paper: f64,
) -> Claim {
    let (delta, unit) = if matches!(metric, Metric::Jumps) { (DELTA_COUNT, "") } else { (DELTA_FORCE, "N") };
    Claim {
        id,
        statement,
        test: Test::Polish { metric, subject, rivals, worse: false },
        paper: Some(paper),
        delta,
        unit,
    }
}

const fn case(
    id: &'static str,
    statement: &'static str,
    case: &'static str,
    metric: CaseMetric,
    subject: &'static str,
    rival: &'static [&'static str],
) -> Claim {
    let (delta, unit) =
        if matches!(metric, CaseMetric::Overshoot) { (DELTA_OVERSHOOT, "pp") } else { (DELTA_FORCE, "N") };
    Claim {
        id,
        statement,
        test: Test::Case { case, metric, subject, rivals: rival },
        paper: None,
        delta,
        unit,
    }
}

/// Every claim, in report order: Table 9's comparisons, §4.8's, then the values.
pub const CLAIMS: [Claim; 31] = [
    polish("t9_std", "Table 9: FAAC has the smallest force STD", Metric::Std, "faac", NOT_FAAC, 3.37 - 2.76),
    polish(
        "t9_min",
        "Table 9: FAAC has the highest minimum force",
        Metric::Min,
        "faac",
        NOT_FAAC,
        13.5 - 7.5,
    ),
    polish(
        "t9_max",
        "Table 9: FAAC has the lowest maximum force",
        Metric::Max,
        "faac",
        NOT_FAAC,
        32.7 - 31.7,
    ),
    polish(
        "t9_aac_jumps",
        "Table 9: both AAC settings lose contact more often than FAAC",
        Metric::Jumps,
        "faac",
        AACS,
        1.0,
    ),
    polish("t9_faacm_jumps", "§5.2: FAAC-M eliminates the AACs' jumping", Metric::Jumps, "faac_m", AACS, 1.0),
    polish(
        "t9_faacm_std",
        "§5.2: FAAC-M's force STD is below both AACs'",
        Metric::Std,
        "faac_m",
        AACS,
        4.08 - 3.37,
    ),
    Claim {
        test: Test::Polish { metric: Metric::Std, subject: "aac2", rivals: NOT_AAC2, worse: true },
        ..polish(
            "t9_aac2_std",
            "§5.2: AAC 2 has the largest force variation",
            Metric::Std,
            "aac2",
            NOT_AAC2,
            11.28 - 4.08,
        )
    },
    Claim {
        test: Test::Polish { metric: Metric::Max, subject: "aac2", rivals: NOT_AAC2, worse: true },
        ..polish(
            "t9_aac2_max",
            "§5.2: AAC 2 has the largest maximum force",
            Metric::Max,
            "aac2",
            NOT_AAC2,
            59.8 - 38.5,
        )
    },
    case(
        "a_overshoot",
        "§4.8 Case A: AAC overshoots more than FAAC",
        "A",
        CaseMetric::Overshoot,
        "faac",
        &["aac1"],
    ),
    case(
        "a_faacm",
        "§4.8 Case A: FAAC-M's transient is better balanced than AAC's",
        "A",
        CaseMetric::Overshoot,
        "faac_m",
        &["aac1"],
    ),
    case(
        "b_noise",
        "§4.8 Case B: AAC is more sensitive to noise than FAAC",
        "B",
        CaseMetric::SteadyStd,
        "faac",
        &["aac1"],
    ),
    case(
        "b_noise_m",
        "§4.8 Case B: AAC is more sensitive to noise than FAAC-M",
        "B",
        CaseMetric::SteadyStd,
        "faac_m",
        &["aac1"],
    ),
    Claim {
        id: "b_bounded",
        statement: "§4.8 Case B: FAAC-M and FAAC maintain bounded responses (diverged runs)",
        test: Test::Diverged { case: "B", controllers: &["faac_m", "faac"] },
        paper: Some(0.0),
        delta: DELTA_COUNT,
        unit: "",
    },
    case(
        "c_faac_m",
        "§4.8 Case C: FAAC-M overshoots or goes unstable where FAAC does not",
        "C",
        CaseMetric::Overshoot,
        "faac",
        &["faac_m"],
    ),
    case(
        "c_aac",
        "§4.8 Case C: the baselines (AAC) overshoot more than FAAC",
        "C",
        CaseMetric::Overshoot,
        "faac",
        &["aac1"],
    ),
    t9("t9_min_aac1", "Table 9: AAC 1's minimum force", Metric::Min, "aac1", 0.7),
    t9("t9_min_aac2", "Table 9: AAC 2's minimum force", Metric::Min, "aac2", 0.7),
    t9("t9_min_faac_m", "Table 9: FAAC-M's minimum force", Metric::Min, "faac_m", 7.5),
    t9("t9_min_faac", "Table 9: FAAC's minimum force", Metric::Min, "faac", 13.5),
    t9("t9_max_aac1", "Table 9: AAC 1's maximum force", Metric::Max, "aac1", 32.7),
    t9("t9_max_aac2", "Table 9: AAC 2's maximum force", Metric::Max, "aac2", 59.8),
    t9("t9_max_faac_m", "Table 9: FAAC-M's maximum force", Metric::Max, "faac_m", 38.5),
    t9("t9_max_faac", "Table 9: FAAC's maximum force", Metric::Max, "faac", 31.7),
    t9("t9_std_aac1", "Table 9: AAC 1's force STD", Metric::Std, "aac1", 4.08),
    t9("t9_std_aac2", "Table 9: AAC 2's force STD", Metric::Std, "aac2", 11.28),
    t9("t9_std_faac_m", "Table 9: FAAC-M's force STD", Metric::Std, "faac_m", 3.37),
    t9("t9_std_faac", "Table 9: FAAC's force STD", Metric::Std, "faac", 2.76),
    t9("t9_jumps_aac1", "Table 9: AAC 1 loses contact twice", Metric::Jumps, "aac1", 2.0),
    t9("t9_jumps_aac2", "Table 9: AAC 2 loses contact once", Metric::Jumps, "aac2", 1.0),
    t9("t9_jumps_faac_m", "Table 9: FAAC-M never loses contact", Metric::Jumps, "faac_m", 0.0),
    t9("t9_jumps_faac", "Table 9: FAAC never loses contact", Metric::Jumps, "faac", 0.0),
];

/// The claim with identifier `id`.
pub fn claim(id: &str) -> Option<&'static Claim> {
    CLAIMS.iter().find(|c| c.id == id)
}

/// A claim's verdict on one set of results, with the numbers it rests on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    /// The claim.
    pub claim: Claim,
    /// Our mean of the quantity the paper states (a value, or the margin), with its 95 % interval;
    /// `None` when the results lack what the claim needs or nothing finite was measured.
    pub ours: Option<Estimate>,
    /// The judged difference per seed, as (seed, value): `ours − paper` for a value, the deciding
    /// pairing's margin for a comparison.
    pub per_seed: Vec<(u64, f64)>,
    /// The judged difference's mean with its 95 % interval.
    pub margin: Option<Estimate>,
    /// The smallest of the comparison's mean margins over its rivals (the runner-up's), for the
    /// sensitivity indices; the value claim's mean difference.
    pub index_margin: f64,
    /// The verdict; `None` when the results lack what the claim needs (a controller or a case
    /// not run).
    pub verdict: Option<Verdict>,
    /// The rival of the deciding pairing (comparisons).
    pub rival: Option<String>,
    /// Who does not track, and where: the subject (a forced fail) or rivals (lost pairings).
    pub untracked: Vec<String>,
    /// The measured values the verdict rests on, as a sentence.
    pub detail: String,
}

impl Outcome {
    fn undecided(claim: &Claim, detail: String) -> Outcome {
        Outcome {
            claim: *claim,
            ours: None,
            per_seed: Vec::new(),
            margin: None,
            index_margin: f64::NAN,
            verdict: None,
            rival: None,
            untracked: Vec::new(),
            detail,
        }
    }

    /// The number of seeds the verdict rests on.
    pub fn seeds(&self) -> usize {
        self.per_seed.len()
    }
}

/// The verdict's word: `holds`, `fails`, `fails (does not track)`, `inconclusive`, `undecided`.
pub fn verdict_word(v: Option<Verdict>) -> &'static str {
    v.as_ref().map_or("undecided", Verdict::label)
}

/// The mean of per-seed values with its 95 % Student-t interval; a single value (the noise-free
/// Case A) is its own zero-width interval.
pub fn estimate(xs: &[f64]) -> Option<Estimate> {
    match xs {
        [] => None,
        [x] => Some(Estimate { value: *x, interval: Interval { low: *x, high: *x } }),
        _ => mean_t(xs, LEVEL).ok(),
    }
}

/// A value claim's verdict: `d`'s interval inside (−δ, δ) holds, wholly outside [−δ, δ] fails,
/// else inconclusive.
pub fn equivalence(d: Interval, delta: f64) -> Verdict {
    if d.low > -delta && d.high < delta {
        Verdict::Holds
    } else if d.low > delta || d.high < -delta {
        Verdict::Fails(Failure::BelowDelta)
    } else {
        Verdict::Inconclusive
    }
}

/// The verdict of a claim's judged difference with interval `iv`.
pub fn judge(claim: &Claim, iv: Interval) -> Verdict {
    if claim.is_value() {
        equivalence(iv, claim.delta)
    } else {
        against_delta(iv, claim.delta)
    }
}

/// Every claim's outcome on the Figs. 4–6 rows `figs` and the polishing rows `polish` (all seeds).
pub fn evaluate(figs: &[FigRow], polish: &[PolishRow]) -> Vec<Outcome> {
    CLAIMS
        .iter()
        .map(|c| match c.test {
            Test::Table9(metric, who) => table9_value(c, polish, metric, who),
            Test::Polish { metric, subject, rivals, worse } => {
                let side = Side { higher: metric.higher_is_better() != worse };
                let values = |name: &str| polish_values(polish, name, metric);
                let tracks = if worse { Ok(()) } else { polish_tracks(polish, subject) };
                compare(c, subject, rivals, side, tracks, values)
            }
            Test::Case { case, metric, subject, rivals } => {
                let values = |name: &str| case_values(figs, case, name, metric);
                compare(c, subject, rivals, Side { higher: false }, case_tracks(figs, case, subject), values)
            }
            Test::Diverged { case, controllers } => diverged_value(c, figs, case, controllers),
        })
        .collect()
}

/// Per seed, `(seed, value)`, in seed order; `Err` with the reason when the controller did not
/// run or, at some seed, did not reach contact or diverged (it cannot be compared).
type PerSeed = Result<Vec<(u64, f64)>, String>;

fn polish_values(polish: &[PolishRow], name: &str, metric: Metric) -> PerSeed {
    let rows: Vec<&PolishRow> = polish.iter().filter(|p| p.controller == name).collect();
    if rows.is_empty() {
        return Err(format!("{} did not run", controller_label(name)));
    }
    if let Some(p) = rows.iter().find(|p| p.m.diverged || p.m.first_contact.is_none()) {
        let what = if p.m.diverged { "diverges" } else { "never reaches contact" };
        return Err(format!("{} {what} at seed {}", controller_label(name), p.seed));
    }
    Ok(rows.iter().map(|p| (p.seed, metric.of(p))).collect())
}

/// `Ok` when `name` tracks over the polishing pass: contact and no divergence at every seed, and
/// the mean steady-state error over the seeds within the tolerance of F_d.
fn polish_tracks(polish: &[PolishRow], name: &str) -> Result<(), String> {
    polish_values(polish, name, Metric::Jumps)?;
    let rows: Vec<&PolishRow> = polish.iter().filter(|p| p.controller == name).collect();
    let errors: Vec<f64> = rows.iter().map(|p| p.m.ss_mean_error).collect();
    steady_ok(name, "the polishing pass", &errors, rows[0].f_d)
}

/// `Ok` when the mean of `errors` lies within the tolerance of `f_d`.
fn steady_ok(name: &str, where_: &str, errors: &[f64], f_d: f64) -> Result<(), String> {
    #[allow(clippy::cast_precision_loss, reason = "a few seeds")]
    let mean = errors.iter().sum::<f64>() / errors.len().max(1) as f64;
    if mean.is_finite() && mean.abs() <= TRACKING_TOLERANCE * f_d {
        Ok(())
    } else {
        Err(format!(
            "{} does not track in {where_}: mean steady error {mean:+.2} N against ±{:.2} N",
            controller_label(name),
            TRACKING_TOLERANCE * f_d
        ))
    }
}

/// The rows of `case` and `name`.
fn case_rows<'a>(figs: &'a [FigRow], case: &str, name: &str) -> Vec<&'a FigRow> {
    figs.iter().filter(|f| f.case == case && f.controller == name).collect()
}

/// The seeds of a case's rows, in order.
fn seeds_of(rows: &[&FigRow]) -> Vec<u64> {
    let mut seeds: Vec<u64> = rows.iter().map(|f| f.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    seeds
}

fn case_values(figs: &[FigRow], case: &str, name: &str, metric: CaseMetric) -> PerSeed {
    let rows = case_rows(figs, case, name);
    if rows.is_empty() {
        return Err(format!("{} did not run in Case {case}", controller_label(name)));
    }
    if let Some(f) = rows.iter().find(|f| f.m.diverged || f.m.first_contact.is_none()) {
        let what = if f.m.diverged { "diverges" } else { "never reaches contact" };
        return Err(format!(
            "{} {what} in Case {case} at k_e = {:.0e} N/m, seed {}",
            controller_label(name),
            f.k_e,
            f.seed
        ));
    }
    let worst = |seed: u64| {
        rows.iter()
            .filter(|f| f.seed == seed)
            .filter(|f| metric == CaseMetric::Overshoot || f.segment == 2)
            .map(|f| if metric == CaseMetric::Overshoot { f.m.overshoot_pct } else { f.m.ss_std })
            .fold(f64::NAN, f64::max)
    };
    Ok(seeds_of(&rows).into_iter().map(|s| (s, worst(s))).collect())
}

/// `Ok` when `name` tracks in `case`: contact and no divergence in every run, and in every
/// stiffness and segment the mean steady-state error over the seeds within the tolerance.
fn case_tracks(figs: &[FigRow], case: &str, name: &str) -> Result<(), String> {
    case_values(figs, case, name, CaseMetric::Overshoot)?;
    let rows = case_rows(figs, case, name);
    let mut cells: Vec<(u64, u8, f64)> = Vec::new();
    for f in &rows {
        if !cells.iter().any(|&(k, s, _)| k == f.k_e.to_bits() && s == f.segment) {
            cells.push((f.k_e.to_bits(), f.segment, f.f_d));
        }
    }
    for (k, seg, f_d) in cells {
        let errors: Vec<f64> = rows
            .iter()
            .filter(|f| f.k_e.to_bits() == k && f.segment == seg)
            .map(|f| f.m.ss_mean_error)
            .collect();
        let where_ = format!("Case {case} at k_e = {:.0e} N/m, F_d = {f_d} N", f64::from_bits(k));
        steady_ok(name, &where_, &errors, f_d)?;
    }
    Ok(())
}

/// Which way a comparison's margin points.
#[derive(Clone, Copy)]
struct Side {
    /// The subject's value is better when higher.
    higher: bool,
}

/// One pairing of a comparison: the rival, the paired margins and their verdict.
struct Pairing {
    rival: String,
    margins: Vec<(u64, f64)>,
    estimate: Estimate,
    verdict: Verdict,
}

/// The paired margins of the subject against one rival, per seed.
fn pair_margins(subject: &[(u64, f64)], rival: &[(u64, f64)], side: Side) -> Vec<(u64, f64)> {
    subject
        .iter()
        .filter_map(|&(s, x)| {
            let y = rival.iter().find(|(r, _)| *r == s)?.1;
            Some((s, if side.higher { x - y } else { y - x }))
        })
        .collect()
}

/// Rank of a verdict for "the worst pairing": fails, then inconclusive, then holds.
fn rank(v: Verdict) -> u8 {
    match v {
        Verdict::Fails(_) => 0,
        Verdict::Inconclusive => 1,
        Verdict::Holds => 2,
    }
}

/// A comparison of `subject` against each of `rivals`, on per-seed `values`.
fn compare(
    claim: &Claim,
    subject: &str,
    rivals: &[&str],
    side: Side,
    tracks: Result<(), String>,
    values: impl Fn(&str) -> PerSeed,
) -> Outcome {
    let mine = match values(subject) {
        Ok(v) => v,
        Err(why) if why.ends_with("did not run") || why.contains("did not run in") => {
            return Outcome::undecided(claim, why)
        }
        Err(why) => {
            let mut o = Outcome::undecided(claim, why.clone());
            o.verdict = Some(Verdict::NOT_TRACKING);
            o.untracked.push(why);
            return o;
        }
    };
    let mut untracked = Vec::new();
    let mut pairings = Vec::new();
    for r in rivals {
        match values(r) {
            Ok(theirs) => {
                let margins = pair_margins(&mine, &theirs, side);
                let xs: Vec<f64> = margins.iter().map(|m| m.1).collect();
                if let Some(estimate) = estimate(&xs) {
                    let verdict = against_delta(estimate.interval, claim.delta);
                    pairings.push(Pairing { rival: (*r).to_string(), margins, estimate, verdict });
                }
            }
            Err(why) if why.contains("did not run") => return Outcome::undecided(claim, why),
            Err(why) => untracked.push(why),
        }
    }
    let index_margin = pairings.iter().map(|p| p.estimate.value).fold(f64::NAN, f64::min);
    let deciding = pairings.iter().min_by(|a, b| {
        rank(a.verdict).cmp(&rank(b.verdict)).then(a.estimate.value.total_cmp(&b.estimate.value))
    });
    let detail = comparison_detail(subject, &pairings, &untracked);
    let (verdict, rival, margin, per_seed) = match deciding {
        Some(p) => (p.verdict, Some(p.rival.clone()), Some(p.estimate), p.margins.clone()),
        // Every rival lost its pairing: the subject wins if it tracks.
        None => (Verdict::Holds, None, None, Vec::new()),
    };
    let verdict = match &tracks {
        Ok(()) => verdict,
        Err(why) => {
            untracked.insert(0, why.clone());
            Verdict::NOT_TRACKING
        }
    };
    Outcome {
        claim: *claim,
        ours: margin,
        per_seed,
        margin,
        index_margin,
        verdict: Some(verdict),
        rival,
        untracked,
        detail,
    }
}

fn comparison_detail(subject: &str, pairings: &[Pairing], untracked: &[String]) -> String {
    let mut parts: Vec<String> = pairings
        .iter()
        .map(|p| {
            format!(
                "{} vs {}: {:.2} [{:.2}, {:.2}] ({})",
                controller_label(subject),
                controller_label(&p.rival),
                p.estimate.value,
                p.estimate.interval.low,
                p.estimate.interval.high,
                p.verdict.label()
            )
        })
        .collect();
    parts.extend(untracked.iter().map(|w| format!("{w}: loses its pairing")));
    parts.join("; ")
}

/// A value claim from per-seed values.
fn value_outcome(claim: &Claim, values: Vec<(u64, f64)>, detail: String) -> Outcome {
    let paper = claim.paper.unwrap_or(0.0);
    let xs: Vec<f64> = values.iter().map(|v| v.1).collect();
    let ours = estimate(&xs);
    let per_seed: Vec<(u64, f64)> = values.iter().map(|&(s, x)| (s, x - paper)).collect();
    let ds: Vec<f64> = per_seed.iter().map(|v| v.1).collect();
    let margin = estimate(&ds);
    let verdict = margin.map(|m| equivalence(m.interval, claim.delta));
    Outcome {
        claim: *claim,
        ours,
        index_margin: margin.map_or(f64::NAN, |m| m.value),
        per_seed,
        margin,
        verdict,
        rival: None,
        untracked: Vec::new(),
        detail,
    }
}

fn table9_value(claim: &Claim, polish: &[PolishRow], metric: Metric, who: &str) -> Outcome {
    match polish_values(polish, who, metric) {
        Ok(values) => {
            let detail = format!("{} over {} seeds", controller_label(who), values.len());
            value_outcome(claim, values, detail)
        }
        Err(why) if why.contains("did not run") => Outcome::undecided(claim, why),
        Err(why) => {
            let mut o = Outcome::undecided(claim, why.clone());
            o.verdict = Some(Verdict::NOT_TRACKING);
            o.untracked.push(why);
            o
        }
    }
}

fn diverged_value(claim: &Claim, figs: &[FigRow], case: &str, controllers: &[&str]) -> Outcome {
    let rows: Vec<&FigRow> =
        figs.iter().filter(|f| f.case == case && controllers.contains(&f.controller.as_str())).collect();
    if rows.is_empty() {
        return Outcome::undecided(claim, format!("Case {case} not run"));
    }
    #[allow(clippy::cast_precision_loss, reason = "a few runs")]
    let count = |seed: u64| {
        // One run gives two segments: count a run once, by its stiffness.
        let mut runs: Vec<(String, u64)> = rows
            .iter()
            .filter(|f| f.seed == seed && f.m.diverged)
            .map(|f| (f.controller.clone(), f.k_e.to_bits()))
            .collect();
        runs.sort();
        runs.dedup();
        runs.len() as f64
    };
    let values: Vec<(u64, f64)> = seeds_of(&rows).into_iter().map(|s| (s, count(s))).collect();
    let total: f64 = values.iter().map(|v| v.1).sum();
    value_outcome(claim, values, format!("{total} diverged runs in Case {case} over all seeds"))
}

/// A claim × setting cell after Holm's adjustment over the family of every such cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HolmCell {
    /// The judged difference's interval at the level Holm's step-down tested it at.
    pub interval: Interval,
    /// That level.
    pub level: f64,
    /// The adjusted verdict.
    pub verdict: Verdict,
    /// Whether the cell was one of the family's tests (replicated, not a forced fail).
    pub tested: bool,
}

/// The p-value behind a cell's verdict: the two-sided t test against the boundary its interval
/// was judged by (δ for a comparison; for a value, the nearer of ±δ when the mean lies outside
/// (−δ, δ), else the larger p of the two).
fn p_value(claim: &Claim, s: &Summary) -> Option<f64> {
    let p = |b: f64| p_two_sided(s, b).ok();
    if !claim.is_value() {
        return p(claim.delta);
    }
    let d = claim.delta;
    if s.mean.abs() < d {
        Some(p(d)?.max(p(-d)?))
    } else {
        p(d.copysign(s.mean))
    }
}

/// Holm's step-down over every replicated, decided-by-a-test cell of `outcomes` (all settings
/// together), at family-wise α = 1 − [`LEVEL`]: each cell's interval at the level it was tested
/// at and the verdict of that interval. A cell of one seed (noise-free), an undecided one and a
/// forced fail are outside the family and keep their verdict (`None` here for undecided).
pub fn holm_adjust(outcomes: &[&Outcome]) -> Vec<Option<HolmCell>> {
    let alpha = 1.0 - LEVEL;
    let summaries: Vec<Option<Summary>> = outcomes
        .iter()
        .map(|o| {
            let xs: Vec<f64> = o.per_seed.iter().map(|v| v.1).collect();
            let tested = matches!(o.verdict, Some(v) if v != Verdict::NOT_TRACKING);
            if tested && xs.len() >= 2 {
                Summary::of(&xs).ok()
            } else {
                None
            }
        })
        .collect();
    let tested: Vec<(usize, f64)> = summaries
        .iter()
        .enumerate()
        .filter_map(|(i, s)| Some((i, p_value(&outcomes[i].claim, s.as_ref()?)?)))
        .collect();
    let ps: Vec<f64> = tested.iter().map(|t| t.1).collect();
    let alphas = if ps.is_empty() { Vec::new() } else { step_down_alphas(&ps, alpha) };
    let mut out: Vec<Option<HolmCell>> = outcomes
        .iter()
        .map(|o| {
            o.verdict.map(|v| {
                let iv = o.margin.map_or(Interval { low: f64::NAN, high: f64::NAN }, |m| m.interval);
                HolmCell { interval: iv, level: LEVEL, verdict: v, tested: false }
            })
        })
        .collect();
    for ((i, _), a) in tested.iter().zip(alphas) {
        let Some(s) = summaries[*i] else { continue };
        if let Ok(e) = s.t_interval(1.0 - a) {
            let claim = &outcomes[*i].claim;
            out[*i] = Some(HolmCell {
                interval: e.interval,
                level: 1.0 - a,
                verdict: judge(claim, e.interval),
                tested: true,
            });
        }
    }
    out
}

/// One row of `claims.csv` and of the report's results table: a claim at one setting (a
/// fairness arm), with its raw and its Holm-adjusted verdict.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClaimRow {
    /// The claim's identifier.
    pub claim: &'static str,
    /// The setting (fairness arm) it was measured at.
    pub setting: &'static str,
    /// The outcome.
    pub outcome: Outcome,
    /// Its Holm-adjusted interval and verdict over the whole family of rows; `None` undecided.
    pub holm: Option<HolmCell>,
}

/// The rows of every claim at every setting, Holm-adjusted over all of them together.
pub fn rows(settings: &[(&'static str, &[Outcome])]) -> Vec<ClaimRow> {
    let all: Vec<(&'static str, &Outcome)> =
        settings.iter().flat_map(|(s, os)| os.iter().map(move |o| (*s, o))).collect();
    let refs: Vec<&Outcome> = all.iter().map(|(_, o)| *o).collect();
    let holm = holm_adjust(&refs);
    all.into_iter()
        .zip(holm)
        .map(|((setting, o), holm)| ClaimRow { claim: o.claim.id, setting, outcome: o.clone(), holm })
        .collect()
}

/// How many rows' verdicts Holm's adjustment changes (each from holds or fails to
/// inconclusive), and how many rows were tested.
pub fn holm_changes(rows: &[ClaimRow]) -> (usize, usize) {
    let tested = rows.iter().filter(|r| r.holm.is_some_and(|h| h.tested)).count();
    let changed = rows
        .iter()
        .filter(|r| matches!((r.outcome.verdict, r.holm), (Some(v), Some(h)) if v != h.verdict))
        .count();
    (changed, tested)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::{segment, SegmentSpec};

    fn row(c: &str, seed: u64, force: &[f64]) -> PolishRow {
        let spec = SegmentSpec { f_d: 20.0, f_contact: 1.0, steady_fraction: 0.25, diverge_force: 1000.0 };
        PolishRow { controller: c.into(), seed, f_d: 20.0, m: segment(force, 0.002, &spec) }
    }

    /// A seed as a number.
    fn fs(s: u64) -> f64 {
        f64::from(u8::try_from(s).expect("small seed"))
    }

    fn get<'a>(v: &'a [Outcome], id: &str) -> &'a Outcome {
        v.iter().find(|o| o.claim.id == id).expect("claim")
    }

    /// Four controllers at five seeds; FAAC's trace is `faac(seed)`, the others lose contact once.
    fn pass(faac: impl Fn(u64) -> Vec<f64>) -> Vec<PolishRow> {
        let mut rows = Vec::new();
        for c in ["aac1", "aac2", "faac_m"] {
            for s in 1..=5 {
                let wobble = 0.1 * fs(s);
                rows.push(row(c, s, &[20.0, 26.0 + wobble, 0.0, 20.0, 20.0, 20.0]));
            }
        }
        for s in 1..=5 {
            rows.push(row("faac", s, &faac(s)));
        }
        rows
    }

    #[test]
    fn a_tie_is_no_ranking_and_a_meaningful_lead_holds() {
        // FAAC loses contact like the others and tracks again: no lead in jumps or in the
        // minimum force.
        let lost = pass(|s| vec![20.0, 26.0 + 0.1 * fs(s), 0.0, 20.0, 20.0, 20.0]);
        let v = evaluate(&[], &lost);
        assert_eq!(get(&v, "t9_aac_jumps").verdict, Some(Verdict::Fails(Failure::BelowDelta)));
        assert_eq!(get(&v, "t9_min").verdict, Some(Verdict::Fails(Failure::BelowDelta)));
        // FAAC alone stays near F_d: it leads the rankings by more than δ, with the AACs as rivals.
        let good = pass(|s| vec![20.0, 19.0, 21.0 + 0.01 * fs(s), 20.0, 20.0, 20.0]);
        let v = evaluate(&[], &good);
        for id in ["t9_std", "t9_min", "t9_max", "t9_aac_jumps"] {
            assert_eq!(get(&v, id).verdict, Some(Verdict::Holds), "{id}: {}", get(&v, id).detail);
        }
        assert_eq!(get(&v, "t9_jumps_faac").verdict, Some(Verdict::Holds), "0 jumps at every seed");
        assert_eq!(get(&v, "t9_std").seeds(), 5);
    }

    #[test]
    fn a_winner_that_does_not_track_fails_and_is_named() {
        // FAAC steady at 15 N against 20 N: smallest STD, but 5 N of error.
        let stalled = pass(|s| vec![15.0, 15.0, 15.0 + 0.01 * fs(s), 15.0, 15.0, 15.0]);
        let v = evaluate(&[], &stalled);
        let std = get(&v, "t9_std");
        assert_eq!(std.verdict, Some(Verdict::NOT_TRACKING));
        assert!(std.untracked[0].starts_with("FAAC does not track"), "{:?}", std.untracked);
        // A claim about the worst controller asks no tracking of it.
        assert_ne!(get(&v, "t9_aac2_std").verdict, Some(Verdict::NOT_TRACKING));
    }

    #[test]
    fn a_value_agrees_differs_or_straddles() {
        let iv = |low, high| Interval { low, high };
        assert_eq!(equivalence(iv(-0.2, 0.3), 0.5), Verdict::Holds);
        assert_eq!(equivalence(iv(0.6, 2.0), 0.5), Verdict::Fails(Failure::BelowDelta));
        assert_eq!(equivalence(iv(-3.0, -0.7), 0.5), Verdict::Fails(Failure::BelowDelta));
        assert_eq!(equivalence(iv(0.2, 0.9), 0.5), Verdict::Inconclusive);
    }

    #[test]
    fn holm_only_widens_and_keeps_single_runs() {
        let good = pass(|s| vec![20.0, 19.0, 21.0 + 0.3 * fs(s), 20.0, 20.0, 20.0]);
        let v = evaluate(&[], &good);
        let refs: Vec<&Outcome> = v.iter().collect();
        let adjusted = holm_adjust(&refs);
        for (o, h) in v.iter().zip(&adjusted) {
            let (Some(m), Some(h)) = (o.margin, h) else { continue };
            assert!(h.interval.low <= m.interval.low + 1e-12 && h.interval.high >= m.interval.high - 1e-12);
            // An adjusted verdict is the raw one or inconclusive.
            assert!(h.verdict == o.verdict.unwrap() || h.verdict == Verdict::Inconclusive, "{}", o.claim.id);
        }
    }
}
