//! Heading anchors as GitHub makes them, so that the contents list of `report.md` links the same
//! headings on GitHub as in `report.html`.

/// The anchor of a heading's text: lower case; letters, digits, `-` and `_` kept; each space
/// becomes `-`; everything else (punctuation, symbols) dropped. Unicode letters stay
/// (`λ_s` → `λ_s`). Unique anchors are the caller's ([`super::Report::anchors`] appends `-1`,
/// `-2`, … to repeats, as GitHub does).
pub fn slug(text: &str) -> String {
    text.trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            '-' | '_' => Some(c),
            c if c.is_alphanumeric() => Some(c),
            _ => None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::slug;

    #[test]
    fn anchors_as_github_makes_them() {
        assert_eq!(slug("Figs. 4–6: sensing cases A–C"), "figs-46-sensing-cases-ac");
        assert_eq!(slug("Table 9: polishing pass"), "table-9-polishing-pass");
        assert_eq!(slug("Does each ablation differ from faac?"), "does-each-ablation-differ-from-faac");
        assert_eq!(slug("λ_s and the tank"), "λ_s-and-the-tank");
    }
}
