//! Morris screening by elementary effects (Morris 1991), with Campolongo's μ* and spread
//! selection of trajectories (Campolongo, Cariboni & Saltelli 2007).
//!
//! - **Grid.** k factors scaled to [0, 1], each on `p` levels `{0, 1/(p − 1), …, 1}`; the step is
//!   `Δ = p / (2(p − 1))` (Morris 1991, §3), so that with p even every level pairs with the level
//!   Δ away and each of those pairs is drawn with equal probability. p must be even.
//! - **Trajectory.** k + 1 points: a random base point whose every coordinate is one end of a
//!   random pair `{x, x + Δ}` (x drawn from the levels `≤ 1 − Δ`, the end at random), then the
//!   factors in a random order, each moved to the other end of its pair (by +Δ or −Δ). This is
//!   Morris's B* = (J x* + (Δ/2)((2B − J)D* + J))P* written point by point.
//! - **Elementary effect** of the factor moved between points `l − 1` and `l`:
//!   `EE = (y_l − y_{l−1}) / (x_l − x_{l−1})`, the step being ±Δ in unit coordinates (a slope in
//!   units of the factor's whole range: the effect of moving it from one end to the other).
//! - **Measures** over r trajectories: `μ_i = mean EE_i`, `μ*_i = mean |EE_i|` (Campolongo 2007,
//!   the ranking measure), `σ_i` their sample standard deviation (denominator r − 1, as SALib):
//!   non-linearity or interaction. μ* carries a percentile bootstrap interval over trajectories.
//! - **Spread** (Campolongo 2007, §2.2): out of M random candidates keep the r with the largest
//!   `D = √(Σ_{m<l} d_{ml}²)`, `d_{ml} = Σ_a Σ_b ‖X_a^m − X_b^l‖` over the two trajectories' points.
//!   The exhaustive search is combinatorial; this module grows the set greedily from the most
//!   distant pair, each time adding the candidate that raises D most (the local search of
//!   Ruano et al. 2012 that SALib offers), so the selection is well-spread, not proven optimal.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::interval::bootstrap;
use super::{check_level, finite, mean, sample_sd, Estimate, Result, StatsError};

/// One trajectory: k + 1 points in the unit cube, each after the first moving one factor.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The k + 1 points.
    pub points: Vec<Vec<f64>>,
    /// `moved[l]`: the factor moved between points `l` and `l + 1`.
    pub moved: Vec<usize>,
}

/// One factor's Morris measures.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MorrisIndex {
    /// μ: the mean elementary effect (signed; effects of opposite sign cancel).
    pub mu: f64,
    /// μ*: the mean absolute elementary effect, with a bootstrap interval over trajectories.
    pub mu_star: Estimate,
    /// σ: the elementary effects' sample standard deviation.
    pub sigma: f64,
}

/// A Morris design: r trajectories over k factors on a p-level grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Morris {
    k: usize,
    levels: usize,
    trajectories: Vec<Trajectory>,
}

impl Morris {
    /// `r` random trajectories over `k` factors on a `levels`-level grid, from `seed`.
    /// `k ≥ 1`, `r ≥ 2` (σ needs two), `levels` even and at least 2 (4 is SALib's default).
    pub fn new(k: usize, levels: usize, r: usize, seed: u64) -> Result<Morris> {
        check_shape(k, levels, r)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let trajectories = (0..r).map(|_| trajectory(k, levels, &mut rng)).collect();
        Ok(Morris { k, levels, trajectories })
    }

    /// `r` well-spread trajectories out of `candidates` random ones (Campolongo 2007; greedy,
    /// see the module's documentation), from `seed`. `candidates ≥ r`; 10r or so is usual.
    pub fn campolongo(k: usize, levels: usize, r: usize, candidates: usize, seed: u64) -> Result<Morris> {
        check_shape(k, levels, r)?;
        if candidates < r {
            #[allow(clippy::cast_precision_loss, reason = "small counts")]
            return Err(StatsError::Parameter {
                what: "Campolongo candidates",
                value: candidates as f64,
                hint: "must be at least r",
            });
        }
        let pool = Morris::new(k, levels, candidates, seed)?.trajectories;
        let chosen = spread_selection(&pool, r);
        Ok(Morris { k, levels, trajectories: chosen.into_iter().map(|i| pool[i].clone()).collect() })
    }

    /// The number of factors k.
    pub fn k(&self) -> usize {
        self.k
    }

