//! The requests, each a pure function of an [`Analysis`]: diagnostics, hover, go to
//! definition, references, rename, completion, document symbols, semantic tokens, folding,
//! formatting and code actions.

use crate::analysis::{contains, Analysis, TokKind, VarScope};
use crate::docs;
use crate::text::LineIndex;
use lsp_types as lt;
use std::collections::HashMap;
use std::path::Path;
use trp_compiler::diagnostics::{Diagnostic, FileId, Severity};
use trp_compiler::symbols::{DefId, DefKind, BUILTIN_TYPES};
use trp_compiler::types::Res;
use trp_grammar::ast::{ItemKind, PredBody, Span, TrpRuleKind, UseNames};

/// The URL of a file on disk.
pub fn path_url(path: &Path) -> Option<lt::Url> {
    lt::Url::from_file_path(path).ok()
}

/// A request that cannot be answered as asked, with the reason shown to the user.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Refusal(pub String);

// ---------------------------------------------------------------- diagnostics

/// The document's diagnostics as `trp check` reports them: same code, message and spans;
/// notes and help follow the message, secondary labels are related information.
pub fn diagnostics(a: &Analysis) -> Vec<lt::Diagnostic> {
    a.compilation
        .diagnostics
        .iter()
        .filter(|d| d.primary.as_ref().is_some_and(|l| l.file == a.file))
        .map(|d| to_lsp_diagnostic(a, d))
        .collect()
}

