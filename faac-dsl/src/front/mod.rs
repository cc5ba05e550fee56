//! The front ends: text to the IR, with positioned diagnostics. [`fz`] reads `.fz` files (pest
//! grammar → syntax tree → lowering with every check), [`fll`] fuzzylite's FLL, [`fis`]
//! MATLAB's FIS; [`formula`] parses fuzzylite's `Function` formulas for all three.

pub mod fis;
pub mod fll;
pub mod formula;
pub mod fz;

use crate::ir::limits::MAX_SAMPLES;
use crate::ir::Sampling;

/// Why a sampling override (`--defuzz`, `include_fz!(…, defuzz = "…")`) was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SamplingParseError {
    /// Not one of the accepted forms.
    #[error("unknown defuzzifier `{0}`; expected `exact`, `samples:N` (N >= 2) or `midpoint:N` (N >= 1)")]
    Unknown(String),
    /// The sample count is missing, not a number or too small.
    #[error("bad sample count in `{0}`; expected `samples:N` with N >= 2 or `midpoint:N` with N >= 1")]
    BadCount(String),
    /// The sample count is above [`MAX_SAMPLES`].
    #[error("sample count in `{0}` is above the limit of 1000000 samples that files have too")]
    TooMany(String),
}

/// Parses a sampling override: `exact`, `samples:N` (MATLAB's N points, N ≥ 2) or `midpoint:N`
/// (fuzzylite's N midpoints, N ≥ 1), N at most [`MAX_SAMPLES`].
pub fn parse_sampling(text: &str) -> Result<Sampling, SamplingParseError> {
    let text = text.trim();
    if text == "exact" {
        return Ok(Sampling::Exact);
    }
    let (kind, count) = text.split_once(':').ok_or_else(|| SamplingParseError::Unknown(text.to_string()))?;
    let count = count.trim();
    if !count.is_empty() && count.bytes().all(|b| b.is_ascii_digit()) && count.parse::<u64>().is_err() {
        return Err(SamplingParseError::TooMany(text.to_string()));
    }
    let n: u64 = count.parse().map_err(|_| SamplingParseError::BadCount(text.to_string()))?;
    if n > u64::from(MAX_SAMPLES) {
        return Err(SamplingParseError::TooMany(text.to_string()));
    }
    let n = n as u32;
    match kind.trim() {
        "samples" if n >= 2 => Ok(Sampling::Endpoints(n)),
        "midpoint" if n >= 1 => Ok(Sampling::Midpoint(n)),
        "samples" | "midpoint" => Err(SamplingParseError::BadCount(text.to_string())),
        _ => Err(SamplingParseError::Unknown(text.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampling_overrides_parse_and_refuse() {
        assert_eq!(parse_sampling("exact"), Ok(Sampling::Exact));
        assert_eq!(parse_sampling("samples:101"), Ok(Sampling::Endpoints(101)));
        assert_eq!(parse_sampling("midpoint:100"), Ok(Sampling::Midpoint(100)));
        assert!(matches!(parse_sampling("samples:1"), Err(SamplingParseError::BadCount(_))));
        assert!(matches!(parse_sampling("midpoint:x"), Err(SamplingParseError::BadCount(_))));
        assert!(matches!(parse_sampling("mean"), Err(SamplingParseError::Unknown(_))));
        assert_eq!(parse_sampling("samples:1000000"), Ok(Sampling::Endpoints(1_000_000)));
        assert!(matches!(parse_sampling("samples:1000000000"), Err(SamplingParseError::TooMany(_))));
        assert!(matches!(parse_sampling("samples:4000000000"), Err(SamplingParseError::TooMany(_))));
        assert!(matches!(
            parse_sampling("samples:99999999999999999999999"),
            Err(SamplingParseError::TooMany(_))
        ));
        assert!(matches!(parse_sampling("midpoint:1000001"), Err(SamplingParseError::TooMany(_))));
    }
}
