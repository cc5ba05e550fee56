//! Multiple comparisons: with about 40 claim × arm cells, a few 95 % verdicts would come out
//! "holds" or "fails" by chance alone. Holm's step-down adjustment (Holm 1979) bounds the
//! probability of any such error in the family at α.
//!
//! The test behind a cell's verdict is the one its t interval makes: δ lies outside the
//! `1 − a` interval of the mean margin exactly when the two-sided t test of `μ = δ` has
//! `p < a`, and the side of δ on which the interval lies is the direction. Holm's step-down over
//! those p-values, with the direction read off the interval, controls the family-wise rate of
//! false "holds" and false "fails" together when the cells are independent (Shaffer 1980).
//!
//! [`holm_family`] gives each cell the interval at the level Holm's procedure tested it at,
//! so that its verdict (by the one rule of [`verdict`]) is the Holm-adjusted verdict. Those
//! intervals are for the decisions; intervals that cover all `m` means at once are the
//! Bonferroni ones, at [`simultaneous_level`].

use statrs::distribution::{ContinuousCDF, StudentsT};

use super::interval::Summary;
use super::verdict::{verdict, Verdict};
use super::{check_level, Estimate, Result, StatsError};

/// The t statistic `(mean − δ) / (sd/√n)` of a margin against δ; ±∞ when every value is equal
/// and differs from δ, NaN when they all equal δ.
fn t_statistic(s: &Summary, delta: f64) -> f64 {
    (s.mean - delta) / s.se()
}

/// Student's t distribution with the summary's `n − 1` degrees of freedom.
fn t_dist(s: &Summary) -> Result<StudentsT> {
    StudentsT::new(0.0, 1.0, s.df()).map_err(|_| StatsError::Parameter {
        what: "degrees of freedom",
        value: s.df(),
        hint: "must be positive",
    })
}

/// The p-value of the one-sided t test of a mean margin above δ (H₀: μ ≤ δ against μ > δ):
/// `P(T_{n−1} ≥ (mean − δ)/(sd/√n))`. 0 when every value equals one number above δ, 1 when
/// they all sit at or below δ.
pub fn p_above(s: &Summary, delta: f64) -> Result<f64> {
    let t = t_statistic(s, delta);
    if t.is_nan() {
        return Ok(1.0);
    }
    Ok(t_dist(s)?.sf(t))
}

/// The p-value of the two-sided t test of `μ = δ`: `2 · min(P(T ≥ t), P(T ≤ t))`, at most 1;
/// 1 when every value equals δ.
pub fn p_two_sided(s: &Summary, delta: f64) -> Result<f64> {
    let t = t_statistic(s, delta);
    if t.is_nan() {
        return Ok(1.0);
    }
    let d = t_dist(s)?;
    Ok((2.0 * d.sf(t).min(d.cdf(t))).min(1.0))
}

/// Holm's step-down adjusted p-values (Holm 1979), in the input's order: sort the `m` p-values
/// ascending, `p₍₁₎ ≤ … ≤ p₍ₘ₎`; the adjusted `p̃₍ₖ₎ = min(1, max_{j ≤ k} (m − j + 1) p₍ⱼ₎)`.
/// Rejecting every hypothesis with `p̃ < α` is the same as comparing the k-th smallest p with
/// `α/(m − k + 1)` and stopping at the first that is not below it. Each p must be in [0, 1].
pub fn holm(p: &[f64]) -> Result<Vec<f64>> {
    if let Some(index) = p.iter().position(|x| !(0.0..=1.0).contains(x)) {
        return Err(StatsError::NotFinite { what: "a p-value (must be in [0, 1])", index, value: p[index] });
    }
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut adjusted = vec![0.0; m];
    let mut running = 0.0f64;
    for (k, &i) in order.iter().enumerate() {
        #[allow(clippy::cast_precision_loss, reason = "small counts")]
        let factor = (m - k) as f64;
        running = running.max((factor * p[i]).min(1.0));
        adjusted[i] = running;
    }
    Ok(adjusted)
}

