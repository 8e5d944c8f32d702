//! One document, checked: its text, its tokens (lexed on first use) and the compiler's [`Compilation`] of it (with
//! the `use`d files read from the editor's open buffers first, then from disk), and the
//! lookups every request shares (which item and rule a byte is in, what a name means, the
//! variables of a rule).
//!
//! An `Analysis` is immutable: an edit makes a new one. Building it is the whole cost of a
//! request on a fresh edit; afterwards hover, completion and the rest only read it.

use crate::text::LineIndex;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use trp_compiler::diagnostics::FileId;
use trp_compiler::load::{ModuleId, ModuleKind};
use trp_compiler::semantics::NodeId;
use trp_compiler::symbols::{DefId, DefKind};
use trp_compiler::{Compilation, FileLoader, FsLoader};
use trp_grammar::ast::{
    ActionRef, Ident, Item, ItemKind, Literal, PredBody, Span, Term, TrpRuleKind,
};
use trp_grammar::lexer::{self, Token};

/// Reads the editor's open buffers first (unsaved text is what the user sees), then disk.
pub struct Overlay<'a> {
    pub open: &'a HashMap<PathBuf, String>,
}

impl FileLoader for Overlay<'_> {
    fn read(&self, path: &Path) -> std::io::Result<Vec<u8>> {
        let key = trp_compiler::load::normalize(path);
        match self.open.get(&key) {
            Some(text) => Ok(text.clone().into_bytes()),
            None => FsLoader.read(path),
        }
    }
}

/// What a token is, for highlighting and for completion's look at the text before the cursor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TokKind {
    Keyword,
    Lower,
    Upper,
    /// `_` or `_Name`.
    Underscore,
    Number,
    Comment,
    /// `:-`, `<`, `=`, `+`, ...
    Operator,
    /// Brackets and separators.
    Punct,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tok {
    pub span: Span,
    pub kind: TokKind,
}

/// The scope of a variable: the rule it occurs in, or for a parameter of a TRP or concept,
/// the whole item (its rules all see the parameters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarScope {
    Rule { item: usize, rule: usize },
    Item(usize),
}

/// Every occurrence of one variable in its scope, the defining one (a parameter's name or the
/// first occurrence) first.
#[derive(Debug, Clone)]
pub struct VarUses {
    pub name: String,
    pub scope: VarScope,
    pub spans: Vec<Span>,
}

pub struct Analysis {
    /// The normalized path the document was checked under (`use` is relative to it).
    pub path: PathBuf,
    pub text: String,
    pub index: LineIndex,
    pub compilation: Compilation,
    /// The document's file and module in the compilation.
    pub file: FileId,
    pub module: ModuleId,
    /// The document's tokens, lexed on first use (see [`Analysis::tokens`]).
    tokens: std::sync::OnceLock<Vec<Tok>>,
}

impl Analysis {
    /// Check `text` as the file at `path`, reading what it `use`s through `open` and disk.
    pub fn new(path: &Path, text: String, open: &HashMap<PathBuf, String>) -> Self {
        let path = trp_compiler::load::normalize(path);
        let name = path.to_string_lossy().into_owned();
        let compilation = trp_compiler::compile_source_with(&name, &text, &Overlay { open });
        Self::from_compilation(path, text, compilation)
    }

    /// [`Analysis::new`] for a text whose parse is in hand (`parsed` must be
    /// `trp_grammar::parse(&text)`; see [`crate::reparse`]): the same analysis, without
    /// parsing the text again.
    pub fn with_parse(
        path: &Path,
        text: String,
        parsed: trp_grammar::Parsed,
        open: &HashMap<PathBuf, String>,
    ) -> Self {
        let path = trp_compiler::load::normalize(path);
        let name = path.to_string_lossy().into_owned();
        let compilation =
            trp_compiler::compile_parsed_with(&name, text.clone(), parsed, &Overlay { open });
        Self::from_compilation(path, text, compilation)
    }

    fn from_compilation(path: PathBuf, text: String, compilation: Compilation) -> Self {
        let module = compilation
            .semantics
            .loaded
            .modules
            .iter()
            .position(|m| m.kind == ModuleKind::Root)
            .unwrap_or(0);
        let file = compilation
            .semantics
            .loaded
            .modules
            .get(module)
            .map_or(0, |m| m.file);
        // The token list and the node table are built on first use (or by `warm` when the
        // server is idle): diagnostics need neither, and they are what an edit waits for.
        Analysis {
            path,
            index: LineIndex::new(&text),
            text,
            compilation,
            file,
            module,
            tokens: std::sync::OnceLock::new(),
        }
    }

