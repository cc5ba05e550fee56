//! Unit tests of the terms, norms, hedges and engine steps ([`units`]); pyfuzzylite fixtures
//! ([`fixtures`]); the FAAC maps through the evaluator ([`faac_spec`]); one engine reused row
//! after row against fresh ones ([`reuse`]).

mod faac_spec;
mod fixtures;
mod reuse;
mod units;
