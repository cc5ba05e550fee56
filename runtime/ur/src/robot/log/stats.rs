//! Bounded accumulators the log writer folds every record into: cycle-timing histograms and
//! a min/max envelope of the profile channels. Their size is fixed when they are built and
//! does not grow with the run.

use super::super::task::Record;

/// Sub-buckets per power of two of [`Histogram`] (2^7): a bucket spans a factor 1 + 1/128.
const SUB_BITS: u32 = 7;
const SUB: usize = 1 << SUB_BITS;
/// Smallest binary exponent kept apart (2^-30 s ≈ 0.93 ns); smaller values share bucket 0.
const MIN_EXP: i32 = -30;
/// Largest binary exponent kept apart (values ≥ 2^10 s share the last bucket).
const MAX_EXP: i32 = 10;
#[allow(clippy::cast_sign_loss, reason = "MAX_EXP > MIN_EXP")]
const BUCKETS: usize = (MAX_EXP - MIN_EXP) as usize * SUB + 2;

/// Relative error of a [`Histogram`] percentile inside its range: the bucket's midpoint is
/// reported, and a bucket spans a factor 1 + 2^-7, so the error is at most 2^-8 ≈ 0.39 %.
pub const HISTOGRAM_RELATIVE_ERROR: f64 = 1.0 / 256.0;

/// A log-bucket histogram of non-negative durations (s): 128 buckets per power of two from
/// 2^-30 s to 2^10 s (5122 counters, 41 KB), and the exact minimum and maximum. Percentiles by
/// nearest rank, within [`HISTOGRAM_RELATIVE_ERROR`] of the exact one; the 100th is the exact
/// maximum.
#[derive(Clone, PartialEq)]
pub struct Histogram {
    counts: Vec<u64>,
    total: u64,
    min: f64,
    max: f64,
}

impl std::fmt::Debug for Histogram {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Histogram {{ total: {}, min: {}, max: {} }}", self.total, self.min, self.max)
    }
}

impl Default for Histogram {
    fn default() -> Self {
        Self::new()
    }
}

impl Histogram {
    /// An empty histogram (allocates its counters once).
    pub fn new() -> Self {
        Self { counts: vec![0; BUCKETS], total: 0, min: f64::INFINITY, max: f64::NEG_INFINITY }
    }

    fn index(v: f64) -> usize {
        if v.is_nan() || v < f64::MIN_POSITIVE {
            return 0;
        }
        let bits = v.to_bits();
        #[allow(clippy::cast_possible_truncation, clippy::cast_possible_wrap, reason = "11 bits")]
        let exp = ((bits >> 52) & 0x7ff) as i32 - 1023;
        if exp < MIN_EXP {
            return 0;
        }
        if exp >= MAX_EXP {
            return BUCKETS - 1;
        }
        #[allow(clippy::cast_possible_truncation, reason = "7 bits")]
        let sub = ((bits >> (52 - SUB_BITS)) & (SUB as u64 - 1)) as usize;
        #[allow(clippy::cast_sign_loss, reason = "exp >= MIN_EXP")]
        let e = (exp - MIN_EXP) as usize;
        1 + e * SUB + sub
    }

    /// The midpoint of bucket `i` (0 < i < BUCKETS - 1).
    fn midpoint(i: usize) -> f64 {
        let (e, sub) = ((i - 1) / SUB, (i - 1) % SUB);
        #[allow(clippy::cast_possible_truncation, clippy::cast_possible_wrap, reason = "< 41")]
        let base = 2f64.powi(MIN_EXP + e as i32);
        #[allow(clippy::cast_precision_loss, reason = "< 128")]
        let frac = (sub as f64 + 0.5) / SUB as f64;
        base * (1.0 + frac)
    }

    /// Counts `v` (s).
    pub fn record(&mut self, v: f64) {
        self.counts[Self::index(v)] += 1;
        self.total += 1;
        self.min = self.min.min(v);
        self.max = self.max.max(v);
    }

    /// Values counted.
    pub fn count(&self) -> u64 {
        self.total
    }

