//! The code of `faac_dsl::back::rust::generate_system` is branch-free at the source level:
//! for every hand-built system of `faac_tests::systems`, the generated module is parsed with syn
//! and `process` (and every function except the helper `sel`, whose one `if` is
//! `select_unpredictable`'s) is walked: no `if`, `match`, `while`, `loop`, `&&`, `||`, `?`,
//! `return`, closures, `break`/`continue`, and no `for` other than `for i in 0..N` with a literal
//! `N` (the sample loops over `const` tables). The machine code is discussed in docs/codegen.md.

use faac_dsl::back::rust::{generate_system, SystemCodegenOptions};
use faac_tests::systems;
use syn::visit::Visit;

#[derive(Default)]
struct Finder {
    found: Vec<String>,
    loops: usize,
}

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
            syn::Expr::ForLoop(f) if !constant_trip(f) => Some("for (not constant-trip)"),
            _ => None,
        };
        if let syn::Expr::ForLoop(_) = e {
            self.loops += 1;
        }
        if let Some(bad) = bad {
            self.found.push(bad.into());
        }
        syn::visit::visit_expr(self, e);
    }
}

#[test]
fn generated_systems_are_branch_free() {
    for system in systems::all() {
        let file: syn::File = syn::parse2(generate_system(&system, &SystemCodegenOptions::default()))
            .expect("generated code parses");
        let syn::Item::Mod(module) = &file.items[0] else { panic!("one module") };
        let items = &module.content.as_ref().expect("inline module").1;
        let mut finder = Finder::default();
        let mut functions = 0;
        for item in items {
            match item {
                syn::Item::Fn(f) if f.sig.ident != "sel" => {
                    functions += 1;
                    finder.visit_item_fn(f);
                }
                syn::Item::Impl(imp) => {
                    for it in &imp.items {
                        if let syn::ImplItem::Fn(f) = it {
                            functions += 1;
                            finder.visit_impl_item_fn(f);
                        }
                    }
                }
                _ => {}
            }
        }
        assert!(functions >= 5, "{}: process, new, restart, values and the function", system.name);
        assert!(finder.found.is_empty(), "{}: {:?}", system.name, finder.found);
    }
}
