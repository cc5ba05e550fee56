//! The compiler's modules form stages that depend only downward, with no cycle anywhere.
//!
//! Every `.rs` file under `src/` is read; each path it names in the crate (`crate::a::b`,
//! `super::x`, `self::y`, in `use` lines and in code, grouped imports included) is an edge from
//! the file's module to that module. An edge between a module and its own ancestor or descendant
//! is the module tree itself and is allowed. Every other edge is lifted to the two siblings
//! under the lowest common ancestor (`front::fll` → `ir::system` is `front` → `ir`;
//! `back::rust::lattice` → `back::rust::general::expr` is `lattice` → `general` under
//! `back::rust`), and then:
//! - between the crate's top-level modules it must follow [`STAGES`]: a module uses only modules
//!   of a lower stage (siblings of one stage do not use each other);
//! - under every other parent the sibling graph must be acyclic.
//!
//! Test files (`tests.rs` and files under a `tests/` folder, compiled only under `cfg(test)`)
//! may use anything and are skipped. `cargo test -p faac-dsl --test it layout -- --nocapture`
//! prints the top-level graph.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The top-level modules and their stages: a module may use only modules of a lower stage. The
/// crate root (`lib.rs`) is above all of them.
const STAGES: &[(&str, u32)] =
    &[("diag", 0), ("ir", 1), ("analysis", 2), ("front", 3), ("eval", 3), ("back", 3), ("testing", 4)];

