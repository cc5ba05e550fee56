//! The study's statistics: pure functions, no I/O, nothing from `study` (issue 19, items 2 and 4).
//!
//! | module | what | source |
//! |---|---|---|
//! | [`interval`] | a mean over seeds with a Student-t interval, a seeded percentile bootstrap, paired margins | Student 1908; Efron & Tibshirani 1993, §13 |
//! | [`verdict`] | a margin's interval against the smallest meaningful difference δ: holds, fails, inconclusive | issue 19 |
//! | [`multiple`] | one-sided t p-values, Holm's step-down adjustment, Holm-step intervals and verdicts of a family | Holm 1979; Shaffer 1980 |
//! | [`proportion`] | the Wilson score interval of a proportion (box fractions) | Wilson 1927 |
//! | [`morris`] | Morris trajectories on a p-level grid, Campolongo's spread selection, μ*, μ, σ | Morris 1991; Campolongo et al. 2007 |
//! | [`sobol`] | the Sobol' sequence (Joe–Kuo direction numbers, Owen-scrambled), Saltelli's matrices, first-order and Jansen total-order indices with bootstrap intervals | Sobol' 1967; Joe & Kuo 2008; Saltelli et al. 2010; Jansen 1999 |
//! | [`design`] | unit-cube points to factor values (linear or log ranges), dependent ranges so that a design covers the feasible set | — |
//!
//! The stages of a sensitivity analysis, as a caller uses them: build a design ([`morris::Morris`]
//! or [`sobol::Saltelli`]) over `k` factors in the unit cube, map each point to factor values with
//! [`design::Space::map`], run the study at each point to one number (a claim's margin), and hand
//! the numbers back, in the design's point order, to the design's `analyze`. Over seeds: the
//! margins of a claim at one setting go to [`interval::mean_t`] (or [`interval::bootstrap_mean`]),
//! the interval to [`verdict::verdict`]; the whole family of claim × arm cells to
//! [`multiple::holm_family`].
//!
//! Every function returns a [`StatsError`] for a bad input (too few values, a non-finite value,
//! a level outside (0, 1), mismatched lengths, a design beyond the sequence's limits); none
//! panics on its input.

pub mod design;
pub mod interval;
pub mod morris;
pub mod multiple;
pub mod proportion;
pub mod sobol;
pub mod verdict;

pub use interval::{Estimate, Interval};
pub use verdict::{Failure, Verdict};

/// The confidence level of every interval of the study: 95 %.
pub const LEVEL: f64 = 0.95;

/// What a statistics function refuses, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StatsError {
    /// Fewer values than the estimator needs.
    #[error("{what} needs at least {need} values, got {got}")]
    TooFew {
        /// The estimate asked for.
        what: &'static str,
        /// The least number of values it is defined for.
        need: usize,
        /// The number given.
        got: usize,
    },
    /// A value that is NaN or infinite (a run that diverged or was refused, for example).
    #[error("{what}: value {index} is not finite ({value}); drop or replace the point before the analysis")]
    NotFinite {
        /// Which input.
        what: &'static str,
        /// Its position.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A confidence level outside the open interval (0, 1), or a family-wise α outside it.
    #[error("level {0} is outside (0, 1); 0.95 is the study's")]
    BadLevel(f64),
    /// Two inputs that must be as long as each other (or as a design) are not.
    #[error("{what}: expected {expected} values, got {got}")]
    Length {
        /// Which input.
        what: &'static str,
        /// The length it must have.
        expected: usize,
        /// Its length.
        got: usize,
    },
    /// Paired values whose seeds do not match one to one.
    #[error("paired margin: seed {seed} {problem}")]
    Seeds {
        /// The first offending seed.
        seed: u64,
        /// What is wrong with it.
        problem: &'static str,
    },
    /// A design or estimator parameter outside what it is defined for.
    #[error("{what} = {value}: {hint}")]
    Parameter {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        hint: &'static str,
    },
    /// A factor whose range is empty, reversed, non-finite, or not positive on a log scale.
    #[error("factor `{factor}`: range [{lo}, {hi}] {hint}")]
    Range {
        /// The factor's name.
        factor: String,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// What is wrong.
        hint: &'static str,
    },
}

/// A statistics result.
pub type Result<T> = std::result::Result<T, StatsError>;

/// `Ok(())` when every value of `xs` is finite, else the first that is not.
fn finite(what: &'static str, xs: &[f64]) -> Result<()> {
    match xs.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(StatsError::NotFinite { what, index, value: xs[index] }),
        None => Ok(()),
    }
}

/// `Ok(())` when `level` is in the open interval (0, 1).
fn check_level(level: f64) -> Result<()> {
    if level > 0.0 && level < 1.0 {
        Ok(())
    } else {
        Err(StatsError::BadLevel(level))
    }
}

/// The arithmetic mean of a non-empty slice.
#[allow(clippy::cast_precision_loss, reason = "counts far below 2^52")]
fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// The sample standard deviation (denominator n − 1) of a slice of at least 2 values.
#[allow(clippy::cast_precision_loss, reason = "counts far below 2^52")]
fn sample_sd(xs: &[f64]) -> f64 {
    let m = mean(xs);
    (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (xs.len() - 1) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    /// The statistics sit below the study: no file of this module names it in a path.
    #[test]
    fn the_statistics_import_nothing_from_the_study() {
        let files = [
            ("mod.rs", include_str!("mod.rs")),
            ("design.rs", include_str!("design.rs")),
            ("interval.rs", include_str!("interval.rs")),
            ("morris.rs", include_str!("morris.rs")),
            ("multiple.rs", include_str!("multiple.rs")),
            ("proportion.rs", include_str!("proportion.rs")),
            ("sobol.rs", include_str!("sobol.rs")),
            ("verdict.rs", include_str!("verdict.rs")),
        ];
        // The needles are built, so that this test's own text does not match them.
        let above = [["crate::", "study"].concat(), ["super::", "super::"].concat()];
        let io = [["std::", "fs"].concat(), ["std::", "io"].concat(), ["std::", "net"].concat()];
        for (name, text) in files {
            assert!(!above.iter().any(|n| text.contains(n.as_str())), "{name} reaches above the statistics");
            assert!(!io.iter().any(|n| text.contains(n.as_str())), "{name} does I/O");
        }
    }
}
