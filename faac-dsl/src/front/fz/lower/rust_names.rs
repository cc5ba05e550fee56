//! The names of a `.fz` file that become identifiers of the generated Rust module
//! (`back::rust::generate`, `include_fz!`): each map's function (and module, for a general
//! map), each variant's constant (its name in upper case, in `variants`), each parameter block's
//! module (in `params`). They go through the one sanitiser, [`names::ident`]; two names that
//! differ but give one identifier (`r#a.b` and `a_b`, `r#fn` and `fn_`, variants `v` and `V`),
//! and a map whose identifier is one of the module's own items ([`names::GENERATED_ITEMS`]),
//! are refused here, each with both names and both places, so that the generated code always
//! compiles and no item shadows another.

use std::collections::HashMap;

use crate::analysis::names;
use crate::diag::Diagnostic;
use crate::front::fz::ast::{self, Ident, Item};

/// Every collision of `file`'s generated identifiers, one diagnostic each.
pub(super) fn check(file: &ast::File) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    let of = |f: fn(&Item) -> Option<&Ident>| file.items.iter().filter_map(f).collect::<Vec<&Ident>>();
    let maps = of(|i| if let Item::Map(m) = i { Some(&m.name) } else { None });
    let variants = of(|i| if let Item::Variant(v) = i { Some(&v.name) } else { None });
    let blocks = of(|i| if let Item::Params(p) = i { Some(&p.name) } else { None });
    collisions("map", &maps, names::ident, &mut out);
    collisions("variant", &variants, |n| names::ident(n).to_uppercase(), &mut out);
    collisions("parameter block", &blocks, names::ident, &mut out);
    for m in maps {
        let id = names::ident(&m.name);
        if names::GENERATED_ITEMS.contains(&id.as_str()) {
            out.push(
                Diagnostic::error(
                    "reserved-name",
                    format!(
                        "map `{}` would be named `{id}` in the generated Rust module, one of its own items",
                        m.name
                    ),
                    m.span.clone(),
                    "reserved in generated code",
                )
                .with_hint(format!(
                    "rename the map: the generated module already holds {}",
                    names::GENERATED_ITEMS.join(", ")
                )),
            );
        }
    }
    out
}

/// Two different names of `what` that give one identifier through `ident`.
fn collisions(what: &str, ids: &[&Ident], ident: impl Fn(&str) -> String, out: &mut Vec<Diagnostic>) {
    let mut first: HashMap<String, &Ident> = HashMap::new();
    for id in ids {
        let rust = ident(&id.name);
        match first.get(&rust) {
            // The same name twice is `declared twice`, reported where declarations are read.
            Some(f) if f.name != id.name => out.push(
                Diagnostic::error(
                    "name-collision",
                    format!(
                        "{what}s `{}` and `{}` are both `{rust}` in the generated Rust code",
                        f.name, id.name
                    ),
                    id.span.clone(),
                    "this one",
                )
                .with_secondary(f.span.clone(), "collides with this one")
                .with_hint(format!("rename one of the two {what}s")),
            ),
            Some(_) => {}
            None => {
                first.insert(rust, id);
            }
        }
    }
}
