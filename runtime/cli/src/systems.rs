//! Reading fuzzy systems from any of the formats we take: our `.fz`, fuzzylite's FLL and
//! MATLAB's FIS, for every subcommand that takes a system (`check`, `surface`, `emit`,
//! `export`, `eval`, `import`, `plot`).
//!
//! The format comes from the file's extension (`.fz`, `.fll`, `.fis`, any case) unless the
//! caller names it. Every file is decoded by [`faac_dsl::decode`], so a file that is not UTF-8 is
//! an `invalid-utf8` diagnostic in every format; every problem in the file is a positioned
//! diagnostic, rendered with the file's name, line and column by [`Loaded::report`].

use std::path::Path;

use faac_dsl::diag::Diagnostic;
use faac_dsl::ir::System;

/// A file format we read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Our language.
    Fz,
    /// fuzzylite's FLL (fuzzylite 6/7, pyfuzzylite 8).
    Fll,
    /// MATLAB Fuzzy Logic Toolbox `.fis` text.
    Fis,
}

impl Format {
    /// The format named by `path`'s extension.
    pub fn of(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "fz" => Some(Format::Fz),
            "fll" => Some(Format::Fll),
            "fis" => Some(Format::Fis),
            _ => None,
        }
    }
}

/// A file read: its systems (none if it has errors) and every diagnostic.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The name diagnostics carry (the path as given).
    pub name: String,
    /// The text the diagnostics point into (a lossy copy if the file is not UTF-8).
    pub text: String,
    /// The format it was read as.
    pub format: Format,
    /// The systems it holds: every map of a `.fz` file, the one engine of an FLL or FIS file.
    /// Empty if any diagnostic is an error.
    pub systems: Vec<System>,
    /// Every error and warning.
    pub diagnostics: Vec<Diagnostic>,
}

impl Loaded {
    /// True if the file has an error.
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }

    /// The errors rendered (and a count of the warnings), as every subcommand but `check`
    /// reports a file: [`crate::rules::errors_report`].
    pub fn report(&self) -> String {
        crate::rules::errors_report(&self.name, &self.text, &self.diagnostics)
    }

    /// The system named `name`, or the only one when `name` is `None`; the error lists the
    /// systems the file holds.
    pub fn system(&self, name: Option<&str>) -> Result<&System, String> {
        let names = || self.systems.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ");
        match name {
            Some(n) => self
                .systems
                .iter()
                .find(|s| s.name == n)
                .ok_or_else(|| format!("no map `{n}` in `{}`; its maps are: {}", self.name, names())),
            None if self.systems.len() == 1 => Ok(&self.systems[0]),
            None => Err(format!(
                "`{}` holds {} maps ({}); choose one with --map NAME",
                self.name,
                self.systems.len(),
                names()
            )),
        }
    }
}

/// Why a file could not be read at all.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The format is neither given nor implied by the extension.
    #[error("cannot tell the format of `{0}` from its extension; name it with --from fz|fll|fis")]
    UnknownFormat(String),
    /// The file cannot be read.
    #[error("cannot read `{path}`")]
    Io {
        /// The path.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

/// The largest source file read (`.fz`, FLL, FIS; 64 MiB, `faac_dsl::ir::limits::MAX_SOURCE_BYTES`):
/// a longer one, or a device that never ends, is refused after that many bytes.
pub const MAX_FILE_BYTES: u64 = faac_dsl::ir::limits::MAX_SOURCE_BYTES;

/// Reads `path` in `format` (or the format of its extension).
pub fn load(path: &Path, format: Option<Format>) -> Result<Loaded, LoadError> {
    let name = path.display().to_string();
    let format = format.or_else(|| Format::of(path)).ok_or_else(|| LoadError::UnknownFormat(name.clone()))?;
    let bytes = read_bounded(path).map_err(|source| LoadError::Io { path: name.clone(), source })?;
    Ok(read_bytes(name, &bytes, format))
}

/// The bytes of the source file `path`: the one bounded read of every `.fz`, FLL and FIS file
/// (`faac check`, `eval`, `import`, `emit`, `--rules`, …). A file longer than [`MAX_FILE_BYTES`],
/// or a device that never ends (`/dev/zero`), is an error once that many bytes are read; the
/// error does not name the path (the caller does, once).
pub fn read_bounded(path: &Path) -> std::io::Result<Vec<u8>> {
    use std::io::Read as _;
    let mut bytes = Vec::new();
    std::fs::File::open(path)?.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        let why = format!(
            "longer than {MAX_FILE_BYTES} bytes (64 MiB), the limit of a source file: not a fuzzy system"
        );
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidData, why));
    }
    Ok(bytes)
}

/// Reads a file's bytes in `format`; `name` is what its diagnostics carry.
pub fn read_bytes(name: String, bytes: &[u8], format: Format) -> Loaded {
    let loaded = |text: String, systems: Vec<System>, diagnostics: Vec<Diagnostic>| Loaded {
        name: name.clone(),
        text,
        format,
        systems,
        diagnostics,
    };
    if format == Format::Fz {
        let (text, compiled) = faac_dsl::compile_bytes(&name, bytes);
        let systems = compiled.program.map(|p| p.maps).unwrap_or_default();
        return loaded(text.into_owned(), systems, compiled.diagnostics);
    }
    let text = match faac_dsl::decode(bytes) {
        Ok(t) => t,
        Err(bad) => {
            let (text, d) = *bad;
            return loaded(text, Vec::new(), vec![d]);
        }
    };
    let read = if format == Format::Fll {
        faac_dsl::front::fll::read_with_warnings(text)
    } else {
        faac_dsl::front::fis::read_with_warnings(text)
    };
    match read {
        Ok((system, warnings)) => loaded(text.to_string(), vec![system], warnings),
        Err(diagnostics) => loaded(text.to_string(), Vec::new(), diagnostics),
    }
}