    /// The `p`-th percentile (0 < p ≤ 100) by nearest rank; NaN when empty.
    pub fn percentile(&self, p: f64) -> f64 {
        if self.total == 0 {
            return f64::NAN;
        }
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            clippy::cast_precision_loss,
            reason = "a rank inside the count"
        )]
        let rank = ((p * self.total as f64 / 100.0).ceil() as u64).clamp(1, self.total);
        if rank == self.total {
            return self.max;
        }
        let mut seen = 0;
        for (i, &c) in self.counts.iter().enumerate() {
            seen += c;
            if seen >= rank {
                return match i {
                    0 => self.min,
                    i if i == BUCKETS - 1 => self.max,
                    i => Self::midpoint(i).clamp(self.min, self.max),
                };
            }
        }
        self.max
    }
}

/// The profile channels the writer keeps an envelope of, in this order (labels with units).
pub const PROFILE_CHANNELS: [&str; 7] = [
    "force F (N)",
    "desired force F_d (N)",
    "mass λ_M,3 (kg)",
    "damping λ_D,3 (N·s/m)",
    "tank T (J)",
    "z (m)",
    "z_c (m)",
];

/// A record's values of [`PROFILE_CHANNELS`].
pub fn profile_values(r: &Record) -> [f64; 7] {
    [r.f, r.f_d, r.out.lambda_m3, r.out.lambda_d3, r.out.tank, r.x[2], r.out.x_c[2]]
}

/// Buckets of the profile envelope: 1024, about one per pixel of the 900-pixel-wide figure.
pub const ENVELOPE_BUCKETS: usize = 1024;

/// One bucket of consecutive samples: first and last time, and per channel the minimum and
/// maximum with the index of the sample that held them.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Bucket<const N: usize> {
    t0: f64,
    t1: f64,
    n: u64,
    lo: [(f64, u64); N],
    hi: [(f64, u64); N],
}

impl<const N: usize> Bucket<N> {
    fn new(k: u64, t: f64, v: &[f64; N]) -> Self {
        let at = v.map(|x| (x, k));
        Self { t0: t, t1: t, n: 1, lo: at, hi: at }
    }

    fn add(&mut self, k: u64, t: f64, v: &[f64; N]) {
        self.t1 = t;
        self.n += 1;
        for (i, &x) in v.iter().enumerate() {
            if x < self.lo[i].0 || self.lo[i].0.is_nan() {
                self.lo[i] = (x, k);
            }
            if x > self.hi[i].0 || self.hi[i].0.is_nan() {
                self.hi[i] = (x, k);
            }
        }
    }

    fn merge(a: &Self, b: &Self) -> Self {
        let mut m = *a;
        m.t1 = b.t1;
        m.n += b.n;
        for i in 0..N {
            if b.lo[i].0 < m.lo[i].0 || m.lo[i].0.is_nan() {
                m.lo[i] = b.lo[i];
            }
            if b.hi[i].0 > m.hi[i].0 || m.hi[i].0.is_nan() {
                m.hi[i] = b.hi[i];
            }
        }
        m
    }
}

/// A min/max decimation of `N` channels into at most `buckets` buckets of consecutive samples:
/// when the buckets are full, neighbours merge pairwise and a bucket holds twice as many
/// samples. Memory is fixed at construction; every sample's extremes survive, so a spike of
/// one cycle shows in the figure.
#[derive(Clone, PartialEq)]
pub struct Envelope<const N: usize> {
    buckets: Vec<Bucket<N>>,
    limit: usize,
    width: u64,
    count: u64,
}

impl<const N: usize> std::fmt::Debug for Envelope<N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Envelope {{ samples: {}, buckets: {}, width: {} }}",
            self.count,
            self.buckets.len(),
            self.width
        )
    }
}

impl<const N: usize> Envelope<N> {
    /// An empty envelope of at most `buckets` (even, ≥ 2) buckets.
    pub fn new(buckets: usize) -> Self {
        let limit = (buckets.max(2) / 2) * 2;
        Self { buckets: Vec::with_capacity(limit), limit, width: 1, count: 0 }
    }

    /// Adds sample `v` at time `t`.
    pub fn push(&mut self, t: f64, v: &[f64; N]) {
        let k = self.count;
        self.count += 1;
        if !k.is_multiple_of(self.width) {
            if let Some(b) = self.buckets.last_mut() {
                b.add(k, t, v);
                return;
            }
        }
        if self.buckets.len() == self.limit {
            for i in 0..self.limit / 2 {
                self.buckets[i] = Bucket::merge(&self.buckets[2 * i], &self.buckets[2 * i + 1]);
            }
            self.buckets.truncate(self.limit / 2);
            self.width *= 2;
        }
        self.buckets.push(Bucket::new(k, t, v));
    }

