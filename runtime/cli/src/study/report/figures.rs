//! The study's figures: one plot job per figure, built from the [`Results`] and the
//! [`Analyses`] by one function per figure family (Figs. 4–6, Fig. 8, the map surfaces, the
//! sweep, the mechanisms' coverage), then drawn in parallel with `crate::plot`.

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::metrics::contact_loss_times;
use crate::plot::annotate::spans;
use crate::plot::{
    self, fmt_num, fmt_tick, pretty_unit, Bars, Events, Figure, ForceGrid, ForcePanel, Heatmap, HistPanel,
    Histograms, Marks, PlotError, Profile, Scale, Series, Shade, Spread, SpreadGrid, SpreadPanel, VLine,
};
use crate::study::analysis::mechanisms::Mechanisms;
use crate::study::analysis::Analyses;
use crate::study::experiments::mechanisms::MechRuns;
use crate::study::experiments::sweep::{median, SweepRow, SweepSummary};
use crate::study::experiments::Results;
use crate::study::setup::bench::POLISH_CONTROLLERS;
use crate::study::setup::options::{Options, StudyError};
use crate::study::setup::scenarios::{
    case_description, case_index, case_letter, controller_label, sweep_stiffnesses, Setup,
};
use faac_control::config::{ControllerConfig, MapFn};
use faac_control::controller::StepOutput;
use faac_control::plant::SensingCase;
use faac_control::sim::Trace;
use faac_dsl::ir::{Program, Variable};

/// Draws one figure at a stem.
type PlotJob = Box<dyn Fn(&Path) -> Result<[PathBuf; 2], PlotError> + Send + Sync>;

/// The job that saves `fig` at `stem`, relative to the output folder.
fn job(stem: impl Into<PathBuf>, fig: impl Figure + Send + Sync + 'static) -> (PathBuf, PlotJob) {
    (stem.into(), Box::new(move |p| plot::save(&fig, p)))
}

/// Draws every figure into `opts.out`; returns the files, relative to it, SVG then PNG per figure.
pub fn draw(res: &Results, an: &Analyses, opts: &Options) -> Result<Vec<PathBuf>, StudyError> {
    let mut jobs = sensing_case_grids(res, opts);
    jobs.extend(polishing_profiles(res));
    jobs.extend(map_surfaces(&res.bench.program, res.bench.config("faac"), opts.engine.name()));
    jobs.extend(sweep_bars(&res.sweep.summary, &opts.cases));
    jobs.extend(sweep_against_stiffness(
        &res.sweep.rows,
        res.bench.variants(),
        &res.bench.setup,
        &opts.cases,
    ));
    jobs.push(mechanism_histograms(&res.mechanisms, &an.mechanisms));
    let saved: Vec<Result<[PathBuf; 2], PlotError>> =
        jobs.par_iter().map(|(stem, f)| f(&opts.out.join(stem))).collect();
    let mut files = Vec::new();
    for (r, (stem, _)) in saved.into_iter().zip(&jobs) {
        r?;
        files.push(stem.with_extension("svg"));
        files.push(stem.with_extension("png"));
    }
    Ok(files)
}

/// A stiffness column label, in the style of the largest stiffness so that columns read alike.
fn k_label(k: f64, largest: f64) -> String {
    format!("k_e = {} N/m", fmt_tick(k, largest))
}

/// The shaded spans where the true force is at or above F_contact (the contact test of the
/// metrics), labelled for the legend.
fn contact_shade(t: &[f64], f: &[f64], f_contact: f64) -> Shade {
    Shade {
        label: format!("in contact (F ≥ {} N)", fmt_num(f_contact)),
        spans: spans(t, |i| f[i] >= f_contact),
    }
}

/// The lift-offs of a run: every time the true force falls below F_contact (the contact
/// losses the metrics count, `crate::metrics::contact_lost`), as events for the force panel.
fn lift_offs(t: &[f64], f: &[f64], f_contact: f64) -> Events {
    Events { label: "lift-off (F falls below F_contact)".into(), xs: contact_loss_times(t, f, f_contact) }
}

/// The paper's symbol for a map variable of the shipped rules (`fe` → f_e), else its name.
pub fn symbol(name: &str) -> &str {
    match name {
        "fe" => "f_e",
        "dfe" => "Δf_e",
        "eps" => "ε",
        "std_pos_err" => "STD(x_c − x)",
        "d_lambda_m3" => "Δλ*_M,3",
        "d_r_md" => "Δr*_MD",
        "d_lambda_s" => "Δλ*_s",
        n => n,
    }
}

