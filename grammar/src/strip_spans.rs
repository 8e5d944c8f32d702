//! [`Module::without_spans`]: a copy of a tree with every [`Span`] zeroed, so that trees from
//! different sources (a module and the parse of its printout) compare by structure alone.

use crate::ast::*;

impl Module {
    /// A clone with every `Span` set to `Span::default()`.
    pub fn without_spans(&self) -> Module {
        let mut m = self.clone();
        m.span = Span::default();
        clear_comments(&mut m.trailing_comments);
        for item in &mut m.items {
            item_spans(item);
        }
        m
    }
}

fn clear_comments(comments: &mut [Comment]) {
    for c in comments {
        c.span = Span::default();
    }
}

fn ident(id: &mut Ident) {
    id.span = Span::default();
}

fn item_spans(item: &mut Item) {
    item.span = Span::default();
    clear_comments(&mut item.comments);
    match &mut item.kind {
        ItemKind::Use(u) => {
            u.path.iter_mut().for_each(ident);
            match &mut u.names {
                UseNames::Glob(span) => *span = Span::default(),
                UseNames::Names(names) => names.iter_mut().for_each(ident),
            }
        }
        ItemKind::Enum(e) => {
            ident(&mut e.name);
            clear_comments(&mut e.trailing_comments);
            for v in &mut e.variants {
                v.span = Span::default();
                ident(&mut v.name);
                clear_comments(&mut v.comments);
            }
        }
        ItemKind::Pred(p) => {
            ident(&mut p.name);
            params(&mut p.params);
            if let Some(t) = &mut p.result {
                ident(&mut t.name);
            }
            if let PredBody::Clauses {
                clauses,
                trailing_comments,
            } = &mut p.body
            {
                clear_comments(trailing_comments);
                for c in clauses {
                    c.span = Span::default();
                    clear_comments(&mut c.comments);
                    ident(&mut c.head);
                    c.args.iter_mut().for_each(term);
                    if let Some(r) = &mut c.result {
                        term(r);
                    }
                    literals(&mut c.body);
                }
            }
        }
        ItemKind::Concept(c) => {
            ident(&mut c.name);
            params(&mut c.params);
            ident(&mut c.result.name);
            clear_comments(&mut c.trailing_comments);
            for r in &mut c.rules {
                r.span = Span::default();
                clear_comments(&mut r.comments);
                term(&mut r.value);
                literals(&mut r.body);
            }
        }
        ItemKind::Trp(t) => {
            ident(&mut t.name);
            params(&mut t.params);
            ident(&mut t.result.name);
            clear_comments(&mut t.trailing_comments);
            for r in &mut t.rules {
                r.span = Span::default();
                clear_comments(&mut r.comments);
                match &mut r.kind {
                    TrpRuleKind::Goal { condition } => literals(condition),
                    TrpRuleKind::Action { action, condition } => {
                        action.span = Span::default();
                        ident(&mut action.name);
                        if let Some(args) = &mut action.args {
                            args.iter_mut().for_each(term);
                        }
                        literals(condition);
                    }
                }
            }
        }
        ItemKind::Learn(l) => {
            ident(&mut l.target);
            clear_comments(&mut l.trailing_comments);
            for e in &mut l.entries {
                e.span = Span::default();
                clear_comments(&mut e.comments);
                match &mut e.kind {
                    LearnEntryKind::Head(m) | LearnEntryKind::Body(m) => {
                        ident(&mut m.name);
                        for a in m.args.iter_mut().chain(m.result.as_mut()) {
                            a.span = Span::default();
                            ident(&mut a.ty.name);
                        }
                    }
                    LearnEntryKind::Compare(types) => {
                        types.iter_mut().for_each(|t| ident(&mut t.name))
                    }
                    LearnEntryKind::Set(settings) => {
                        for s in settings {
                            s.span = Span::default();
                            ident(&mut s.name);
                            term(&mut s.value);
                        }
                    }
                }
            }
        }
    }
}

fn params(params: &mut [Param]) {
    for p in params {
        p.span = Span::default();
        ident(&mut p.name);
        ident(&mut p.ty.name);
    }
}

fn literals(lits: &mut [Literal]) {
    for lit in lits {
        match lit {
            Literal::Call { name, args, span } => {
                *span = Span::default();
                ident(name);
                args.iter_mut().for_each(term);
            }
            Literal::Compare { lhs, rhs, span, .. } => {
                *span = Span::default();
                term(lhs);
                term(rhs);
            }
            Literal::Not { body, span } => {
                *span = Span::default();
                literals(body);
            }
        }
    }
}

fn term(t: &mut Term) {
    match t {
        Term::Var(id) | Term::Symbol(id) => ident(id),
        Term::Wildcard(span) | Term::Number { span, .. } => *span = Span::default(),
        Term::Call { name, args, span } => {
            *span = Span::default();
            ident(name);
            args.iter_mut().for_each(term);
        }
    }
}
