//! The report's content, one function per section, in reading order; drawn from the
//! [`Results`] and the [`Analyses`] of one study run (rendered by [`crate::report`]).

use crate::metrics::SegmentMetrics;
use crate::plot::axis::fmt_num;
use crate::report::Report;
use crate::study::analysis::claims::{claim, verdict_word, Outcome};
use crate::study::analysis::Analyses;
use crate::study::experiments::figs::FigRow;
use crate::study::experiments::polishing::{PolishRow, Polishing};
use crate::study::experiments::sweep::{Sweep, SweepSummary};
use crate::study::experiments::Results;
use crate::study::report::demands::demands_section;
use crate::study::report::fairness::{fairness_section, mean_cell, Table9Metric};
use crate::study::report::mechanisms::mechanisms_section;
use crate::study::report::results::results_section;
use crate::study::report::sensitivity::{scenario_section, sensitivity_section};
use crate::study::setup::bench::POLISH_CONTROLLERS;
use crate::study::setup::options::{Options, SensitivityRun};
use crate::study::setup::provenance::Provenance;
use crate::study::setup::scenarios::{
    case_description, case_letter, controller_label, fig_scenario, polish_scenario, Setup,
};
use faac_control::plant::SensingCase;
use faac_dsl::ir::Program;
use serde::Serialize;

/// Wall-clock split of a study run.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Timing {
    /// Figs. 4–6 and polishing simulations, and the fairness settings (s).
    pub simulation: f64,
    /// The ablation sweep (s).
    pub sweep: f64,
    /// The sensitivity study and the scenario map (s).
    pub sensitivity: f64,
    /// The mechanisms experiment (s).
    pub mechanisms: f64,
    /// Figures (s).
    pub plotting: f64,
    /// CSV/JSON/report writing (s).
    pub writing: f64,
    /// Total (s).
    pub total: f64,
    /// Rayon threads used.
    pub threads: usize,
}

/// The report of a study run: parameters, controllers, Figs. 4–6, Table 9, the sweep, the map
/// surfaces, the findings and the timing.
pub fn build_report(res: &Results, an: &Analyses, opts: &Options, timing: &Timing) -> Report {
    let setup = &res.bench.setup;
    let mut r = Report::default();
    r.heading(1, "FAAC comparative study — simulation");
    results_section(&mut r, &an.claim_rows, an.sensitivity.as_ref());
    let mut body = Report::default();
    intro(&mut body, opts, &res.bench.provenance, setup);
    let ts = res.bench.variants().first().map_or(0.002, |v| res.bench.ts(v));
    parameters(&mut body, setup, ts);
    controllers(&mut body, &res.bench.program, &res.bench.provenance.rules);
    sensing_cases(&mut body, opts, setup, &res.figs.rows);
    table9(&mut body, &res.polish, setup);
    fairness_section(&mut body, &an.fairness, &an.claim_rows, &an.tuning);
    if let Some(s) = &an.sensitivity {
        sensitivity_section(&mut body, s, opts.sensitivity == SensitivityRun::Full);
    }
    if let Some(cells) = &an.scenario_map {
        scenario_section(&mut body, cells);
    }
    if let Some(d) = &an.demands {
        demands_section(&mut body, d);
    }
    sweep_summary(&mut body, &res.sweep, timing);
    mechanisms_section(&mut body, &res.mechanisms, &an.mechanisms);
    crate::study::report::regime::regime_section(&mut body, &res.mechanisms, &res.regime, &an.regime);
    map_surfaces(&mut body);
    body.heading(2, "What the simulation shows against the paper's claims");
    for line in findings(&an.claims, &res.sweep) {
        body.para(line);
    }
    body.heading(2, "Timing");
    body.para(format!(
        "Simulation (Figs. 4–6, polishing and the fairness arms) {:.2} s, sweep {:.2} s, mechanisms {:.2} s, sensitivity and scenario map {:.2} s, plotting {:.2} s, on {} threads.",
        timing.simulation, timing.sweep, timing.mechanisms, timing.sensitivity, timing.plotting, timing.threads
    ));
    r.contents();
    r.blocks.extend(body.blocks);
    r
}

