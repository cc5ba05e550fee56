//! The study's stages and the check that they depend only downward.
//!
//! [`STAGES`] is the one table of the stages, bottom first. A module of the study may import
//! from its own stage and from the stages listed before it, never from one listed after it; the
//! modules of one stage import one another without a cycle; and the modules outside the study
//! that it draws and renders with (`crate::plot`, `crate::report`) import nothing from it.
//!
//! The check reads the source files (`src/study/**.rs`, `src/plot/**.rs`, `src/report/**.rs`),
//! parses each with `syn` and resolves every path that starts at `crate`, `super` or `self`:
//! `use` trees, paths in code and types, and such paths inside macro calls (`format!`,
//! `assert!`, …); a `pub(super)` visibility is not an import. A path names the deepest module
//! file it reaches. Run it with `cargo test -p faac-cli --lib study::stages`.

use std::path::{Path, PathBuf};

use proc_macro2::{TokenStream, TokenTree};
use syn::visit::Visit;

/// The study's stages, bottom first: the folder or file under `src/study/`, and what it holds.
pub const STAGES: [(&str, &str); 7] = [
    ("root", "`mod.rs` (declares the stages) and this check"),
    (
        "setup",
        "scenarios and setup: plant and scenario values, options, the controllers (`Bench`), provenance, \
         progress, shards",
    ),
    ("experiments", "the runs (Figs. 4–6, polishing pass, sweep, mechanisms scenarios) into one `Results`"),
    ("analysis", "claims, fairness, sensitivity, scenario map, demands, mechanism activity and coverage"),
    ("report", "the report's sections, its figures, the data files"),
    ("run", "`run.rs`: the driver, calling the stages in order"),
    ("merge", "`merge.rs`: `--shard K/N` and `faac study merge`, on top of the driver"),
];

/// The stage of a study module (`["study", "setup", "bench"]`): its index in [`STAGES`].
fn stage_of(module: &[String]) -> Option<usize> {
    let key = match module {
        [s] if s == "study" => "root",
        [s, top, ..] if s == "study" && top == "stages" => "root",
        [s, top, ..] if s == "study" => top.as_str(),
        _ => return None,
    };
    STAGES.iter().position(|(name, _)| *name == key)
}

/// One source file: its module path from the crate root and its text.
#[derive(Debug, Clone)]
pub struct Source {
    /// Module path, e.g. `["study", "setup", "bench"]`.
    pub module: Vec<String>,
    /// The file, for messages.
    pub file: String,
    /// Its text.
    pub text: String,
}

impl Source {
    /// A source of module `module` (`study::setup::bench`) with `text`, shown as `file`.
    pub fn new(module: &str, file: &str, text: &str) -> Self {
        Source {
            module: module.split("::").map(String::from).collect(),
            file: file.into(),
            text: text.into(),
        }
    }
}

/// Every `.rs` file under `src/<top>/` of this crate, as a module.
fn read_tree(src: &Path, top: &str) -> Vec<Source> {
    let mut out = Vec::new();
    let mut stack = vec![src.join(top)];
    if src.join(format!("{top}.rs")).is_file() {
        stack.clear();
        let text = std::fs::read_to_string(src.join(format!("{top}.rs"))).unwrap_or_default();
        out.push(Source::new(top, &format!("src/{top}.rs"), &text));
    }
    while let Some(dir) = stack.pop() {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(src).unwrap_or(&p).to_path_buf();
                let mut module: Vec<String> =
                    rel.with_extension("").iter().map(|c| c.to_string_lossy().into_owned()).collect();
                if module.last().is_some_and(|m| m == "mod") {
                    module.pop();
                }
                let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                out.push(Source { module, file: format!("src/{}", rel.display()), text });
            }
        }
    }
    out
}

/// The paths of one file that start at `crate`, `super` or `self`, each with the module it is
/// written in (inline `mod` blocks count).
struct Paths {
    scope: Vec<String>,
    found: Vec<(Vec<String>, Vec<String>)>,
}

impl Paths {
    fn push(&mut self, segments: Vec<String>) {
        if matches!(segments.first().map(String::as_str), Some("crate" | "super" | "self")) {
            self.found.push((self.scope.clone(), segments));
        }
    }

