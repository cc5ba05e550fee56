//! The report's document: results first, then figures, events and one section per phase.

use std::path::Path;

use super::figures;
use super::scan::Scan;
use super::{Fig, RunInfo, TimingBins, FIGURES};
use crate::report::Report;
use crate::run_status::PhaseRow;

/// A number with `d` decimals, `—` when not finite.
fn num(v: f64, d: usize) -> String {
    if v.is_finite() {
        format!("{v:.d$}").replace('-', "−")
    } else {
        "—".into()
    }
}

/// The per-phase table's header and rows, with the decimals of `faac run`'s printed table
/// ([`crate::run_status::phase_table`]).
pub fn table_cells(rows: &[PhaseRow]) -> (Vec<String>, Vec<Vec<String>>) {
    let header = [
        "phase",
        "F_d",
        "cycles",
        "F mean (N)",
        "F STD (N)",
        "F min (N)",
        "F max (N)",
        "contact losses",
        "missed cycles",
        "compute p99.9 (µs)",
    ];
    let cells = rows
        .iter()
        .map(|r| {
            vec![
                format!("`{}`", r.phase),
                if r.contact { "on".into() } else { "off".into() },
                r.records.to_string(),
                num(r.force_mean, 3),
                num(r.force_std, 3),
                num(r.force_min, 3),
                num(r.force_max, 3),
                r.contact_losses.to_string(),
                r.missed.to_string(),
                num(r.compute_p99_9_us, 1),
            ]
        })
        .collect();
    (header.iter().map(|s| (*s).to_string()).collect(), cells)
}

/// The report (module doc); `draw` writes each figure by its stem in the figures' folder.
pub fn build(
    info: &RunInfo,
    scan: &Scan,
    dir: &Path,
    mut draw: impl FnMut(&str, Fig) -> anyhow::Result<()>,
    timing: TimingBins,
) -> anyhow::Result<Report> {
    let mut r = Report::default();
    r.heading(1, format!("Run report: `{}`", info.controller));
    r.para(summary(info, scan, dir));
    r.contents();
    r.heading(2, "Results per phase");
    let (header, rows) = table_cells(&scan.rows());
    r.table(
        "Per phase: force along F_d over the whole phase (population STD), contact losses after the phase's first contact (falling crossings of F_contact), missed cycles, controller compute time",
        header,
        rows,
    );
    let whole = (0.0, scan.t_end);
    r.heading(2, "Force");
    draw(
        "force",
        Fig::Profile(figures::force(
            format!("Force: `{}`", info.controller).replace('`', ""),
            scan,
            &scan.envelope,
            whole,
            true,
        )),
    )?;
    r.figure(
        format!(
            "Measured force along F_d against F_d over the run; green: the controller in contact; red triangles: lift-offs (F falls below F_contact = {} N); dashed: the start of each phase. Drawn from a min/max envelope of the trace (every spike kept).",
            num(info.f_contact, 2)
        ),
        format!("{FIGURES}/force"),
    );
    r.heading(2, "Adaptation and tank");
    draw(
        "adaptation",
        Fig::Profile(figures::adaptation(
            "Adapted parameters and tank".into(),
            scan,
            &scan.envelope,
            whole,
            true,
            info,
        )),
    )?;
    r.figure(adaptation_caption(info, scan), format!("{FIGURES}/adaptation"));
    r.heading(2, "Timing");
    draw("timing", Fig::Histograms(figures::timing(timing.0, timing.1, scan)))?;
    r.figure(
        "Wall time between data packages (ms) and of the controller step (µs), share of cycles per bin on a log axis; the bar past the axis' end counts the cycles beyond it.",
        format!("{FIGURES}/timing"),
    );
    timing_table(&mut r, scan);
    r.heading(2, "Safety events");
    events(&mut r, info, scan);
    for (k, p) in scan.phases.iter().enumerate() {
        phase_section(&mut r, &mut draw, info, scan, k, p)?;
    }
    Ok(r)
}

fn summary(info: &RunInfo, scan: &Scan, dir: &Path) -> String {
    let lost = match (info.sent, info.written) {
        (Some(s), Some(w)) => format!(" ({s} records sent, {w} written, {} lost)", s.saturating_sub(w)),
        _ => String::new(),
    };
    format!(
        "Run folder `{}`: controller `{}`, {} cycles over {} s of run time{lost}, {} phases. Outcome: {}. \
         Everything below is computed from `trace.csv` and `metrics.json` by `faac report`.",
        dir.display(),
        info.controller,
        scan.rows,
        num(scan.t_end, 3),
        scan.phases.len(),
        info.outcome
    )
}

fn adaptation_caption(info: &RunInfo, scan: &Scan) -> String {
    let bounds = match (info.tank_min, info.tank_max) {
        (Some(lo), Some(hi)) => format!(
            " The tank's energy stays in [T_min, T_max] = [{}, {}] J: at T_min the tank-side gates stop every discharge (red line).",
            num(lo, 3),
            num(hi, 3)
        ),
        _ => String::new(),
    };
    let gates = if scan.gates {
        " The controller-side gates β'_r, β'_f and β_m are drawn as the trace records them."
    } else {
        " The trace records no gate columns; the gates show only through the tank's bound."
    };
    format!(
        "The adapted mass λ_M,3, mass-damping ratio r_MD and smoothing λ_s, and the tank energy T, over the run; a parameter that never moved is stated in the note under the panels.{bounds}{gates}"
    )
}

