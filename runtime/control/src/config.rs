//! Controller configuration: a variant's maps, mechanisms and parameters, validated once.
//!
//! The controller never sees where a variant came from (the compiled `include_fz!` module or the
//! reference evaluator): it is handed up to three maps as [`MapFn`], the three mechanism switches
//! and two lookups, one for the variant's `fixed` values and one for its flattened schema values
//! (`lambda_m3_min`, `tau_base`, `sample_time`, ...). Every number the controller uses comes from
//! these lookups; none is written here as a Rust literal.

use std::sync::Arc;

/// A fuzzy adaptation map `(x0, x1) -> y`, inputs in the map's signature order.
pub type MapFn = Arc<dyn Fn(f64, f64) -> f64 + Send + Sync>;

/// Why a variant cannot configure a controller.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A schema value the controller needs is absent.
    #[error("variant `{variant}` has no value for parameter `{name}`")]
    Missing {
        /// Variant name.
        variant: String,
        /// Flattened parameter name.
        name: &'static str,
    },
    /// A value is NaN or infinite.
    #[error("parameter `{name}` of variant `{variant}` is not finite: {value}")]
    NotFinite {
        /// Variant name.
        variant: String,
        /// Flattened parameter name.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A value violates the domain the controller relies on.
    #[error("parameter `{name}` of variant `{variant}` is invalid: {reason}")]
    Invalid {
        /// Variant name.
        variant: String,
        /// Flattened parameter name.
        name: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
}

/// The three mechanism switches of a variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mechanisms {
    /// Energy tank (Eqs. 35–46, Algorithm 1); when off, η_T = 1 and all gates are 1.
    pub tank: bool,
    /// Contact-transition recovery (Algorithm 2, Eqs. 48–53).
    pub recovery: bool,
    /// The AAC stiffness-adaptation baseline (docs/runtime.md, "AAC").
    pub stiffness_adaptation: bool,
    /// ε (Eq. 16) from the measured tool position x instead of the commanded motion x_c
    /// (docs/runtime.md, "ε and its universe"); off is the paper's Eq. (16) as written.
    pub eps_measured: bool,
}

impl Mechanisms {
    /// The switches of a generated variant.
    pub fn of(v: &crate::maps::faac::Variant) -> Self {
        Mechanisms {
            tank: v.tank,
            recovery: v.recovery,
            stiffness_adaptation: v.stiffness_adaptation,
            eps_measured: v.eps_measured,
        }
    }
}

/// Closed interval `[min, max]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end.
    pub min: f64,
    /// Upper end.
    pub max: f64,
}

impl Range {
    /// `sat_[min, max](x)` of Eqs. (31)–(33).
    #[inline]
    pub fn sat(&self, x: f64) -> f64 {
        x.max(self.min).min(self.max)
    }
}

/// Values a variant fixes (`fixed NAME = VALUE`), replacing the adapted ones.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Fixed {
    /// Fixed λ_M,3.
    pub lambda_m3: Option<f64>,
    /// Fixed λ_D,3 (bypasses Eq. 27).
    pub lambda_d3: Option<f64>,
    /// Fixed r_MD.
    pub r_md: Option<f64>,
    /// Fixed λ_s.
    pub lambda_s: Option<f64>,
    /// Fixed λ_K,3.
    pub lambda_k3: Option<f64>,
}

/// Every number the controller uses, by its schema name (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(
    missing_docs,
    reason = "fields are the schema entries of faac-dsl/src/ir/schema.rs, documented there"
)]
pub struct Params {
    pub lambda_m3: Range,
    pub r_md: Range,
    pub lambda_s: Range,
    pub f_contact: f64,
    pub n_w: usize,
    pub tank_min: f64,
    pub tank_max: f64,
    pub zeta_min: f64,
    pub lambda_k_eps: f64,
    pub tau_base: f64,
    pub tau_max: f64,
    pub gamma_d: f64,
    pub rho: f64,
    pub sample_time: f64,
    pub lambda_m3_init: f64,
    pub lambda_d3_init: f64,
    pub r_md_init: f64,
    pub lambda_s_init: f64,
    pub lambda_k3_nom: f64,
    pub lambda_m_trans: f64,
    pub lambda_d_trans: f64,
    pub lambda_k_trans: f64,
    pub tank_init: f64,
    pub eps_scale: f64,
    pub aac_gain: f64,
    pub aac_ref_offset: f64,
    pub aac_stiffness: Range,
    pub aac_stiffness_init: f64,
}

