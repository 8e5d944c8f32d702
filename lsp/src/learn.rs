//! `learn` blocks in the editor: where the cursor is in an entry (for completion), hover over
//! an entry's parts, and the entries in the outline.
//!
//! Entries come from the checked tree and, for one being typed, from the parser's error nodes
//! (a partial entry, see `trp_grammar::ast::ErrorNode`), so hover and the outline work in an
//! entry that does not parse yet. Completion reads the tokens before the cursor instead: the
//! word being typed is not in any tree.

use crate::analysis::{contains, Analysis, TokKind};
use crate::docs;
use crate::features::{def_hover, item, signature};
use lsp_types as lt;
use trp_compiler::bias::{EvalFn, SettingInfo, SettingKind, SETTINGS};
use trp_compiler::symbols::{DefKind, Lookup};
use trp_grammar::ast::{
    ErrorNodeKind, ItemKind, LearnDecl, LearnEntry, LearnEntryKind, Mode, ModeDecl, Span,
};

/// Where the cursor is inside a `learn` block, as completion cares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LearnPlace {
    /// At the start of an entry: `head`, `body`, `compare` or `set`.
    EntryStart,
    /// After `head`: the block's target.
    HeadName,
    /// After `body`: the predicates, concepts and TRPs in scope.
    BodyName,
    /// In `compare`: a numeric type.
    CompareType,
    /// After `set` or a `,` of a `set` entry: a setting's name.
    SettingName,
    /// After `name =` of a known setting: its named values, if any.
    SettingValue(&'static SettingInfo),
    /// After a mode sign (`+`, `-`, `#`): a type.
    ModeType,
    /// Elsewhere in an entry.
    Other,
}

/// The entry keywords, with what each declares.
const ENTRY_DOCS: [(&str, &str); 4] = [
    (
        "head",
        "`head target(+State) -> #Action;` the modes of the target being learned: its inputs \
         (`+`) and the constant it answers (`#`).",
    ),
    (
        "body",
        "`body closest_obst(+State, -Landmark, -Meters, -Radians);` a predicate, concept or \
         TRP the learner may use in conditions, with the mode of each argument.",
    ),
    (
        "compare",
        "`compare Meters, Radians;` numeric types the learner may compare with constants \
         (`D <= 0.49 m`).",
    ),
    (
        "set",
        "`set noise = 0.05, minpos = 5;` the learner's settings (the rest keep their defaults).",
    ),
];

/// Where `offset` is in a `learn` block, read from the tokens before it; `None` outside one.
///
/// The scan goes back over the block's own tokens only: a `.` (rules have them, entries do
/// not), a `}` or a `{` that does not open a `learn` block ends it.
pub fn place(a: &Analysis, offset: usize) -> Option<LearnPlace> {
    let mut entry: Vec<&str> = Vec::new(); // the current entry's tokens, last first
    let mut in_entry = true;
    let mut before = a.tokens_before(offset).peekable();
    while let Some(t) = before.next() {
        let s = a.slice(t.span);
        match (t.kind, s) {
            (TokKind::Punct, ";") => in_entry = false,
            (TokKind::Punct, "{") => {
                let name = before.next()?;
                let kw = before.next()?;
                if name.kind != TokKind::Lower || a.slice(kw.span) != "learn" {
                    return None;
                }
                break;
            }
            (TokKind::Punct, "." | "}") => return None,
            (TokKind::Keyword, "use" | "enum" | "pred" | "extern" | "concept" | "trp") => {
                return None
            }
            _ if in_entry => entry.push(s),
            _ => {}
        }
    }
    entry.reverse();
    let Some(&keyword) = entry.first() else {
        return Some(LearnPlace::EntryStart);
    };
    let prev = entry.last().copied().unwrap_or(keyword);
    Some(match (keyword, entry.len()) {
        (_, n) if n > 1 && matches!(prev, "+" | "-" | "#") => LearnPlace::ModeType,
        ("head", 1) => LearnPlace::HeadName,
        ("body", 1) => LearnPlace::BodyName,
        ("compare", _) if matches!(prev, "compare" | ",") => LearnPlace::CompareType,
        ("set", _) if matches!(prev, "set" | ",") => LearnPlace::SettingName,
        ("set", n) if prev == "=" && n >= 3 => match trp_compiler::bias::setting(entry[n - 2]) {
            Some(info) => LearnPlace::SettingValue(info),
            None => LearnPlace::Other,
        },
        _ => LearnPlace::Other,
    })
}

