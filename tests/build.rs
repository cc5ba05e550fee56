//! Generates, with `faac_dsl::codegen::generate`, the modules of the hand-built `skewed` program
//! of `src/handbuilt.rs` (irregular geometry: the general exact form) and of `uniform_mix`
//! (uniform-partition specialisations the shipped rules lack) in every defuzzifier mode, into
//! `$OUT_DIR/generated.rs` (included by
//! `src/lib.rs`). It tests the generator independently of the parser and of `include_fz!`
//! (the shipped rules go through `include_fz!` in `src/lib.rs`).

#[path = "src/handbuilt.rs"]
#[allow(dead_code, reason = "shared with the library; the build script uses only the constructors")]
mod handbuilt;

use faac_dsl::codegen::{generate, CodegenOptions};
use faac_dsl::ir::Defuzz;

fn main() {
    let out = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    let mut code = String::new();
    for (program_name, program) in
        [("skewed", handbuilt::skewed()), ("uniform_mix", handbuilt::uniform_mix())]
    {
        // `portable`: the exact mode without the SSE2 intrinsics (`intrinsics = false`).
        for (mode, defuzz, intrinsics) in [
            ("exact", Defuzz::Exact, true),
            ("samples", Defuzz::Samples(101), true),
            ("midpoint", Defuzz::Midpoint(100), true),
            ("portable", Defuzz::Exact, false),
        ] {
            let opts = CodegenOptions {
                module_name: format!("{program_name}_{mode}"),
                source_path: format!("handbuilt::{program_name}"),
                include_path: None,
                defuzz: Some(defuzz),
                intrinsics,
            };
            code.push_str(&generate(&program, &opts).to_string());
            code.push('\n');
        }
    }
    std::fs::write(std::path::Path::new(&out).join("generated.rs"), code).expect("OUT_DIR is writable");
    println!("cargo::rerun-if-changed=src/handbuilt.rs");
    println!("cargo::rerun-if-changed=build.rs");
}
