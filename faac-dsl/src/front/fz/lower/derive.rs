//! Derivation graphs: maps derived from maps, variants from variants, resolved depth first.

use super::error::{Derived, LowerError};
use super::{Lowerer, MAX_DERIVATION_DEPTH};
use crate::front::fz::ast::Ident;

/// Where a node of a derivation graph is in the depth-first resolution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Visit {
    /// Not reached yet.
    Todo,
    /// On the stack: reaching it again closes a cycle.
    Active,
    /// Resolved, successfully or not.
    Done(bool),
}

impl Lowerer {
    /// Reports a derivation cycle: the declarations on `stack` from index `j` on, closed by the
    /// reference `closing` back to `j`.
    fn derive_cycle(
        &mut self,
        kind: Derived,
        stack: &[usize],
        j: usize,
        name_of: impl Fn(usize) -> Option<String>,
        closing: &Ident,
    ) {
        let start = stack.iter().position(|&k| k == j).unwrap_or(0);
        let mut names: Vec<String> =
            stack.get(start..).unwrap_or(&[]).iter().filter_map(|&k| name_of(k)).collect();
        names.push(closing.name.clone());
        self.report(LowerError::DeriveCycle { kind, names, span: closing.span.clone() });
    }

    /// One node of a derivation graph (a map derived from a map, a variant from a variant),
    /// resolved depth first: a node already done returns its result, a node on the stack is a
    /// cycle (reported by [`Self::find_base`]), a chain deeper than the limit is an error;
    /// otherwise `body` resolves the node (recursing into its base) with the node on the stack.
    pub(super) fn resolve_node(
        &mut self,
        i: usize,
        name: &Ident,
        kind: Derived,
        state: &mut [Visit],
        stack: &mut Vec<usize>,
        body: impl FnOnce(&mut Self, &mut [Visit], &mut Vec<usize>) -> bool,
    ) -> bool {
        match state.get(i) {
            Some(Visit::Done(ok)) => return *ok,
            Some(Visit::Active) => return false,
            _ => {}
        }
        if self.too_deep(stack.len(), name, kind) {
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
        kind: Derived,
        base: &Ident,
        found: Option<usize>,
        state: &[Visit],
        stack: &[usize],
        count: usize,
        name_of: impl Fn(usize) -> Option<String>,
    ) -> Option<usize> {
        match found {
            None => {
                self.unknown(kind.base_kind(), base, (0..count).filter_map(&name_of));
                None
            }
            Some(j) if state.get(j) == Some(&Visit::Active) => {
                self.derive_cycle(kind, stack, j, name_of, base);
                None
            }
            Some(j) => Some(j),
        }
    }

    /// Reports a derivation chain longer than [`MAX_DERIVATION_DEPTH`].
    fn too_deep(&mut self, depth: usize, name: &Ident, kind: Derived) -> bool {
        if depth < MAX_DERIVATION_DEPTH {
            return false;
        }
        self.report(LowerError::DeriveTooDeep { kind, name: name.name.clone(), span: name.span.clone() });
        true
    }
}
