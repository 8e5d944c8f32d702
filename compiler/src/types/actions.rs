//! TRP rule actions: a primitive, or a TRP called with explicit or implicit arguments.

use super::*;

impl<'a> Cx<'a, '_> {
    /// A TRP rule's action: a primitive, or a TRP called with explicit or implicit arguments.
    pub(super) fn action(&mut self, action: &'a ActionRef, own: &DefSignature) {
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
                .insert(NodeId::new(self.module, name.id), Res::Action(a));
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
                && !matches!(self.res.of(self.module, name), Some(Res::Def(_)))
            {
                for a in args {
                    self.synth(a);
                }
            }
        }
    }
}
