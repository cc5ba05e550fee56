//! The controller-parameter schema: which parameters a variant must define, their kind, their
//! physical dimension and their validity range.
//!
//! This is the one place that lists the parameters. Lowering checks parameter blocks against it
//! and flattens every variant into [`crate::ir::Variant::values`] in this order; the code
//! generator emits the values in this order; the runtime reads them by the flattened names.

/// A physical dimension as exponents of (kg, m, s), plus a flag for sample counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dim {
    /// Exponent of the kilogram.
    pub kg: i8,
    /// Exponent of the metre.
    pub m: i8,
    /// Exponent of the second.
    pub s: i8,
    /// True for counts of samples (`200 samples`), which are dimensionless but not plain numbers.
    pub samples: bool,
}

impl Dim {
    /// A plain number.
    pub const NONE: Dim = Dim::new(0, 0, 0);
    /// kg.
    pub const MASS: Dim = Dim::new(1, 0, 0);
    /// m.
    pub const LENGTH: Dim = Dim::new(0, 1, 0);
    /// s.
    pub const TIME: Dim = Dim::new(0, 0, 1);
    /// N = kg·m/s².
    pub const FORCE: Dim = Dim::new(1, 1, -2);
    /// N/s.
    pub const FORCE_RATE: Dim = Dim::new(1, 1, -3);
    /// N/m = kg/s².
    pub const STIFFNESS: Dim = Dim::new(1, 0, -2);
    /// N·s/m = kg/s.
    pub const DAMPING: Dim = Dim::new(1, 0, -1);
    /// J = kg·m²/s².
    pub const ENERGY: Dim = Dim::new(1, 2, -2);
    /// (N/m)/(N·s) = 1/(m·s): the AAC stiffness-adaptation gain.
    pub const STIFFNESS_GAIN: Dim = Dim::new(0, -1, -1);
    /// A count of samples.
    pub const SAMPLES: Dim = Dim { kg: 0, m: 0, s: 0, samples: true };

    /// A dimension from its exponents.
    pub const fn new(kg: i8, m: i8, s: i8) -> Dim {
        Dim { kg, m, s, samples: false }
    }
}

/// Scalar or range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `name = 2 N`.
    Scalar,
    /// `name = [2, 10] kg`, flattened to `name_min`, `name_max`.
    Range,
}

/// Which values a parameter may take, checked on every end of a range too.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Domain {
    /// Strictly positive.
    Positive,
    /// Zero or positive.
    NonNegative,
    /// A whole number ≥ 2 (window lengths).
    Count,
    /// A control period from 0.1 ms (10 kHz) to 1 s: what a robot loop runs at, and what keeps
    /// a simulation's sample count and memory bounded.
    Period,
}

/// One schema entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// Name in `.fz` files.
    pub name: &'static str,
    /// Scalar or range.
    pub kind: Kind,
    /// Physical dimension.
    pub dim: Dim,
    /// Validity domain.
    pub domain: Domain,
    /// Paper symbol and source, for diagnostics and documentation.
    pub paper: &'static str,
    /// The value of a variant that defines none (SI), for a parameter added after files were
    /// written without it and whose default leaves them as they were; `None`: required.
    pub default: Option<f64>,
}

const fn p(name: &'static str, kind: Kind, dim: Dim, domain: Domain, paper: &'static str) -> ParamSpec {
    ParamSpec { name, kind, dim, domain, paper, default: None }
}

use Domain::{Count, NonNegative, Period, Positive};
use Kind::{Range, Scalar};

