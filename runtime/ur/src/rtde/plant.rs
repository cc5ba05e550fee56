//! The motion model of the virtual robot, behind [`VirtualPlant`].
//!
//! [`PaperPlant`] is the study's model ([`faac_control::plant::Plant`]: by default the
//! reduced-order inner position loop of Eqs. 17–22 against the unilateral
//! [`faac_control::plant::Plane`]), the very code [`faac_control::sim::simulate`] steps, so a
//! lockstep run reproduces the simulation.
//! [`TrackingContactPlant`] (`--plant simple`) tracks the servo target per axis with a
//! critically damped second-order response and a spring plane.

use nalgebra::Vector3;

use faac_control::plant::{Plane, Plant, PlantParams, Sensor};

/// What the virtual robot needs from a motion model.
pub trait VirtualPlant: Send {
    /// Advances the plant by `dt` seconds towards `target` (x, y, z, rx, ry, rz).
    fn step(&mut self, target: &[f64; 6], dt: f64);
    /// TCP pose (x, y, z, rx, ry, rz), metres and rotation vector.
    fn pose(&self) -> [f64; 6];
    /// TCP speed (linear m/s, angular rad/s).
    fn speed(&self) -> [f64; 6];
    /// Wrench the environment exerts on the tool (sensor convention), N and N·m.
    fn force(&self) -> [f64; 6];
}

/// Placeholder plant: critically damped tracking at `bandwidth_hz` plus a contact plane.
#[derive(Debug, Clone)]
pub struct TrackingContactPlant {
    /// Natural frequency ω_n = 2π·bandwidth, rad/s.
    pub omega_n: f64,
    /// Height of the unilateral contact plane z = surface_z, m.
    pub surface_z: f64,
    /// Contact stiffness, N/m.
    pub stiffness: f64,
    pose: [f64; 6],
    speed: [f64; 6],
}

impl TrackingContactPlant {
    /// A plant at rest at `pose`.
    pub fn new(pose: [f64; 6], bandwidth_hz: f64, surface_z: f64, stiffness: f64) -> Self {
        Self {
            omega_n: 2.0 * std::f64::consts::PI * bandwidth_hz,
            surface_z,
            stiffness,
            pose,
            speed: [0.0; 6],
        }
    }
}

impl VirtualPlant for TrackingContactPlant {
    /// Exact solution over `dt` of ẍ = ω²(r − x) − 2ωẋ with r held constant, per axis, so
    /// any step size is stable.
    fn step(&mut self, target: &[f64; 6], dt: f64) {
        let w = self.omega_n;
        let decay = (-w * dt).exp();
        for ((x, v), r) in self.pose.iter_mut().zip(&mut self.speed).zip(target) {
            let e0 = *x - r;
            let v0 = *v;
            let c = v0 + w * e0;
            *x = r + (e0 + c * dt) * decay;
            *v = (v0 - w * c * dt) * decay;
        }
    }

    fn pose(&self) -> [f64; 6] {
        self.pose
    }

    fn speed(&self) -> [f64; 6] {
        self.speed
    }

    fn force(&self) -> [f64; 6] {
        let depth = self.surface_z - self.pose[2];
        [0.0, 0.0, self.stiffness * depth.max(0.0), 0.0, 0.0, 0.0]
    }
}

/// The study's plant, [`faac_control::plant::Plant`] (the same code the simulation steps), on
/// the translation against a horizontal [`Plane`] `z = surface_z` with normal +z. The
/// orientation follows the target exactly. With [`PlantParams::paper`] it is the paper's inner
/// loop (Eq. 21); other [`PlantParams`] add command latency, set-point limits and a compliant arm.
#[derive(Debug, Clone)]
pub struct PaperPlant {
    plant: Plant,
    ts: f64,
    rot: [f64; 3],
}

impl PaperPlant {
    /// At rest at `pose`, stepped every `ts` seconds (the robot's period), with the plant
    /// parameters `params` (the paper's: [`PlantParams::paper`]).
    pub fn new(pose: [f64; 6], ts: f64, params: PlantParams, surface_z: f64, stiffness: f64) -> Self {
        let plane = Plane {
            point: Vector3::new(0.0, 0.0, surface_z),
            normal: Vector3::z(),
            stiffness,
            damping: 0.0,
            profile: None,
        };
        Self::on_surface(pose, ts, params, plane)
    }

    /// [`PaperPlant::new`] against any surface of the study (a [`Plane`] with an optional
    /// height and stiffness profile, as the study's scenarios build it).
    pub fn on_surface(pose: [f64; 6], ts: f64, params: PlantParams, surface: Plane) -> Self {
        let x0 = Vector3::new(pose[0], pose[1], pose[2]);
        Self { plant: Plant::new(&params, ts, x0, surface), ts, rot: [pose[3], pose[4], pose[5]] }
    }

