//! The semantic model: what checking found, kept for the tools that read it after `trp check`
//! (the learners, `trp diff`, a language server) so none of them re-derives it.
//!
//! [`Semantics`] holds the checked trees ([`Loaded`]), every definition and scope
//! ([`Symbols`]), what every name means and the type of every term ([`Resolutions`]), and the
//! checked `learn` blocks ([`Bias`]). Every table is keyed by [`NodeId`]: a module and the
//! node's [`AstId`], the number the parser (or the builder) gave it in one walk of the tree,
//! never its span, so the nodes of a tree built in memory, whose spans are all empty, are
//! told apart, and a tree built with `trp_grammar::build` and checked with
//! [`crate::check_module`] is read with its own ids. Lookups go both ways: [`Semantics::span`]
//! from an id to its file and span, [`Semantics::node_at`] from a byte offset to the innermost
//! node there and [`Semantics::name_at`] from a token's span to its name (hover,
//! go-to-definition, highlighting).
//!
//! The node table (kinds, spans, parents) is built on first use, so `trp check` does not pay
//! for it; what names mean and the types of terms are looked up by id directly.

use crate::bias::Bias;
use crate::diagnostics::FileId;
use crate::load::{Loaded, ModuleId};
use crate::symbols::{CheckedType, DefId, Symbols};
use crate::types::{Res, Resolutions};
use std::collections::HashMap;
use std::sync::OnceLock;
use trp_grammar::ast::{
    ActionRef, AstId, GrammarSymbol, Ident, ItemKind, LearnEntryKind, Literal, Module, PredBody,
    Span, Term, TrpRuleKind, UseNames,
};

/// A node of a checked tree: its module and its id there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId {
    pub module: ModuleId,
    pub node: AstId,
}

impl NodeId {
    pub fn new(module: ModuleId, node: AstId) -> Self {
        NodeId { module, node }
    }
}

/// What a node is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NodeKind {
    /// A top-level item (`use`, `enum`, `pred`, `concept`, `trp`, `learn`).
    Item,
    /// A parameter of a predicate, concept or TRP.
    Param,
    /// A TRP rule, concept rule or predicate clause.
    Rule,
    /// One literal of a condition.
    Literal,
    /// A term: variable, `_`, number, constant or call (a variable's or constant's id is its
    /// name's).
    Term,
    /// A name that is defined or refers to something: a definition's name, a called
    /// predicate, an action, an imported name, a `learn` target or mode declaration.
    Name,
    /// A type as written (`State`, `Zone`).
    Type,
    /// One entry of a `learn` block.
    LearnEntry,
}

/// One node of the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Node {
    pub id: AstId,
    pub kind: NodeKind,
    /// Empty for nodes of a tree built in memory.
    pub span: Span,
    /// The enclosing node (`None` for items).
    pub parent: Option<AstId>,
    /// How many nodes enclose it (0 for items).
    pub depth: u32,
}

/// One module's node table.
#[derive(Debug, Clone, Default)]
struct Table {
    /// In preorder.
    nodes: Vec<Node>,
    /// Position in `nodes` of each id (`u32::MAX`: no node of the table has it).
    position: Vec<u32>,
    /// Names and terms by span (non-empty spans only), for token lookups.
    by_span: HashMap<Span, AstId>,
}

/// The semantic model of one compilation (see the module docs).
#[derive(Debug, Clone)]
pub struct Semantics {
    /// Every module read, with its tree (`nav` included).
    pub loaded: Loaded,
    pub symbols: Symbols,
    /// The checked `learn` blocks, in module and item order.
    pub biases: Vec<Bias>,
    resolutions: Resolutions,
    tables: OnceLock<Vec<Table>>,
}

impl Semantics {
    pub(crate) fn new(
        loaded: Loaded,
        symbols: Symbols,
        resolutions: Resolutions,
        biases: Vec<Bias>,
    ) -> Self {
        Semantics {
            loaded,
            symbols,
            biases,
            resolutions,
            tables: OnceLock::new(),
        }
    }

    /// Name resolution's raw results (keyed by [`NodeId`]; the lookups below read them).
    pub fn resolutions(&self) -> &Resolutions {
        &self.resolutions
    }

    fn tables(&self) -> &Vec<Table> {
        self.tables
            .get_or_init(|| self.loaded.modules.iter().map(|m| table(&m.ast)).collect())
    }

    fn table(&self, module: ModuleId) -> Option<&Table> {
        self.tables().get(module)
    }

    /// Every node of `module`, in preorder.
    pub fn nodes(&self, module: ModuleId) -> &[Node] {
        self.table(module).map_or(&[], |t| t.nodes.as_slice())
    }

    pub fn node(&self, id: NodeId) -> Option<&Node> {
        let t = self.table(id.module)?;
        let at = *t.position.get(id.node.index())?;
        t.nodes.get(at as usize)
    }

    /// The module read from `file`.
    pub fn module_of_file(&self, file: FileId) -> Option<ModuleId> {
        self.loaded.modules.iter().position(|m| m.file == file)
    }