    /// The grid's number of levels p.
    pub fn levels(&self) -> usize {
        self.levels
    }

    /// The step Δ = p / (2(p − 1)).
    pub fn delta(&self) -> f64 {
        step(self.levels)
    }

    /// The trajectories.
    pub fn trajectories(&self) -> &[Trajectory] {
        &self.trajectories
    }

    /// The number of model runs, r(k + 1).
    pub fn runs(&self) -> usize {
        self.trajectories.len() * (self.k + 1)
    }

    /// Every point to run, in unit coordinates, trajectory by trajectory (k + 1 points each).
    pub fn points(&self) -> Vec<Vec<f64>> {
        self.trajectories.iter().flat_map(|t| t.points.iter().cloned()).collect()
    }

    /// The elementary effects `ee[i][t]` of factor i on trajectory t from `y`, the model's
    /// value at each of [`Morris::points`] in that order.
    pub fn elementary_effects(&self, y: &[f64]) -> Result<Vec<Vec<f64>>> {
        if y.len() != self.runs() {
            return Err(StatsError::Length {
                what: "Morris outputs (r(k + 1), in the order of points())",
                expected: self.runs(),
                got: y.len(),
            });
        }
        finite("Morris outputs", y)?;
        let mut ee = vec![Vec::with_capacity(self.trajectories.len()); self.k];
        for (t, y) in self.trajectories.iter().zip(y.chunks_exact(self.k + 1)) {
            for (l, &i) in t.moved.iter().enumerate() {
                ee[i].push((y[l + 1] - y[l]) / (t.points[l + 1][i] - t.points[l][i]));
            }
        }
        Ok(ee)
    }

    /// μ, μ* (with a seeded percentile bootstrap interval at `level` over the trajectories) and σ
    /// of every factor, from `y` as in [`Morris::elementary_effects`].
    pub fn analyze(&self, y: &[f64], resamples: usize, seed: u64, level: f64) -> Result<Vec<MorrisIndex>> {
        check_level(level)?;
        self.elementary_effects(y)?
            .iter()
            .map(|ee| {
                let abs: Vec<f64> = ee.iter().map(|e| e.abs()).collect();
                let interval = bootstrap(abs.len(), resamples, seed, level, |rows| {
                    #[allow(clippy::cast_precision_loss, reason = "small counts")]
                    let n = rows.len() as f64;
                    rows.iter().map(|&t| abs[t]).sum::<f64>() / n
                })?;
                Ok(MorrisIndex {
                    mu: mean(ee),
                    mu_star: Estimate { value: mean(&abs), interval },
                    sigma: sample_sd(ee),
                })
            })
            .collect()
    }
}

/// Δ = p / (2(p − 1)).
#[allow(clippy::cast_precision_loss, reason = "small counts")]
fn step(levels: usize) -> f64 {
    levels as f64 / (2.0 * (levels as f64 - 1.0))
}

/// The design's shape: k ≥ 1, r ≥ 2, p even ≥ 2.
#[allow(clippy::cast_precision_loss, reason = "small counts")]
fn check_shape(k: usize, levels: usize, r: usize) -> Result<()> {
    if k == 0 {
        return Err(StatsError::Parameter {
            what: "Morris factors k",
            value: 0.0,
            hint: "must be at least 1",
        });
    }
    if r < 2 {
        return Err(StatsError::TooFew { what: "Morris trajectories (σ needs two)", need: 2, got: r });
    }
    if levels < 2 || !levels.is_multiple_of(2) {
        return Err(StatsError::Parameter {
            what: "Morris levels p",
            value: levels as f64,
            hint: "must be even and at least 2 (4 to 8 are usual)",
        });
    }
    Ok(())
}

/// One random trajectory (see the module's documentation).
#[allow(clippy::cast_precision_loss, reason = "small counts")]
fn trajectory(k: usize, levels: usize, rng: &mut ChaCha8Rng) -> Trajectory {
    let delta = step(levels);
    let lows = levels / 2; // the levels x with x + Δ ≤ 1: 0, 1/(p − 1), …, (p/2 − 1)/(p − 1)
    let pairs: Vec<(f64, f64)> = (0..k)
        .map(|_| {
            let x = rng.gen_range(0..lows) as f64 / (levels - 1) as f64;
            if rng.gen_bool(0.5) {
                (x, x + delta)
            } else {
                (x + delta, x)
            }
        })
        .collect();
    let mut moved: Vec<usize> = (0..k).collect();
    moved.shuffle(rng);
    let mut point: Vec<f64> = pairs.iter().map(|p| p.0).collect();
    let mut points = vec![point.clone()];
    for &i in &moved {
        point[i] = pairs[i].1;
        points.push(point.clone());
    }
    Trajectory { points, moved }
}

