//! `faac-dsl`: the compiler front end and the semantics of the `.fz` fuzzy-map language.
//!
//! What it is: `&str` in, a checked [`ir::Program`] (or every diagnostic at once) out; a
//! reference evaluator ([`eval`]) that is the executable specification of a map's output; and
//! back ends that turn the IR into Rust tokens (for `faac-macros`) or other tools' formats.
//!
//! What it is not: it does no I/O and knows nothing of `proc_macro`; the runtime controller
//! never links it.

pub mod codegen;
pub mod eval;
pub mod ir;
pub mod schema;
#[cfg(any(test, feature = "testing"))]
pub mod testing;
