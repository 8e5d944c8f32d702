//! The semantic model: what checking found, kept for the tools that read it after `trp check`
//! (the learners, `trp diff`, a language server) so none of them re-derives it.
//!
//! [`Semantics`] holds the checked trees ([`Loaded`]), every definition and scope
//! ([`Symbols`]), what every name means and the type of every term ([`Resolutions`]), and the
//! checked `learn` blocks ([`Bias`]). Its public keys are [`NodeId`]s: a node's position in a
//! fixed preorder walk of its module's tree (items, parameters, rules and clauses, literals,
//! terms, names), so a tree built in memory, whose spans are all empty, still gets one id per
//! node. Lookups go both ways: [`Semantics::span`] from an id to its file and span,
//! [`Semantics::node_at`] from a byte offset to the innermost node there (hover,
//! go-to-definition).
//!
//! The node table is built on first use, so `trp check` does not pay for it.

use crate::bias::Bias;
use crate::diagnostics::FileId;
use crate::load::{Loaded, ModuleId};
use crate::symbols::{CheckedType, DefId, Symbols};
use crate::types::{Res, Resolutions};
use std::sync::OnceLock;
use trp_grammar::ast::{
    ActionRef, GrammarSymbol, ItemKind, LearnEntryKind, Literal, Module, PredBody, Span, Term,
    TrpRuleKind, UseNames,
};

/// A node of a checked tree: its module and its index in the module's preorder walk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId {
    pub module: ModuleId,
    pub index: u32,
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
    /// A term: variable, `_`, number, constant or call.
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
    pub kind: NodeKind,
    /// Empty for nodes of a tree built in memory.
    pub span: Span,
    /// The enclosing node (`None` for items).
    pub parent: Option<u32>,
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
    nodes: OnceLock<Vec<Vec<Node>>>,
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
            nodes: OnceLock::new(),
        }
    }

    /// Name resolution's raw results (keyed by module and span; prefer the lookups by node).
    pub fn resolutions(&self) -> &Resolutions {
        &self.resolutions
    }

    fn tables(&self) -> &Vec<Vec<Node>> {
        self.nodes
            .get_or_init(|| self.loaded.modules.iter().map(|m| number(&m.ast)).collect())
    }

    /// Every node of `module`, in preorder (index `i` is `NodeId { module, index: i }`).
    pub fn nodes(&self, module: ModuleId) -> &[Node] {
        self.tables().get(module).map_or(&[], Vec::as_slice)
    }

    pub fn node(&self, id: NodeId) -> Option<&Node> {
        self.nodes(id.module).get(id.index as usize)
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
        let mut best: Option<(usize, u32)> = None;
        for (i, n) in self.nodes(module).iter().enumerate() {
            let (start, end) = (n.span.start as usize, n.span.end as usize);
            if start <= offset && offset <= end && end > start {
                let len = end - start;
                // Later nodes in preorder are deeper: on equal length prefer them.
                if best.is_none_or(|(l, _)| len <= l) {
                    best = Some((len, i as u32));
                }
            }
        }
        best.map(|(_, index)| NodeId { module, index })
    }

    /// What a name or constant means (a definition, an action, a Boolean, an enum value).
    pub fn resolution(&self, id: NodeId) -> Option<Res> {
        let node = self.node(id)?;
        self.resolutions.get(id.module, node.span)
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
        let index = self
            .nodes(d.module)
            .iter()
            .position(|n| n.kind == NodeKind::Name && n.span == d.span)?;
        Some(NodeId {
            module: d.module,
            index: index as u32,
        })
    }

    /// Every name that refers to `def`, in module and source order.
    pub fn references(&self, def: DefId) -> Vec<NodeId> {
        let mut out = Vec::new();
        for (module, nodes) in self.tables().iter().enumerate() {
            for (i, n) in nodes.iter().enumerate() {
                if n.kind == NodeKind::Name
                    && matches!(self.resolutions.get(module, n.span), Some(Res::Def(d)) if d == def)
                {
                    out.push(NodeId {
                        module,
                        index: i as u32,
                    });
                }
            }
        }
        out
    }

    /// The checked type of a term (its unit is its type: `Meters`, `Radians`, `Real`).
    pub fn type_of(&self, id: NodeId) -> Option<CheckedType> {
        let node = self.node(id)?;
        if node.kind != NodeKind::Term {
            return None;
        }
        self.resolutions
            .term_types
            .get(&(id.module, node.span))
            .copied()
    }

    /// The checked bias of the `learn` block that is item `item` of `module`.
    pub fn bias(&self, module: ModuleId, item: usize) -> Option<&Bias> {
        self.biases
            .iter()
            .find(|b| b.module == module && b.item == item)
    }
}

