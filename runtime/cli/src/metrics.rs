//! Force-tracking metrics of a simulated (or recorded) run.
//!
//! Definitions follow docs/runtime.md ("Metrics of the study") and the paper's Table 9. One
//! implementation, [`segment_stream`], takes a re-iterable source, so that the study (slices,
//! through [`segment`]), `faac run` (a `trace.csv` column streamed back from disk) and the
//! tests share it.
//!
//! | metric | definition used here |
//! |---|---|
//! | overshoot % | (max F over the segment − F_d)/F_d · 100, floored at 0 |
//! | settling time | first time after the segment's first contact from which abs(F − F_d) ≤ 5 % of F_d holds to the segment's end |
//! | steady-state mean error, STD | mean and population STD of F − F_d over the last `steady_fraction` of the segment |
//! | max abs error | max abs(F − F_d) from the first contact to the segment's end |
//! | contact losses | falling crossings of F below F_contact after the first contact (the paper's "jumping") |
//! | time detached | total time with F < F_contact after the first contact |
//! | diverged | a non-finite sample, abs(F) above `diverge_force`, a non-finite `dt`, F_d, F_contact or steady fraction, or (`with_state`) a non-finite state or command of the run over the segment |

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

impl SegmentMetrics {
    /// Marks the segment diverged unless the run's state and command were `finite` over it
    /// (a simulation whose position went NaN reads no contact force: the force alone would
    /// not show it). The study and `faac run` both pass their non-finite check through here.
    #[must_use]
    pub fn with_state(mut self, finite: bool) -> Self {
        self.diverged |= !finite;
        self
    }
}

/// Measures one segment: `force[i]` is the contact-force magnitude at time `i * dt` from the
/// segment's start. The same as [`segment_stream`] over `force.iter().copied()`.
pub fn segment(force: &[f64], dt: f64, spec: &SegmentSpec) -> SegmentMetrics {
    segment_stream(force.iter().copied(), dt, spec)
}

/// What the first pass over a segment finds.
struct FirstPass {
    diverged: bool,
    /// Index of the first contact.
    first: Option<usize>,
    /// Last index (from the first contact) outside the settling band.
    last_out: Option<usize>,
    max_force: f64,
    min_force: f64,
    max_abs_error: f64,
    /// Samples from the first contact on, and their sum.
    after_n: usize,
    after_sum: f64,
    /// Sum over the steady window.
    steady_sum: f64,
    losses: u32,
    detached: usize,
}