    /// Samples pushed.
    pub fn samples(&self) -> u64 {
        self.count
    }

    /// The decimated series: one point per single-sample bucket, otherwise two (at the
    /// bucket's first and last time), each channel's minimum and maximum in the order they
    /// occurred. Returns the times and one series per channel.
    pub fn points(&self) -> (Vec<f64>, [Vec<f64>; N]) {
        let mut t = Vec::with_capacity(2 * self.buckets.len());
        let mut v: [Vec<f64>; N] = std::array::from_fn(|_| Vec::with_capacity(2 * self.buckets.len()));
        for b in &self.buckets {
            if b.n == 1 {
                t.push(b.t0);
                for (i, s) in v.iter_mut().enumerate() {
                    s.push(b.lo[i].0);
                }
                continue;
            }
            t.extend([b.t0, b.t1]);
            for (i, s) in v.iter_mut().enumerate() {
                let (lo, hi) = (b.lo[i], b.hi[i]);
                if lo.1 <= hi.1 {
                    s.extend([lo.0, hi.0]);
                } else {
                    s.extend([hi.0, lo.0]);
                }
            }
        }
        (t, v)
    }
}

/// Running mean and variance (Welford) with the extremes, of one value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moments {
    /// Samples.
    pub n: u64,
    /// Mean.
    pub mean: f64,
    m2: f64,
    /// Smallest sample (∞ when empty).
    pub min: f64,
    /// Largest sample (−∞ when empty).
    pub max: f64,
}

impl Default for Moments {
    fn default() -> Self {
        Self { n: 0, mean: 0.0, m2: 0.0, min: f64::INFINITY, max: f64::NEG_INFINITY }
    }
}

impl Moments {
    /// Adds `v`.
    pub fn add(&mut self, v: f64) {
        self.n += 1;
        #[allow(clippy::cast_precision_loss, reason = "sample counts are far below 2^52")]
        let n = self.n as f64;
        let d = v - self.mean;
        self.mean += d / n;
        self.m2 += d * (v - self.mean);
        self.min = self.min.min(v);
        self.max = self.max.max(v);
    }

    /// Population standard deviation (NaN when empty).
    pub fn std(&self) -> f64 {
        #[allow(clippy::cast_precision_loss, reason = "sample counts are far below 2^52")]
        let n = self.n as f64;
        (self.m2 / n).sqrt()
    }
}

/// What the writer folded of one phase: the force along F_d, the missed cycles and the
/// controller's compute time.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseStats {
    /// Records of the phase.
    pub records: u64,
    /// The measured force along F_d (`f`), N.
    pub force: Moments,
    /// The run's missed-cycle count before the phase's first record.
    pub missed_before: u64,
    /// The run's missed-cycle count at the phase's last record.
    pub missed_after: u64,
    /// Wall time of the controller step (s).
    pub compute: Histogram,
}

impl PhaseStats {
    fn new() -> Self {
        Self {
            records: 0,
            force: Moments::default(),
            missed_before: 0,
            missed_after: 0,
            compute: Histogram::new(),
        }
    }

    /// Cycles missed during the phase.
    pub fn missed(&self) -> u64 {
        self.missed_after.saturating_sub(self.missed_before)
    }
}

/// What the writer folded: timing histograms, missed cycles, cycles in contact and the
/// profile envelope, and the same per phase ([`PhaseStats`]). Fixed size (about 0.4 MB, and
/// 41 KB per phase), allocated before the run starts.
#[derive(Debug, Clone, PartialEq)]
pub struct LogStats {
    /// Records folded.
    pub records: u64,
    /// Wall time between packages (s), from the second record on.
    pub period: Histogram,
    /// Wall time of the controller step (s).
    pub compute: Histogram,
    /// Missed cycles of the last record folded.
    pub missed: u64,
    /// Records with the controller in contact.
    pub in_contact: u64,
    /// Records not [`Record::finite`], in all.
    pub non_finite: u64,
    /// Records not [`Record::finite`], per phase (one counter per phase, sized at the start).
    pub non_finite_by_phase: Vec<u64>,
    /// Min/max envelope of [`PROFILE_CHANNELS`] against the run time `t`.
    pub profile: Envelope<7>,
    /// Per phase (one per phase, sized at the start).
    pub phases: Vec<PhaseStats>,
}

