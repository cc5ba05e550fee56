//! The report's "The regime each mechanism exists for" part of the Mechanisms section, and the
//! rows of `mechanisms_combos.csv` (`setup::regime`, `experiments::regime`, `analysis::regime`).

use crate::report::Report;
use crate::stats::Estimate;
use crate::study::analysis::mechanisms::{groups, over_seeds, summarise, RunValue, SUMMARY_COLUMNS};
use crate::study::analysis::regime::{acting, ComboSummary, RegimeFindings, Table6};
use crate::study::experiments::mechanisms::{ActivityRow, MechRuns};
use crate::study::experiments::regime::{ComboRun, RegimeRuns};
use crate::study::report::mechanisms::seeds_cell;
use crate::study::setup::regime::plant_choices;
use crate::study::setup::scenarios::controller_label;

fn strings(xs: &[&str]) -> Vec<String> {
    xs.iter().map(|s| (*s).to_string()).collect()
}

fn pct(v: f64) -> String {
    format!("{:.1}", 100.0 * v)
}

/// "ε from x_c" or "ε from x".
fn source(measured: bool) -> &'static str {
    if measured {
        "x (eps_measured)"
    } else {
        "x_c (Eq. 16)"
    }
}

/// Header of the per-run combinations CSV.
pub const COMBO_HEADER: &[&str] = &[
    "scenario",
    "seed",
    "ε universe (N)",
    "ε from",
    "T(0)",
    "max |κ_ε ε| / universe",
    "max STD(x_c − x) (mm)",
    "RQ-SFM ≠ 0 %",
    "RQ-SFM > 0 %",
    "gate closed % (adaptive)",
    "λ_s range (kg)",
    "force STD (N)",
    "contact losses",
    "vs faac_no_rqsfm",
];

/// One combination run's cells, with its difference from `faac_no_rqsfm`.
pub fn combo_cells(c: &ComboRun, vs_no_rqsfm: Option<&(String, f64, f64)>) -> Vec<String> {
    let a = &c.activity;
    vec![
        c.scenario.clone(),
        c.seed.to_string(),
        format!("±{:.3e}", c.universe),
        source(c.measured).to_string(),
        if c.tank_empty { "T_min" } else { "rules'" }.to_string(),
        format!("{:.3e}", c.eps_reach),
        format!("{:.4}", c.max_std * 1e3),
        pct(a.rqsfm),
        pct(a.rqsfm_up),
        pct(a.gate_closed),
        format!("{:.4}–{:.4}", a.lambda_s.0, a.lambda_s.1),
        if c.m.diverged {
            "diverged".into()
        } else if c.m.first_contact.is_none() {
            "no contact".into()
        } else {
            format!("{:.3}", c.m.force_std)
        },
        c.m.contact_losses.to_string(),
        if c.tank_empty {
            "n/a (faac_no_rqsfm ran at the rules' T(0))".to_string()
        } else {
            vs_no_rqsfm.map_or("equal".to_string(), |(metric, x, y)| format!("{metric}: {x:.4} vs {y:.4}"))
        },
    ]
}

/// Header of the combinations table over the seeds (report and CSV).
pub const COMBO_SUMMARY_HEADER: &[&str] = &[
    "scenario",
    "ε universe (N)",
    "ε from",
    "T(0)",
    "seeds",
    "max |κ_ε ε| / universe",
    "max STD(x_c − x) (mm)",
    "RQ-SFM ≠ 0 %",
    "RQ-SFM > 0 %",
    "gate closed % (adaptive)",
    "λ_s range (kg)",
    "seeds λ_s rose",
    "force STD (N)",
    "contact losses",
    "seeds ≠ faac_no_rqsfm",
    "Δ force STD (N), faac − faac_no_rqsfm",
    "Δ max force (N), faac − faac_no_rqsfm",
];

/// One scenario and combination over the seeds: means [95 % intervals], the paired
/// difference from `faac_no_rqsfm`.
pub fn combo_summary_cells(c: &ComboSummary) -> Vec<String> {
    let na = "n/a (faac_no_rqsfm ran at the rules' T(0))";
    let diff =
        |e: Option<&Estimate>| if c.differing.is_none() { na.to_string() } else { seeds_cell(e, 1.0, 4) };
    vec![
        c.scenario.clone(),
        format!("±{:.3e}", c.universe),
        source(c.measured).to_string(),
        if c.tank_empty { "T_min" } else { "rules'" }.to_string(),
        c.seeds.to_string(),
        format!("{:.3e}", c.eps_reach),
        format!("{:.4}", c.max_std * 1e3),
        seeds_cell(c.rqsfm.as_ref(), 100.0, 1),
        seeds_cell(c.rqsfm_up.as_ref(), 100.0, 1),
        seeds_cell(c.gate_closed.as_ref(), 100.0, 1),
        format!("{:.4}–{:.4}", c.lambda_s.0, c.lambda_s.1),
        format!("{} of {}", c.raised, c.seeds),
        seeds_cell(c.force_std.as_ref(), 1.0, 3),
        seeds_cell(c.contact_losses.as_ref(), 1.0, 2),
        c.differing.map_or(na.to_string(), |d| format!("{d} of {}", c.seeds)),
        diff(c.d_force_std.as_ref()),
        diff(c.d_max_force.as_ref()),
    ]
}