    /// Take the document's text and tree out of this (stale) analysis, if the text parsed
    /// without syntax errors: the next check re-parses only what an edit changed in it.
    /// The analysis is left without its tree; it is only fit to be dropped.
    pub fn take_clean_parse(&mut self) -> Option<(String, trp_grammar::ast::Module)> {
        let m = self
            .compilation
            .semantics
            .loaded
            .modules
            .get_mut(self.module)?;
        if m.kind != ModuleKind::Root || !m.syntax_errors.is_empty() || !m.ast.errors.is_empty() {
            return None;
        }
        let empty = trp_grammar::ast::Module {
            docs: Vec::new(),
            items: Vec::new(),
            trailing_comments: Vec::new(),
            errors: Vec::new(),
            span: Span::default(),
        };
        let module = std::mem::replace(&mut m.ast, empty);
        Some((std::mem::take(&mut self.text), module))
    }

    /// The document's tokens, comments included.
    pub fn tokens(&self) -> &[Tok] {
        self.tokens.get_or_init(|| tokens(&self.text))
    }

    /// Build what requests read (the tokens, the node table) now, so that the first request
    /// after an edit does not pay for it; the server calls this when it has nothing to do.
    pub fn warm(&self) {
        let _ = self.tokens();
        let _ = self.compilation.semantics.nodes(self.module);
    }

    pub fn ast(&self) -> &trp_grammar::ast::Module {
        &self.compilation.semantics.loaded.modules[self.module].ast
    }

    pub fn slice(&self, span: Span) -> &str {
        self.text.get(span.range()).unwrap_or("")
    }

    /// The path of a file of the compilation, if it is a file on disk (not `nav`).
    pub fn file_path(&self, file: FileId) -> Option<&Path> {
        let m = self
            .compilation
            .semantics
            .loaded
            .modules
            .iter()
            .find(|m| m.file == file)?;
        (m.kind != ModuleKind::Nav).then_some(m.path.as_path())
    }

    pub fn module_file(&self, module: ModuleId) -> Option<FileId> {
        self.compilation
            .semantics
            .loaded
            .modules
            .get(module)
            .map(|m| m.file)
    }

    /// The index of the item containing `offset` (its end included: the cursor after `}`).
    pub fn item_at(&self, offset: usize) -> Option<usize> {
        self.ast()
            .items
            .iter()
            .position(|i| contains(i.span, offset))
    }

    /// The innermost node at `offset` in this document.
    pub fn node_at(&self, offset: usize) -> Option<NodeId> {
        self.compilation.semantics.node_at(self.file, offset)
    }

    /// The definition whose defining name is at `span` of `module`.
    pub fn def_named_at(&self, module: ModuleId, span: Span) -> Option<DefId> {
        let symbols = &self.compilation.semantics.symbols;
        symbols
            .ids()
            .find(|&d| symbols.def(d).module == module && symbols.def(d).span == span)
    }

    /// The definition meant by the name at `offset`: a reference to it or its defining name.
    pub fn def_at(&self, offset: usize) -> Option<(DefId, Span)> {
        let sem = &self.compilation.semantics;
        let node = self.node_at(offset)?;
        let span = sem.node(node)?.span;
        match sem.resolution(node) {
            Some(trp_compiler::types::Res::Def(d)) => return Some((d, span)),
            // An enum value is not its enum.
            Some(_) => return None,
            None => {}
        }
        if let Some(d) = self.def_named_at(self.module, span) {
            return Some((d, span));
        }
        // A name in `use m::{x}` resolves through the import table.
        let symbols = &sem.symbols;
        symbols
            .imports
            .iter()
            .find(|i| i.module == self.module && i.span == span)
            .and_then(|i| match i.kind {
                trp_compiler::symbols::ImportKind::Def(d) => Some((d, span)),
                _ => None,
            })
    }

    /// The item of a definition (in whatever module defines it).
    pub fn def_item(&self, def: DefId) -> Option<&Item> {
        let d = self.compilation.semantics.symbols.defs.get(def.index())?;
        self.compilation
            .semantics
            .loaded
            .modules
            .get(d.module)?
            .ast
            .items
            .get(d.item)
    }

    pub fn def_is_nav(&self, def: DefId) -> bool {
        let sem = &self.compilation.semantics;
        sem.symbols
            .defs
            .get(def.index())
            .is_some_and(|d| Some(d.module) == sem.symbols.nav)
    }

