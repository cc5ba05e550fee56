//! The one place that makes Rust identifiers for generated code (after naga's `proc/namer`):
//! every name of a `.fz`, FLL or FIS file that reaches generated Rust goes through [`ident`]
//! (functions, modules, locals' prefixes) or [`type_ident`] (the engine's struct).

/// Rust's keywords (strict, reserved and edition-dependent), which cannot name an item.
pub const KEYWORDS: &[&str] = &[
    "abstract", "as", "async", "await", "become", "box", "break", "const", "continue", "crate", "do", "dyn",
    "else", "enum", "extern", "false", "final", "fn", "for", "gen", "if", "impl", "in", "let", "loop",
    "macro", "match", "mod", "move", "mut", "override", "priv", "pub", "ref", "return", "self", "Self",
    "static", "struct", "super", "trait", "true", "try", "type", "typeof", "union", "unsafe", "unsized",
    "use", "virtual", "where", "while", "yield",
];

/// A valid Rust identifier for `name`: every character other than an ASCII letter, digit or `_`
/// replaced by `_`, a leading `_` added before a digit, and a trailing `_` added to a keyword or
/// a lone `_`; an empty name gives `fz` (`rules/faac.fz`'s stem `faac` → `faac`, `2` → `_2`,
/// `self` → `self_`).
pub fn ident(name: &str) -> String {
    let mut out: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    if out.is_empty() {
        out.push_str("fz");
    }
    if out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, '_');
    }
    if out == "_" || KEYWORDS.contains(&out.as_str()) {
        out.push('_');
    }
    out
}

/// The generated module's name for a `.fz` file stem ([`ident`]).
pub fn module_name(stem: &str) -> String {
    ident(stem)
}

/// A type name in upper camel case from an identifier (`tipper_2` → `Tipper2`); never empty,
/// never starting with a digit, never `Self`.
pub fn type_ident(name: &str) -> String {
    let mut out = String::new();
    let mut up = true;
    for ch in name.chars() {
        if ch == '_' {
            up = true;
        } else if up {
            out.extend(ch.to_uppercase());
            up = false;
        } else {
            out.push(ch);
        }
    }
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, 'S');
    }
    if out == "Self" {
        out.push('_');
    }
    out
}