fn strings(xs: &[&str]) -> Vec<String> {
    xs.iter().map(|s| (*s).to_string()).collect()
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "—".to_string(), |x| format!("{x:.3}"))
}

fn num(v: f64, d: usize) -> String {
    if v.is_finite() {
        format!("{v:.d$}")
    } else {
        "—".to_string()
    }
}

/// A metric's cell, or "diverged" for a diverged segment (its numbers, NaN or not, mean nothing).
fn measured(m: &SegmentMetrics, cell: String) -> String {
    if m.diverged {
        "diverged".to_string()
    } else {
        cell
    }
}

fn intro(r: &mut Report, opts: &Options, prov: &Provenance, setup: &Setup) {
    r.heading(2, "About this report");
    r.para(format!(
        "Every number in this report except the column labelled **paper, hardware** comes from running this \
         project's code (`faac study`, engine `{}`{}). All controllers run on the same plant and scenarios \
         listed below; they differ only by their variant in `{}`.",
        opts.engine.name(),
        if opts.quick { ", `--quick`: shortened runs, not the full study" } else { "" },
        prov.rules
    ));
    r.para(format!(
        "Rules `{}`, SHA-256 `{}`; engine `{}`; faac {}; variants (each runs in every experiment and the \
         sweep): {}. Every CSV and JSON file of this run records the same rules, SHA-256 and engine.",
        prov.rules,
        prov.rules_sha256,
        prov.engine,
        prov.faac_version,
        prov.variants.iter().map(|v| format!("`{v}`")).collect::<Vec<_>>().join(", ")
    ));
    let seeds = setup.seeds();
    r.para(format!(
        "Noise seeds: every noisy run of Figs. 4–6 and of the polishing pass repeats on seeds {}–{} ({} \
         seeds), every controller at a seed on the same noise sequence (paired); the noise-free Case A runs \
         once. Tables of single runs and every figure show seed {}; `metrics.csv`, `polishing.csv` and \
         `claims.json` hold every seed.",
        seeds[0],
        seeds[seeds.len() - 1],
        seeds.len(),
        setup.seed
    ));
}

