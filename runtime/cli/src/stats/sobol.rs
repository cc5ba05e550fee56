//! Variance-based sensitivity: first-order and total-order Sobol' indices by Saltelli's scheme
//! on a Sobol' low-discrepancy sequence (`../shared/notes/sensitivity.md`).
//!
//! - **Sequence.** The Sobol' sequence (Sobol' 1967) with Joe & Kuo's direction numbers
//!   (`new-joe-kuo-6.21201`, first 256 dimensions; Joe & Kuo 2008), Owen-scrambled (Owen 1995) by
//!   Burley's hash (Burley 2020): the crate `sobol_burley`. Scrambling keeps the sequence's
//!   stratification (every 2^m-point prefix is a (t, m, s)-net) and makes each seed an independent
//!   randomisation, so the estimators are unbiased and a seed is a replicate. Its limits — 256
//!   dimensions, 2^16 points, f32 values — allow k ≤ 128 factors and N ≤ 2^16 rows; the
//!   functions here check them and refuse beyond.
//! - **Matrices** (Saltelli 2002; Saltelli et al. 2010, §3): A is dimensions 0..k and B is
//!   dimensions k..2k of one N × 2k Sobol' matrix; A_B^(i) is A with column i from B. The model
//!   runs N(k + 2) times.
//! - **Estimators** (Saltelli et al. 2010, Table 2, the ones with the smallest error), with
//!   V the variance of the 2N values f(A) and f(B) together:
//!   - first order `S_i ≈ (1/N) Σ_j f(B)_j (f(A_B^(i))_j − f(A)_j) / V` (Saltelli 2010, (b));
//!   - total order `S_Ti ≈ (1/(2N)) Σ_j (f(A)_j − f(A_B^(i))_j)² / V` (Jansen 1999; Saltelli 2010, (f)).
//! - **Intervals**: the percentile bootstrap over the N rows j (the same resamples for every
//!   index; V recomputed in each), seeded. It treats the rows as independent draws, which they
//!   are not on a Sobol' design: the QMC error is smaller than that of random rows, so the
//!   intervals err on the wide side (measured on Ishigami in this module's tests).

use super::interval::bootstrap_many;
use super::{check_level, finite, Estimate, Result, StatsError};

/// The most dimensions of the sequence (`sobol_burley::NUM_DIMENSIONS`).
pub const MAX_DIMENSIONS: usize = sobol_burley::NUM_DIMENSIONS as usize;

/// The most points of the sequence: 2^16.
pub const MAX_POINTS: usize = 1 << 16;

/// The first `n` points of the `dims`-dimensional Owen-scrambled Sobol' sequence of `seed`, in
/// [0, 1)^dims, one `Vec` per point. `dims ≤ 256`, `n ≤ 2^16`.
pub fn sequence(n: usize, dims: usize, seed: u32) -> Result<Vec<Vec<f64>>> {
    #[allow(clippy::cast_precision_loss, reason = "small counts")]
    if dims == 0 || dims > MAX_DIMENSIONS {
        return Err(StatsError::Parameter {
            what: "Sobol' dimensions",
            value: dims as f64,
            hint: "must be 1 to 256 (2k for k factors: k ≤ 128)",
        });
    }
    #[allow(clippy::cast_precision_loss, reason = "small counts")]
    if n > MAX_POINTS {
        return Err(StatsError::Parameter {
            what: "Sobol' points",
            value: n as f64,
            hint: "must be at most 2^16 = 65536",
        });
    }
    #[allow(clippy::cast_possible_truncation, reason = "both bounded by the checks above")]
    let point =
        |i: usize| (0..dims).map(|d| f64::from(sobol_burley::sample(i as u32, d as u32, seed))).collect();
    Ok((0..n).map(point).collect())
}

/// One factor's Sobol' indices, each with its bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SobolIndex {
    /// First order S_i: the share of V(Y) that X_i explains alone.
    pub first: Estimate,
    /// Total order S_Ti: the share that involves X_i, interactions included.
    pub total: Estimate,
}

/// A Saltelli design: matrices A and B of N rows over k factors in the unit cube.
#[derive(Debug, Clone, PartialEq)]
pub struct Saltelli {
    k: usize,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
}

