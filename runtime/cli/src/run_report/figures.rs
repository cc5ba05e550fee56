//! The report's figures, from the pass's envelopes, in the study's figure types
//! ([`crate::plot::Profile`], [`crate::plot::Histograms`]).

use faac_ur::robot::log::stats::Envelope;

use super::scan::{Scan, CHANNELS};
use super::RunInfo;
use crate::plot::{Events, HistPanel, Histograms, Marks, Profile, Series, Shade, VLine};

/// The marks of the window `[t0, t1]` of the run, times shifted by `-t0`: contact shaded,
/// lift-offs, and (whole run) the start of every phase after the first.
fn marks(scan: &Scan, t0: f64, t1: f64, phase_lines: bool) -> Marks {
    let inside = |t: f64| t >= t0 && t <= t1;
    let spans = scan
        .contact
        .iter()
        .filter(|(a, b)| *b >= t0 && *a <= t1)
        .map(|(a, b)| (a.max(t0) - t0, b.min(t1) - t0))
        .collect();
    let lift = scan.lift_offs.iter().map(|(t, _)| *t).filter(|t| inside(*t)).map(|t| t - t0).collect();
    let lines = if phase_lines {
        scan.phases
            .iter()
            .skip(1)
            .map(|p| VLine { label: format!("{} starts", p.name), x: p.t0 - t0 })
            .collect()
    } else {
        Vec::new()
    };
    Marks {
        shades: vec![Shade { label: "controller in contact".into(), spans }],
        lines,
        events: vec![Events { label: "lift-off".into(), xs: lift }],
    }
}

/// The envelope's points with the time shifted by `-t0`.
fn points(env: &Envelope<CHANNELS>, t0: f64) -> (Vec<f64>, [Vec<f64>; CHANNELS]) {
    let (mut t, v) = env.points();
    for x in &mut t {
        *x -= t0;
    }
    (t, v)
}

/// Force along F_d against F_d, contact shaded, lift-offs marked.
pub fn force(
    title: String,
    scan: &Scan,
    env: &Envelope<CHANNELS>,
    window: (f64, f64),
    whole: bool,
) -> Profile {
    let (t, [f, f_d, ..]) = points(env, window.0);
    Profile {
        title,
        t,
        series: vec![Series::new("force F along F_d (N)", f).with_reference("F_d", f_d)],
        marks: marks(scan, window.0, window.1, whole),
    }
}

/// The adapted parameters λ_M,3, r_MD, λ_s and the tank energy with its lower bound T_min
/// (where the tank-side gates close), and the controller-side gates when the trace has them.
pub fn adaptation(
    title: String,
    scan: &Scan,
    env: &Envelope<CHANNELS>,
    window: (f64, f64),
    whole: bool,
    info: &RunInfo,
) -> Profile {
    let (t, [_, _, m, r, s, tank, b_r, b_f, b_m]) = points(env, window.0);
    let n = t.len();
    let mut series = vec![
        Series::new("mass λ_M,3 (kg)", m),
        Series::new("mass-damping ratio r_MD", r),
        Series::new("smoothing λ_s", s),
    ];
    let tank = Series::new("tank energy T (J)", tank);
    series.push(match info.tank_min {
        Some(lo) => tank.with_reference("T_min (tank gates close)", vec![lo; n]),
        None => tank,
    });
    if scan.gates {
        series.push(Series::new("gate β'_r", b_r));
        series.push(Series::new("gate β'_f", b_f));
        series.push(Series::new("gate β_m", b_m));
    }
    Profile { title, t, series, marks: marks(scan, window.0, window.1, whole) }
}

/// The range of a timing histogram: from 0 to a round number above 1.25 × the 99.9th
/// percentile (and above the nominal value, for the period), so that the bulk shows and the
/// tail beyond is one clamped bar.
pub fn timing_range(p99_9: f64, nominal: f64) -> f64 {
    let top = (1.25 * p99_9).max(1.5 * nominal);
    if !(top.is_finite() && top > 0.0) {
        return 1.0;
    }
    let step = 10f64.powf(top.log10().floor());
    (top / step).ceil() * step
}

/// Bins of a timing histogram.
pub const TIMING_BINS: usize = 60;

/// The timing histograms: period (ms) and compute (µs), each `(hi, counts, above)`.
pub fn timing(period: (f64, Vec<u64>, u64), compute: (f64, Vec<u64>, u64), scan: &Scan) -> Histograms {
    let panel = |caption: String, x_label: &str, (hi, counts, above): (f64, Vec<u64>, u64), note| HistPanel {
        caption,
        x_label: x_label.into(),
        range: (0.0, hi),
        counts,
        clamped: (0, above),
        note: Some(note),
    };
    let p = |h: &faac_ur::robot::log::stats::Histogram, q, k: f64| h.percentile(q) * k;
    let pn = format!(
        "p50 {:.3} · p99.9 {:.3} · max {:.3} ms",
        p(&scan.period, 50.0, 1e3),
        p(&scan.period, 99.9, 1e3),
        p(&scan.period, 100.0, 1e3)
    );
    let cn = format!(
        "p50 {:.1} · p99.9 {:.1} · max {:.1} µs",
        p(&scan.compute, 50.0, 1e6),
        p(&scan.compute, 99.9, 1e6),
        p(&scan.compute, 100.0, 1e6)
    );
    Histograms {
        title: "Cycle timing".into(),
        panels: vec![
            panel(
                format!("period between packages ({} cycles)", scan.period.count()),
                "period (ms)",
                period,
                pn,
            ),
            panel(format!("controller step ({} cycles)", scan.compute.count()), "compute (µs)", compute, cn),
        ],
        legend: Some([
            "share of cycles per bin".into(),
            "cycles beyond the axis (drawn just past its end)".into(),
        ]),
    }
}
