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

/// Most bytes of one source file (`.fz`, FLL, FIS) any command reads: a longer file, or a device
/// that never ends (`faac eval /dev/zero`), is refused after reading that many bytes. The
/// largest engine of fuzzylite's or MATLAB's examples is a few hundred KiB.
pub const MAX_SOURCE_BYTES: u64 = 64 << 20;

/// The longest line of a table `faac eval` reads (`.fld`, CSV), in bytes (1 MiB): a longer line,
/// or input with no line end (`/dev/zero`), is refused once that many bytes are read. The number
/// of rows is not limited: rows are read, evaluated and written one at a time.
pub const MAX_TABLE_LINE_BYTES: usize = 1 << 20;

/// Most cells of one row (or the header) of a table `faac eval` reads.
pub const MAX_TABLE_COLUMNS: usize = 4096;

/// Most variables (inputs and outputs together) of one system (an FLL engine, a FIS, a `.fz`
/// map). fuzzylite's and MATLAB's examples have at most a few dozen.
pub const MAX_VARIABLES: usize = 1000;

/// Most terms of one variable. fuzzylite's and MATLAB's examples have at most a few dozen.
pub const MAX_TERMS_PER_VARIABLE: usize = 1000;

/// Most terms of one system, all its variables together.
pub const MAX_TERMS: usize = 10_000;

/// Most rules of one system, all its rule blocks together (a `.fz` rule table counts one rule
/// per cell that names a term). fuzzylite's and MATLAB's examples have at most a few hundred.
pub const MAX_RULES: usize = 100_000;

/// Most terms of the scale of a `.fz` file's FAAC form (`scale NB NS ZE PS PB`): each FAAC-form
/// map holds a table of n × n cells. The paper's maps have 5.
pub const MAX_SCALE_TERMS: usize = 100;

/// Most maps of one `.fz` file (each is a system; a derived map copies its base's table).
pub const MAX_MAPS: usize = 256;

/// The sizes of a system that each reader counts, with their limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Size {
    /// Variables of the system ([`MAX_VARIABLES`]).
    Variables,
    /// Terms of one variable ([`MAX_TERMS_PER_VARIABLE`]).
    TermsPerVariable,
    /// Terms of the system ([`MAX_TERMS`]).
    Terms,
    /// Rules of the system ([`MAX_RULES`]).
    Rules,
    /// Terms of a `.fz` scale ([`MAX_SCALE_TERMS`]).
    ScaleTerms,
    /// Maps of a `.fz` file ([`MAX_MAPS`]).
    Maps,
}

impl Size {
    /// The limit.
    pub const fn limit(self) -> usize {
        match self {
            Size::Variables => MAX_VARIABLES,
            Size::TermsPerVariable => MAX_TERMS_PER_VARIABLE,
            Size::Terms => MAX_TERMS,
            Size::Rules => MAX_RULES,
            Size::ScaleTerms => MAX_SCALE_TERMS,
            Size::Maps => MAX_MAPS,
        }
    }

    /// What is counted, in the plural: `variables`, `terms in one variable`, ….
    pub const fn what(self) -> &'static str {
        match self {
            Size::Variables => "variables",
            Size::TermsPerVariable => "terms in one variable",
            Size::Terms => "terms in all",
            Size::Rules => "rules",
            Size::ScaleTerms => "terms in the scale",
            Size::Maps => "maps",
        }
    }
}
