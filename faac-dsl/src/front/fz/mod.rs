//! The `.fz` front end: [`parse`] (pest grammar `faac.pest`) → [`ast`] with byte spans →
//! [`lower`] (every check, every diagnostic collected) → [`crate::ir::Program`]. [`units`] is the
//! unit algebra of values and universes.

pub mod ast;
pub mod lower;
pub mod parse;
pub mod units;