/// Campolongo's distance between two trajectories: the sum over their points' pairs of the
/// Euclidean distance.
fn distance(m: &Trajectory, l: &Trajectory) -> f64 {
    m.points
        .iter()
        .flat_map(|a| {
            l.points.iter().map(move |b| a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt())
        })
        .sum()
}

/// The indices of `r` trajectories of `pool` chosen greedily for the largest spread
/// `D² = Σ_{pairs} d²`: the most distant pair first, then each time the candidate whose squared
/// distances to those chosen add most. Ties go to the lower index.
fn spread_selection(pool: &[Trajectory], r: usize) -> Vec<usize> {
    let m = pool.len();
    let mut d2 = vec![vec![0.0; m]; m];
    for a in 0..m {
        for b in a + 1..m {
            let d = distance(&pool[a], &pool[b]).powi(2);
            d2[a][b] = d;
            d2[b][a] = d;
        }
    }
    let mut best = (0, 1.min(m - 1));
    for a in 0..m {
        for b in a + 1..m {
            if d2[a][b] > d2[best.0][best.1] {
                best = (a, b);
            }
        }
    }
    let mut chosen = vec![best.0, best.1];
    chosen.truncate(r.min(m));
    let mut gain: Vec<f64> = (0..m).map(|c| chosen.iter().map(|&s| d2[c][s]).sum()).collect();
    while chosen.len() < r {
        let next = (0..m).filter(|c| !chosen.contains(c)).fold(None, |acc: Option<usize>, c| match acc {
            Some(b) if gain[b] >= gain[c] => Some(b),
            _ => Some(c),
        });
        let Some(next) = next else { break };
        chosen.push(next);
        gain.iter_mut().enumerate().for_each(|(c, g)| *g += d2[c][next]);
    }
    chosen
}

