//! The one set of value checks the three readers share (FLL, FIS, `.fz`): rule weights, the
//! parameters of activation methods, resolutions, weighted defuzzifiers against their terms and
//! the system as a whole. Each check says what is wrong as data ([`Refusal`]); the reader puts
//! it at the text it read, so every refused value is one diagnostic with the file, line, column,
//! the text and a hint, whichever format it came in. docs/hardening.md lists the reproducers.

use std::ops::Range;

use crate::diag::Diagnostic;
use crate::ir::limits::{Size, MAX_RULE_PROPOSITIONS, MAX_SAMPLES};
use crate::ir::{Defuzzifier, Output, System, WeightedMode};

use super::shapes::{is_monotonic, is_takagi_sugeno};

/// Why a value was refused: the diagnostic's code, message, label (under the text) and hint.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Refusal {
    /// The stable diagnostic code (`invalid-weight`, …).
    pub code: &'static str,
    /// The message, naming the value as written.
    pub message: String,
    /// The label under the offending text.
    pub label: &'static str,
    /// What to write instead.
    pub hint: String,
}

impl Refusal {
    /// The diagnostic: this refusal at `span` (the value as written).
    pub fn at(self, span: Range<usize>) -> Diagnostic {
        Diagnostic::error(self.code, self.message, span, self.label).with_hint(self.hint)
    }
}

fn refuse(code: &'static str, message: String, label: &'static str, hint: impl Into<String>) -> Refusal {
    Refusal { code, message, label, hint: hint.into() }
}

/// A rule weight, `text` as written: a number in [0, 1] (NaN, ±∞, negative weights and
/// weights above 1 are refused: fuzzylite multiplies the activation degree by the weight, so
/// any of them makes a degree outside [0, 1] or NaN, which no defuzzifier is defined for).
pub fn weight(v: f64, text: &str) -> Result<f64, Refusal> {
    if (0.0..=1.0).contains(&v) {
        return Ok(v);
    }
    Err(refuse(
        "invalid-weight",
        format!("rule weight `{text}` is not in [0, 1]"),
        "needs 0 <= weight <= 1",
        "a weight scales the rule's activation degree: write a number from 0 to 1, e.g. 0.5",
    ))
}

/// The size of one rule's antecedent: at most [`MAX_RULE_PROPOSITIONS`] propositions, checked
/// while the rule is read, before its tree is built deeper (a longer chain would overflow the
/// stack of whatever walks it).
pub fn rule_propositions(n: usize) -> Result<(), Refusal> {
    if n <= MAX_RULE_PROPOSITIONS {
        return Ok(());
    }
    Err(refuse(
        "rule-too-long",
        format!("this rule has more than {MAX_RULE_PROPOSITIONS} propositions"),
        "too many propositions",
        format!(
            "split the rule into several rules (a rule's antecedent holds at most \
             {MAX_RULE_PROPOSITIONS} propositions: docs/language.md, \"Limits\")"
        ),
    ))
}

/// A count of a system's variables, terms or rules (`ir/limits.rs`, [`Size`]): `n` is the count
/// with the item about to be added, checked before it is allocated; more than the limit is
/// refused (once: the reader stops reading there).
pub fn size(what: Size, n: usize) -> Result<(), Refusal> {
    if n <= what.limit() {
        return Ok(());
    }
    let code = match what {
        Size::Variables => "too-many-variables",
        Size::TermsPerVariable | Size::Terms | Size::ScaleTerms => "too-many-terms",
        Size::Rules => "too-many-rules",
        Size::Maps => "too-many-maps",
    };
    let limit = what.limit();
    Err(refuse(
        code,
        format!("more than {limit} {}", what.what()),
        "one too many",
        format!(
            "an FLL or FIS system, or a `.fz` file, holds at most {limit} {} (docs/language.md, \
             \"Limits\"): split it into several",
            what.what()
        ),
    ))
}

