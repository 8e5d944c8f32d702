//! Rewrites that make two trees comparable: [`Renames`] carries the items and enum variants
//! found renamed over to the new side's names, and [`canonical_vars`] names every variable by
//! its role (parameter `i`, or the `k`-th local of its rule), so that a consistent renaming of
//! variables is no difference.
//!
//! Variables are scoped per rule, not per item: a TRP's rules share its parameters and
//! nothing else, so `D` in rule 1 and `D1` in rule 2 are unrelated either way. That is why the
//! diff canonicalises before it compares (with [`trp_grammar::Equivalence`]), instead of
//! relying on the equivalence's item-wide scope alone.

use std::collections::HashMap;
use trp_grammar::ast::*;
use trp_grammar::{Structural, VisitMut};

/// Names carried from the old program to the new one.
#[derive(Debug, Clone, Default)]
pub struct Renames {
    /// TRPs, concepts and predicates (calls, actions, `learn` targets, mode declarations).
    pub callables: HashMap<String, String>,
    /// Enums (types as written).
    pub types: HashMap<String, String>,
    /// Enum variants (constants).
    pub variants: HashMap<String, String>,
}

impl Renames {
    pub fn is_empty(&self) -> bool {
        self.callables.is_empty() && self.types.is_empty() && self.variants.is_empty()
    }

    fn callable(&self, id: &mut Ident) {
        if let Some(n) = self.callables.get(&id.name) {
            id.name = n.clone();
        }
    }

    fn ty(&self, t: &mut TypeRef) {
        if let Some(n) = self.types.get(&t.name.name) {
            t.name.name = n.clone();
        }
    }

    fn variant(&self, id: &mut Ident) {
        if let Some(n) = self.variants.get(&id.name) {
            id.name = n.clone();
        }
    }

    /// Applies the renames to one item.
    pub fn item(&self, item: &mut Item) {
        if self.is_empty() {
            return;
        }
        match &mut item.kind {
            ItemKind::Use(u) => {
                if let UseNames::Names(names) = &mut u.names {
                    for n in names {
                        // An imported name is a callable or a type; the maps are disjoint
                        // in case (lower-case callables, upper-case types).
                        self.callable(n);
                        if let Some(t) = self.types.get(&n.name) {
                            n.name = t.clone();
                        }
                    }
                }
            }
            ItemKind::Enum(e) => {
                if let Some(n) = self.types.get(&e.name.name) {
                    e.name.name = n.clone();
                }
                for v in &mut e.variants {
                    self.variant(&mut v.name);
                }
            }
            ItemKind::Pred(p) => {
                self.callable(&mut p.name);
                self.params(&mut p.params);
                if let Some(r) = &mut p.result {
                    self.ty(r);
                }
                if let PredBody::Clauses { clauses, .. } = &mut p.body {
                    for c in clauses {
                        self.callable(&mut c.head);
                        self.terms(&mut c.args);
                        if let Some(r) = &mut c.result {
                            self.term(r);
                        }
                        self.literals(&mut c.body);
                    }
                }
            }
            ItemKind::Concept(c) => {
                self.callable(&mut c.name);
                self.params(&mut c.params);
                self.ty(&mut c.result);
                for r in &mut c.rules {
                    self.term(&mut r.value);
                    self.literals(&mut r.body);
                }
            }
            ItemKind::Trp(t) => {
                self.callable(&mut t.name);
                self.params(&mut t.params);
                self.ty(&mut t.result);
                for r in &mut t.rules {
                    match &mut r.kind {
                        TrpRuleKind::Goal { condition } => self.literals(condition),
                        TrpRuleKind::Action { action, condition } => {
                            self.callable(&mut action.name);
                            if let Some(args) = &mut action.args {
                                self.terms(args);
                            }
                            self.literals(condition);
                        }
                    }
                }
            }
            ItemKind::Grammar(g) => {
                // Named for the task (a TRP); its terminals name TRPs and their actions.
                self.callable(&mut g.name);
                for r in &mut g.rules {
                    for sym in &mut r.body {
                        if let GrammarSymbol::Terminal { trp, action, .. } = sym {
                            self.callable(trp);
                            self.callable(action);
                        }
                    }
                }
            }
            ItemKind::Learn(l) => {
                self.callable(&mut l.target);
                for e in &mut l.entries {
                    match &mut e.kind {
                        LearnEntryKind::Head(m) | LearnEntryKind::Body(m) => {
                            self.callable(&mut m.name);
                            for a in m.args.iter_mut().chain(m.result.as_mut()) {
                                self.ty(&mut a.ty);
                            }
                        }
                        LearnEntryKind::Compare(types) => {
                            for t in types {
                                self.ty(t);
                            }
                        }
                        LearnEntryKind::Set(settings) => {
                            for s in settings {
                                self.term(&mut s.value);
                            }
                        }
                    }
                }
            }
        }
    }

