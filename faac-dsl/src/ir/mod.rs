//! The one intermediate representation: every map, FLL and FIS engine is a [`System`] with
//! declared [`Semantics`]; a `.fz` file is a [`Program`] (its variables, maps, parameter
//! blocks, open choices and controller variants).
//!
//! Stage 1 of the compiler (ARCHITECTURE.md, "faac-dsl's stages"): plain data, no behaviour
//! beyond lookups. The front ends (`crate::front`) produce it, the evaluator (`crate::eval`)
//! gives it meaning, the back ends (`crate::back`) write it out.

pub mod formula;
pub mod limits;
pub mod names;
mod program;
pub mod schema;
mod system;

pub use program::*;
pub use system::*;
