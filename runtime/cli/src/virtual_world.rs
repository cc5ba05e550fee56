//! The world of `faac virtual-robot` (docs/deploy.md, "The virtual robot's world"): the contact
//! surface, the force sensor and the plant, each built by the study's own code, so that the
//! virtual robot serves the scenario the study simulates.
//!
//! - The surface is a [`Plane`] with the profile of a study scenario: by default the polishing
//!   pass of Table 9 ([`polish_scenario`], crowned fender section and wheel-arch lip); `crown` and
//!   `lip` are its two parts alone, `step` the step down and back up of the mechanisms
//!   experiment, `flat` no profile. The profile's arc length `s` runs along +y from
//!   [`WorldOptions::start_y`] (the profile is the study's in `s`; its x axis becomes the robot's
//!   y, the direction of the example pass).
//! - The sensor is [`Sensor`] ([`faac_control::plant`]): by default the polishing pass's (Case C,
//!   uniform ±2 N per axis, then the 50 Hz first-order low-pass, §4.8); `--sensor-noise σ` selects
//!   the study's measured sensor (Gaussian σ per axis, optional band-limited noise, optional
//!   low-pass), seeded.
//! - The plant is [`faac_control::plant::Plant`] with the paper's inner loop and `--latency`
//!   samples of command latency before it ([`PlantParams::delay`]).

use nalgebra::Vector3;

use crate::study::setup::mechanisms::{mech_scenarios, MechSetup};
use crate::study::setup::scenarios::{polish_scenario, Setup};
use faac_control::plant::{Plane, PlantParams, SensingCase, Sensor, SensorParams, SurfaceProfile};

/// Largest crown sagitta and step depth accepted (m): hardware.md §3/§6 put the height change
/// over a 400 mm pass at 5–40 mm.
pub const MAX_HEIGHT: f64 = 0.05;

/// Largest lip height accepted (m): a feature line or lip of a few mm (the study's is 4 mm).
pub const MAX_LIP: f64 = 0.02;

/// Largest white or band-limited noise σ accepted (N): ten times the noisiest sensor in
/// hardware.md §1 (UR CB-series internal estimate, σ 3.6 N), rounded up.
pub const MAX_NOISE: f64 = 40.0;

/// The contact surface of the virtual robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SurfaceKind {
    /// The study's polishing surface (Table 9 / Fig. 8): crown and lip together.
    Polish,
    /// No profile.
    Flat,
    /// The polishing surface's crown alone, of this sagitta (m).
    Crown(f64),
    /// The polishing surface's wheel-arch lip alone, of this height (m).
    Lip(f64),
    /// The mechanisms experiment's step down and back up, of this depth (m).
    Step(f64),
}

impl SurfaceKind {
    /// Parses `polish`, `flat`, `crown[:SAGITTA]`, `lip[:HEIGHT]` or `step[:DEPTH]` (metres;
    /// without a size, the study's).
    pub fn parse(text: &str) -> Result<Self, String> {
        let (name, size) = match text.split_once(':') {
            Some((n, s)) => (n, Some(s)),
            None => (text, None),
        };
        let sized = size.is_some();
        let size = |default: f64, max: f64| -> Result<f64, String> {
            let Some(s) = size else { return Ok(default) };
            let v: f64 = s.trim().parse().map_err(|_| format!("`{s}`: expected a size in metres"))?;
            if v.is_finite() && v > 0.0 && v <= max {
                Ok(v)
            } else {
                Err(format!("`{text}`: the size must be in (0, {max}] m"))
            }
        };
        let setup = Setup::new(false);
        let mech = MechSetup::new(false);
        match name {
            "polish" | "flat" if sized => Err(format!("`{text}`: `{name}` takes no size")),
            "polish" => Ok(SurfaceKind::Polish),
            "flat" => Ok(SurfaceKind::Flat),
            "crown" => Ok(SurfaceKind::Crown(size(setup.polish_crown, MAX_HEIGHT)?)),
            "lip" => Ok(SurfaceKind::Lip(size(setup.polish_lip.0, MAX_LIP)?)),
            "step" => Ok(SurfaceKind::Step(size(mech.step.2, MAX_HEIGHT)?)),
            _ => Err(format!(
                "unknown surface `{name}` (known: polish, flat, crown[:SAGITTA], lip[:HEIGHT], step[:DEPTH], sizes in m)"
            )),
        }
    }
}