/// The one implementation of the metrics, over a re-iterable source of known length (a slice's
/// iterator, or a column of `trace.csv` read back from disk by `faac run`), in two passes and
/// constant memory: the first finds the contact, the extremes, the counts and the sums; the
/// second the sums of squares about the means. Each sum adds the samples in their order, as
/// a fold over the slice would, so the numbers do not depend on the source.
pub fn segment_stream<S>(force: S, dt: f64, spec: &SegmentSpec) -> SegmentMetrics
where
    S: IntoIterator<Item = f64> + Clone,
    S::IntoIter: ExactSizeIterator,
{
    let it = force.clone().into_iter();
    let n = it.len();
    let steady_len = ((n as f64 * spec.steady_fraction).ceil() as usize).clamp(1, n.max(1));
    let steady_start = n.saturating_sub(steady_len);
    let p = first_pass(it, steady_start, spec);
    let inputs_finite = [dt, spec.f_d, spec.f_contact, spec.steady_fraction].iter().all(|v| v.is_finite());
    let diverged = p.diverged || !inputs_finite;
    let Some(first) = p.first else {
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
    // Settled from the sample after the last one outside the band.
    let settling_time = match p.last_out {
        None => Some(0.0),
        Some(last) if last + 1 < p.after_n => Some((last + 1) as f64 * dt),
        Some(_) => None,
    };
    let after_mean = p.after_sum / p.after_n as f64;
    let ss_mean = p.steady_sum / steady_len as f64;
    let (mut after_sq, mut steady_sq) = (0.0, 0.0);
    for (i, f) in force.into_iter().enumerate() {
        if i >= first {
            after_sq += (f - after_mean) * (f - after_mean);
        }
        if i >= steady_start {
            steady_sq += (f - ss_mean) * (f - ss_mean);
        }
    }
    SegmentMetrics {
        first_contact: Some(first as f64 * dt),
        overshoot_pct: ((p.max_force - spec.f_d) / spec.f_d * 100.0).max(0.0),
        settling_time,
        ss_mean_error: ss_mean - spec.f_d,
        ss_std: (steady_sq / steady_len as f64).sqrt(),
        max_abs_error: p.max_abs_error,
        min_force: p.min_force,
        max_force: p.max_force,
        force_std: (after_sq / p.after_n as f64).sqrt(),
        contact_losses: p.losses,
        time_detached: p.detached as f64 * dt,
        diverged,
    }
}

/// Whether the step from force `prev` to `f` loses contact: a falling crossing of F_contact
/// (a "jump" of Table 9). The one definition of a contact loss, for the metrics' count and the
/// figures' lift-off marks.
pub fn contact_lost(prev: f64, f: f64, f_contact: f64) -> bool {
    prev >= f_contact && f < f_contact
}

/// The times `t[i]` at which `force` loses contact ([`contact_lost`]); over a segment, as many
/// as its `contact_losses`.
pub fn contact_loss_times(t: &[f64], force: &[f64], f_contact: f64) -> Vec<f64> {
    force
        .windows(2)
        .zip(t.iter().skip(1))
        .filter(|(w, _)| contact_lost(w[0], w[1], f_contact))
        .map(|(_, &ti)| ti)
        .collect()
}

fn first_pass(force: impl Iterator<Item = f64>, steady_start: usize, spec: &SegmentSpec) -> FirstPass {
    let band = SETTLING_BAND * spec.f_d;
    let mut p = FirstPass {
        diverged: false,
        first: None,
        last_out: None,
        max_force: f64::NEG_INFINITY,
        min_force: f64::INFINITY,
        max_abs_error: 0.0,
        after_n: 0,
        after_sum: 0.0,
        steady_sum: 0.0,
        losses: 0,
        detached: 0,
    };
    let mut prev = f64::NAN;
    for (i, f) in force.enumerate() {
        p.diverged |= !f.is_finite() || f.abs() > spec.diverge_force;
        if i >= steady_start {
            p.steady_sum += f;
        }
        let first = match p.first {
            Some(first) => first,
            None if f >= spec.f_contact => *p.first.insert(i),
            None => continue,
        };
        if (f - spec.f_d).abs() > band {
            p.last_out = Some(i - first);
        }
        p.max_force = f64::max(p.max_force, f);
        p.min_force = f64::min(p.min_force, f);
        p.max_abs_error = f64::max(p.max_abs_error, (f - spec.f_d).abs());
        p.after_n += 1;
        p.after_sum += f;
        if i > first && contact_lost(prev, f, spec.f_contact) {
            p.losses += 1;
        }
        if f < spec.f_contact {
            p.detached += 1;
        }
        prev = f;
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: SegmentSpec =
        SegmentSpec { f_d: 10.0, f_contact: 2.0, steady_fraction: 0.25, diverge_force: 1e4 };

    #[test]
    fn loss_times_are_the_counted_losses() {
        let t: Vec<f64> = (0..8).map(f64::from).collect();
        let f = [0.0, 5.0, 1.0, 5.0, 5.0, 0.5, 3.0, 1.0];
        assert_eq!(contact_loss_times(&t, &f, SPEC.f_contact), vec![2.0, 5.0, 7.0]);
        assert_eq!(segment(&f, 1.0, &SPEC).contact_losses, 3);
    }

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