/// How values in `unit` over `[lo, hi]` are shown: a length within ±10 cm in millimetres (the
/// STD(x_c − x) universe reads 0 … 2 mm), anything else in its own unit, printed with its
/// symbols ([`pretty_unit`]). Returns the factor from the unit to the shown one, and the latter.
fn shown_unit(unit: &str, lo: f64, hi: f64) -> (f64, String) {
    if unit == "m" && lo.abs().max(hi.abs()) < 0.1 {
        (1e3, "mm".into())
    } else {
        (1.0, pretty_unit(unit))
    }
}

/// An axis label: a symbol with its unit in parentheses, if it has one.
fn with_unit(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} ({unit})")
    }
}

/// Figs. 4–6: per sensing case, a grid of F and F_d, rows controllers, columns stiffnesses.
fn sensing_case_grids(res: &Results, opts: &Options) -> Vec<(PathBuf, PlotJob)> {
    opts.cases
        .iter()
        .map(|&case| job(format!("plots/fig_case_{}", case_letter(case)), case_grid(res, opts, case)))
        .collect()
}

fn case_grid(res: &Results, opts: &Options, case: SensingCase) -> ForceGrid {
    let setup = &res.bench.setup;
    let (f1, f2) = setup.fig_forces;
    let f_d_change =
        VLine { label: format!("F_d: {} → {} N", fmt_num(f1), fmt_num(f2)), x: setup.fig_duration / 2.0 };
    let largest = setup.fig_stiffness.iter().copied().fold(0.0, f64::max);
    let mut panels = Vec::new();
    for c in &opts.controllers {
        for &k in &setup.fig_stiffness {
            let tr = res.figs.trace(case, c, k);
            let f_contact = res.bench.f_contact(c);
            let marks = Marks {
                shades: vec![contact_shade(&tr.t, &tr.f_true, f_contact)],
                lines: vec![f_d_change.clone()],
                events: vec![lift_offs(&tr.t, &tr.f_true, f_contact)],
            };
            panels.push(ForcePanel {
                t: tr.t.clone(),
                force: tr.f_true.clone(),
                force_d: tr.f_d.clone(),
                marks,
            });
        }
    }
    ForceGrid {
        title: format!("Case {} ({}): contact force F and F_d", case_letter(case), case_description(case)),
        rows: opts.controllers.iter().map(|c| controller_label(c).to_string()).collect(),
        cols: setup.fig_stiffness.iter().map(|k| k_label(*k, largest)).collect(),
        panels,
        // One range for every panel, so that they compare; peaks above it are annotated.
        y_range: Some((-0.05 * 2.0 * f2, 2.0 * f2)),
    }
}

/// Fig. 8: per polishing controller, the force and the adapted parameters over time.
fn polishing_profiles(res: &Results) -> Vec<(PathBuf, PlotJob)> {
    POLISH_CONTROLLERS
        .iter()
        .filter_map(|c| {
            res.polish.trace(c).map(|tr| {
                job(
                    format!("plots/fig8_{c}"),
                    polishing_profile(c, tr, &res.bench.setup, res.bench.config(c)),
                )
            })
        })
        .collect()
}

/// The polishing marks: contact spans, the end of the dwell (where the metric window starts) and
/// the time the path passes the wheel-arch lip, if it does within the run.
fn polishing_marks(tr: &Trace, setup: &Setup, f_contact: f64) -> Marks {
    let (_, lip_s, _) = setup.polish_lip;
    let mut lines = vec![VLine { label: "end of dwell (metrics from here)".into(), x: setup.polish_dwell }];
    if lip_s <= setup.polish_length {
        lines.push(VLine {
            label: format!("lip (s = {} m)", fmt_num(lip_s)),
            x: setup.polish_dwell + lip_s / setup.polish_speed,
        });
    }
    Marks { shades: vec![contact_shade(&tr.t, &tr.f_true, f_contact)], lines, events: Vec::new() }
}

/// A Fig. 8-style profile: the force with its lift-offs, λ_K,3, λ_M,3 and λ_D,3 (on a log axis
/// when it spans decades), then what the variant adapts besides: r_MD (DMRFM), λ_s (RQ-SFM) and
/// the tank's energy (tank). A series that never moves is stated under the panels instead.
fn polishing_profile(c: &str, tr: &Trace, setup: &Setup, cfg: &ControllerConfig) -> Profile {
    let f_contact = cfg.params.f_contact;
    let adapted =
        |label: &str, value: fn(&StepOutput) -> f64| Series::new(label, tr.out.iter().map(value).collect());
    let force_marks = Marks { events: vec![lift_offs(&tr.t, &tr.f_true, f_contact)], ..Marks::default() };
    let mut series = vec![
        Series::new("force F (N)", tr.f_true.clone())
            .with_reference("F_d", tr.f_d.clone())
            .with_marks(force_marks),
        adapted("stiffness λ_K,3 (N/m)", |o| o.lambda_k3),
        adapted("mass λ_M,3 (kg)", |o| o.lambda_m3),
        adapted("damping λ_D,3 (N·s/m)", |o| o.lambda_d3).log_when_spanning(),
    ];
    if cfg.dmrfm.is_some() {
        series.push(adapted("damper–mass ratio r_MD", |o| o.r_md));
    }
    if cfg.rqsfm.is_some() {
        series.push(adapted("mass lower bound λ_s (kg)", |o| o.lambda_s));
    }
    if cfg.mechanisms.tank {
        series.push(adapted("tank energy T (J)", |o| o.tank));
    }
    Profile {
        title: format!("Polishing pass, {}: force and adapted parameters (simulation)", controller_label(c)),
        t: tr.t.clone(),
        series,
        marks: polishing_marks(tr, setup, f_contact),
    }
}

