//! Force-tracking metrics of a simulated (or recorded) run.
//!
//! Definitions follow docs/runtime.md ("Metrics of the study") and the paper's Table 9; every function takes plain
//! slices so that the study, `faac run` and the tests share one implementation.
//!
//! | metric | definition used here |
//! |---|---|
//! | overshoot % | (max F over the segment − F_d)/F_d · 100, floored at 0 |
//! | settling time | first time after the segment's first contact from which abs(F − F_d) ≤ 5 % of F_d holds to the segment's end |
//! | steady-state mean error, STD | mean and population STD of F − F_d over the last `steady_fraction` of the segment |
//! | max abs error | max abs(F − F_d) from the first contact to the segment's end |
//! | contact losses | falling crossings of F below F_contact after the first contact (the paper's "jumping") |
//! | time detached | total time with F < F_contact after the first contact |
//! | diverged | a non-finite sample, or abs(F) above `diverge_force` |

use serde::Serialize;

/// Band around F_d that counts as settled (5 %).
pub const SETTLING_BAND: f64 = 0.05;

/// What a segment of constant desired force is measured against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentSpec {
    /// Desired contact force magnitude over the segment (N), > 0.
    pub f_d: f64,
    /// Contact threshold F_contact (N), from the variant.
    pub f_contact: f64,
    /// Fraction of the segment, at its end, treated as steady state (0, 1].
    pub steady_fraction: f64,
    /// A force magnitude beyond which the run counts as diverged (N).
    pub diverge_force: f64,
}

/// Metrics of one segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SegmentMetrics {
    /// Time of the first contact in the segment, relative to its start (s); `None` if never.
    pub first_contact: Option<f64>,
    /// Overshoot in percent of F_d.
    pub overshoot_pct: f64,
    /// Settling time after first contact (s); `None` if it never settles.
    pub settling_time: Option<f64>,
    /// Mean of F − F_d over the steady window (N).
    pub ss_mean_error: f64,
    /// Population STD of F over the steady window (N).
    pub ss_std: f64,
    /// Max abs(F − F_d) after the first contact (N).
    pub max_abs_error: f64,
    /// Minimum and maximum force after the first contact (N).
    pub min_force: f64,
    /// See `min_force`.
    pub max_force: f64,
    /// Population STD of F after the first contact (N).
    pub force_std: f64,
    /// Falling crossings of F below F_contact after the first contact.
    pub contact_losses: u32,
    /// Total time with F < F_contact after the first contact (s).
    pub time_detached: f64,
    /// Non-finite sample or force beyond the divergence bound.
    pub diverged: bool,
}

fn mean_std(xs: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let (n, sum) = xs.clone().fold((0usize, 0.0), |(n, s), x| (n + 1, s + x));
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = sum / n as f64;
    let var = xs.map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
    (mean, var.sqrt())
}

/// Measures one segment: `force[i]` is the contact-force magnitude at time `i * dt` from the
/// segment's start.
pub fn segment(force: &[f64], dt: f64, spec: &SegmentSpec) -> SegmentMetrics {
    let diverged = force.iter().any(|f| !f.is_finite() || f.abs() > spec.diverge_force);
    let first = force.iter().position(|&f| f >= spec.f_contact);
    let Some(first) = first else {
        return SegmentMetrics {
            first_contact: None,
            overshoot_pct: 0.0,
            settling_time: None,
            ss_mean_error: f64::NAN,
            ss_std: f64::NAN,
            max_abs_error: f64::NAN,
            min_force: f64::NAN,
            max_force: f64::NAN,
            force_std: f64::NAN,
            contact_losses: 0,
            time_detached: 0.0,
            diverged,
        };
    };
    let after = &force[first..];
    let band = SETTLING_BAND * spec.f_d;
    // The last index outside the band; settled from the sample after it.
    let settling_time = match after.iter().rposition(|&f| (f - spec.f_d).abs() > band) {
        None => Some(0.0),
        Some(last) if last + 1 < after.len() => Some((last + 1) as f64 * dt),
        Some(_) => None,
    };
    let max_force = after.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min_force = after.iter().copied().fold(f64::INFINITY, f64::min);
    let max_abs_error = after.iter().map(|f| (f - spec.f_d).abs()).fold(0.0, f64::max);
    let (_, force_std) = mean_std(after.iter().copied());
    let steady_len = ((force.len() as f64 * spec.steady_fraction).ceil() as usize).clamp(1, force.len());
    let steady = &force[force.len() - steady_len..];
    let (ss_mean, ss_std) = mean_std(steady.iter().copied());
    let mut losses = 0;
    let mut detached = 0usize;
    for w in after.windows(2) {
        if w[0] >= spec.f_contact && w[1] < spec.f_contact {
            losses += 1;
        }
    }
    for &f in after {
        if f < spec.f_contact {
            detached += 1;
        }
    }
    SegmentMetrics {
        first_contact: Some(first as f64 * dt),
        overshoot_pct: ((max_force - spec.f_d) / spec.f_d * 100.0).max(0.0),
        settling_time,
        ss_mean_error: ss_mean - spec.f_d,
        ss_std,
        max_abs_error,
        min_force,
        max_force,
        force_std,
        contact_losses: losses,
        time_detached: detached as f64 * dt,
        diverged,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: SegmentSpec =
        SegmentSpec { f_d: 10.0, f_contact: 2.0, steady_fraction: 0.25, diverge_force: 1e4 };

    #[test]
    fn step_with_overshoot_and_settling() {
        // 0 until t = 0.1 s, then 15 N for 0.1 s, then 10 N to the end (1 s at 1 ms).
        let dt = 1e-3;
        let f: Vec<f64> = (0..1000)
            .map(|i| match i {
                0..=99 => 0.0,
                100..=199 => 15.0,
                _ => 10.0,
            })
            .collect();
        let m = segment(&f, dt, &SPEC);
        assert_eq!(m.first_contact, Some(0.1));
        assert!((m.overshoot_pct - 50.0).abs() < 1e-12);
        // Outside the band until index 199 of the whole trace: settled from 100 samples after contact.
        assert!((m.settling_time.unwrap() - 0.1).abs() < 1e-12);
        assert!(m.ss_mean_error.abs() < 1e-12 && m.ss_std.abs() < 1e-12);
        assert_eq!(m.max_abs_error, 5.0);
        assert_eq!(m.contact_losses, 0);
        assert!(!m.diverged);
    }

    #[test]
    fn lift_offs_are_counted_once_each() {
        let f = [0.0, 5.0, 5.0, 1.0, 0.0, 5.0, 1.9, 5.0, 5.0];
        let m = segment(&f, 1.0, &SPEC);
        assert_eq!(m.contact_losses, 2);
        assert_eq!(m.time_detached, 3.0);
        assert_eq!(m.min_force, 0.0);
        assert_eq!(m.settling_time, None);
    }

    #[test]
    fn no_contact_and_divergence() {
        let m = segment(&[0.0; 10], 1.0, &SPEC);
        assert_eq!(m.first_contact, None);
        assert!(!m.diverged);
        let m = segment(&[0.0, 3.0, f64::NAN], 1.0, &SPEC);
        assert!(m.diverged);
        let m = segment(&[0.0, 3.0, 2e4], 1.0, &SPEC);
        assert!(m.diverged);
    }
}