    /// The contact surface.
    pub fn surface(&self) -> &Plane {
        self.plant.surface()
    }
}

/// A plant whose force is read through the study's sensing chain
/// ([`faac_control::plant::Sensor`], one sample per step): `actual_TCP_force` (and a virtual
/// Net F/T fed from it) carries the sensor's noise and filter, while the contact itself acts
/// with the true force. The reading is taken after each step, of the force at the new pose.
pub struct SensedPlant {
    plant: Box<dyn VirtualPlant>,
    sensor: Sensor,
    reading: [f64; 6],
}

impl SensedPlant {
    /// `plant` read through `sensor`; before the first step the reading is the true force.
    pub fn new(plant: Box<dyn VirtualPlant>, sensor: Sensor) -> Self {
        let reading = plant.force();
        Self { plant, sensor, reading }
    }
}

impl VirtualPlant for SensedPlant {
    fn step(&mut self, target: &[f64; 6], dt: f64) {
        self.plant.step(target, dt);
        let f = self.plant.force();
        let m = self.sensor.measure(&Vector3::new(f[0], f[1], f[2]));
        self.reading = [m.x, m.y, m.z, f[3], f[4], f[5]];
    }

    fn pose(&self) -> [f64; 6] {
        self.plant.pose()
    }

    fn speed(&self) -> [f64; 6] {
        self.plant.speed()
    }

    fn force(&self) -> [f64; 6] {
        self.reading
    }
}

impl VirtualPlant for PaperPlant {
    /// One control period of the plant; `dt` must be the period the plant was built for (the
    /// coefficients depend on it) and is otherwise ignored.
    fn step(&mut self, target: &[f64; 6], dt: f64) {
        debug_assert!(
            (dt - self.ts).abs() <= 1e-12 * self.ts,
            "plant built for {} s, stepped by {dt} s",
            self.ts
        );
        self.plant.step(Vector3::new(target[0], target[1], target[2]));
        self.rot = [target[3], target[4], target[5]];
    }

    fn pose(&self) -> [f64; 6] {
        let x = self.plant.position();
        [x.x, x.y, x.z, self.rot[0], self.rot[1], self.rot[2]]
    }

    fn speed(&self) -> [f64; 6] {
        let v = self.plant.velocity();
        [v.x, v.y, v.z, 0.0, 0.0, 0.0]
    }

    fn force(&self) -> [f64; 6] {
        let f = self.plant.contact_force();
        [f.x, f.y, f.z, 0.0, 0.0, 0.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faac_control::plant::{inner_loop_coefficients, InnerLoop, InnerLoopParams};

    #[test]
    fn paper_plant_is_the_inner_loop_against_the_plane() {
        let start = [0.5, 0.0, 0.001, 0.0, 3.0, 0.0];
        let mut p = PaperPlant::new(start, 0.002, PlantParams::paper(), 0.0, 1.0e4);
        let mut reference = InnerLoop::new(
            inner_loop_coefficients(&InnerLoopParams::paper(), 0.002),
            Vector3::new(0.5, 0.0, 0.001),
            0,
        );
        assert_eq!(p.force(), [0.0; 6]);
        let target = [0.5, 0.0, -0.002, 0.0, 3.0, 0.0];
        for _ in 0..100 {
            p.step(&target, 0.002);
            let x = reference.step(Vector3::new(0.5, 0.0, -0.002));
            assert_eq!(p.pose()[2], x.z, "bit for bit the study's inner loop");
        }
        assert!((p.force()[2] - 20.0).abs() < 1e-9, "f_z = {}", p.force()[2]);
        assert_eq!(p.pose()[4], 3.0);
    }

    #[test]
    fn tracks_a_step_without_overshoot_and_touches_the_plane() {
        let mut p = TrackingContactPlant::new([0.0, 0.0, 0.1, 0.0, 0.0, 0.0], 20.0, 0.0, 1.0e4);
        let target = [0.01, 0.0, -0.002, 0.0, 0.0, 0.0];
        let mut max_x: f64 = 0.0;
        for _ in 0..500 {
            p.step(&target, 0.002);
            max_x = max_x.max(p.pose()[0]);
        }
        assert!((p.pose()[0] - 0.01).abs() < 1e-9, "x = {}", p.pose()[0]);
        assert!(max_x <= 0.01 + 1e-12, "overshoot to {max_x}");
        assert!((p.force()[2] - 20.0).abs() < 1e-6, "f_z = {}", p.force()[2]);
        let mut free = TrackingContactPlant::new([0.0, 0.0, 0.1, 0.0, 0.0, 0.0], 20.0, 0.0, 1.0e4);
        free.step(&[0.0, 0.0, 0.1, 0.0, 0.0, 0.0], 0.008);
        assert_eq!(free.force(), [0.0; 6]);
    }
}