/// `D = √(Σ_{pairs of chosen} d²)`, Campolongo's spread of a set of trajectories.
pub fn spread(trajectories: &[Trajectory]) -> f64 {
    let mut sum = 0.0;
    for (a, ta) in trajectories.iter().enumerate() {
        for tb in &trajectories[a + 1..] {
            sum += distance(ta, tb).powi(2);
        }
    }
    sum.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::interval::RESAMPLES;
    use crate::stats::LEVEL;

    /// Every point is on the p-level grid and each step moves exactly the recorded factor, by ±Δ.
    #[test]
    fn trajectories_walk_the_grid_one_factor_at_a_time() {
        for levels in [2, 4, 6, 8] {
            let d = Morris::new(5, levels, 30, 11).unwrap();
            let delta = d.delta();
            #[allow(clippy::cast_precision_loss, reason = "small counts")]
            let on_grid = |x: f64| {
                let g = x * (levels - 1) as f64;
                (g - g.round()).abs() < 1e-9 && (-1e-12..=1.0 + 1e-12).contains(&x)
            };
            for t in d.trajectories() {
                assert_eq!(t.points.len(), 6);
                let mut seen = t.moved.clone();
                seen.sort_unstable();
                assert_eq!(seen, vec![0, 1, 2, 3, 4], "each factor moves once");
                for (l, &i) in t.moved.iter().enumerate() {
                    for f in 0..5 {
                        let change = t.points[l + 1][f] - t.points[l][f];
                        if f == i {
                            assert!((change.abs() - delta).abs() < 1e-12);
                        } else {
                            assert_eq!(change, 0.0);
                        }
                    }
                }
                assert!(t.points.iter().flatten().all(|&x| on_grid(x)));
            }
            assert_eq!(d.runs(), 30 * 6);
            assert_eq!(d.points().len(), d.runs());
        }
    }

    /// A linear function of physical factors: y = 3 a − 2 b + 0 c with a ∈ [1, 5], b ∈ [−1, 1],
    /// c ∈ [0, 100]. In unit coordinates the slopes are 3·4 and −2·2, so μ* = |slope|·range
    /// exactly (12, 4, 0), μ = slope·range (12, −4, 0), and σ = 0.
    #[test]
    fn a_linear_function_has_mu_star_slope_times_range_and_no_sigma() {
        let ranges = [(1.0, 5.0), (-1.0, 1.0), (0.0, 100.0)];
        let slopes = [3.0, -2.0, 0.0];
        let f = |u: &[f64]| -> f64 {
            u.iter().zip(ranges).zip(slopes).map(|((u, (lo, hi)), s)| s * (lo + (hi - lo) * u)).sum()
        };
        let d = Morris::new(3, 4, 10, 3).unwrap();
        let y: Vec<f64> = d.points().iter().map(|p| f(p)).collect();
        let ix = d.analyze(&y, RESAMPLES, 1, LEVEL).unwrap();
        for ((m, (lo, hi)), s) in ix.iter().zip(ranges).zip(slopes) {
            let effect = s * (hi - lo);
            assert!((m.mu_star.value - effect.abs()).abs() < 1e-9, "{m:?}");
            assert!((m.mu - effect).abs() < 1e-9, "{m:?}");
            assert!(m.sigma < 1e-9, "{m:?}");
            assert!((m.mu_star.interval.width()) < 1e-9);
        }
    }

    /// y = u₀ · u₁ + u₂²: the product interacts (σ > 0 for both factors), the square is
    /// non-linear (σ > 0), and a fourth factor that y ignores has μ* = μ = σ = 0. The effect of
    /// u₂ from a to a + Δ is 2a + Δ: with p = 4 (Δ = 2/3, a ∈ {0, 1/3}) every |EE| is 2/3 or 4/3.
    #[test]
    fn interaction_and_curvature_show_in_sigma_and_an_idle_factor_is_zero() {
        let d = Morris::new(4, 4, 20, 5).unwrap();
        let y: Vec<f64> = d.points().iter().map(|u| u[0] * u[1] + u[2] * u[2]).collect();
        let ix = d.analyze(&y, RESAMPLES, 2, LEVEL).unwrap();
        assert!(ix[0].sigma > 0.05 && ix[1].sigma > 0.05 && ix[2].sigma > 0.05, "{ix:?}");
        assert_eq!((ix[3].mu, ix[3].mu_star.value, ix[3].sigma), (0.0, 0.0, 0.0));
        let ee = d.elementary_effects(&y).unwrap();
        assert!(
            ee[2].iter().all(|e| (e.abs() - 2.0 / 3.0).abs() < 1e-9 || (e.abs() - 4.0 / 3.0).abs() < 1e-9),
            "{:?}",
            ee[2]
        );
        assert!(ix[0].mu_star.interval.contains(ix[0].mu_star.value));
    }

    /// With r = 2 the greedy selection is the exhaustive optimum; for larger r it spreads the
    /// trajectories more than the first r of the same random pool.
    #[test]
    fn campolongo_selection_spreads_the_trajectories() {
        let pool = Morris::new(4, 4, 12, 9).unwrap();
        let two = Morris::campolongo(4, 4, 2, 12, 9).unwrap();
        let mut best = 0.0f64;
        for a in 0..12 {
            for b in a + 1..12 {
                best = best.max(spread(&[pool.trajectories()[a].clone(), pool.trajectories()[b].clone()]));
            }
        }
        assert!((spread(two.trajectories()) - best).abs() < 1e-12);
        let six = Morris::campolongo(4, 4, 6, 60, 9).unwrap();
        let first_six = Morris::new(4, 4, 6, 9).unwrap();
        assert!(spread(six.trajectories()) > spread(first_six.trajectories()));
        assert_eq!(six.trajectories().len(), 6);
        let mut chosen = spread_selection(Morris::new(4, 4, 60, 9).unwrap().trajectories(), 6);
        chosen.sort_unstable();
        chosen.dedup();
        assert_eq!(chosen.len(), 6, "distinct trajectories");
    }

    #[test]
    fn bad_designs_and_outputs_are_errors() {
        assert!(Morris::new(3, 5, 10, 1).is_err(), "odd p");
        assert!(Morris::new(3, 4, 1, 1).is_err(), "r = 1");
        assert!(Morris::new(0, 4, 10, 1).is_err());
        assert!(Morris::campolongo(3, 4, 10, 5, 1).is_err());
        let d = Morris::new(2, 4, 3, 1).unwrap();
        assert!(d.analyze(&[0.0; 8], RESAMPLES, 1, LEVEL).is_err());
        let mut y = vec![0.0; 9];
        y[4] = f64::NAN;
        assert!(matches!(d.analyze(&y, RESAMPLES, 1, LEVEL), Err(StatsError::NotFinite { index: 4, .. })));
    }
}
