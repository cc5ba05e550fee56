//! Property test: no input makes `compile` or `render` panic, and a program is produced exactly
//! when no error is reported. Inputs: arbitrary strings, token soups, and mutated copies of the
//! shipped rules (byte ranges deleted, duplicated, replaced by random bytes or by tokens).

use faac_dsl::diag::render;
use proptest::prelude::*;

const SHIPPED: &str = include_str!("../../../rules/faac.fz");

const TOKENS: &[&str] = &[
    "scale",
    "NB",
    "ZE",
    "PB",
    "input",
    "output",
    "x",
    "y",
    "z",
    "in",
    "[",
    "]",
    "(",
    ")",
    "{",
    "}",
    ",",
    "=",
    "->",
    ":",
    "\\",
    "|",
    "-",
    "uniform",
    "map",
    "rules",
    "rule",
    "is",
    "and",
    "params",
    "variant",
    "use",
    "fixed",
    "set",
    "mafm",
    "off",
    "on",
    "tank",
    "defuzzify",
    "centroid",
    "samples",
    "midpoint",
    "exact",
    "outside",
    "extend",
    "clamp",
    "default",
    "0",
    "1",
    "-1",
    "2.5",
    "1e999",
    "nan",
    "-inf",
    "1e-300",
    "N",
    "N/s",
    "kg",
    "m^2",
    "(N/m)/(N*s)",
    "m^127",
    "·",
    "lambda_m3",
    "tank_min",
    "choice",
    "log",
    "lin",
    "tank_init = 5 J choice [0.2, 10] lin",
    "\n",
    " ",
    "//",
    "é",
    "\u{0}",
];

fn check(source: &str) {
    let c = faac_dsl::compile("fuzz.fz", source);
    let rendered = render("fuzz.fz", source, &c.diagnostics);
    assert_eq!(c.program.is_some(), !c.has_errors(), "{rendered}");
    if !c.diagnostics.is_empty() {
        assert!(!rendered.is_empty());
    }
    if let Some(p) = &c.program {
        let _ = faac_dsl::back::pretty::program(p);
    }
}

/// One edit of a byte string.
#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Duplicate(usize, usize),
    InsertBytes(usize, Vec<u8>),
    ReplaceWithToken(usize, usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    let pos = 0..SHIPPED.len();
    prop_oneof![
        (pos.clone(), 1..40usize).prop_map(|(p, n)| Edit::Delete(p, n)),
        (pos.clone(), 1..80usize).prop_map(|(p, n)| Edit::Duplicate(p, n)),
        (pos.clone(), prop::collection::vec(any::<u8>(), 1..8)).prop_map(|(p, b)| Edit::InsertBytes(p, b)),
        (pos, 0..12usize, 0..TOKENS.len()).prop_map(|(p, n, t)| Edit::ReplaceWithToken(p, n, t)),
    ]
}

fn apply(mut bytes: Vec<u8>, e: &Edit) -> Vec<u8> {
    let len = bytes.len();
    let range = |p: usize, n: usize| p.min(len)..p.saturating_add(n).min(len);
    match e {
        Edit::Delete(p, n) => {
            bytes.drain(range(*p, *n));
        }
        Edit::Duplicate(p, n) => {
            let r = range(*p, *n);
            let copy: Vec<u8> = bytes[r.clone()].to_vec();
            bytes.splice(r.end..r.end, copy);
        }
        Edit::InsertBytes(p, b) => {
            let at = (*p).min(len);
            bytes.splice(at..at, b.iter().copied());
        }
        Edit::ReplaceWithToken(p, n, t) => {
            bytes.splice(range(*p, *n), TOKENS[*t].bytes());
        }
    }
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_strings_do_not_panic(s in any::<String>()) {
        check(&s);
    }

    #[test]
    fn token_soups_do_not_panic(ts in prop::collection::vec(0..TOKENS.len(), 0..120)) {
        let s: Vec<&str> = ts.iter().map(|&t| TOKENS[t]).collect();
        check(&s.join(" "));
    }

    #[test]
    fn mutated_shipped_rules_do_not_panic(edits in prop::collection::vec(edit(), 1..6)) {
        let bytes = edits.iter().fold(SHIPPED.as_bytes().to_vec(), apply);
        check(&String::from_utf8_lossy(&bytes));
    }
}
