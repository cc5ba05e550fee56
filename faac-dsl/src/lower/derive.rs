//! Derivation graphs: maps derived from maps, variants from variants, resolved depth first.

use super::{near_names, Lowerer, MAX_DERIVATION_DEPTH};
use crate::ast::Ident;
use crate::diag::Diagnostic;

impl Lowerer {
    /// Reports a derivation from an unknown declaration (`map b : nope`, `variant b : nope`).
    pub(super) fn unknown_base<'n>(
        &mut self,
        code: &'static str,
        kind: &str,
        base: &Ident,
        known: impl Iterator<Item = &'n str>,
    ) {
        let hint = near_names(kind, known);
        let d = Diagnostic::error(
            code,
            format!("unknown {kind} `{}`", base.name),
            base.span.clone(),
            format!("no such {kind}"),
        )
        .with_hint(hint);
        self.err(d);
    }

    /// Reports a derivation cycle: the declarations on `stack` from index `j` on, closed by the
    /// reference `closing` back to `j`.
    pub(super) fn derive_cycle(
        &mut self,
        kinds: &str,
        stack: &[usize],
        j: usize,
        name_of: impl Fn(usize) -> Option<String>,
        closing: &Ident,
        hint: &str,
    ) {
        let start = stack.iter().position(|&k| k == j).unwrap_or(0);
        let mut names: Vec<String> =
            stack.get(start..).unwrap_or(&[]).iter().filter_map(|&k| name_of(k)).collect();
        names.push(closing.name.clone());
        let d = Diagnostic::error(
            "derive-cycle",
            format!("{kinds} derive from each other in a cycle: {}", names.join(" -> ")),
            closing.span.clone(),
            "closes the cycle",
        )
        .with_hint(hint);
        self.err(d);
    }

    /// One node of a derivation graph (a map derived from a map, a variant from a variant),
    /// resolved depth first: a node already done returns its result, a node on the stack is a
    /// cycle (reported by [`Self::find_base`]), a chain deeper than the limit is an error;
    /// otherwise `body` resolves the node (recursing into its base) with the node on the stack.
    pub(super) fn resolve_node(
        &mut self,
        i: usize,
        name: &Ident,
        kind: &Derivation,
        state: &mut [Visit],
        stack: &mut Vec<usize>,
        body: impl FnOnce(&mut Self, &mut [Visit], &mut Vec<usize>) -> bool,
    ) -> bool {
        match state.get(i) {
            Some(Visit::Done(ok)) => return *ok,
            Some(Visit::Active) => return false,
            _ => {}
        }
        if self.too_deep(stack.len(), name, kind.kind) {
            state[i] = Visit::Done(false);
            return false;
        }
        state[i] = Visit::Active;
        stack.push(i);
        let ok = body(self, state, stack);
        stack.pop();
        state[i] = Visit::Done(ok);
        ok
    }

    /// The base `base` of a derived node, found at `found` among `count` declarations named by
    /// `name_of`: reports an unknown base or a cycle (the base is on the stack) and returns `None`
    /// then, else the base's index.
    #[allow(clippy::too_many_arguments, reason = "one call per derivation kind, all by name")]
    pub(super) fn find_base(
        &mut self,
        kind: &Derivation,
        base: &Ident,
        found: Option<usize>,
        state: &[Visit],
        stack: &[usize],
        count: usize,
        name_of: impl Fn(usize) -> Option<String>,
    ) -> Option<usize> {
        match found {
            None => {
                let known: Vec<String> = (0..count).filter_map(&name_of).collect();
                self.unknown_base(kind.unknown_code, kind.kind, base, known.iter().map(String::as_str));
                None
            }
            Some(j) if state.get(j) == Some(&Visit::Active) => {
                self.derive_cycle(kind.plural, stack, j, name_of, base, kind.cycle_hint);
                None
            }
            Some(j) => Some(j),
        }
    }

    /// Reports a derivation chain longer than [`MAX_DERIVATION_DEPTH`].
    pub(super) fn too_deep(&mut self, depth: usize, name: &Ident, kind: &str) -> bool {
        if depth < MAX_DERIVATION_DEPTH {
            return false;
        }
        let d = Diagnostic::error(
            "derive-too-deep",
            format!("{kind} `{}` is derived through more than {MAX_DERIVATION_DEPTH} levels", name.name),
            name.span.clone(),
            "too deep",
        )
        .with_hint(format!("derive this {kind} from one nearer the root of the chain"));
        self.err(d);
        true
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Visit {
    Todo,
    Active,
    Done(bool),
}

/// What differs between the two derivation graphs: names and hints of their diagnostics.
pub(super) struct Derivation {
    kind: &'static str,
    plural: &'static str,
    unknown_code: &'static str,
    cycle_hint: &'static str,
}

pub(super) const MAP_DERIVATION: Derivation = Derivation {
    kind: "map",
    plural: "maps",
    unknown_code: "unknown-map",
    cycle_hint: "a derived map must start from a map with its own rule table",
};

pub(super) const VARIANT_DERIVATION: Derivation = Derivation {
    kind: "variant",
    plural: "variants",
    unknown_code: "unknown-variant",
    cycle_hint: "one variant of the chain must start from nothing (no `: PARENT`)",
};