/// The completions at a place in a `learn` block (before filtering by what is typed).
pub fn completion(a: &Analysis, place: LearnPlace, offset: usize) -> Vec<lt::CompletionItem> {
    let symbols = &a.compilation.semantics.symbols;
    let mut items = Vec::new();
    match place {
        LearnPlace::EntryStart => {
            for (k, doc) in ENTRY_DOCS {
                items.push(item(k, lt::CompletionItemKind::KEYWORD, None, Some(doc)));
            }
        }
        LearnPlace::HeadName => {
            // The head describes the target: offer it first; TRPs and concepts otherwise.
            let target = block_at(a, offset).map(|l| l.target.name.clone());
            for (n, d) in symbols.visible_names(a.module) {
                let kind = symbols.def(d).kind;
                if matches!(kind, DefKind::Trp | DefKind::Concept)
                    && target.as_ref().is_none_or(|t| *t == n)
                {
                    items.push(item(
                        &n,
                        lt::CompletionItemKind::CLASS,
                        signature(a, d),
                        None,
                    ));
                }
            }
        }
        LearnPlace::BodyName => {
            for (n, d) in symbols.visible_names(a.module) {
                let kind = match symbols.def(d).kind {
                    DefKind::Enum => continue,
                    DefKind::Trp => lt::CompletionItemKind::CLASS,
                    _ => lt::CompletionItemKind::FUNCTION,
                };
                let doc = a
                    .def_item(d)
                    .map(|i| i.docs.join("\n"))
                    .filter(|s| !s.is_empty());
                items.push(item(&n, kind, signature(a, d), doc.as_deref()));
            }
        }
        LearnPlace::CompareType => {
            for (t, ty) in trp_compiler::symbols::BUILTIN_TYPES {
                if ty.is_numeric() {
                    let doc = docs::TYPE_DOCS.iter().find(|(n, _)| *n == t).map(|d| d.1);
                    items.push(item(t, lt::CompletionItemKind::STRUCT, None, doc));
                }
            }
        }
        LearnPlace::ModeType => {
            for (t, doc) in docs::TYPE_DOCS {
                items.push(item(t, lt::CompletionItemKind::STRUCT, None, Some(doc)));
            }
            for (n, d) in symbols.visible_names(a.module) {
                if symbols.def(d).kind == DefKind::Enum {
                    items.push(item(
                        &n,
                        lt::CompletionItemKind::ENUM,
                        signature(a, d),
                        None,
                    ));
                }
            }
        }
        LearnPlace::SettingName => {
            for s in SETTINGS {
                items.push(item(
                    s.name,
                    lt::CompletionItemKind::PROPERTY,
                    Some(format!("{} (default {})", s.name, s.default)),
                    Some(s.meaning),
                ));
            }
        }
        LearnPlace::SettingValue(info) => {
            let values: Vec<&str> = match info.kind {
                SettingKind::EvalFn => EvalFn::ALL.iter().map(|e| e.name()).collect(),
                SettingKind::Recall { .. } => vec!["all"],
                _ => Vec::new(),
            };
            for v in values {
                items.push(item(
                    v,
                    lt::CompletionItemKind::ENUM_MEMBER,
                    Some(format!("{} = {v}", info.name)),
                    None,
                ));
            }
        }
        LearnPlace::Other => {}
    }
    items
}

/// Every `learn` block of the document: the kept items and the items the parser could only
/// keep as error nodes.
fn blocks(a: &Analysis) -> impl Iterator<Item = (&LearnDecl, Span)> {
    let ast = a.ast();
    let kept = ast.items.iter().filter_map(|i| match &i.kind {
        ItemKind::Learn(l) => Some((l, i.span)),
        _ => None,
    });
    let partial = ast.errors.iter().filter_map(|e| match &e.kind {
        ErrorNodeKind::Item(i) => match &i.kind {
            ItemKind::Learn(l) => Some((l, e.span)),
            _ => None,
        },
        _ => None,
    });
    kept.chain(partial)
}

fn block_at(a: &Analysis, offset: usize) -> Option<&LearnDecl> {
    blocks(a)
        .find(|(_, span)| contains(*span, offset))
        .map(|(l, _)| l)
}

/// The entry at `offset`: a checked one, or one being typed (an error node).
pub fn entry_at(a: &Analysis, offset: usize) -> Option<&LearnEntry> {
    let ast = a.ast();
    let in_blocks = blocks(a).flat_map(|(l, _)| l.entries.iter());
    let partial = ast.errors.iter().filter_map(|e| match &e.kind {
        ErrorNodeKind::LearnEntry(entry) => Some(entry),
        _ => None,
    });
    in_blocks.chain(partial).find(|e| contains(e.span, offset))
}