/// The regime part of the Mechanisms section.
pub fn regime_section(r: &mut Report, m: &MechRuns, reg: &RegimeRuns, found: &RegimeFindings) {
    r.heading(3, "The regime each mechanism exists for");
    r.para(
        "The scenarios from `ur_nominal` on run on a UR-like plant: the inner loop of Eq. (21) at a finite \
         bandwidth, command latency, limits on the speed and acceleration of the set-point it tracks, and a \
         compliant arm between the loop and the tool, so that the contact force deflects the tool \
         (`faac_control::plant::Plant`, docs/runtime.md). Its values are open choices:",
    );
    let rows = plant_choices(&m.regime)
        .into_iter()
        .map(|c| {
            vec![
                format!("`{}`", c.name),
                format!("{}", c.value),
                format!("{}–{} {}", c.lo, c.hi, c.unit),
                c.reason,
            ]
        })
        .collect();
    r.table("The UR-like plant's open choices", strings(&["choice", "value", "range", "why"]), rows);
    table9_nominal(r, m);
    if let Some(t) = &found.table6 {
        table6(r, t);
    }
    combos(r, reg, found, m.seeds.len());
    gates(r, m, reg, &found.summary);
}

/// Table 9 at the notes' nominal values, from the `table9_nominal` runs: means over the seeds.
fn table9_nominal(r: &mut Report, m: &MechRuns) {
    let runs = |c: &str| -> Vec<&ActivityRow> {
        m.activity.iter().filter(|a| a.scenario == "table9_nominal" && a.controller == c).collect()
    };
    let controllers: Vec<&str> =
        ["aac1", "aac2", "faac_m", "faac"].into_iter().filter(|c| !runs(c).is_empty()).collect();
    if controllers.is_empty() {
        return;
    }
    let cell = |c: &str, f: RunValue, d: usize| {
        let rows = runs(c);
        if rows.iter().any(|a| a.m.diverged) {
            return "diverged".to_string();
        }
        seeds_cell(over_seeds(rows.iter().map(|a| f(a))).as_ref(), 1.0, d)
    };
    let mut header = vec![String::new()];
    header.extend(controllers.iter().map(|c| controller_label(c).to_string()));
    let metrics: [(&str, RunValue, usize); 4] = [
        ("Min. Force (N)", |a| a.m.min_force, 2),
        ("Max. Force (N)", |a| a.m.max_force, 2),
        ("Force STD (N)", |a| a.m.force_std, 2),
        ("# of Jumping", |a| f64::from(a.m.contact_losses), 1),
    ];
    let body = metrics
        .iter()
        .map(|(name, f, d)| {
            let mut v = vec![(*name).to_string()];
            v.extend(controllers.iter().map(|c| cell(c, *f, *d)));
            v
        })
        .collect();
    r.para(
        "Table 9 at the notes' nominal values (scenario `table9_nominal`: the polishing pass of Table 9 at a feed \
         of 20 mm/s, 17 samples of latency, the measured sensor of hardware.md §6 and the UR-like plant), beside \
         the study's Table 9 above (paper's plant, 50 mm/s, Case C, no latency):",
    );
    r.table(
        format!(
            "Table 9 at the nominal values (this project, simulation): mean over {} seeds [95 % interval]",
            m.seeds.len()
        ),
        header,
        body,
    );
}

