//! A checked `.fz` program: its variables, its maps (one [`System`] each), its parameter blocks,
//! open choices and controller variants.
//!
//! Lowering (`crate::front::fz`) produces a [`Program`] only when every check passed, so every
//! consumer (the reference evaluator, the code generator, the writers, the runtime's tooling)
//! may rely on the invariants stated on each type without checking them again. All numbers are
//! in SI units; indices are positions in the owning vectors.
//!
//! Architecture Invariant: the IR holds no source spans and no `String` errors; it is plain data
//! that compares with `==` and prints deterministically (`Debug` is snapshot-tested).

use super::{System, Term};

/// Index of a variable in [`Program::variables`].
pub type VarId = usize;
/// Index of a map in [`Program::maps`].
pub type MapId = usize;

/// A whole checked program.
#[derive(Debug, Clone, PartialEq)]
pub struct Program {
    /// The linguistic scale, in declaration order (for the shipped rules: NB NS ZE PS PB);
    /// empty in a file without one.
    pub scale: Vec<String>,
    /// Every declared variable, in declaration order.
    pub variables: Vec<Variable>,
    /// Every map, in declaration order, as the system it computes (derived maps fully
    /// expanded). FAAC-form maps have [`crate::ir::Semantics::EXACT`] unless they declare
    /// otherwise, general maps [`crate::ir::Semantics::FUZZYLITE`].
    pub maps: Vec<System>,
    /// Parameter blocks as written, values converted to SI.
    pub param_blocks: Vec<ParamBlock>,
    /// The open choices (`NAME = VALUE choice [lo, hi]`) of every parameter block, in block
    /// order, then entry order.
    pub choices: Vec<Choice>,
    /// Variants, in declaration order, each fully resolved (inheritance flattened).
    pub variants: Vec<Variant>,
}

/// Whether a variable is read by maps or produced by them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// An input variable (antecedent).
    Input,
    /// An output variable (consequent).
    Output,
}

/// A declared linguistic variable, as the maps that use it copy it into their systems.
///
/// Invariants: `lo <= hi` (FAAC-form variables: `lo < hi`, both finite, and one triangle per
/// scale term).
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Name as written (`fe`, `d_lambda_m3`, ...).
    pub name: String,
    /// Input or output.
    pub role: Role,
    /// Lower end of the universe of discourse (SI).
    pub lo: f64,
    /// Upper end of the universe of discourse (SI).
    pub hi: f64,
    /// The unit as written in the source (`"N/s"`), for display only; `None` if dimensionless.
    pub unit: Option<String>,
    /// The terms, in declaration order (a FAAC-form variable's: one triangle per scale term).
    pub terms: Vec<Term>,
    /// True if the terms were declared with the `uniform` shorthand.
    pub uniform: bool,
}

/// A parameter block as written (`params table7 { ... }`), values in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamBlock {
    /// Block name.
    pub name: String,
    /// Entries in source order.
    pub entries: Vec<Param>,
}

/// One parameter entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Schema name (`lambda_m3`, `tau_base`, ...); see [`crate::ir::schema`].
    pub name: String,
    /// The value in SI.
    pub value: ParamValue,
}

/// A scalar or a closed range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamValue {
    /// A single number.
    Scalar(f64),
    /// A closed interval `[lo, hi]` with `lo <= hi`.
    Range(f64, f64),
}

/// An open choice: a parameter value the paper does not state, with its plausible range.
///
/// Invariants (checked by lowering): `lo < hi`, `value` within `[lo, hi]`, both ends pass the
/// parameter's own checks (its [`crate::ir::schema::Domain`]) and the cross checks of every variant
/// that reads the value from this block, each end set alone; `lo > 0` when `log`.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    /// The parameter block that declares it.
    pub block: String,
    /// Schema name (`lambda_d3_init`).
    pub name: String,
    /// The value in use, SI.
    pub value: f64,
    /// Plausible range, SI, lo < hi, value within.
    pub lo: f64,
    /// Upper end of the plausible range, SI.
    pub hi: f64,
    /// Log spacing (else linear) when the range is sampled.
    pub log: bool,
    /// The unit as written (`N*s/m`), for display; empty when none.
    pub unit: String,
    /// The SI factor of [`Choice::unit`] (`1e-3` for `mm`); 1 when the unit is empty or not one
    /// whole unit.
    pub unit_factor: f64,
    /// The reason: the text of the `// CHOICE` comment that precedes the parameter (its lines
    /// joined with spaces, without the `//` and the `CHOICE:` prefix); empty when none.
    pub reason: String,
    /// 1-based source line of the parameter.
    pub line: usize,
}

