//! `faac check` without the I/O: a file's bytes in, what the command prints out. The binary
//! (`src/cli/check.rs`) reads the file and prints; the fuzz target `fz_front_end` and its
//! regression test call [`check`] on arbitrary bytes, so they take the command's own path.

use std::fmt::Write as _;

use faac_dsl::ir::Program;
use faac_dsl::Compiled;

/// What `faac check` found in a readable file.
#[derive(Debug, Clone)]
pub struct Report {
    /// The compiler's result: the program (if no error) and every diagnostic.
    pub compiled: Compiled,
    /// The text the diagnostics are rendered against (a lossy copy if the file is not UTF-8).
    pub text: String,
    /// What the command writes to stderr: every diagnostic rendered, then, if there is an
    /// error, the `name: N error(s), M warning(s)` line.
    pub stderr: String,
    /// What it writes to stdout: the summary of a program without errors, else nothing.
    pub stdout: String,
}

impl Report {
    /// True if the program has no error (exit status 0).
    pub fn ok(&self) -> bool {
        self.compiled.program.is_some() && !self.compiled.has_errors()
    }
}

/// Checks the file `name` whose content is `bytes`, as `faac check` does: compile the bytes
/// ([`faac_dsl::compile_bytes`]: a file that is not UTF-8 is one `invalid-utf8` diagnostic at
/// its first invalid byte), render every diagnostic, and summarise a clean program.
pub fn check(name: &str, bytes: &[u8]) -> Report {
    let (source, compiled) = faac_dsl::compile_bytes(name, bytes);
    let mut stderr = faac_dsl::diag::render(name, &source, &compiled.diagnostics);
    let errors = compiled.diagnostics.iter().filter(|d| d.is_error()).count();
    let warnings = compiled.diagnostics.len() - errors;
    let stdout = match &compiled.program {
        Some(program) if errors == 0 => summary(name, program, warnings),
        _ => {
            let _ = writeln!(stderr, "{name}: {errors} error(s), {warnings} warning(s)");
            String::new()
        }
    };
    Report { compiled, text: source.into_owned(), stderr, stdout }
}

/// What `faac check` prints for an FLL or FIS file.
#[derive(Debug, Clone)]
pub struct SystemReport {
    /// The file read: its system (if no error) and every diagnostic.
    pub loaded: crate::systems::Loaded,
    /// Every diagnostic rendered, then, if there is an error, the count line.
    pub stderr: String,
    /// The summary of a system without errors, else nothing.
    pub stdout: String,
}

impl SystemReport {
    /// True if the file has no error (exit status 0).
    pub fn ok(&self) -> bool {
        !self.loaded.has_errors() && !self.loaded.systems.is_empty()
    }
}

/// Checks an FLL or FIS file `name` whose content is `bytes` ([`crate::systems::read_bytes`]):
/// every diagnostic rendered, warnings included, and a summary of its system as `faac check`
/// gives one for a `.fz` file's general maps.
pub fn check_system(name: &str, bytes: &[u8], format: crate::systems::Format) -> SystemReport {
    let loaded = crate::systems::read_bytes(name.to_string(), bytes, format);
    let mut stderr = faac_dsl::diag::render(name, &loaded.text, &loaded.diagnostics);
    let errors = loaded.diagnostics.iter().filter(|d| d.is_error()).count();
    let warnings = loaded.diagnostics.len() - errors;
    let stdout = if errors == 0 {
        let mut out = format!("{name}: ok ({warnings} warning(s)); {} map\n", loaded.systems.len());
        for s in &loaded.systems {
            let _ = writeln!(out, "{}", general_summary(s));
        }
        out
    } else {
        let _ = writeln!(stderr, "{name}: {errors} error(s), {warnings} warning(s)");
        String::new()
    };
    SystemReport { loaded, stderr, stdout }
}

/// Widest line of a choice's reason in the summary.
const REASON_WIDTH: usize = 96;
/// Most lines of a choice's reason the summary shows (then `…`).
const REASON_LINES: usize = 10;