/// The node table of a tree: a preorder walk that visits every child in source order.
fn number(module: &Module) -> Vec<Node> {
    let mut n = Numbering { nodes: Vec::new() };
    for item in &module.items {
        let at = n.push(NodeKind::Item, item.span, None);
        match &item.kind {
            ItemKind::Use(u) => {
                if let UseNames::Names(names) = &u.names {
                    for name in names {
                        n.push(NodeKind::Name, name.span, Some(at));
                    }
                }
            }
            ItemKind::Enum(e) => {
                n.push(NodeKind::Name, e.name.span, Some(at));
                for v in &e.variants {
                    n.push(NodeKind::Name, v.name.span, Some(at));
                }
            }
            ItemKind::Pred(p) => {
                n.push(NodeKind::Name, p.name.span, Some(at));
                n.params(&p.params, at);
                if let Some(r) = &p.result {
                    n.push(NodeKind::Type, r.name.span, Some(at));
                }
                if let PredBody::Clauses { clauses, .. } = &p.body {
                    for c in clauses {
                        let rule = n.push(NodeKind::Rule, c.span, Some(at));
                        n.push(NodeKind::Name, c.head.span, Some(rule));
                        for t in c.args.iter().chain(&c.result) {
                            n.term(t, rule);
                        }
                        n.literals(&c.body, rule);
                    }
                }
            }
            ItemKind::Concept(c) => {
                n.push(NodeKind::Name, c.name.span, Some(at));
                n.params(&c.params, at);
                n.push(NodeKind::Type, c.result.name.span, Some(at));
                for r in &c.rules {
                    let rule = n.push(NodeKind::Rule, r.span, Some(at));
                    n.term(&r.value, rule);
                    n.literals(&r.body, rule);
                }
            }
            ItemKind::Trp(t) => {
                n.push(NodeKind::Name, t.name.span, Some(at));
                n.params(&t.params, at);
                n.push(NodeKind::Type, t.result.name.span, Some(at));
                for r in &t.rules {
                    let rule = n.push(NodeKind::Rule, r.span, Some(at));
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
                n.push(NodeKind::Name, l.target.span, Some(at));
                for e in &l.entries {
                    let entry = n.push(NodeKind::LearnEntry, e.span, Some(at));
                    match &e.kind {
                        LearnEntryKind::Head(m) | LearnEntryKind::Body(m) => {
                            n.push(NodeKind::Name, m.name.span, Some(entry));
                            for a in m.args.iter().chain(&m.result) {
                                n.push(NodeKind::Type, a.ty.name.span, Some(entry));
                            }
                        }
                        LearnEntryKind::Compare(types) => {
                            for t in types {
                                n.push(NodeKind::Type, t.name.span, Some(entry));
                            }
                        }
                        LearnEntryKind::Set(settings) => {
                            for s in settings {
                                n.push(NodeKind::Name, s.name.span, Some(entry));
                                n.term(&s.value, entry);
                            }
                        }
                    }
                }
            }
            ItemKind::Grammar(g) => {
                n.push(NodeKind::Name, g.name.span, Some(at));
                for r in &g.rules {
                    let rule = n.push(NodeKind::Rule, r.span, Some(at));
                    n.push(NodeKind::Name, r.head.span, Some(rule));
                    for s in &r.body {
                        match s {
                            GrammarSymbol::NonTerminal(name) => {
                                n.push(NodeKind::Name, name.span, Some(rule));
                            }
                            GrammarSymbol::Terminal { trp, action, span } => {
                                let t = n.push(NodeKind::Term, *span, Some(rule));
                                n.push(NodeKind::Name, trp.span, Some(t));
                                n.push(NodeKind::Name, action.span, Some(t));
                            }
                        }
                    }
                }
            }
        }
    }
    n.nodes
}

struct Numbering {
    nodes: Vec<Node>,
}

impl Numbering {
    fn push(&mut self, kind: NodeKind, span: Span, parent: Option<u32>) -> u32 {
        self.nodes.push(Node { kind, span, parent });
        (self.nodes.len() - 1) as u32
    }

    fn params(&mut self, params: &[trp_grammar::ast::Param], parent: u32) {
        for p in params {
            let at = self.push(NodeKind::Param, p.span, Some(parent));
            self.push(NodeKind::Type, p.ty.name.span, Some(at));
        }
    }

    fn action(&mut self, a: &ActionRef, parent: u32) {
        self.push(NodeKind::Name, a.name.span, Some(parent));
        for t in a.args.iter().flatten() {
            self.term(t, parent);
        }
    }

    fn literals(&mut self, lits: &[Literal], parent: u32) {
        // Explicit stack: nesting is bounded by the parser, but a walk never recurses on data.
        let mut stack: Vec<(&Literal, u32)> = lits.iter().rev().map(|l| (l, parent)).collect();
        while let Some((lit, parent)) = stack.pop() {
            let at = self.push(NodeKind::Literal, lit.span(), Some(parent));
            match lit {
                Literal::Call { name, args, .. } => {
                    self.push(NodeKind::Name, name.span, Some(at));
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

    fn term(&mut self, t: &Term, parent: u32) {
        let mut stack = vec![(t, parent)];
        while let Some((t, parent)) = stack.pop() {
            let at = self.push(NodeKind::Term, t.span(), Some(parent));
            if let Term::Call { name, args, .. } = t {
                self.push(NodeKind::Name, name.span, Some(at));
                stack.extend(args.iter().rev().map(|a| (a, at)));
            }
        }
    }
}
