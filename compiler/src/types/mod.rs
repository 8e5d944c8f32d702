//! Names, arity, types and units inside bodies.
//!
//! For every rule, clause and action this pass resolves each called name (unknown names get
//! "did you mean" suggestions; a `nav` built-in that was not imported gets the `use` to add),
//! checks argument counts, infers each variable's type from its first use and checks every
//! argument and both sides of every comparison against it. Units are types, so comparing an
//! angle with `0.5 m` or with a bare `0.5` is a unit error with the literal to write instead.
//! Its output, [`Resolutions`], says what each name means for the passes after it.
//!
//! One job a file: this one walks the bodies; `names` resolves names (with suggestions),
//! `arity` checks argument lists, `infer` infers and checks the types of terms and
//! comparisons, `units` reports mismatches with the literal to write, `actions` checks TRP
//! rule actions.

use crate::codes;
use crate::diagnostics::{Diagnostic, FileId};
use crate::load::{Loaded, ModuleId, ModuleKind, NAV_MODULE};
use crate::semantics::NodeId;
use crate::suggest;
use crate::symbols::{
    Binding, CheckedType, DefId, DefKind, DefSignature, Lookup, Symbols, PRIMITIVE_ACTIONS,
};
use std::collections::{HashMap, HashSet};
use trp_grammar::ast::{
    ActionRef, CmpOp, Ident, ItemKind, Literal, PredBody, Span, Term, TrpRuleKind, Unit,
};
use trp_runtime::Action;

mod actions;
mod arity;
mod infer;
mod names;
mod units;

/// What a lower-case name at a given place means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Res {
    Def(DefId),
    Action(Action),
    Bool(bool),
    /// Variant number `.1` of enum `.0`.
    Variant(DefId, u32),
}

/// A reference from one definition to another, for the hierarchy and unused-item checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ref {
    pub from: DefId,
    pub to: DefId,
    pub span: Span,
    /// A TRP rule's action (rather than a call in a condition).
    pub as_action: bool,
}

/// The hasher of the resolution tables: foldhash with its fixed seed. The keys are small
/// integers (node ids), and the standard library's SipHash was a quarter of the time of a
/// check of 10,000 rules; a fixed seed keeps every run the same.
pub type FastHash = foldhash::fast::FixedState;

/// The results of name resolution, keyed by the [`NodeId`] of the name (a called name, a
/// constant, an action).
#[derive(Debug, Clone, Default)]
pub struct Resolutions {
    pub names: HashMap<NodeId, Res, FastHash>,
    pub refs: Vec<Ref>,
    pub used_imports: HashSet<usize, FastHash>,
    /// Definitions whose body was checked (not broken by syntax errors, not in `nav`).
    pub checked: HashSet<DefId, FastHash>,
    /// Definitions named outside any definition (`learn` blocks).
    pub other_uses: HashSet<DefId, FastHash>,
    /// The type of every term checked (variables, `_`, numbers, constants, calls), by the
    /// term's id ([`trp_grammar::ast::Term::id`]: a variable's is its name's).
    pub term_types: HashMap<NodeId, CheckedType, FastHash>,
    /// "Did you mean" searches done so far: past [`SUGGESTION_BUDGET`] they are skipped, since
    /// only the first diagnostics of a file are shown and each search scans every name.
    suggestions: usize,
}

/// Most "did you mean" searches per compilation.
pub const SUGGESTION_BUDGET: usize = 300;

impl Resolutions {
    /// May one more "did you mean" search run?
    fn take_suggestion(&mut self) -> bool {
        self.suggestions += 1;
        self.suggestions <= SUGGESTION_BUDGET
    }
}

impl Resolutions {
    /// What the name `id` means.
    pub fn get(&self, id: NodeId) -> Option<Res> {
        self.names.get(&id).copied()
    }

    /// What the name `name` of `module` means.
    pub fn of(&self, module: ModuleId, name: &Ident) -> Option<Res> {
        self.get(NodeId::new(module, name.id))
    }