impl Default for LogStats {
    fn default() -> Self {
        Self::new(0)
    }
}

impl LogStats {
    /// Empty accumulators for a task of `phases` phases.
    pub fn new(phases: usize) -> Self {
        Self {
            non_finite_by_phase: vec![0; phases],
            records: 0,
            period: Histogram::new(),
            compute: Histogram::new(),
            missed: 0,
            in_contact: 0,
            non_finite: 0,
            profile: Envelope::new(ENVELOPE_BUCKETS),
            phases: (0..phases).map(|_| PhaseStats::new()).collect(),
        }
    }

    /// Folds one record.
    pub fn fold(&mut self, r: &Record) {
        let missed_before = self.missed;
        if self.records > 0 {
            self.period.record(r.period);
        }
        self.records += 1;
        self.compute.record(r.compute);
        self.missed = r.missed;
        self.in_contact += u64::from(r.out.in_contact);
        if !r.finite() {
            self.non_finite += 1;
            if let Some(n) = self.non_finite_by_phase.get_mut(r.phase) {
                *n += 1;
            }
        }
        self.profile.push(r.t, &profile_values(r));
        if let Some(p) = self.phases.get_mut(r.phase) {
            if p.records == 0 {
                // The previous record's count: a gap this record closes belongs to its phase.
                p.missed_before = missed_before;
            }
            p.records += 1;
            p.force.add(r.f);
            p.missed_after = r.missed;
            p.compute.record(r.compute);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact nearest-rank percentile of sorted values (the test's oracle).
    fn nearest_rank(sorted: &[f64], p: f64) -> f64 {
        let i = ((p * sorted.len() as f64 / 100.0).ceil() as usize).clamp(1, sorted.len()) - 1;
        sorted[i]
    }

    #[test]
    fn percentiles_within_the_stated_relative_error() {
        // Periods around 2 ms with a tail, and compute times around 1 µs: 10^5 values.
        let mut xs: Vec<f64> = (0..100_000u32)
            .map(|i| 1e-6 * (1.0 + f64::from(i % 997) * 3.7 + f64::from(i / 1000).powi(3)))
            .collect();
        let mut h = Histogram::new();
        for &x in &xs {
            h.record(x);
        }
        xs.sort_by(f64::total_cmp);
        for p in [1.0, 50.0, 90.0, 99.0, 99.9, 99.99] {
            let (exact, got) = (nearest_rank(&xs, p), h.percentile(p));
            assert!(((got - exact) / exact).abs() <= HISTOGRAM_RELATIVE_ERROR, "p{p}: {got} vs {exact}");
        }
        assert_eq!(h.percentile(100.0), *xs.last().unwrap());
        assert_eq!(h.count(), 100_000);
        assert!(Histogram::new().percentile(50.0).is_nan());
        let mut z = Histogram::new();
        z.record(0.0);
        z.record(0.0);
        z.record(5.0);
        assert_eq!(z.percentile(50.0), 0.0);
    }

    #[test]
    fn envelope_keeps_every_extreme_in_bounded_memory() {
        let mut e: Envelope<2> = Envelope::new(8);
        for k in 0..1000u32 {
            let spike = if k == 517 { 100.0 } else { 0.0 };
            let dip = if k == 901 { -50.0 } else { 0.0 };
            e.push(f64::from(k), &[spike, dip]);
        }
        assert_eq!(e.samples(), 1000);
        let (t, [a, b]) = e.points();
        assert!(t.len() <= 16 && a.len() == t.len() && b.len() == t.len());
        assert_eq!(t.first(), Some(&0.0));
        assert_eq!(t.last(), Some(&999.0));
        assert!(t.windows(2).all(|w| w[0] <= w[1]), "time is ordered");
        assert_eq!(a.iter().copied().fold(f64::MIN, f64::max), 100.0);
        assert_eq!(a.iter().copied().fold(f64::MAX, f64::min), 0.0);
        assert_eq!(b.iter().copied().fold(f64::MAX, f64::min), -50.0);
        // A short run keeps every sample as it was.
        let mut s: Envelope<1> = Envelope::new(8);
        for k in 0..5u32 {
            s.push(f64::from(k), &[f64::from(k * k)]);
        }
        assert_eq!(s.points(), (vec![0.0, 1.0, 2.0, 3.0, 4.0], [vec![0.0, 1.0, 4.0, 9.0, 16.0]]));
    }
}