    fn use_tree(&mut self, prefix: &mut Vec<String>, tree: &syn::UseTree) {
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push(p.ident.to_string());
                self.use_tree(prefix, &p.tree);
                prefix.pop();
            }
            syn::UseTree::Name(n) => {
                let mut s = prefix.clone();
                if n.ident != "self" {
                    s.push(n.ident.to_string());
                }
                self.push(s);
            }
            syn::UseTree::Rename(r) => {
                let mut s = prefix.clone();
                s.push(r.ident.to_string());
                self.push(s);
            }
            syn::UseTree::Glob(_) => self.push(prefix.clone()),
            syn::UseTree::Group(g) => {
                for t in &g.items {
                    self.use_tree(prefix, t);
                }
            }
        }
    }

    /// The `crate :: a :: b …` and `super :: …` runs of a macro call's tokens, at every depth.
    fn tokens(&mut self, tokens: TokenStream) {
        let tokens: Vec<TokenTree> = tokens.into_iter().collect();
        let ident = |i: usize| match tokens.get(i) {
            Some(TokenTree::Ident(x)) => Some(x.to_string()),
            _ => None,
        };
        let colons = |i: usize| {
            [i, i + 1]
                .iter()
                .all(|&j| matches!(tokens.get(j), Some(TokenTree::Punct(p)) if p.as_char() == ':'))
        };
        let mut i = 0;
        while i < tokens.len() {
            if let TokenTree::Group(g) = &tokens[i] {
                self.tokens(g.stream());
            }
            match ident(i) {
                Some(first) if matches!(first.as_str(), "crate" | "super" | "self") && colons(i + 1) => {
                    let mut run = vec![first];
                    let mut j = i + 1;
                    while colons(j) {
                        let Some(next) = ident(j + 2) else { break };
                        run.push(next);
                        j += 3;
                    }
                    self.push(run);
                    i = j;
                }
                _ => i += 1,
            }
        }
    }
}

impl<'ast> Visit<'ast> for Paths {
    fn visit_item_mod(&mut self, m: &'ast syn::ItemMod) {
        self.scope.push(m.ident.to_string());
        syn::visit::visit_item_mod(self, m);
        self.scope.pop();
    }
    fn visit_item_use(&mut self, u: &'ast syn::ItemUse) {
        self.use_tree(&mut Vec::new(), &u.tree);
    }
    fn visit_path(&mut self, p: &'ast syn::Path) {
        self.push(p.segments.iter().map(|s| s.ident.to_string()).collect());
        syn::visit::visit_path(self, p);
    }
    fn visit_visibility(&mut self, _: &'ast syn::Visibility) {}
    fn visit_macro(&mut self, m: &'ast syn::Macro) {
        self.tokens(m.tokens.clone());
        syn::visit::visit_macro(self, m);
    }
}

/// The module path, from the crate root, that `segments` written in module `scope` names.
fn absolute(scope: &[String], segments: &[String]) -> Vec<String> {
    let mut at: Vec<String> = Vec::new();
    let mut rest = segments;
    if segments.first().is_some_and(|s| s == "crate") {
        rest = &segments[1..];
    } else {
        at = scope.to_vec();
        while let Some(first) = rest.first() {
            match first.as_str() {
                "self" => {}
                "super" => {
                    at.pop();
                }
                _ => break,
            }
            rest = &rest[1..];
        }
    }
    at.extend(rest.iter().cloned());
    at
}

/// An import of one module by another.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Edge {
    /// The importing file.
    pub file: String,
    /// Its module.
    pub from: Vec<String>,
    /// The path as written, e.g. `crate::study::report::Report`.
    pub path: String,
    /// The deepest module of `modules` the path names.
    pub to: Vec<String>,
}

/// Every path of `s` that names a module of `modules` other than its own.
fn edges_of(s: &Source, modules: &[Vec<String>]) -> Result<Vec<Edge>, String> {
    let file = syn::parse_file(&s.text).map_err(|e| format!("{}: does not parse: {e}", s.file))?;
    let mut v = Paths { scope: s.module.clone(), found: Vec::new() };
    v.visit_file(&file);
    let mut out: Vec<Edge> = Vec::new();
    for (scope, segments) in v.found {
        let abs = absolute(&scope, &segments);
        let Some(to) = modules.iter().filter(|m| abs.starts_with(m)).max_by_key(|m| m.len()) else {
            continue;
        };
        let edge =
            Edge { file: s.file.clone(), from: s.module.clone(), path: segments.join("::"), to: to.clone() };
        if *to != s.module && !out.contains(&edge) {
            out.push(edge);
        }
    }
    Ok(out)
}

fn name(module: &[String]) -> String {
    module.join("::")
}

/// Everything wrong with the stage direction of `study` (the study's files) and `below` (the
/// modules it draws and renders with, which must not import it): one message per fault,
/// naming the file and the import.
pub fn violations(study: &[Source], below: &[Source]) -> Vec<String> {
    let modules: Vec<Vec<String>> = study.iter().map(|s| s.module.clone()).collect();
    let mut out = Vec::new();
    let mut graph: Vec<Edge> = Vec::new();
    for s in study {
        let Some(from) = stage_of(&s.module) else {
            out.push(format!(
                "{}: module {} is in no stage of study::stages::STAGES",
                s.file,
                name(&s.module)
            ));
            continue;
        };
        match edges_of(s, &modules) {
            Err(e) => out.push(e),
            Ok(edges) => {
                for e in edges {
                    let to = stage_of(&e.to).unwrap_or(usize::MAX);
                    if to > from {
                        out.push(format!(
                            "{}: `{}` imports {} from stage `{}`, above its own stage `{}`",
                            e.file,
                            e.path,
                            name(&e.to),
                            STAGES.get(to).map_or("?", |s| s.0),
                            STAGES[from].0
                        ));
                    }
                    graph.push(e);
                }
            }
        }
    }
    out.extend(cycles(&modules, &graph));
    let study_root = vec![vec!["study".to_string()]];
    for s in below {
        match edges_of(s, &study_root) {
            Err(e) => out.push(e),
            Ok(edges) => out.extend(edges.into_iter().map(|e| {
                format!("{}: `{}` imports {} (the study), which lies above it", e.file, e.path, name(&e.to))
            })),
        }
    }
    out
}

