//! One pass over a run's trace, in bounded memory whatever its length: the per-phase table
//! ([`PhaseRow`], the numbers `faac run` prints at its end), the min/max envelopes the figures
//! are drawn from (about two points per pixel column), the contact spans and lift-offs, the
//! missed-cycle bursts and the timing histograms.

use std::path::Path;

use faac_ur::robot::log::stats::{Envelope, Histogram, Moments};

use super::trace::{TraceError, TraceReader};
use crate::metrics::contact_lost;
use crate::run_status::PhaseRow;

/// The columns the report reads, by name.
pub const REQUIRED: [&str; 12] = [
    "t",
    "phase",
    "f_d",
    "f",
    "in_contact",
    "missed",
    "period_s",
    "compute_s",
    "lambda_m3",
    "r_md",
    "lambda_s",
    "tank",
];
/// Columns drawn when the trace has them (the tank's controller-side gates).
pub const GATES: [&str; 3] = ["beta_r", "beta_f", "beta_m"];

/// Channels of the envelopes: F, F_d, λ_M,3, r_MD, λ_s, T, then the gates.
pub const CHANNELS: usize = 9;
/// Buckets of an envelope: about one per pixel column of a 900-pixel figure.
pub const BUCKETS: usize = 1024;
/// At most this many contact spans and lift-off marks are kept (the rest are counted).
pub const MAX_MARKS: usize = 2000;
/// Missed cycles closer than this (s of run time), in one phase, form one burst.
pub const BURST: f64 = 1.0;
/// At most this many missed-cycle bursts are listed (the rest are counted).
pub const MAX_BURSTS: usize = 200;

/// A run of missed cycles.
#[derive(Debug, Clone, PartialEq)]
pub struct Burst {
    /// Run time of the first gap (s).
    pub t: f64,
    /// Phase index.
    pub phase: usize,
    /// Cycles missed.
    pub cycles: u64,
    /// The longest period in it (s).
    pub longest: f64,
}

/// One phase as the pass found it.
#[derive(Debug, Clone)]
pub struct PhaseScan {
    /// Phase index and name, as the trace writes them.
    pub index: usize,
    /// See `index`.
    pub name: String,
    /// Run time of its first and last row (s).
    pub t0: f64,
    /// See `t0`.
    pub t1: f64,
    /// The table row.
    pub row: PhaseRow,
    /// Min/max envelope of [`CHANNELS`] against the run time.
    pub envelope: Envelope<CHANNELS>,
    force: Moments,
    missed_before: u64,
    missed_after: u64,
    compute: Histogram,
    /// The run's first contact inside the phase was seen, and the previous force.
    contact_seen: bool,
    prev_f: f64,
}

/// What the pass found.
#[derive(Debug, Clone)]
pub struct Scan {
    /// Phases in the order of the trace.
    pub phases: Vec<PhaseScan>,
    /// Rows read.
    pub rows: u64,
    /// Whole-run envelope.
    pub envelope: Envelope<CHANNELS>,
    /// Spans with the controller in contact (s), and how many more were not kept.
    pub contact: Vec<(f64, f64)>,
    /// See `contact`.
    pub contact_dropped: u64,
    /// Lift-offs ([`contact_lost`] after the phase's first contact): run time (s) and the force
    /// that fell below F_contact (N); and how many more were not kept.
    pub lift_offs: Vec<(f64, f64)>,
    /// See `lift_offs`.
    pub lift_offs_dropped: u64,
    /// Missed-cycle bursts, and how many more.
    pub bursts: Vec<Burst>,
    /// See `bursts`.
    pub bursts_dropped: u64,
    /// Wall time between packages (s, from the second row) and of the controller step.
    pub period: Histogram,
    /// See `period`.
    pub compute: Histogram,
    /// The trace has the gate columns.
    pub gates: bool,
    /// The last row's run time (s), and the nominal period (the second row's `t`).
    pub t_end: f64,
    /// See `t_end`.
    pub dt: f64,
    open_contact: Option<f64>,
    missed: u64,
}