/// A validated controller configuration.
#[derive(Clone)]
pub struct ControllerConfig {
    /// Variant name.
    pub name: String,
    /// MAFM, `(f_e, Δf_e) -> Δλ*_M,3`; `None` gives zero candidate increments.
    pub mafm: Option<MapFn>,
    /// DMRFM, `(f_e, Δf_e) -> Δr*_MD`; `None` gives zero candidate increments.
    pub dmrfm: Option<MapFn>,
    /// RQ-SFM, `(ε, STD(x_c − x)) -> Δλ*_s`; `None` gives zero candidate increments.
    pub rqsfm: Option<MapFn>,
    /// Mechanism switches.
    pub mechanisms: Mechanisms,
    /// Fixed values.
    pub fixed: Fixed,
    /// Schema values.
    pub params: Params,
}

impl std::fmt::Debug for ControllerConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ControllerConfig")
            .field("name", &self.name)
            .field("mafm", &self.mafm.is_some())
            .field("dmrfm", &self.dmrfm.is_some())
            .field("rqsfm", &self.rqsfm.is_some())
            .field("mechanisms", &self.mechanisms)
            .field("fixed", &self.fixed)
            .field("params", &self.params)
            .finish()
    }
}

struct Reader<'a> {
    variant: &'a str,
    values: &'a dyn Fn(&str) -> Option<f64>,
}

impl Reader<'_> {
    fn get(&self, name: &'static str) -> Result<f64, ConfigError> {
        let value = (self.values)(name)
            .ok_or_else(|| ConfigError::Missing { variant: self.variant.to_string(), name })?;
        if !value.is_finite() {
            return Err(ConfigError::NotFinite { variant: self.variant.to_string(), name, value });
        }
        Ok(value)
    }

    fn positive(&self, name: &'static str) -> Result<f64, ConfigError> {
        let v = self.get(name)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.invalid(name, "must be positive"))
        }
    }

    fn non_negative(&self, name: &'static str) -> Result<f64, ConfigError> {
        let v = self.get(name)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self.invalid(name, "must not be negative"))
        }
    }

    fn range(&self, min: &'static str, max: &'static str) -> Result<Range, ConfigError> {
        let r = Range { min: self.positive(min)?, max: self.positive(max)? };
        if r.min <= r.max {
            Ok(r)
        } else {
            Err(self.invalid(max, "upper end below lower end"))
        }
    }

    fn invalid(&self, name: &'static str, reason: &'static str) -> ConfigError {
        ConfigError::Invalid { variant: self.variant.to_string(), name, reason }
    }
}

