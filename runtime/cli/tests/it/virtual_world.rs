//! The virtual robot's world (`faac virtual-robot --surface/--sensor-noise/--latency`,
//! `faac_cli::virtual_world`): each option changes the world as its help says, stepped through the
//! very plant the server steps (no server, no clock: deterministic), and bad values are usage
//! errors of the built binary.

use std::process::Command;

use faac_cli::virtual_world::{SurfaceKind, World, WorldOptions};
use faac_ur::rtde::plant::{PaperPlant, SensedPlant, VirtualPlant};
use faac_ur::rtde::server::HOME_POSE;

const TS: f64 = 0.002;

/// The virtual robot's plant for `o`, as `faac virtual-robot` builds it (paper plant, sensor).
fn plant(o: &WorldOptions) -> SensedPlant {
    let w = World::new(o, TS).expect("a valid world");
    let inner = PaperPlant::on_surface(HOME_POSE, TS, w.plant, w.surface.clone());
    SensedPlant::new(Box::new(inner), w.sensor(TS))
}

/// An ideal sensor (measured, σ 0, no band, no low-pass): the reading is the true force.
fn ideal(o: WorldOptions) -> WorldOptions {
    WorldOptions { sensor_noise: Some(0.0), ..o }
}

/// A crown of sagitta 10 mm: pressing the tool 5 mm into the surface at several points along
/// the pass, the contact height z + F/k_e follows the study's crown `sag·sin(π s/L)`, L = 0.6 m,
/// from the surface's start.
#[test]
fn a_crown_surface_has_its_contact_height_follow_the_profile() {
    let o = ideal(WorldOptions { surface: SurfaceKind::Crown(0.01), ..WorldOptions::default() });
    let k_e = World::new(&o, TS).unwrap().surface.stiffness;
    for s in [0.0, 0.1, 0.2, 0.3, 0.45, 0.6] {
        let want = o.surface_z + 0.01 * (std::f64::consts::PI * s / 0.6).sin();
        let mut p = plant(&o);
        let z = want - 0.005;
        let target = [HOME_POSE[0], o.start_y + s, z, HOME_POSE[3], HOME_POSE[4], HOME_POSE[5]];
        for _ in 0..500 {
            p.step(&target, TS);
        }
        let height = p.pose()[2] + p.force()[2] / k_e;
        assert!((height - want).abs() < 2e-5, "s = {s}: contact height {height} vs the crown's {want}");
        assert!(p.force()[2] > 0.9 * 0.005 * k_e, "s = {s}: in contact, F = {}", p.force()[2]);
    }
    // A flat surface is where it is told, whatever s.
    let flat = ideal(WorldOptions { surface: SurfaceKind::Flat, ..WorldOptions::default() });
    let mut p = plant(&flat);
    let target = [HOME_POSE[0], 0.3, flat.surface_z - 0.001, HOME_POSE[3], HOME_POSE[4], HOME_POSE[5]];
    for _ in 0..500 {
        p.step(&target, TS);
    }
    assert!((p.pose()[2] + p.force()[2] / 3e4 - flat.surface_z).abs() < 2e-5);
}

/// A step surface drops by its depth past the step's edge: the tool held at the surface's
/// start height loses contact there.
#[test]
fn a_step_surface_drops_by_its_depth() {
    let o = ideal(WorldOptions { surface: SurfaceKind::Step(0.004), ..WorldOptions::default() });
    let w = World::new(&o, TS).unwrap();
    let low = w.surface.profile_at(&nalgebra::Vector3::new(0.5, o.start_y + 0.05, 0.0)).0;
    let high = w.surface.profile_at(&nalgebra::Vector3::new(0.5, o.start_y, 0.0)).0;
    assert!((high - low - 0.004).abs() < 1e-12, "{high} {low}");
}