/// The confidence level at which `m` intervals cover their `m` means at once with probability at
/// least `1 − α` (Bonferroni): `1 − α/m`.
#[allow(clippy::cast_precision_loss, reason = "small counts")]
pub fn simultaneous_level(alpha: f64, m: usize) -> f64 {
    1.0 - alpha / m.max(1) as f64
}

/// One claim × setting cell of a family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// The margin over seeds.
    pub margin: Summary,
    /// The claim's smallest meaningful difference.
    pub delta: f64,
    /// Whether the claimed winner tracks; a cell whose winner does not is a forced fail, not a
    /// test, and does not count in the family's size.
    pub tracks: bool,
}

/// A cell's verdicts, before and after Holm's adjustment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adjusted {
    /// The mean margin with its interval at `level`.
    pub estimate: Estimate,
    /// The confidence level of that interval: `1 − α/(m − j + 1)` for the rank `j` at which
    /// Holm's procedure decided this cell (the Bonferroni level `1 − α/m` for an untested cell).
    pub level: f64,
    /// The verdict of the unadjusted `1 − α` t interval.
    pub raw: Verdict,
    /// The Holm-adjusted verdict: [`verdict`] of `estimate.interval` against δ.
    pub verdict: Verdict,
    /// The two-sided p-value of `μ = δ`; `None` for a cell that does not track.
    pub p: Option<f64>,
    /// Its Holm-adjusted p-value; `None` for a cell that does not track.
    pub p_holm: Option<f64>,
}

/// A family of cells after Holm's adjustment.
#[derive(Debug, Clone, PartialEq)]
pub struct Family {
    /// One per input cell, in its order.
    pub cells: Vec<Adjusted>,
    /// The number of tested cells `m` (those whose winner tracks).
    pub tested: usize,
    /// The family-wise error rate α.
    pub alpha: f64,
}

impl Family {
    /// How many verdicts the adjustment changes (each from holds or fails to inconclusive): the
    /// verdicts that could have come out by chance among this many.
    pub fn changed(&self) -> usize {
        self.cells.iter().filter(|c| c.raw != c.verdict).count()
    }
}

/// The level α' at which Holm's step-down tests each of `p` (input order): the k-th smallest
/// at `α/(m − k + 1)` while every smaller one was rejected; from the first `j` that is not
/// rejected on, every remaining one at `α/(m − j + 1)`, the level at which the procedure stopped.
/// A caller whose cells are not all one-sided margins (an equivalence test, say) passes its own
/// p-values here and judges each cell's interval at `1 − α'`, as [`holm_family`] does.
pub fn step_down_alphas(p: &[f64], alpha: f64) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut alphas = vec![alpha; m];
    let mut stopped: Option<f64> = None;
    for (k, &i) in order.iter().enumerate() {
        #[allow(clippy::cast_precision_loss, reason = "small counts")]
        let a_k = alpha / (m - k) as f64;
        alphas[i] = match stopped {
            Some(a) => a,
            None if p[i] < a_k => a_k,
            None => *stopped.insert(a_k),
        };
    }
    alphas
}

