//! What the polishing surface demands against what a damper can give: along the contact normal
//! an admittance in contact behaves as a damper driven by the force error, so with the force
//! error at most F_d (the tool about to leave the surface) it moves at most F_d/λ_D,3. A
//! surface that rises or falls faster than that under the feed makes the force error grow, or
//! the tool lift off, whatever the maps do. The report's tables are `report::demands`.

use faac_control::config::ControllerConfig;
use faac_control::plant::SensingCase;
use faac_control::sim::Scenario;

use crate::study::analysis::fairness::Fairness;
use crate::study::setup::bench::{Bench, CLAIM_CONTROLLERS};
use crate::study::setup::mechanisms::MechSetup;
use crate::study::setup::regime::{all_scenarios, RegimeSetup};
use crate::study::setup::scenarios::{fig_scenario, polish_scenario};

/// Every scenario of the study with its largest F_d: Figs. 4–6 (flat), the polishing pass and
/// the mechanisms experiment's scenarios.
fn scenarios(bench: &Bench, ms: &MechSetup, ts: f64) -> Vec<(String, Scenario)> {
    let setup = &bench.setup;
    let mut out = vec![
        (
            "Figs. 4–6 and the sweep (flat)".to_string(),
            fig_scenario(setup, ts, setup.fig_stiffness[0], SensingCase::Ideal, setup.seed),
        ),
        ("polishing pass (Table 9)".to_string(), polish_scenario(setup, ts, setup.seed)),
    ];
    out.extend(
        all_scenarios(ms, &RegimeSetup::new(), setup, ts)
            .into_iter()
            .map(|m| (format!("mechanisms: `{}`", m.name), m.scenario)),
    );
    out
}

/// A controller's contact-axis damping as one setting builds it.
#[derive(Debug, Clone, PartialEq)]
pub struct Damper {
    /// Variant.
    pub controller: String,
    /// `literal` (the rules as written) or `rule` (the fairness rule).
    pub setting: &'static str,
    /// The range of λ_D,3 it can reach (N·s/m), [`damping_range`].
    pub range: (f64, f64),
    /// Whether it adapts a stiffness (AAC), which pulls it towards the taught path.
    pub stiffness_adaptation: bool,
}

/// One scenario's normal-velocity demand.
#[derive(Debug, Clone, PartialEq)]
pub struct Demand {
    /// Scenario.
    pub scenario: String,
    /// Its largest F_d (N).
    pub f_d: f64,
    /// Steepest normal velocity up and down the surface under the path (m/s).
    pub rise: f64,
    /// See `rise`.
    pub fall: f64,
    /// Per damper of [`Demands::followers`]: F_d/λ_D,3 at its lowest damping reaches the demand.
    pub follows: Vec<bool>,
}

/// Each scenario's demand against what FAAC's family can give, and every controller's
/// F_d/λ_D,3 at its bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Demands {
    /// The claim controllers that are dampers along the normal (no stiffness adaptation),
    /// literal and under the fairness rule.
    pub followers: Vec<Damper>,
    /// One row per scenario of the study.
    pub scenarios: Vec<Demand>,
    /// Every polishing controller, literal, then the claim controllers under the rule.
    pub bounds: Vec<Damper>,
    /// The polishing force (N) at which the bounds are given.
    pub force: f64,
}

fn damper(controller: &str, setting: &'static str, cfg: &ControllerConfig) -> Damper {
    Damper {
        controller: controller.to_string(),
        setting,
        range: damping_range(cfg),
        stiffness_adaptation: cfg.mechanisms.stiffness_adaptation,
    }
}

