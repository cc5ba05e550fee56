//! Snapshots (insta) of the code that `faac_dsl::back::rust::generate_system` emits for
//! representative systems, pretty-printed with prettyplease: the 2-input 5×5 piecewise-linear
//! map with the exact centroid, the 3-input Gaussian Mamdani map, a Takagi–Sugeno map and a
//! Tsukamoto map (`faac_tests::systems`).

use faac_dsl::back::rust::{generate_system, SystemCodegenOptions};
use faac_dsl::ir::System;
use faac_tests::systems;

fn pretty(system: &System) -> String {
    let file: syn::File = syn::parse2(generate_system(system, &SystemCodegenOptions::default()))
        .expect("generated code parses");
    prettyplease::unparse(&file)
}

#[test]
fn generated_pl5x5_exact() {
    insta::assert_snapshot!("system_pl5x5", pretty(&systems::pl5x5()));
}

#[test]
fn generated_gauss3_mamdani() {
    insta::assert_snapshot!("system_gauss3", pretty(&systems::gauss3()));
}

#[test]
fn generated_takagi_sugeno() {
    insta::assert_snapshot!("system_ts_bench", pretty(&systems::ts_bench()));
}

#[test]
fn generated_tsukamoto() {
    insta::assert_snapshot!("system_tsukamoto", pretty(&systems::tsukamoto()));
}
