//! The generated map functions are branch-free: the output of `faac_dsl::back::rust::generate` is
//! parsed with syn and every map function is walked with `syn::visit::Visit`, failing on `if`,
//! `match`, `while`, `loop`, `&&`, `||`, `?`, `return`, closures and on any `for` other than the
//! one documented constant-trip form of the sampled defuzzifiers,
//! `for IDENT in 0..LITERAL { straight-line body }`. Run for every program and defuzzifier mode.

use faac_dsl::back::rust::{generate, CodegenOptions, Kernels};
use faac_dsl::ir::{Program, Sampling};
use faac_tests::handbuilt;
use syn::visit::Visit;

#[derive(Default)]
struct Finder {
    found: Vec<String>,
    loops: usize,
}

/// Is `for pat in 0..N` with an identifier pattern and integer-literal bounds?
fn constant_trip(f: &syn::ExprForLoop) -> bool {
    let ident = matches!(&*f.pat, syn::Pat::Ident(p) if p.subpat.is_none() && p.by_ref.is_none());
    let lit_int = |e: &Option<Box<syn::Expr>>| {
        matches!(e.as_deref(), Some(syn::Expr::Lit(syn::ExprLit { lit: syn::Lit::Int(_), .. })))
    };
    let range = matches!(&*f.expr, syn::Expr::Range(r)
        if lit_int(&r.start) && lit_int(&r.end) && matches!(r.limits, syn::RangeLimits::HalfOpen(_)));
    ident && range
}

impl<'ast> Visit<'ast> for Finder {
    fn visit_expr(&mut self, e: &'ast syn::Expr) {
        let bad = match e {
            syn::Expr::If(_) => Some("if"),
            syn::Expr::Match(_) => Some("match"),
            syn::Expr::While(_) => Some("while"),
            syn::Expr::Loop(_) => Some("loop"),
            syn::Expr::Try(_) => Some("?"),
            syn::Expr::Return(_) => Some("return"),
            syn::Expr::Closure(_) => Some("closure"),
            syn::Expr::Break(_) | syn::Expr::Continue(_) => Some("break/continue"),
            syn::Expr::Binary(b) if matches!(b.op, syn::BinOp::And(_)) => Some("&&"),
            syn::Expr::Binary(b) if matches!(b.op, syn::BinOp::Or(_)) => Some("||"),
            syn::Expr::ForLoop(f) if !constant_trip(f) => Some("for (not a constant-trip loop)"),
            _ => None,
        };
        if let syn::Expr::ForLoop(_) = e {
            self.loops += 1;
        }
        if let Some(bad) = bad {
            self.found.push(bad.to_string());
        }
        syn::visit::visit_expr(self, e);
    }

    fn visit_expr_let(&mut self, l: &'ast syn::ExprLet) {
        self.found.push("if let / while let".into());
        syn::visit::visit_expr_let(self, l);
    }

    fn visit_local(&mut self, l: &'ast syn::Local) {
        if l.init.as_ref().is_some_and(|i| i.diverge.is_some()) {
            self.found.push("let-else".into());
        }
        syn::visit::visit_local(self, l);
    }
}

/// Parses the generated module and checks every map function; returns the number of functions
/// checked and of constant-trip loops seen.
fn check(program: &Program, defuzz: Sampling) -> (usize, usize) {
    let opts = CodegenOptions {
        module_name: "checked".into(),
        source_path: "checked.fz".into(),
        include_path: None,
        sampling: Some(defuzz),
        intrinsics: true,
        kernels: Kernels::Auto,
    };
    let file: syn::File =
        syn::parse2(generate(program, &opts)).expect("generated code parses as a Rust file");
    let syn::Item::Mod(module) = &file.items[0] else { panic!("the generated file is one module") };
    let items = &module.content.as_ref().expect("inline module").1;
    let mut checked = 0;
    let mut loops = 0;
    for item in items {
        if let syn::Item::Fn(f) = item {
            let name = f.sig.ident.to_string();
            if program.maps.iter().all(|m| m.name != name) {
                continue;
            }
            let mut finder = Finder::default();
            finder.visit_item_fn(f);
            assert!(finder.found.is_empty(), "map `{name}` ({defuzz:?}) contains {:?}", finder.found);
            checked += 1;
            loops += finder.loops;
        }
    }
    assert_eq!(checked, program.maps.len(), "every map has a generated function");
    (checked, loops)
}

#[test]
fn maps_are_branch_free_in_every_mode() {
    for program in [faac_tests::shipped_program(), handbuilt::shipped(), handbuilt::skewed()] {
        let maps = program.maps.len();
        // Maps of the lattice kernel have one constant-trip loop in the sampled modes; the others
        // are a call of their general module (checked in machine code by system_branch_free).
        let lattice = program.maps.iter().filter(|m| faac_dsl::analysis::lattice::lattice(m).is_ok()).count();
        assert_eq!(check(&program, Sampling::Exact), (maps, 0), "exact mode has no loop at all");
        assert_eq!(
            check(&program, Sampling::Endpoints(101)),
            (maps, lattice),
            "one constant-trip loop per map"
        );
        assert_eq!(
            check(&program, Sampling::Midpoint(100)),
            (maps, lattice),
            "one constant-trip loop per map"
        );
    }
}

#[test]
fn the_checker_catches_branches() {
    let file: syn::File = syn::parse_quote! {
        fn a(x: f64) -> f64 { if x > 0.0 { x } else { 0.0 } }
        fn b(x: f64, y: bool) -> bool { (x > 0.0) && y }
        fn c(x: f64) -> f64 { for i in 0..n { let _ = i; } x }
        fn d(x: f64) -> f64 { let mut s = 0.0; for i in 0..3 { s += x * i as f64; } s }
    };
    let found: Vec<usize> = file
        .items
        .iter()
        .map(|item| {
            let mut finder = Finder::default();
            finder.visit_item(item);
            finder.found.len()
        })
        .collect();
    assert_eq!(found, [1, 1, 1, 0]);
}