impl Saltelli {
    /// The design of `n` rows over `k` factors, from the Sobol' sequence of `seed`. `n` must be
    /// a power of two, at least 4 (a Sobol' sequence is balanced at powers of two only), at most
    /// 2^16; `1 ≤ k ≤ 128`.
    pub fn new(k: usize, n: usize, seed: u32) -> Result<Saltelli> {
        #[allow(clippy::cast_precision_loss, reason = "small counts")]
        if n < 4 || !n.is_power_of_two() {
            return Err(StatsError::Parameter {
                what: "Saltelli rows N",
                value: n as f64,
                hint: "must be a power of two, at least 4 (Sobol' points balance at powers of two)",
            });
        }
        #[allow(clippy::cast_precision_loss, reason = "small counts")]
        if k == 0 || 2 * k > MAX_DIMENSIONS {
            return Err(StatsError::Parameter {
                what: "factors k",
                value: k as f64,
                hint: "must be 1 to 128",
            });
        }
        let rows = sequence(n, 2 * k, seed)?;
        let (a, b) = rows.into_iter().map(|mut r| (r.drain(..k).collect(), r)).unzip();
        Ok(Saltelli { k, a, b })
    }

    /// The number of factors k.
    pub fn k(&self) -> usize {
        self.k
    }

    /// The number of rows N.
    pub fn n(&self) -> usize {
        self.a.len()
    }

    /// The number of model runs, N(k + 2).
    pub fn runs(&self) -> usize {
        self.n() * (self.k + 2)
    }

    /// Every point to run, in unit coordinates, row by row: for each row j, `A_j`, then
    /// `A_B^(1)_j … A_B^(k)_j`, then `B_j` (k + 2 points per row; SALib's order).
    pub fn points(&self) -> Vec<Vec<f64>> {
        let mut out = Vec::with_capacity(self.runs());
        for (a, b) in self.a.iter().zip(&self.b) {
            out.push(a.clone());
            for i in 0..self.k {
                let mut ab = a.clone();
                ab[i] = b[i];
                out.push(ab);
            }
            out.push(b.clone());
        }
        out
    }

    /// The indices of every factor from `y`, the model's value at each of [`Saltelli::points`] in
    /// that order, with percentile bootstrap intervals at `level` over `resamples` resamples of
    /// the rows (seeded by `seed`; [`super::interval::RESAMPLES`] is the study's count). Every `y` must be
    /// finite and `y` must vary.
    pub fn analyze(&self, y: &[f64], resamples: usize, seed: u64, level: f64) -> Result<Vec<SobolIndex>> {
        check_level(level)?;
        if y.len() != self.runs() {
            return Err(StatsError::Length {
                what: "Sobol' outputs (N(k + 2), in the order of points())",
                expected: self.runs(),
                got: y.len(),
            });
        }
        finite("Sobol' outputs", y)?;
        let runs = Runs::new(y, self.k);
        let all: Vec<usize> = (0..self.n()).collect();
        let mut value = vec![0.0; 2 * self.k];
        runs.indices(&all, &mut value);
        if let Some(index) = value.iter().position(|v| !v.is_finite()) {
            return Err(StatsError::NotFinite {
                what: "Sobol' indices (the outputs do not vary)",
                index,
                value: value[index],
            });
        }
        let intervals = bootstrap_many(self.n(), 2 * self.k, resamples, seed, level, |rows, out| {
            runs.indices(rows, out)
        })?;
        Ok((0..self.k)
            .map(|i| SobolIndex {
                first: Estimate { value: value[2 * i], interval: intervals[2 * i] },
                total: Estimate { value: value[2 * i + 1], interval: intervals[2 * i + 1] },
            })
            .collect())
    }
}

/// The outputs of a Saltelli design, split by matrix.
struct Runs<'a> {
    y: &'a [f64],
    k: usize,
}

