//! From the unit cube to factor values: each factor's range, linear or log, and ranges that
//! depend on other factors, so that a design covers the feasible set and no point is refused.
//!
//! A design ([`super::morris::Morris`], [`super::sobol::Saltelli`]) lives in [0, 1]^k. A
//! [`Space`] maps each coordinate `u` to its factor's value, in factor order:
//! - linear: `lo + u (hi − lo)`; log: `lo (hi/lo)^u` (uniform in `ln x`), as `faac_dsl::ir::Choice`
//!   declares (`choice [lo, hi] log|lin`);
//! - a **dependent** factor's range is a function of the factors before it ([`RangeFn`]).
//!
//! **Reparametrising a dependent factor.** The controller refuses λ_s(0) > λ_M,3(0); a box over
//! both ranges (λ_M,3(0) ∈ [2, 10] kg, λ_s(0) ∈ [2, 5] kg) puts a corner of refused points in
//! every design, and a sample without them is no longer the box. Instead λ_s(0) is drawn, for
//! each λ_M,3(0), over the part of its range that is feasible: `[2, min(5, λ_M,3(0))]`
//! ([`Factor::capped_by`]); or, as a fraction φ of λ_M,3(0) with φ in a declared range
//! ([`Factor::fraction_of`]). Either way every point of the unit cube maps to a feasible point,
//! and every feasible point is reached. The factor the indices speak of is then the coordinate
//! `u` — "where λ_s(0) sits within its feasible range" — not λ_s(0) itself, and the sampling
//! density is uniform in `u`, so a part of the set where the feasible range is narrow is
//! sampled more densely per unit area. A report should say so beside such a factor.

use std::fmt;
use std::sync::Arc;

use faac_dsl::ir::Choice;

use super::{Result, StatsError};

/// How a range is spanned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// `lo + u (hi − lo)`.
    Linear,
    /// `lo (hi/lo)^u`; needs `0 < lo`.
    Log,
}

/// The range `(lo, hi)` of a dependent factor given the values of the factors before it
/// (`earlier[j]` is factor j's value, SI). It may read only the factors it was declared to depend
/// on (see [`Factor::dependent`]).
pub type RangeFn = dyn Fn(&[f64]) -> (f64, f64) + Send + Sync;

/// Where a factor's range comes from.
#[derive(Clone)]
enum Bounds {
    Fixed(f64, f64),
    Dependent { on: Vec<usize>, range: Arc<RangeFn> },
}

/// One factor of a design: its name, its range (fixed or dependent) and its scale.
#[derive(Clone)]
pub struct Factor {
    name: String,
    bounds: Bounds,
    scale: Scale,
}

impl fmt::Debug for Factor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut d = f.debug_struct("Factor");
        d.field("name", &self.name).field("scale", &self.scale);
        match &self.bounds {
            Bounds::Fixed(lo, hi) => d.field("lo", lo).field("hi", hi),
            Bounds::Dependent { on, .. } => d.field("depends_on", on),
        };
        d.finish()
    }
}

/// `Ok(())` when `[lo, hi]` is a usable range on `scale`: finite, `lo ≤ hi` (`lo < hi` unless
/// `degenerate_ok`), and `lo > 0` on a log scale.
fn check_range(name: &str, lo: f64, hi: f64, scale: Scale, degenerate_ok: bool) -> Result<()> {
    let err = |hint| Err(StatsError::Range { factor: name.to_owned(), lo, hi, hint });
    if !lo.is_finite() || !hi.is_finite() {
        return err("is not finite");
    }
    if lo > hi || (lo == hi && !degenerate_ok) {
        return err("is empty or reversed: it needs lo < hi");
    }
    if scale == Scale::Log && lo <= 0.0 {
        return err("is on a log scale and needs lo > 0");
    }
    Ok(())
}

/// `u` in `[lo, hi]` on `scale`.
fn at(lo: f64, hi: f64, scale: Scale, u: f64) -> f64 {
    match scale {
        Scale::Linear => lo + (hi - lo) * u,
        Scale::Log => lo * (hi / lo).powf(u),
    }
}

