//! Seeded randomised closed-loop runs: invariants of §4 and the passivity audit over many
//! scenarios (k_e log-uniform in [1e3, 1e6] N/m, force steps and releases, noise, filtering,
//! surface offsets, tool tilts, inner-loop delays).

use nalgebra::{Rotation3, Unit, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::config::test_values::config;
use crate::plant::SensingCase;
use crate::sim::{simulate, Scenario};

const RUNS: usize = 1200;
const VARIANTS: &[&str] = &["faac", "faac_no_recovery", "faac_m", "faac_no_tank", "aac1"];

fn scenario(rng: &mut ChaCha8Rng) -> Scenario {
    let k_e = 10f64.powf(rng.gen_range(3.0..6.0));
    let steps = rng.gen_range(250..=500);
    let gap = rng.gen_range(-1e-3..3e-3);
    let f1 = rng.gen_range(5.0..40.0);
    let t_on = rng.gen_range(0.0..0.1);
    let mut schedule = vec![(t_on, f1)];
    if rng.gen_bool(0.7) {
        schedule.push((rng.gen_range(0.3..0.6), 0.0));
        if rng.gen_bool(0.5) {
            schedule.push((rng.gen_range(0.65..0.8), rng.gen_range(5.0..40.0)));
        }
    }
    let sensing = [SensingCase::Ideal, SensingCase::Noisy, SensingCase::Filtered][rng.gen_range(0..3)];
    let mut sc = Scenario::flat(steps, k_e, gap, schedule, sensing, rng.gen());
    sc.surface.point = Vector3::new(rng.gen_range(-0.1..0.1), rng.gen_range(-0.1..0.1), 0.0);
    sc.surface.damping = if rng.gen_bool(0.5) { 0.0 } else { rng.gen_range(0.0..200.0) };
    if rng.gen_bool(0.3) {
        let axis = Unit::new_normalize(Vector3::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), 0.0));
        sc.r_ee = Rotation3::from_axis_angle(&axis, rng.gen_range(0.0..0.5)).matrix() * sc.r_ee;
    }
    sc.plant.delay = rng.gen_range(0..=2);
    sc
}

#[test]
fn randomised_closed_loop_invariants_and_passivity() {
    let configs: Vec<_> = VARIANTS.iter().map(|v| config(v)).collect();
    check_runs(&configs, RUNS, 0x00fa_ac00);
}

/// The same with the shipped maps (as compiled by `include_fz!`; their agreement with the
/// reference evaluator is tested in `tests/tests/it/equivalence.rs`) and every shipped variant.
#[test]
fn randomised_closed_loop_with_the_shipped_rules() {
    let configs: Vec<_> =
        crate::variants::names().iter().map(|v| crate::variants::config(v).unwrap()).collect();
    assert_eq!(configs.len(), 10);
    check_runs(&configs, 800, 0x5eed_0001);
}

fn check_runs(configs: &[crate::config::ControllerConfig], runs: usize, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut worst_raw = f64::INFINITY;
    let mut hit_min = 0;
    let mut worst_margin = f64::INFINITY;
    let mut worst_cumulative = f64::INFINITY;
    let mut audited = 0;
    for run in 0..runs {
        let mut cfg = configs[run % configs.len()].clone();
        // Start the tank anywhere in its range, so that runs reach T_min and exercise the gates.
        cfg.params.tank_init = if rng.gen_bool(0.3) {
            cfg.params.tank_min
        } else {
            rng.gen_range(cfg.params.tank_min..=cfg.params.tank_max)
        };
        let cfg = &cfg;
        let sc = scenario(&mut rng);
        let tr = simulate(cfg, &sc);
        let p = cfg.params;
        let fixed = cfg.fixed;
        for (k, o) in tr.out.iter().enumerate() {
            let ctx = || format!("run {run} ({}) step {k}: {o:?}\n{sc:?}", cfg.name);
            let values = [
                o.lambda_m3,
                o.lambda_d3,
                o.lambda_k3,
                o.r_md,
                o.lambda_s,
                o.tank,
                o.eta_t,
                o.eps,
                o.std,
                o.f_e,
                o.dfe,
            ];
            assert!(o.valid && values.iter().chain(o.x_c.iter()).all(|v| v.is_finite()), "{}", ctx());
            assert!(tr.f_true[k].is_finite() && tr.x[k].is_finite(), "{}", ctx());
            assert!((0.0..=1.0).contains(&o.eta_t), "{}", ctx());
            if fixed.lambda_m3.is_none() {
                assert!(
                    o.lambda_m3 >= o.lambda_s - 1e-12 && o.lambda_m3 <= p.lambda_m3.max + 1e-12,
                    "λ_M,3: {}",
                    ctx()
                );
            }
            if fixed.lambda_s.is_none() {
                assert!(
                    o.lambda_s >= p.lambda_s.min - 1e-12 && o.lambda_s <= p.lambda_s.max + 1e-12,
                    "λ_s: {}",
                    ctx()
                );
            }
            if fixed.r_md.is_none() && fixed.lambda_d3.is_none() {
                assert!(o.r_md >= p.r_md.min - 1e-9 && o.r_md <= p.r_md.max + 1e-9, "r_MD: {}", ctx());
            }
            assert!(o.tank >= p.tank_min && o.tank <= p.tank_max, "tank: {}", ctx());
            assert!(o.lambda_d3 > 0.0 && o.lambda_k3 >= 0.0, "{}", ctx());
            // Fixed values stay constant.
            for (fixed, got) in [
                (fixed.lambda_m3, o.lambda_m3),
                (fixed.lambda_d3, o.lambda_d3),
                (fixed.r_md, o.r_md),
                (fixed.lambda_s, o.lambda_s),
                (fixed.lambda_k3, o.lambda_k3),
            ] {
                if let Some(v) = fixed {
                    assert_eq!(got, v, "fixed value moved: {}", ctx());
                }
            }
        }
        if cfg.mechanisms.tank {
            audited += 1;
            assert!(tr.audit.passive(), "run {run} ({}): {:?}\n{sc:?}", cfg.name, tr.audit);
            worst_margin = worst_margin.min(tr.audit.worst_step_margin);
            worst_raw = worst_raw.min(tr.audit.worst_step_raw);
            if tr.out.iter().any(|o| o.tank <= p.tank_min) {
                hit_min += 1;
            }
            worst_cumulative = worst_cumulative.min(tr.audit.worst_cumulative_margin);
        }
    }
    eprintln!(
        "{runs} runs, {audited} audited (tank on), {hit_min} reached T_min: worst step margin incl. tolerance {worst_margin:e} J, \
         worst raw step margin {worst_raw:e} J, worst cumulative margin {worst_cumulative:e} J"
    );
    assert!(hit_min > 0, "no run exercised the empty-tank gates");
}