impl Choice {
    /// An SI value of this choice in the unit it was written in (`0.05` → `50` for `mm`); the
    /// SI value itself when the unit is empty or not one whole unit.
    pub fn in_written_unit(&self, si: f64) -> f64 {
        si / self.unit_factor
    }

    /// `n` points from `lo` to `hi`, both ends included and exact, geometrically spaced if `log`
    /// (`lo·(hi/lo)^(i/(n−1))`), else arithmetically; `n` below 2 is taken as 2 (the two ends).
    /// The declared value is not inserted.
    pub fn samples(&self, n: usize) -> Vec<f64> {
        let n = n.max(2);
        let last = (n - 1) as f64;
        (0..n)
            .map(|i| match i {
                0 => self.lo,
                _ if i == n - 1 => self.hi,
                _ if self.log => self.lo * (self.hi / self.lo).powf(i as f64 / last),
                _ => self.lo + (self.hi - self.lo) * (i as f64 / last),
            })
            .collect()
    }
}

/// The switchable mechanisms of a controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mechanisms {
    /// Energy tank and admissibility filter (Eqs. 35–46, Algorithm 1).
    pub tank: bool,
    /// Contact-transition parameter recovery (Algorithm 2, Eqs. 48–53).
    pub recovery: bool,
    /// Online stiffness adaptation of the AAC baseline.
    pub stiffness_adaptation: bool,
    /// ε (Eq. 16) from the measured tool position x instead of the commanded motion x_c.
    pub eps_measured: bool,
}

/// A fully resolved controller variant.
///
/// Invariants: every map slot names a map whose signature fits the slot (`mafm` and `dmrfm`
/// take `(fe, dfe)`-like inputs and produce mass / ratio increments, `rqsfm` takes
/// `(eps, std_pos_err)`-like inputs); `values` holds every schema parameter exactly once, in
/// schema order, ranges flattened to `<name>_min` / `<name>_max`; the cross-parameter checks of
/// [`crate::ir::schema`] hold.
#[derive(Debug, Clone, PartialEq)]
pub struct Variant {
    /// Name as written.
    pub name: String,
    /// The variant this one derives from, if any.
    pub parent: Option<String>,
    /// Active MAFM, if any.
    pub mafm: Option<MapId>,
    /// Active DMRFM, if any.
    pub dmrfm: Option<MapId>,
    /// Active RQ-SFM, if any.
    pub rqsfm: Option<MapId>,
    /// Active mechanisms.
    pub mechanisms: Mechanisms,
    /// Fixed values that replace adapted ones (`fixed lambda_m3 = 0.5 kg`), SI, in schema order
    /// of [`crate::ir::schema::FIXABLE`].
    pub fixed: Vec<(String, f64)>,
    /// Every parameter of the schema, flattened, SI, in schema order.
    pub values: Vec<(String, f64)>,
}

impl Variant {
    /// The resolved value of a flattened parameter name (`lambda_m3_max`, `tau_base`, ...).
    pub fn value(&self, name: &str) -> Option<f64> {
        self.values.iter().find(|(n, _)| n == name).map(|&(_, v)| v)
    }

    /// The fixed value of a parameter, if the variant fixes it.
    pub fn fixed(&self, name: &str) -> Option<f64> {
        self.fixed.iter().find(|(n, _)| n == name).map(|&(_, v)| v)
    }
}

impl Program {
    /// Looks a variable up by name.
    pub fn variable(&self, name: &str) -> Option<VarId> {
        self.variables.iter().position(|v| v.name == name)
    }

    /// The declared variable named `name`.
    pub fn variable_named(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// Looks a map up by name.
    pub fn map(&self, name: &str) -> Option<MapId> {
        self.maps.iter().position(|m| m.name == name)
    }

    /// The first open choice of the parameter `name` (schema name), in block order.
    pub fn choice(&self, name: &str) -> Option<&Choice> {
        self.choices.iter().find(|c| c.name == name)
    }

    /// Looks a variant up by name.
    pub fn variant(&self, name: &str) -> Option<&Variant> {
        self.variants.iter().find(|v| v.name == name)
    }

    /// A map's signature as written, `mafm(fe, dfe) -> d_lambda_m3` (several outputs in
    /// parentheses).
    pub fn signature(m: &System) -> String {
        let ins: Vec<&str> = m.inputs.iter().map(|v| v.name.as_str()).collect();
        let outs: Vec<&str> = m.outputs.iter().map(|v| v.name.as_str()).collect();
        let outs = if outs.len() == 1 { outs[0].to_string() } else { format!("({})", outs.join(", ")) };
        format!("{}({}) -> {outs}", m.name, ins.join(", "))
    }
}