/// Hover over a part of a `learn` entry: its keyword, the declared predicate, a mode, a type,
/// a setting.
pub fn hover(a: &Analysis, offset: usize) -> Option<(String, Span)> {
    let entry = entry_at(a, offset)?;
    let tok = a
        .tokens()
        .iter()
        .find(|t| contains(t.span, offset) && t.kind != TokKind::Comment)?;
    let word = a.slice(tok.span);
    if tok.kind == TokKind::Keyword {
        let (_, doc) = ENTRY_DOCS.iter().find(|(k, _)| *k == word)?;
        return Some((format!("{}\n\n{doc}", code_block(word)), tok.span));
    }
    let at = |s: Span| s.start < s.end && contains(s, offset);
    match &entry.kind {
        LearnEntryKind::Head(m) | LearnEntryKind::Body(m) => mode_decl_hover(a, m, offset, at),
        LearnEntryKind::Compare(types) => {
            let t = types.iter().find(|t| at(t.name.span))?;
            Some((type_hover(a, &t.name.name)?, t.name.span))
        }
        LearnEntryKind::Set(settings) => {
            let s = settings.iter().find(|s| at(s.name.span))?;
            let info = trp_compiler::bias::setting(&s.name.name)?;
            Some((setting_hover(info), s.name.span))
        }
    }
}

fn mode_decl_hover(
    a: &Analysis,
    m: &ModeDecl,
    offset: usize,
    at: impl Fn(Span) -> bool,
) -> Option<(String, Span)> {
    if at(m.name.span) {
        let symbols = &a.compilation.semantics.symbols;
        return match symbols.lookup(a.module, &m.name.name) {
            Lookup::Found(b) => Some((def_hover(a, b.def), m.name.span)),
            _ => None,
        };
    }
    let arg = m.args.iter().chain(&m.result).find(|x| at(x.span))?;
    if at(arg.ty.name.span) {
        return Some((type_hover(a, &arg.ty.name.name)?, arg.ty.name.span));
    }
    // On the mode sign, before the type.
    let sign = Span::new(arg.span.start as usize, arg.ty.name.span.start as usize);
    if !contains(sign, offset) {
        return None;
    }
    let (shown, doc) = match arg.mode {
        Mode::In => (
            "+",
            "input: bound when the predicate is called (the state, or a value found earlier)",
        ),
        Mode::Out => (
            "-",
            "output: a new variable the predicate binds, usable by later literals",
        ),
        Mode::Const => (
            "#",
            "constant: the learner puts a value found in the examples here (a threshold, an action)",
        ),
    };
    Some((
        format!("{}\n\n{doc}", code_block(&format!("mode {shown}"))),
        sign,
    ))
}

fn type_hover(a: &Analysis, name: &str) -> Option<String> {
    if let Some((_, doc)) = docs::TYPE_DOCS.iter().find(|(n, _)| *n == name) {
        return Some(format!("{}\n\n{doc}", code_block(&format!("type {name}"))));
    }
    match a.compilation.semantics.symbols.lookup(a.module, name) {
        Lookup::Found(b) => Some(def_hover(a, b.def)),
        _ => None,
    }
}

fn setting_hover(info: &SettingInfo) -> String {
    let values = match info.kind {
        SettingKind::Fraction => "a number from 0 to 1".to_string(),
        SettingKind::Noise { max } => format!("a fraction below 1, or a whole count up to {max}"),
        SettingKind::Count { min, max } => format!("a whole number from {min} to {max}"),
        SettingKind::Recall { max } => format!("a whole number from 1 to {max}, or `all`"),
        SettingKind::EvalFn => {
            let names: Vec<String> = EvalFn::ALL
                .iter()
                .map(|e| format!("`{}`", e.name()))
                .collect();
            format!("one of {}", names.join(", "))
        }
    };
    format!(
        "{}\n\n{}\n\nvalues: {values}",
        code_block(&format!("set {} = {}", info.name, info.default)),
        info.meaning
    )
}

fn code_block(s: &str) -> String {
    format!("```trp\n{s}\n```")
}

/// An entry in the outline: its name and the span to select.
pub fn entry_outline(e: &LearnEntry) -> (String, Span, lt::SymbolKind) {
    match &e.kind {
        LearnEntryKind::Head(m) => (
            format!("head {}", m.name.name),
            m.name.span,
            lt::SymbolKind::FUNCTION,
        ),
        LearnEntryKind::Body(m) => (
            format!("body {}", m.name.name),
            m.name.span,
            lt::SymbolKind::FUNCTION,
        ),
        LearnEntryKind::Compare(types) => {
            let names: Vec<&str> = types.iter().map(|t| t.name.name.as_str()).collect();
            let sel = types.first().map_or(e.span, |t| t.name.span);
            (
                format!("compare {}", names.join(", ")),
                sel,
                lt::SymbolKind::TYPE_PARAMETER,
            )
        }
        LearnEntryKind::Set(settings) => {
            let names: Vec<&str> = settings.iter().map(|s| s.name.name.as_str()).collect();
            let sel = settings.first().map_or(e.span, |s| s.name.span);
            (
                format!("set {}", names.join(", ")),
                sel,
                lt::SymbolKind::PROPERTY,
            )
        }
    }
}

/// The printed entry, without its `;`, as the outline's detail.
pub fn entry_detail(e: &LearnEntry) -> String {
    let printed = trp_grammar::print_learn_entry(e);
    printed
        .lines()
        .next()
        .unwrap_or("")
        .trim()
        .trim_end_matches(';')
        .to_string()
}