impl PhaseScan {
    fn new(index: usize, name: &str, t: f64, missed_before: u64) -> Self {
        let row = PhaseRow {
            phase: name.to_string(),
            contact: false,
            records: 0,
            force_mean: f64::NAN,
            force_std: f64::NAN,
            force_min: f64::NAN,
            force_max: f64::NAN,
            contact_losses: 0,
            missed: 0,
            compute_p99_9_us: f64::NAN,
        };
        Self {
            index,
            name: name.to_string(),
            t0: t,
            t1: t,
            row,
            envelope: Envelope::new(BUCKETS),
            force: Moments::default(),
            missed_before,
            missed_after: missed_before,
            compute: Histogram::new(),
            contact_seen: false,
            prev_f: f64::NAN,
        }
    }

    /// The table row from the accumulators: the force moments over the whole phase, contact
    /// losses by the study's definition ([`crate::metrics::segment_stream`]), missed cycles,
    /// compute p99.9.
    fn finish(&mut self) {
        let r = &mut self.row;
        let any = self.force.n > 0;
        r.records = self.force.n;
        r.force_mean = if any { self.force.mean } else { f64::NAN };
        r.force_std = self.force.std();
        r.force_min = if any { self.force.min } else { f64::NAN };
        r.force_max = if any { self.force.max } else { f64::NAN };
        r.missed = self.missed_after.saturating_sub(self.missed_before);
        r.compute_p99_9_us = self.compute.percentile(99.9) * 1e6;
    }
}

/// Field positions of [`REQUIRED`] then [`GATES`].
const T: usize = 0;
const PHASE: usize = 1;
const F_D: usize = 2;
const F: usize = 3;
const IN_CONTACT: usize = 4;
const MISSED: usize = 5;
const PERIOD: usize = 6;
const COMPUTE: usize = 7;

impl Scan {
    fn new() -> Self {
        Self {
            phases: Vec::new(),
            rows: 0,
            envelope: Envelope::new(BUCKETS),
            contact: Vec::new(),
            contact_dropped: 0,
            lift_offs: Vec::new(),
            lift_offs_dropped: 0,
            bursts: Vec::new(),
            bursts_dropped: 0,
            period: Histogram::new(),
            compute: Histogram::new(),
            gates: false,
            t_end: 0.0,
            dt: f64::NAN,
            open_contact: None,
            missed: 0,
        }
    }

