//! The documented limits of every size a file or a flag can set, checked by every reader before
//! anything is allocated or looped over (docs/language.md, "Limits").

/// Most samples of an integral defuzzifier (`centroid samples N`, `midpoint N`, an FLL or FIS
/// resolution, `--defuzz samples:N`).
pub const MAX_SAMPLES: u32 = 1_000_000;

/// Most propositions in one rule's antecedent (`a is x and b is y …`), FLL, FIS and `.fz` alike:
/// the IR holds an antecedent as a binary tree, a chain of N propositions is N levels deep, and
/// every walk of it (the evaluator, the writers, the generator) recurses once per level. A
/// rule of fuzzylite's or MATLAB's examples has at most a few dozen.
pub const MAX_RULE_PROPOSITIONS: usize = 1000;