    /// The definition the name `name` of `module` refers to.
    pub fn def(&self, module: ModuleId, name: &Ident) -> Option<DefId> {
        match self.of(module, name)? {
            Res::Def(d) => Some(d),
            _ => None,
        }
    }

    /// The checked type of term `id`.
    pub fn type_of(&self, id: NodeId) -> Option<CheckedType> {
        self.term_types.get(&id).copied()
    }
}

/// Check every body of every definition outside `nav`.
pub fn check(loaded: &Loaded, symbols: &Symbols, diags: &mut Vec<Diagnostic>) -> Resolutions {
    let mut res = Resolutions::default();
    for id in symbols.ids() {
        let def = symbols.def(id);
        let module = &loaded.modules[def.module];
        if module.kind == ModuleKind::Nav || def.broken {
            continue;
        }
        let Some(item) = module.ast.items.get(def.item) else {
            continue;
        };
        res.checked.insert(id);
        let mut cx = Cx {
            loaded,
            symbols,
            module: def.module,
            file: module.file,
            owner: id,
            vars: HashMap::default(),
            res: &mut res,
            diags: &mut *diags,
        };
        let sig = symbols.sig(id);
        match &item.kind {
            ItemKind::Trp(t) => {
                for (index, rule) in t.rules.iter().enumerate() {
                    cx.start(sig);
                    match &rule.kind {
                        TrpRuleKind::Goal { condition } => {
                            cx.body(condition);
                            if index > 0 {
                                cx.diags.push(
                                    Diagnostic::error(
                                        codes::GOAL_NOT_FIRST,
                                        "a `goal` rule must be the first rule of its TRP",
                                    )
                                    .at(cx.file, rule.span, "a goal after other rules")
                                    .label(cx.file, t.name.span, format!("in TRP `{}`", t.name.name))
                                    .note("the goal is tested before any action, each tick; a TRP has at most one")
                                    .help("move this rule to the top of the TRP"),
                                );
                            }
                        }
                        TrpRuleKind::Action { action, condition } => {
                            cx.body(condition);
                            cx.action(action, sig);
                        }
                    }
                }
            }
            ItemKind::Concept(c) => {
                let result = sig.result.unwrap_or(CheckedType::Error);
                for rule in &c.rules {
                    cx.start(sig);
                    cx.body(&rule.body);
                    cx.check_term(&rule.value, result);
                }
            }
            ItemKind::Pred(p) => {
                if let PredBody::Clauses { clauses, .. } = &p.body {
                    for clause in clauses {
                        cx.vars.clear();
                        if clause.head.name != p.name.name {
                            cx.diags.push(
                                Diagnostic::error(
                                    codes::CLAUSE_HEAD_MISMATCH,
                                    format!(
                                        "a clause of `{}` must have the head `{}`",
                                        p.name.name, p.name.name
                                    ),
                                )
                                .at(
                                    cx.file,
                                    clause.head.span,
                                    format!("`{}` here", clause.head.name),
                                )
                                .label(cx.file, p.name.span, "in this predicate")
                                .help(format!(
                                    "write `{}(...)`, or define `{}` as its own `pred`",
                                    p.name.name, clause.head.name
                                )),
                            );
                        }
                        cx.args(&clause.head, &clause.args, clause.span, sig);
                        for arg in &clause.args {
                            if let Term::Call { name, span, .. } = arg {
                                cx.diags.push(
                                    Diagnostic::error(
                                        codes::HEAD_EXPRESSION,
                                        "a clause head takes variables and constants, not calls",
                                    )
                                    .at(cx.file, *span, format!("a call of `{}`", name.name))
                                    .help(format!(
                                        "name it with a variable and compute it in the body: `..., X = {}(...)`",
                                        name.name
                                    )),
                                );
                            }
                        }
                        match (&clause.result, sig.result) {
                            (Some(r), Some(t)) => cx.check_term(r, t),
                            (Some(r), None) => cx.diags.push(
                                Diagnostic::error(
                                    codes::NOT_A_FUNCTION,
                                    format!(
                                        "`{}` has no result, so its clauses cannot give one",
                                        p.name.name
                                    ),
                                )
                                .at(cx.file, r.span(), "a result here")
                                .help(format!(
                                    "declare one: `pred {}(...) -> Type`, or remove `= ...`",
                                    p.name.name
                                )),
                            ),
                            (None, Some(t)) => cx.diags.push(
                                Diagnostic::error(
                                    codes::MISSING_RESULT,
                                    format!("a clause of `{}` must give its result", p.name.name),
                                )
                                .at(
                                    cx.file,
                                    clause.head.span,
                                    format!("`{}` returns `{}`", p.name.name, t.display(symbols)),
                                )
                                .help(format!("write `{}(...) = Value :- ...`", p.name.name)),
                            ),
                            (None, None) => {}
                        }
                        cx.body(&clause.body);
                    }
                }
            }
            ItemKind::Enum(_) | ItemKind::Use(_) | ItemKind::Learn(_) | ItemKind::Grammar(_) => {}
        }
    }
    res
}

