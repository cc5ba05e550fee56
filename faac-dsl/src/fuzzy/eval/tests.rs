//! Unit tests of the terms, norms, hedges and engine steps ([`units`]); pyfuzzylite fixtures
//! ([`fixtures`]); equivalence with the FAAC evaluator ([`equivalence`]).

mod equivalence;
mod fixtures;
mod units;
