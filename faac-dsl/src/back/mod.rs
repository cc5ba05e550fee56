//! The back ends: the IR out. [`rust`] generates the Rust of a program or a system (selecting a
//! kernel per map); [`fz`], [`fll`] and [`fis`] write `.fz`, fuzzylite's FLL and MATLAB's FIS;
//! [`pretty`] dumps a program readably.

pub mod fis;
pub mod fll;
pub mod fz;
pub mod pretty;
pub mod rust;