/// The short summary of a clean program: maps, variants, then the open choices.
fn summary(name: &str, p: &Program, warnings: usize) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{name}: ok ({warnings} warning(s)); {} maps, {} variants",
        p.maps.len(),
        p.variants.len()
    );
    for s in &p.maps {
        let _ = writeln!(out, "{}", general_summary(s));
    }
    for v in &p.variants {
        let slot = |s: Option<usize>| s.and_then(|m| p.maps.get(m)).map(|m| m.name.as_str());
        let mut parts: Vec<String> =
            [("mafm", slot(v.mafm)), ("dmrfm", slot(v.dmrfm)), ("rqsfm", slot(v.rqsfm))]
                .iter()
                .filter_map(|(k, m)| m.map(|m| if m == *k { m.to_string() } else { format!("{k}={m}") }))
                .collect();
        let mech = v.mechanisms;
        for (on, what) in [
            (mech.tank, "tank"),
            (mech.recovery, "recovery"),
            (mech.stiffness_adaptation, "stiffness_adaptation"),
            (mech.eps_measured, "eps_measured"),
        ] {
            if on {
                parts.push(what.to_string());
            }
        }
        for (k, x) in &v.fixed {
            parts.push(format!("fixed {k}={x}"));
        }
        let active = if parts.is_empty() { "nothing adaptive".to_string() } else { parts.join(", ") };
        let _ = writeln!(out, "variant {}: {active}", v.name);
    }
    out.push_str(&choices(p));
    out
}

/// The open choices, one line each (`choice BLOCK.NAME = VALUE UNIT in [LO, HI] UNIT, log|linear
/// (line N)`, in the unit as written), then the reason wrapped to [`REASON_WIDTH`] columns, at
/// most [`REASON_LINES`] lines, or, for a reason shared with the choice above (one comment over a
/// group of parameters), a pointer to it; nothing if there are none.
fn choices(p: &Program) -> String {
    let mut out = String::new();
    if p.choices.is_empty() {
        return out;
    }
    let _ = writeln!(out, "{} open choices (value in [plausible range], spacing):", p.choices.len());
    let mut previous: Option<&faac_dsl::ir::Choice> = None;
    for c in &p.choices {
        let unit = if c.unit.is_empty() { String::new() } else { format!(" {}", c.unit) };
        let shown = |x: f64| number(c.in_written_unit(x));
        let spacing = if c.log { "log" } else { "linear" };
        let _ = writeln!(
            out,
            "choice {}.{} = {}{unit} in [{}, {}]{unit}, {spacing} (line {})",
            c.block,
            c.name,
            shown(c.value),
            shown(c.lo),
            shown(c.hi),
            c.line
        );
        match previous {
            Some(prev) if !c.reason.is_empty() && prev.reason == c.reason => {
                let _ = writeln!(out, "    (the reason of {}, above)", prev.name);
            }
            _ => {
                let reason =
                    if c.reason.is_empty() { "(no CHOICE comment gives a reason)" } else { &c.reason };
                for line in wrap(reason, REASON_WIDTH, REASON_LINES) {
                    let _ = writeln!(out, "    {line}");
                }
                previous = Some(c);
            }
        }
    }
    out
}

/// `x` in its shortest form after rounding to 12 significant digits, so that a unit's conversion
/// does not show as `49.99999999999999`.
fn number(x: f64) -> String {
    let rounded: f64 = format!("{x:.11e}").parse().unwrap_or(x);
    format!("{rounded}")
}

/// `text` in lines of at most `width` characters (a longer word stands alone), at most
/// `max_lines` of them, the last ending in `…` if text was left out.
fn wrap(text: &str, width: usize, max_lines: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut current = String::new();
    for word in text.split_whitespace() {
        if !current.is_empty() && current.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut current));
        }
        if !current.is_empty() {
            current.push(' ');
        }
        current.push_str(word);
    }
    if !current.is_empty() {
        lines.push(current);
    }
    if lines.len() > max_lines {
        lines.truncate(max_lines);
        if let Some(last) = lines.last_mut() {
            while last.chars().count() + 2 > width {
                match last.rfind(' ') {
                    Some(k) => last.truncate(k),
                    None => break,
                }
            }
            last.push_str(" …");
        }
    }
    lines
}