/// Band-limited sensor noise: σ (N) of white Gaussian noise through a first-order low-pass at
/// the corner (Hz), scaled to σ in steady state (the study's measured sensor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// Standard deviation, N.
    pub sigma: f64,
    /// Corner frequency, Hz.
    pub hz: f64,
}

/// Parses `SIGMA@HZ` (N, Hz) of band-limited noise.
pub fn parse_band(text: &str) -> Result<Band, String> {
    let bad = || format!("`{text}`: expected SIGMA@HZ, e.g. 0.3@10 (N, Hz)");
    let (s, h) = text.split_once('@').ok_or_else(bad)?;
    let sigma: f64 = s.trim().parse().map_err(|_| bad())?;
    let hz: f64 = h.trim().parse().map_err(|_| bad())?;
    if !(sigma.is_finite() && (0.0..=MAX_NOISE).contains(&sigma)) {
        return Err(format!("`{text}`: σ must be in [0, {MAX_NOISE}] N"));
    }
    if !(hz.is_finite() && hz > 0.0) {
        return Err(format!("`{text}`: the corner must be a positive number of Hz"));
    }
    Ok(Band { sigma, hz })
}

/// Everything the virtual robot's world is made of.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldOptions {
    /// The surface's profile.
    pub surface: SurfaceKind,
    /// Height of the surface at `s = 0` (and everywhere on a flat one), m.
    pub surface_z: f64,
    /// The y at which the profile's arc length `s` is 0, m.
    pub start_y: f64,
    /// Contact stiffness, N/m (`None`: the scenario's).
    pub stiffness: Option<f64>,
    /// White Gaussian noise σ of the measured sensor, N (`None`: the polishing pass's Case C).
    pub sensor_noise: Option<f64>,
    /// Band-limited noise of the measured sensor.
    pub sensor_band: Option<Band>,
    /// First-order low-pass of the measured sensor, Hz.
    pub sensor_lowpass: Option<f64>,
    /// Command latency, samples.
    pub latency: usize,
    /// Noise seed.
    pub seed: u64,
}

impl Default for WorldOptions {
    /// The study's polishing scenario: its surface and stiffness, Case C, no latency, seed 1,
    /// the surface 2 mm (the study's approach gap) below the virtual robot's home pose at z =
    /// 0.2 m, the profile starting at the home pose's y = 0.
    fn default() -> Self {
        let setup = Setup::new(false);
        WorldOptions {
            surface: SurfaceKind::Polish,
            surface_z: 0.2 - setup.gap,
            start_y: 0.0,
            stiffness: None,
            sensor_noise: None,
            sensor_band: None,
            sensor_lowpass: None,
            latency: 0,
            seed: setup.seed,
        }
    }
}

/// What the virtual robot runs: its surface, its sensor's case and parameters, its plant.
#[derive(Debug, Clone)]
pub struct World {
    /// The contact surface, in the robot's base frame.
    pub surface: Plane,
    /// Sensing case.
    pub sensing: SensingCase,
    /// Sensor parameters.
    pub sensor: SensorParams,
    /// Plant parameters.
    pub plant: PlantParams,
    /// Noise seed.
    pub seed: u64,
}

impl World {
    /// The world of `o` for a robot of period `ts` (s); an error names the bad option.
    pub fn new(o: &WorldOptions, ts: f64) -> Result<Self, String> {
        let (profile, stiffness) = profile(o.surface, ts);
        let stiffness = o.stiffness.unwrap_or(stiffness);
        let profile = profile.map(|knots| SurfaceProfile { tangent: Vector3::y(), knots });
        let surface = Plane {
            point: Vector3::new(0.0, o.start_y, o.surface_z),
            normal: Vector3::z(),
            stiffness,
            damping: 0.0,
            profile,
        };
        let (sensing, sensor) = sensor(o)?;
        let plant = PlantParams { delay: o.latency, ..PlantParams::paper() };
        plant
            .check(ts, surface.max_stiffness(), surface.damping)
            .map_err(|e| format!("--latency / --stiffness: {e}"))?;
        Ok(World { surface, sensing, sensor, plant, seed: o.seed })
    }

