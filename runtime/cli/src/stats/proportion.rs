//! The Wilson score interval of a proportion (Wilson 1927): the box fraction in which a claim
//! holds. Unlike the normal ("Wald") interval it stays inside [0, 1], is not of zero width at
//! `k = 0` or `k = n`, and covers close to its level at small n (Brown, Cai & DasGupta 2001).
//!
//! A box fraction is `k` points where the claim holds out of `n` decided points; a point whose
//! claimed winner does not track is a fail and belongs in `n` (`../shared/notes/sensitivity.md`).

use statrs::distribution::{ContinuousCDF, Normal};

use super::{check_level, Estimate, Interval, Result, StatsError};

/// The proportion `k/n` with its two-sided Wilson score interval at `level`: with
/// `z = Φ⁻¹((1 + level)/2)` and `p̂ = k/n`,
/// `(p̂ + z²/2n ± z √(p̂(1 − p̂)/n + z²/4n²)) / (1 + z²/n)`. At `k = 0` the low end is 0 and at
/// `k = n` the high end is 1, exactly. `n` must be positive and `k ≤ n`.
pub fn wilson(k: u64, n: u64, level: f64) -> Result<Estimate> {
    check_level(level)?;
    if n == 0 {
        return Err(StatsError::TooFew { what: "a proportion", need: 1, got: 0 });
    }
    if k > n {
        #[allow(clippy::cast_precision_loss, reason = "counts far below 2^52")]
        let value = k as f64;
        return Err(StatsError::Parameter {
            what: "successes k",
            value,
            hint: "must not exceed the number of points n",
        });
    }
    let z = Normal::standard().inverse_cdf(0.5 + level / 2.0);
    #[allow(clippy::cast_precision_loss, reason = "counts far below 2^52")]
    let (kf, nf) = (k as f64, n as f64);
    let p = kf / nf;
    let z2n = z * z / nf;
    let centre = (p + z2n / 2.0) / (1.0 + z2n);
    let half = z * (p * (1.0 - p) / nf + z2n / (4.0 * nf)).sqrt() / (1.0 + z2n);
    let low = if k == 0 { 0.0 } else { (centre - half).max(0.0) };
    let high = if k == n { 1.0 } else { (centre + half).min(1.0) };
    Ok(Estimate { value: p, interval: Interval { low, high } })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::LEVEL;

    /// Values that statsmodels' `proportion_confint(k, n, method="wilson")` prints.
    #[test]
    fn wilson_matches_known_intervals_at_the_ends_and_at_small_n() {
        for (k, n, lo, hi) in [
            (0, 10, 0.0, 0.277_532_800),
            (10, 10, 0.722_467_200, 1.0),
            (5, 10, 0.236_593_091, 0.763_406_909),
            (1, 3, 0.061_491_945, 0.792_340_399),
            (0, 1, 0.0, 0.793_450_686),
            (42, 54, 0.650_613_283, 0.868_045_834),
        ] {
            let e = wilson(k, n, LEVEL).unwrap();
            assert!(
                (e.interval.low - lo).abs() < 1e-8 && (e.interval.high - hi).abs() < 1e-8,
                "{k}/{n}: {e:?}"
            );
            #[allow(clippy::cast_precision_loss, reason = "small counts")]
            let p = k as f64 / n as f64;
            assert_eq!(e.value, p);
        }
        // k = 0 and k = n: closed forms z²/(n + z²) and n/(n + z²).
        let z2 = 1.959_963_984_540_054f64.powi(2);
        assert!((wilson(0, 20, LEVEL).unwrap().interval.high - z2 / (20.0 + z2)).abs() < 1e-12);
        assert!((wilson(20, 20, LEVEL).unwrap().interval.low - 20.0 / (20.0 + z2)).abs() < 1e-12);
    }

    #[test]
    fn a_bad_proportion_is_an_error() {
        assert!(wilson(0, 0, LEVEL).is_err());
        assert!(wilson(4, 3, LEVEL).is_err());
        assert!(wilson(1, 3, 1.0).is_err());
    }

    proptest::proptest! {
        /// The interval lies in [0, 1], holds k/n, and narrows as n grows at a fixed proportion.
        #[test]
        fn the_interval_is_inside_the_unit_range_and_holds_the_proportion(n in 1u64..2000, frac in 0.0f64..=1.0) {
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, clippy::cast_precision_loss, reason = "k ≤ n < 2000")]
            let k = (frac * n as f64).round() as u64;
            let e = wilson(k, n, LEVEL).unwrap();
            proptest::prop_assert!(0.0 <= e.interval.low && e.interval.low <= e.value && e.value <= e.interval.high && e.interval.high <= 1.0, "{k}/{n}: {e:?}");
            let wider = wilson(k, n, 0.99).unwrap();
            proptest::prop_assert!(wider.interval.low <= e.interval.low && e.interval.high <= wider.interval.high);
            let bigger = wilson(4 * k, 4 * n, LEVEL).unwrap();
            proptest::prop_assert!(bigger.interval.width() < e.interval.width());
        }
    }
}
