//! The controllers a study run compares: every variant the rules in use declare, built once on
//! one [`Setup`], and the lists of controllers each experiment draws or ranks.

use std::sync::Arc;

use faac_control::config::ControllerConfig;
use faac_control::variants::VariantError;
use faac_dsl::ir::Program;

use crate::engine::Engine;
use crate::study::setup::options::{Options, StudyError};
use crate::study::setup::provenance::Provenance;
use crate::study::setup::scenarios::Setup;

/// Controllers of Figs. 4–6 (rows): AAC as `aac1`, FAAC-M, FAAC.
pub const FIG_CONTROLLERS: &[&str] = &["aac1", "faac_m", "faac"];

/// Controllers of Table 9 / Fig. 8.
pub const POLISH_CONTROLLERS: &[&str] = &["aac1", "aac2", "faac_m", "faac"];

/// The controllers the claims compare: AAC 1, AAC 2, FAAC-M and FAAC (Table 9, Figs. 4–6).
pub const CLAIM_CONTROLLERS: [&str; 4] = ["aac1", "aac2", "faac_m", "faac"];

/// What every experiment runs on: the setup, the rules in use and each of their variants'
/// controllers, built once.
pub struct Bench {
    /// The plant and scenario parameters.
    pub setup: Setup,
    /// The rules in use (map universes for the map surfaces, variants for the report).
    pub program: Arc<Program>,
    /// The rules file, engine and variants, as every output records them.
    pub provenance: Provenance,
    /// The variants that run: every variant of the rules in file order (a sensitivity point
    /// runs fewer).
    variants: Vec<String>,
    /// Controllers by variant name, in `variants` order.
    configs: Vec<(String, ControllerConfig)>,
}

impl Bench {
    /// Builds the controller of every variant the rules in use declare; refuses a selected
    /// controller they do not declare.
    pub fn new(opts: &Options) -> Result<Self, StudyError> {
        let setup = Setup::new(opts.quick);
        let rules = opts.engine.rules()?;
        let provenance = Provenance::new(&rules, &opts.engine);
        if let Some(c) = opts.controllers.iter().find(|c| !provenance.variants.contains(c)) {
            return Err(StudyError::Options(format!(
                "unknown controller `{c}`: {} declares {}",
                rules.name,
                provenance.variants.join(", ")
            )));
        }
        let configs: Vec<(String, ControllerConfig)> = provenance
            .variants
            .iter()
            .map(|n| Ok((n.clone(), opts.engine.config(n)?)))
            .collect::<Result<_, VariantError>>()?;
        if configs.is_empty() {
            return Err(StudyError::Options(format!("{} declares no variant", rules.name)));
        }
        let variants = provenance.variants.clone();
        Ok(Bench { setup, program: Arc::clone(&rules.program), provenance, variants, configs })
    }

    /// A bench for one point of a sensitivity study: the controllers `names` built with the
    /// schema values `overrides` replaced, on `setup`.
    pub fn for_point(
        &self,
        engine: &Engine,
        overrides: &[(String, f64)],
        setup: Setup,
        names: &[&str],
    ) -> Result<Self, VariantError> {
        let configs: Vec<(String, ControllerConfig)> = names
            .iter()
            .map(|n| Ok(((*n).to_string(), engine.config_with(n, overrides)?)))
            .collect::<Result<_, VariantError>>()?;
        Ok(Bench {
            setup,
            program: Arc::clone(&self.program),
            provenance: self.provenance.clone(),
            variants: names.iter().map(|n| (*n).to_string()).collect(),
            configs,
        })
    }

    /// A bench on `setup` with the controllers `names` as built (names not built are left out).
    pub fn with_setup(&self, setup: Setup, names: &[&str]) -> Self {
        let configs: Vec<(String, ControllerConfig)> =
            self.configs.iter().filter(|(n, _)| names.contains(&n.as_str())).cloned().collect();
        Bench {
            setup,
            program: Arc::clone(&self.program),
            provenance: self.provenance.clone(),
            variants: configs.iter().map(|(n, _)| n.clone()).collect(),
            configs,
        }
    }

    /// Fixes the contact-axis damping λ_D,3 of variant `name` at `d` (N·s/m), if it runs: for a
    /// fairness arm that replaces a damping the rules fix (AAC's stated D).
    pub fn set_fixed_damping(&mut self, name: &str, d: f64) {
        if let Some((_, c)) = self.configs.iter_mut().find(|(n, _)| n == name) {
            c.fixed.lambda_d3 = Some(d);
        }
    }

    /// The claim controllers ([`CLAIM_CONTROLLERS`]) these rules declare, in claim order.
    pub fn claim_controllers(&self) -> Vec<&'static str> {
        CLAIM_CONTROLLERS.iter().copied().filter(|n| self.variants.iter().any(|v| v == n)).collect()
    }

    /// The controller of variant `name` (the first controller for a name not declared).
    pub fn config(&self, name: &str) -> &ControllerConfig {
        self.configs.iter().find(|(m, _)| m == name).map_or(&self.configs[0].1, |(_, c)| c)
    }

    /// The variants that run, in file order.
    pub fn variants(&self) -> &[String] {
        &self.variants
    }

    /// Sample time of variant `name` (s): each variant runs at its own rate.
    pub fn ts(&self, name: &str) -> f64 {
        self.config(name).params.sample_time
    }

    /// Contact threshold F_contact of variant `name` (N).
    pub fn f_contact(&self, name: &str) -> f64 {
        self.config(name).params.f_contact
    }

    /// The polishing pass's controllers: the paper's four of Table 9 that the rules declare,
    /// then every other variant.
    pub fn polish_controllers(&self) -> Vec<String> {
        let mut names: Vec<String> = POLISH_CONTROLLERS
            .iter()
            .filter(|n| self.variants().iter().any(|v| v == *n))
            .map(|s| (*s).to_string())
            .collect();
        names.extend(self.variants().iter().filter(|v| !POLISH_CONTROLLERS.contains(&v.as_str())).cloned());
        names
    }
}

/// The bench of the `--quick` study on the compiled maps, Case A only, the Figs. 4–6 controllers
/// and no sensitivity: what the mechanisms and regime tests run on.
#[cfg(test)]
pub(crate) fn quick_test_bench() -> Bench {
    let opts = Options {
        out: std::env::temp_dir(),
        cases: vec![faac_control::plant::SensingCase::Ideal],
        controllers: FIG_CONTROLLERS.iter().map(|s| (*s).to_string()).collect(),
        quick: true,
        engine: Engine::Compiled,
        progress: false,
        sensitivity: crate::study::setup::options::SensitivityRun::Off,
    };
    Bench::new(&opts).expect("the bench builds")
}