/// The demands of every scenario of `bench` and of the mechanisms experiment `ms`, with the
/// dampers literal and as `fairness` builds them; `None` without a variant.
pub fn demands(bench: &Bench, fairness: &Fairness, ms: &MechSetup) -> Option<Demands> {
    let ts = bench.ts(bench.variants().first()?);
    let rule =
        |c: &str| fairness.rule_configs.iter().find(|(n, _)| n == c).map(|(n, cfg)| damper(n, "rule", cfg));
    let followers: Vec<Damper> = bench
        .polish_controllers()
        .into_iter()
        .filter(|c| {
            CLAIM_CONTROLLERS.contains(&c.as_str()) && !bench.config(c).mechanisms.stiffness_adaptation
        })
        .flat_map(|c| std::iter::once(damper(&c, "literal", bench.config(&c))).chain(rule(&c)))
        .collect();
    let scenarios = scenarios(bench, ms, ts)
        .into_iter()
        .map(|(scenario, sc)| {
            let (rise, fall) = sc.normal_demand(ts);
            let f_d = sc.f_d_schedule.iter().map(|&(_, f)| f).fold(0.0, f64::max);
            let follows = followers.iter().map(|d| f_d / d.range.0 >= rise.max(fall)).collect();
            Demand { scenario, f_d, rise, fall, follows }
        })
        .collect();
    let bounds = bench
        .polish_controllers()
        .iter()
        .map(|c| damper(c, "literal", bench.config(c)))
        .chain(fairness.rule_configs.iter().map(|(c, cfg)| damper(c, "rule", cfg)))
        .collect();
    Some(Demands { followers, scenarios, bounds, force: bench.setup.polish_force })
}

/// The range of λ_D,3 (N·s/m) a controller can reach: its fixed value, or Eq. (27)'s
/// r_MD·r_IMD·λ_M,3 over the ranges its maps adapt (the initial value where a map is off).
pub fn damping_range(c: &ControllerConfig) -> (f64, f64) {
    if let Some(d) = c.fixed.lambda_d3 {
        return (d, d);
    }
    let p = &c.params;
    let m = match c.fixed.lambda_m3 {
        Some(m) => (m, m),
        None if c.mafm.is_some() => (p.lambda_m3.min, p.lambda_m3.max),
        None => (p.lambda_m3_init, p.lambda_m3_init),
    };
    let r = match c.fixed.r_md {
        Some(r) => (r, r),
        None if c.dmrfm.is_some() => (p.r_md.min, p.r_md.max),
        None => (p.r_md_init, p.r_md_init),
    };
    let r_imd = c.r_imd();
    (r.0 * r_imd * m.0, r.1 * r_imd * m.1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::setup::scenarios::Setup;

    #[test]
    fn a_flat_surface_demands_nothing_and_the_shipped_crown_something() {
        let demand = |s: &Setup| polish_scenario(s, 0.002, s.seed).normal_demand(0.002);
        let mut s = Setup::new(false);
        let (rise, fall) = demand(&s);
        assert!(rise > 0.0 && fall > 0.0, "{rise} {fall}");
        // The crown alone: at most crown·π/L·feed on the way up.
        let crown_only = s.polish_crown * std::f64::consts::PI / s.polish_length * s.polish_speed;
        // The lip dominates: it rises and falls much faster than the crown.
        s.polish_lip.0 = 0.0;
        let (rise_no_lip, _) = demand(&s);
        assert!(rise_no_lip < rise);
        assert!((rise_no_lip - crown_only).abs() / crown_only < 0.01, "{rise_no_lip} vs {crown_only}");
        s.polish_crown = 0.0;
        assert_eq!(demand(&s), (0.0, 0.0));
    }

    #[test]
    fn damping_ranges_follow_the_variants() {
        let aac = faac_control::variants::config("aac1").unwrap();
        assert_eq!(damping_range(&aac), (1000.0, 1000.0));
        let faac = faac_control::variants::config("faac").unwrap();
        // r_IMD = 6000/3 = 2000 1/s; λ_M,3 ∈ [2, 10] kg; r_MD ∈ [1, 20].
        assert_eq!(damping_range(&faac), (4000.0, 400_000.0));
        let m = faac_control::variants::config("faac_m").unwrap();
        assert_eq!(damping_range(&m), (4000.0, 20_000.0));
    }
}