/// The plant, sensing and scenario parameters shared by every controller.
fn parameters(r: &mut Report, setup: &Setup, ts: f64) {
    r.heading(2, "Plant, sensing and scenario parameters (shared by every controller)");
    let p = |a: &str, b: String, c: &str| vec![a.to_string(), b, c.to_string()];
    r.table(
        "Parameters",
        strings(&["parameter", "value", "why"]),
        vec![
            p("inner position loop", "J = 1, B = 10, ω_n = 2π·166 rad/s, ζ = 1, Tustin (Eq. 21)".into(), "paper §4.2.1, Table 2"),
            p("sample time", "2 ms (from the variant's `sample_time`)".into(), "500 Hz loop of §5.1"),
            p("contact", "unilateral linear spring, no damping".into(), "Eq. (18) restricted to contact"),
            p("Case A / B / C", "ideal / uniform ±2 N per axis / ±2 N then 50 Hz first-order low-pass".into(), "Table 8"),
            p("Figs. 4–6 stiffnesses", format!("{:?} N/m", setup.fig_stiffness), "compliant (5e3: contact time constant λ_D,3/k_e ≈ 1.2 s for FAAC), medium, stiff (5e5: loop gain close to the inner loop's bandwidth); below ~1e3 N/m no controller settles within a run, above ~1e6 N/m the 2 ms sampling dominates"),
            p("Figs. 4–6 scenario", format!("start {} mm above the surface, F_d = {} N from t = 0, {} N from t = {} s, {} s", setup.gap * 1e3, setup.fig_forces.0, setup.fig_forces.1, setup.fig_duration / 2.0, setup.fig_duration), "approach, first contact, regulation, change of F_d"),
            p("polishing surface", format!("crown {} mm·sin(πs/L), L = {} m, wheel-arch lip {} mm high at s = {} m (half-width {} m), k_e = {} N/m × (1 … {} at the lip)", setup.polish_crown * 1e3, setup.polish_length, setup.polish_lip.0 * 1e3, setup.polish_lip.1, setup.polish_lip.2, setup.polish_stiffness, setup.polish_lip_stiffness), "fender-like: curved, with a stiffer edge"),
            p("polishing path", format!("teaching points every {} m on the surface, x_r linearly interpolated, {} m/s after a {} s dwell; F_d = {} N; Case {}; contact window from t = {} s to the end for every controller", setup.polish_teach_spacing, setup.polish_speed, setup.polish_dwell, setup.polish_force, setup.polish_case, setup.polish_dwell), "§5.1"),
            p("sweep", format!("{} log-spaced k_e in [{:.0e}, {:.0e}] N/m × cases × {} seeds (Case A is noise-free: 1 run), {} s, F_d = {} N", setup.sweep_stiffness_count, setup.sweep_range.0, setup.sweep_range.1, setup.sweep_seeds, setup.sweep_duration, setup.sweep_force), "ablation"),
            p("AAC's Δ_r (taught path depth)", teach_depths(setup, ts), "from each scenario: the taught path lies `teach_ratio` × the deepest contact (max F_d / min k_e) inside the surface, measured from the reference (docs/study.md, \"AAC's Δ_r\")"),
            p("metrics", format!("on the true contact force; steady window = last {:.0} % of a segment; diverged if abs(F) > {} N; settling band 5 %", setup.steady_fraction * 100.0, setup.diverge_force), "docs/runtime.md, \"Metrics of the study\""),
        ],
    );
    r.para(
        "AAC in Figs. 4–6 is `aac1` ((M_d, D_d) = (0.5, 1000)), the lighter of the two §5.1 settings: it is the \
         one the paper describes as responsive but fluctuating, and the harder test of the sensing cases; \
         `aac2` appears in the polishing comparison and the sweep.",
    );
    r.para(
        "AAC is the paper's reference [16], which the paper cites without an equation. The law run here is our \
         reconstruction of the classical variable-target-stiffness force tracker (Lee and Buss, 2008) in \
         discrete form, K[k] = clamp(K[k−1] + T_s·g_K·(F_d − F[k]), K_min, K_max), with the spring target \
         placed Δ_r beyond the reference along the normal so that K·(x_r − x_c) = F (docs/runtime.md, \
         \"AAC\"). g_K, the clamp and K(0) are open choices of the rules; Δ_r is where the path was taught, \
         a property of the scenario, not of the controller, and comes from each scenario (row above).",
    );
}

/// AAC's Δ_r in the polishing pass and each Figs. 4–6 column (the scenario's `teach_depth`),
/// with the scenarios built at sample time `ts`.
fn teach_depths(setup: &Setup, ts: f64) -> String {
    let mm = |sc: faac_control::sim::Scenario| {
        sc.teach_depth.map_or("the rules' aac_ref_offset".into(), |d| format!("{:.2} mm", d * 1e3))
    };
    let mut parts = vec![format!("polishing {}", mm(polish_scenario(setup, ts, setup.seed)))];
    parts.extend(setup.fig_stiffness.iter().map(|&k| {
        format!(
            "Figs. 4–6 at {} N/m {}",
            fmt_num(k),
            mm(fig_scenario(setup, ts, k, SensingCase::Ideal, setup.seed))
        )
    }));
    format!(
        "{} (teach_ratio {})",
        parts.join(", "),
        setup.teach_ratio.map_or("none".into(), |r| r.to_string())
    )
}

/// The variants of the rules file: maps, mechanisms, fixed values.
fn controllers(r: &mut Report, program: &Program, rules: &str) {
    let listed = |items: &[(&str, bool)]| {
        items.iter().filter(|(_, on)| *on).map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
    };
    let rows = program
        .variants
        .iter()
        .map(|v| {
            let maps = listed(&[
                ("MAFM", v.mafm.is_some()),
                ("DMRFM", v.dmrfm.is_some()),
                ("RQ-SFM", v.rqsfm.is_some()),
            ]);
            let mech = listed(&[
                ("tank", v.mechanisms.tank),
                ("recovery", v.mechanisms.recovery),
                ("stiffness adaptation", v.mechanisms.stiffness_adaptation),
            ]);
            let fixed = v.fixed.iter().map(|(n, x)| format!("{n} = {x}")).collect::<Vec<_>>().join(", ");
            vec![format!("`{}`", v.name), maps, mech, fixed]
        })
        .collect();
    r.table(
        format!("Controllers (variants of {rules})"),
        strings(&["variant", "maps", "mechanisms", "fixed"]),
        rows,
    );
}