/// Every parameter a variant must define, in flattening order.
pub const PARAMS: &[ParamSpec] = &[
    // Table 7.
    p("lambda_m3", Range, Dim::MASS, Positive, "λ_M,3 range, Table 7 (λ_b = upper end)"),
    p("r_md", Range, Dim::NONE, Positive, "r_MD range, Table 7"),
    p("lambda_s", Range, Dim::MASS, Positive, "λ_s range, Table 7"),
    p("f_contact", Scalar, Dim::FORCE, Positive, "F_contact, Table 7"),
    p("n_w", Scalar, Dim::SAMPLES, Count, "N_w, Table 7"),
    p("tank_min", Scalar, Dim::ENERGY, NonNegative, "T_min, Table 7"),
    p("tank_max", Scalar, Dim::ENERGY, Positive, "T_max, Table 7"),
    p("zeta_min", Scalar, Dim::NONE, Positive, "ζ_min, Table 7"),
    p("lambda_k_eps", Scalar, Dim::STIFFNESS, Positive, "λ_K,ε, Table 7"),
    p("tau_base", Scalar, Dim::TIME, Positive, "τ_base, Table 7"),
    p("tau_max", Scalar, Dim::TIME, Positive, "τ_max, Table 7"),
    p("gamma_d", Scalar, Dim::NONE, NonNegative, "γ_D, Table 7"),
    p("rho", Scalar, Dim::NONE, Positive, "ρ, Table 7"),
    // Operating point (the paper is silent; see rules/faac.fz).
    p("sample_time", Scalar, Dim::TIME, Period, "T_s, §4.2.1 and §5.1"),
    p("lambda_m3_init", Scalar, Dim::MASS, Positive, "λ_M,3(0) = λ_M,nom"),
    p("lambda_d3_init", Scalar, Dim::DAMPING, Positive, "λ_D,3(0) = λ_D,nom"),
    p("r_md_init", Scalar, Dim::NONE, Positive, "r_MD(0)"),
    p("lambda_s_init", Scalar, Dim::MASS, Positive, "λ_s(0)"),
    p("lambda_k3_nom", Scalar, Dim::STIFFNESS, NonNegative, "λ_K,nom"),
    p("lambda_m_trans", Scalar, Dim::MASS, Positive, "λ_M,1 = λ_M,2"),
    p("lambda_d_trans", Scalar, Dim::DAMPING, Positive, "λ_D,1 = λ_D,2"),
    p("lambda_k_trans", Scalar, Dim::STIFFNESS, NonNegative, "λ_K,1 = λ_K,2"),
    p("tank_init", Scalar, Dim::ENERGY, NonNegative, "T(0)"),
    // Optional, default 1: RQ-SFM reads κ_ε·ε, so Table 1's ε universe ±E covers |ε| ≤ E/κ_ε
    // (docs/runtime.md, "ε and its universe"); 1 is the paper's universe as written.
    ParamSpec {
        default: Some(1.0),
        ..p("eps_scale", Scalar, Dim::NONE, Positive, "κ_ε (ε scale before RQ-SFM)")
    },
    // The AAC baseline's stiffness law (docs/runtime.md, "Other choices the paper leaves open").
    p("aac_gain", Scalar, Dim::STIFFNESS_GAIN, Positive, "g_K"),
    p("aac_ref_offset", Scalar, Dim::LENGTH, Positive, "Δ_r"),
    p("aac_stiffness", Range, Dim::STIFFNESS, Positive, "[K_min, K_max]"),
    p("aac_stiffness_init", Scalar, Dim::STIFFNESS, Positive, "K(0)"),
];

/// Parameters a variant may fix (`fixed NAME = VALUE`), replacing the adapted value.
pub const FIXABLE: &[(&str, Dim)] = &[
    ("lambda_m3", Dim::MASS),
    ("lambda_d3", Dim::DAMPING),
    ("r_md", Dim::NONE),
    ("lambda_s", Dim::MASS),
    ("lambda_k3", Dim::STIFFNESS),
];

/// Looks a parameter up by its `.fz` name.
pub fn param(name: &str) -> Option<&'static ParamSpec> {
    PARAMS.iter().find(|p| p.name == name)
}

/// The flattened names of every parameter, in order (`lambda_m3_min`, `lambda_m3_max`, `r_md_min`, ...).
pub fn flattened_names() -> Vec<String> {
    PARAMS
        .iter()
        .flat_map(|p| match p.kind {
            Kind::Scalar => vec![p.name.to_string()],
            Kind::Range => vec![format!("{}_min", p.name), format!("{}_max", p.name)],
        })
        .collect()
}

/// The SI symbol of a dimension (`N`, `N/s`, `N*s/m`, ...; empty for a plain number), or its
/// base-unit form (`kg^2*m^-1`) when it has no common name.
pub fn si_symbol(d: Dim) -> String {
    let named: &[(Dim, &str)] = &[
        (Dim::NONE, ""),
        (Dim::SAMPLES, "samples"),
        (Dim::MASS, "kg"),
        (Dim::LENGTH, "m"),
        (Dim::TIME, "s"),
        (Dim::FORCE, "N"),
        (Dim::FORCE_RATE, "N/s"),
        (Dim::STIFFNESS, "N/m"),
        (Dim::DAMPING, "N*s/m"),
        (Dim::ENERGY, "J"),
        (Dim::STIFFNESS_GAIN, "1/(m*s)"),
        (Dim::new(0, 0, -1), "1/s"),
    ];
    if let Some((_, n)) = named.iter().find(|(x, _)| *x == d) {
        return (*n).to_string();
    }
    let mut parts = Vec::new();
    for (name, e) in [("kg", d.kg), ("m", d.m), ("s", d.s)] {
        match e {
            0 => {}
            1 => parts.push(name.to_string()),
            _ => parts.push(format!("{name}^{e}")),
        }
    }
    if d.samples {
        parts.push("samples".into());
    }
    parts.join("*")
}
