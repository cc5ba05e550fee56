//! What the polishing surface demands against what a damper can give: along the contact normal
//! an admittance in contact behaves as a damper driven by the force error, so with the force
//! error at most F_d (the tool about to leave the surface) it moves at most F_d/λ_D,3. A
//! surface that rises or falls faster than that under the feed makes the force error grow, or
//! the tool lift off, whatever the maps do.

use faac_control::config::ControllerConfig;

use crate::study::experiments::Bench;
use crate::study::report::Report;
use crate::study::setup::{controller_label, Setup};

/// The report's table: the surface's demand beside F_d/λ_D,3 at each controller's bounds.
pub(super) fn demands_section(r: &mut Report, bench: &Bench) {
    let setup = &bench.setup;
    let (rise, fall) = surface_demand(setup);
    r.para(format!(
        "Along the normal the polishing surface demands up to {:.2} mm/s going up and {:.2} mm/s coming down \
         (feed {} mm/s). FAAC's family sets λ_K,3 = 0 in contact (Algorithm 2), so along the normal it is a \
         damper driven by the force error and moves at most about F_d/λ_D,3 before the force error reaches F_d; \
         where that is below the demand it cannot follow the surface, whatever its maps do.",
        rise * 1e3,
        fall * 1e3,
        setup.polish_speed * 1e3
    ));
    let rows = bench
        .polish_controllers()
        .iter()
        .map(|c| {
            let (lo, hi) = damping_range(bench.config(c));
            let f = setup.polish_force;
            vec![
                format!("{} (`{c}`)", controller_label(c)),
                format!("{lo:.0} … {hi:.0}"),
                format!("{:.3} … {:.3}", f / hi * 1e3, f / lo * 1e3),
                if bench.config(c).mechanisms.stiffness_adaptation {
                    "— (its stiffness pulls it towards the teaching points)"
                } else if f / lo >= fall.max(rise) {
                    "yes, at its lowest damping"
                } else {
                    "no"
                }
                .to_string(),
            ]
        })
        .collect();
    r.table(
        "Surface demand against F_d/λ_D,3",
        ["controller", "λ_D,3 range (N·s/m)", "F_d/λ_D,3 (mm/s)", "can it match the steepest slope?"]
            .map(String::from)
            .to_vec(),
        rows,
    );
}

/// The surface's normal velocity demand over a polishing pass (m/s): the steepest rise and
/// the steepest fall of the surface height ([`Setup::polish_surface`]) under the feed.
pub fn surface_demand(setup: &Setup) -> (f64, f64) {
    let n = 2000;
    let ds = setup.polish_length / f64::from(n);
    let mut rise: f64 = 0.0;
    let mut fall: f64 = 0.0;
    for i in 0..n {
        let s = f64::from(i) * ds;
        let slope = (setup.polish_surface(s + ds).0 - setup.polish_surface(s).0) / ds;
        rise = rise.max(slope * setup.polish_speed);
        fall = fall.max(-slope * setup.polish_speed);
    }
    (rise, fall)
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

    #[test]
    fn a_flat_surface_demands_nothing_and_the_shipped_crown_something() {
        let mut s = Setup::new(false);
        let (rise, fall) = surface_demand(&s);
        assert!(rise > 0.0 && fall > 0.0, "{rise} {fall}");
        // The lip dominates: it rises and falls much faster than the crown.
        s.polish_lip.0 = 0.0;
        let (rise_no_lip, _) = surface_demand(&s);
        assert!(rise_no_lip < rise);
        s.polish_crown = 0.0;
        assert_eq!(surface_demand(&s), (0.0, 0.0));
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
