//! The energy tank (paper §4.5, Eqs. 37 and 42–46, Algorithm 1).
//!
//! The tank's power flows are evaluated by the controller; this module holds the gates and the
//! saturating update. See `docs/runtime.md` for how the gates are resolved in discrete time.

/// Tank limits `[T_min, T_max]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TankLimits {
    /// Minimum usable energy T_min (J).
    pub min: f64,
    /// Capacity T_max (J).
    pub max: f64,
}

impl TankLimits {
    /// `clamp((T − T_min)/(T_max − T_min), 0, 1)`: η_T for an active update and σ of recovery.
    /// Paper Eqs. (37) and (49).
    #[inline]
    pub fn fill(&self, t: f64) -> f64 {
        ((t - self.min) / (self.max - self.min)).clamp(0.0, 1.0)
    }

    /// Admissibility factor η_T. Paper Eq. (37).
    #[inline]
    pub fn eta_t(&self, t: f64, p_m_candidate: f64) -> f64 {
        if p_m_candidate <= 0.0 {
            1.0
        } else {
            self.fill(t)
        }
    }

    /// Damping-energy storage gate α(T). Paper Eq. (44).
    #[inline]
    pub fn alpha(&self, t: f64) -> f64 {
        if t < self.min {
            1.0
        } else if t > self.max {
            0.0
        } else {
            0.5 * (1.0 + (std::f64::consts::PI * (t - self.min) / (self.max - self.min)).cos())
        }
    }

    /// Tank-side gate β_i(T, P_i). Paper Eq. (45).
    #[inline]
    pub fn beta(&self, t: f64, p: f64) -> f64 {
        if (t < self.min && p > 0.0) || (t > self.max && p < 0.0) {
            0.0
        } else {
            1.0
        }
    }

    /// Controller-side gate β'_i(T, P_i). Paper Eq. (46).
    #[inline]
    pub fn beta_prime(&self, t: f64, p: f64) -> f64 {
        if t <= self.min && p < 0.0 {
            1.0
        } else {
            self.beta(t, p)
        }
    }

    /// `T(t + T_s) = sat_[T_min, T_max](T(t) + T_s·Ṫ)`, with `energy = T_s·Ṫ`. Algorithm 1, line 19.
    #[inline]
    pub fn update(&self, t: f64, energy: f64) -> f64 {
        (t + energy).clamp(self.min, self.max)
    }
}

/// Tank energy rate `Ṫ = α P_d − β_r P_r − β_f P_f − β_m P_m` for given gates. Paper Eq. (43), Algorithm 1 lines 6–18.
#[inline]
pub fn tank_rate(alpha: f64, p_d: f64, gates: [f64; 3], powers: [f64; 3]) -> f64 {
    alpha * p_d - gates[0] * powers[0] - gates[1] * powers[1] - gates[2] * powers[2]
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: TankLimits = TankLimits { min: 0.2, max: 10.0 };

    #[test]
    fn alpha_is_one_below_half_in_the_middle_zero_above() {
        assert_eq!(L.alpha(0.1), 1.0);
        assert!((L.alpha(0.2) - 1.0).abs() < 1e-15);
        assert!((L.alpha(5.1) - 0.5).abs() < 1e-15);
        assert!(L.alpha(10.0).abs() < 1e-15);
        assert_eq!(L.alpha(10.5), 0.0);
    }

    #[test]
    fn gates_follow_eqs_45_46() {
        assert_eq!(L.beta(0.1, 1.0), 0.0);
        assert_eq!(L.beta(0.1, -1.0), 1.0);
        assert_eq!(L.beta(10.1, -1.0), 0.0);
        assert_eq!(L.beta(10.1, 1.0), 1.0);
        assert_eq!(L.beta(5.0, 1.0), 1.0);
        assert_eq!(L.beta_prime(0.2, -1.0), 1.0);
        assert_eq!(L.beta_prime(0.1, 1.0), 0.0);
        assert_eq!(L.beta_prime(10.1, -1.0), 0.0);
    }

    #[test]
    fn eta_and_update() {
        assert_eq!(L.eta_t(0.1, -3.0), 1.0);
        assert_eq!(L.eta_t(0.1, 3.0), 0.0);
        assert!((L.eta_t(5.1, 3.0) - 0.5).abs() < 1e-15);
        assert_eq!(L.update(9.9, 1.0), 10.0);
        assert_eq!(L.update(0.3, -1.0), 0.2);
        assert!((L.update(1.0, 0.5) - 1.5).abs() < 1e-15);
        assert!((tank_rate(0.5, 4.0, [1.0, 0.0, 1.0], [1.0, 5.0, -2.0]) - 3.0).abs() < 1e-15);
    }
}