/// The map surfaces of FAAC's MAFM, DMRFM and RQ-SFM as evaluated by the study's engine.
fn map_surfaces(program: &Program, faac: &ControllerConfig, engine: &str) -> Vec<(PathBuf, PlotJob)> {
    let mut jobs = Vec::new();
    for (name, title, f) in
        [("mafm", "MAFM", &faac.mafm), ("dmrfm", "DMRFM", &faac.dmrfm), ("rqsfm", "RQ-SFM", &faac.rqsfm)]
    {
        let (Some(f), Some(id)) = (f.clone(), program.map(name)) else { continue };
        let m = &program.maps[id];
        let declared = |name: &str| program.variable_named(name);
        let (Some(vx), Some(vy), Some(vz)) =
            (declared(&m.inputs[0].name), declared(&m.inputs[1].name), declared(&m.outputs[0].name))
        else {
            continue;
        };
        let shown = |v: &Variable| {
            let (factor, unit) = shown_unit(v.unit.as_deref().unwrap_or(""), v.lo, v.hi);
            (with_unit(symbol(&v.name), &unit), (v.lo * factor, v.hi * factor))
        };
        let ((x_label, x_range), (y_label, y_range)) = (shown(vx), shown(vy));
        let hm = Heatmap {
            title: format!("{title} surface ({engine} engine)"),
            x_label,
            y_label,
            x_range,
            y_range,
            z: grid(&f, vx, vy),
            z_label: shown(vz).0,
        };
        jobs.push(job(format!("plots/map_{name}"), hm));
    }
    jobs
}

/// `f` at the centres of a 60 × 60 grid over the universes of `vx` and `vy`, rows along y.
fn grid(f: &MapFn, vx: &Variable, vy: &Variable) -> Vec<Vec<f64>> {
    let n = 60;
    (0..n)
        .map(|j| {
            let y = vy.lo + (vy.hi - vy.lo) * (f64::from(j) + 0.5) / f64::from(n);
            (0..n)
                .map(|i| {
                    let x = vx.lo + (vx.hi - vx.lo) * (f64::from(i) + 0.5) / f64::from(n);
                    f(x, y)
                })
                .collect()
        })
        .collect()
}

/// The sweep's bar charts, pooled over stiffnesses and seeds, one group per variant:
/// steady-state STD per case, overshoot (log axis where it spans decades), runs with losses,
/// diverged or without contact.
fn sweep_bars(sweep: &[SweepSummary], cases: &[SensingCase]) -> Vec<(PathBuf, PlotJob)> {
    let per = |value: &dyn Fn(&SweepSummary) -> f64| sweep.iter().map(value).collect::<Vec<f64>>();
    let bars = |title: &str, series: Vec<(String, Vec<f64>)>, y_label: &str, unit: &str| {
        let scale = if unit.is_empty() {
            Scale::Linear
        } else {
            Scale::for_values(series.iter().flat_map(|(_, v)| v.iter().copied()))
        };
        Bars {
            title: title.into(),
            groups: sweep.iter().map(|s| controller_label(&s.controller).to_string()).collect(),
            series,
            y_label: y_label.into(),
            unit: unit.into(),
            scale,
            integer: unit.is_empty(),
        }
    };
    let by_case = cases
        .iter()
        .map(|&c| {
            (
                format!("Case {}", case_letter(c)),
                per(&|s| case_index(c).map_or(f64::NAN, |i| s.median_ss_std_by_case[i])),
            )
        })
        .collect();
    let overshoot = vec![
        ("worst overshoot".into(), per(&|s| s.worst_overshoot_pct)),
        ("median overshoot".into(), per(&|s| s.median_overshoot_pct)),
    ];
    #[allow(clippy::cast_precision_loss, reason = "small counts")]
    let losses = vec![
        ("runs with losses".into(), per(&|s| s.runs_with_losses as f64)),
        ("diverged runs".into(), per(&|s| s.diverged as f64)),
        ("runs without contact".into(), per(&|s| s.no_contact as f64)),
    ];
    vec![
        job(
            "plots/sweep_std",
            bars(
                "Sweep: median steady-state force STD per sensing case",
                by_case,
                "median STD of F (N)",
                "N",
            ),
        ),
        job("plots/sweep_overshoot", bars("Sweep: overshoot", overshoot, "overshoot (%)", "%")),
        job(
            "plots/sweep_losses",
            bars("Sweep: runs with contact losses, diverged, without contact", losses, "runs", ""),
        ),
    ]
}

