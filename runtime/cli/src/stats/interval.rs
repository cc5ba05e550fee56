//! Intervals over seeds: the mean with a Student-t interval, a seeded percentile bootstrap, and
//! the paired margin `a − b` per seed.
//!
//! With the study's 10 seeds the t interval is the one to report for a mean: the percentile
//! bootstrap of a mean is known to be too narrow at small n (by about √((n − 1)/n) and the
//! t/normal quantile ratio; Efron & Tibshirani 1993, §13.4), so it is offered for statistics
//! with no closed form (the Sobol' indices, μ*) and as a cross-check.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use statrs::distribution::{Continuous, ContinuousCDF, StudentsT};

use super::{check_level, finite, mean, sample_sd, Result, StatsError};

/// The study's number of bootstrap resamples: the percentile interval's ends are the 2.5 % and
/// 97.5 % quantiles of the resampled statistic, and 2000 resamples put about 50 values beyond
/// each end (Efron & Tibshirani 1993, §19.3, ask for 1000 or more for interval ends).
pub const RESAMPLES: usize = 2000;

/// The least number of resamples [`bootstrap`] accepts.
pub const MIN_RESAMPLES: usize = 100;

/// A closed interval `[low, high]`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Interval {
    /// Lower end.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

impl Interval {
    /// `high − low`.
    pub fn width(&self) -> f64 {
        self.high - self.low
    }

    /// Whether `x` lies in the interval, ends included.
    pub fn contains(&self, x: f64) -> bool {
        self.low <= x && x <= self.high
    }
}

/// A point estimate with its interval.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// The estimate from all the data.
    pub value: f64,
    /// Its confidence interval.
    pub interval: Interval,
}

/// The `p` quantile of Student's t distribution with `df` degrees of freedom, computed for any
/// `df > 0`: t₀.₉₇₅ is 12.706 at df = 1, 2.262 at 9 and tends to the normal 1.960. statrs inverts
/// the regularised incomplete beta function, which loses digits beyond df ≈ 10⁴ (1.95985 instead
/// of 1.95997 at 10⁶); two Newton steps on its accurate CDF, `t ← t − (F(t) − p)/f(t)`, restore
/// them (each kept only if it brings F(t) closer to p).
pub fn t_quantile(p: f64, df: f64) -> Result<f64> {
    check_level(p)?;
    let d = StudentsT::new(0.0, 1.0, df).map_err(|_| StatsError::Parameter {
        what: "degrees of freedom",
        value: df,
        hint: "must be positive",
    })?;
    let mut t = d.inverse_cdf(p);
    for _ in 0..2 {
        let next = t - (d.cdf(t) - p) / d.pdf(t);
        if next.is_finite() && (d.cdf(next) - p).abs() < (d.cdf(t) - p).abs() {
            t = next;
        }
    }
    Ok(t)
}

/// The size, mean and sample standard deviation of a set of values (one per seed).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Number of values, at least 2.
    pub n: usize,
    /// Their mean.
    pub mean: f64,
    /// Their sample standard deviation (denominator n − 1).
    pub sd: f64,
}

impl Summary {
    /// The summary of `xs`: at least 2 values, all finite.
    pub fn of(xs: &[f64]) -> Result<Summary> {
        if xs.len() < 2 {
            return Err(StatsError::TooFew { what: "a mean's interval", need: 2, got: xs.len() });
        }
        finite("values", xs)?;
        Ok(Summary { n: xs.len(), mean: mean(xs), sd: sample_sd(xs) })
    }

    /// The standard error of the mean, `sd / √n`.
    #[allow(clippy::cast_precision_loss, reason = "counts far below 2^52")]
    pub fn se(&self) -> f64 {
        self.sd / (self.n as f64).sqrt()
    }

    /// The degrees of freedom of the t statistic, `n − 1`.
    #[allow(clippy::cast_precision_loss, reason = "counts far below 2^52")]
    pub fn df(&self) -> f64 {
        (self.n - 1) as f64
    }

    /// The two-sided Student-t interval of the mean at `level`:
    /// `mean ± t_{(1+level)/2, n−1} · sd/√n` (Student 1908). Zero width when every value is equal.
    pub fn t_interval(&self, level: f64) -> Result<Estimate> {
        check_level(level)?;
        let half = t_quantile(0.5 + level / 2.0, self.df())? * self.se();
        Ok(Estimate {
            value: self.mean,
            interval: Interval { low: self.mean - half, high: self.mean + half },
        })
    }
}

/// The mean of `xs` (one value per seed, at least 2) with its two-sided Student-t interval at
/// `level` (see [`Summary::t_interval`]).
pub fn mean_t(xs: &[f64], level: f64) -> Result<Estimate> {
    Summary::of(xs)?.t_interval(level)
}