impl ControllerConfig {
    /// Builds and validates a configuration.
    ///
    /// `fixed` looks up the variant's `fixed` values (`lambda_m3`, `lambda_d3`, `r_md`,
    /// `lambda_s`, `lambda_k3`); `values` looks up its flattened schema values.
    pub fn new(
        name: &str,
        mafm: Option<MapFn>,
        dmrfm: Option<MapFn>,
        rqsfm: Option<MapFn>,
        mechanisms: Mechanisms,
        fixed: &dyn Fn(&str) -> Option<f64>,
        values: &dyn Fn(&str) -> Option<f64>,
    ) -> Result<Self, ConfigError> {
        let r = Reader { variant: name, values };
        let n_w_value = r.get("n_w")?;
        if n_w_value < 2.0 || n_w_value.fract() != 0.0 || n_w_value > 1e9 {
            return Err(r.invalid("n_w", "must be a whole number of at least 2 samples"));
        }
        let params = Params {
            lambda_m3: r.range("lambda_m3_min", "lambda_m3_max")?,
            r_md: r.range("r_md_min", "r_md_max")?,
            lambda_s: r.range("lambda_s_min", "lambda_s_max")?,
            f_contact: r.positive("f_contact")?,
            #[allow(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                reason = "checked whole and in range above"
            )]
            n_w: n_w_value as usize,
            tank_min: r.non_negative("tank_min")?,
            tank_max: r.positive("tank_max")?,
            zeta_min: r.positive("zeta_min")?,
            lambda_k_eps: r.positive("lambda_k_eps")?,
            tau_base: r.positive("tau_base")?,
            tau_max: r.positive("tau_max")?,
            gamma_d: r.non_negative("gamma_d")?,
            rho: r.positive("rho")?,
            sample_time: r.positive("sample_time")?,
            lambda_m3_init: r.positive("lambda_m3_init")?,
            lambda_d3_init: r.positive("lambda_d3_init")?,
            r_md_init: r.positive("r_md_init")?,
            lambda_s_init: r.positive("lambda_s_init")?,
            lambda_k3_nom: r.non_negative("lambda_k3_nom")?,
            lambda_m_trans: r.positive("lambda_m_trans")?,
            lambda_d_trans: r.positive("lambda_d_trans")?,
            lambda_k_trans: r.non_negative("lambda_k_trans")?,
            tank_init: r.non_negative("tank_init")?,
            eps_scale: r.positive("eps_scale")?,
            aac_gain: r.positive("aac_gain")?,
            aac_ref_offset: r.positive("aac_ref_offset")?,
            aac_stiffness: r.range("aac_stiffness_min", "aac_stiffness_max")?,
            aac_stiffness_init: r.positive("aac_stiffness_init")?,
        };
        let p = &params;
        if p.tank_min >= p.tank_max {
            return Err(r.invalid("tank_max", "must exceed tank_min"));
        }
        if !(p.tank_min..=p.tank_max).contains(&p.tank_init) {
            return Err(r.invalid("tank_init", "must lie in [tank_min, tank_max]"));
        }
        if p.lambda_s.max > p.lambda_m3.max {
            return Err(r.invalid("lambda_s_max", "must not exceed lambda_m3_max (λ_b)"));
        }
        if !(p.lambda_s.min..=p.lambda_s.max).contains(&p.lambda_s_init) {
            return Err(r.invalid("lambda_s_init", "must lie in the lambda_s range"));
        }
        if !(p.lambda_s_init..=p.lambda_m3.max).contains(&p.lambda_m3_init) {
            return Err(r.invalid("lambda_m3_init", "must lie in [lambda_s_init, lambda_m3_max] (Eq. 26)"));
        }
        if !(p.r_md.min..=p.r_md.max).contains(&p.r_md_init) {
            return Err(r.invalid("r_md_init", "must lie in the r_md range"));
        }
        if !(p.aac_stiffness.min..=p.aac_stiffness.max).contains(&p.aac_stiffness_init) {
            return Err(r.invalid("aac_stiffness_init", "must lie in the aac_stiffness range"));
        }
        if p.tau_base > p.tau_max {
            return Err(r.invalid("tau_base", "must not exceed tau_max"));
        }
        let fr = Reader { variant: name, values: fixed };
        let fixed_value = |n: &'static str, allow_zero: bool| -> Result<Option<f64>, ConfigError> {
            match fixed(n) {
                None => Ok(None),
                Some(v) if !v.is_finite() => {
                    Err(ConfigError::NotFinite { variant: name.to_string(), name: n, value: v })
                }
                Some(v) if v > 0.0 || (allow_zero && v == 0.0) => Ok(Some(v)),
                Some(_) => Err(fr.invalid(n, "fixed value out of its domain")),
            }
        };
        let fixed = Fixed {
            lambda_m3: fixed_value("lambda_m3", false)?,
            lambda_d3: fixed_value("lambda_d3", false)?,
            r_md: fixed_value("r_md", false)?,
            lambda_s: fixed_value("lambda_s", false)?,
            lambda_k3: fixed_value("lambda_k3", true)?,
        };
        Ok(ControllerConfig { name: name.to_string(), mafm, dmrfm, rqsfm, mechanisms, fixed, params })
    }

    /// Builds a configuration from a variant given as tables, the shape of the generated
    /// `Variant` (`fixed` and `values` are `(name, value)` lists in SI).
    #[allow(
        clippy::too_many_arguments,
        reason = "the fields of a generated Variant, passed through one by one"
    )]
    pub fn from_tables(
        name: &str,
        mafm: Option<fn(f64, f64) -> f64>,
        dmrfm: Option<fn(f64, f64) -> f64>,
        rqsfm: Option<fn(f64, f64) -> f64>,
        mechanisms: Mechanisms,
        fixed: &[(&str, f64)],
        values: &[(&str, f64)],
    ) -> Result<Self, ConfigError> {
        let wrap = |f: Option<fn(f64, f64) -> f64>| f.map(|f| Arc::new(f) as MapFn);
        let find = |table: &[(&str, f64)], n: &str| table.iter().find(|(k, _)| *k == n).map(|(_, v)| *v);
        ControllerConfig::new(
            name,
            wrap(mafm),
            wrap(dmrfm),
            wrap(rqsfm),
            mechanisms,
            &|n| find(fixed, n),
            &|n| find(values, n),
        )
    }

    /// The configuration of a variant compiled from `rules/faac.fz` by `include_fz!`
    /// ([`crate::maps`]), with the compiled, branch-free maps.
    pub fn from_generated(v: &crate::maps::faac::Variant) -> Result<Self, ConfigError> {
        Self::from_generated_with(v, &[])
    }

    /// [`ControllerConfig::from_generated`] with some flattened schema values replaced
    /// (`(name, SI value)`, as a sensitivity study sets an open choice); every value is
    /// checked as the variant's own would be.
    pub fn from_generated_with(
        v: &crate::maps::faac::Variant,
        overrides: &[(String, f64)],
    ) -> Result<Self, ConfigError> {
        let mechanisms = Mechanisms::of(v);
        let values: Vec<(&str, f64)> =
            v.values.iter().map(|&(n, x)| (n, overridden(overrides, n, x))).collect();
        Self::from_tables(v.name, v.mafm, v.dmrfm, v.rqsfm, mechanisms, v.fixed, &values)
    }

    /// `r_IMD = λ_D,3(0)/λ_M,3(0)`, the initial damping-to-mass ratio. Paper Eq. (27).
    pub fn r_imd(&self) -> f64 {
        self.params.lambda_d3_init / self.params.lambda_m3_init
    }
}

