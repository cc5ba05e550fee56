//! Snapshots (insta) of the shipped maps as compiled into the runtime (`faac_control::maps`): for each map a 21×21 table of its output over
//! its input universes (rows: first signature input, columns: second), and the generated code of
//! one map, pretty-printed with prettyplease.

use faac_control::maps::faac as compiled;
use faac_dsl::back::rust::{generate, CodegenOptions, Kernels};
use faac_tests::handbuilt;

/// One table cell, five decimals; a value that rounds to zero prints as `0.00000` whatever its
/// sign, so that a rounding change of 1e-17 at a zero crossing does not show as a diff.
fn cell(v: f64) -> String {
    let text = format!("{v:>11.5}");
    if text.trim() == "-0.00000" {
        format!("{:>11.5}", 0.0)
    } else {
        text
    }
}

/// The 21×21 table of `f` over `[lo0, hi0] × [lo1, hi1]`, fixed formatting.
fn table(name: &str, inputs: [&compiled::Variable; 2], f: fn(f64, f64) -> f64) -> String {
    let n = 21;
    let at = |v: &compiled::Variable, i: usize| v.lo + (v.hi - v.lo) * i as f64 / (n - 1) as f64;
    let mut out =
        format!("{name}: rows {} (down), columns {} (across)\n{:>11}", inputs[0].name, inputs[1].name, "");
    for j in 0..n {
        out.push_str(&format!("{:>11.4e}", at(inputs[1], j)));
    }
    out.push('\n');
    for i in 0..n {
        out.push_str(&format!("{:>11.4e}", at(inputs[0], i)));
        for j in 0..n {
            out.push_str(&cell(f(at(inputs[0], i), at(inputs[1], j))));
        }
        out.push('\n');
    }
    out
}

#[test]
fn compiled_map_tables() {
    assert_eq!(compiled::MAPS.len(), 3);
    for m in compiled::MAPS {
        let var =
            |name: &str| compiled::VARIABLES.iter().find(|v| v.name == name).expect("declared variable");
        let text = table(m.name, [var(m.inputs[0]), var(m.inputs[1])], m.eval);
        insta::assert_snapshot!(format!("table_{}", m.name), text);
    }
}

#[test]
fn generated_code_of_mafm() {
    let mut program = handbuilt::shipped();
    program.maps.truncate(1);
    program.variants.clear();
    program.param_blocks.clear();
    let opts = CodegenOptions {
        module_name: "faac".into(),
        source_path: "rules/faac.fz".into(),
        include_path: None,
        sampling: None,
        intrinsics: true,
        kernels: Kernels::Auto,
    };
    let file: syn::File = syn::parse2(generate(&program, &opts)).expect("generated code parses");
    let syn::Item::Mod(module) = &file.items[0] else { panic!("one module") };
    let items = &module.content.as_ref().expect("inline module").1;
    let mafm = items
        .iter()
        .find(|i| matches!(i, syn::Item::Fn(f) if f.sig.ident == "mafm"))
        .expect("mafm is generated")
        .clone();
    let code = prettyplease::unparse(&syn::File { shebang: None, attrs: vec![], items: vec![mafm] });
    insta::assert_snapshot!("generated_mafm", code);
}