/// The seeded percentile bootstrap interval of a statistic of `n` rows (Efron & Tibshirani 1993,
/// §13.3): `resamples` times, draw `n` row indices uniformly with replacement (ChaCha8 from
/// `seed`), evaluate `stat` on them; the interval's ends are the `(1 − level)/2` and
/// `(1 + level)/2` quantiles of those values (linear interpolation between order statistics,
/// Hyndman & Fan's type 7). The same `seed` gives the same interval.
///
/// A resample whose statistic is not finite (a resampled variance of 0, say) is an error,
/// not skipped: skipping would bias the interval.
pub fn bootstrap(
    n: usize,
    resamples: usize,
    seed: u64,
    level: f64,
    mut stat: impl FnMut(&[usize]) -> f64,
) -> Result<Interval> {
    let mut one = bootstrap_many(n, 1, resamples, seed, level, |rows, out| out[0] = stat(rows))?;
    Ok(one.remove(0))
}

/// [`bootstrap`] of `count` statistics at once, on the same resamples: `stat(rows, out)` writes
/// the `count` statistics of one resample into `out`. One interval per statistic.
pub fn bootstrap_many(
    n: usize,
    count: usize,
    resamples: usize,
    seed: u64,
    level: f64,
    mut stat: impl FnMut(&[usize], &mut [f64]),
) -> Result<Vec<Interval>> {
    check_level(level)?;
    if n < 2 {
        return Err(StatsError::TooFew { what: "a bootstrap", need: 2, got: n });
    }
    if resamples < MIN_RESAMPLES {
        return Err(StatsError::TooFew {
            what: "a bootstrap's resamples",
            need: MIN_RESAMPLES,
            got: resamples,
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut rows = vec![0usize; n];
    let mut out = vec![0.0; count];
    let mut values = vec![Vec::with_capacity(resamples); count];
    for _ in 0..resamples {
        rows.iter_mut().for_each(|r| *r = rng.gen_range(0..n));
        stat(&rows, &mut out);
        values.iter_mut().zip(&out).for_each(|(v, &x)| v.push(x));
    }
    values
        .iter_mut()
        .map(|v| {
            finite("a bootstrap statistic", v)?;
            v.sort_by(f64::total_cmp);
            Ok(Interval {
                low: quantile_sorted(v, 0.5 - level / 2.0),
                high: quantile_sorted(v, 0.5 + level / 2.0),
            })
        })
        .collect()
}

/// The `q` quantile of sorted, non-empty `xs` by linear interpolation between order statistics
/// (Hyndman & Fan 1996, type 7: position `q (n − 1)`).
#[allow(
    clippy::cast_precision_loss,
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss,
    reason = "small counts"
)]
fn quantile_sorted(xs: &[f64], q: f64) -> f64 {
    let pos = q * (xs.len() - 1) as f64;
    let i = pos.floor() as usize;
    let frac = pos - i as f64;
    match xs.get(i + 1) {
        Some(next) => xs[i] + frac * (next - xs[i]),
        None => xs[i],
    }
}

/// The mean of `xs` (at least 2, finite) with its seeded percentile bootstrap interval
/// (see [`bootstrap`]).
pub fn bootstrap_mean(xs: &[f64], resamples: usize, seed: u64, level: f64) -> Result<Estimate> {
    finite("values", xs)?;
    let interval = bootstrap(xs.len(), resamples, seed, level, |rows| {
        #[allow(clippy::cast_precision_loss, reason = "counts far below 2^52")]
        let n = rows.len() as f64;
        rows.iter().map(|&r| xs[r]).sum::<f64>() / n
    })?;
    Ok(Estimate { value: mean(xs), interval })
}

/// The paired margin per seed: for every seed of `a`, `a − b` at the same seed, in `a`'s order.
/// Pairing by seed is what makes the margin's variance small: both controllers saw the same noise
/// sequence. Each input holds `(seed, value)`; the two must hold the same seeds, each once.
pub fn paired(a: &[(u64, f64)], b: &[(u64, f64)]) -> Result<Vec<(u64, f64)>> {
    if a.len() != b.len() {
        return Err(StatsError::Length {
            what: "paired margin (b against a)",
            expected: a.len(),
            got: b.len(),
        });
    }
    let mut b_sorted: Vec<(u64, f64)> = b.to_vec();
    b_sorted.sort_by_key(|&(s, _)| s);
    if let Some(w) = b_sorted.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(StatsError::Seeds { seed: w[0].0, problem: "appears twice in b" });
    }
    let mut seen = std::collections::HashSet::with_capacity(a.len());
    a.iter()
        .map(|&(seed, va)| {
            if !seen.insert(seed) {
                return Err(StatsError::Seeds { seed, problem: "appears twice in a" });
            }
            match b_sorted.binary_search_by_key(&seed, |&(s, _)| s) {
                Ok(j) => Ok((seed, va - b_sorted[j].1)),
                Err(_) => Err(StatsError::Seeds { seed, problem: "is in a but not in b" }),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::LEVEL;

    /// t₀.₉₇₅ quantiles from the standard tables (Fisher & Yates; the values R's `qt(0.975, df)`
    /// prints), to 6 digits.
    #[test]
    fn t_quantiles_match_the_tables_at_small_and_large_df() {
        for (df, t) in [
            (1.0, 12.706_205),
            (2.0, 4.302_653),
            (4.0, 2.776_445),
            (9.0, 2.262_157),
            (19.0, 2.093_024),
            (30.0, 2.042_272),
            (1e5, 1.959_988),
            (1e6, 1.959_966),
        ] {
            let got = t_quantile(0.975, df).unwrap();
            assert!((got - t).abs() < 2e-6, "df {df}: {got} against {t}");
        }
        assert!((t_quantile(0.95, 9.0).unwrap() - 1.833_113).abs() < 2e-6);
        assert!(t_quantile(0.975, 0.0).is_err());
        assert!(t_quantile(1.0, 3.0).is_err());
    }

    /// A hand-worked interval: 1..=5 has mean 3, sd √2.5, se √0.5; t₀.₉₇₅,₄ = 2.776445.
    #[test]
    fn the_t_interval_of_one_to_five_is_worked_by_hand() {
        let e = mean_t(&[1.0, 2.0, 3.0, 4.0, 5.0], LEVEL).unwrap();
        let half = 2.776_445 * 0.5f64.sqrt();
        assert_eq!(e.value, 3.0);
        assert!(
            (e.interval.low - (3.0 - half)).abs() < 1e-5 && (e.interval.high - (3.0 + half)).abs() < 1e-5,
            "{e:?}"
        );
        let flat = mean_t(&[2.5; 4], LEVEL).unwrap();
        assert_eq!(flat.interval, Interval { low: 2.5, high: 2.5 });
    }

    #[test]
    fn bad_inputs_are_errors_not_panics() {
        assert!(matches!(mean_t(&[1.0], LEVEL), Err(StatsError::TooFew { need: 2, got: 1, .. })));
        assert!(matches!(mean_t(&[1.0, f64::NAN], LEVEL), Err(StatsError::NotFinite { index: 1, .. })));
        assert!(matches!(mean_t(&[1.0, 2.0], 95.0), Err(StatsError::BadLevel(_))));
        assert!(bootstrap_mean(&[1.0], RESAMPLES, 1, LEVEL).is_err());
        assert!(bootstrap_mean(&[1.0, 2.0], 10, 1, LEVEL).is_err());
        assert!(bootstrap(5, RESAMPLES, 1, LEVEL, |_| f64::NAN).is_err());
    }

    /// The bootstrap is reproducible for a seed, contains the mean, and for 40 well-spread values
    /// is close to the t interval (the two agree to within a few percent of the width at n = 40).
    #[test]
    fn the_bootstrap_is_seeded_and_near_the_t_interval_for_moderate_n() {
        let xs: Vec<f64> = (0..40).map(|i| f64::from(i * 37 % 40) * 0.25).collect();
        let a = bootstrap_mean(&xs, RESAMPLES, 7, LEVEL).unwrap();
        assert_eq!(a, bootstrap_mean(&xs, RESAMPLES, 7, LEVEL).unwrap());
        assert_ne!(a, bootstrap_mean(&xs, RESAMPLES, 8, LEVEL).unwrap());
        let t = mean_t(&xs, LEVEL).unwrap();
        assert!(a.interval.contains(a.value));
        let w = t.interval.width();
        assert!(
            (a.interval.low - t.interval.low).abs() < 0.1 * w
                && (a.interval.high - t.interval.high).abs() < 0.1 * w,
            "{a:?} {t:?}"
        );
        let flat = bootstrap_mean(&[4.0; 10], RESAMPLES, 1, LEVEL).unwrap();
        assert_eq!(flat.interval, Interval { low: 4.0, high: 4.0 });
    }

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let xs = [1.0, 2.0, 4.0, 8.0];
        assert_eq!(quantile_sorted(&xs, 0.0), 1.0);
        assert_eq!(quantile_sorted(&xs, 1.0), 8.0);
        assert_eq!(quantile_sorted(&xs, 0.5), 3.0);
        assert!((quantile_sorted(&xs, 0.9) - 6.8).abs() < 1e-12);
    }

    #[test]
    fn paired_margins_match_by_seed_whatever_the_order() {
        let a = [(3, 10.0), (1, 5.0), (2, 7.0)];
        let b = [(1, 4.0), (2, 8.0), (3, 1.0)];
        assert_eq!(paired(&a, &b).unwrap(), vec![(3, 9.0), (1, 1.0), (2, -1.0)]);
        assert!(matches!(paired(&a, &b[..2]), Err(StatsError::Length { .. })));
        assert!(matches!(
            paired(&a, &[(1, 0.0), (2, 0.0), (4, 0.0)]),
            Err(StatsError::Seeds { seed: 3, .. })
        ));
        assert!(matches!(
            paired(&a, &[(1, 0.0), (1, 0.0), (3, 0.0)]),
            Err(StatsError::Seeds { seed: 1, .. })
        ));
        assert!(matches!(
            paired(&[(1, 0.0), (1, 0.0)], &[(1, 0.0), (2, 0.0)]),
            Err(StatsError::Seeds { seed: 1, .. })
        ));
    }
}
