//! Issue 21, item 2: the names of a `.fz` file that become identifiers of the generated Rust
//! module go through the one sanitiser (`analysis::names::ident`); two names that give one
//! identifier, and a map named like one of the module's own items, are refused with both names
//! and places. The list of the module's own items is checked against the module itself.
//! End to end (rustc on hostile names): `faac-cli`'s `readers_refuse`.

use std::collections::BTreeSet;

use faac_dsl::analysis::names::GENERATED_ITEMS;
use faac_dsl::back::rust::{generate, CodegenOptions, Kernels};
use faac_dsl::diag::Diagnostic;

const SMALL_GENERAL: &str = include_str!("../data/small_general.fz");

fn errors(text: &str) -> Vec<Diagnostic> {
    faac_dsl::compile("names.fz", text).diagnostics.into_iter().filter(Diagnostic::is_error).collect()
}

/// `small_general.fz` with the general map `gm` named `name`.
fn with_map_named(name: &str) -> String {
    let text = SMALL_GENERAL.replace("map gm(", &format!("map {name}("));
    assert_ne!(text, SMALL_GENERAL);
    text
}

#[test]
fn the_list_of_generated_items_is_the_module_s_own_items() {
    let program = faac_dsl::compile("small_general.fz", SMALL_GENERAL).program.expect("compiles");
    let opts = CodegenOptions {
        module_name: "m".into(),
        source_path: "small_general.fz".into(),
        include_path: None,
        sampling: None,
        intrinsics: true,
        kernels: Kernels::Auto,
    };
    let file: syn::File = syn::parse2(generate(&program, &opts)).unwrap();
    let [syn::Item::Mod(module)] = file.items.as_slice() else { panic!("one module") };
    let mut items = BTreeSet::new();
    for item in &module.content.as_ref().unwrap().1 {
        let id = match item {
            syn::Item::Const(c) => c.ident.to_string(),
            syn::Item::Fn(f) => f.sig.ident.to_string(),
            syn::Item::Mod(m) => m.ident.to_string(),
            syn::Item::Struct(s) => s.ident.to_string(),
            syn::Item::Trait(t) => t.ident.to_string(),
            syn::Item::Impl(_) => continue,
            other => panic!("an item the test does not know: {other:?}"),
        };
        items.insert(id);
    }
    for m in &program.maps {
        items.remove(&m.name);
    }
    items.remove("_");
    let want: BTreeSet<String> = GENERATED_ITEMS.iter().map(|s| s.to_string()).collect();
    assert_eq!(items, want);
}

#[test]
fn a_map_named_like_an_item_of_the_generated_module_is_refused() {
    for item in GENERATED_ITEMS {
        let e = errors(&with_map_named(&format!("r#{item}")));
        assert_eq!(e.len(), 1, "{item}: {:?}", e.iter().map(|d| &d.message).collect::<Vec<_>>());
        assert_eq!(e[0].code, "reserved-name", "{item}");
        assert!(e[0].message.contains(&format!("`{item}`")), "{}", e[0].message);
    }
    // Names the sanitiser changes are fine when nothing else takes their identifier.
    for name in ["r#fn", "r#std", "r#engine", "r#Engine", "r#evaluate", "r#NAME", "r#a.b", "r#2x"] {
        assert_eq!(errors(&with_map_named(name)).len(), 0, "{name}");
    }
}

#[test]
fn names_that_collide_after_sanitising_are_refused_with_both_names_and_places() {
    let cases = [
        ("map", "map gm(", "map r#a.b(", "map a_b("),
        ("map", "map gm(", "map r#fn(", "map fn_("),
        ("variant", "variant w : v {", "variant V : v {", ""),
        ("parameter block", "params q {", "params r#q.x {", "params q_x {"),
    ];
    for (what, from, first, second) in cases {
        let mut text = SMALL_GENERAL.replacen(from, first, 1);
        if what == "map" {
            text += &format!("\n{second}g) -> gt {{\n    output gt {{ defuzzify weighted average }}\n    if g is lo then gt is c\n}}\n");
        } else if what == "parameter block" {
            text += &format!("\n{second}\n    sample_time = 2 ms\n}}\n");
        }
        let e = errors(&text);
        let hit: Vec<&Diagnostic> = e.iter().filter(|d| d.code == "name-collision").collect();
        assert_eq!(hit.len(), 1, "{first}: {:?}", e.iter().map(|d| &d.message).collect::<Vec<_>>());
        let d = hit[0];
        assert!(d.message.starts_with(&format!("{what}s `")), "{}", d.message);
        assert_eq!(d.secondary.len(), 1, "{}", d.message);
        let name = |span: &std::ops::Range<usize>| text[span.clone()].trim_start_matches("r#").to_string();
        let (a, b) = (name(&d.secondary[0].0), name(&d.span));
        assert!(
            d.message.contains(&format!("`{a}`")) && d.message.contains(&format!("`{b}`")),
            "{}: {a} {b}",
            d.message
        );
    }
}

/// FLL and FIS sanitise variable names (letters, digits, `_`, `.` kept): two names made one are
/// one `duplicate-variable` error naming both as written, at both places.
#[test]
fn fll_and_fis_variables_made_one_by_sanitising_name_both() {
    let fll = "Engine: e\nInputVariable: a-b\n  range: 0 1\nInputVariable: ab\n  range: 0 1\nOutputVariable: o\n  range: 0 1\n";
    let e = faac_dsl::front::fll::read(fll).unwrap_err();
    assert_eq!(e.len(), 1, "{e:?}");
    assert_eq!(
        e[0].message,
        "variables `a-b` and `ab` are both named `ab` once sanitised (letters, digits, `_` and `.` are kept)"
    );
    assert_eq!((&fll[e[0].span.clone()], &fll[e[0].secondary[0].0.clone()]), ("ab", "a-b"));
    let fis = "[System]\nName='t'\nType='mamdani'\nAndMethod='min'\nOrMethod='max'\nImpMethod='min'\nAggMethod='max'\n\
               DefuzzMethod='centroid'\n\n[Input1]\nName='x y'\nRange=[0 1]\nNumMFs=1\nMF1='a':'trimf',[0 0.5 1]\n\n\
               [Output1]\nName='xy'\nRange=[0 1]\nNumMFs=1\nMF1='a':'trimf',[0 0.5 1]\n\n[Rules]\n1, 1 (1) : 1\n";
    let e = faac_dsl::front::fis::read(fis).unwrap_err();
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(e[0].message.starts_with("variables `x y` and `xy` are both named `xy`"), "{}", e[0].message);
    assert_eq!(e[0].secondary.len(), 1);
}