/// One message per cycle of imports among `modules` (depth-first search; each cycle is named
/// once, from where the search first closes it).
fn cycles(modules: &[Vec<String>], graph: &[Edge]) -> Vec<String> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Open,
        Done,
    }
    fn visit<'a>(
        at: usize,
        modules: &[Vec<String>],
        graph: &'a [Edge],
        marks: &mut [Mark],
        path: &mut Vec<&'a Edge>,
        out: &mut Vec<String>,
    ) {
        marks[at] = Mark::Open;
        for e in graph.iter().filter(|e| e.from == modules[at]) {
            let Some(next) = modules.iter().position(|m| *m == e.to) else { continue };
            path.push(e);
            match marks[next] {
                Mark::Open => {
                    let start = path.iter().position(|p| p.from == modules[next]).unwrap_or(0);
                    let hops: Vec<String> =
                        path[start..].iter().map(|p| format!("{} (`{}`)", p.file, p.path)).collect();
                    out.push(format!(
                        "import cycle: {} → back to {}",
                        hops.join(" → "),
                        name(&modules[next])
                    ));
                }
                Mark::New => visit(next, modules, graph, marks, path, out),
                Mark::Done => {}
            }
            path.pop();
        }
        marks[at] = Mark::Done;
    }
    let mut marks = vec![Mark::New; modules.len()];
    let mut out = Vec::new();
    for i in 0..modules.len() {
        if marks[i] == Mark::New {
            visit(i, modules, graph, &mut marks, &mut Vec::new(), &mut out);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The crate's `src/`.
    fn src() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
    }

    #[test]
    fn the_study_depends_only_downward() {
        let study = read_tree(&src(), "study");
        assert!(study.len() > 10, "read {} files of src/study", study.len());
        let below: Vec<Source> = ["plot", "report"].iter().flat_map(|t| read_tree(&src(), t)).collect();
        assert!(!below.is_empty(), "src/plot and src/report");
        let v = violations(&study, &below);
        assert!(v.is_empty(), "the study's stages (study::stages::STAGES):\n{}", v.join("\n"));
    }

    #[test]
    fn every_stage_of_the_table_has_files() {
        let study = read_tree(&src(), "study");
        for (i, (stage, _)) in STAGES.iter().enumerate() {
            assert!(study.iter().any(|s| stage_of(&s.module) == Some(i)), "stage `{stage}` has no file");
        }
    }

    #[test]
    fn an_upward_import_a_cycle_and_a_stray_file_are_reported() {
        let study = [
            Source::new("study", "src/study/mod.rs", "pub mod setup;"),
            Source::new(
                "study::setup::a",
                "src/study/setup/a.rs",
                "use crate::study::report::R; pub struct A;",
            ),
            Source::new("study::report", "src/study/report/mod.rs", "pub struct R;"),
            Source::new(
                "study::analysis::x",
                "src/study/analysis/x.rs",
                "pub(super) fn f() { super::y::g(); } mod tests { use super::*; }",
            ),
            Source::new(
                "study::analysis::y",
                "src/study/analysis/y.rs",
                "pub fn g() { let _ = format!(\"{}\", crate::study::analysis::x::f()); }",
            ),
            Source::new("study::extras", "src/study/extras.rs", ""),
        ];
        let below = [Source::new("plot", "src/plot/mod.rs", "fn f() { crate::study::setup::a::A; }")];
        let v = violations(&study, &below);
        let has = |needle: &str| v.iter().any(|m| m.contains(needle));
        assert!(
            has("src/study/setup/a.rs: `crate::study::report::R` imports study::report from stage `report`"),
            "{v:#?}"
        );
        assert!(
            has("import cycle: src/study/analysis/x.rs (`super::y::g`) → src/study/analysis/y.rs"),
            "{v:#?}"
        );
        assert!(has("src/study/extras.rs: module study::extras is in no stage"), "{v:#?}");
        assert!(has("src/plot/mod.rs: `crate::study::setup::a::A` imports study"), "{v:#?}");
        assert_eq!(v.len(), 4, "pub(super) and `use super::*` in a test module are no imports: {v:#?}");
    }
}