/// Figs. 4–6: per sensing case, the metrics of both segments of every run and the figure.
fn sensing_cases(r: &mut Report, opts: &Options, setup: &Setup, figs: &[FigRow]) {
    r.heading(2, "Figs. 4–6: sensing cases A–C");
    for &case in &opts.cases {
        sensing_case(r, case, opts, setup, figs);
    }
}

fn sensing_case(r: &mut Report, case: SensingCase, opts: &Options, setup: &Setup, figs: &[FigRow]) {
    let l = case_letter(case);
    r.heading(3, format!("Case {l}: {}", case_description(case)));
    let rows = figs
        .iter()
        .filter(|f| f.case == l && f.seed == setup.seed && opts.controllers.contains(&f.controller))
        .map(|f| {
            vec![
                controller_label(&f.controller).to_string(),
                format!("{:.0e}", f.k_e),
                format!("{} → {} N", if f.segment == 1 { 0.0 } else { setup.fig_forces.0 }, f.f_d),
                measured(&f.m, num(f.m.overshoot_pct, 1)),
                measured(&f.m, opt(f.m.settling_time)),
                measured(&f.m, num(f.m.ss_mean_error, 3)),
                measured(&f.m, num(f.m.ss_std, 3)),
                measured(&f.m, num(f.m.max_abs_error, 2)),
                f.m.contact_losses.to_string(),
                if f.m.diverged { "yes".into() } else { "no".into() },
            ]
        })
        .collect();
    r.table(
        format!("Case {l} metrics of the selected controllers at seed {} (this project, simulation; every variant and seed in metrics.csv)", setup.seed),
        strings(&[
            "controller",
            "k_e (N/m)",
            "segment",
            "overshoot %",
            "settling (s)",
            "ss mean error (N)",
            "ss STD (N)",
            "max abs(F − F_d) (N)",
            "contact losses",
            "diverged",
        ]),
        rows,
    );
    r.figure(
        format!(
            "Case {l}: rows controllers, columns contact stiffness; F (blue) and F_d (red), shaded where \
             F ≥ F_contact, dashed at the change of F_d. All panels share one force range; a peak above \
             it is marked on the top edge with its value and time."
        ),
        format!("plots/fig_case_{l}"),
    );
}

/// Table 9: the paper's hardware figures beside ours (mean over seeds with its interval), the
/// first contacts and the Fig. 8-style profiles.
fn table9(r: &mut Report, polish: &Polishing, setup: &Setup) {
    r.heading(2, "Table 9: polishing pass");
    let mut header = strings(&["metric", "source"]);
    header.extend(POLISH_CONTROLLERS.iter().map(|c| controller_label(c).to_string()));
    r.table(
        format!(
            "Table 9 — paper, hardware (UR10, fender) beside this project, simulation: mean over {} seeds [95 % interval]",
            setup.seeds().len()
        ),
        header,
        table9_rows(&polish.rows),
    );
    r.para(format!(
        "First contact at seed {} (s): {}. The window starts at t = {} s for every controller.",
        setup.seed,
        polish
            .controllers
            .iter()
            .zip(&polish.first_contacts)
            .filter(|(c, _)| POLISH_CONTROLLERS.contains(&c.as_str()))
            .map(|(c, t)| format!("{} {}", controller_label(c), opt(*t)))
            .collect::<Vec<_>>()
            .join(", "),
        setup.polish_dwell
    ));
    let metrics: [Table9Metric; 4] = [
        ("min. force (N)", |p| p.m.min_force, 1),
        ("max. force (N)", |p| p.m.max_force, 1),
        ("force STD (N)", |p| p.m.force_std, 2),
        ("# of jumping", |p| f64::from(p.m.contact_losses), 1),
    ];
    let mut header = strings(&["variant"]);
    header.extend(metrics.iter().map(|m| m.0.to_string()));
    r.table(
        "Polishing pass, every variant of the rules (simulation, same window, mean over the seeds [95 % interval])",
        header,
        polish
            .controllers
            .iter()
            .map(|c| {
                let mut row = vec![format!("`{c}`")];
                row.extend(metrics.iter().map(|(_, m, d)| mean_cell(&polish.rows, c, *m, *d)));
                row
            })
            .collect(),
    );
    for c in POLISH_CONTROLLERS.iter().filter(|c| polish.trace(c).is_some()) {
        r.figure(
            format!(
                "Fig. 8-style profile, {} at seed {}: force, λ_K,3, λ_M,3, λ_D,3 (log axis where it spans a \
                 factor of 20) and, where the variant adapts them, r_MD, λ_s and the tank's energy, over time \
                 (simulation); a series that never moves is stated under the panels. Shaded where \
                 F ≥ F_contact, dashed at the end of the dwell (start of the metric window) and where the \
                 path passes the wheel-arch lip; a red triangle marks each lift-off.",
                controller_label(c),
                setup.seed
            ),
            format!("plots/fig8_{c}"),
        );
    }
}