struct VarInfo {
    ty: CheckedType,
    /// Where the type was learned, for "first used here" labels.
    span: Span,
}

struct Cx<'a, 'd> {
    loaded: &'a Loaded,
    symbols: &'a Symbols,
    module: ModuleId,
    file: FileId,
    owner: DefId,
    /// Variables by name, borrowed from the syntax tree.
    vars: HashMap<&'a str, VarInfo, FastHash>,
    res: &'a mut Resolutions,
    diags: &'d mut Vec<Diagnostic>,
}

/// The type of a number literal.
fn literal_type(unit: Option<Unit>) -> CheckedType {
    match unit {
        Some(Unit::M) => CheckedType::Meters,
        Some(Unit::Rad) | Some(Unit::Deg) => CheckedType::Radians,
        None => CheckedType::Real,
    }
}

impl<'a> Cx<'a, '_> {
    /// A fresh rule: the owner's parameters are the known variables.
    fn start(&mut self, sig: &'a DefSignature) {
        self.vars.clear();
        for p in &sig.params {
            self.vars.insert(
                &p.name,
                VarInfo {
                    ty: p.ty,
                    span: p.span,
                },
            );
        }
    }

    fn body(&mut self, body: &'a [Literal]) {
        for lit in body {
            self.literal(lit);
        }
    }

    fn literal(&mut self, lit: &'a Literal) {
        match lit {
            Literal::Call {
                name, args, span, ..
            } => {
                let Some(def) = self.callee(name) else {
                    for a in args {
                        self.synth(a);
                    }
                    return;
                };
                let sig = self.symbols.sig(def);
                let d = self.symbols.def(def);
                if d.kind == DefKind::Enum {
                    return;
                }
                if let Some(result) = sig.result {
                    let (what, example) = match d.kind {
                        DefKind::Trp => {
                            ("the action of TRP", format!("{}(...) = go_fwd", name.name))
                        }
                        DefKind::Concept => (
                            "the value of concept",
                            format!("{}(...) = value", name.name),
                        ),
                        _ => ("the result of", format!("{}(...) <= ...", name.name)),
                    };
                    self.diags.push(
                        Diagnostic::error(
                            codes::RESULT_IGNORED,
                            format!("{what} `{}` is not used", name.name),
                        )
                        .at(
                            self.file,
                            *span,
                            format!(
                                "gives a `{}` that must be compared",
                                result.display(self.symbols)
                            ),
                        )
                        .help(format!("compare it, e.g. `{example}`")),
                    );
                }
                self.args(name, args, *span, sig);
            }
            Literal::Compare {
                lhs, op, rhs, span, ..
            } => self.compare(lhs, *op, rhs, *span),
            Literal::Not { body, .. } => {
                // Variables first seen under `not` are local to it; their types are too.
                let outer: HashSet<&str> = self.vars.keys().copied().collect();
                self.body(body);
                self.vars.retain(|k, _| outer.contains(k));
            }
        }
    }
}

fn is_literal(t: &Term) -> bool {
    matches!(t, Term::Number { .. } | Term::Symbol(_))
}

pub fn bool_value(name: &str) -> Option<bool> {
    match name {
        "true" => Some(true),
        "false" => Some(false),
        _ => None,
    }
}
