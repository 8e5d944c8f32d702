//! Names, arity, types and units inside bodies.
//!
//! For every rule, clause and action this pass resolves each called name (unknown names get
//! "did you mean" suggestions; a `nav` built-in that was not imported gets the `use` to add),
//! checks argument counts, infers each variable's type from its first use and checks every
//! argument and both sides of every comparison against it. Units are types, so comparing an
//! angle with `0.5 m` or with a bare `0.5` is a unit error with the literal to write instead.
//! Its output, [`Resolutions`], says what each name means for the passes after it.

use crate::codes;
use crate::diagnostics::{Diagnostic, FileId};
use crate::load::{Loaded, ModuleId, ModuleKind, NAV_MODULE};
use crate::suggest;
use crate::symbols::{
    Binding, DefId, DefKind, Lookup, Signature, Symbols, Type, PRIMITIVE_ACTIONS,
};
use std::collections::{HashMap, HashSet};
use trp_grammar::ast::{
    ActionRef, CmpOp, Ident, ItemKind, Literal, PredBody, Span, Term, TrpRuleKind, Unit,
};
use trp_runtime::Action;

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

/// The results of name resolution, keyed by module and span of the name or call.
#[derive(Debug, Clone, Default)]
pub struct Resolutions {
    pub names: HashMap<(ModuleId, Span), Res>,
    pub refs: Vec<Ref>,
    pub used_imports: HashSet<usize>,
    /// Definitions whose body was checked (not broken by syntax errors, not in `nav`).
    pub checked: HashSet<DefId>,
    /// Definitions named outside any definition (`learn` blocks).
    pub other_uses: HashSet<DefId>,
    /// The type of every term checked (variables, numbers, constants, calls), keyed like
    /// `names`; the semantic model ([`crate::semantics`]) serves it by node.
    pub term_types: HashMap<(ModuleId, Span), Type>,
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
    pub fn get(&self, module: ModuleId, span: Span) -> Option<Res> {
        self.names.get(&(module, span)).copied()
    }

    pub fn def(&self, module: ModuleId, span: Span) -> Option<DefId> {
        match self.get(module, span)? {
            Res::Def(d) => Some(d),
            _ => None,
        }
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
            vars: HashMap::new(),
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
                let result = sig.result.unwrap_or(Type::Error);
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
            ItemKind::Enum(_) | ItemKind::Use(_) | ItemKind::Learn(_) => {}
        }
    }
    res
}

struct VarInfo {
    ty: Type,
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
    vars: HashMap<&'a str, VarInfo>,
    res: &'a mut Resolutions,
    diags: &'d mut Vec<Diagnostic>,
}

/// The type of a number literal.
fn literal_type(unit: Option<Unit>) -> Type {
    match unit {
        Some(Unit::M) => Type::Meters,
        Some(Unit::Rad) | Some(Unit::Deg) => Type::Radians,
        None => Type::Real,
    }
}

/// `0.5`, `-1.51`: the number as it would be written back.
pub fn format_number(v: f64) -> String {
    format!("{v}")
}