    /// Folds one row (`v`: [`REQUIRED`] then [`GATES`]) with its phase name; `f_contact` is the
    /// variant's contact threshold.
    fn fold(&mut self, v: &[f64], name: &str, f_contact: f64) {
        let (t, f, missed) = (v[T], v[F], v[MISSED]);
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, reason = "a phase index")]
        let phase = if v[PHASE].is_finite() && v[PHASE] >= 0.0 { v[PHASE] as usize } else { usize::MAX };
        if self.rows == 1 {
            self.dt = t;
        }
        if self.rows > 0 {
            self.period.record(v[PERIOD]);
        }
        self.compute.record(v[COMPUTE]);
        self.rows += 1;
        self.t_end = t;
        if self.phases.last().is_none_or(|p| p.index != phase) {
            if let Some(p) = self.phases.last_mut() {
                p.finish();
            }
            self.phases.push(PhaseScan::new(phase, name, t, self.missed));
        }
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, reason = "a cycle count")]
        let missed = if missed.is_finite() && missed >= 0.0 { missed as u64 } else { self.missed };
        self.missed_cycles(t, phase, missed, v[PERIOD]);
        self.contact_span(t, v[IN_CONTACT] != 0.0);
        let channels: [f64; CHANNELS] = std::array::from_fn(|i| match i {
            0 => f,
            1 => v[F_D],
            k => v[REQUIRED.len() - 6 + k],
        });
        self.envelope.push(t, &channels);
        let Some(p) = self.phases.last_mut() else { return };
        p.t1 = t;
        p.row.contact |= v[F_D] != 0.0;
        p.force.add(f);
        p.missed_after = missed;
        p.compute.record(v[COMPUTE]);
        p.envelope.push(t, &channels);
        if p.contact_seen {
            if contact_lost(p.prev_f, f, f_contact) {
                p.row.contact_losses += 1;
                if self.lift_offs.len() < MAX_MARKS {
                    self.lift_offs.push((t, f));
                } else {
                    self.lift_offs_dropped += 1;
                }
            }
        } else {
            p.contact_seen = f >= f_contact;
        }
        p.prev_f = f;
    }

    fn missed_cycles(&mut self, t: f64, phase: usize, missed: u64, period: f64) {
        if missed <= self.missed {
            return;
        }
        let n = missed - self.missed;
        self.missed = missed;
        let full = self.bursts.len() >= MAX_BURSTS;
        match self.bursts.last_mut() {
            Some(b) if b.phase == phase && t - b.t < BURST => {
                b.cycles += n;
                b.longest = b.longest.max(period);
            }
            _ if full => self.bursts_dropped += 1,
            _ => self.bursts.push(Burst { t, phase, cycles: n, longest: period }),
        }
    }

    fn contact_span(&mut self, t: f64, in_contact: bool) {
        match (self.open_contact, in_contact) {
            (None, true) => self.open_contact = Some(t),
            (Some(t0), false) => {
                self.open_contact = None;
                if self.contact.len() < MAX_MARKS {
                    self.contact.push((t0, t));
                } else {
                    self.contact_dropped += 1;
                }
            }
            _ => {}
        }
    }

    /// The per-phase table rows.
    pub fn rows(&self) -> Vec<PhaseRow> {
        self.phases.iter().map(|p| p.row.clone()).collect()
    }

    /// The name of phase `index`, as the trace wrote it.
    pub fn phase_name(&self, index: usize) -> &str {
        self.phases.iter().find(|p| p.index == index).map_or("?", |p| p.name.as_str())
    }
}

/// Reads the trace at `path` (opened as `file`) once; `f_contact` is the variant's contact
/// threshold (N).
pub fn scan(file: std::fs::File, path: &Path, f_contact: f64) -> Result<Scan, TraceError> {
    let mut reader = TraceReader::open(file, path, &REQUIRED, &GATES)?;
    let mut s = Scan::new();
    s.gates = GATES.iter().all(|g| reader.has(g));
    let mut values = [0.0; REQUIRED.len() + GATES.len()];
    let mut name = String::new();
    while reader.next_row(&mut values, &mut name)? {
        s.fold(&values, &name, f_contact);
    }
    if let Some(p) = s.phases.last_mut() {
        p.finish();
    }
    if let Some(t0) = s.open_contact.take() {
        s.contact.push((t0, s.t_end));
    }
    Ok(s)
}

/// Counts of `values` (read again from the trace, column `column`, times `scale`) in `bins`
/// equal bins over `[0, hi)`, and the number at or above `hi`; the timing histograms' second
/// pass, whose range the first pass's percentiles chose.
pub fn bin_column(
    file: std::fs::File,
    path: &Path,
    column: &'static str,
    scale: f64,
    hi: f64,
    bins: usize,
) -> Result<(Vec<u64>, u64), TraceError> {
    let mut reader = TraceReader::open(file, path, &[column], &[])?;
    let mut counts = vec![0u64; bins];
    let mut above = 0;
    let mut v = [0.0];
    let mut name = String::new();
    let mut first = true;
    while reader.next_row(&mut v, &mut name)? {
        // The period of the first row is not a period (the histogram of the run skips it too).
        if std::mem::take(&mut first) && column == "period_s" {
            continue;
        }
        let x = v[0] * scale;
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            clippy::cast_precision_loss,
            reason = "a bin"
        )]
        let i = (x / hi * bins as f64).floor().max(0.0) as usize;
        if x >= hi || !x.is_finite() {
            above += 1;
        } else {
            counts[i.min(bins - 1)] += 1;
        }
    }
    Ok((counts, above))
}
