//! Exporters to other fuzzy-logic tools' formats, and readers that parse those formats back.
//!
//! - [`fll`]: the fuzzylite language (FLL) of fuzzylite 6/7 and pyfuzzylite.
//! - [`fis`]: MATLAB Fuzzy Logic Toolbox `.fis` text files.
//! - [`read`]: small readers of both formats (only what our exporters write), used to check that
//!   an exported file describes the same maps as the IR.
//!
//! Both formats hold one fuzzy system per file, and each map of a program is one system with
//! two inputs and one output. `to_fll_map` / `to_fis_map` write one map (a file the tool can
//! load as is); `to_fll` / `to_fis` write every map, one after the other, each system starting at
//! its own `Engine:` (FLL) or `[System]` (FIS) line, to be split into one file per map before
//! loading (`faac export --map NAME` writes a single one).
//!
//! What the targets cannot express: a `.fis` file has no out-of-range policy (MATLAB's `evalfis`
//! handles out-of-range inputs itself), no number of centroid samples (an `evalfis` option,
//! default 101) and no value for "nothing fired" (MATLAB returns the midpoint of the output
//! range, which is our fallback when no `default` is declared). FLL has all three, but its only
//! centroid is the midpoint rule: see [`fll`].

pub mod fis;
pub mod fll;
pub mod read;

pub use fis::{to_fis, to_fis_map};
pub use fll::{to_fll, to_fll_map};

#[cfg(test)]
mod tests;
