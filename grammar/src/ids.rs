//! Node ids: every node with an [`AstId`] numbered `0, 1, 2, ...` in one preorder walk of its
//! module ([`Structural::walk_mut`], which the AST's exhaustive field lists generate, so a
//! new node with an id cannot be skipped). The parser numbers what it parses and
//! [`crate::build::module`] what it builds; a tree edited afterwards is renumbered with
//! [`Module::number_nodes`]. The walk depends on the tree's shape only, never on spans, so a
//! built module and the parse of its printout get the same ids.

use crate::ast::{AstId, Module};
use crate::equiv::{Structural, VisitMut};

struct Numbering {
    next: u32,
}

impl VisitMut for Numbering {
    fn id(&mut self, id: &mut AstId) {
        *id = AstId(self.next);
        // A module has fewer nodes than source bytes (spans are u32), so this cannot wrap;
        // saturate anyway rather than hand out ids twice.
        self.next = self.next.saturating_add(1);
    }
}

impl Module {
    /// Numbers every node in preorder from 0 (error nodes' partial trees included) and
    /// returns how many there are: ids are `0..count`.
    pub fn number_nodes(&mut self) -> usize {
        let mut n = Numbering { next: 0 };
        self.walk_mut(&mut n);
        n.next as usize
    }
}

#[cfg(test)]
mod tests {
    use crate::ast::*;
    use crate::equiv::{Structural, VisitMut};

    struct Ids(Vec<AstId>);

    impl VisitMut for Ids {
        fn id(&mut self, id: &mut AstId) {
            self.0.push(*id);
        }
    }

    fn ids(m: &mut Module) -> Vec<AstId> {
        let mut v = Ids(Vec::new());
        m.walk_mut(&mut v);
        v.0
    }

    #[test]
    fn parsed_nodes_are_numbered_in_preorder_and_renumbering_changes_nothing() {
        let mut m =
            crate::parse("trp w(S: State) -> Action { go_fwd :- p(S, _), f(S) <= 1 m, not q(S). }")
                .module;
        let first = ids(&mut m);
        let expected: Vec<AstId> = (0..first.len() as u32).map(AstId).collect();
        assert_eq!(first, expected);
        assert_eq!(m.number_nodes(), first.len());
        assert_eq!(ids(&mut m), first);
        // The item comes first, its rule before the rule's literals.
        let item = &m.items[0];
        let ItemKind::Trp(t) = &item.kind else {
            panic!("a trp")
        };
        assert_eq!(item.id, AstId(0));
        assert!(t.rules[0].id < t.rules[0].kind_literals()[0].id());
    }

    impl TrpRule {
        fn kind_literals(&self) -> &[Literal] {
            match &self.kind {
                TrpRuleKind::Goal { condition } | TrpRuleKind::Action { condition, .. } => {
                    condition
                }
            }
        }
    }
}