    /// The sensing chain, seeded.
    pub fn sensor(&self, ts: f64) -> Sensor {
        Sensor::new(self.sensing, self.sensor, ts, self.seed)
    }
}

/// The sensor of `o`: the polishing pass's unless a measured-sensor option is given.
fn sensor(o: &WorldOptions) -> Result<(SensingCase, SensorParams), String> {
    let measured = o.sensor_noise.is_some() || o.sensor_band.is_some() || o.sensor_lowpass.is_some();
    if !measured {
        let setup = Setup::new(false);
        let sc = polish_scenario(&setup, 0.002, setup.seed);
        return Ok((sc.sensing, sc.sensor));
    }
    let sigma = o.sensor_noise.unwrap_or(0.0);
    if !(sigma.is_finite() && (0.0..=MAX_NOISE).contains(&sigma)) {
        return Err(format!("--sensor-noise {sigma}: expected σ in [0, {MAX_NOISE}] N"));
    }
    if let Some(hz) = o.sensor_lowpass {
        if !(hz.is_finite() && hz > 0.0) {
            return Err(format!("--sensor-lowpass {hz}: expected a positive number of Hz"));
        }
    }
    let band = o.sensor_band.map(|b| (b.sigma, b.hz));
    Ok((SensingCase::Measured, SensorParams::measured(sigma, band, o.sensor_lowpass)))
}

/// A profile's knots (s m, height m, stiffness factor), [`SurfaceProfile::knots`].
type Knots = Vec<(f64, f64, f64)>;

/// The knots (s, height, stiffness factor) of `kind`'s profile and the scenario's base
/// stiffness (N/m), from the study's own scenarios.
fn profile(kind: SurfaceKind, ts: f64) -> (Option<Knots>, f64) {
    let setup = Setup::new(false);
    let polish = |s: &Setup| {
        let sc = polish_scenario(s, ts, s.seed);
        (sc.surface.profile.map(|p| p.knots), sc.surface.stiffness)
    };
    match kind {
        SurfaceKind::Polish => polish(&setup),
        SurfaceKind::Flat => (None, setup.polish_stiffness),
        SurfaceKind::Crown(sag) => polish(&Setup {
            polish_crown: sag,
            polish_lip: (0.0, setup.polish_lip.1, setup.polish_lip.2),
            polish_lip_stiffness: 1.0,
            ..setup.clone()
        }),
        SurfaceKind::Lip(h) => polish(&Setup {
            polish_crown: 0.0,
            polish_lip: (h, setup.polish_lip.1, setup.polish_lip.2),
            ..setup.clone()
        }),
        SurfaceKind::Step(depth) => {
            let base = MechSetup::new(false);
            let mech = MechSetup {
                step: (base.step.0, base.step.1, depth, base.step.3, base.step.4, base.step.5),
                ..base
            };
            let sc = mech_scenarios(&mech, ts).into_iter().find(|m| m.name == "step").map(|m| m.scenario);
            sc.map_or((None, mech.k_nominal), |sc| {
                (sc.surface.profile.map(|p| p.knots), sc.surface.stiffness)
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surfaces_parse_with_sizes_and_refuse_bad_ones() {
        assert_eq!(SurfaceKind::parse("polish"), Ok(SurfaceKind::Polish));
        assert_eq!(SurfaceKind::parse("crown:0.002"), Ok(SurfaceKind::Crown(0.002)));
        assert_eq!(SurfaceKind::parse("crown"), Ok(SurfaceKind::Crown(Setup::new(false).polish_crown)));
        assert_eq!(SurfaceKind::parse("step:0.005"), Ok(SurfaceKind::Step(0.005)));
        for bad in ["crown:-1", "crown:0", "crown:nan", "crown:1", "lip:0.5", "step:x", "flat:1", "bump", ""]
        {
            assert!(SurfaceKind::parse(bad).is_err(), "{bad}");
        }
        assert_eq!(parse_band("0.3@10"), Ok(Band { sigma: 0.3, hz: 10.0 }));
        for bad in ["0.3", "-1@10", "0.3@0", "0.3@inf", "a@b", "1e9@10"] {
            assert!(parse_band(bad).is_err(), "{bad}");
        }
    }
}
