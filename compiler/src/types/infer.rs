//! Type inference and checking of terms and comparisons: each variable's type from its first
//! use, every term against the type its position expects, recorded for the semantic model.

use super::*;

impl<'a> Cx<'a, '_> {
    /// Remember the type of a term for the semantic model (the error type is not a type).
    pub(super) fn note_type(&mut self, t: &Term, ty: Option<CheckedType>) {
        if let Some(ty) = ty.filter(|t| *t != CheckedType::Error) {
            self.res
                .term_types
                .insert(NodeId::new(self.module, t.id()), ty);
        }
    }

    /// The type of a term if it can be known without context.
    pub(super) fn synth(&mut self, t: &'a Term) -> Option<CheckedType> {
        let ty = self.synth_inner(t);
        self.note_type(t, ty);
        ty
    }

    pub(super) fn synth_inner(&mut self, t: &'a Term) -> Option<CheckedType> {
        match t {
            Term::Var(v) => self.vars.get(v.name.as_str()).map(|i| i.ty),
            Term::Wildcard { .. } => None,
            Term::Number { unit, .. } => Some(literal_type(*unit)),
            Term::Symbol(s) => self.symbol_any(s),
            Term::Call {
                name, args, span, ..
            } => Some(self.call_term(name, args, *span)),
        }
    }

    /// The value of a function call in a term.
    pub(super) fn call_term(&mut self, name: &Ident, args: &'a [Term], span: Span) -> CheckedType {
        let Some(def) = self.callee(name) else {
            for a in args {
                self.synth(a);
            }
            return CheckedType::Error;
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
                CheckedType::Error
            }
        }
    }

    /// Check a term against the type its position expects.
    pub(super) fn check_term(&mut self, t: &'a Term, expected: CheckedType) {
        self.check_term_inner(t, expected);
        let ty = match t {
            Term::Var(v) => self.vars.get(v.name.as_str()).map(|i| i.ty),
            Term::Wildcard { .. } => Some(expected),
            Term::Number { unit, .. } => Some(literal_type(*unit)),
            Term::Symbol(_) | Term::Call { .. } => {
                // Already noted by `synth` for a call; a constant has the expected type.
                self.res
                    .type_of(NodeId::new(self.module, t.id()))
                    .or(Some(expected))
            }
        };
        self.note_type(t, ty);
    }

    pub(super) fn check_term_inner(&mut self, t: &'a Term, expected: CheckedType) {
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
            Term::Wildcard { .. } => {}
            Term::Number {
                value, unit, span, ..
            } => {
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
            Term::Call {
                name, args, span, ..
            } => {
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

    pub(super) fn compare(&mut self, lhs: &'a Term, op: CmpOp, rhs: &'a Term, span: Span) {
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
                    CheckedType::Error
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
    pub(super) fn synth_quiet(&self, t: &Term) -> Option<CheckedType> {
        match t {
            Term::Var(v) => self.vars.get(v.name.as_str()).map(|i| i.ty),
            Term::Number { unit, .. } => Some(literal_type(*unit)),
            Term::Call { name, .. } => match self.symbols.lookup(self.module, &name.name) {
                Lookup::Found(b) => {
                    Some(self.symbols.sig(b.def).result.unwrap_or(CheckedType::Error))
                }
                _ => Some(CheckedType::Error),
            },
            Term::Symbol(s) => {
                if Action::from_name(&s.name).is_some() {
                    Some(CheckedType::Action)
                } else if bool_value(&s.name).is_some() {
                    Some(CheckedType::Bool)
                } else {
                    None
                }
            }
            Term::Wildcard { .. } => None,
        }
    }

    /// Check one side of a comparison against the other side's type.
    pub(super) fn compare_side(&mut self, side: &'a Term, ty: CheckedType, other: &'a Term) {
        if let Term::Number {
            value, unit, span, ..
        } = side
        {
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
}
