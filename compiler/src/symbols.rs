//! The program's definitions and each module's scope.
//!
//! [`collect`] walks every loaded module once: it gives each enum, predicate, concept and TRP a
//! [`DefId`], reports duplicate definitions (with both spans), resolves `use` declarations
//! (name not exported, failed modules) and computes each callable's [`DefSignature`]. Lookups
//! ([`Symbols::lookup`]) then answer "what does this name mean in this module".

use crate::codes;
use crate::diagnostics::Diagnostic;
use crate::load::{Loaded, ModuleId, ModuleKind};
use crate::suggest;
use crate::types::FastHash;
use std::collections::{HashMap, HashSet};
use trp_grammar::ast::{AstId, ItemKind, Mode, PredBody, Span, TypeRef, UseNames};

/// Index of a definition in [`Symbols::defs`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DefId(pub u32);

impl DefId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A checked type. Units are types: `Meters`, `Radians`, `Real` (no unit).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CheckedType {
    State,
    Landmark,
    Pose,
    Point,
    Meters,
    Radians,
    Real,
    Bool,
    Action,
    Enum(DefId),
    /// Something already reported; compatible with everything, so errors do not cascade.
    Error,
}

/// The built-in types, always in scope (and importable from `nav`).
pub const BUILTIN_TYPES: [(&str, CheckedType); 9] = [
    ("State", CheckedType::State),
    ("Landmark", CheckedType::Landmark),
    ("Pose", CheckedType::Pose),
    ("Point", CheckedType::Point),
    ("Meters", CheckedType::Meters),
    ("Radians", CheckedType::Radians),
    ("Real", CheckedType::Real),
    ("Bool", CheckedType::Bool),
    ("Action", CheckedType::Action),
];

impl CheckedType {
    pub fn is_numeric(self) -> bool {
        matches!(
            self,
            CheckedType::Meters | CheckedType::Radians | CheckedType::Real | CheckedType::Error
        )
    }

    /// Two types agree (the error type agrees with everything).
    pub fn agrees(self, other: CheckedType) -> bool {
        self == other || self == CheckedType::Error || other == CheckedType::Error
    }

