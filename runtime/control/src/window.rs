//! Sliding-window standard deviation in O(1) per sample, for `STD(x_c − x)` (paper §4.4).
//!
//! Two accumulators: `sliding` (Welford mean and M2) is updated by replace-oldest (add new,
//! remove old) every sample; `fresh` (sums shifted by the block's first sample) is restarted
//! every `N_w` samples and only ever adds. After `N_w` additions
//! `fresh` holds exactly the current window, computed without any removal, and replaces
//! `sliding`. Rounding drift from removals therefore lives at most `N_w` samples, every step costs
//! the same constant work (no periodic O(N_w) recomputation), and the ring is allocated once.
//! Accuracy: removing a sample cancels, so the variance carries an absolute error of about
//! ulp(|x|) times the spread of the last 2·N_w samples; for STD(x_c − x) in metres that is below
//! 1e-15 m², far under the RQ-SFM universe [0, 2 mm].

/// Mean and sum of squared deviations of a set of samples.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Welford {
    n: usize,
    mean: f64,
    m2: f64,
}

impl Welford {
    #[inline]
    fn add(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        #[allow(clippy::cast_precision_loss, reason = "window lengths are far below 2^52")]
        let n = self.n as f64;
        self.mean += d / n;
        self.m2 += d * (x - self.mean);
    }
}

/// Shifted sums of an add-only block: `s1 = Σ(x − c)`, `s2 = Σ(x − c)²` about the block's first
/// sample `c`; no division per sample.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Shifted {
    n: usize,
    c: f64,
    s1: f64,
    s2: f64,
}

impl Shifted {
    #[inline]
    fn add(&mut self, x: f64) {
        if self.n == 0 {
            self.c = x;
        }
        let d = x - self.c;
        self.n += 1;
        self.s1 += d;
        self.s2 += d * d;
    }

    /// Mean and M2 of the block (one division per block).
    fn welford(&self) -> Welford {
        #[allow(clippy::cast_precision_loss, reason = "window lengths are far below 2^52")]
        let n = self.n as f64;
        let mean_shift = self.s1 / n;
        Welford { n: self.n, mean: self.c + mean_shift, m2: (self.s2 - self.s1 * mean_shift).max(0.0) }
    }
}

/// Population standard deviation of the last `N_w` samples (of all samples before the window is full).
#[derive(Debug, Clone)]
pub struct SlidingStd {
    ring: Vec<f64>,
    head: usize,
    inv_n: f64,
    sliding: Welford,
    fresh: Shifted,
}

impl SlidingStd {
    /// A window of `n_w ≥ 1` samples; the ring is allocated here, once.
    pub fn new(n_w: usize) -> Self {
        let n_w = n_w.max(1);
        #[allow(clippy::cast_precision_loss, reason = "window lengths are far below 2^52")]
        let inv_n = 1.0 / n_w as f64;
        SlidingStd {
            ring: vec![0.0; n_w],
            head: 0,
            inv_n,
            sliding: Welford::default(),
            fresh: Shifted::default(),
        }
    }

    /// Window length N_w.
    pub fn len(&self) -> usize {
        self.ring.len()
    }

    /// Always false: a window holds at least one slot.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Forgets every sample.
    pub fn reset(&mut self) {
        self.head = 0;
        self.sliding = Welford::default();
        self.fresh = Shifted::default();
    }

    /// Adds a sample (a non-finite sample poisons the window until the next exact refresh after
    /// it has left) and returns the standard deviation.
    #[inline]
    pub fn push(&mut self, x: f64) -> f64 {
        let n_w = self.ring.len();
        if self.sliding.n < n_w {
            self.sliding.add(x);
        } else {
            let old = self.ring[self.head];
            let mean_old = self.sliding.mean;
            self.sliding.mean += (x - old) * self.inv_n;
            self.sliding.m2 =
                (self.sliding.m2 + (x - old) * (x - self.sliding.mean + old - mean_old)).max(0.0);
        }
        self.ring[self.head] = x;
        self.head += 1;
        if self.head == n_w {
            self.head = 0;
        }
        self.fresh.add(x);
        if self.fresh.n == n_w {
            self.sliding = self.fresh.welford();
            self.fresh = Shifted::default();
        }
        self.std()
    }

    /// Current standard deviation (0 with fewer than two samples).
    #[inline]
    pub fn std(&self) -> f64 {
        if self.sliding.n < 2 {
            return 0.0;
        }
        let m2_over_n = if self.sliding.n == self.ring.len() {
            self.sliding.m2 * self.inv_n
        } else {
            #[allow(clippy::cast_precision_loss, reason = "window lengths are far below 2^52")]
            let n = self.sliding.n as f64;
            self.sliding.m2 / n
        };
        m2_over_n.max(0.0).sqrt()
    }
}
#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn exact(xs: &[f64]) -> f64 {
        let n = xs.len() as f64;
        let m = xs.iter().sum::<f64>() / n;
        (xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n).sqrt()
    }

    #[test]
    fn matches_exact_window_std() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for n_w in [2usize, 3, 17, 200] {
            let mut w = SlidingStd::new(n_w);
            let mut all = Vec::new();
            for k in 0..5000 {
                // A large offset with a small spread: the hard case for naive Σx² − (Σx)²/n.
                let x = 1.0e3 + 1e-4 * rng.gen::<f64>() + if k > 2500 { 5.0 } else { 0.0 };
                all.push(x);
                let s = w.push(x);
                let lo = all.len().saturating_sub(n_w);
                let e = exact(&all[lo..]);
                // Removal cancels: the variance's absolute error is about ulp(|x|) times the
                // spread of the last 2·N_w samples, until the next exact refresh.
                let recent = &all[all.len().saturating_sub(2 * n_w)..];
                let spread = recent.iter().cloned().fold(f64::MIN, f64::max)
                    - recent.iter().cloned().fold(f64::MAX, f64::min);
                let tol = 1e-14 * 1.0e3 * spread + 1e-9 * e * e;
                assert!((s * s - e * e).abs() <= tol, "n_w {n_w} k {k}: {s} vs {e}");
            }
        }
    }

    #[test]
    fn hand_computed() {
        let mut w = SlidingStd::new(3);
        w.push(1.0);
        assert_eq!(w.std(), 0.0);
        w.push(3.0);
        assert!((w.std() - 1.0).abs() < 1e-15);
        w.push(5.0); // {1,3,5}: var = 8/3
        assert!((w.std() - (8.0f64 / 3.0).sqrt()).abs() < 1e-15);
        w.push(5.0); // {3,5,5}: mean 13/3, var = (16/9 + 4/9 + 4/9)/3 = 8/9
        assert!((w.std() - (8.0f64 / 9.0).sqrt()).abs() < 1e-14);
    }
}