/// What Table 6 lets RQ-SFM do, with the computed numbers.
fn table6(r: &mut Report, t: &Table6) {
    r.para(format!(
        "**What Table 6 lets RQ-SFM do** (computed from the rules' map, κ_ε = 1). ε's universe is ±{:.3e} N; \
         its PS and PB terms peak at {:.3e} N and {:.3e} N, and only the rows ε PS and ε PB of Table 6 raise \
         λ_s (Δλ*_s PS or PB), and only from the STD column ZE on, i.e. for STD(x_c − x) above {:.3} mm; below \
         it every rule is ZE and the output is exactly 0 for any ε. A contact force of at most {} N reaches ε PS \
         to a degree of {:.3e}; over |ε| ≤ {} N and the whole STD universe the largest Δλ*_s is {:.3e} kg per \
         sample, so the upward action is negligible in any physical scenario. The one clearly reachable \
         output is at ε ZE, STD at the ZE peak: Δλ*_s = {:.4} kg per sample, which lowers λ_s, already at its \
         floor. λ_s rises by a usable amount only at ε of the order of 10⁶ N: {:.4} kg per sample at the PS \
         peak, {:.4} at the PB peak (STD at the ZE peak).",
        t.eps_half_width,
        t.ps_peak,
        t.pb_peak,
        t.std_ze_foot * 1e3,
        t.force_bound,
        t.ps_degree_at_bound,
        t.force_bound,
        t.max_up_at_bound,
        t.ze_ze,
        t.ps_ze,
        t.pb_ze
    ));
    // The grid is ε-major: the STD values are those of the first ε.
    let first = t.grid.first().map_or(0.0, |g| g.0);
    let stds: Vec<f64> = t.grid.iter().filter(|g| g.0 == first).map(|g| g.1).collect();
    let mut header = vec!["ε (N) \\ STD (mm)".to_string()];
    header.extend(stds.iter().map(|s| format!("{}", s * 1e3)));
    let mut epss: Vec<f64> = t.grid.iter().map(|g| g.0).collect();
    epss.dedup();
    let rows = epss
        .iter()
        .map(|&e| {
            let mut row = vec![format!("{e:.3e}")];
            row.extend(t.grid.iter().filter(|g| g.0 == e).map(|g| format!("{:.3e}", g.2)));
            row
        })
        .collect();
    r.table("Δλ*_s (kg per sample) of the rules' RQ-SFM, κ_ε = 1", header, rows);
}

/// The combinations: in which scenarios RQ-SFM acts, and whether faac_no_rqsfm differs.
fn combos(r: &mut Report, g: &RegimeRuns, found: &RegimeFindings, seeds: usize) {
    if g.combos.is_empty() {
        return;
    }
    r.para(format!(
        "**RQ-SFM under each combination of ε universe and ε source.** `faac` runs in every scenario with its ε \
         universe as Table 1 writes it and at physical scales (RQ-SFM reads κ_ε·ε with κ_ε = Table 1's \
         half-width / the scale, `eps_scale`), and with ε from the commanded motion (Eq. 16 as written) or \
         from the measured tool position (`eps_measured`), each on the study's {seeds} paired seeds. \
         \"Raises λ_s\" counts a scenario whose λ_s left its floor at some seed; \"differs\" compares every \
         force metric with `faac_no_rqsfm`'s in the same scenario at the same seed (relative difference above \
         1e-9), and gives at how many seeds it does and the paired difference faac − faac_no_rqsfm of the force \
         STD, mean over the seeds [95 % interval].",
    ));
    let mut universes: Vec<f64> = g.combos.iter().map(|c| c.universe).collect();
    universes.sort_by(|a, b| b.total_cmp(a));
    universes.dedup();
    let mut rows = Vec::new();
    for &u in &universes {
        for measured in [false, true] {
            let (raised, differs) = acting(&found.summary, u, measured);
            let list = |v: Vec<String>| if v.is_empty() { "none".to_string() } else { v.join(", ") };
            let raised = raised.iter().map(|c| format!("{} ({} of {})", c.scenario, c.raised, c.seeds));
            let differs = differs.iter().map(|c| {
                format!(
                    "{} ({} of {}; Δ force STD {} N)",
                    c.scenario,
                    c.differing.unwrap_or(0),
                    c.seeds,
                    seeds_cell(c.d_force_std.as_ref(), 1.0, 4)
                )
            });
            rows.push(vec![
                format!("±{u:.3e}"),
                source(measured).to_string(),
                list(raised.collect()),
                list(differs.collect()),
            ]);
        }
    }
    r.table(
        format!("Where RQ-SFM acts (this project, simulation, {seeds} seeds)"),
        strings(&[
            "ε universe (N)",
            "ε from",
            "scenarios where λ_s rises (seeds)",
            "scenarios where faac ≠ faac_no_rqsfm (seeds; paired Δ)",
        ]),
        rows,
    );
    if let Some((c, foot)) = g
        .combos
        .iter()
        .filter(|c| !c.tank_empty)
        .max_by(|a, b| a.max_std.total_cmp(&b.max_std))
        .zip(found.table6.as_ref().map(|t| t.std_ze_foot))
    {
        r.para(format!(
            "Over every combination, scenario and seed, the largest STD(x_c − x) RQ-SFM read is {:.4} mm (`{}` at \
             seed {}, ε universe ±{:.3e} N, ε from {}); Table 6 raises λ_s only above {:.3} mm, so no combination \
             of ε universe and ε source can make it act in these scenarios, whatever ε does.",
            c.max_std * 1e3,
            c.scenario,
            c.seed,
            c.universe,
            source(c.measured),
            foot * 1e3
        ));
    }
    let rows = found.summary.iter().map(combo_summary_cells).collect();
    r.table(
        "faac under each combination, per scenario: mean over the seeds [95 % interval]",
        strings(COMBO_SUMMARY_HEADER),
        rows,
    );
}