    /// Where a node is: its file and span.
    pub fn span(&self, id: NodeId) -> Option<(FileId, Span)> {
        let node = self.node(id)?;
        Some((self.loaded.modules.get(id.module)?.file, node.span))
    }

    /// The innermost node of `file` whose span contains byte `offset` (a node ending at
    /// `offset` counts, so the cursor just after a name finds it).
    pub fn node_at(&self, file: FileId, offset: usize) -> Option<NodeId> {
        let module = self.module_of_file(file)?;
        let mut best: Option<(usize, u32, AstId)> = None;
        for n in self.nodes(module) {
            let (start, end) = (n.span.start as usize, n.span.end as usize);
            if start <= offset && offset <= end && end > start {
                let len = end - start;
                // On equal length (a variable and its name) the deeper node wins.
                if best.is_none_or(|(l, d, _)| len < l || (len == l && n.depth >= d)) {
                    best = Some((len, n.depth, n.id));
                }
            }
        }
        best.map(|(_, _, node)| NodeId { module, node })
    }

    /// The name or term of `module` whose span is exactly `span` (a token's): what an editor
    /// asks of each name it highlights.
    pub fn name_at(&self, module: ModuleId, span: Span) -> Option<NodeId> {
        let node = *self.table(module)?.by_span.get(&span)?;
        Some(NodeId { module, node })
    }

    /// What a name or constant means (a definition, an action, a Boolean, an enum value).
    pub fn resolution(&self, id: NodeId) -> Option<Res> {
        self.resolutions.get(id)
    }

    /// The definition a name refers to.
    pub fn definition(&self, id: NodeId) -> Option<DefId> {
        match self.resolution(id)? {
            Res::Def(d) | Res::Variant(d, _) => Some(d),
            _ => None,
        }
    }

    /// The node of a definition's name (go-to-definition's target).
    pub fn definition_node(&self, def: DefId) -> Option<NodeId> {
        let d = self.symbols.defs.get(def.index())?;
        Some(NodeId {
            module: d.module,
            node: d.name_id,
        })
    }

    /// Every name that refers to `def`, in module and source order.
    pub fn references(&self, def: DefId) -> Vec<NodeId> {
        let mut out: Vec<NodeId> = self
            .resolutions
            .names
            .iter()
            .filter(|(_, r)| matches!(r, Res::Def(d) if *d == def))
            .map(|(id, _)| *id)
            .collect();
        // Ids are numbered in preorder, which is source order.
        out.sort_unstable();
        out
    }

    /// The checked type of a term (its unit is its type: `Meters`, `Radians`, `Real`).
    pub fn type_of(&self, id: NodeId) -> Option<CheckedType> {
        self.resolutions.type_of(id)
    }

    /// The checked bias of the `learn` block that is item `item` of `module`.
    pub fn bias(&self, module: ModuleId, item: usize) -> Option<&Bias> {
        self.biases
            .iter()
            .find(|b| b.module == module && b.item == item)
    }
}