/// Two rows per Table 9 metric: the paper's hardware values, then ours over the seeds.
fn table9_rows(polish: &[PolishRow]) -> Vec<Vec<String>> {
    let metrics: [Table9Metric; 4] = [
        ("Min. Force (N)", |p| p.m.min_force, 1),
        ("Max. Force (N)", |p| p.m.max_force, 1),
        ("Force STD (N)", |p| p.m.force_std, 2),
        ("# of Jumping", |p| f64::from(p.m.contact_losses), 1),
    ];
    let row = |name: &str, source: &str, cells: Vec<String>| {
        let mut v = vec![name.to_string(), source.to_string()];
        v.extend(cells);
        v
    };
    let mut rows = Vec::new();
    for (name, metric, d) in metrics {
        let paper = POLISH_CONTROLLERS.iter().map(|c| {
            let id = format!("t9_{}_{c}", table9_key(name));
            claim(&id).and_then(|x| x.paper).map_or("—".into(), |v| num(v, d))
        });
        rows.push(row(name, "paper, hardware", paper.collect()));
        let ours = POLISH_CONTROLLERS.iter().map(|c| mean_cell(polish, c, metric, d)).collect();
        rows.push(row(name, "this project, simulation", ours));
    }
    rows
}

/// The claim-id key of a Table 9 metric name.
fn table9_key(name: &str) -> &'static str {
    match name.split_whitespace().next() {
        Some("Min.") => "min",
        Some("Max.") => "max",
        Some("Force") => "std",
        _ => "jumps",
    }
}

/// The ablation sweep: one summary row per variant and its figures.
fn sweep_summary(r: &mut Report, sweep: &Sweep, timing: &Timing) {
    r.heading(2, "Ablation sweep");
    r.para(format!("{} runs in parallel on {} rayon threads.", sweep.rows.len(), timing.threads));
    let rows = sweep
        .summary
        .iter()
        .map(|s| {
            vec![
                format!("`{}`", s.controller),
                s.runs.to_string(),
                num(s.median_ss_std, 3),
                num(s.median_ss_std_by_case[0], 3),
                num(s.median_ss_std_by_case[1], 3),
                num(s.median_ss_std_by_case[2], 3),
                num(s.median_overshoot_pct, 1),
                num(s.worst_overshoot_pct, 1),
                s.contact_losses.to_string(),
                s.runs_with_losses.to_string(),
                s.diverged.to_string(),
                s.no_contact.to_string(),
            ]
        })
        .collect();
    r.table(
        "Sweep summary per variant (this project, simulation)",
        strings(&[
            "variant",
            "runs",
            "median ss STD (N)",
            "A",
            "B",
            "C",
            "median overshoot %",
            "worst overshoot %",
            "losses",
            "runs with losses",
            "diverged",
            "no contact",
        ]),
        rows,
    );
    r.figure(
        "Sweep: median steady-state STD per case, pooled over stiffnesses and seeds.",
        "plots/sweep_std",
    );
    r.figure(
        "Sweep: worst and median overshoot, pooled (log axis when the values span decades; 0 is drawn at the floor).",
        "plots/sweep_overshoot",
    );
    r.figure("Sweep: runs with contact losses, diverged, without contact.", "plots/sweep_losses");
    r.figure(
        "Sweep against k_e: steady-state force STD per variant and sensing case; dots are the median over \
         the noise seeds at each stiffness, whiskers span the smallest to the largest run (Case A is \
         noise-free: one run); runs with no finite value are left out.",
        "plots/sweep_ke_std",
    );
    r.figure(
        "Sweep against k_e: overshoot per variant and sensing case, as above (log axis; 0 is drawn at the floor).",
        "plots/sweep_ke_overshoot",
    );
}