    fn params(&self, ps: &mut [Param]) {
        for p in ps {
            self.ty(&mut p.ty);
        }
    }

    fn literals(&self, lits: &mut [Literal]) {
        for l in lits {
            match l {
                Literal::Call { name, args, .. } => {
                    self.callable(name);
                    self.terms(args);
                }
                Literal::Compare { lhs, rhs, .. } => {
                    self.term(lhs);
                    self.term(rhs);
                }
                Literal::Not { body, .. } => self.literals(body),
            }
        }
    }

    fn terms(&self, ts: &mut [Term]) {
        for t in ts {
            self.term(t);
        }
    }

    fn term(&self, t: &mut Term) {
        match t {
            Term::Var(_) | Term::Wildcard { .. } | Term::Number { .. } => {}
            Term::Symbol(id) => {
                // A constant is an enum variant, an action or a boolean; a TRP delegated
                // to by name is an action too.
                if self.variants.contains_key(&id.name) {
                    self.variant(id);
                } else {
                    self.callable(id);
                }
            }
            Term::Call { name, args, .. } => {
                self.callable(name);
                self.terms(args);
            }
        }
    }
}

/// Renames every variable of `node` through `names`, numbering unseen ones `V0`, `V1`, ...
struct Canon<'a> {
    params: &'a HashMap<String, String>,
    locals: HashMap<String, String>,
}

impl VisitMut for Canon<'_> {
    fn var(&mut self, name: &mut Ident) {
        if let Some(p) = self.params.get(&name.name) {
            name.name = p.clone();
            return;
        }
        let next = self.locals.len();
        let n = self
            .locals
            .entry(name.name.clone())
            .or_insert_with(|| format!("V{next}"));
        name.name = n.clone();
    }
}

/// The parameters' canonical names `P0`, `P1`, ... by position.
pub fn param_names(ps: &[Param]) -> HashMap<String, String> {
    ps.iter()
        .enumerate()
        .map(|(i, p)| (p.name.name.clone(), format!("P{i}")))
        .collect()
}

/// `node` (one rule, clause or literal) with its variables renamed by role: a parameter
/// (in `params`) as `P<i>`, any other as `V<k>` by first occurrence.
pub fn canonical<T: Structural + Clone>(node: &T, params: &HashMap<String, String>) -> T {
    let mut out = node.clone();
    out.walk_mut(&mut Canon {
        params,
        locals: HashMap::new(),
    });
    out
}

/// A whole item with every variable named by role, one scope per rule or clause.
pub fn canonical_item(item: &Item) -> Item {
    let mut out = item.clone();
    let none = HashMap::new();
    match &mut out.kind {
        // No variables: a grammar's upper-case names are its non-terminals.
        ItemKind::Use(_) | ItemKind::Enum(_) | ItemKind::Learn(_) | ItemKind::Grammar(_) => {}
        ItemKind::Pred(p) => {
            let params = param_names(&p.params);
            rename_params(&mut p.params, &params);
            if let PredBody::Clauses { clauses, .. } = &mut p.body {
                // A clause sees nothing of its declaration's parameter names.
                for c in clauses {
                    *c = canonical(c, &none);
                }
            }
        }
        ItemKind::Concept(c) => {
            let params = param_names(&c.params);
            rename_params(&mut c.params, &params);
            for r in &mut c.rules {
                *r = canonical(r, &params);
            }
        }
        ItemKind::Trp(t) => {
            let params = param_names(&t.params);
            rename_params(&mut t.params, &params);
            for r in &mut t.rules {
                *r = canonical(r, &params);
            }
        }
    }
    out
}

fn rename_params(ps: &mut [Param], names: &HashMap<String, String>) {
    for p in ps {
        if let Some(n) = names.get(&p.name.name) {
            p.name.name = n.clone();
        }
    }
}