/// The node table of a tree: a preorder walk that visits every child in source order.
fn table(module: &Module) -> Table {
    let mut n = Numbering { nodes: Vec::new() };
    for item in &module.items {
        let at = n.push(NodeKind::Item, item.id, item.span, None);
        match &item.kind {
            ItemKind::Use(u) => {
                if let UseNames::Names(names) = &u.names {
                    for name in names {
                        n.name(NodeKind::Name, name, at);
                    }
                }
            }
            ItemKind::Enum(e) => {
                n.name(NodeKind::Name, &e.name, at);
                for v in &e.variants {
                    n.name(NodeKind::Name, &v.name, at);
                }
            }
            ItemKind::Pred(p) => {
                n.name(NodeKind::Name, &p.name, at);
                n.params(&p.params, at);
                if let Some(r) = &p.result {
                    n.name(NodeKind::Type, &r.name, at);
                }
                if let PredBody::Clauses { clauses, .. } = &p.body {
                    for c in clauses {
                        let rule = n.push(NodeKind::Rule, c.id, c.span, Some(at));
                        n.name(NodeKind::Name, &c.head, rule);
                        for t in c.args.iter().chain(&c.result) {
                            n.term(t, rule);
                        }
                        n.literals(&c.body, rule);
                    }
                }
            }
            ItemKind::Concept(c) => {
                n.name(NodeKind::Name, &c.name, at);
                n.params(&c.params, at);
                n.name(NodeKind::Type, &c.result.name, at);
                for r in &c.rules {
                    let rule = n.push(NodeKind::Rule, r.id, r.span, Some(at));
                    n.term(&r.value, rule);
                    n.literals(&r.body, rule);
                }
            }
            ItemKind::Trp(t) => {
                n.name(NodeKind::Name, &t.name, at);
                n.params(&t.params, at);
                n.name(NodeKind::Type, &t.result.name, at);
                for r in &t.rules {
                    let rule = n.push(NodeKind::Rule, r.id, r.span, Some(at));
                    match &r.kind {
                        TrpRuleKind::Goal { condition } => n.literals(condition, rule),
                        TrpRuleKind::Action { action, condition } => {
                            n.action(action, rule);
                            n.literals(condition, rule);
                        }
                    }
                }
            }
            ItemKind::Learn(l) => {
                n.name(NodeKind::Name, &l.target, at);
                for e in &l.entries {
                    let entry = n.push(NodeKind::LearnEntry, e.id, e.span, Some(at));
                    match &e.kind {
                        LearnEntryKind::Head(m) | LearnEntryKind::Body(m) => {
                            n.name(NodeKind::Name, &m.name, entry);
                            for a in m.args.iter().chain(&m.result) {
                                n.name(NodeKind::Type, &a.ty.name, entry);
                            }
                        }
                        LearnEntryKind::Compare(types) => {
                            for t in types {
                                n.name(NodeKind::Type, &t.name, entry);
                            }
                        }
                        LearnEntryKind::Set(settings) => {
                            for s in settings {
                                n.name(NodeKind::Name, &s.name, entry);
                                n.term(&s.value, entry);
                            }
                        }
                    }
                }
            }
            ItemKind::Grammar(g) => {
                n.name(NodeKind::Name, &g.name, at);
                for r in &g.rules {
                    let rule = n.push(NodeKind::Rule, r.id, r.span, Some(at));
                    n.name(NodeKind::Name, &r.head, rule);
                    for s in &r.body {
                        match s {
                            GrammarSymbol::NonTerminal(name) => {
                                n.name(NodeKind::Name, name, rule);
                            }
                            GrammarSymbol::Terminal {
                                trp,
                                action,
                                span,
                                id,
                            } => {
                                let t = n.push(NodeKind::Term, *id, *span, Some(rule));
                                n.name(NodeKind::Name, trp, t);
                                n.name(NodeKind::Name, action, t);
                            }
                        }
                    }
                }
            }
        }
    }
    // Ids are `0..count` (`Module::number_nodes`); an unnumbered node is in no lookup.
    let numbered = |node: &&Node| node.id != AstId::DUMMY;
    let count = n
        .nodes
        .iter()
        .filter(numbered)
        .map(|node| node.id.index() + 1)
        .max()
        .unwrap_or(0);
    let mut position = vec![u32::MAX; count];
    let mut by_span = HashMap::new();
    for (at, node) in n.nodes.iter().enumerate() {
        if let Some(p) = position.get_mut(node.id.index()) {
            *p = at as u32;
        }
        // Later (deeper) nodes win: a call's name over nothing, a variable's term over its
        // name (they share the id anyway).
        if node.id != AstId::DUMMY
            && matches!(node.kind, NodeKind::Name | NodeKind::Term)
            && node.span.end > node.span.start
        {
            by_span.insert(node.span, node.id);
        }
    }
    Table {
        nodes: n.nodes,
        position,
        by_span,
    }
}

struct Numbering {
    nodes: Vec<Node>,
}

/// A pushed node, as the parent of the next ones.
#[derive(Clone, Copy)]
struct At {
    id: AstId,
    depth: u32,
}

impl Numbering {
    fn push(&mut self, kind: NodeKind, id: AstId, span: Span, parent: Option<At>) -> At {
        let depth = parent.map_or(0, |p| p.depth + 1);
        self.nodes.push(Node {
            id,
            kind,
            span,
            parent: parent.map(|p| p.id),
            depth,
        });
        At { id, depth }
    }

    fn name(&mut self, kind: NodeKind, name: &Ident, parent: At) {
        self.push(kind, name.id, name.span, Some(parent));
    }

    fn params(&mut self, params: &[trp_grammar::ast::Param], parent: At) {
        for p in params {
            let at = self.push(NodeKind::Param, p.id, p.span, Some(parent));
            self.name(NodeKind::Type, &p.ty.name, at);
        }
    }

    fn action(&mut self, a: &ActionRef, parent: At) {
        self.name(NodeKind::Name, &a.name, parent);
        for t in a.args.iter().flatten() {
            self.term(t, parent);
        }
    }

    fn literals(&mut self, lits: &[Literal], parent: At) {
        // Explicit stack: nesting is bounded by the parser, but a walk never recurses on data.
        let mut stack: Vec<(&Literal, At)> = lits.iter().rev().map(|l| (l, parent)).collect();
        while let Some((lit, parent)) = stack.pop() {
            let at = self.push(NodeKind::Literal, lit.id(), lit.span(), Some(parent));
            match lit {
                Literal::Call { name, args, .. } => {
                    self.name(NodeKind::Name, name, at);
                    for t in args {
                        self.term(t, at);
                    }
                }
                Literal::Compare { lhs, rhs, .. } => {
                    self.term(lhs, at);
                    self.term(rhs, at);
                }
                Literal::Not { body, .. } => {
                    stack.extend(body.iter().rev().map(|l| (l, at)));
                }
            }
        }
    }

    fn term(&mut self, t: &Term, parent: At) {
        let mut stack = vec![(t, parent)];
        while let Some((t, parent)) = stack.pop() {
            let at = self.push(NodeKind::Term, t.id(), t.span(), Some(parent));
            if let Term::Call { name, args, .. } = t {
                self.name(NodeKind::Name, name, at);
                stack.extend(args.iter().rev().map(|a| (a, at)));
            }
        }
    }
}