type ModPath = Vec<String>;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir).expect("src is readable").flatten().collect();
    entries.sort_by_key(|e| e.path());
    for e in entries {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a source file (`src/front/fll.rs` → `front::fll`, `src/ir/mod.rs` →
/// `ir`, `src/lib.rs` → the root), and whether it is a test file.
fn module_of(src: &Path, file: &Path) -> (ModPath, bool) {
    let rel = file.strip_prefix(src).expect("under src");
    let mut parts: Vec<String> = rel.iter().map(|c| c.to_string_lossy().into_owned()).collect();
    let last = parts.pop().unwrap_or_default();
    let test = last == "tests.rs" || parts.iter().any(|p| p == "tests");
    match last.as_str() {
        "lib.rs" | "mod.rs" => {}
        name => parts.push(name.trim_end_matches(".rs").to_string()),
    }
    (parts, test)
}

/// The text without comments and string literals (so that doc links and generated-code
/// strings do not count as uses).
fn code_only(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            i += 2;
            while i + 1 < b.len() && !b[i..].starts_with(b"*/") {
                i += 1;
            }
            i += 2;
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
        } else if b[i] == b'\'' && i + 2 < b.len() && (b[i + 2] == b'\'' || b[i + 1] == b'\\') {
            // A char literal ('"', '\n', '\''); lifetimes ('a) are left alone.
            i += if b[i + 1] == b'\\' { 4 } else { 3 };
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    out
}

/// The code before an inline `#[cfg(test)] mod …` (compiled only under `cfg(test)`, which may use
/// anything).
fn without_inline_tests(code: &str) -> String {
    let mut at = 0;
    while let Some(i) = code[at..].find("#[cfg(test)]") {
        let i = at + i;
        if code[i + "#[cfg(test)]".len()..].trim_start().starts_with("mod ") {
            return code[..i].to_string();
        }
        at = i + 1;
    }
    code.to_string()
}

fn ident_at(s: &str, at: usize) -> Option<String> {
    let id: String = s[at..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
    (!id.is_empty()).then_some(id)
}

/// The paths that `code` names from the module `here`: `crate::…`, `super::…`, `self::…`,
/// each as far as it goes (`crate::a::b::C` → `[a, b, C]`), grouped imports expanded one level.
fn references(code: &str, here: &ModPath) -> Vec<ModPath> {
    let mut out = Vec::new();
    let starts = code
        .match_indices("crate::")
        .chain(code.match_indices("super::"))
        .chain(code.match_indices("self::"));
    for (start, _) in starts {
        let before = &code[..start];
        if before.ends_with("::")
            || before.ends_with(|c: char| c.is_ascii_alphanumeric() || c == '_' || c == '$')
        {
            continue; // the tail of a longer path (`super::super::x`), or another crate's name
        }
        let mut rest = &code[start..];
        let mut base = here.clone();
        if let Some(r) = rest.strip_prefix("crate::") {
            base.clear();
            rest = r;
        } else if let Some(r) = rest.strip_prefix("self::") {
            rest = r;
        } else {
            while let Some(r) = rest.strip_prefix("super::") {
                base.pop();
                rest = r;
            }
        }
        expand(base, rest, &mut out);
    }
    out
}

/// The paths named by `text` (what follows `prefix::`): `a::b::C`, or a group `{a::b, c::{d, e}}`
/// expanded, each as far as it goes.
fn expand(prefix: ModPath, text: &str, out: &mut Vec<ModPath>) {
    let mut p = prefix;
    let mut rest = text;
    loop {
        if let Some(group) = rest.strip_prefix('{') {
            for item in split_group(group) {
                expand(p.clone(), item.trim(), out);
            }
            return;
        }
        let Some(id) = ident_at(rest, 0) else { break };
        rest = &rest[id.len()..];
        p.push(id);
        match rest.strip_prefix("::") {
            Some(r) => rest = r,
            None => break,
        }
    }
    out.push(p);
}

/// The top-level items of a group's text (after its `{`), up to its matching `}`.
fn split_group(group: &str) -> Vec<&str> {
    let (mut depth, mut start, mut items) = (0usize, 0usize, Vec::new());
    for (i, c) in group.char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => {
                items.push(&group[start..i]);
                return items;
            }
            '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(&group[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    items.push(&group[start..]);
    items
}

/// The longest prefix of `p` that is a module of the crate.
fn module_prefix(p: &ModPath, modules: &BTreeSet<ModPath>) -> ModPath {
    let mut q = p.clone();
    while !q.is_empty() && !modules.contains(&q) {
        q.pop();
    }
    q
}

#[test]
fn modules_depend_only_downward_and_form_no_cycle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let parsed: Vec<(ModPath, bool, String)> = files
        .iter()
        .map(|f| {
            let (m, test) = module_of(&src, f);
            (m, test, without_inline_tests(&code_only(&std::fs::read_to_string(f).expect("readable"))))
        })
        .collect();
    let modules: BTreeSet<ModPath> = parsed.iter().map(|(m, _, _)| m.clone()).collect();
    // Edges between siblings: parent → (from, to) → an example of the use.
    let mut edges: BTreeMap<ModPath, BTreeMap<(String, String), String>> = BTreeMap::new();
    for (here, test, code) in &parsed {
        if *test {
            continue;
        }
        for r in references(code, here) {
            let target = module_prefix(&r, &modules);
            let common = here.iter().zip(&target).take_while(|(a, b)| a == b).count();
            if common == here.len() || common == target.len() {
                continue; // the module's own ancestor or descendant
            }
            let parent = here[..common].to_vec();
            let key = (here[common].clone(), target[common].clone());
            edges
                .entry(parent)
                .or_default()
                .entry(key)
                .or_insert_with(|| format!("{} uses {}", here.join("::"), r.join("::")));
        }
    }
    let mut failures = Vec::new();
    let stage = |m: &str| STAGES.iter().find(|(n, _)| *n == m).map(|&(_, s)| s);
    for m in modules.iter().filter(|m| m.len() == 1) {
        if stage(&m[0]).is_none() {
            failures.push(format!("top-level module `{}` has no declared stage in STAGES", m[0]));
        }
    }
    println!("top-level module graph (stage: module → what it uses):");
    let root = edges.get(&Vec::new()).cloned().unwrap_or_default();
    for &(name, s) in STAGES {
        let uses: Vec<&str> = root.keys().filter(|(f, _)| f == name).map(|(_, t)| t.as_str()).collect();
        println!("  {s}: {name} → {}", if uses.is_empty() { "-".to_string() } else { uses.join(", ") });
    }
    for ((from, to), example) in &root {
        match (stage(from), stage(to)) {
            (Some(a), Some(b)) if b < a => {}
            (Some(a), Some(b)) => {
                failures.push(format!("`{from}` (stage {a}) uses `{to}` (stage {b}): {example}"))
            }
            _ => {}
        }
    }
    for (parent, es) in &edges {
        if parent.is_empty() {
            continue;
        }
        // Depth-first search for a cycle among the siblings under `parent`.
        let mut adj: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
        for (f, t) in es.keys() {
            adj.entry(f.as_str()).or_default().push(t.as_str());
        }
        fn visit<'a>(
            n: &'a str,
            adj: &BTreeMap<&'a str, Vec<&'a str>>,
            state: &mut BTreeMap<&'a str, u8>,
            stack: &mut Vec<&'a str>,
        ) -> Option<Vec<&'a str>> {
            match state.get(n) {
                Some(2) => return None,
                Some(1) => {
                    let at = stack.iter().position(|x| *x == n).unwrap_or(0);
                    let mut cycle = stack[at..].to_vec();
                    cycle.push(n);
                    return Some(cycle);
                }
                _ => {}
            }
            state.insert(n, 1);
            stack.push(n);
            for &m in adj.get(n).map(Vec::as_slice).unwrap_or(&[]) {
                if let Some(c) = visit(m, adj, state, stack) {
                    return Some(c);
                }
            }
            stack.pop();
            state.insert(n, 2);
            None
        }
        let mut state = BTreeMap::new();
        for &n in adj.keys() {
            if let Some(cycle) = visit(n, &adj, &mut state, &mut Vec::new()) {
                let examples: Vec<&str> = cycle
                    .windows(2)
                    .filter_map(|w| es.get(&(w[0].to_string(), w[1].to_string())).map(String::as_str))
                    .collect();
                failures.push(format!(
                    "cycle under `{}`: {} ({})",
                    parent.join("::"),
                    cycle.join(" → "),
                    examples.join("; ")
                ));
                break;
            }
        }
    }
    assert!(failures.is_empty(), "module layout:\n{}", failures.join("\n"));
}

#[test]
fn the_reference_finder_reads_crate_super_self_and_groups() {
    let here: ModPath = vec!["back".into(), "rust".into(), "lattice".into()];
    let code = "use crate::ir::{System, Semantics};\nuse super::general::expr::E;\nlet x = self::inner::f();\nsuper::super::fz::write(s);\nuse crate::{a::b, c::{d, e::F}};";
    let got = references(&code_only(code), &here);
    let want: Vec<ModPath> = [
        vec!["ir", "System"],
        vec!["ir", "Semantics"],
        vec!["back", "rust", "general", "expr", "E"],
        vec!["back", "rust", "lattice", "inner", "f"],
        vec!["back", "fz", "write"],
        vec!["a", "b"],
        vec!["c", "d"],
        vec!["c", "e", "F"],
    ]
    .iter()
    .map(|p| p.iter().map(|s| s.to_string()).collect())
    .collect();
    for w in &want {
        assert!(got.contains(w), "{w:?} not found in {got:?}");
    }
    // Comments, strings and inline test modules do not count.
    assert!(references(&code_only("// crate::eval::x\nlet s = \"crate::eval\";"), &here).is_empty());
    let tests = without_inline_tests("use crate::ir::X;\n#[cfg(test)]\nmod tests { use crate::eval::Y; }");
    assert_eq!(references(&tests, &here), vec![vec!["ir".to_string(), "X".to_string()]]);
}
