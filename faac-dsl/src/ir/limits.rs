//! The documented limits of every size a file or a flag can set, checked by every reader before
//! anything is allocated or looped over (docs/language.md, "Limits").

/// Most samples of an integral defuzzifier (`centroid samples N`, `midpoint N`, an FLL or FIS
/// resolution, `--defuzz samples:N`).
pub const MAX_SAMPLES: u32 = 1_000_000;