/// A sweep metric drawn against k_e: file stem, what it is, axis label, unit, its value in a run.
type SweepMetric = (&'static str, &'static str, &'static str, &'static str, fn(&SweepRow) -> f64);

/// The sweep against k_e: per metric, one panel per sensing case, one line per variant of the
/// median over seeds at each stiffness, whiskers from the smallest to the largest value.
fn sweep_against_stiffness(
    rows: &[SweepRow],
    variants: &[String],
    setup: &Setup,
    cases: &[SensingCase],
) -> Vec<(PathBuf, PlotJob)> {
    let metrics: [SweepMetric; 2] = [
        ("plots/sweep_ke_std", "steady-state force STD", "STD of F (N)", "N", |r| r.m.ss_std),
        ("plots/sweep_ke_overshoot", "overshoot", "overshoot (%)", "%", |r| r.m.overshoot_pct),
    ];
    metrics
        .into_iter()
        .map(|(stem, what, y_label, unit, value)| {
            let panels: Vec<SpreadPanel> = cases
                .iter()
                .map(|&case| SpreadPanel {
                    caption: format!("Case {} ({})", case_letter(case), case_description(case)),
                    lines: variants.iter().map(|v| spread_line(rows, setup, v, case, value)).collect(),
                })
                .collect();
            let all = panels.iter().flat_map(|p| p.lines.iter().flatten()).flat_map(|s| [s.lo, s.mid, s.hi]);
            let fig = SpreadGrid {
                title: format!(
                    "Sweep: {what} against contact stiffness (median over seeds, whiskers min–max)"
                ),
                names: variants.iter().map(|v| controller_label(v).to_string()).collect(),
                x_label: "contact stiffness k_e (N/m)".into(),
                x_scale: Scale::for_values(sweep_stiffnesses(setup)),
                y_label: y_label.into(),
                y_scale: Scale::for_values(all.collect::<Vec<f64>>()),
                unit: unit.into(),
                panels,
            };
            job(stem, fig)
        })
        .collect()
}

/// The median and range of `value` over the seeds of `variant` and `case` at each sweep
/// stiffness; stiffnesses without a finite value are left out.
fn spread_line(
    rows: &[SweepRow],
    setup: &Setup,
    variant: &str,
    case: SensingCase,
    value: fn(&SweepRow) -> f64,
) -> Vec<Spread> {
    let letter = case_letter(case);
    sweep_stiffnesses(setup)
        .into_iter()
        .filter_map(|k| {
            let vals: Vec<f64> = rows
                .iter()
                .filter(|r| r.controller == variant && r.case == letter && r.k_e == k)
                .map(value)
                .filter(|v| v.is_finite())
                .collect();
            let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (!vals.is_empty()).then(|| Spread { x: k, lo, mid: median(vals), hi })
        })
        .collect()
}

/// The universe coverage of every map input, pooled over the mechanisms scenarios (`faac`), on
/// the input's own axis, with the observed range in each panel.
fn mechanism_histograms(m: &MechRuns, found: &Mechanisms) -> (PathBuf, PlotJob) {
    let panels = m
        .inputs
        .iter()
        .zip(&found.pooled)
        .map(|(inp, c)| {
            #[allow(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                clippy::cast_precision_loss,
                reason = "sample counts"
            )]
            let count = |share: f64| (share * c.samples as f64).round() as u64;
            let (factor, unit) = shown_unit(inp.unit.as_deref().unwrap_or(""), inp.lo, inp.hi);
            let note = (c.samples > 0).then(|| {
                format!(
                    "observed {} … {} {unit} ({} % of the universe)",
                    fmt_num(c.min * factor),
                    fmt_num(c.max * factor),
                    fmt_num(100.0 * c.range_share)
                )
            });
            HistPanel {
                caption: format!("{} ({})", symbol(&inp.name), inp.maps.join(", ")),
                x_label: with_unit(symbol(&inp.name), &unit),
                range: (inp.lo * factor, inp.hi * factor),
                counts: c.hist.clone(),
                clamped: (count(c.below), count(c.above)),
                note,
            }
        })
        .collect();
    let title = "Map inputs over their universes (faac, every mechanisms scenario pooled)".to_string();
    job("plots/mechanisms_coverage", Histograms { title, panels, legend: None })
}