fn map_surfaces(r: &mut Report) {
    r.heading(2, "Map surfaces");
    for m in ["mafm", "dmrfm", "rqsfm"] {
        r.figure(
            format!("{} evaluated on a 60 × 60 grid of its input universes.", m.to_uppercase()),
            format!("plots/map_{m}"),
        );
    }
}

/// Plain statements comparing our results with the paper's claims, computed from the results.
fn findings(claims: &[Outcome], sweep: &Sweep) -> Vec<String> {
    let mut out: Vec<String> = claims
        .iter()
        .map(|v| format!("**{}:** {} — {}.", v.claim.statement, verdict_word(v.verdict), v.detail))
        .collect();
    out.push(POLISHING_RANKING.to_string());
    out.extend(sweep_equal_to_faac(sweep));
    out.push(NOT_REPRODUCED.to_string());
    out
}

const POLISHING_RANKING: &str =
    "Why the polishing ranking can differ here: in contact FAAC and FAAC-M set λ_K,3 = 0 (Algorithm 2, \
         line 2), so along the normal they ignore the teaching-point path and follow the curved surface \
         only through the force error acting on the damper λ_D,3; the table \"Normal velocity each \
         scenario demands\" compares what the surface asks with what that damper can give at its lowest \
         damping, and the section \"One fairness rule\" shows the verdicts again with the open dampings \
         set by one rule for every controller. AAC's spring towards x_r − Δ_r carries the surface geometry \
         from the teaching points.";

/// Which variants' sweep summaries equal `faac`'s, computed.
fn sweep_equal_to_faac(sweep: &Sweep) -> Option<String> {
    let faac = sweep.summary.iter().find(|s| s.controller == "faac")?;
    let key = |s: &SweepSummary| {
        format!(
            "{:?}",
            (
                s.median_ss_std.to_bits(),
                s.median_ss_std_by_case.map(f64::to_bits),
                s.worst_overshoot_pct.to_bits(),
                s.contact_losses,
                s.diverged,
                s.no_contact
            )
        )
    };
    let same: Vec<String> = sweep
        .summary
        .iter()
        .filter(|s| s.controller != "faac" && key(s) == key(faac))
        .map(|s| format!("`{}`", s.controller))
        .collect();
    Some(if same.is_empty() {
        "In the sweep every variant's summary differs from `faac`'s.".to_string()
    } else {
        format!(
            "In the sweep {} give exactly the summary of `faac` (the sweep's flat, constant-force runs do not \
             exercise what they remove; the Mechanisms section shows where they differ).",
            same.join(", ")
        )
    })
}

const NOT_REPRODUCED: &str =
    "Where a claim is not reproduced, likely reasons: the plant is the paper's reduced-order model \
         (an ideal 166 Hz inner loop, a linear spring, no friction, no tool compliance; command latency \
         appears only in the Mechanisms section), so rendering degradation that RQ-SFM and the tank guard \
         against hardly arises; the surface and noise are our choices, not the fender of §5; and the compiled \
         rules and parameters are our reading of the paper's tables. How far each verdict depends on the values \
         the paper leaves open is measured in the section on open choices. No parameter was tuned to obtain a \
         ranking.";