/// Where a tank gate closes: every tank-on variant's runs, and `faac` with the tank empty at
/// the start; shares of the adaptive samples, mean over the seeds [95 % interval], and at how
/// many seeds a gate closed at all.
fn gates(r: &mut Report, m: &MechRuns, reg: &RegimeRuns, combos: &[ComboSummary]) {
    let mut rows = Vec::new();
    let list = |v: Vec<String>| if v.is_empty() { "none".to_string() } else { v.join(", ") };
    let gate = SUMMARY_COLUMNS.iter().position(|c| c.0 == "gate closed % (adaptive)").unwrap_or(0);
    let summary = summarise(&m.activity);
    let seeds_closed = |scenario: &str, v: &str| {
        m.activity
            .iter()
            .filter(|a| a.scenario == scenario && a.controller == v && a.activity.gate_closed > 0.0)
            .count()
    };
    let empty_closed = |scenario: &str| {
        reg.combos
            .iter()
            .filter(|c| c.tank_empty && c.scenario == scenario && c.activity.gate_closed > 0.0)
            .count()
    };
    for v in groups(&summary, |s| s.controller.clone()).iter().map(|g| g[0].controller.as_str()) {
        let closed = summary
            .iter()
            .filter(|s| s.controller == v && s.values[gate].is_some_and(|e| e.interval.high > 0.0))
            .map(|s| {
                format!(
                    "{} ({} %, {} of {} seeds)",
                    s.scenario,
                    seeds_cell(s.values[gate].as_ref(), 100.0, 1),
                    seeds_closed(&s.scenario, v),
                    s.seeds
                )
            })
            .collect();
        rows.push(vec![format!("`{v}`"), "rules'".into(), list(closed)]);
    }
    let closed = combos
        .iter()
        .filter(|c| c.tank_empty && c.gate_closed.is_some_and(|e| e.interval.high > 0.0))
        .map(|c| {
            format!(
                "{} ({} %, {} of {} seeds)",
                c.scenario,
                seeds_cell(c.gate_closed.as_ref(), 100.0, 1),
                empty_closed(&c.scenario),
                c.seeds
            )
        })
        .collect();
    rows.push(vec!["`faac`".into(), "T_min".into(), list(closed)]);
    let any_closed = m.activity.iter().any(|a| a.activity.gate_closed > 0.0);
    let empty = groups(&reg.combos, |c| c.scenario.clone());
    let untouched: Vec<String> = empty
        .iter()
        .filter_map(|g| {
            let mine: Vec<&&ComboRun> = g.iter().filter(|c| c.tank_empty).collect();
            let n = mine.iter().filter(|c| c.m.first_contact.is_none()).count();
            (n > 0).then(|| format!("{} at {n} of {} seeds", g[0].scenario, mine.len()))
        })
        .collect();
    r.para(format!(
        "Gates are counted over every adaptive sample (a force command or recovery), in contact or not. With \
         the rules' T(0) {}. With the tank at T_min at the start (`tank_init` at the lower end of its choice) a \
         gate closes from the approach on, before any contact (the force drive draws energy the tank does not \
         have: β'_f of Eq. 46, as `controller::tests::an_empty_tank_closes_the_force_gate_eq_46` shows), and \
         `faac` never reaches the surface in {} of {} scenarios{}.",
        if any_closed { "a gate closes in the scenarios listed below" } else { "no gate closes in any scenario at any seed" },
        untouched.len(),
        empty.len(),
        if untouched.is_empty() { String::new() } else { format!(" ({})", untouched.join(", ")) }
    ));
    r.table(
        format!(
            "Where a tank gate closes (share of the adaptive samples, mean over the {} seeds [95 % interval]; this project, simulation)",
            m.seeds.len()
        ),
        strings(&["variant", "T(0)", "scenarios with a gate closed"]),
        rows,
    );
}