impl<'a> Runs<'a> {
    fn new(y: &'a [f64], k: usize) -> Runs<'a> {
        Runs { y, k }
    }

    fn fa(&self, j: usize) -> f64 {
        self.y[j * (self.k + 2)]
    }

    fn fab(&self, j: usize, i: usize) -> f64 {
        self.y[j * (self.k + 2) + 1 + i]
    }

    fn fb(&self, j: usize) -> f64 {
        self.y[j * (self.k + 2) + self.k + 1]
    }

    /// The estimators on `rows` (a resample, or every row): `out[2i]` = S_i, `out[2i + 1]` =
    /// S_Ti; V is the variance (denominator 2N) of f(A) and f(B) over those rows.
    #[allow(clippy::cast_precision_loss, reason = "rows far below 2^52")]
    fn indices(&self, rows: &[usize], out: &mut [f64]) {
        let n = rows.len() as f64;
        let mean = rows.iter().map(|&j| self.fa(j) + self.fb(j)).sum::<f64>() / (2.0 * n);
        let v = rows.iter().map(|&j| (self.fa(j) - mean).powi(2) + (self.fb(j) - mean).powi(2)).sum::<f64>()
            / (2.0 * n);
        for i in 0..self.k {
            let (mut first, mut total) = (0.0, 0.0);
            for &j in rows {
                let (fa, fab) = (self.fa(j), self.fab(j, i));
                first += self.fb(j) * (fab - fa);
                total += (fa - fab).powi(2);
            }
            out[2 * i] = first / n / v;
            out[2 * i + 1] = total / (2.0 * n) / v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::LEVEL;
    use std::f64::consts::PI;

    const A: f64 = 7.0;
    const B: f64 = 0.1;

    /// The Ishigami function (Ishigami & Homma 1990) on unit coordinates mapped to [−π, π]³.
    fn ishigami(u: &[f64]) -> f64 {
        let x: Vec<f64> = u.iter().map(|u| -PI + 2.0 * PI * u).collect();
        x[0].sin() + A * x[1].sin().powi(2) + B * x[2].powi(4) * x[0].sin()
    }

    /// The exact indices, in closed form (Sobol' & Levitan 1999; Saltelli et al. 2010, §4):
    /// V₁ = ½(1 + bπ⁴/5)², V₂ = a²/8, V₁₃ = 8b²π⁸/225, V = a²/8 + bπ⁴/5 + b²π⁸/18 + ½.
    /// Returns `[(S_i, S_Ti); 3]`.
    fn exact() -> [(f64, f64); 3] {
        let v = A * A / 8.0 + B * PI.powi(4) / 5.0 + B * B * PI.powi(8) / 18.0 + 0.5;
        let v1 = 0.5 * (1.0 + B * PI.powi(4) / 5.0).powi(2);
        let v2 = A * A / 8.0;
        let v13 = 8.0 * B * B * PI.powi(8) / 225.0;
        [(v1 / v, (v1 + v13) / v), (v2 / v, v2 / v), (0.0, v13 / v)]
    }

    fn run(n: usize, seed: u32, resamples: usize) -> Vec<SobolIndex> {
        let d = Saltelli::new(3, n, seed).unwrap();
        let y: Vec<f64> = d.points().iter().map(|p| ishigami(p)).collect();
        d.analyze(&y, resamples, u64::from(seed), LEVEL).unwrap()
    }

    fn worst_error(ix: &[SobolIndex]) -> f64 {
        ix.iter()
            .zip(exact())
            .map(|(e, (s, st))| (e.first.value - s).abs().max((e.total.value - st).abs()))
            .fold(0.0, f64::max)
    }

    #[test]
    fn the_closed_form_gives_the_notes_values() {
        let [(s1, st1), (s2, st2), (s3, st3)] = exact();
        for (got, want) in
            [(s1, 0.3139), (s2, 0.4424), (s3, 0.0), (st1, 0.5576), (st2, 0.4424), (st3, 0.2437)]
        {
            assert!((got - want).abs() < 1e-4, "{got} against {want}");
        }
    }

    /// The Ishigami function's indices are recovered (`--nocapture` prints the table). Design:
    /// N = 2^13 rows of one Owen-scrambled Sobol' sequence (seed 1), N(k + 2) = 40 960 runs. The
    /// tolerance, 0.01 on every index, is set by that design: over 100 scrambling seeds
    /// ([`ishigami_error_over_seeds`]) the worst index's error had median 0.0016 and maximum
    /// 0.0065 at 2^13, where random or LHS matrices have a median of 0.02 (the notes). Every
    /// 95 % bootstrap interval covered the exact value in those 600 cases (the intervals are wide
    /// for a QMC design, see the module's documentation), so covering it is asserted too, and the
    /// widths are bounded to show the intervals still say something.
    #[test]
    fn ishigami_indices_are_recovered_on_a_sobol_design() {
        let n = 1 << 13;
        let ix = run(n, 1, 1000);
        println!("Ishigami (a = 7, b = 0.1), Saltelli design N = {n} on a Sobol' sequence, {} runs, 95 % bootstrap (1000 resamples)", n * 5);
        println!("| index | estimate | 95 % interval | exact | error |");
        println!("|---|---|---|---|---|");
        for (i, (e, (s, st))) in ix.iter().zip(exact()).enumerate() {
            for (name, est, want) in [("S", e.first, s), ("S_T", e.total, st)] {
                let iv = est.interval;
                println!(
                    "| {name}{} | {:.4} | [{:.4}, {:.4}] | {want:.4} | {:+.4} |",
                    i + 1,
                    est.value,
                    iv.low,
                    iv.high,
                    est.value - want
                );
                assert!((est.value - want).abs() < 0.01, "{name}{}: {} against {want}", i + 1, est.value);
                assert!(iv.contains(want) && iv.width() < 0.1, "{name}{}: {iv:?} against {want}", i + 1);
            }
        }
    }

    /// The sequence is a scrambled Sobol' net: in 2-D, each of the 2^m cells of every
    /// elementary grid 2^a × 2^(m − a) holds exactly one of the first 2^m points (dimensions 0
    /// and 1 of Sobol' form a (0, m, 2)-net, and Owen scrambling keeps it).
    #[test]
    fn the_sequence_stratifies_like_a_sobol_net() {
        let m = 8;
        let points = sequence(1 << m, 2, 7).unwrap();
        for a in 0..=m {
            let mut cells = vec![0u32; 1 << m];
            for p in &points {
                #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, reason = "in [0, 2^m)")]
                let (x, y) =
                    ((p[0] * f64::from(1u32 << a)) as usize, (p[1] * f64::from(1u32 << (m - a))) as usize);
                cells[x * (1 << (m - a)) + y] += 1;
            }
            assert!(cells.iter().all(|&c| c == 1), "grid 2^{a} × 2^{}", m - a);
        }
        assert!(points.iter().flatten().all(|x| (0.0..1.0).contains(x)));
        assert_ne!(sequence(4, 2, 7).unwrap(), sequence(4, 2, 8).unwrap(), "a seed is a new scramble");
    }

    /// A sum of independent terms: y = 2 u₀ + u₁ has no interaction, so S_i = S_Ti and
    /// S₀ = 4/5, S₁ = 1/5 (variances 4/12 and 1/12), and a factor y ignores has S = S_T = 0.
    #[test]
    fn an_additive_function_has_equal_first_and_total_indices() {
        let d = Saltelli::new(3, 1 << 10, 3).unwrap();
        let y: Vec<f64> = d.points().iter().map(|u| 2.0 * u[0] + u[1]).collect();
        let ix = d.analyze(&y, 200, 1, LEVEL).unwrap();
        for (e, want) in ix.iter().zip([0.8, 0.2, 0.0]) {
            assert!((e.first.value - want).abs() < 0.01 && (e.total.value - want).abs() < 0.01, "{e:?}");
        }
        assert_eq!((ix[2].first.value, ix[2].total.value), (0.0, 0.0));
    }

    #[test]
    fn bad_designs_and_outputs_are_errors() {
        assert!(Saltelli::new(3, 1000, 1).is_err(), "not a power of two");
        assert!(Saltelli::new(3, 2, 1).is_err());
        assert!(Saltelli::new(3, 1 << 17, 1).is_err());
        assert!(Saltelli::new(0, 64, 1).is_err());
        assert!(Saltelli::new(129, 64, 1).is_err());
        assert!(Saltelli::new(128, 4, 1).is_ok());
        assert!(sequence(4, 257, 1).is_err());
        let d = Saltelli::new(2, 8, 1).unwrap();
        assert_eq!((d.k(), d.n(), d.runs(), d.points().len()), (2, 8, 32, 32));
        assert!(matches!(d.analyze(&[1.0; 31], 200, 1, LEVEL), Err(StatsError::Length { .. })));
        assert!(d.analyze(&[1.0; 32], 200, 1, LEVEL).is_err(), "an output that does not vary");
        let mut y: Vec<f64> = (0..32).map(f64::from).collect();
        y[5] = f64::INFINITY;
        assert!(matches!(d.analyze(&y, 200, 1, LEVEL), Err(StatsError::NotFinite { index: 5, .. })));
    }

    /// The tolerance's evidence, not part of the suite (`cargo test -p faac-cli --release --lib
    /// ishigami_error_over_seeds -- --ignored --nocapture`): for N = 2^9 … 2^13, over 100
    /// scrambling seeds, the median and largest worst-index error, and how often the bootstrap
    /// interval covers the exact value.
    #[test]
    #[ignore = "the tolerance's evidence: 100 seeds × 5 sizes, run by hand"]
    fn ishigami_error_over_seeds() {
        for m in 9..=13 {
            let n = 1usize << m;
            let (mut errors, mut covered, mut total) = (Vec::new(), 0usize, 0usize);
            for seed in 0..100u32 {
                let ix = run(n, seed, 500);
                errors.push(worst_error(&ix));
                for (e, (s, st)) in ix.iter().zip(exact()) {
                    covered += usize::from(e.first.interval.contains(s))
                        + usize::from(e.total.interval.contains(st));
                    total += 2;
                }
            }
            errors.sort_by(f64::total_cmp);
            println!("N = 2^{m}: worst-index error median {:.4}, 95th percentile {:.4}, max {:.4}; interval coverage {covered}/{total}", errors[50], errors[95], errors[99]);
        }
    }
}
