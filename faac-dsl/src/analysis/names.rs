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

/// The crate names generated code reaches by path (`std::…`, `core::…`): an item of these names
/// in a generated module would shadow them there, so they are treated as keywords.
pub const SHADOWED: &[&str] = &["std", "core", "alloc"];

/// The items of the module `back::rust::generate` writes for a `.fz` file (`include_fz!`),
/// beside one function per map (and one module per general map): a map may not take one of
/// these names (`front/fz/lower/rust_names.rs` refuses it).
pub const GENERATED_ITEMS: &[&str] = &[
    "SOURCE",
    "SCALE",
    "VARIABLES",
    "MAPS",
    "VARIANTS",
    "variant",
    "variants",
    "params",
    "Variable",
    "Map",
    "Variant",
    "Lattice",
];

/// A valid Rust identifier for `name`: every character other than an ASCII letter, digit or `_`
/// replaced by `_`, a leading `_` added before a digit, and a trailing `_` added to a keyword or
/// a lone `_` (and to [`SHADOWED`] crate names); an empty name gives `fz` (`rules/faac.fz`'s stem
/// `faac` → `faac`, `2` → `_2`, `self` → `self_`, `std` → `std_`). Not injective (`a b` and `a_b`
/// both give `a_b`): a caller that names several things checks the results for collisions.
pub fn ident(name: &str) -> String {
    let mut out: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    if out.is_empty() {
        out.push_str("fz");
    }
    if out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, '_');
    }
    if out == "_" || KEYWORDS.contains(&out.as_str()) || SHADOWED.contains(&out.as_str()) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Whether `s` is an identifier rustc accepts as an item name (not a keyword, not `_`).
    fn valid(s: &str) -> bool {
        syn::parse_str::<syn::Ident>(s).is_ok() && !KEYWORDS.contains(&s) && !SHADOWED.contains(&s)
    }

    #[test]
    fn keywords_crates_digits_and_empty_names_are_made_valid() {
        for (name, want) in
            [("self", "self_"), ("std", "std_"), ("core", "core_"), ("2", "_2"), ("", "fz"), ("_", "__")]
        {
            assert_eq!(ident(name), want);
        }
        assert_eq!(type_ident("self_"), "Self_");
        assert_eq!(type_ident("_2"), "S2");
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]
        /// Random names: identifiers, keywords, crate names, digits, punctuation and Unicode
        /// (letters Rust would accept, and ones it would not) all give valid identifiers, and
        /// valid ASCII identifiers that are not keywords are kept as they are.
        #[test]
        fn every_name_gives_a_valid_identifier(
            name in prop_oneof![
                "[A-Za-z_][A-Za-z0-9_]{0,12}",
                proptest::sample::select(KEYWORDS.to_vec()).prop_map(String::from),
                proptest::sample::select(SHADOWED.to_vec()).prop_map(String::from),
                "\\PC{0,12}",
                "[0-9 .\\-éßΩ日本\u{200B}\u{FEFF}]{0,8}",
            ]
        ) {
            let id = ident(&name);
            prop_assert!(valid(&id), "{name:?} -> {id:?}");
            prop_assert!(syn::parse_str::<syn::Ident>(&type_ident(&id)).is_ok(), "{name:?} -> {:?}", type_ident(&id));
            if valid(&name) && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                prop_assert_eq!(&id, &name);
            }
        }
    }
}