/// `value` of schema entry `name`, or its replacement in `overrides`.
pub fn overridden(overrides: &[(String, f64)], name: &str, value: f64) -> f64 {
    overrides.iter().find(|(n, _)| n == name).map_or(value, |&(_, x)| x)
}

#[cfg(test)]
pub(crate) mod test_values {
    //! Test support: the shipped variants with smooth stand-in maps, so that controller tests
    //! can tell the controller's behaviour from the rule tables'.

    use super::*;

    /// Variant `faac`'s flattened values, as compiled from `rules/faac.fz`.
    pub const FAAC: &[(&str, f64)] = crate::maps::faac::variants::FAAC.values;

    /// Looks `name` up in a `(name, value)` table.
    pub fn lookup(table: &[(&str, f64)], name: &str) -> Option<f64> {
        table.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
    }

    /// Stand-in MAFM: sign-correct smooth function of (f_e, Δf_e) inside [-0.5, 0.5]: raises the
    /// mass when the error and its rate have the same sign (overshoot / rush towards a peak),
    /// lowers it when they differ.
    pub fn mafm_stub() -> MapFn {
        Arc::new(|fe: f64, dfe: f64| {
            0.5 * ((fe / 5.5).clamp(-1.0, 1.0) * (dfe / 1000.0).clamp(-1.0, 1.0)).tanh()
        })
    }

    /// Stand-in DMRFM: raises r_MD with |Δf_e|, lowers it with |f_e|, inside [-2.5, 2.5].
    pub fn dmrfm_stub() -> MapFn {
        Arc::new(|fe: f64, dfe: f64| {
            2.5 * ((dfe / 1000.0).clamp(-1.0, 1.0).abs() - 0.5 * (fe / 5.5).clamp(-1.0, 1.0).abs())
        })
    }

    /// Stand-in RQ-SFM: raises λ_s with ε, lowers it when ε and the STD are small, inside ±0.05.
    pub fn rqsfm_stub() -> MapFn {
        Arc::new(|eps: f64, std: f64| {
            let e = (eps / 5e6).clamp(-1.0, 1.0).max(0.0);
            let s = (std / 2e-3).clamp(0.0, 1.0);
            0.05 * (e.max(s) * 2.0 - 1.0).clamp(-1.0, 1.0).min(e * 4.0)
        })
    }

    /// A test configuration: the named variant of the shipped rules (mechanisms, fixed values and
    /// parameters as compiled), with stand-in maps in place of the variant's maps.
    pub fn config(variant: &str) -> ControllerConfig {
        let v = crate::maps::faac::variant(variant).expect("a variant of rules/faac.fz");
        ControllerConfig::new(
            variant,
            v.mafm.map(|_| mafm_stub()),
            v.dmrfm.map(|_| dmrfm_stub()),
            v.rqsfm.map(|_| rqsfm_stub()),
            Mechanisms::of(v),
            &|n| lookup(v.fixed, n),
            &|n| lookup(v.values, n),
        )
        .expect("the shipped values are valid")
    }
}

#[cfg(test)]
mod tests {
    use super::test_values::*;
    use super::*;