fn timing_table(r: &mut Report, scan: &Scan) {
    let row = |name: &str, h: &faac_ur::robot::log::stats::Histogram, k: f64, unit: &str, d| {
        let mut cells = vec![name.to_string()];
        cells.extend([50.0, 99.0, 99.9, 100.0].map(|p| format!("{} {unit}", num(h.percentile(p) * k, d))));
        cells
    };
    r.table(
        format!(
            "Cycle timing percentiles (log-bucket histogram, within {:.2} % below the maximum; the maximum is exact)",
            faac_ur::robot::log::stats::HISTOGRAM_RELATIVE_ERROR * 100.0
        ),
        ["", "p50", "p99", "p99.9", "max"].map(String::from).to_vec(),
        vec![row("period", &scan.period, 1e3, "ms", 3), row("compute", &scan.compute, 1e6, "µs", 1)],
    );
}

/// The safety events: the stop, the missed-cycle bursts and the lift-offs, in time order.
fn events(r: &mut Report, info: &RunInfo, scan: &Scan) {
    let mut rows: Vec<(f64, Vec<String>)> = Vec::new();
    if let Some((limit, message, cycle)) = &info.stop {
        #[allow(clippy::cast_precision_loss, reason = "a cycle index")]
        let t = if scan.dt.is_finite() { *cycle as f64 * scan.dt } else { f64::NAN };
        let phase = scan.phases.iter().rev().find(|p| p.t0 <= t).map_or("?", |p| p.name.as_str());
        rows.push((
            t,
            vec![num(t, 3), format!("`{phase}`"), "safety stop".into(), message.clone(), limit.clone()],
        ));
    }
    let period_ms = num(scan.dt * 1e3, 1);
    for b in &scan.bursts {
        let event = format!("{} missed cycle{}", b.cycles, if b.cycles == 1 { "" } else { "s" });
        let value = format!("longest period {} ms", num(b.longest * 1e3, 2));
        let phase = format!("`{}`", scan.phase_name(b.phase));
        rows.push((b.t, vec![num(b.t, 3), phase, event, value, format!("period {period_ms} ms")]));
    }
    for &(t, f) in &scan.lift_offs {
        let phase = scan.phases.iter().rev().find(|p| p.t0 <= t).map_or("?", |p| p.name.as_str());
        let limit = format!("F_contact {} N", num(info.f_contact, 2));
        rows.push((
            t,
            vec![num(t, 3), format!("`{phase}`"), "lift-off".into(), format!("F {} N", num(f, 3)), limit],
        ));
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let dropped = scan.bursts_dropped + scan.lift_offs_dropped;
    if rows.is_empty() {
        r.para("No safety stop, no missed cycle and no lift-off.");
        return;
    }
    let more = if dropped > 0 { format!("; {dropped} more not listed") } else { String::new() };
    r.para(format!(
        "Missed cycles within {} s of each other in one phase are one row; the status line warned of each burst as it happened{more}.",
        super::scan::BURST
    ));
    r.table(
        "Safety events, in time order",
        ["time (s)", "phase", "event", "value", "limit"].map(String::from).to_vec(),
        rows.into_iter().map(|(_, c)| c).collect(),
    );
}

fn phase_section(
    r: &mut Report,
    draw: &mut impl FnMut(&str, Fig) -> anyhow::Result<()>,
    info: &RunInfo,
    scan: &Scan,
    k: usize,
    p: &super::scan::PhaseScan,
) -> anyhow::Result<()> {
    r.heading(2, format!("Phase `{}`", p.name));
    let row = &p.row;
    r.para(format!(
        "From {} s to {} s of the run ({} cycles, F_d {}): force {} ± {} N (min {}, max {}), {} contact losses, {} missed cycles, compute p99.9 {} µs. Times in the figures count from the phase's start.",
        num(p.t0, 3),
        num(p.t1, 3),
        row.records,
        if row.contact { "on" } else { "off" },
        num(row.force_mean, 3),
        num(row.force_std, 4),
        num(row.force_min, 3),
        num(row.force_max, 3),
        row.contact_losses,
        row.missed,
        num(row.compute_p99_9_us, 1)
    ));
    let window = (p.t0, p.t1);
    let stem = format!("phase{k}_force");
    draw(
        &stem,
        Fig::Profile(figures::force(format!("Force: phase {}", p.name), scan, &p.envelope, window, false)),
    )?;
    r.figure(
        format!("Force along F_d against F_d in phase `{}`, contact shaded, lift-offs marked.", p.name),
        format!("{FIGURES}/{stem}"),
    );
    let stem = format!("phase{k}_adaptation");
    let title = format!("Adaptation: phase {}", p.name);
    draw(&stem, Fig::Profile(figures::adaptation(title, scan, &p.envelope, window, false, info)))?;
    r.figure(
        format!("λ_M,3, r_MD, λ_s and the tank energy in phase `{}`.", p.name),
        format!("{FIGURES}/{stem}"),
    );
    Ok(())
}
