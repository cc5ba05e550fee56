//! Passivity audit (paper §4.7, Eqs. 54–56), run alongside a simulation.
//!
//! Per step k the audit reads, independently of the controller's tank bookkeeping, the storage
//! `V = ½ẋ_cᵀM_dẋ_c` before and after the step (Eq. 54), the tank energy before and after, and the
//! port energy `ΔE_port = (x_c[k+1] − x_c[k])ᵀ F_ext[k]`, the energy delivered through the
//! port (F_ext, ẋ_c) over the step (the discrete ∫ẋ_cᵀF_ext dt for the midpoint velocity). The
//! discrete counterpart of Eq. (56) is `ΔV + ΔT ≤ ΔE_port`; it holds with the per-step tolerance
//! [`Audit::tolerance`] for rounding only (see `docs/runtime.md`).

/// Accumulated passivity audit.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Audit {
    /// Steps recorded.
    pub steps: usize,
    /// Σ ΔE_port (J).
    pub port_energy: f64,
    /// Σ ΔV (J).
    pub storage_change: f64,
    /// Σ ΔT (J).
    pub tank_change: f64,
    /// min over steps of `ΔE_port − ΔV − ΔT + tol` (J); negative means a violation.
    pub worst_step_margin: f64,
    /// min over steps of the raw `ΔE_port − ΔV − ΔT` (J), without tolerance.
    pub worst_step_raw: f64,
    /// min over k of the cumulative `Σ(ΔE_port − ΔV − ΔT) + Σ tol` (J).
    pub worst_cumulative_margin: f64,
    cumulative: f64,
    cumulative_tol: f64,
}

impl Audit {
    /// A fresh audit.
    pub fn new() -> Self {
        Audit {
            worst_step_margin: f64::INFINITY,
            worst_cumulative_margin: f64::INFINITY,
            ..Default::default()
        }
    }

    /// Rounding tolerance of one step: `1e-12 J + 1e-9·(|V| + |T| + |ΔE_port|)`. The balance is
    /// an identity in exact arithmetic; this allows for a few hundred ulps of the energies.
    pub fn tolerance(v: f64, t: f64, port: f64) -> f64 {
        1e-12 + 1e-9 * (v.abs() + t.abs() + port.abs())
    }

    /// Records one step.
    pub fn record(&mut self, v_before: f64, v_after: f64, t_before: f64, t_after: f64, port: f64) {
        let dv = v_after - v_before;
        let dt = t_after - t_before;
        let tol = Self::tolerance(v_before.max(v_after), t_before.max(t_after), port);
        let margin = port - dv - dt;
        self.steps += 1;
        self.port_energy += port;
        self.storage_change += dv;
        self.tank_change += dt;
        self.cumulative += margin;
        self.cumulative_tol += tol;
        self.worst_step_margin = self.worst_step_margin.min(margin + tol);
        self.worst_step_raw = self.worst_step_raw.min(margin);
        self.worst_cumulative_margin =
            self.worst_cumulative_margin.min(self.cumulative + self.cumulative_tol);
    }

    /// True when no step and no prefix violated the inequality.
    pub fn passive(&self) -> bool {
        self.worst_step_margin >= 0.0 && self.worst_cumulative_margin >= 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detects_a_violation_and_accepts_dissipation() {
        let mut a = Audit::new();
        a.record(0.0, 1.0, 5.0, 4.5, 1.0); // dissipated 0.5 J
        assert!(a.passive());
        assert!((a.worst_step_margin - 0.5).abs() < 1e-8);
        a.record(1.0, 1.5, 4.5, 4.5, 0.0); // 0.5 J from nowhere
        assert!(!a.passive());
        assert!((a.port_energy - 1.0).abs() < 1e-15);
    }
}