    #[test]
    fn reads_every_value_from_the_lookup() {
        let c = config("faac");
        assert_eq!(c.params.lambda_m3, Range { min: 2.0, max: 10.0 });
        assert_eq!(c.params.n_w, 200);
        assert_eq!(c.params.sample_time, 0.002);
        assert!((c.r_imd() - 2000.0).abs() < 1e-12);
        let aac = config("aac1");
        assert_eq!(aac.fixed.lambda_m3, Some(0.5));
        assert_eq!(aac.fixed.lambda_d3, Some(1000.0));
    }

    #[test]
    fn from_tables_wraps_function_pointers() {
        fn half(a: f64, _: f64) -> f64 {
            a / 2.0
        }
        let mech =
            Mechanisms { tank: true, recovery: false, stiffness_adaptation: false, eps_measured: false };
        let c =
            ControllerConfig::from_tables("t", Some(half), None, None, mech, &[("r_md", 2.0)], FAAC).unwrap();
        assert_eq!(c.mafm.as_ref().map(|f| f(3.0, 0.0)), Some(1.5));
        assert!(c.dmrfm.is_none());
        assert_eq!(c.fixed.r_md, Some(2.0));
        assert_eq!(c.params.tau_max, 5.0);
    }

    #[test]
    fn missing_and_bad_values_are_errors() {
        let mech =
            Mechanisms { tank: true, recovery: true, stiffness_adaptation: false, eps_measured: false };
        let e = ControllerConfig::new("x", None, None, None, mech, &|_| None, &|n| {
            if n == "tau_base" {
                None
            } else {
                lookup(FAAC, n)
            }
        })
        .unwrap_err();
        assert_eq!(e, ConfigError::Missing { variant: "x".into(), name: "tau_base" });
        let e = ControllerConfig::new("x", None, None, None, mech, &|_| None, &|n| {
            if n == "n_w" {
                Some(1.5)
            } else {
                lookup(FAAC, n)
            }
        })
        .unwrap_err();
        assert!(matches!(e, ConfigError::Invalid { name: "n_w", .. }));
        let e = ControllerConfig::new("x", None, None, None, mech, &|_| None, &|n| {
            if n == "tank_init" {
                Some(f64::NAN)
            } else {
                lookup(FAAC, n)
            }
        })
        .unwrap_err();
        assert!(matches!(e, ConfigError::NotFinite { name: "tank_init", .. }));
        let e = ControllerConfig::new(
            "x",
            None,
            None,
            None,
            mech,
            &|n| (n == "lambda_m3").then_some(-1.0),
            &|n| lookup(FAAC, n),
        )
        .unwrap_err();
        assert!(matches!(e, ConfigError::Invalid { name: "lambda_m3", .. }));
        assert!(e.to_string().starts_with("parameter `lambda_m3`"));
    }
}

#[cfg(test)]
mod generated_tests {
    use super::*;

    #[test]
    fn every_compiled_variant_builds_a_valid_configuration() {
        for v in crate::maps::faac::VARIANTS {
            let c = ControllerConfig::from_generated(v).unwrap_or_else(|e| panic!("{}: {e}", v.name));
            assert_eq!(c.mafm.is_some(), v.mafm.is_some(), "{}", v.name);
            assert_eq!(c.mechanisms.tank, v.tank, "{}", v.name);
        }
        assert!(crate::variants::config("no_such_variant").is_err());
        let faac = crate::variants::config("faac").unwrap();
        assert_eq!(faac.params.lambda_m3, Range { min: 2.0, max: 10.0 });
    }

    #[test]
    fn overrides_replace_a_value_and_are_checked_like_it() {
        let o = |n: &str, x: f64| vec![(n.to_string(), x)];
        let c = crate::variants::config_with("faac", &o("lambda_d3_init", 600.0)).unwrap();
        assert_eq!(c.params.lambda_d3_init, 600.0);
        assert_eq!(
            crate::variants::config("faac").unwrap().params.lambda_d3_init,
            6000.0,
            "the shipped value"
        );
        // Outside the λ_M,3 range [2, 10] kg: refused as the variant's own value would be.
        assert!(crate::variants::config_with("faac", &o("lambda_m3_init", 50.0)).is_err());
        // A fixed value is not a schema value: aac1 keeps its fixed λ_D,3.
        let a = crate::variants::config_with("aac1", &o("lambda_d3_init", 600.0)).unwrap();
        assert_eq!(a.fixed.lambda_d3, Some(1000.0));
    }
}
