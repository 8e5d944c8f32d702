//! Partial trees of what did not parse, for editors: a rule, clause or item being typed is
//! kept as an [`ErrorNode`] instead of vanishing, so hover, completion and the outline still
//! work inside it.
//!
//! After the LR parse (which recovers by dropping the broken part), each error is revisited
//! on the token stream: the tokens of the broken rule (or item) up to the error are completed
//! just enough to parse (unclosed `(` and `{` closed, a missing term written as `_`, a `.` or
//! `}` added) and parsed on their own; when that fails, the last token is dropped and the
//! completion tried again. Added tokens have empty spans at the end of the kept prefix, so
//! every real token keeps its own span. The result goes in [`Module::errors`] only: the
//! checker never sees it (the module has syntax errors anyway), the printer never prints it.
//! Work is bounded per error and per file, so a hostile file costs no more than a parse.

use crate::ast::{ErrorNode, ErrorNodeKind, ItemKind, Module, PredBody, Span};
use crate::lexer::{LexError, Spanned, Token};
use crate::parser::{grammar, Recovered};

/// Shorter prefixes tried per error before giving up.
const MAX_SHRINK: usize = 12;
/// Errors revisited per file (the first ones: a file with more is rarely being typed).
const MAX_ERRORS: usize = 8;
/// Items longer than this (in tokens) are not re-parsed at item level.
const MAX_ITEM_TOKENS: usize = 1024;

/// The partial trees for the parser errors at byte offsets `errors_at` of a module parsed
/// from `tokens` (code tokens, comments removed).
pub(crate) fn error_nodes(
    module: &Module,
    tokens: &[Spanned<'_>],
    errors_at: &[usize],
) -> Vec<ErrorNode> {
    let mut at: Vec<usize> = errors_at.to_vec();
    at.sort_unstable();
    at.dedup();
    let mut out: Vec<ErrorNode> = Vec::new();
    for &e in at.iter().take(MAX_ERRORS) {
        let node = match enclosing_item(module, e) {
            Some(i) => rule_node(module, i, tokens, e),
            None => item_node(module, tokens, e),
        };
        if let Some(n) = node {
            // Two errors in one broken part give it once.
            if !out.iter().any(|o| o.span == n.span) {
                out.push(n);
            }
        }
    }
    out.sort_by_key(|n| n.span.start);
    out
}

/// The kept item whose block contains `offset`.
fn enclosing_item(module: &Module, offset: usize) -> Option<usize> {
    module
        .items
        .iter()
        .position(|i| (i.span.start as usize) < offset && offset < i.span.end as usize)
}

/// How the parts of one kind of block are written: the wrapper item a part is parsed in,
/// what ends a part, and what may complete one.
struct Block {
    wrapper: &'static [Token<'static>],
    /// What ends a part: `.` for rules and clauses, `;` for `learn` entries.
    terminator: Token<'static>,
    /// Tried as the one missing token at an error.
    insertions: &'static [Token<'static>],
    /// Tried in turn as a missing piece at the end of a kept prefix.
    fillers: &'static [&'static [Token<'static>]],
}

impl Block {
    fn is_end(&self, t: &Token<'_>) -> bool {
        *t == self.terminator || matches!(t, Token::LBrace | Token::RBrace)
    }
}

