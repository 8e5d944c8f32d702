//! Name resolution inside bodies: what each called name, constant and action means, with
//! "did you mean" suggestions and the `use` to add for a `nav` built-in not imported.

use super::*;

impl<'a> Cx<'a, '_> {
    /// Remember that `name` here refers to the definition `b` binds (for lowering, the
    /// unused-import lint and the hierarchy), as a call or as a TRP rule's action.
    pub(super) fn record_use(&mut self, b: Binding, name: &Ident, as_action: bool) {
        if let Some(i) = b.import {
            self.res.used_imports.insert(i);
        }
        self.res
            .names
            .insert(NodeId::new(self.module, name.id), Res::Def(b.def));
        self.res.refs.push(Ref {
            from: self.owner,
            to: b.def,
            span: name.span,
            as_action,
        });
    }

    /// Resolve a called name, reporting unknown and ambiguous names.
    pub(super) fn callee(&mut self, name: &Ident) -> Option<DefId> {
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

    pub(super) fn unknown_callable(&mut self, name: &Ident) {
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

    pub(super) fn nav_exports(&self) -> Vec<&str> {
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

    /// A lower-case constant with no expected type: an action, a Boolean, or the one enum
    /// value of that name in scope.
    pub(super) fn symbol_any(&mut self, s: &Ident) -> Option<CheckedType> {
        if let Some(a) = Action::from_name(&s.name) {
            self.res
                .names
                .insert(NodeId::new(self.module, s.id), Res::Action(a));
            return Some(CheckedType::Action);
        }
        if let Some(b) = bool_value(&s.name) {
            self.res
                .names
                .insert(NodeId::new(self.module, s.id), Res::Bool(b));
            return Some(CheckedType::Bool);
        }
        let owners = self.enums_with_variant(&s.name);
        if let [(def, idx)] = owners[..] {
            self.res
                .names
                .insert(NodeId::new(self.module, s.id), Res::Variant(def, idx));
            return Some(CheckedType::Enum(def));
        }
        None
    }

    /// Enums visible in this module (and every enum of the program, for "belongs to" hints)
    /// that have a variant `name`.
    pub(super) fn enums_with_variant(&self, name: &str) -> Vec<(DefId, u32)> {
        self.symbols
            .variant_index
            .get(name)
            .cloned()
            .unwrap_or_default()
    }

    pub(super) fn check_symbol(&mut self, s: &Ident, expected: CheckedType) {
        let name = s.name.as_str();
        match expected {
            CheckedType::Error => {
                self.symbol_any(s);
            }
            CheckedType::Action => match Action::from_name(name) {
                Some(a) => {
                    self.res
                        .names
                        .insert(NodeId::new(self.module, s.id), Res::Action(a));
                }
                None => self.unknown_value(s, expected, PRIMITIVE_ACTIONS.to_vec()),
            },
            CheckedType::Bool => match bool_value(name) {
                Some(b) => {
                    self.res
                        .names
                        .insert(NodeId::new(self.module, s.id), Res::Bool(b));
                }
                None => self.unknown_value(s, expected, vec!["true", "false"]),
            },
            CheckedType::Enum(def) => {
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
                            .insert(NodeId::new(self.module, s.id), Res::Variant(def, i as u32));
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
    pub(super) fn unresolved_constant(&mut self, s: &Ident) {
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

    pub(super) fn unknown_value(
        &mut self,
        s: &Ident,
        expected: CheckedType,
        candidates: Vec<&str>,
    ) {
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
}