    /// The variable at `offset`, with every occurrence in its scope.
    pub fn var_at(&self, offset: usize) -> Option<VarUses> {
        let item_index = self.item_at(offset)?;
        let item = self.ast().items.get(item_index)?;
        let at = |id: &Ident| contains(id.span, offset);
        let (params, rules) = item_vars(item);
        if let Some(p) = params.iter().find(|p| at(p)) {
            return Some(self.param_uses(item_index, &p.name));
        }
        for (r, (rule_span, vars)) in rules.iter().enumerate() {
            if !contains(*rule_span, offset) {
                continue;
            }
            let hit = vars.iter().find(|v| at(v))?;
            if shares_params(item) && params.iter().any(|p| p.name == hit.name) {
                return Some(self.param_uses(item_index, &hit.name));
            }
            return Some(VarUses {
                name: hit.name.clone(),
                scope: VarScope::Rule {
                    item: item_index,
                    rule: r,
                },
                spans: vars
                    .iter()
                    .filter(|v| v.name == hit.name)
                    .map(|v| v.span)
                    .collect(),
            });
        }
        None
    }

    fn param_uses(&self, item_index: usize, name: &str) -> VarUses {
        let mut spans = Vec::new();
        if let Some(item) = self.ast().items.get(item_index) {
            let (params, rules) = item_vars(item);
            spans.extend(params.iter().filter(|p| p.name == name).map(|p| p.span));
            if shares_params(item) {
                for (_, vars) in &rules {
                    spans.extend(vars.iter().filter(|v| v.name == name).map(|v| v.span));
                }
            }
        }
        VarUses {
            name: name.to_string(),
            scope: VarScope::Item(item_index),
            spans,
        }
    }

    /// Names of the variables visible at `offset`: the item's parameters (TRPs, concepts) and
    /// every variable written in the rule under the cursor, read from the tokens so that a
    /// rule the parser could not build still offers its variables.
    pub fn vars_visible_at(&self, offset: usize) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        if let Some(item) = self.item_at(offset).and_then(|i| self.ast().items.get(i)) {
            if shares_params(item) {
                names.extend(item_vars(item).0.iter().map(|p| p.name.clone()));
            }
        }
        let (start, end) = self.rule_extent(offset);
        let types = self.type_names();
        let first = self
            .tokens()
            .partition_point(|t| (t.span.start as usize) < start);
        for t in &self.tokens()[first..] {
            if t.span.start as usize >= end {
                break;
            }
            if t.span.start as usize >= start
                && t.span.end as usize <= end
                && matches!(t.kind, TokKind::Upper | TokKind::Underscore)
                && !contains(t.span, offset)
            {
                let name = self.slice(t.span);
                if name != "_" && !types.contains(name) {
                    names.push(name.to_string());
                }
            }
        }
        names.sort();
        names.dedup();
        names
    }

    /// The byte range of the rule being written at `offset`, from the token after the previous
    /// `.`, `{` or `}` to the next `.` or `}`: the token stream knows rules the tree lost.
    pub fn rule_extent(&self, offset: usize) -> (usize, usize) {
        let is_stop = |t: &Tok| {
            t.kind == TokKind::Punct && matches!(self.slice(t.span), "." | "{" | "}" | ";")
        };
        let before = self
            .tokens()
            .partition_point(|t| (t.span.end as usize) <= offset);
        let start = self.tokens()[..before]
            .iter()
            .rev()
            .find(|t| is_stop(t))
            .map_or(0, |t| t.span.end as usize);
        let end = self.tokens()[before..]
            .iter()
            .find(|t| is_stop(t))
            .map_or(self.text.len(), |t| t.span.start as usize);
        (start, end)
    }

    /// The code tokens (no comments) that end at or before `offset`, last first.
    pub fn tokens_before(&self, offset: usize) -> impl Iterator<Item = &Tok> {
        let before = self
            .tokens()
            .partition_point(|t| (t.span.end as usize) <= offset);
        self.tokens()[..before]
            .iter()
            .rev()
            .filter(|t| t.kind != TokKind::Comment)
    }
}

impl Analysis {
    /// What the name at `offset` means, read from the scope rather than from the checker:
    /// for names in parts the checker did not see (an item with a syntax error, an error
    /// node of a rule being typed).
    pub fn lexical_res(&self, offset: usize) -> Option<(trp_compiler::types::Res, Span)> {
        use trp_compiler::symbols::Lookup;
        use trp_compiler::types::Res;
        let t = self
            .tokens()
            .iter()
            .find(|t| contains(t.span, offset) && t.kind == TokKind::Lower)?;
        let name = self.slice(t.span);
        let symbols = &self.compilation.semantics.symbols;
        let res = if let Lookup::Found(b) = symbols.lookup(self.module, name) {
            Res::Def(b.def)
        } else if let Some(act) = trp_runtime::Action::ALL
            .into_iter()
            .find(|a| a.name() == name)
        {
            Res::Action(act)
        } else if let Some(b) = trp_compiler::types::bool_value(name) {
            Res::Bool(b)
        } else {
            match symbols.variant_index.get(name).map(Vec::as_slice) {
                Some([(e, i)]) => Res::Variant(*e, *i),
                _ => return None,
            }
        };
        Some((res, t.span))
    }