/// A missing term (`_`); in a `learn` entry also a missing type (`+State` without `State`),
/// or a missing mode and type (after `->`). Fillers are never shown: their spans are empty
/// and a filler type has an empty name.
const RULE_FILLERS: &[&[Token<'static>]] = &[&[], &[Token::Wildcard]];
const ENTRY_FILLERS: &[&[Token<'static>]] = &[
    &[],
    &[Token::Wildcard],
    &[Token::Upper("")],
    &[Token::Plus, Token::Upper("")],
];

const TRP_BLOCK: Block = Block {
    wrapper: &[
        Token::Trp,
        Token::Lower("x"),
        Token::LParen,
        Token::RParen,
        Token::Arrow,
        Token::Upper("Action"),
        Token::LBrace,
    ],
    terminator: Token::Dot,
    insertions: &[Token::Comma, Token::RParen, Token::Dot],
    fillers: RULE_FILLERS,
};
const CONCEPT_BLOCK: Block = Block {
    wrapper: &[
        Token::Concept,
        Token::Lower("x"),
        Token::LParen,
        Token::RParen,
        Token::Arrow,
        Token::Upper("Action"),
        Token::LBrace,
    ],
    ..TRP_BLOCK
};
const PRED_BLOCK: Block = Block {
    wrapper: &[
        Token::Pred,
        Token::Lower("x"),
        Token::LParen,
        Token::RParen,
        Token::LBrace,
    ],
    ..TRP_BLOCK
};
const LEARN_BLOCK: Block = Block {
    wrapper: &[Token::Learn, Token::Lower("x"), Token::LBrace],
    terminator: Token::Semi,
    insertions: &[Token::Comma, Token::RParen, Token::Semi],
    fillers: ENTRY_FILLERS,
};

/// A rule, clause or `learn` entry of kept item `item` broken at `e`.
fn rule_node(module: &Module, item: usize, tokens: &[Spanned<'_>], e: usize) -> Option<ErrorNode> {
    let it = module.items.get(item)?;
    let block = match &it.kind {
        ItemKind::Trp(_) => &TRP_BLOCK,
        ItemKind::Concept(_) => &CONCEPT_BLOCK,
        ItemKind::Pred(p) if matches!(p.body, PredBody::Clauses { .. }) => &PRED_BLOCK,
        ItemKind::Learn(_) => &LEARN_BLOCK,
        _ => return None,
    };
    let ti = tokens.partition_point(|t| t.0 < e);
    let rs = tokens[..ti]
        .iter()
        .rposition(|t| block.is_end(&t.1))
        .map_or(0, |i| i + 1);
    if rs >= ti {
        return None; // the error is the rule's first token: nothing of it to keep
    }
    let start = tokens.get(rs)?.0;
    if start < it.span.start as usize {
        return None;
    }
    let re = tokens[ti..]
        .iter()
        .position(|t| block.is_end(&t.1))
        .map_or(tokens.len(), |i| ti + i);
    let end = tokens
        .get(re)
        .filter(|t| t.1 == block.terminator)
        .map_or_else(|| tokens[re - 1].2, |t| t.2);
    let prefix = &tokens[rs..ti];
    let wrap =
        |p: usize| -> Vec<Spanned<'_>> { block.wrapper.iter().map(|t| (p, *t, p)).collect() };
    let node = |kind| ErrorNode {
        item: Some(item),
        span: Span::new(start, end),
        kind,
    };
    // First, one missing token at the error (`,` between literals, `)`): the whole rule.
    let rest = &tokens[ti..re.min(tokens.len())];
    for ins in block.insertions {
        let p = prefix.last().map_or(start, |t| t.2);
        let mut cand = wrap(start);
        cand.extend(prefix.iter().cloned());
        cand.push((p, *ins, p));
        cand.extend(rest.iter().cloned());
        let q = cand.last().map_or(p, |t| t.2);
        cand.push((q, block.terminator, q));
        cand.push((q, Token::RBrace, q));
        if let Some(kind) = parse_clean(cand).and_then(single_rule) {
            return Some(node(kind));
        }
    }
    for keep in (1..=prefix.len()).rev().take(MAX_SHRINK) {
        let kept = &prefix[..keep];
        for filler in block.fillers {
            let mut cand = wrap(start);
            cand.extend(kept.iter().cloned());
            let p = kept.last().map_or(start, |t| t.2);
            close(&mut cand, kept, filler, false, p);
            cand.push((p, block.terminator, p));
            cand.push((p, Token::RBrace, p));
            if let Some(kind) = parse_clean(cand).and_then(single_rule) {
                return Some(node(kind));
            }
        }
    }
    None
}

/// Tokens tried as the one missing at an error of an item.
const INSERTIONS: [Token<'static>; 3] = [Token::Comma, Token::RParen, Token::Dot];

/// The one rule (clause, entry) of a wrapper item.
fn single_rule(m: Module) -> Option<ErrorNodeKind> {
    let parsed = m.items.into_iter().next()?;
    match parsed.kind {
        ItemKind::Trp(mut t) if t.rules.len() == 1 => {
            Some(ErrorNodeKind::TrpRule(t.rules.remove(0)))
        }
        ItemKind::Concept(mut c) if c.rules.len() == 1 => {
            Some(ErrorNodeKind::ValueRule(c.rules.remove(0)))
        }
        ItemKind::Pred(p) => match p.body {
            PredBody::Clauses { mut clauses, .. } if clauses.len() == 1 => {
                Some(ErrorNodeKind::Clause(clauses.remove(0)))
            }
            _ => None,
        },
        ItemKind::Learn(mut l) if l.entries.len() == 1 => {
            Some(ErrorNodeKind::LearnEntry(l.entries.remove(0)))
        }
        _ => None,
    }
}

/// An item dropped whole (its header is broken, or its block never closes) at `e`.
fn item_node(module: &Module, tokens: &[Spanned<'_>], e: usize) -> Option<ErrorNode> {
    let ti = tokens.partition_point(|t| t.0 < e);
    // Not inside a kept item: the broken item starts after the last kept one before `e`.
    let floor = module
        .items
        .iter()
        .map(|i| i.span.end as usize)
        .filter(|&end| end <= e)
        .max()
        .unwrap_or(0);
    let mut is = tokens[..ti].iter().rposition(|t| {
        matches!(
            t.1,
            Token::Use
                | Token::Enum
                | Token::Pred
                | Token::Extern
                | Token::Concept
                | Token::Trp
                | Token::Learn
        )
    })?;
    if tokens[is].0 < floor {
        return None;
    }
    if matches!(tokens[is].1, Token::Pred) && is > 0 && matches!(tokens[is - 1].1, Token::Extern) {
        is -= 1;
    }
    let start = tokens[is].0;
    // The dropped region runs to the next kept item (recovery resumed there) or the end.
    let next = module
        .items
        .iter()
        .map(|i| i.span.start as usize)
        .filter(|&s| s > e)
        .min()
        .unwrap_or(usize::MAX);
    let last = tokens.partition_point(|t| t.0 < next);
    let end = tokens
        .get(last.checked_sub(1)?)
        .map_or(e, |t| t.2)
        .max(e.min(next));
    let prefix = &tokens[is..ti];
    if prefix.is_empty() || last - is > MAX_ITEM_TOKENS {
        return None;
    }
    let as_item = |m: Module| -> Option<ErrorNode> {
        if m.items.len() != 1 {
            return None;
        }
        Some(ErrorNode {
            item: None,
            span: Span::new(start, end.max(start)),
            kind: ErrorNodeKind::Item(Box::new(m.items.into_iter().next()?)),
        })
    };
    // First, one missing token at the error (a `)` of the parameters): the whole item.
    if ti < last {
        for ins in INSERTIONS {
            let p = prefix.last().map_or(start, |t| t.2);
            let mut cand: Vec<Spanned<'_>> = prefix.to_vec();
            cand.push((p, ins, p));
            cand.extend(tokens[ti..last].iter().cloned());
            if let Some(n) = parse_clean(cand).and_then(as_item) {
                return Some(n);
            }
        }
    }
    // A `learn` block being typed may lack a type or a mode as well as a term.
    let fillers = if matches!(prefix.first().map(|t| t.1), Some(Token::Learn)) {
        ENTRY_FILLERS
    } else {
        RULE_FILLERS
    };
    for keep in (1..=prefix.len()).rev().take(MAX_SHRINK) {
        let kept = &prefix[..keep];
        // Without a filler, first without an ending `.` (or `;`); after a filler, with one.
        let tries = fillers.iter().flat_map(|f| {
            let with_end_first = !f.is_empty();
            [(*f, with_end_first), (*f, !with_end_first)]
        });
        for (filler, dot) in tries {
            let mut cand: Vec<Spanned<'_>> = kept.to_vec();
            let p = kept.last().map_or(start, |t| t.2);
            close(&mut cand, kept, filler, dot, p);
            if let Some(n) = parse_clean(cand).and_then(as_item) {
                return Some(n);
            }
        }
    }
    None
}

/// Complete `kept` (already in `cand`): `filler` (a missing term or type, maybe none), then a
/// closer for every unclosed bracket, innermost first; before a `}` that closes a block, the
/// unfinished part is ended when `dot` is set: with `;` in a `learn` block, `.` elsewhere.
fn close<'s>(
    cand: &mut Vec<Spanned<'s>>,
    kept: &[Spanned<'s>],
    filler: &[Token<'static>],
    dot: bool,
    p: usize,
) {
    #[derive(Clone, Copy)]
    enum Open {
        Paren,
        Brace { learn: bool },
    }
    let mut stack: Vec<Open> = Vec::new();
    for (i, t) in kept.iter().enumerate() {
        match t.1 {
            Token::LParen => stack.push(Open::Paren),
            Token::LBrace => {
                // `learn NAME {`
                let learn = i >= 2 && matches!(kept[i - 2].1, Token::Learn);
                stack.push(Open::Brace { learn });
            }
            Token::RParen | Token::RBrace => {
                stack.pop();
            }
            _ => {}
        }
    }
    cand.extend(filler.iter().map(|t| (p, *t, p)));
    let mut first_brace = true;
    while let Some(open) = stack.pop() {
        match open {
            Open::Brace { learn } => {
                let after_rule = matches!(
                    cand.last().map(|t| &t.1),
                    Some(Token::Dot | Token::LBrace | Token::Semi | Token::RBrace)
                );
                if first_brace && dot && !after_rule {
                    let end = if learn { Token::Semi } else { Token::Dot };
                    cand.push((p, end, p));
                }
                first_brace = false;
                cand.push((p, Token::RBrace, p));
            }
            Open::Paren => cand.push((p, Token::RParen, p)),
        }
    }
}

/// The module `tokens` parse to, if they parse without any error.
fn parse_clean(tokens: Vec<Spanned<'_>>) -> Option<Module> {
    let mut recovered = Recovered::new(1);
    let mut reported = Vec::new();
    let m = grammar::ModuleParser::new()
        .parse(
            &mut recovered,
            &mut reported,
            tokens.into_iter().map(Ok::<_, LexError>),
        )
        .ok()?;
    (recovered.is_empty() && reported.is_empty()).then_some(*m)
}
