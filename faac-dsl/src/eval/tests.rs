//! Unit tests of the terms, norms, hedges and engine steps ([`units`]); pyfuzzylite fixtures
//! ([`fixtures`]); the FAAC maps through the evaluator ([`faac_spec`]).

mod faac_spec;
mod fixtures;
mod units;
