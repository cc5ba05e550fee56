//! The bottom stage of the study: what every experiment runs on. The plant and scenario values
//! and the scenarios built from them ([`scenarios`], [`mechanisms`], [`regime`]: the UR-like
//! plant and its scenarios), the options of a run
//! ([`options`]), the controllers of every declared variant ([`bench`]), what a run records
//! about itself ([`provenance`]), progress of long work ([`progress`]) and the splitting of
//! large experiments into shards ([`shard`]). Nothing here runs a simulation.

pub mod bench;
pub mod mechanisms;
pub mod options;
pub mod progress;
pub mod provenance;
pub mod regime;
pub mod scenarios;
pub mod shard;