/// The Holm-adjusted verdicts of a family of cells at family-wise error rate `alpha` (0.05 for
/// the study's 95 %): the two-sided p-value of each tracking cell, Holm's step-down over them,
/// and each cell's interval at the level the step-down tested it at — `α/(m − k + 1)` for the
/// k-th smallest p while every smaller one was rejected, and `α/(m − j + 1)` for all cells from
/// the first non-rejection `j` on — so that the verdict of that interval is the adjusted one.
/// A cell that does not track is `NOT_TRACKING` both ways, with a Bonferroni-level interval.
pub fn holm_family(cells: &[Cell], alpha: f64) -> Result<Family> {
    check_level(alpha)?;
    let tested: Vec<usize> = (0..cells.len()).filter(|&i| cells[i].tracks).collect();
    let p: Vec<f64> =
        tested.iter().map(|&i| p_two_sided(&cells[i].margin, cells[i].delta)).collect::<Result<_>>()?;
    let p_holm = holm(&p)?;
    let m = tested.len();
    let mut levels = vec![simultaneous_level(alpha, m); cells.len()];
    for (t, a) in step_down_alphas(&p, alpha).into_iter().enumerate() {
        levels[tested[t]] = 1.0 - a;
    }
    let mut holm_of = vec![None; cells.len()];
    for (t, &i) in tested.iter().enumerate() {
        holm_of[i] = Some((p[t], p_holm[t]));
    }
    cells
        .iter()
        .zip(levels)
        .zip(holm_of)
        .map(|((c, level), ph)| {
            let estimate = c.margin.t_interval(level)?;
            let raw = verdict(c.margin.t_interval(1.0 - alpha)?.interval, c.delta).unless_untracked(c.tracks);
            let adjusted = verdict(estimate.interval, c.delta).unless_untracked(c.tracks);
            Ok(Adjusted {
                estimate,
                level,
                raw,
                verdict: adjusted,
                p: ph.map(|x| x.0),
                p_holm: ph.map(|x| x.1),
            })
        })
        .collect::<Result<_>>()
        .map(|cells| Family { cells, tested: m, alpha })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::verdict::Failure;

    /// A hand-worked example (the values statsmodels' `multipletests(method="holm")` prints):
    /// sorted, 0.005 · 4 = 0.02, 0.01 · 3 = 0.03, 0.03 · 2 = 0.06, max(0.04 · 1, 0.06) = 0.06.
    #[test]
    fn holm_adjusts_a_hand_worked_example() {
        let adj = holm(&[0.01, 0.04, 0.03, 0.005]).unwrap();
        for (got, want) in adj.iter().zip([0.03, 0.06, 0.06, 0.02]) {
            assert!((got - want).abs() < 1e-15, "{adj:?}");
        }
        assert_eq!(holm(&[0.6, 0.7]).unwrap(), vec![1.0, 1.0], "capped at 1");
        assert_eq!(holm(&[]).unwrap(), Vec::<f64>::new());
        assert!(holm(&[0.1, f64::NAN]).is_err());
        assert!(holm(&[1.5]).is_err());
    }

    /// A summary of n = 10 values with sd 1 whose t statistic against δ = 0.5 is `t`.
    fn cell(t: f64, tracks: bool) -> Cell {
        let se = 1.0 / 10f64.sqrt();
        Cell { margin: Summary { n: 10, mean: 0.5 + t * se, sd: 1.0 }, delta: 0.5, tracks }
    }

    /// One-sided and two-sided p-values at df = 9 (scipy's `t.sf`): t = 3 gives 0.0074782 and
    /// 0.0149564; a margin all equal to one value gives 0 or 1.
    #[test]
    fn t_test_p_values_match_the_t_distribution() {
        let c = cell(3.0, true);
        assert!((p_above(&c.margin, c.delta).unwrap() - 0.007_478_182).abs() < 1e-8);
        assert!((p_two_sided(&c.margin, c.delta).unwrap() - 0.014_956_364).abs() < 1e-8);
        assert!((p_two_sided(&cell(-4.0, true).margin, 0.5).unwrap() - 0.003_110_428).abs() < 1e-8);
        let flat = |mean| Summary { n: 5, mean, sd: 0.0 };
        assert_eq!(p_above(&flat(1.0), 0.5).unwrap(), 0.0);
        assert_eq!(p_above(&flat(0.2), 0.5).unwrap(), 1.0);
        assert_eq!(p_above(&flat(0.5), 0.5).unwrap(), 1.0);
        assert_eq!(p_two_sided(&flat(0.5), 0.5).unwrap(), 1.0);
        assert_eq!(p_two_sided(&flat(0.7), 0.5).unwrap(), 0.0);
    }

    /// Worked by hand at α = 0.05, m = 5 tested cells (df = 9; two-sided p from scipy):
    /// t = 5 (p 0.00074) < 0.01, t = −4 (0.0031) < 0.0125, t = 3 (0.0150) < 0.0167: rejected;
    /// t = 2.4 (0.0399) ≥ 0.025: the step-down stops, so t = 2.4 and t = 0.5 (0.629) are
    /// inconclusive — t = 2.4 held unadjusted and is the one verdict that could be chance. An
    /// untracked cell is a forced fail and not counted in m.
    #[test]
    fn a_family_is_adjusted_by_holms_step_down() {
        let cells = [
            cell(5.0, true),
            cell(2.4, true),
            cell(-4.0, true),
            cell(8.0, false),
            cell(3.0, true),
            cell(0.5, true),
        ];
        let f = holm_family(&cells, 0.05).unwrap();
        assert_eq!(f.tested, 5);
        let verdicts: Vec<Verdict> = f.cells.iter().map(|c| c.verdict).collect();
        let fails = Verdict::Fails(Failure::BelowDelta);
        use Verdict::{Holds, Inconclusive};
        assert_eq!(verdicts, [Holds, Inconclusive, fails, Verdict::NOT_TRACKING, Holds, Inconclusive]);
        let raw: Vec<Verdict> = f.cells.iter().map(|c| c.raw).collect();
        assert_eq!(raw, [Holds, Holds, fails, Verdict::NOT_TRACKING, Holds, Inconclusive]);
        assert_eq!(f.changed(), 1);
        let levels: Vec<f64> = f.cells.iter().map(|c| c.level).collect();
        for (got, want) in levels.iter().zip([
            1.0 - 0.01,
            1.0 - 0.025,
            1.0 - 0.0125,
            1.0 - 0.01,
            1.0 - 0.05 / 3.0,
            1.0 - 0.025,
        ]) {
            assert!((got - want).abs() < 1e-12, "{levels:?}");
        }
        // The adjusted verdict agrees with the adjusted p-value, cell by cell.
        for c in &f.cells {
            if let Some(p) = c.p_holm {
                assert_eq!(p < 0.05, c.verdict != Inconclusive, "{c:?}");
            }
        }
        assert!(f.cells[3].p.is_none());
        assert!((f.cells[1].p_holm.unwrap() - 2.0 * 0.039_897_887).abs() < 1e-8);
    }

    #[test]
    fn a_bad_alpha_is_an_error_and_an_empty_family_is_empty() {
        assert!(holm_family(&[cell(1.0, true)], 0.0).is_err());
        let f = holm_family(&[], 0.05).unwrap();
        assert_eq!((f.tested, f.changed()), (0, 0));
        assert!((simultaneous_level(0.05, 40) - 0.99875).abs() < 1e-15);
    }

    proptest::proptest! {
        /// Holm never lowers a p-value, caps at 1, keeps the order of the raw p-values, and is
        /// never below Bonferroni's smallest nor above it (m·p).
        #[test]
        fn holm_is_monotone_and_between_raw_and_bonferroni(p in proptest::collection::vec(0.0f64..=1.0, 0..40)) {
            let adj = holm(&p).unwrap();
            #[allow(clippy::cast_precision_loss, reason = "small counts")]
            let m = p.len() as f64;
            for (i, (&a, &raw)) in adj.iter().zip(&p).enumerate() {
                proptest::prop_assert!(a >= raw && a <= 1.0 && a <= (m * raw).min(1.0) + 1e-15, "{i}: {a} from {raw}");
                for (&b, &raw_b) in adj.iter().zip(&p) {
                    if raw < raw_b {
                        proptest::prop_assert!(a <= b);
                    }
                }
            }
        }
    }
}