/// The unit coordinate of `x` in `[lo, hi]` on `scale` (0 for a range of one point).
fn unit_of(lo: f64, hi: f64, scale: Scale, x: f64) -> f64 {
    if lo == hi {
        return 0.0;
    }
    match scale {
        Scale::Linear => (x - lo) / (hi - lo),
        Scale::Log => (x / lo).ln() / (hi / lo).ln(),
    }
}

impl Factor {
    /// A factor over the fixed range `[lo, hi]` (`lo < hi`; `lo > 0` on a log scale).
    pub fn new(name: &str, lo: f64, hi: f64, scale: Scale) -> Result<Factor> {
        check_range(name, lo, hi, scale, false)?;
        Ok(Factor { name: name.to_owned(), bounds: Bounds::Fixed(lo, hi), scale })
    }

    /// The factor of an open choice: its name, `[lo, hi]` SI, log or linear as declared.
    pub fn from_choice(c: &Choice) -> Result<Factor> {
        Factor::new(&c.name, c.lo, c.hi, if c.log { Scale::Log } else { Scale::Linear })
    }

    /// A factor whose range is `range(earlier)`, which reads only the factors `on` (each must
    /// come before this one in the [`Space`]). At each point the range must be finite with
    /// `lo ≤ hi` (a single point is allowed), else [`Space::map`] reports it.
    pub fn dependent(
        name: &str,
        scale: Scale,
        on: &[usize],
        range: impl Fn(&[f64]) -> (f64, f64) + Send + Sync + 'static,
    ) -> Factor {
        Factor {
            name: name.to_owned(),
            bounds: Bounds::Dependent { on: on.to_vec(), range: Arc::new(range) },
            scale,
        }
    }

    /// `[lo, min(hi, value of factor cap)]`: the declared range cut to the feasible part, for a
    /// factor that must not exceed another (λ_s(0) ≤ λ_M,3(0)). The cap must never fall below
    /// `lo` (λ_M,3(0)'s own range starting at or above λ_s(0)'s `lo`), else that point is an error.
    pub fn capped_by(name: &str, lo: f64, hi: f64, scale: Scale, cap: usize) -> Result<Factor> {
        check_range(name, lo, hi, scale, false)?;
        Ok(Factor::dependent(name, scale, &[cap], move |v| (lo, hi.min(v[cap]))))
    }

    /// `[lo_frac, hi_frac] × value of factor of`: a factor given as a fraction of another
    /// (λ_s(0) = φ λ_M,3(0), φ ∈ [0.2, 1] say).
    pub fn fraction_of(name: &str, of: usize, lo_frac: f64, hi_frac: f64, scale: Scale) -> Result<Factor> {
        check_range(name, lo_frac, hi_frac, scale, false)?;
        Ok(Factor::dependent(name, scale, &[of], move |v| (lo_frac * v[of], hi_frac * v[of])))
    }

    /// The factor's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its range given the factors before it.
    fn range(&self, earlier: &[f64]) -> Result<(f64, f64)> {
        let (lo, hi) = match &self.bounds {
            Bounds::Fixed(lo, hi) => (*lo, *hi),
            Bounds::Dependent { range, .. } => range(earlier),
        };
        check_range(&self.name, lo, hi, self.scale, true)?;
        Ok((lo, hi))
    }
}

/// The factors of a design, in order: the map from the unit cube to their values.
#[derive(Debug, Clone)]
pub struct Space {
    factors: Vec<Factor>,
}

impl Space {
    /// The space of `factors`; a dependent factor may depend only on factors before it.
    pub fn new(factors: Vec<Factor>) -> Result<Space> {
        for (i, f) in factors.iter().enumerate() {
            if let Bounds::Dependent { on, .. } = &f.bounds {
                if let Some(&j) = on.iter().find(|&&j| j >= i) {
                    #[allow(clippy::cast_precision_loss, reason = "small counts")]
                    return Err(StatsError::Parameter {
                        what: "a dependent factor's dependency",
                        value: j as f64,
                        hint: "must be a factor before it: order the factors so that each range depends only on earlier ones",
                    });
                }
            }
        }
        Ok(Space { factors })
    }