    pub fn display(self, symbols: &Symbols) -> String {
        match self {
            CheckedType::Enum(id) => symbols.def(id).name.clone(),
            CheckedType::Error => "{unknown}".to_string(),
            other => BUILTIN_TYPES
                .iter()
                .find(|(_, t)| *t == other)
                .map(|(n, _)| n.to_string())
                .unwrap_or_default(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DefKind {
    Enum,
    /// `pred ... { clauses }`
    Pred,
    /// `extern pred ...;`
    ExternPred,
    Concept,
    Trp,
}

impl DefKind {
    pub fn describe(self) -> &'static str {
        match self {
            DefKind::Enum => "enum",
            DefKind::Pred | DefKind::ExternPred => "predicate",
            DefKind::Concept => "concept",
            DefKind::Trp => "TRP",
        }
    }
}

#[derive(Debug, Clone)]
pub struct Def {
    pub name: String,
    pub kind: DefKind,
    pub module: ModuleId,
    /// Index of the item in its module.
    pub item: usize,
    /// The span of the defining name.
    pub span: Span,
    /// The id of the defining name (its node in [`crate::semantics`]).
    pub name_id: AstId,
    /// The item had syntax errors: its body is not checked.
    pub broken: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ParamSig {
    pub mode: Mode,
    pub ty: CheckedType,
    pub name: String,
    pub span: Span,
}

/// Parameters and result of a callable (empty for enums).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DefSignature {
    pub params: Vec<ParamSig>,
    pub result: Option<CheckedType>,
}

/// What a name in a `use` stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImportKind {
    Def(DefId),
    /// `use nav::{State}`: a built-in type, in scope anyway.
    BuiltinType,
    /// `use m::*;`
    Glob(ModuleId),
}

/// One imported name (or glob) in a module.
#[derive(Debug, Clone)]
pub struct Import {
    pub module: ModuleId,
    pub name: String,
    pub span: Span,
    pub kind: ImportKind,
}

/// Index into [`Symbols::imports`].
pub type ImportId = usize;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Binding {
    pub def: DefId,
    /// `None` for a module's own definitions.
    pub import: Option<ImportId>,
}

/// The names visible in one module.
#[derive(Debug, Clone, Default)]
pub struct Scope {
    pub names: HashMap<String, Binding, FastHash>,
    pub globs: Vec<ImportId>,
    /// Names imported from modules that failed to load: their uses are not reported again.
    pub poisoned: HashSet<String>,
    /// A glob import from a module that failed to load: no unknown name is reported here.
    pub poisoned_glob: bool,
}

/// The answer of [`Symbols::lookup`].
#[derive(Debug, Clone, PartialEq)]
pub enum Lookup {
    Found(Binding),
    /// Provided by several glob imports.
    Ambiguous(Vec<(DefId, ImportId)>),
    /// Unknown, but a failed import may have provided it: say nothing more.
    Poisoned,
    NotFound,
}

#[derive(Debug, Clone, Default)]
pub struct Symbols {
    pub defs: Vec<Def>,
    /// By [`DefId`].
    pub sigs: Vec<DefSignature>,
    /// Enum variant names by [`DefId`] (empty for other definitions).
    pub variants: Vec<Vec<(String, Span)>>,
    pub scopes: Vec<Scope>,
    pub imports: Vec<Import>,
    /// Imports used by type names (recorded by [`Symbols::resolve_type`]).
    pub used_type_imports: std::cell::RefCell<HashSet<ImportId>>,
    /// The standard library's module.
    pub nav: Option<ModuleId>,
    /// "Did you mean" searches for types so far (see [`crate::types::SUGGESTION_BUDGET`]).
    pub type_suggestions: std::cell::Cell<usize>,
    /// Every enum value name: the enums that have it, with its index in each.
    pub variant_index: HashMap<String, Vec<(DefId, u32)>, FastHash>,
}

impl Symbols {
    pub fn def(&self, id: DefId) -> &Def {
        &self.defs[id.index()]
    }

    pub fn sig(&self, id: DefId) -> &DefSignature {
        &self.sigs[id.index()]
    }

    pub fn ids(&self) -> impl Iterator<Item = DefId> {
        (0..self.defs.len() as u32).map(DefId)
    }

    /// The definitions a module itself makes, by name.
    pub fn locals(&self, module: ModuleId) -> impl Iterator<Item = (&str, DefId)> + '_ {
        self.scopes[module]
            .names
            .iter()
            .filter(|(_, b)| b.import.is_none())
            .map(|(n, b)| (n.as_str(), b.def))
    }

    pub fn local(&self, module: ModuleId, name: &str) -> Option<DefId> {
        match self.scopes.get(module)?.names.get(name) {
            Some(b) if b.import.is_none() => Some(b.def),
            _ => None,
        }
    }

    /// What `name` means in `module`: own definitions and explicit imports first, then globs.
    pub fn lookup(&self, module: ModuleId, name: &str) -> Lookup {
        let Some(scope) = self.scopes.get(module) else {
            return Lookup::NotFound;
        };
        if let Some(b) = scope.names.get(name) {
            return Lookup::Found(*b);
        }
        let mut found: Vec<(DefId, ImportId)> = Vec::new();
        for &g in &scope.globs {
            if let ImportKind::Glob(target) = self.imports[g].kind {
                if let Some(def) = self.local(target, name) {
                    if !found.iter().any(|(d, _)| *d == def) {
                        found.push((def, g));
                    }
                }
            }
        }
        match found.len() {
            0 if scope.poisoned.contains(name) || scope.poisoned_glob => Lookup::Poisoned,
            0 => Lookup::NotFound,
            1 => Lookup::Found(Binding {
                def: found[0].0,
                import: Some(found[0].1),
            }),
            _ => Lookup::Ambiguous(found),
        }
    }

    /// Every name visible in a module (for "did you mean" suggestions).
    pub fn visible_names(&self, module: ModuleId) -> Vec<(String, DefId)> {
        let Some(scope) = self.scopes.get(module) else {
            return Vec::new();
        };
        let mut out: Vec<(String, DefId)> = scope
            .names
            .iter()
            .map(|(n, b)| (n.clone(), b.def))
            .collect();
        for &g in &scope.globs {
            if let ImportKind::Glob(target) = self.imports[g].kind {
                out.extend(self.locals(target).map(|(n, d)| (n.to_string(), d)));
            }
        }
        out.sort();
        out
    }

    /// The type a type name denotes in a module, reporting unknown names.
    pub fn resolve_type(
        &self,
        module: ModuleId,
        file: usize,
        ty: &TypeRef,
        diags: &mut Vec<Diagnostic>,
    ) -> CheckedType {
        let name = ty.name.name.as_str();
        if let Some((_, t)) = BUILTIN_TYPES.iter().find(|(n, _)| *n == name) {
            // Built-in types are in scope anyway, but they count as a use of `use nav::*`.
            if let Some(scope) = self.scopes.get(module) {
                if let Some(nav) = self.nav {
                    for &g in &scope.globs {
                        if self.imports[g].kind == ImportKind::Glob(nav) {
                            self.used_type_imports.borrow_mut().insert(g);
                        }
                    }
                }
            }
            return *t;
        }
        let found = self.lookup(module, name);
        if let Lookup::Found(Binding {
            import: Some(i), ..
        }) = found
        {
            self.used_type_imports.borrow_mut().insert(i);
        }
        match found {
            Lookup::Found(b) if self.def(b.def).kind == DefKind::Enum => CheckedType::Enum(b.def),
            Lookup::Found(b) => {
                let d = self.def(b.def);
                diags.push(
                    Diagnostic::error(codes::UNKNOWN_TYPE, format!("`{name}` is not a type")).at(
                        file,
                        ty.name.span,
                        format!("this is a {}", d.kind.describe()),
                    ),
                );
                CheckedType::Error
            }
            Lookup::Poisoned => CheckedType::Error,
            Lookup::Ambiguous(_) | Lookup::NotFound => {
                let mut candidates: Vec<String> =
                    BUILTIN_TYPES.iter().map(|(n, _)| n.to_string()).collect();
                // Each search scans every visible name: only the first few errors (the ones
                // shown) get one.
                self.type_suggestions.set(self.type_suggestions.get() + 1);
                if self.type_suggestions.get() <= crate::types::SUGGESTION_BUDGET {
                    candidates.extend(
                        self.visible_names(module)
                            .into_iter()
                            .filter(|(_, d)| self.def(*d).kind == DefKind::Enum)
                            .map(|(n, _)| n),
                    );
                }
                let mut d =
                    Diagnostic::error(codes::UNKNOWN_TYPE, format!("unknown type `{name}`")).at(
                        file,
                        ty.name.span,
                        "not a built-in type or an enum in scope",
                    );
                if name == "LandmarkKind" {
                    d = d.help("it is in the standard library: add `use nav::{LandmarkKind};`");
                } else if let Some(s) =
                    suggest::closest(name, candidates.iter().map(String::as_str))
                {
                    d = d
                        .help(format!("a type with a similar name exists: `{s}`"))
                        .fix(file, ty.name.span, s);
                }
                diags.push(d);
                CheckedType::Error
            }
        }
    }
}

/// Primitive actions: the values of type `Action`.
pub const PRIMITIVE_ACTIONS: [&str; 6] = [
    "go_fwd",
    "go_backward",
    "turn_left",
    "turn_right",
    "stop",
    "nil",
];

/// Collect definitions, resolve imports, compute signatures.
pub fn collect(loaded: &Loaded, diags: &mut Vec<Diagnostic>) -> Symbols {
    let mut symbols = Symbols {
        scopes: vec![Scope::default(); loaded.modules.len()],
        nav: loaded
            .modules
            .iter()
            .position(|m| m.kind == ModuleKind::Nav),
        ..Symbols::default()
    };
    // 1. Own definitions.
    for (mid, module) in loaded.modules.iter().enumerate() {
        for (index, item) in module.ast.items.iter().enumerate() {
            let (name, kind) = match &item.kind {
                ItemKind::Enum(e) => (&e.name, DefKind::Enum),
                ItemKind::Pred(p) => (
                    &p.name,
                    match p.body {
                        PredBody::Extern => DefKind::ExternPred,
                        PredBody::Clauses { .. } => DefKind::Pred,
                    },
                ),
                ItemKind::Concept(c) => (&c.name, DefKind::Concept),
                ItemKind::Trp(t) => (&t.name, DefKind::Trp),
                ItemKind::Use(_) | ItemKind::Learn(_) | ItemKind::Grammar(_) => continue,
            };
            if name.name.is_empty() {
                continue;
            }
            if kind == DefKind::ExternPred && module.kind != ModuleKind::Nav {
                diags.push(
                    Diagnostic::error(
                        codes::UNKNOWN_EXTERN,
                        format!("`extern pred {}` is not provided by the runtime", name.name),
                    )
                    .at(
                        module.file,
                        name.span,
                        "only the standard library `nav` declares extern predicates",
                    )
                    .help(
                        match trp_runtime::nav::Builtin::from_name(&name.name) {
                            Some(_) => {
                                format!("import the built-in: `use nav::{{{}}};`", name.name)
                            }
                            None => "define it with clauses: `pred name(...) { ... }`".to_string(),
                        },
                    ),
                );
            }
            if BUILTIN_TYPES.iter().any(|(n, _)| *n == name.name) {
                diags.push(
                    Diagnostic::error(
                        codes::DUPLICATE_DEFINITION,
                        format!("`{}` is a built-in type and cannot be redefined", name.name),
                    )
                    .at(module.file, name.span, "redefines a built-in type")
                    .help("choose another name"),
                );
                continue;
            }
            if kind == DefKind::Trp && PRIMITIVE_ACTIONS.contains(&name.name.as_str()) {
                diags.push(
                    Diagnostic::error(
                        codes::DUPLICATE_DEFINITION,
                        format!(
                            "`{}` is a primitive action and cannot name a TRP",
                            name.name
                        ),
                    )
                    .at(
                        module.file,
                        name.span,
                        format!("a rule `{}.` would be ambiguous", name.name),
                    )
                    .help("choose another name"),
                );
                continue;
            }
            if let Some(prev) = symbols.local(mid, &name.name) {
                let p = symbols.def(prev);
                diags.push(
                    Diagnostic::error(
                        codes::DUPLICATE_DEFINITION,
                        format!("`{}` is defined twice", name.name),
                    )
                    .at(module.file, name.span, "defined again here")
                    .label(
                        module.file,
                        p.span,
                        format!(
                            "first defined here as {}",
                            suggest::with_article(p.kind.describe())
                        ),
                    )
                    .help("rename or remove one of them"),
                );
                continue;
            }
            let id = DefId(symbols.defs.len() as u32);
            symbols.defs.push(Def {
                name: name.name.clone(),
                kind,
                module: mid,
                item: index,
                span: name.span,
                name_id: name.id,
                broken: module.item_is_broken(item.span),
            });
            symbols.sigs.push(DefSignature::default());
            let variants = match &item.kind {
                ItemKind::Enum(e) => enum_variants(e, module.file, diags),
                _ => Vec::new(),
            };
            symbols.variants.push(variants);
            symbols.scopes[mid].names.insert(
                name.name.clone(),
                Binding {
                    def: id,
                    import: None,
                },
            );
        }
    }
    for id in symbols.ids().collect::<Vec<_>>() {
        for (i, (name, _)) in symbols.variants[id.index()].iter().enumerate() {
            symbols
                .variant_index
                .entry(name.clone())
                .or_default()
                .push((id, i as u32));
        }
    }
    // Names a syntax error may have swallowed are not reported as unknown.
    for (mid, module) in loaded.modules.iter().enumerate() {
        symbols.scopes[mid]
            .poisoned
            .extend(module.maybe_lost_names.iter().cloned());
    }
    // 2. Imports.
    for (mid, module) in loaded.modules.iter().enumerate() {
        for (index, item) in module.ast.items.iter().enumerate() {
            let ItemKind::Use(u) = &item.kind else {
                continue;
            };
            let target = module.imports.get(&index).copied().flatten();
            let path = u
                .path
                .iter()
                .map(|p| p.name.as_str())
                .collect::<Vec<_>>()
                .join("::");
            match &u.names {
                UseNames::Glob(span) => match target {
                    Some(t) => {
                        let id = symbols.imports.len();
                        symbols.imports.push(Import {
                            module: mid,
                            name: "*".to_string(),
                            span: *span,
                            kind: ImportKind::Glob(t),
                        });
                        symbols.scopes[mid].globs.push(id);
                    }
                    None => symbols.scopes[mid].poisoned_glob = true,
                },
                UseNames::Names(names) => {
                    for name in names {
                        let Some(t) = target else {
                            symbols.scopes[mid].poisoned.insert(name.name.clone());
                            continue;
                        };
                        import_name(&mut symbols, loaded, mid, t, &path, name, diags);
                    }
                }
            }
        }
    }
    // 3. Signatures (types resolve in the defining module's scope).
    for id in symbols.ids().collect::<Vec<_>>() {
        let def = symbols.def(id).clone();
        let module = &loaded.modules[def.module];
        let Some(item) = module.ast.items.get(def.item) else {
            continue;
        };
        let (params, result, kind_word) = match &item.kind {
            ItemKind::Pred(p) => (&p.params, p.result.as_ref(), None),
            ItemKind::Concept(c) => (&c.params, Some(&c.result), Some("concept")),
            ItemKind::Trp(t) => (&t.params, Some(&t.result), Some("TRP")),
            _ => continue,
        };
        let mut sig = DefSignature::default();
        let mut seen: HashMap<&str, Span> = HashMap::new();
        for p in params {
            if let Some(first) = seen.insert(&p.name.name, p.span) {
                diags.push(
                    Diagnostic::error(
                        codes::DUPLICATE_DEFINITION,
                        format!("parameter `{}` is declared twice", p.name.name),
                    )
                    .at(module.file, p.name.span, "declared again here")
                    .label(module.file, first, "first declared here")
                    .help("give each parameter its own name"),
                );
            }
            let mode = p.mode.unwrap_or(Mode::In);
            if let (Some(word), Some(m)) = (kind_word, p.mode) {
                if m != Mode::In {
                    diags.push(
                        Diagnostic::error(
                            codes::BAD_PARAM_MODE,
                            format!("the parameters of a {word} are inputs"),
                        )
                        .at(module.file, p.span, "not an input")
                        .help(format!(
                            "write `+{}: ...` or leave the mode out",
                            p.name.name
                        )),
                    );
                }
            }
            let ty = symbols.resolve_type(def.module, module.file, &p.ty, diags);
            sig.params.push(ParamSig {
                mode: if kind_word.is_some() { Mode::In } else { mode },
                ty,
                name: p.name.name.clone(),
                span: p.span,
            });
        }
        sig.result = result.map(|r| symbols.resolve_type(def.module, module.file, r, diags));
        if def.kind == DefKind::Trp {
            if let (Some(r), Some(t)) = (result, sig.result) {
                if !t.agrees(CheckedType::Action) {
                    diags.push(
                        Diagnostic::error(
                            codes::TRP_RESULT_NOT_ACTION,
                            "the result of a TRP is `Action`",
                        )
                        .at(
                            module.file,
                            r.name.span,
                            format!("found `{}`", t.display(&symbols)),
                        )
                        .help("write `-> Action`; a function with another result is a `concept`"),
                    );
                }
            }
        }
        symbols.sigs[id.index()] = sig;
    }
    symbols
}

fn enum_variants(
    e: &trp_grammar::ast::EnumDecl,
    file: usize,
    diags: &mut Vec<Diagnostic>,
) -> Vec<(String, Span)> {
    let mut out: Vec<(String, Span)> = Vec::new();
    let mut seen: HashMap<&str, Span> = HashMap::new();
    for v in &e.variants {
        if let Some(first) = seen.get(v.name.name.as_str()) {
            diags.push(
                Diagnostic::error(
                    codes::DUPLICATE_DEFINITION,
                    format!(
                        "enum value `{}` is listed twice in `{}`",
                        v.name.name, e.name.name
                    ),
                )
                .at(file, v.name.span, "listed again here")
                .label(file, *first, "first listed here"),
            );
            continue;
        }
        seen.insert(&v.name.name, v.name.span);
        out.push((v.name.name.clone(), v.name.span));
    }
    out
}

fn import_name(
    symbols: &mut Symbols,
    loaded: &Loaded,
    mid: ModuleId,
    target: ModuleId,
    path: &str,
    name: &trp_grammar::ast::Ident,
    diags: &mut Vec<Diagnostic>,
) {
    let file = loaded.modules[mid].file;
    let is_nav = loaded.modules[target].kind == ModuleKind::Nav;
    let kind = if is_nav && BUILTIN_TYPES.iter().any(|(n, _)| *n == name.name) {
        ImportKind::BuiltinType
    } else if let Some(def) = symbols.local(target, &name.name) {
        ImportKind::Def(def)
    } else {
        let mut d = Diagnostic::error(
            codes::NOT_EXPORTED,
            format!("module `{path}` has no definition `{}`", name.name),
        )
        .at(file, name.span, format!("not defined in `{path}`"));
        // Imports of the target may not be resolved yet: look at its `use` declarations.
        let reimport = loaded.modules[target]
            .ast
            .items
            .iter()
            .find_map(|it| match &it.kind {
                ItemKind::Use(u) => match &u.names {
                    UseNames::Names(ns) if ns.iter().any(|n| n.name == name.name) => Some(
                        u.path
                            .iter()
                            .map(|p| p.name.as_str())
                            .collect::<Vec<_>>()
                            .join("::"),
                    ),
                    _ => None,
                },
                _ => None,
            });
        if let Some(from) = reimport {
            d = d
                .note(format!(
                    "`{path}` imports `{}` from `{from}` itself; names are exported only by the module that defines them",
                    name.name
                ))
                .help(format!("import it from where it is defined: `use {from}::{{{}}};`", name.name));
        } else {
            // `nav` also exports the built-in types (`State`, `Landmark`, ...).
            let builtin = BUILTIN_TYPES
                .iter()
                .filter(|_| is_nav)
                .map(|(n, _)| n.to_string());
            let names: Vec<String> = symbols
                .locals(target)
                .map(|(n, _)| n.to_string())
                .chain(builtin)
                .collect();
            if let Some(s) = suggest::closest(&name.name, names.iter().map(String::as_str)) {
                d = d.help(format!("a definition with a similar name exists: `{s}`"));
            }
        }
        diags.push(d);
        symbols.scopes[mid].poisoned.insert(name.name.clone());
        return;
    };
    let id = symbols.imports.len();
    symbols.imports.push(Import {
        module: mid,
        name: name.name.clone(),
        span: name.span,
        kind,
    });
    let ImportKind::Def(def) = kind else { return };
    match symbols.scopes[mid].names.get(&name.name).copied() {
        Some(prev) if prev.def == def => {}
        Some(prev) => {
            let (span, what) = match prev.import {
                Some(i) => (symbols.imports[i].span, "first imported here"),
                None => (symbols.def(prev.def).span, "defined here"),
            };
            diags.push(
                Diagnostic::error(
                    codes::DUPLICATE_DEFINITION,
                    format!("the name `{}` is defined twice in this module", name.name),
                )
                .at(file, name.span, format!("imported from `{path}` here"))
                .label(file, span, what)
                .help(format!(
                    "remove the import or rename one of the definitions of `{}`",
                    name.name
                )),
            );
        }
        None => {
            symbols.scopes[mid].names.insert(
                name.name.clone(),
                Binding {
                    def,
                    import: Some(id),
                },
            );
        }
    }
}
