//! The motion model of the virtual robot, behind [`VirtualPlant`].
//!
//! The placeholder [`TrackingContactPlant`] tracks the servo target per axis with a critically
//! damped second-order response and produces a contact force from a unilateral spring plane.
//! The study's plant model (reduced-order inner position loop + contact plane) plugs in later
//! through the same trait.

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

#[cfg(test)]
mod tests {
    use super::*;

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