    /// The type names visible in the document: the built-ins and the enums in scope.
    pub fn type_names(&self) -> std::collections::HashSet<String> {
        let symbols = &self.compilation.semantics.symbols;
        let mut out: std::collections::HashSet<String> = trp_compiler::symbols::BUILTIN_TYPES
            .iter()
            .map(|(n, _)| n.to_string())
            .collect();
        out.extend(
            symbols
                .visible_names(self.module)
                .into_iter()
                .filter(|(_, d)| symbols.def(*d).kind == DefKind::Enum)
                .map(|(n, _)| n),
        );
        out
    }
}

/// Does `span` contain `offset` (its end included)?
pub fn contains(span: Span, offset: usize) -> bool {
    span.start as usize <= offset && offset <= span.end as usize
}

/// TRP and concept rules see the item's parameters; a predicate's clauses bind their own.
fn shares_params(item: &Item) -> bool {
    matches!(item.kind, ItemKind::Trp(_) | ItemKind::Concept(_))
}

/// An item's parameter names and, per rule (or clause), its span and its variables in
/// source order.
#[allow(clippy::type_complexity)]
pub fn item_vars(item: &Item) -> (Vec<Ident>, Vec<(Span, Vec<Ident>)>) {
    let mut rules = Vec::new();
    let params = match &item.kind {
        ItemKind::Trp(t) => {
            for r in &t.rules {
                let mut v = Vec::new();
                match &r.kind {
                    TrpRuleKind::Goal { condition } => literals_vars(condition, &mut v),
                    TrpRuleKind::Action { action, condition } => {
                        action_vars(action, &mut v);
                        literals_vars(condition, &mut v);
                    }
                }
                rules.push((r.span, v));
            }
            t.params.iter().map(|p| p.name.clone()).collect()
        }
        ItemKind::Concept(c) => {
            for r in &c.rules {
                let mut v = Vec::new();
                term_vars(&r.value, &mut v);
                literals_vars(&r.body, &mut v);
                rules.push((r.span, v));
            }
            c.params.iter().map(|p| p.name.clone()).collect()
        }
        ItemKind::Pred(p) => {
            if let PredBody::Clauses { clauses, .. } = &p.body {
                for c in clauses {
                    let mut v = Vec::new();
                    for t in c.args.iter().chain(&c.result) {
                        term_vars(t, &mut v);
                    }
                    literals_vars(&c.body, &mut v);
                    rules.push((c.span, v));
                }
            }
            p.params.iter().map(|p| p.name.clone()).collect()
        }
        _ => Vec::new(),
    };
    (params, rules)
}

fn action_vars(a: &ActionRef, out: &mut Vec<Ident>) {
    for t in a.args.iter().flatten() {
        term_vars(t, out);
    }
}

fn literals_vars(lits: &[Literal], out: &mut Vec<Ident>) {
    // Nesting is bounded by the parser (MAX_DEPTH), so recursion is bounded too.
    for l in lits {
        match l {
            Literal::Call { args, .. } => args.iter().for_each(|t| term_vars(t, out)),
            Literal::Compare { lhs, rhs, .. } => {
                term_vars(lhs, out);
                term_vars(rhs, out);
            }
            Literal::Not { body, .. } => literals_vars(body, out),
        }
    }
}

fn term_vars(t: &Term, out: &mut Vec<Ident>) {
    match t {
        Term::Var(id) => out.push(id.clone()),
        Term::Call { args, .. } => args.iter().for_each(|a| term_vars(a, out)),
        _ => {}
    }
}

/// The document's tokens, comments included (lexical errors are dropped: the parser reports
/// them).
fn tokens(text: &str) -> Vec<Tok> {
    let (toks, _) = lexer::lex(text);
    toks.into_iter()
        .map(|(start, token, end)| {
            let kind = match token {
                Token::Use
                | Token::Enum
                | Token::Pred
                | Token::Extern
                | Token::Concept
                | Token::Trp
                | Token::Goal
                | Token::Learn
                | Token::Grammar
                | Token::Head
                | Token::Body
                | Token::Compare
                | Token::Set
                | Token::Not => TokKind::Keyword,
                Token::Lower(_) => TokKind::Lower,
                Token::Upper(_) => TokKind::Upper,
                Token::UnderscoreVar(_) | Token::Wildcard => TokKind::Underscore,
                Token::Number(_) => TokKind::Number,
                Token::Comment(_) => TokKind::Comment,
                Token::If
                | Token::Arrow
                | Token::Plus
                | Token::Minus
                | Token::Hash
                | Token::Star
                | Token::Lt
                | Token::Le
                | Token::Gt
                | Token::Ge
                | Token::Eq
                | Token::Ne => TokKind::Operator,
                _ => TokKind::Punct,
            };
            Tok {
                span: Span::new(start, end),
                kind,
            }
        })
        .collect()
}
