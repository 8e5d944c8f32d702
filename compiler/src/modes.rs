//! Modes: every variable is bound before it is read.
//!
//! Each body is walked left to right, as it runs. A `+` argument must be bound, a `-` argument
//! binds its variable, `X = t` binds an unbound `X` when `t` is bound, any other comparison needs
//! both sides bound, and variables first bound under `not` stay local to it. A predicate clause
//! starts with its `+` head arguments bound and must bind its `-` head arguments and result by
//! its end. A use before the binding literal gets a label at the binding, so the fix (reorder)
//! is plain.

use crate::codes;
use crate::diagnostics::{Diagnostic, FileId};
use crate::load::{Loaded, ModuleId};
use crate::suggest;
use crate::symbols::{DefId, Symbols};
use crate::types::{FastHash, Resolutions};
use std::collections::{HashMap, HashSet};
use trp_grammar::ast::{CmpOp, ItemKind, Literal, Mode, PredBody, Span, Term, TrpRuleKind};

pub fn check(loaded: &Loaded, symbols: &Symbols, res: &Resolutions, diags: &mut Vec<Diagnostic>) {
    let mut ids: Vec<DefId> = res.checked.iter().copied().collect();
    ids.sort_unstable();
    for id in ids {
        let def = symbols.def(id);
        let module = &loaded.modules[def.module];
        let Some(item) = module.ast.items.get(def.item) else {
            continue;
        };
        let sig = symbols.sig(id);
        let params: Vec<&str> = sig.params.iter().map(|p| p.name.as_str()).collect();
        let mut cx = Cx {
            symbols,
            res,
            module: def.module,
            file: module.file,
            bound: HashSet::default(),
            not_local: HashMap::default(),
            pending: HashMap::default(),
            diags: &mut *diags,
        };
        match &item.kind {
            ItemKind::Trp(t) => {
                for rule in &t.rules {
                    cx.start(&params);
                    match &rule.kind {
                        TrpRuleKind::Goal { condition } => cx.body(condition),
                        TrpRuleKind::Action { action, condition } => {
                            cx.body(condition);
                            for a in action.args.iter().flatten() {
                                cx.input(a, Role::ActionArgument);
                            }
                        }
                    }
                }
            }
            ItemKind::Concept(c) => {
                for rule in &c.rules {
                    cx.start(&params);
                    cx.body(&rule.body);
                    cx.input(&rule.value, Role::ConceptValue);
                }
            }
            ItemKind::Pred(p) => {
                let PredBody::Clauses { clauses, .. } = &p.body else {
                    continue;
                };
                for clause in clauses {
                    cx.start(&[]);
                    let modes: Vec<Mode> = sig.params.iter().map(|p| p.mode).collect();
                    for (arg, mode) in clause.args.iter().zip(&modes) {
                        if *mode != Mode::Out {
                            cx.bind_all(arg);
                        }
                    }
                    cx.body(&clause.body);
                    for ((arg, mode), param) in clause.args.iter().zip(&modes).zip(&sig.params) {
                        if *mode == Mode::Out {
                            cx.output_bound(
                                arg,
                                &format!("output `{}` of `{}`", param.name, p.name.name),
                                clause.span,
                            );
                        }
                    }
                    if let Some(r) = &clause.result {
                        cx.output_bound(
                            r,
                            &format!("the result of `{}`", p.name.name),
                            clause.span,
                        );
                    }
                }
            }
            _ => {}
        }
    }
}

/// Where a read variable stands, for the message (built only when there is an error).
#[derive(Clone, Copy)]
enum Role<'a> {
    Input(&'a str),
    ComparisonSide,
    ActionArgument,
    ConceptValue,
    Argument,
    OutputExpression,
}

impl std::fmt::Display for Role<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Role::Input(name) => write!(f, "input `{name}`"),
            Role::ComparisonSide => f.write_str("a side of a comparison"),
            Role::ActionArgument => f.write_str("an argument of the action"),
            Role::ConceptValue => f.write_str("the concept's value"),
            Role::Argument => f.write_str("an argument"),
            Role::OutputExpression => f.write_str("an output expression"),
        }
    }
}

