//! The Universal Robots arms FAAC knows: CB3 UR3, UR5, UR10 and e-Series UR3e, UR5e, UR10e,
//! UR16e, UR20, UR30, each with its published reach, rated payload, joint speed limits and
//! control rate ([`Model::spec`]). The values and their sources are tabled in docs/deploy.md
//! ("Robot models"); where only a secondary source was found the table says so.
//!
//! The run's config names its model; `faac run` and its dry run refuse a task whose teaching
//! points lie beyond the model's reach or whose tool payload exceeds its rating, and the
//! virtual robot serves any model (`faac virtual-robot --model`) with the model's software
//! generation and control rate.

use crate::rtde::codec::ControllerVersion;

/// The robot model: the arm and its controller generation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Model {
    /// CB3 UR3, controller 3.15, 125 Hz.
    Ur3,
    /// CB3 UR5, controller 3.15, 125 Hz.
    Ur5,
    /// CB3 UR10, controller 3.15, 125 Hz.
    Ur10,
    /// e-Series UR3e, controller 5.15, 500 Hz.
    Ur3e,
    /// e-Series UR5e, controller 5.15, 500 Hz.
    Ur5e,
    /// e-Series UR10e, controller 5.15, 500 Hz.
    Ur10e,
    /// e-Series UR16e, controller 5.15, 500 Hz.
    Ur16e,
    /// UR20 (e-Series controller, software 5.14 or later), 500 Hz.
    Ur20,
    /// UR30 (e-Series controller, software 5.15 or later), 500 Hz.
    Ur30,
}

/// What Universal Robots publishes about an arm (docs/deploy.md, "Robot models").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelSpec {
    /// Reach from the base, m.
    pub reach: f64,
    /// Rated payload, kg.
    pub payload: f64,
    /// Joint speed limits, base to wrist 3, deg/s.
    pub joint_speed_deg_s: [f64; 6],
    /// An e-Series controller (software 5.x, 500 Hz, `ft_raw_wrench`); otherwise a CB3
    /// (software 3.x, 125 Hz).
    pub e_series: bool,
}

impl Model {
    /// Every model, CB3 first.
    pub const ALL: [Self; 9] = [
        Self::Ur3,
        Self::Ur5,
        Self::Ur10,
        Self::Ur3e,
        Self::Ur5e,
        Self::Ur10e,
        Self::Ur16e,
        Self::Ur20,
        Self::Ur30,
    ];

    /// The published values of the model.
    pub fn spec(self) -> ModelSpec {
        const SLOW: [f64; 6] = [120.0, 120.0, 180.0, 180.0, 180.0, 180.0];
        const SMALL: [f64; 6] = [180.0, 180.0, 180.0, 360.0, 360.0, 360.0];
        const EVEN: [f64; 6] = [180.0; 6];
        const LARGE: [f64; 6] = [120.0, 120.0, 150.0, 210.0, 210.0, 210.0];
        let (reach, payload, joint_speed_deg_s) = match self {
            Self::Ur3 | Self::Ur3e => (0.5, 3.0, SMALL),
            Self::Ur5 | Self::Ur5e => (0.85, 5.0, EVEN),
            Self::Ur10 => (1.3, 10.0, SLOW),
            // 10 kg or 12.5 kg by the arm's label (docs/deploy.md): the lower rating.
            Self::Ur10e => (1.3, 10.0, SLOW),
            Self::Ur16e => (0.9, 16.0, SLOW),
            Self::Ur20 => (1.75, 20.0, LARGE),
            Self::Ur30 => (1.3, 30.0, LARGE),
        };
        let e_series = !matches!(self, Self::Ur3 | Self::Ur5 | Self::Ur10);
        ModelSpec { reach, payload, joint_speed_deg_s, e_series }
    }

    /// Controller version reported by 'v' and the dashboard.
    pub fn version(self) -> ControllerVersion {
        let (major, minor) = if self.spec().e_series { (5, 15) } else { (3, 15) };
        ControllerVersion { major, minor, bugfix: 0, build: 0 }
    }

    /// Controller rate in Hz: 500 on an e-Series, 125 on a CB3 (docs/rtde.md).
    pub fn rate(self) -> f64 {
        if self.spec().e_series {
            500.0
        } else {
            125.0
        }
    }

    /// The config and command-line name: `ur3` … `ur30`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ur3 => "ur3",
            Self::Ur5 => "ur5",
            Self::Ur10 => "ur10",
            Self::Ur3e => "ur3e",
            Self::Ur5e => "ur5e",
            Self::Ur10e => "ur10e",
            Self::Ur16e => "ur16e",
            Self::Ur20 => "ur20",
            Self::Ur30 => "ur30",
        }
    }

    /// Parses a [`Model::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Every name, comma-separated (for error messages and `--help`).
    pub fn names() -> String {
        Self::ALL.map(Self::name).join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_model_has_a_name_a_rate_and_bounded_values() {
        for m in Model::ALL {
            assert_eq!(Model::from_name(m.name()), Some(m));
            let s = m.spec();
            assert!((0.4..=2.0).contains(&s.reach) && (1.0..=35.0).contains(&s.payload), "{m:?}");
            assert!(s.joint_speed_deg_s.iter().all(|v| (90.0..=360.0).contains(v)), "{m:?}");
            assert_eq!(m.rate(), if s.e_series { 500.0 } else { 125.0 });
            assert_eq!(m.version().major, if s.e_series { 5 } else { 3 });
        }
        assert_eq!(Model::from_name("ur10e"), Some(Model::Ur10e));
        assert_eq!(Model::from_name("UR10e"), None);
        assert_eq!(Model::names(), "ur3, ur5, ur10, ur3e, ur5e, ur10e, ur16e, ur20, ur30");
    }
}