fn to_lsp_diagnostic(a: &Analysis, d: &Diagnostic) -> lt::Diagnostic {
    let range = d.primary.as_ref().map_or_else(lt::Range::default, |l| {
        a.index
            .range(&a.text, l.span.start as usize, l.span.end as usize)
    });
    let mut message = d.message.clone();
    if let Some(l) = d.primary.as_ref().filter(|l| !l.message.is_empty()) {
        message.push_str(&format!("\n{}", l.message));
    }
    for n in &d.notes {
        message.push_str(&format!("\nnote: {n}"));
    }
    if let Some(h) = &d.help {
        message.push_str(&format!("\nhelp: {h}"));
    }
    let related: Vec<lt::DiagnosticRelatedInformation> = d
        .secondary
        .iter()
        .filter_map(|l| {
            Some(lt::DiagnosticRelatedInformation {
                location: location(a, l.file, l.span)?,
                message: l.message.clone(),
            })
        })
        .collect();
    lt::Diagnostic {
        range,
        severity: Some(match d.severity {
            Severity::Error => lt::DiagnosticSeverity::ERROR,
            Severity::Warning => lt::DiagnosticSeverity::WARNING,
        }),
        code: Some(lt::NumberOrString::String(d.code.to_string())),
        source: Some("trp".into()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..Default::default()
    }
}

/// A span of any file of the compilation as a location (`None` for `nav`, which is not on
/// disk).
fn location(a: &Analysis, file: FileId, span: Span) -> Option<lt::Location> {
    let path = a.file_path(file)?;
    let uri = path_url(path)?;
    let range = if file == a.file {
        a.index
            .range(&a.text, span.start as usize, span.end as usize)
    } else {
        let text = a.compilation.files.source(file);
        LineIndex::new(text).range(text, span.start as usize, span.end as usize)
    };
    Some(lt::Location { uri, range })
}

// ---------------------------------------------------------------- hover

pub fn hover(a: &Analysis, offset: usize) -> Option<lt::Hover> {
    let (text, span) = hover_text(a, offset)?;
    Some(lt::Hover {
        contents: lt::HoverContents::Markup(lt::MarkupContent {
            kind: lt::MarkupKind::Markdown,
            value: text,
        }),
        range: Some(
            a.index
                .range(&a.text, span.start as usize, span.end as usize),
        ),
    })
}

fn code_block(s: &str) -> String {
    format!("```trp\n{s}\n```")
}

fn hover_text(a: &Analysis, offset: usize) -> Option<(String, Span)> {
    // In a `learn` entry, checked or being typed: its keyword, modes, types and settings.
    if let Some(h) = crate::learn::hover(a, offset) {
        return Some(h);
    }
    let sem = &a.compilation.semantics;
    if let Some(v) = a.var_at(offset) {
        let span = *v.spans.iter().find(|s| contains(**s, offset))?;
        let ty = var_type(a, &v.spans);
        let what = match v.scope {
            VarScope::Item(_) => "parameter",
            VarScope::Rule { .. } => "variable",
        };
        let shown = match &ty {
            Some(t) => format!("{} {}: {t}", what, v.name),
            None => format!("{} {}", what, v.name),
        };
        let mut out = code_block(&shown);
        if let Some(t) = ty.as_deref().and_then(docs::unit_of) {
            out.push_str(&format!("\n\nunit: {t}"));
        }
        return Some((out, span));
    }
    if let Some((def, span)) = a.def_at(offset) {
        return Some((def_hover(a, def), span));
    }
    let resolved = a
        .node_at(offset)
        .and_then(|n| Some((sem.resolution(n)?, sem.node(n)?.span)));
    // Names the checker did not resolve (in a broken item or a rule being typed): by scope.
    let (res, span) = match resolved.or_else(|| a.lexical_res(offset)) {
        Some((r, s)) => (Some(r), s),
        None => (
            None,
            a.node_at(offset)
                .and_then(|n| sem.node(n))
                .map(|n| n.span)?,
        ),
    };
    let node = a.node_at(offset);
    match res {
        Some(Res::Def(d)) => return Some((def_hover(a, d), span)),
        Some(Res::Action(act)) => {
            let doc = docs::action_doc(act);
            return Some((
                format!("{}\n\n{doc}", code_block(&format!("action {}", act.name()))),
                span,
            ));
        }
        Some(Res::Variant(e, i)) => {
            return Some((variant_hover(a, e, i), span));
        }
        Some(Res::Bool(b)) => return Some((code_block(&format!("{b}: Bool")), span)),
        _ => {}
    }
    let word = a.slice(span);
    if let Some((_, doc)) = docs::TYPE_DOCS.iter().find(|(n, _)| *n == word) {
        return Some((
            format!("{}\n\n{doc}", code_block(&format!("type {word}"))),
            span,
        ));
    }
    if let Some(t) = node.and_then(|n| sem.type_of(n)) {
        let t = t.display(&sem.symbols);
        let mut out = code_block(&format!("{word}: {t}"));
        if let Some(u) = docs::unit_of(&t) {
            out.push_str(&format!("\n\nunit: {u}"));
        }
        return Some((out, span));
    }
    None
}

/// A variable's type: the checked type of any of its occurrences.
fn var_type(a: &Analysis, spans: &[Span]) -> Option<String> {
    let sem = &a.compilation.semantics;
    spans.iter().find_map(|s| {
        let t = sem.type_of(sem.name_at(a.module, *s)?)?;
        Some(t.display(&sem.symbols))
    })
}

/// The header of a definition as its source declares it, then its doc comment.
pub fn def_hover(a: &Analysis, def: DefId) -> String {
    let symbols = &a.compilation.semantics.symbols;
    let d = symbols.def(def);
    let header = signature(a, def).unwrap_or_else(|| d.name.clone());
    let mut out = code_block(&header);
    if a.def_is_nav(def) {
        out.push_str("\n\n*built-in, from `nav`*");
    }
    if let Some(item) = a.def_item(def) {
        if !item.docs.is_empty() {
            out.push_str("\n\n");
            out.push_str(&item.docs.join("\n"));
        }
    }
    out
}

/// `extern pred dist(+L: Landmark) -> Meters`, `enum Zone { obstacle, obstacle_free }`...
pub fn signature(a: &Analysis, def: DefId) -> Option<String> {
    let item = a.def_item(def)?;
    Some(match &item.kind {
        ItemKind::Enum(e) => format!(
            "enum {} {{ {} }}",
            e.name.name,
            e.variants
                .iter()
                .map(|v| v.name.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        ItemKind::Pred(p) => format!(
            "{}pred {}{}{}",
            if matches!(p.body, PredBody::Extern) {
                "extern "
            } else {
                ""
            },
            p.name.name,
            params(&p.params),
            p.result
                .as_ref()
                .map(|r| format!(" -> {}", r.name.name))
                .unwrap_or_default()
        ),
        ItemKind::Concept(c) => format!(
            "concept {}{} -> {}",
            c.name.name,
            params(&c.params),
            c.result.name.name
        ),
        ItemKind::Trp(t) => format!(
            "trp {}{} -> {}",
            t.name.name,
            params(&t.params),
            t.result.name.name
        ),
        _ => return None,
    })
}

/// `(+S: State, -L: Landmark)`.
fn params(ps: &[trp_grammar::ast::Param]) -> String {
    format!("({})", trp_grammar::print_params(ps))
}

fn variant_hover(a: &Analysis, e: DefId, i: u32) -> String {
    let symbols = &a.compilation.semantics.symbols;
    let name = symbols
        .variants
        .get(e.index())
        .and_then(|v| v.get(i as usize))
        .map_or("?", |(n, _)| n.as_str());
    let mut out = code_block(&format!("{}::{name}", symbols.def(e).name));
    if let Some(ItemKind::Enum(decl)) = a.def_item(e).map(|i| &i.kind) {
        if let Some(v) = decl.variants.get(i as usize).filter(|v| !v.docs.is_empty()) {
            out.push_str("\n\n");
            out.push_str(&v.docs.join("\n"));
        }
    }
    out
}

// ---------------------------------------------------------------- definition, references

pub fn definition(a: &Analysis, offset: usize) -> Option<lt::Location> {
    if let Some(v) = a.var_at(offset) {
        let first = *v.spans.first()?;
        return location(a, a.file, first);
    }
    let def = match a.def_at(offset) {
        Some((d, _)) => d,
        None => match a.lexical_res(offset)? {
            (Res::Def(d), _) => d,
            _ => return None,
        },
    };
    let sem = &a.compilation.semantics;
    let node = sem.definition_node(def)?;
    let (file, span) = sem.span(node)?;
    location(a, file, span)
}

/// Every reference to what is at `offset`, its definition included when asked.
pub fn references(a: &Analysis, offset: usize, include_declaration: bool) -> Vec<lt::Location> {
    if let Some(v) = a.var_at(offset) {
        let skip = usize::from(!include_declaration);
        return v
            .spans
            .iter()
            .skip(skip)
            .filter_map(|s| location(a, a.file, *s))
            .collect();
    }
    let Some((def, _)) = a.def_at(offset) else {
        return Vec::new();
    };
    def_spans(a, def, include_declaration)
        .into_iter()
        .filter_map(|(f, s)| location(a, f, s))
        .collect()
}

/// The definition's name (when asked) and every name referring to it, `use` lists included.
fn def_spans(a: &Analysis, def: DefId, include_declaration: bool) -> Vec<(FileId, Span)> {
    let sem = &a.compilation.semantics;
    let mut out: Vec<(FileId, Span)> = Vec::new();
    if include_declaration {
        if let Some((f, s)) = sem.definition_node(def).and_then(|n| sem.span(n)) {
            out.push((f, s));
        }
    }
    for n in sem.references(def) {
        if let Some(fs) = sem.span(n) {
            out.push(fs);
        }
    }
    for i in &sem.symbols.imports {
        if i.kind == trp_compiler::symbols::ImportKind::Def(def) {
            if let Some(f) = a.module_file(i.module) {
                out.push((f, i.span));
            }
        }
    }
    out.sort_by_key(|(f, s)| (*f, s.start));
    out.dedup();
    out
}

// ---------------------------------------------------------------- rename

pub fn rename(a: &Analysis, offset: usize, new_name: &str) -> Result<lt::WorkspaceEdit, Refusal> {
    let mut changes: HashMap<lt::Url, Vec<lt::TextEdit>> = HashMap::new();
    if let Some(v) = a.var_at(offset) {
        if !is_one_token(new_name, TokKind::Upper) && !is_one_token(new_name, TokKind::Underscore)
            || new_name == "_"
        {
            return Err(Refusal(format!(
                "`{new_name}` is not a variable name: variables start with an upper-case letter or `_`"
            )));
        }
        for s in &v.spans {
            push_edit(a, &mut changes, a.file, *s, new_name);
        }
        return Ok(workspace_edit(changes));
    }
    let Some((def, _)) = a.def_at(offset) else {
        return Err(Refusal("nothing to rename here".into()));
    };
    if a.def_is_nav(def) {
        return Err(Refusal(format!(
            "`{}` is a built-in of `nav` and cannot be renamed",
            a.compilation.semantics.symbols.def(def).name
        )));
    }
    let kind = a.compilation.semantics.symbols.def(def).kind;
    let want = if kind == DefKind::Enum {
        TokKind::Upper
    } else {
        TokKind::Lower
    };
    if !is_one_token(new_name, want) {
        return Err(Refusal(format!(
            "`{new_name}` is not a valid name for a {}: {}",
            kind.describe(),
            if want == TokKind::Upper {
                "enum names start with an upper-case letter"
            } else {
                "it must start with a lower-case letter and not be a keyword"
            }
        )));
    }
    for (f, s) in def_spans(a, def, true) {
        push_edit(a, &mut changes, f, s, new_name);
    }
    Ok(workspace_edit(changes))
}

fn push_edit(
    a: &Analysis,
    changes: &mut HashMap<lt::Url, Vec<lt::TextEdit>>,
    file: FileId,
    span: Span,
    new_name: &str,
) {
    if let Some(loc) = location(a, file, span) {
        changes.entry(loc.uri).or_default().push(lt::TextEdit {
            range: loc.range,
            new_text: new_name.to_string(),
        });
    }
}

fn workspace_edit(mut changes: HashMap<lt::Url, Vec<lt::TextEdit>>) -> lt::WorkspaceEdit {
    for edits in changes.values_mut() {
        edits.sort_by_key(|e| (e.range.start.line, e.range.start.character));
    }
    lt::WorkspaceEdit {
        changes: Some(changes),
        ..Default::default()
    }
}

/// Is `s` exactly one token of this kind (a keyword is not a name)?
fn is_one_token(s: &str, kind: TokKind) -> bool {
    let (toks, errors) = trp_grammar::lexer::lex(s);
    if !errors.is_empty() || toks.len() != 1 {
        return false;
    }
    let (start, token, end) = &toks[0];
    let got = match token {
        trp_grammar::lexer::Token::Lower(_) => TokKind::Lower,
        trp_grammar::lexer::Token::Upper(_) => TokKind::Upper,
        trp_grammar::lexer::Token::UnderscoreVar(_) => TokKind::Underscore,
        _ => return false,
    };
    *start == 0 && *end == s.len() && got == kind
}

// ---------------------------------------------------------------- completion

/// Where the cursor is, as far as completion cares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Place {
    /// After a number: a unit.
    Unit,
    /// After `:` or `->`, or in a `learn` mode: a type.
    Type,
    /// Between items.
    TopLevel,
    /// Inside `use nav::{...}`.
    UseNav,
    /// The start of a TRP rule: an action or `goal`.
    RuleHead,
    /// In a condition or a term.
    Condition,
    /// In a `learn` block, not after a mode sign.
    Learn(crate::learn::LearnPlace),
}

pub fn completion(a: &Analysis, offset: usize) -> Vec<lt::CompletionItem> {
    let offset = crate::text::floor_boundary(&a.text, offset);
    // The word being typed is not context: look before it.
    // After the character that ends the word, which may be wider than a byte (`é`).
    let word_start = a.text[..offset]
        .char_indices()
        .rev()
        .find(|&(_, c)| !(c.is_ascii_alphanumeric() || c == '_'))
        .map_or(0, |(i, c)| i + c.len_utf8());
    let place = place_at(a, word_start);
    let typed = &a.text[word_start..offset];
    let mut items = Vec::new();
    let symbols = &a.compilation.semantics.symbols;
    let visible = symbols.visible_names(a.module);
    match place {
        Place::Unit => {
            for (u, doc) in docs::UNITS {
                items.push(item(u, lt::CompletionItemKind::UNIT, None, Some(doc)));
            }
        }
        Place::Type => {
            for (t, doc) in docs::TYPE_DOCS {
                items.push(item(t, lt::CompletionItemKind::STRUCT, None, Some(doc)));
            }
            for (n, d) in &visible {
                if symbols.def(*d).kind == DefKind::Enum {
                    items.push(item(
                        n,
                        lt::CompletionItemKind::ENUM,
                        signature(a, *d),
                        None,
                    ));
                }
            }
        }
        Place::TopLevel => {
            for k in [
                "use",
                "enum",
                "pred",
                "extern pred",
                "concept",
                "trp",
                "learn",
            ] {
                items.push(item(k, lt::CompletionItemKind::KEYWORD, None, None));
            }
        }
        Place::UseNav => {
            if let Some(nav) = symbols.nav {
                let mut names: Vec<_> = symbols.locals(nav).collect();
                names.sort();
                for (n, d) in names {
                    items.push(def_item(a, n, d));
                }
            }
            for (t, doc) in docs::TYPE_DOCS {
                items.push(item(t, lt::CompletionItemKind::STRUCT, None, Some(doc)));
            }
        }
        Place::Learn(lp) => items.extend(crate::learn::completion(a, lp, offset)),
        Place::RuleHead | Place::Condition => {
            if place == Place::RuleHead {
                items.push(item("goal", lt::CompletionItemKind::KEYWORD, None, None));
            } else {
                items.push(item("not", lt::CompletionItemKind::KEYWORD, None, None));
                for v in a.vars_visible_at(offset) {
                    items.push(item(&v, lt::CompletionItemKind::VARIABLE, None, None));
                }
            }
            for act in trp_runtime::Action::ALL {
                if act == trp_runtime::Action::Nil {
                    continue;
                }
                items.push(item(
                    act.name(),
                    lt::CompletionItemKind::EVENT,
                    Some(format!("action {}", act.name())),
                    Some(docs::action_doc(act)),
                ));
            }
            for (n, d) in &visible {
                let kind = symbols.def(*d).kind;
                if kind == DefKind::Enum || !matches_typed(n, typed) {
                    continue;
                }
                if place == Place::RuleHead && kind != DefKind::Trp {
                    continue;
                }
                items.push(def_item(a, n, *d));
            }
            if place == Place::Condition {
                for (n, d) in &visible {
                    if symbols.def(*d).kind != DefKind::Enum {
                        continue;
                    }
                    for (v, _) in symbols.variants.get(d.index()).into_iter().flatten() {
                        items.push(item(
                            v,
                            lt::CompletionItemKind::ENUM_MEMBER,
                            Some(format!("{n}::{v}")),
                            None,
                        ));
                    }
                }
                for b in ["true", "false"] {
                    items.push(item(
                        b,
                        lt::CompletionItemKind::CONSTANT,
                        Some("Bool".into()),
                        None,
                    ));
                }
            }
        }
    }
    // Only what matches what is typed so far (as clients filter: the letters in order, any
    // case); a program with a thousand TRPs would otherwise send them all on every key.
    items.retain(|i| matches_typed(&i.label, typed));
    for i in &mut items {
        // Variables first, then values, then callables and actions, keywords last.
        let group = match i.kind {
            Some(lt::CompletionItemKind::VARIABLE) | Some(lt::CompletionItemKind::UNIT) => 0,
            Some(lt::CompletionItemKind::ENUM_MEMBER) | Some(lt::CompletionItemKind::CONSTANT) => 1,
            Some(lt::CompletionItemKind::KEYWORD) => 3,
            _ => 2,
        };
        i.sort_text = Some(format!("{group}{}", i.label));
    }
    items.sort_by(|x, y| x.sort_text.cmp(&y.sort_text));
    items.dedup_by(|x, y| x.label == y.label);
    items
}

/// Do the letters of `typed` occur in `label` in order (ignoring case)?
fn matches_typed(label: &str, typed: &str) -> bool {
    let mut rest = label.chars().map(|c| c.to_ascii_lowercase());
    typed
        .chars()
        .map(|c| c.to_ascii_lowercase())
        .all(|t| rest.any(|c| c == t))
}

/// A completion item with Markdown documentation (shared with the `learn` block's completion).
pub(crate) fn item(
    label: &str,
    kind: lt::CompletionItemKind,
    detail: Option<String>,
    doc: Option<&str>,
) -> lt::CompletionItem {
    lt::CompletionItem {
        label: label.to_string(),
        kind: Some(kind),
        detail,
        documentation: doc.map(|d| {
            lt::Documentation::MarkupContent(lt::MarkupContent {
                kind: lt::MarkupKind::Markdown,
                value: d.to_string(),
            })
        }),
        ..Default::default()
    }
}

fn def_item(a: &Analysis, name: &str, d: DefId) -> lt::CompletionItem {
    let kind = match a.compilation.semantics.symbols.def(d).kind {
        DefKind::Enum => lt::CompletionItemKind::ENUM,
        DefKind::Trp => lt::CompletionItemKind::CLASS,
        _ => lt::CompletionItemKind::FUNCTION,
    };
    let docs = a
        .def_item(d)
        .map(|i| i.docs.join("\n"))
        .filter(|s| !s.is_empty());
    item(name, kind, signature(a, d), docs.as_deref())
}

fn place_at(a: &Analysis, offset: usize) -> Place {
    let mut before = a.tokens_before(offset);
    let Some(prev) = before.next() else {
        return Place::TopLevel;
    };
    let prev_text = a.slice(prev.span);
    if prev.kind == TokKind::Number {
        return Place::Unit;
    }
    // Inside `use nav::{`: the tokens back to `use` are a path and a name list.
    let line_start = a.text[..offset].rfind(['.', ';', '}']).map_or(0, |i| i + 1);
    let stmt = a.text[line_start..offset].trim_start();
    if stmt.starts_with("use nav::") {
        return Place::UseNav;
    }
    if let Some(lp) = crate::learn::place(a, offset) {
        return Place::Learn(lp);
    }
    if matches!(prev_text, ":" | "->") {
        return Place::Type;
    }
    if matches!(prev_text, "+" | "-" | "#") {
        // In a learn block `+State`; elsewhere `+S: State` (a parameter name: nothing).
        return Place::Type;
    }

    let Some(item_index) = a.item_at(offset) else {
        // A `}` ends an item: after it, a new item.
        return Place::TopLevel;
    };
    let Some(item) = a.ast().items.get(item_index) else {
        return Place::TopLevel;
    };
    if prev_text == "}" && prev.span.end as usize >= item.span.end as usize {
        return Place::TopLevel;
    }
    match &item.kind {
        ItemKind::Trp(_) if matches!(prev_text, "{" | ".") => Place::RuleHead,
        ItemKind::Use(_) | ItemKind::Enum(_) => Place::TopLevel,
        _ => Place::Condition,
    }
}

// ---------------------------------------------------------------- outline

#[allow(deprecated)] // `DocumentSymbol::deprecated` must be written, and is deprecated.
fn symbol(
    a: &Analysis,
    name: String,
    detail: Option<String>,
    kind: lt::SymbolKind,
    span: Span,
    selection: Span,
    children: Vec<lt::DocumentSymbol>,
) -> lt::DocumentSymbol {
    lt::DocumentSymbol {
        name,
        detail,
        kind,
        tags: None,
        deprecated: None,
        range: a
            .index
            .range(&a.text, span.start as usize, span.end as usize),
        selection_range: a
            .index
            .range(&a.text, selection.start as usize, selection.end as usize),
        children: (!children.is_empty()).then_some(children),
    }
}

/// The outline: each item, with its rules, clauses, values or entries inside; the parts
/// being typed (the parser's error nodes) too, marked "incomplete".
pub fn document_symbols(a: &Analysis) -> Vec<lt::DocumentSymbol> {
    use trp_grammar::ast::ErrorNodeKind;
    let ast = a.ast();
    let mut out: Vec<(u32, lt::DocumentSymbol)> = ast
        .items
        .iter()
        .map(|i| (i.span.start, item_symbol(a, i)))
        .collect();
    for e in &ast.errors {
        let incomplete = |mut s: lt::DocumentSymbol| {
            s.detail = Some(match s.detail {
                Some(d) => format!("{d} (incomplete)"),
                None => "(incomplete)".into(),
            });
            s.range = a
                .index
                .range(&a.text, e.span.start as usize, e.span.end as usize);
            s
        };
        match (&e.kind, e.item) {
            (ErrorNodeKind::Item(item), _) => {
                out.push((e.span.start, incomplete(item_symbol(a, item))));
            }
            (kind, Some(i)) => {
                let (name, sel) = match kind {
                    ErrorNodeKind::TrpRule(r) => match &r.kind {
                        TrpRuleKind::Goal { .. } => ("goal".to_string(), r.span),
                        TrpRuleKind::Action { action, .. } => {
                            (action.name.name.clone(), action.name.span)
                        }
                    },
                    ErrorNodeKind::ValueRule(r) => (
                        first_line(&trp_grammar::print_value_rule(r)),
                        r.value.span(),
                    ),
                    ErrorNodeKind::Clause(c) => (c.head.name.clone(), c.head.span),
                    ErrorNodeKind::LearnEntry(entry) => {
                        let (name, sel, _) = crate::learn::entry_outline(entry);
                        (name, sel)
                    }
                    ErrorNodeKind::Item(_) => continue,
                };
                let symbol_kind = match kind {
                    ErrorNodeKind::LearnEntry(entry) => crate::learn::entry_outline(entry).2,
                    _ => lt::SymbolKind::METHOD,
                };
                let child = symbol(
                    a,
                    name,
                    Some("(incomplete)".into()),
                    symbol_kind,
                    e.span,
                    sel,
                    Vec::new(),
                );
                if let Some((_, parent)) =
                    out.iter_mut().find(|(s, _)| *s == ast.items[i].span.start)
                {
                    let children = parent.children.get_or_insert_with(Vec::new);
                    let at = children
                        .iter()
                        .position(|c| {
                            (c.range.start.line, c.range.start.character)
                                > (child.range.start.line, child.range.start.character)
                        })
                        .unwrap_or(children.len());
                    children.insert(at, child);
                }
            }
            (_, None) => {}
        }
    }
    out.sort_by_key(|(s, _)| *s);
    out.into_iter().map(|(_, s)| s).collect()
}

fn item_symbol(a: &Analysis, item: &trp_grammar::ast::Item) -> lt::DocumentSymbol {
    {
        match &item.kind {
            ItemKind::Use(u) => {
                let path: Vec<&str> = u.path.iter().map(|p| p.name.as_str()).collect();
                let names = match &u.names {
                    UseNames::Glob(_) => "*".to_string(),
                    UseNames::Names(n) => n
                        .iter()
                        .map(|n| n.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                };
                let sel = u.path.first().map_or(item.span, |p| p.span);
                symbol(
                    a,
                    format!("use {}", path.join("::")),
                    Some(names),
                    lt::SymbolKind::MODULE,
                    item.span,
                    sel,
                    Vec::new(),
                )
            }
            ItemKind::Enum(e) => {
                let children = e
                    .variants
                    .iter()
                    .map(|v| {
                        symbol(
                            a,
                            v.name.name.clone(),
                            None,
                            lt::SymbolKind::ENUM_MEMBER,
                            v.span,
                            v.name.span,
                            Vec::new(),
                        )
                    })
                    .collect();
                symbol(
                    a,
                    e.name.name.clone(),
                    None,
                    lt::SymbolKind::ENUM,
                    item.span,
                    e.name.span,
                    children,
                )
            }
            ItemKind::Pred(p) => {
                let children = match &p.body {
                    PredBody::Clauses { clauses, .. } => clauses
                        .iter()
                        .map(|c| {
                            let text = trp_grammar::print_clause(c);
                            symbol(
                                a,
                                first_line(&text),
                                None,
                                lt::SymbolKind::METHOD,
                                c.span,
                                c.head.span,
                                Vec::new(),
                            )
                        })
                        .collect(),
                    PredBody::Extern => Vec::new(),
                };
                let detail = trp_grammar::print_params(&p.params);
                symbol(
                    a,
                    p.name.name.clone(),
                    Some(detail),
                    lt::SymbolKind::FUNCTION,
                    item.span,
                    p.name.span,
                    children,
                )
            }
            ItemKind::Concept(c) => {
                let children = c
                    .rules
                    .iter()
                    .map(|r| {
                        let text = trp_grammar::print_value_rule(r);
                        symbol(
                            a,
                            first_line(&text),
                            None,
                            lt::SymbolKind::METHOD,
                            r.span,
                            r.value.span(),
                            Vec::new(),
                        )
                    })
                    .collect();
                let detail = format!(
                    "{} -> {}",
                    trp_grammar::print_params(&c.params),
                    c.result.name.name
                );
                symbol(
                    a,
                    c.name.name.clone(),
                    Some(detail),
                    lt::SymbolKind::FUNCTION,
                    item.span,
                    c.name.span,
                    children,
                )
            }
            ItemKind::Trp(t) => {
                let children = t
                    .rules
                    .iter()
                    .map(|r| {
                        let (name, sel) = match &r.kind {
                            TrpRuleKind::Goal { .. } => ("goal".to_string(), r.span),
                            TrpRuleKind::Action { action, .. } => {
                                (action.name.name.clone(), action.span)
                            }
                        };
                        let detail = first_line(&trp_grammar::print_trp_rule(r));
                        symbol(
                            a,
                            name,
                            Some(detail),
                            lt::SymbolKind::METHOD,
                            r.span,
                            sel,
                            Vec::new(),
                        )
                    })
                    .collect();
                let detail = trp_grammar::print_params(&t.params);
                symbol(
                    a,
                    t.name.name.clone(),
                    Some(detail),
                    lt::SymbolKind::CLASS,
                    item.span,
                    t.name.span,
                    children,
                )
            }
            ItemKind::Grammar(g) => {
                let children = g
                    .rules
                    .iter()
                    .map(|r| {
                        symbol(
                            a,
                            r.head.name.clone(),
                            None,
                            lt::SymbolKind::METHOD,
                            r.span,
                            r.head.span,
                            Vec::new(),
                        )
                    })
                    .collect();
                symbol(
                    a,
                    format!("grammar {}", g.name.name),
                    None,
                    lt::SymbolKind::NAMESPACE,
                    item.span,
                    g.name.span,
                    children,
                )
            }
            ItemKind::Learn(l) => {
                let children = l
                    .entries
                    .iter()
                    .map(|e| {
                        let (name, sel, kind) = crate::learn::entry_outline(e);
                        let detail = crate::learn::entry_detail(e);
                        symbol(a, name, Some(detail), kind, e.span, sel, Vec::new())
                    })
                    .collect();
                symbol(
                    a,
                    format!("learn {}", l.target.name),
                    None,
                    lt::SymbolKind::NAMESPACE,
                    item.span,
                    l.target.span,
                    children,
                )
            }
        }
    }
}

fn first_line(s: &str) -> String {
    s.lines().next().unwrap_or("").trim().to_string()
}

// ---------------------------------------------------------------- semantic tokens

/// The legend, in the order of the token type indices sent.
pub const TOKEN_TYPES: [lt::SemanticTokenType; 12] = [
    lt::SemanticTokenType::KEYWORD,
    lt::SemanticTokenType::COMMENT,
    lt::SemanticTokenType::NUMBER,
    lt::SemanticTokenType::VARIABLE,
    lt::SemanticTokenType::PARAMETER,
    lt::SemanticTokenType::TYPE,
    lt::SemanticTokenType::ENUM,
    lt::SemanticTokenType::ENUM_MEMBER,
    lt::SemanticTokenType::FUNCTION,
    lt::SemanticTokenType::EVENT,
    lt::SemanticTokenType::OPERATOR,
    lt::SemanticTokenType::NAMESPACE,
];

pub const TOKEN_MODIFIERS: [lt::SemanticTokenModifier; 3] = [
    lt::SemanticTokenModifier::DECLARATION,
    lt::SemanticTokenModifier::DEFAULT_LIBRARY,
    lt::SemanticTokenModifier::DOCUMENTATION,
];

fn type_index(t: lt::SemanticTokenType) -> u32 {
    TOKEN_TYPES.iter().position(|x| *x == t).unwrap_or(0) as u32
}

/// Every token classified: keywords and punctuation by the lexer, names by what the checker
/// resolved them to.
pub fn semantic_tokens(a: &Analysis) -> Vec<lt::SemanticToken> {
    use lt::SemanticTokenType as T;
    let sem = &a.compilation.semantics;
    let symbols = &sem.symbols;
    let defs_here: HashMap<Span, DefId> = symbols
        .ids()
        .filter(|&d| symbols.def(d).module == a.module)
        .map(|d| (symbols.def(d).span, d))
        .collect();
    let enum_names: std::collections::HashSet<String> = symbols
        .visible_names(a.module)
        .into_iter()
        .filter(|(_, d)| symbols.def(*d).kind == DefKind::Enum)
        .map(|(n, _)| n)
        .collect();
    let mut out = Vec::new();
    let (mut last_line, mut last_col) = (0u32, 0u32);
    let mut prev: Option<(TokKind, &str)> = None;
    for t in a.tokens() {
        let word = a.slice(t.span);
        let mut modifiers = 0u32;
        let ty = match t.kind {
            TokKind::Keyword => Some(T::KEYWORD),
            TokKind::Comment => {
                if word.starts_with("///") || word.starts_with("//!") {
                    modifiers |= 1 << 2;
                }
                Some(T::COMMENT)
            }
            TokKind::Number => Some(T::NUMBER),
            TokKind::Operator => Some(T::OPERATOR),
            TokKind::Punct => None,
            TokKind::Underscore => Some(T::VARIABLE),
            TokKind::Upper => {
                if BUILTIN_TYPES.iter().any(|(n, _)| *n == word) || enum_names.contains(word) {
                    Some(T::TYPE)
                } else {
                    Some(T::VARIABLE)
                }
            }
            TokKind::Lower => {
                if let Some(d) = defs_here.get(&t.span) {
                    modifiers |= 1;
                    Some(def_token_type(symbols.def(*d).kind))
                } else if matches!(prev, Some((TokKind::Number, _))) {
                    Some(T::TYPE)
                } else if matches!(prev, Some((TokKind::Keyword, "use")) | Some((_, "::")))
                    && a.text
                        .get(t.span.end as usize..)
                        .is_some_and(|r| r.starts_with("::"))
                {
                    Some(T::NAMESPACE)
                } else {
                    match sem
                        .name_at(a.module, t.span)
                        .and_then(|n| sem.resolution(n))
                    {
                        Some(Res::Def(d)) => {
                            if a.def_is_nav(d) {
                                modifiers |= 2;
                            }
                            Some(def_token_type(symbols.def(d).kind))
                        }
                        Some(Res::Action(_)) => {
                            modifiers |= 2;
                            Some(T::EVENT)
                        }
                        Some(Res::Variant(..)) => Some(T::ENUM_MEMBER),
                        Some(Res::Bool(_)) => Some(T::KEYWORD),
                        None => None,
                    }
                }
            }
        };
        if t.kind != TokKind::Comment {
            prev = Some((t.kind, word));
        }
        let Some(ty) = ty else { continue };
        let start = a.index.position(&a.text, t.span.start as usize);
        let end = a.index.position(&a.text, t.span.end as usize);
        if end.line != start.line {
            continue; // tokens are single-line; a clamp would be wrong, skip it
        }
        let delta_line = start.line - last_line;
        let delta_start = if delta_line == 0 {
            start.character - last_col
        } else {
            start.character
        };
        out.push(lt::SemanticToken {
            delta_line,
            delta_start,
            length: end.character - start.character,
            token_type: type_index(ty),
            token_modifiers_bitset: modifiers,
        });
        last_line = start.line;
        last_col = start.character;
    }
    out
}

fn def_token_type(kind: DefKind) -> lt::SemanticTokenType {
    match kind {
        DefKind::Enum => lt::SemanticTokenType::ENUM,
        _ => lt::SemanticTokenType::FUNCTION,
    }
}

// ---------------------------------------------------------------- folding

/// Items over several lines, runs of comment lines, and runs of `use`.
pub fn folding(a: &Analysis) -> Vec<lt::FoldingRange> {
    let line = |o: u32| a.index.position(&a.text, o as usize).line;
    let mut out = Vec::new();
    let mut push = |start: u32, end: u32, kind: Option<lt::FoldingRangeKind>| {
        if end > start {
            out.push(lt::FoldingRange {
                start_line: start,
                end_line: end,
                kind,
                ..Default::default()
            });
        }
    };
    let items = &a.ast().items;
    let mut i = 0;
    while i < items.len() {
        if matches!(items[i].kind, ItemKind::Use(_)) {
            let start = line(items[i].span.start);
            let mut j = i;
            while j + 1 < items.len() && matches!(items[j + 1].kind, ItemKind::Use(_)) {
                j += 1;
            }
            push(
                start,
                line(items[j].span.end),
                Some(lt::FoldingRangeKind::Imports),
            );
            i = j + 1;
            continue;
        }
        push(line(items[i].span.start), line(items[i].span.end), None);
        i += 1;
    }
    // Runs of comment tokens on consecutive lines.
    let mut run: Option<(u32, u32)> = None;
    for t in a.tokens().iter().filter(|t| t.kind == TokKind::Comment) {
        let l = line(t.span.start);
        run = match run {
            Some((s, e)) if l == e + 1 => Some((s, l)),
            Some((s, e)) => {
                push(s, e, Some(lt::FoldingRangeKind::Comment));
                Some((l, l))
            }
            None => Some((l, l)),
        };
    }
    if let Some((s, e)) = run {
        push(s, e, Some(lt::FoldingRangeKind::Comment));
    }
    out.sort_by_key(|r| (r.start_line, r.end_line));
    out
}

// ---------------------------------------------------------------- formatting, code actions

/// The whole document through the one printer; refused while it has syntax errors (the
/// printer prints trees, and a broken file's tree lacks what the parser dropped).
pub fn formatting(a: &Analysis) -> Result<Vec<lt::TextEdit>, Refusal> {
    match trp_grammar::format(&a.text) {
        Ok(printed) if printed == a.text => Ok(Vec::new()),
        Ok(printed) => Ok(vec![lt::TextEdit {
            range: a.index.range(&a.text, 0, a.text.len()),
            new_text: printed,
        }]),
        Err(errors) => {
            let first = errors.first().map_or(String::new(), |e| {
                let p = a.index.position(&a.text, e.span.start as usize);
                format!(": line {}: {}", p.line + 1, e.message)
            });
            Err(Refusal(format!(
                "not formatted: the file has {} syntax error{}{first}",
                errors.len(),
                if errors.len() == 1 { "" } else { "s" }
            )))
        }
    }
}

/// The fixes of the diagnostics overlapping `range`, as quick fixes.
pub fn code_actions(a: &Analysis, uri: &lt::Url, range: lt::Range) -> Vec<lt::CodeAction> {
    let start = a.index.offset(&a.text, range.start);
    let end = a.index.offset(&a.text, range.end);
    let mut out = Vec::new();
    for d in &a.compilation.diagnostics {
        let (Some(p), Some(fix)) = (&d.primary, &d.fix) else {
            continue;
        };
        if p.file != a.file || fix.file != a.file {
            continue;
        }
        let overlaps = (p.span.start as usize) <= end && start <= (p.span.end as usize);
        if !overlaps {
            continue;
        }
        let edit = lt::TextEdit {
            range: a
                .index
                .range(&a.text, fix.span.start as usize, fix.span.end as usize),
            new_text: fix.replacement.clone(),
        };
        let title = if fix.replacement.is_empty() {
            format!("remove `{}`", a.slice(fix.span))
        } else {
            format!("replace `{}` with `{}`", a.slice(fix.span), fix.replacement)
        };
        out.push(lt::CodeAction {
            title,
            kind: Some(lt::CodeActionKind::QUICKFIX),
            diagnostics: Some(vec![to_lsp_diagnostic(a, d)]),
            edit: Some(lt::WorkspaceEdit {
                changes: Some(HashMap::from([(uri.clone(), vec![edit])])),
                ..Default::default()
            }),
            is_preferred: Some(true),
            ..Default::default()
        });
    }
    out
}

#[cfg(test)]
mod tests {
    /// A word typed after a character wider than a byte (found by the fuzz test: the word's
    /// start was taken one byte after `é`, inside it).
    #[test]
    fn completion_after_a_multibyte_character() {
        let text = "//! caf\u{e9}go\ntrp a(S: State) -> Action {\n    \u{e9}go_f\n    stop.\n}\n";
        let a = crate::Analysis::new(
            std::path::Path::new("/tmp/c.trp"),
            text.to_string(),
            &std::collections::HashMap::new(),
        );
        for at in [
            text.find("go\n").expect("go"),
            text.find("o_f").expect("o_f"),
        ] {
            // No panic, and the word typed is what follows `é`.
            let items = super::completion(&a, at + 1);
            assert!(items.iter().all(|i| !i.label.is_empty()));
        }
        let items = super::completion(&a, text.find("_f\n").expect("_f") + 2);
        assert!(
            items.iter().any(|i| i.label == "go_fwd"),
            "{:?}",
            items.iter().map(|i| &i.label).collect::<Vec<_>>()
        );
    }
}