impl<'a> Cx<'a, '_> {
    /// A fresh rule: the owner's parameters are the known variables.
    fn start(&mut self, sig: &'a Signature) {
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
            Literal::Call { name, args, span } => {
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
            Literal::Compare { lhs, op, rhs, span } => self.compare(lhs, *op, rhs, *span),
            Literal::Not { body, .. } => {
                // Variables first seen under `not` are local to it; their types are too.
                let outer: HashSet<&str> = self.vars.keys().copied().collect();
                self.body(body);
                self.vars.retain(|k, _| outer.contains(k));
            }
        }
    }

    /// Check call arguments against a signature.
    fn args(&mut self, name: &Ident, args: &'a [Term], span: Span, sig: &Signature) {
        if args.len() != sig.params.len() {
            let expected: Vec<String> = sig
                .params
                .iter()
                .map(|p| format!("{}: {}", p.name, p.ty.display(self.symbols)))
                .collect();
            self.diags.push(
                Diagnostic::error(
                    codes::WRONG_ARITY,
                    format!(
                        "`{}` takes {} argument{} but {} {} given",
                        name.name,
                        sig.params.len(),
                        if sig.params.len() == 1 { "" } else { "s" },
                        args.len(),
                        if args.len() == 1 { "was" } else { "were" }
                    ),
                )
                .at(
                    self.file,
                    span,
                    format!(
                        "{} argument{}",
                        args.len(),
                        if args.len() == 1 { "" } else { "s" }
                    ),
                )
                .note(format!("`{}({})`", name.name, expected.join(", "))),
            );
            for a in args {
                self.synth(a);
            }
            return;
        }
        for (a, p) in args.iter().zip(&sig.params) {
            self.check_term(a, p.ty);
        }
    }

    /// Remember that `name` here refers to the definition `b` binds (for lowering, the
    /// unused-import lint and the hierarchy), as a call or as a TRP rule's action.
    fn record_use(&mut self, b: Binding, name: &Ident, as_action: bool) {
        if let Some(i) = b.import {
            self.res.used_imports.insert(i);
        }
        self.res
            .names
            .insert((self.module, name.span), Res::Def(b.def));
        self.res.refs.push(Ref {
            from: self.owner,
            to: b.def,
            span: name.span,
            as_action,
        });
    }

    /// Resolve a called name, reporting unknown and ambiguous names.
    fn callee(&mut self, name: &Ident) -> Option<DefId> {
        match self.symbols.lookup(self.module, &name.name) {
            Lookup::Found(b) => {
                self.record_use(b, name, false);
                Some(b.def)
            }
            Lookup::Ambiguous(found) => {
                let mut d = Diagnostic::error(
                    codes::AMBIGUOUS_NAME,
                    format!("`{}` is ambiguous", name.name),
                )
                .at(
                    self.file,
                    name.span,
                    "provided by more than one `use ...::*`",
                );
                for (def, imp) in found {
                    let m = &self.loaded.modules[self.symbols.def(def).module];
                    d = d.label(
                        self.file,
                        self.symbols.imports[imp].span,
                        format!("`{}` comes from `{}` here", name.name, m.path.display()),
                    );
                }
                self.diags.push(d.help(format!(
                    "import it by name: `use module::{{{}}};`",
                    name.name
                )));
                None
            }
            Lookup::Poisoned => None,
            Lookup::NotFound => {
                self.unknown_callable(name);
                None
            }
        }
    }

    fn unknown_callable(&mut self, name: &Ident) {
        let mut d = Diagnostic::error(
            codes::UNKNOWN_PREDICATE,
            format!("unknown predicate `{}`", name.name),
        )
        .at(self.file, name.span, "not defined or imported here");
        let search = self.res.take_suggestion();
        let nav = self.nav_exports();
        if nav.iter().any(|n| *n == name.name) {
            d = d.help(format!(
                "`{0}` is in the standard library: add `use {NAV_MODULE}::{{{0}}};`",
                name.name
            ));
            self.diags.push(d);
            return;
        }
        if !search {
            self.diags.push(d);
            return;
        }
        let visible: Vec<String> = self
            .symbols
            .visible_names(self.module)
            .into_iter()
            .filter(|(_, def)| self.symbols.def(*def).kind != DefKind::Enum)
            .map(|(n, _)| n)
            .collect();
        if let Some(s) = suggest::closest(
            &name.name,
            visible
                .iter()
                .map(String::as_str)
                .chain(nav.iter().copied()),
        ) {
            d = d.fix(self.file, name.span, s);
            if visible.iter().any(|v| v == s) {
                d = d.help(format!("a predicate with a similar name exists: `{s}`"));
            } else {
                d = d.help(format!(
                    "did you mean `{s}`? It is in the standard library: add `use {NAV_MODULE}::{{{s}}};`"
                ));
            }
        }
        self.diags.push(d);
    }

    fn nav_exports(&self) -> Vec<&str> {
        let Some(nav) = self
            .loaded
            .modules
            .iter()
            .position(|m| m.kind == ModuleKind::Nav)
        else {
            return Vec::new();
        };
        let mut v: Vec<&str> = self
            .symbols
            .locals(nav)
            .filter(|(_, d)| self.symbols.def(*d).kind != DefKind::Enum)
            .map(|(n, _)| n)
            .collect();
        v.sort_unstable();
        v
    }

    /// Remember the type of a term for the semantic model (the error type is not a type).
    fn note_type(&mut self, t: &Term, ty: Option<Type>) {
        if let Some(ty) = ty.filter(|t| *t != Type::Error) {
            self.res.term_types.insert((self.module, t.span()), ty);
        }
    }

    /// The type of a term if it can be known without context.
    fn synth(&mut self, t: &'a Term) -> Option<Type> {
        let ty = self.synth_inner(t);
        self.note_type(t, ty);
        ty
    }

    fn synth_inner(&mut self, t: &'a Term) -> Option<Type> {
        match t {
            Term::Var(v) => self.vars.get(v.name.as_str()).map(|i| i.ty),
            Term::Wildcard(_) => None,
            Term::Number { unit, .. } => Some(literal_type(*unit)),
            Term::Symbol(s) => self.symbol_any(s),
            Term::Call { name, args, span } => Some(self.call_term(name, args, *span)),
        }
    }

    /// The value of a function call in a term.
    fn call_term(&mut self, name: &Ident, args: &'a [Term], span: Span) -> Type {
        let Some(def) = self.callee(name) else {
            for a in args {
                self.synth(a);
            }
            return Type::Error;
        };
        let d = self.symbols.def(def);
        let sig = self.symbols.sig(def);
        self.args(name, args, span, sig);
        match sig.result {
            Some(t) => t,
            None => {
                self.diags.push(
                    Diagnostic::error(
                        codes::NOT_A_FUNCTION,
                        format!(
                            "`{}` has no value: it is a {} that holds or fails",
                            name.name,
                            d.kind.describe()
                        ),
                    )
                    .at(self.file, span, "used as a value here")
                    .help(format!(
                        "use it as a condition of its own: `{}(...)`",
                        name.name
                    )),
                );
                Type::Error
            }
        }
    }

    /// A lower-case constant with no expected type: an action, a Boolean, or the one enum
    /// value of that name in scope.
    fn symbol_any(&mut self, s: &Ident) -> Option<Type> {
        if let Some(a) = Action::from_name(&s.name) {
            self.res.names.insert((self.module, s.span), Res::Action(a));
            return Some(Type::Action);
        }
        if let Some(b) = bool_value(&s.name) {
            self.res.names.insert((self.module, s.span), Res::Bool(b));
            return Some(Type::Bool);
        }
        let owners = self.enums_with_variant(&s.name);
        if let [(def, idx)] = owners[..] {
            self.res
                .names
                .insert((self.module, s.span), Res::Variant(def, idx));
            return Some(Type::Enum(def));
        }
        None
    }

    /// Enums visible in this module (and every enum of the program, for "belongs to" hints)
    /// that have a variant `name`.
    fn enums_with_variant(&self, name: &str) -> Vec<(DefId, u32)> {
        self.symbols
            .variant_index
            .get(name)
            .cloned()
            .unwrap_or_default()
    }

    /// Check a term against the type its position expects.
    fn check_term(&mut self, t: &'a Term, expected: Type) {
        self.check_term_inner(t, expected);
        let ty = match t {
            Term::Var(v) => self.vars.get(v.name.as_str()).map(|i| i.ty),
            Term::Wildcard(_) => Some(expected),
            Term::Number { unit, .. } => Some(literal_type(*unit)),
            Term::Symbol(_) | Term::Call { .. } => {
                // Already noted by `synth` for a call; a constant has the expected type.
                self.res
                    .term_types
                    .get(&(self.module, t.span()))
                    .copied()
                    .or(Some(expected))
            }
        };
        self.note_type(t, ty);
    }

    fn check_term_inner(&mut self, t: &'a Term, expected: Type) {
        match t {
            Term::Var(v) => match self.vars.get(v.name.as_str()) {
                Some(info) if !info.ty.agrees(expected) => {
                    let (found, first) = (info.ty, info.span);
                    let unit = found.is_numeric() && expected.is_numeric();
                    self.diags.push(
                        Diagnostic::error(
                            if unit {
                                codes::UNIT_MISMATCH
                            } else {
                                codes::TYPE_MISMATCH
                            },
                            format!(
                                "`{}` is `{}` but `{}` is expected here",
                                v.name,
                                found.display(self.symbols),
                                expected.display(self.symbols)
                            ),
                        )
                        .at(
                            self.file,
                            v.span,
                            format!("expected `{}`", expected.display(self.symbols)),
                        )
                        .label(
                            self.file,
                            first,
                            format!(
                                "`{}` is `{}` from here",
                                v.name,
                                found.display(self.symbols)
                            ),
                        ),
                    );
                }
                Some(_) => {}
                None => {
                    self.vars.insert(
                        &v.name,
                        VarInfo {
                            ty: expected,
                            span: v.span,
                        },
                    );
                }
            },
            Term::Wildcard(_) => {}
            Term::Number { value, unit, span } => {
                let found = literal_type(*unit);
                if found.agrees(expected) {
                    return;
                }
                if expected.is_numeric() {
                    self.diags
                        .push(self.unit_error(*value, *unit, *span, expected, None));
                } else {
                    self.mismatch(*span, found, expected);
                }
            }
            Term::Symbol(s) => self.check_symbol(s, expected),
            Term::Call { name, args, span } => {
                let found = self.call_term(name, args, *span);
                self.note_type(t, Some(found));
                if !found.agrees(expected) {
                    if found.is_numeric() && expected.is_numeric() {
                        self.diags.push(
                            Diagnostic::error(
                                codes::UNIT_MISMATCH,
                                format!(
                                    "`{}` gives `{}` but `{}` is expected here",
                                    name.name,
                                    found.display(self.symbols),
                                    expected.display(self.symbols)
                                ),
                            )
                            .at(
                                self.file,
                                *span,
                                format!("this is `{}`", found.display(self.symbols)),
                            ),
                        );
                    } else {
                        self.mismatch(*span, found, expected);
                    }
                }
            }
        }
    }

    fn mismatch(&mut self, span: Span, found: Type, expected: Type) {
        self.diags.push(
            Diagnostic::error(
                codes::TYPE_MISMATCH,
                format!(
                    "expected `{}`, found `{}`",
                    expected.display(self.symbols),
                    found.display(self.symbols)
                ),
            )
            .at(
                self.file,
                span,
                format!("this is `{}`", found.display(self.symbols)),
            ),
        );
    }

    /// A number literal whose unit does not fit, with the literal to write instead.
    fn unit_error(
        &self,
        value: f64,
        unit: Option<Unit>,
        span: Span,
        expected: Type,
        other_side: Option<(Span, String)>,
    ) -> Diagnostic {
        let written = match unit {
            Some(u) => format!("{} {}", format_number(value), u.symbol()),
            None => format_number(value),
        };
        let found = literal_type(unit);
        let v = format_number(value);
        // A magnitude beyond a full turn was surely meant in degrees.
        let (fix, replacement) = match expected {
            Type::Radians if value.abs() > std::f64::consts::TAU => (
                format!("write `{v} deg` (or convert it to radians)"),
                format!("{v} deg"),
            ),
            Type::Radians => {
                let deg = format_number((value.to_degrees() * 10.0).round() / 10.0);
                (
                    format!("write `{v} rad` or `{deg} deg`"),
                    format!("{v} rad"),
                )
            }
            Type::Meters => (format!("write `{v} m`"), format!("{v} m")),
            _ => (format!("write `{v}` without a unit"), v.clone()),
        };
        let mut d = Diagnostic::error(
            codes::UNIT_MISMATCH,
            format!(
                "`{written}` is `{}` but `{}` is expected here",
                found.display(self.symbols),
                expected.display(self.symbols)
            ),
        )
        .at(
            self.file,
            span,
            match unit {
                None => "a number without a unit".to_string(),
                Some(_) => format!("this is `{}`", found.display(self.symbols)),
            },
        );
        if let Some((s, what)) = other_side {
            d = d.label(self.file, s, what);
        }
        d.help(fix).fix(self.file, span, replacement)
    }

    fn check_symbol(&mut self, s: &Ident, expected: Type) {
        let name = s.name.as_str();
        match expected {
            Type::Error => {
                self.symbol_any(s);
            }
            Type::Action => match Action::from_name(name) {
                Some(a) => {
                    self.res.names.insert((self.module, s.span), Res::Action(a));
                }
                None => self.unknown_value(s, expected, PRIMITIVE_ACTIONS.to_vec()),
            },
            Type::Bool => match bool_value(name) {
                Some(b) => {
                    self.res.names.insert((self.module, s.span), Res::Bool(b));
                }
                None => self.unknown_value(s, expected, vec!["true", "false"]),
            },
            Type::Enum(def) => {
                let variants = &self.symbols.variants[def.index()];
                let position = self
                    .symbols
                    .variant_index
                    .get(name)
                    .and_then(|v| v.iter().find(|(d, _)| *d == def))
                    .map(|(_, i)| *i as usize);
                match position {
                    Some(i) => {
                        self.res
                            .names
                            .insert((self.module, s.span), Res::Variant(def, i as u32));
                    }
                    None => {
                        let names: Vec<&str> = variants.iter().map(|(n, _)| n.as_str()).collect();
                        self.unknown_value(s, expected, names);
                    }
                }
            }
            other => {
                let found = self.symbol_any(s);
                match found {
                    Some(f) => self.mismatch(s.span, f, other),
                    None => self.unknown_value(s, other, Vec::new()),
                }
            }
        }
    }

    /// A constant compared with an untyped variable: unknown, or a value of several enums.
    fn unresolved_constant(&mut self, s: &Ident) {
        let owners = self.enums_with_variant(&s.name);
        if owners.len() > 1 {
            let names: Vec<String> = owners
                .iter()
                .map(|(d, _)| format!("`{}`", self.symbols.def(*d).name))
                .collect();
            self.diags.push(
                Diagnostic::error(codes::UNKNOWN_VALUE, format!("`{}` is ambiguous", s.name))
                    .at(self.file, s.span, format!("a value of {}", names.join(" and ")))
                    .help("compare it with a term of known type (a concept, or a variable bound by a typed argument)"),
            );
            return;
        }
        if !self.res.take_suggestion() {
            self.diags.push(
                Diagnostic::error(codes::UNKNOWN_VALUE, format!("unknown value `{}`", s.name)).at(
                    self.file,
                    s.span,
                    "not an enum value, an action or a Boolean",
                ),
            );
            return;
        }
        let mut values: Vec<String> = PRIMITIVE_ACTIONS.iter().map(|a| a.to_string()).collect();
        values.extend(["true".to_string(), "false".to_string()]);
        for d in self.symbols.ids() {
            if self.symbols.def(d).kind == DefKind::Enum {
                values.extend(
                    self.symbols.variants[d.index()]
                        .iter()
                        .map(|(n, _)| n.clone()),
                );
            }
        }
        let mut d = Diagnostic::error(codes::UNKNOWN_VALUE, format!("unknown value `{}`", s.name))
            .at(
                self.file,
                s.span,
                "not an enum value, an action or a Boolean",
            );
        if let Some(best) = suggest::closest(&s.name, values.iter().map(String::as_str)) {
            d = d
                .help(format!("did you mean `{best}`?"))
                .fix(self.file, s.span, best);
        }
        self.diags.push(d);
    }

    fn unknown_value(&mut self, s: &Ident, expected: Type, candidates: Vec<&str>) {
        let exp = expected.display(self.symbols);
        let owners = self.enums_with_variant(&s.name);
        let mut d;
        if let Some(&(owner, _)) = owners.first() {
            let o = self.symbols.def(owner);
            d = Diagnostic::error(
                codes::WRONG_ENUM,
                format!("`{}` is a value of `{}`, not of `{exp}`", s.name, o.name),
            )
            .at(self.file, s.span, format!("expected a value of `{exp}`"));
            if let Some((_, vspan)) = self.symbols.variants[owner.index()]
                .iter()
                .find(|(n, _)| *n == s.name)
            {
                let m = &self.loaded.modules[o.module];
                d = d.label(m.file, *vspan, format!("declared in `{}` here", o.name));
            }
        } else if Action::from_name(&s.name).is_some() || bool_value(&s.name).is_some() {
            let found = if bool_value(&s.name).is_some() {
                "Bool"
            } else {
                "Action"
            };
            d = Diagnostic::error(
                codes::TYPE_MISMATCH,
                format!("expected `{exp}`, found `{found}`"),
            )
            .at(self.file, s.span, format!("`{}` is `{found}`", s.name));
        } else {
            d = Diagnostic::error(codes::UNKNOWN_VALUE, format!("unknown value `{}`", s.name)).at(
                self.file,
                s.span,
                format!("not a value of `{exp}`"),
            );
        }
        if let Some(best) = suggest::closest(&s.name, candidates.iter().copied()) {
            d = d
                .help(format!("did you mean `{best}`?"))
                .fix(self.file, s.span, best);
        } else if !candidates.is_empty() {
            d = d.note(format!(
                "the values of `{exp}` are: {}",
                candidates.join(", ")
            ));
        }
        self.diags.push(d);
    }

    fn compare(&mut self, lhs: &'a Term, op: CmpOp, rhs: &'a Term, span: Span) {
        // The side whose type is known sets what the other side must be. A literal is checked
        // against a variable or call (not the other way round), so a unit fix names the literal.
        let lt = self.synth_quiet(lhs);
        let rt = self.synth_quiet(rhs);
        let (anchor, other) = if lt.is_some() && !(is_literal(lhs) && rt.is_some()) {
            (lhs, rhs)
        } else if rt.is_some() {
            (rhs, lhs)
        } else {
            (lhs, rhs)
        };
        let ty = match self.synth(anchor) {
            Some(t) => {
                self.compare_side(other, t, anchor);
                t
            }
            None => match self.synth(other) {
                Some(t) => {
                    self.check_term(anchor, t);
                    t
                }
                None => {
                    // Neither side says what type it is: a constant must then name one value.
                    for side in [anchor, other] {
                        if let Term::Symbol(sym) = side {
                            self.unresolved_constant(sym);
                        }
                    }
                    Type::Error
                }
            },
        };
        if !matches!(op, CmpOp::Eq | CmpOp::Ne) && !ty.is_numeric() {
            self.diags.push(
                Diagnostic::error(
                    codes::NOT_ORDERED,
                    format!(
                        "`{}` compares numbers, not `{}` values",
                        op.symbol(),
                        ty.display(self.symbols)
                    ),
                )
                .at(self.file, span, "an ordering comparison")
                .help("use `=` or `!=` for enum values, actions and other non-numbers"),
            );
        }
    }

    /// The type of a term without reporting anything (calls are resolved later, once).
    fn synth_quiet(&self, t: &Term) -> Option<Type> {
        match t {
            Term::Var(v) => self.vars.get(v.name.as_str()).map(|i| i.ty),
            Term::Number { unit, .. } => Some(literal_type(*unit)),
            Term::Call { name, .. } => match self.symbols.lookup(self.module, &name.name) {
                Lookup::Found(b) => Some(self.symbols.sig(b.def).result.unwrap_or(Type::Error)),
                _ => Some(Type::Error),
            },
            Term::Symbol(s) => {
                if Action::from_name(&s.name).is_some() {
                    Some(Type::Action)
                } else if bool_value(&s.name).is_some() {
                    Some(Type::Bool)
                } else {
                    None
                }
            }
            Term::Wildcard(_) => None,
        }
    }

    /// Check one side of a comparison against the other side's type.
    fn compare_side(&mut self, side: &'a Term, ty: Type, other: &'a Term) {
        if let Term::Number { value, unit, span } = side {
            let found = literal_type(*unit);
            if !found.agrees(ty) && ty.is_numeric() {
                let what = match other {
                    Term::Var(v) => format!("`{}` is `{}`", v.name, ty.display(self.symbols)),
                    Term::Call { name, .. } => {
                        format!("`{}` gives `{}`", name.name, ty.display(self.symbols))
                    }
                    _ => format!("this is `{}`", ty.display(self.symbols)),
                };
                let d = self.unit_error(*value, *unit, *span, ty, Some((other.span(), what)));
                self.diags.push(d);
                return;
            }
        }
        self.check_term(side, ty);
    }

    /// A TRP rule's action: a primitive, or a TRP called with explicit or implicit arguments.
    fn action(&mut self, action: &'a ActionRef, own: &Signature) {
        let name = &action.name;
        if let Some(a) = Action::from_name(&name.name) {
            if a == Action::Nil {
                self.diags.push(
                    Diagnostic::error(codes::BAD_ACTION, "`nil` is not an action a rule can take")
                        .at(self.file, name.span, "`nil` means the goal is achieved")
                        .help("write the condition as the TRP's first rule: `goal Condition.`"),
                );
                return;
            }
            self.res
                .names
                .insert((self.module, name.span), Res::Action(a));
            if let Some(args) = &action.args {
                self.diags.push(
                    Diagnostic::error(
                        codes::WRONG_ARITY,
                        format!("the primitive action `{}` takes no arguments", name.name),
                    )
                    .at(
                        self.file,
                        action.span,
                        format!("{} argument(s)", args.len()),
                    )
                    .help(format!("write `{}`", name.name)),
                );
            }
            return;
        }
        match self.symbols.lookup(self.module, &name.name) {
            Lookup::Found(b) if self.symbols.def(b.def).kind == DefKind::Trp => {
                self.record_use(b, name, true);
                let sig = self.symbols.sig(b.def);
                match &action.args {
                    Some(args) => self.args(name, args, action.span, sig),
                    None => {
                        let same = sig.params.len() == own.params.len()
                            && sig
                                .params
                                .iter()
                                .zip(&own.params)
                                .all(|(a, b)| a.ty.agrees(b.ty));
                        if !same {
                            self.diags.push(
                                Diagnostic::error(
                                    codes::WRONG_ARITY,
                                    format!(
                                        "`{}` cannot be called with this TRP's own parameters",
                                        name.name
                                    ),
                                )
                                .at(self.file, name.span, "no arguments given")
                                .label(
                                    self.file,
                                    self.symbols.def(b.def).span,
                                    "its parameters differ",
                                )
                                .help(format!("pass the arguments: `{}(...)`", name.name)),
                            );
                        }
                    }
                }
            }
            Lookup::Found(b) => {
                let d = self.symbols.def(b.def);
                self.diags.push(
                    Diagnostic::error(
                        codes::BAD_ACTION,
                        format!("`{}` is a {}, not an action", name.name, d.kind.describe()),
                    )
                    .at(self.file, name.span, "not a primitive action or a TRP")
                    .note("an action is go_fwd, go_backward, turn_left, turn_right, stop or a TRP"),
                );
            }
            Lookup::Poisoned => {}
            Lookup::Ambiguous(_) => {
                self.callee(name);
            }
            Lookup::NotFound => {
                let search = self.res.take_suggestion();
                let trps: Vec<String> = if !search {
                    Vec::new()
                } else {
                    self.symbols
                        .visible_names(self.module)
                        .into_iter()
                        .filter(|(_, d)| self.symbols.def(*d).kind == DefKind::Trp)
                        .map(|(n, _)| n)
                        .collect()
                };
                let mut d =
                    Diagnostic::error(codes::BAD_ACTION, format!("unknown action `{}`", name.name))
                        .at(
                            self.file,
                            name.span,
                            "not a primitive action or a TRP in scope",
                        );
                if let Some(s) = suggest::closest(
                    &name.name,
                    PRIMITIVE_ACTIONS
                        .iter()
                        .copied()
                        .filter(|a| *a != "nil")
                        .chain(trps.iter().map(String::as_str)),
                ) {
                    d = d
                        .help(format!("did you mean `{s}`?"))
                        .fix(self.file, name.span, s);
                } else {
                    d = d.note(
                        "an action is go_fwd, go_backward, turn_left, turn_right, stop or a TRP",
                    );
                }
                self.diags.push(d);
            }
        }
        if let Some(args) = &action.args {
            if Action::from_name(&name.name).is_none()
                && !matches!(self.res.get(self.module, name.span), Some(Res::Def(_)))
            {
                for a in args {
                    self.synth(a);
                }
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