/// A resolution (the samples of an integral defuzzifier): a whole number in [`min`, `MAX_SAMPLES`]
/// (`ir/limits.rs`), checked before anything is allocated or sampled.
pub fn resolution(v: f64, text: &str, min: u32) -> Result<u32, Refusal> {
    if v.is_finite() && v.fract() == 0.0 && v >= f64::from(min) && v <= f64::from(MAX_SAMPLES) {
        return Ok(v as u32);
    }
    let why = if v.is_finite() && v.fract() == 0.0 && v > f64::from(MAX_SAMPLES) {
        format!("resolution `{text}` is above the limit of {MAX_SAMPLES} samples")
    } else {
        format!("`{text}` is not a resolution")
    };
    Err(refuse(
        "invalid-resolution",
        why,
        "expected a whole number of samples",
        format!(
            "the resolution is the number of samples of the output range, a whole number from {min} to \
             {MAX_SAMPLES} (docs/language.md, \"Limits\"), e.g. 1000"
        ),
    ))
}

/// The number of rules an activation method fires (`First n`, `Highest n`, …; `.fz` `first n`):
/// a whole number ≥ 1 that fits 32 bits. 0 is refused too, in every reader: a block that may
/// fire no rule computes its outputs' defaults whatever the inputs (fuzzylite accepts it), a
/// silent fault rather than a controller.
pub fn rule_count(v: f64, text: &str) -> Result<u32, Refusal> {
    if v.is_finite() && v.fract() == 0.0 && (1.0..=f64::from(u32::MAX)).contains(&v) {
        return Ok(v as u32);
    }
    let message = if v == 0.0 {
        format!("`{text}` rules: the block would never fire a rule")
    } else {
        format!("`{text}` is not a number of rules")
    };
    Err(refuse(
        "activation-parameters",
        message,
        "expected a whole number >= 1",
        "the number of rules the method fires, at least 1, e.g. `First 1` (`.fz`: `activation first 1`)",
    ))
}

/// The threshold of an activation method (`First n t`, `Threshold > t`): a finite number (a
/// NaN or infinite threshold fires no rule or every rule, whatever the inputs).
pub fn threshold(v: f64, text: &str) -> Result<f64, Refusal> {
    if v.is_finite() {
        return Ok(v);
    }
    Err(refuse(
        "activation-parameters",
        format!("threshold `{text}` is not a finite number"),
        "expected a finite number",
        "a threshold compares activation degrees, which lie in [0, 1]: write e.g. `Threshold > 0.5`",
    ))
}

/// A weighted defuzzifier against the terms of its output: `takagi_sugeno` needs every term
/// Constant, Linear or Function, `tsukamoto` every term monotonic, `automatic` one or the other
/// (a weighted average of Triangle terms is no system fuzzylite or MATLAB defines: fuzzylite
/// computes μ(degree) of each term, MATLAB refuses the file). `None` when it fits, else why not.
pub fn weighted_terms(out: &Output) -> Option<&'static str> {
    let Some(Defuzzifier::Weighted { mode, .. }) = out.defuzzifier else { return None };
    let ts = out.terms.iter().all(|t| is_takagi_sugeno(&t.shape));
    let mono = out.terms.iter().all(|t| is_monotonic(&t.shape));
    match mode {
        WeightedMode::TakagiSugeno if !ts => {
            Some("`takagi_sugeno` needs every term `constant`, `linear` or `function`")
        }
        WeightedMode::Tsukamoto if !mono => Some("`tsukamoto` needs every term monotonic"),
        WeightedMode::Automatic if !(ts || mono) => {
            Some("its terms are neither all Takagi–Sugeno nor all monotonic")
        }
        _ => None,
    }
}

/// The refusal of a weighted defuzzifier on `out` whose terms do not fit it ([`weighted_terms`]).
pub fn weighted_refusal(out: &Output, why: &str) -> Refusal {
    refuse(
        "weighted-term-kind",
        format!("a weighted defuzzifier cannot defuzzify `{}`: {why}", out.name),
        "weighted defuzzifier",
        "weighted defuzzifiers need all terms constant/linear/function (Takagi–Sugeno) or all monotonic \
         (Tsukamoto: Ramp, Sigmoid, SShape, ZShape, Concave); use an integral defuzzifier such as Centroid otherwise",
    )
}