/// `--sensor-noise σ` over a seeded free-air run (true force 0): the reading's standard
/// deviation per axis is σ within 3 % over 20 000 samples, the same seed repeats it bit for bit,
/// another seed does not; the default world's sensor (Case C) is not the ideal one.
#[test]
fn sensor_noise_has_the_sigma_asked_for() {
    let sigma = 0.5;
    let o = WorldOptions { sensor_noise: Some(sigma), ..WorldOptions::default() };
    let run = |o: &WorldOptions| {
        let mut p = plant(o);
        (0..20_000)
            .map(|_| {
                p.step(&HOME_POSE, TS);
                p.force()
            })
            .collect::<Vec<_>>()
    };
    let a = run(&o);
    for axis in 0..3 {
        let v: Vec<f64> = a.iter().map(|f| f[axis]).collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
        assert!((sd - sigma).abs() < 0.03 * sigma, "axis {axis}: σ {sd}");
        assert!(mean.abs() < 0.02, "axis {axis}: mean {mean}");
    }
    assert_eq!(a, run(&o), "same seed, same noise");
    assert_ne!(a, run(&WorldOptions { seed: 2, ..o.clone() }));
    let default = run(&WorldOptions::default());
    assert!(default.iter().any(|f| f[2] != 0.0), "the default world's sensor is noisy (Case C)");
}

/// `--latency N`: the tool's path after a target step is the undelayed one shifted by N ticks
/// (to rounding).
#[test]
fn latency_delays_the_servoj_target_by_n_ticks() {
    let n = 7;
    let free = WorldOptions { surface: SurfaceKind::Flat, surface_z: 0.0, ..ideal(WorldOptions::default()) };
    let mut target = HOME_POSE;
    target[0] += 0.001;
    let path = |latency: usize| {
        let mut p = plant(&WorldOptions { latency, ..free.clone() });
        (0..60)
            .map(|_| {
                p.step(&target, TS);
                p.pose()[0]
            })
            .collect::<Vec<_>>()
    };
    let (now, late) = (path(0), path(n));
    // At rest the loop's output is x0 up to its coefficients' rounding (Σα − Σβ = 1 within 1e-15).
    assert!(late[..n].iter().all(|&x| (x - HOME_POSE[0]).abs() < 1e-12), "still for {n} ticks: {late:?}");
    for (k, (a, b)) in late[n..].iter().zip(&now).enumerate() {
        assert!((a - b).abs() < 1e-12, "tick {}: {a} vs the undelayed {b}", k + n);
    }
    assert!(now[0] - HOME_POSE[0] > 1e-4, "the undelayed tool moves at once: {}", now[0]);
}

/// The shipped quickstart's teaching points lie on the default world's surface.
#[test]
fn the_fender_example_is_taught_on_the_default_surface() {
    let text = include_str!("../../../examples/fender.toml");
    let c = faac_cli::run_config::RunConfig::parse(text).unwrap();
    let w = World::new(&WorldOptions::default(), TS).unwrap();
    let on_surface: Vec<_> = c
        .teaching_points
        .iter()
        .filter(|p| p.name.strip_prefix('s').is_some_and(|i| i.parse::<u8>().is_ok()))
        .collect();
    assert_eq!(on_surface.len(), 7);
    for p in on_surface {
        let x = nalgebra::Vector3::new(p.pose[0], p.pose[1], p.pose[2]);
        let z = w.surface.point.z + w.surface.profile_at(&x).0;
        assert!((p.pose[2] - z).abs() < 1e-6, "{}: z {} vs the surface's {z}", p.name, p.pose[2]);
    }
}

/// Bad world options are usage errors naming the value, before any port is bound.
#[test]
fn bad_world_options_are_refused() {
    let cases: [(&[&str], &str); 7] = [
        (&["--surface", "crown:-0.002"], "the size must be in (0, 0.05] m"),
        (&["--surface", "bump"], "unknown surface `bump`"),
        (&["--surface", "flat:1"], "`flat` takes no size"),
        (&["--sensor-noise=-1"], "σ must be in [0, 40] N"),
        (&["--sensor-band", "0.3"], "expected SIGMA@HZ"),
        (&["--latency", "5001"], "at most 1000 samples"),
        (&["--plant", "simple", "--surface", "crown"], "--plant simple has a flat surface"),
    ];
    for (args, want) in cases {
        let out = Command::new(env!("CARGO_BIN_EXE_faac"))
            .arg("virtual-robot")
            .args(["--port", "1", "--script-port", "1", "--dashboard-port", "1"])
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
}
