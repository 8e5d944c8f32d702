//! Re-attaching comments to the tree by byte position, after parsing.
//!
//! The grammar never sees comments, so it stays small and no comment can cause a syntax
//! error. Each comment goes to the first node of its block that ends after it:
//!
//! * at the end of a node's last line (`go_fwd. // why`): that node's `comments`, since an
//!   end-of-line comment is about its own line (the printer puts it on the line above);
//! * before a node: a `///` doc comment becomes that node's `docs` (items, enum variants,
//!   clauses and rules have docs), a `//` comment its `comments`;
//! * inside a node that has no block of its own (a rule, a `use`, an item's header): that
//!   node's `comments`, so the printer puts it on the line before the node;
//! * after the last node of a block or file: the block's or module's `trailing_comments`;
//! * `//!` before the first item: the module's `docs`.
//!
//! A doc comment where nothing can be documented (inside a rule, after the last rule, before
//! a learning entry) is kept as an ordinary comment, as is a `//!` after the first item.

use crate::ast::{Comment, Docs, Item, ItemKind, Module, PredBody, Span};
use crate::lexer::{CommentKind, CommentTok};

struct Pending {
    kind: CommentKind,
    text: String,
    span: Span,
}

impl Pending {
    fn into_comment(self) -> Comment {
        Comment {
            text: self.text,
            span: self.span,
        }
    }
}

/// A child node of a block, as far as comments are concerned.
struct Slot<'a> {
    span: Span,
    docs: Option<&'a mut Docs>,
    comments: &'a mut Vec<Comment>,
}

/// True when nothing but spaces and punctuation (no line break) separates the end of a node
/// from the comment at `pos`: the comment ends the node's line.
fn ends_line_of(source: &str, node_end: Span, pos: u32) -> bool {
    source
        .get(node_end.end as usize..pos as usize)
        .is_some_and(|gap| !gap.contains('\n'))
}

/// Attaches `comments` (in source order) to `module`. `block_opens` are the positions of all
/// `{` tokens, sorted: they tell an item's header from its block.
pub fn attach(
    module: &mut Module,
    source: &str,
    comments: Vec<(Span, CommentTok<'_>)>,
    block_opens: &[usize],
) {
    let pending = comments.into_iter().map(|(span, c)| Pending {
        kind: c.kind,
        text: c.text.to_string(),
        span,
    });
    let mut inside: Vec<Vec<Pending>> = Vec::new();
    inside.resize_with(module.items.len(), Vec::new);
    let mut end_of_line: Vec<Vec<Pending>> = Vec::new();
    end_of_line.resize_with(module.items.len(), Vec::new);
    for c in pending {
        let pos = c.span.start;
        let idx = module.items.partition_point(|it| it.span.end <= pos);
        let before = idx.checked_sub(1);
        if let Some(prev) = before.and_then(|b| module.items.get(b)) {
            let within_next = module.items.get(idx).is_some_and(|it| pos >= it.span.start);
            if !within_next && ends_line_of(source, prev.span, pos) {
                if let Some(list) = before.and_then(|b| end_of_line.get_mut(b)) {
                    list.push(c);
                }
                continue;
            }
        }
        let Some(item) = module.items.get_mut(idx) else {
            if c.kind == CommentKind::ModuleDoc && module.items.is_empty() {
                module.docs.push(c.text);
            } else {
                module.trailing_comments.push(c.into_comment());
            }
            continue;
        };
        if pos >= item.span.start {
            if let Some(list) = inside.get_mut(idx) {
                list.push(c);
            }
            continue;
        }
        match c.kind {
            CommentKind::ModuleDoc if idx == 0 => module.docs.push(c.text),
            CommentKind::Doc => item.docs.push(c.text),
            _ => item.comments.push(c.into_comment()),
        }
    }
    for ((item, comments), eol) in module.items.iter_mut().zip(inside).zip(end_of_line) {
        if !comments.is_empty() {
            attach_inside_item(item, source, comments, block_opens);
        }
        item.comments
            .extend(eol.into_iter().map(Pending::into_comment));
    }
}

fn attach_inside_item(
    item: &mut Item,
    source: &str,
    comments: Vec<Pending>,
    block_opens: &[usize],
) {
    let open_idx = block_opens.partition_point(|&p| p < item.span.start as usize);
    let block_open = block_opens
        .get(open_idx)
        .copied()
        .filter(|&p| p < item.span.end as usize);
    let (header, body): (Vec<Pending>, Vec<Pending>) = match block_open {
        Some(open) => comments
            .into_iter()
            .partition(|c| (c.span.start as usize) < open),
        None => (comments, Vec::new()),
    };
    item.comments
        .extend(header.into_iter().map(Pending::into_comment));
    if body.is_empty() {
        return;
    }
    let (mut slots, trailing): (Vec<Slot<'_>>, &mut Vec<Comment>) = match &mut item.kind {
        ItemKind::Enum(e) => (
            e.variants
                .iter_mut()
                .map(|v| Slot {
                    span: v.span,
                    docs: Some(&mut v.docs),
                    comments: &mut v.comments,
                })
                .collect(),
            &mut e.trailing_comments,
        ),
        ItemKind::Pred(p) => match &mut p.body {
            PredBody::Clauses {
                clauses,
                trailing_comments,
            } => (
                clauses
                    .iter_mut()
                    .map(|c| Slot {
                        span: c.span,
                        docs: Some(&mut c.docs),
                        comments: &mut c.comments,
                    })
                    .collect(),
                trailing_comments,
            ),
            PredBody::Extern => (Vec::new(), &mut item.comments),
        },
        ItemKind::Concept(c) => (
            c.rules
                .iter_mut()
                .map(|r| Slot {
                    span: r.span,
                    docs: Some(&mut r.docs),
                    comments: &mut r.comments,
                })
                .collect(),
            &mut c.trailing_comments,
        ),
        ItemKind::Trp(t) => (
            t.rules
                .iter_mut()
                .map(|r| Slot {
                    span: r.span,
                    docs: Some(&mut r.docs),
                    comments: &mut r.comments,
                })
                .collect(),
            &mut t.trailing_comments,
        ),
        ItemKind::Learn(l) => (
            l.entries
                .iter_mut()
                .map(|e| Slot {
                    span: e.span,
                    docs: None,
                    comments: &mut e.comments,
                })
                .collect(),
            &mut l.trailing_comments,
        ),
        ItemKind::Grammar(g) => (
            g.rules
                .iter_mut()
                .map(|r| Slot {
                    span: r.span,
                    docs: Some(&mut r.docs),
                    comments: &mut r.comments,
                })
                .collect(),
            &mut g.trailing_comments,
        ),
        ItemKind::Use(_) => (Vec::new(), &mut item.comments),
    };
    for c in body {
        let pos = c.span.start;
        let idx = slots.partition_point(|s| s.span.end <= pos);
        let within_next = slots.get(idx).is_some_and(|s| pos >= s.span.start);
        if let Some(prev) = idx.checked_sub(1).and_then(|i| slots.get_mut(i)) {
            if !within_next && ends_line_of(source, prev.span, pos) {
                prev.comments.push(c.into_comment());
                continue;
            }
        }
        match slots.get_mut(idx) {
            None => trailing.push(c.into_comment()),
            Some(slot) => match (&mut slot.docs, c.kind) {
                (Some(docs), CommentKind::Doc) if pos < slot.span.start => docs.push(c.text),
                _ => slot.comments.push(c.into_comment()),
            },
        }
    }
}