/// One line for a general map: `map tipper(service, food) -> tip: 3 rules in 1 block; tip:
/// defuzzify centroid midpoint 1000`.
fn general_summary(s: &faac_dsl::ir::System) -> String {
    let names = |v: &mut dyn Iterator<Item = &str>| v.collect::<Vec<_>>().join(", ");
    let inputs = names(&mut s.inputs.iter().map(|v| v.name.as_str()));
    let outputs = names(&mut s.outputs.iter().map(|v| v.name.as_str()));
    let outputs = if s.outputs.len() == 1 { outputs } else { format!("({outputs})") };
    let rules: usize = s.blocks.iter().map(|b| b.rules.len()).sum();
    let blocks = s.blocks.len();
    let defuzz: Vec<String> = s
        .outputs
        .iter()
        .map(|o| format!("{}: {}", o.name, faac_dsl::back::fz::defuzzifier(o.defuzzifier)))
        .collect();
    format!(
        "map {}({inputs}) -> {outputs}: {rules} rules in {blocks} block{}; {}; semantics {}",
        s.name,
        if blocks == 1 { "" } else { "s" },
        defuzz.join("; "),
        s.semantics
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_invalid_byte_is_located() {
        let r = check("a.fz", b"scale x\n  ab\xffc");
        assert!(!r.ok() && r.stdout.is_empty());
        assert_eq!(r.compiled.diagnostics.len(), 1);
        assert_eq!(r.compiled.diagnostics[0].code, "invalid-utf8");
        assert!(r.stderr.contains("--> a.fz:2:5"), "{}", r.stderr);
    }

    #[test]
    fn reasons_are_wrapped_and_cut_to_their_lines() {
        let text = "one two three four five six seven eight nine ten";
        assert_eq!(wrap(text, 14, 9), ["one two three", "four five six", "seven eight", "nine ten"]);
        assert_eq!(wrap(text, 14, 2), ["one two three", "four five …"]);
        assert_eq!(wrap(text, 16, 2), ["one two three", "four five six …"]);
        assert_eq!(wrap("averyveryverylongword x", 5, 3), ["averyveryverylongword", "x"]);
        assert!(wrap("", 10, 3).is_empty());
        assert_eq!(number(0.05 / 0.001), "50");
        assert_eq!(number(1e-6), "0.000001");
    }

    #[test]
    fn the_summary_lists_each_choice_in_its_unit_with_its_reason() {
        let small = include_str!("../../../faac-dsl/tests/data/small.fz");
        let text = small.replacen(
            "    aac_ref_offset     = 50 mm",
            "    // CHOICE: a reason long enough to be wrapped onto a second line of the summary, since it goes on and on and on.\n    aac_ref_offset     = 50 mm choice [1, 100]",
            1,
        );
        let r = check("small.fz", text.as_bytes());
        assert!(r.ok(), "{}", r.stderr);
        let line = text.lines().position(|l| l.contains("aac_ref_offset")).expect("line") + 1;
        let want = format!(
            "1 open choices (value in [plausible range], spacing):\n\
             choice q.aac_ref_offset = 50 mm in [1, 100] mm, log (line {line})\n    \
             a reason long enough to be wrapped onto a second line of the summary, since it goes on and on\n    \
             and on.\n"
        );
        assert!(r.stdout.ends_with(&want), "{}", r.stdout);
        // A file without choices lists none.
        let r = check("small.fz", small.as_bytes());
        assert!(r.ok() && !r.stdout.contains("choice"), "{}", r.stdout);
    }

    #[test]
    fn a_bad_file_reports_its_errors_and_no_summary() {
        let r = check("bad.fz", b"map m(");
        assert!(!r.ok() && r.stdout.is_empty());
        assert!(
            r.stderr.contains("--> bad.fz:1:") && r.stderr.ends_with("bad.fz: 1 error(s), 0 warning(s)\n")
        );
    }
}