/// A variable's range `[lo, hi]`: neither end NaN, `lo ≤ hi` (an empty range `lo == hi` is
/// allowed here; an integral defuzzifier refuses it later). `spelling` is how the format writes a
/// range, for the hint (`range: <min> <max>`, `Range=[min max]`).
pub fn range(lo: f64, hi: f64, spelling: &str) -> Result<(), Refusal> {
    if !(lo.is_nan() || hi.is_nan() || lo > hi) {
        return Ok(());
    }
    Err(refuse(
        "range-order",
        format!(
            "the range's minimum {} is not below its maximum {}",
            crate::ir::names::number(lo),
            crate::ir::names::number(hi)
        ),
        "min > max",
        format!("write the smaller end first: `{spelling}`"),
    ))
}

/// A variable declared again under a name already taken (`at`; `first` is the first
/// declaration): inputs and outputs share one namespace in every format. `written` are the two
/// names as written, the first declaration's first: when the reader's sanitising made them one
/// (FLL and FIS keep letters, digits, `_` and `.`), the message names both.
pub fn duplicate_variable(
    name: &str,
    written: [&str; 2],
    at: Range<usize>,
    first: Range<usize>,
) -> Diagnostic {
    let message = if written.iter().all(|w| *w == name) {
        format!("a variable named `{name}` is already declared")
    } else {
        format!(
            "variables `{}` and `{}` are both named `{name}` once sanitised (letters, digits, `_` and `.` are kept)",
            written[0], written[1]
        )
    };
    refuse(
        "duplicate-variable",
        message,
        "declared again here",
        "inputs and outputs share one namespace: rename one of them",
    )
    .at(at)
    .with_secondary(first, "first declared here")
}

/// The system as a whole: it must have an output (a system without one computes nothing, and
/// evaluating it would echo its inputs).
pub fn system(sys: &System) -> Result<(), Refusal> {
    if !sys.outputs.is_empty() {
        return Ok(());
    }
    let what = if sys.inputs.is_empty() { "no variables" } else { "no output variable" };
    Err(refuse(
        "no-output",
        format!("the system `{}` has {what}: it computes nothing", sys.name),
        "no output",
        "declare at least one output variable (FLL `OutputVariable:`, FIS `[Output1]`, `.fz` `map … -> OUT`)",
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_outside_0_1_and_non_finite_are_refused() {
        for v in [0.0, 0.25, 1.0] {
            assert_eq!(weight(v, "w"), Ok(v));
        }
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.5, -1e-300, 1.0 + f64::EPSILON, 2.0] {
            assert_eq!(weight(v, "w").unwrap_err().code, "invalid-weight", "{v}");
        }
    }

    #[test]
    fn resolutions_are_whole_and_bounded() {
        assert_eq!(resolution(1.0, "1", 1), Ok(1));
        assert_eq!(resolution(f64::from(MAX_SAMPLES), "m", 1), Ok(MAX_SAMPLES));
        assert!(resolution(1.0, "1", 2).is_err());
        for v in [0.0, 1.5, -3.0, f64::NAN, f64::INFINITY, f64::from(MAX_SAMPLES) + 1.0, 2e9] {
            assert_eq!(resolution(v, "r", 1).unwrap_err().code, "invalid-resolution", "{v}");
        }
        assert!(resolution(2e9, "2000000000", 1).unwrap_err().message.contains("above the limit of 1000000"));
    }

    #[test]
    fn activation_parameters_are_checked() {
        assert_eq!(rule_count(1.0, "1"), Ok(1));
        assert_eq!(rule_count(3.0, "3"), Ok(3));
        assert!(rule_count(0.0, "0").unwrap_err().message.contains("never fire"));
        for v in [0.0, -1.0, 1.5, f64::NAN, f64::INFINITY, 5e9] {
            assert!(rule_count(v, "n").is_err(), "{v}");
        }
        assert_eq!(threshold(-0.5, "t"), Ok(-0.5));
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(threshold(v, "t").is_err(), "{v}");
        }
    }
}