    /// The space of open choices, each over its declared range.
    pub fn from_choices(choices: &[Choice]) -> Result<Space> {
        Space::new(choices.iter().map(Factor::from_choice).collect::<Result<_>>()?)
    }

    /// The number of factors k.
    pub fn len(&self) -> usize {
        self.factors.len()
    }

    /// Whether there are no factors.
    pub fn is_empty(&self) -> bool {
        self.factors.is_empty()
    }

    /// The factors.
    pub fn factors(&self) -> &[Factor] {
        &self.factors
    }

    /// The factor values, SI, of the unit point `u` (one coordinate per factor, each in [0, 1]).
    pub fn map(&self, u: &[f64]) -> Result<Vec<f64>> {
        self.check_len(u.len())?;
        let mut values = Vec::with_capacity(u.len());
        for (f, &x) in self.factors.iter().zip(u) {
            if !(0.0..=1.0).contains(&x) {
                return Err(StatsError::Parameter {
                    what: "a unit coordinate",
                    value: x,
                    hint: "must be in [0, 1]",
                });
            }
            let (lo, hi) = f.range(&values)?;
            values.push(at(lo, hi, f.scale, x));
        }
        Ok(values)
    }

    /// The unit point of factor values (the inverse of [`Space::map`], for marking the declared
    /// point in a design's pictures); a value outside its range gives a coordinate outside [0, 1].
    pub fn unit(&self, values: &[f64]) -> Result<Vec<f64>> {
        self.check_len(values.len())?;
        self.factors
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let (lo, hi) = f.range(&values[..i])?;
                Ok(unit_of(lo, hi, f.scale, values[i]))
            })
            .collect()
    }

    fn check_len(&self, got: usize) -> Result<()> {
        if got == self.len() {
            Ok(())
        } else {
            Err(StatsError::Length {
                what: "a design point (one coordinate per factor)",
                expected: self.len(),
                got,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::sobol::sequence;

    /// λ_M,3(0) ∈ [2, 10] kg, λ_s(0) ∈ [2, 5] kg capped by it, a log factor ∈ [10, 1000].
    fn space() -> Space {
        Space::new(vec![
            Factor::new("lambda_m3_init", 2.0, 10.0, Scale::Linear).unwrap(),
            Factor::capped_by("lambda_s_init", 2.0, 5.0, Scale::Linear, 0).unwrap(),
            Factor::new("k_e", 10.0, 1000.0, Scale::Log).unwrap(),
        ])
        .unwrap()
    }

    #[test]
    fn linear_and_log_ranges_map_ends_and_middles() {
        let s = space();
        assert_eq!(s.map(&[0.0, 0.0, 0.0]).unwrap(), vec![2.0, 2.0, 10.0]);
        assert_eq!(s.map(&[1.0, 1.0, 1.0]).unwrap(), vec![10.0, 5.0, 1000.0]);
        let mid = s.map(&[0.5, 0.5, 0.5]).unwrap();
        assert_eq!(mid[0], 6.0);
        assert_eq!(mid[1], 3.5, "cap min(5, 6) = 5: 2 + 0.5·3");
        assert!((mid[2] - 100.0).abs() < 1e-9, "log midpoint is the geometric mean");
        let low = s.map(&[0.125, 1.0, 0.0]).unwrap();
        assert_eq!(low[..2], [3.0, 3.0], "capped at λ_M,3(0) = 3");
    }

    /// Every point of a Sobol' design maps to a feasible point (λ_s(0) ≤ λ_M,3(0), both in their
    /// declared ranges), the feasible set is covered (points land in its narrow corner near
    /// (2, 2) and in the far corner near (10, 5)), and the unit map inverts the map.
    #[test]
    fn a_capped_factor_covers_the_feasible_set_with_no_refused_point() {
        let s = space();
        let points = sequence(1024, 3, 4).unwrap();
        let mut near_corner = 0;
        let mut far_corner = 0;
        for u in &points {
            let v = s.map(u).unwrap();
            assert!((2.0..=10.0).contains(&v[0]) && (2.0..=5.0).contains(&v[1]) && v[1] <= v[0], "{v:?}");
            near_corner += usize::from(v[0] < 2.5 && v[1] < 2.5);
            far_corner += usize::from(v[0] > 9.5 && v[1] > 4.5);
            let back = s.unit(&v).unwrap();
            assert!(back.iter().zip(u).all(|(a, b)| (a - b).abs() < 1e-9), "{back:?} {u:?}");
        }
        assert!(near_corner > 0 && far_corner > 0, "{near_corner} {far_corner}");
    }

    #[test]
    fn a_fraction_scales_with_the_factor_it_depends_on() {
        let s = Space::new(vec![
            Factor::new("lambda_m3_init", 2.0, 10.0, Scale::Linear).unwrap(),
            Factor::fraction_of("lambda_s_init", 0, 0.25, 1.0, Scale::Linear).unwrap(),
        ])
        .unwrap();
        assert_eq!(s.map(&[1.0, 0.0]).unwrap(), vec![10.0, 2.5]);
        assert_eq!(s.map(&[1.0, 1.0]).unwrap(), vec![10.0, 10.0]);
        assert_eq!(s.map(&[0.0, 0.5]).unwrap(), vec![2.0, 1.25]);
    }

    #[test]
    fn bad_ranges_points_and_orders_are_errors() {
        assert!(Factor::new("x", 1.0, 1.0, Scale::Linear).is_err());
        assert!(Factor::new("x", 2.0, 1.0, Scale::Linear).is_err());
        assert!(Factor::new("x", 0.0, 1.0, Scale::Log).is_err());
        assert!(Factor::new("x", f64::NAN, 1.0, Scale::Linear).is_err());
        let early = Space::new(vec![
            Factor::capped_by("s", 2.0, 5.0, Scale::Linear, 1).unwrap(),
            Factor::new("m", 2.0, 10.0, Scale::Linear).unwrap(),
        ]);
        assert!(early.is_err(), "a dependency on a later factor");
        let s = space();
        assert!(matches!(s.map(&[0.5, 0.5]), Err(StatsError::Length { .. })));
        assert!(s.map(&[0.5, 1.5, 0.5]).is_err());
        assert!(s.map(&[0.5, f64::NAN, 0.5]).is_err());
        // A cap below the capped factor's lo is an infeasible point, reported with the factor.
        let tight = Space::new(vec![
            Factor::new("m", 1.0, 10.0, Scale::Linear).unwrap(),
            Factor::capped_by("s", 2.0, 5.0, Scale::Linear, 0).unwrap(),
        ])
        .unwrap();
        let err = tight.map(&[0.0, 0.5]).unwrap_err();
        assert!(err.to_string().contains("factor `s`"), "{err}");
    }

    #[test]
    fn choices_become_factors_with_their_scale() {
        let c = Choice {
            block: "b".into(),
            name: "k".into(),
            value: 100.0,
            lo: 10.0,
            hi: 1000.0,
            log: true,
            unit: String::new(),
            unit_factor: 1.0,
            reason: String::new(),
            line: 1,
        };
        let s = Space::from_choices(&[c]).unwrap();
        assert!((s.map(&[0.5]).unwrap()[0] - 100.0).abs() < 1e-9);
        assert_eq!(s.factors()[0].name(), "k");
    }

    proptest::proptest! {
        /// Any unit point maps to a feasible point, and back unless λ_M,3(0) sits at 2 kg, where
        /// λ_s(0)'s feasible range is the single point 2 kg and every u₁ maps there.
        #[test]
        fn every_unit_point_is_feasible_and_inverts(u in proptest::collection::vec(0.0f64..=1.0, 3)) {
            let s = space();
            let v = s.map(&u).unwrap();
            proptest::prop_assert!(v[1] <= v[0] && (2.0..=5.0).contains(&v[1]) && (10.0..=1000.0).contains(&v[2]), "{v:?}");
            let back = s.unit(&v).unwrap();
            for i in 0..3 {
                proptest::prop_assert!(i == 1 && v[0] == 2.0 || (back[i] - u[i]).abs() < 1e-9, "{back:?} {u:?}");
            }
        }
    }
}