struct Cx<'a, 'd> {
    symbols: &'a Symbols,
    res: &'a Resolutions,
    module: ModuleId,
    file: FileId,
    bound: HashSet<&'a str, FastHash>,
    /// Variables bound only under a `not`, with the span of that `not`.
    not_local: HashMap<&'a str, Span, FastHash>,
    /// Unbound uses already reported, by variable: index of the diagnostic, to add the place
    /// where the variable is bound later.
    pending: HashMap<&'a str, usize, FastHash>,
    diags: &'d mut Vec<Diagnostic>,
}

impl<'a> Cx<'a, '_> {
    fn start(&mut self, params: &[&'a str]) {
        self.bound = params.iter().copied().collect();
        self.not_local.clear();
        self.pending.clear();
    }

    fn body(&mut self, body: &'a [Literal]) {
        for lit in body {
            self.literal(lit);
        }
    }

    fn literal(&mut self, lit: &'a Literal) {
        match lit {
            Literal::Call { name, args, .. } => match self.res.def(self.module, name) {
                Some(def) => self.call_args(def, args),
                // Unresolved (already reported): assume it binds what it is given.
                None => args.iter().for_each(|a| self.bind_all(a)),
            },
            Literal::Compare { lhs, op, rhs, .. } => {
                if *op == CmpOp::Eq {
                    if let Term::Var(v) = lhs {
                        if !self.bound.contains(v.name.as_str()) && self.is_bound(rhs) {
                            self.bind(&v.name, v.span);
                            return;
                        }
                    }
                    if let Term::Var(v) = rhs {
                        if !self.bound.contains(v.name.as_str()) && self.is_bound(lhs) {
                            self.bind(&v.name, v.span);
                            return;
                        }
                    }
                }
                self.input(lhs, Role::ComparisonSide);
                self.input(rhs, Role::ComparisonSide);
            }
            Literal::Not { body, span, .. } => {
                let before = self.bound.clone();
                self.body(body);
                for v in self.bound.difference(&before) {
                    self.not_local.entry(*v).or_insert(*span);
                }
                self.bound = before;
            }
        }
    }

    fn call_args(&mut self, def: DefId, args: &'a [Term]) {
        let sig = self.symbols.sig(def);
        if sig.params.len() != args.len() {
            args.iter().for_each(|a| self.bind_all(a));
            return;
        }
        // Inputs are read before the call binds its outputs.
        for (a, p) in args.iter().zip(&sig.params) {
            match p.mode {
                Mode::In => self.input(a, Role::Input(&p.name)),
                Mode::Const => self.constant(a, &p.name),
                Mode::Out => {}
            }
        }
        for (a, p) in args.iter().zip(&sig.params) {
            if p.mode == Mode::Out {
                self.output(a);
            }
        }
    }

    /// A term in an output position: its variables become bound; calls inside read inputs.
    fn output(&mut self, t: &'a Term) {
        match t {
            Term::Var(v) => self.bind(&v.name, v.span),
            Term::Call { .. } => self.input(t, Role::Argument),
            _ => {}
        }
    }

    fn constant(&mut self, t: &Term, param: &str) {
        match t {
            Term::Number { .. } | Term::Symbol(_) => {}
            other => self.diags.push(
                Diagnostic::error(
                    codes::CONSTANT_EXPECTED,
                    format!("`{param}` must be a constant"),
                )
                .at(self.file, other.span(), "not a number or a named value")
                .note("a `#` parameter takes a constant written in the source"),
            ),
        }
    }

    fn is_bound(&self, t: &Term) -> bool {
        match t {
            Term::Var(v) => self.bound.contains(v.name.as_str()),
            Term::Wildcard { .. } => false,
            Term::Number { .. } | Term::Symbol(_) => true,
            Term::Call { name, args, .. } => match self.res.def(self.module, name) {
                Some(def) => {
                    let sig = self.symbols.sig(def);
                    args.iter()
                        .zip(&sig.params)
                        .all(|(a, p)| p.mode == Mode::Out || self.is_bound(a))
                }
                None => true,
            },
        }
    }

    /// A term that is read: every variable in it must be bound.
    fn input(&mut self, t: &'a Term, role: Role<'_>) {
        match t {
            Term::Var(v) => {
                if !self.bound.contains(v.name.as_str()) {
                    self.unbound(&v.name, v.span, role);
                }
            }
            Term::Wildcard { span, .. } => self.diags.push(
                Diagnostic::error(codes::UNBOUND_VARIABLE, format!("`_` cannot be {role}"))
                    .at(self.file, *span, "never has a value")
                    .note("`_` stands for a value the literal binds and nobody reads; here a value must be given"),
            ),
            Term::Number { .. } | Term::Symbol(_) => {}
            Term::Call { name, args, .. } => match self.res.def(self.module, name) {
                Some(def) => self.call_args(def, args),
                None => args.iter().for_each(|a| self.bind_all(a)),
            },
        }
    }

    fn unbound(&mut self, name: &'a str, span: Span, role: Role<'_>) {
        let mut d = Diagnostic::error(
            codes::UNBOUND_VARIABLE,
            format!("variable `{name}` is unbound here"),
        )
        .at(self.file, span, format!("{role} must have a value"));
        if let Some(not_span) = self.not_local.get(name) {
            d = d
                .label(
                    self.file,
                    *not_span,
                    format!("`{name}` is bound only inside this `not`"),
                )
                .note("variables bound under `not` do not keep their value after it");
        } else if let Some(s) = suggest::closest(name, self.bound.iter().copied()) {
            d = d
                .help(format!(
                    "a bound variable with a similar name exists: `{s}`"
                ))
                .fix(self.file, span, s);
        } else {
            d = d.note("a variable gets its value from a `-` argument of an earlier literal or from `X = value`");
        }
        self.pending.insert(name, self.diags.len());
        self.diags.push(d);
        // Report each variable once per rule.
        self.bound.insert(name);
    }

    fn bind(&mut self, name: &'a str, span: Span) {
        if let Some(index) = self.pending.remove(name) {
            if let Some(d) = self.diags.get_mut(index) {
                d.secondary.push(crate::diagnostics::Label::new(
                    self.file,
                    span,
                    format!("`{name}` is bound here, later"),
                ));
                d.help = Some(
                    "literals run left to right: move the use after the literal that binds it"
                        .to_string(),
                );
            }
        }
        self.bound.insert(name);
    }

    /// Bind every variable in a term (head inputs; arguments of calls already reported).
    fn bind_all(&mut self, t: &'a Term) {
        match t {
            Term::Var(v) => {
                self.bound.insert(&v.name);
            }
            Term::Call { args, .. } => args.iter().for_each(|a| self.bind_all(a)),
            _ => {}
        }
    }

    /// At the end of a clause, an output head argument must be bound.
    fn output_bound(&mut self, t: &'a Term, what: &str, clause: Span) {
        match t {
            Term::Var(v) if !self.bound.contains(v.name.as_str()) => self.diags.push(
                Diagnostic::error(codes::OUTPUT_UNBOUND, format!("{what} is never bound"))
                    .at(
                        self.file,
                        v.span,
                        format!("`{}` has no value at the end of the clause", v.name),
                    )
                    .label(self.file, clause, "in this clause")
                    .help(format!(
                        "bind `{}` in the body, e.g. with a `-` argument or `{} = ...`",
                        v.name, v.name
                    )),
            ),
            Term::Wildcard { span, .. } => self.diags.push(
                Diagnostic::error(codes::OUTPUT_UNBOUND, format!("{what} is never bound"))
                    .at(self.file, *span, "`_` gives no value")
                    .help("name a variable and bind it in the body, or write a constant"),
            ),
            Term::Call { .. } => self.input(t, Role::OutputExpression),
            _ => {}
        }
    }
}
