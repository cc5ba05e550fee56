//! Generates, with `faac_dsl::codegen::generate`, the modules of the hand-built `skewed` program
//! of `src/handbuilt.rs` (irregular geometry: the general exact form) and of `uniform_mix`
//! (uniform-partition specialisations the shipped rules lack) in every defuzzifier mode, into
//! `$OUT_DIR/generated.rs` (included by
//! `src/lib.rs`). It tests the generator independently of the parser and of `include_fz!`
//! (the shipped rules go through `include_fz!` in `src/lib.rs`).

#[path = "src/handbuilt.rs"]
#[allow(dead_code, reason = "shared with the library; the build script uses only the constructors")]
mod handbuilt;

#[path = "src/lattice_systems.rs"]
mod lattice_systems;

#[path = "src/systems.rs"]
#[allow(dead_code, reason = "shared with the library")]
mod systems;

use faac_dsl::back::rust::{
    generate, generate_system, system_module_name, CodegenOptions, Kernels, SystemCodegenOptions,
};
use faac_dsl::ir::Sampling;

fn main() {
    let out = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    let mut code = String::new();
    for (program_name, program) in
        [("skewed", handbuilt::skewed()), ("uniform_mix", handbuilt::uniform_mix())]
    {
        // `portable`: the exact mode without the SSE2 intrinsics (`intrinsics = false`).
        // `general`: the exact mode through the general kernel only.
        for (mode, sampling, intrinsics, kernels) in [
            ("exact", Sampling::Exact, true, Kernels::Auto),
            ("samples", Sampling::Endpoints(101), true, Kernels::Auto),
            ("midpoint", Sampling::Midpoint(100), true, Kernels::Auto),
            ("portable", Sampling::Exact, false, Kernels::Auto),
            ("general", Sampling::Exact, true, Kernels::General),
        ] {
            let opts = CodegenOptions {
                module_name: format!("{program_name}_{mode}"),
                source_path: format!("handbuilt::{program_name}"),
                include_path: None,
                sampling: Some(sampling),
                intrinsics,
                kernels,
            };
            code.push_str(&generate(&program, &opts).to_string());
            code.push('\n');
        }
    }
    std::fs::write(std::path::Path::new(&out).join("generated.rs"), code).expect("OUT_DIR is writable");
    // General systems (`faac_dsl::back::rust`): one module each, and `stepper(name)`, a
    // boxed stateful `process` over slices for the equivalence tests.
    let mut code = String::new();
    let mut arms = String::new();
    for system in systems::all() {
        let opts = SystemCodegenOptions::default();
        code.push_str(&generate_system(&system, &opts).to_string());
        code.push('\n');
        let (m, n) = (system_module_name(&system, &opts), system.inputs.len());
        arms.push_str(&format!(
            "\"{m}\" => {{ let mut e = {m}::Engine::new(); Some(Box::new(move |x: &[f64]| {{ \
             let mut a = [f64::NAN; {n}]; for (i, v) in x.iter().take({n}).enumerate() {{ a[i] = *v; }} \
             e.process(a).to_vec() }})) }}\n"
        ));
    }
    code.push_str(&format!(
        "/// A stateful compiled engine over slices: inputs in, outputs out.\n\
         pub type Stepper = Box<dyn FnMut(&[f64]) -> Vec<f64>>;\n\
         /// A fresh compiled engine of the named system.\n\
         pub fn stepper(name: &str) -> Option<Stepper> {{ match name {{ {arms} _ => None }} }}\n"
    ));
    std::fs::write(std::path::Path::new(&out).join("systems.rs"), code).expect("OUT_DIR is writable");
    // The shipped maps as the general systems `faac eval` reads (`Program.maps`), compiled as
    // `faac eval --engine compiled` compiles them: one module per map.
    let source = include_str!("../rules/faac.fz");
    let program = faac_dsl::compile("rules/faac.fz", source).program.expect("the shipped rules compile");
    let mut code = String::new();
    for system in &program.maps {
        code.push_str(&generate_system(system, &SystemCodegenOptions::default()).to_string());
        code.push('\n');
    }
    // The same through the general kernel only: `faac_systems::general::mafm`, ...
    code.push_str("/// The maps through the general kernel only.\npub mod general {\n");
    for system in &program.maps {
        let opts = SystemCodegenOptions { module_name: None, kernels: Kernels::General };
        code.push_str(&generate_system(system, &opts).to_string());
        code.push('\n');
    }
    code.push_str("}\n");
    // The same maps declared with fuzzylite's semantics (general kernel): `faac_systems::fuzzylite::mafm`.
    code.push_str("/// The maps under fuzzylite's semantics.\npub mod fuzzylite {\n");
    for system in &program.maps {
        let mut s = system.clone();
        s.semantics = faac_dsl::ir::Semantics::FUZZYLITE;
        code.push_str(&generate_system(&s, &SystemCodegenOptions::default()).to_string());
        code.push('\n');
    }
    code.push_str("}\n");
    std::fs::write(std::path::Path::new(&out).join("faac_systems.rs"), code).expect("OUT_DIR is writable");
    // The kernel-selection property's random lattice systems (`src/lattice_systems.rs`), each
    // through the kernel `select` picks and through the general kernel only:
    // `compiled_lattice::lattice(i)` and `compiled_lattice::general(i)`.
    let mut code = String::new();
    let mut arms = [String::new(), String::new()];
    for (k, (module, kernels)) in
        [("lattice", Kernels::Auto), ("general", Kernels::General)].into_iter().enumerate()
    {
        code.push_str(&format!("/// The random lattice systems, `{module}` kernel.\npub mod {module} {{\n"));
        for i in 0..lattice_systems::COUNT {
            let program = faac_dsl::compile("lattice_systems", &lattice_systems::source(i))
                .program
                .expect("every random lattice system compiles (the test shows the diagnostics)");
            let opts = SystemCodegenOptions { module_name: Some(format!("m{i}")), kernels };
            code.push_str(&generate_system(&program.maps[0], &opts).to_string());
            code.push('\n');
            arms[k]
                .push_str(&format!("{i} => Some(|x: f64, y: f64| {module}::m{i}::evaluate([x, y])[0]),\n"));
        }
        code.push_str("}\n");
    }
    for (module, arms) in ["lattice", "general"].into_iter().zip(&arms) {
        code.push_str(&format!(
            "/// Case `i` through the `{module}` kernel, on a fresh engine per call.\n\
             pub fn {module}(i: usize) -> Option<fn(f64, f64) -> f64> {{ match i {{ {arms} _ => None }} }}\n"
        ));
    }
    std::fs::write(std::path::Path::new(&out).join("lattice_systems.rs"), code).expect("OUT_DIR is writable");
    println!("cargo::rerun-if-changed=src/lattice_systems.rs");
    println!("cargo::rerun-if-changed=../rules/faac.fz");
    println!("cargo::rerun-if-changed=src/systems.rs");
    println!("cargo::rerun-if-changed=src/handbuilt.rs");
    println!("cargo::rerun-if-changed=fixtures/import/tipper.fll");
    println!("cargo::rerun-if-changed=build.rs");
}
