//! What a study run ran on, recorded in every output: the rules file (path and SHA-256 of its
//! text), the engine that evaluated its maps, and the variants it declares.

use serde::{Deserialize, Serialize};
use sha2::{Digest as _, Sha256};

use crate::engine::{Engine, Rules};

/// The rules, engine and variants of a study run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Provenance {
    /// The rules file as given (`rules/faac.fz` for the compiled-in rules).
    pub rules: String,
    /// SHA-256 of the rules file's text, lower-case hex.
    pub rules_sha256: String,
    /// `compiled` or `reference`.
    pub engine: String,
    /// Every variant the rules declare, in file order.
    pub variants: Vec<String>,
    /// The version of `faac` that ran the study.
    pub faac_version: String,
}

impl Provenance {
    /// The provenance of a run of `engine` on `rules`.
    pub fn new(rules: &Rules, engine: &Engine) -> Self {
        Provenance {
            rules: rules.name.clone(),
            rules_sha256: sha256_hex(&rules.text),
            engine: engine.name().to_string(),
            variants: rules.program.variants.iter().map(|v| v.name.clone()).collect(),
            faac_version: env!("CARGO_PKG_VERSION").to_string(),
        }
    }

    /// The three columns every CSV file of the study ends with: rules, its SHA-256, engine.
    pub const CSV_HEADER: [&'static str; 3] = ["rules", "rules_sha256", "engine"];

    /// This run's cells of [`Provenance::CSV_HEADER`].
    pub fn csv_cells(&self) -> [String; 3] {
        [self.rules.clone(), self.rules_sha256.clone(), self.engine.clone()]
    }
}

/// SHA-256 of `text`'s UTF-8 bytes, lower-case hex.
pub fn sha256_hex(text: &str) -> String {
    use std::fmt::Write as _;
    Sha256::digest(text.as_bytes()).iter().fold(String::with_capacity(64), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_of_known_texts() {
        // FIPS 180-2 test vectors.
        assert_eq!(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
        assert_eq!(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    }

    #[test]
    fn an_edit_changes_the_hash_and_the_variants() {
        let shipped = Rules::shipped().unwrap();
        let a = Provenance::new(&shipped, &Engine::Compiled);
        assert_eq!(a.rules, "rules/faac.fz");
        assert!(a.variants.iter().any(|v| v == "faac_cb3"), "{:?}", a.variants);
        let edited = format!("{}\nvariant mine : faac {{ tank off }}\n", shipped.text);
        let mine = Rules::compile("my.fz", &edited).unwrap();
        let b = Provenance::new(
            &mine,
            &Engine::Reference(std::sync::Arc::new(Rules::compile("my.fz", &edited).unwrap())),
        );
        assert_ne!(a.rules_sha256, b.rules_sha256);
        assert_eq!(b.engine, "reference");
        assert_eq!(b.variants.last().map(String::as_str), Some("mine"));
    }
}
