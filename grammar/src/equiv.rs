//! Structural equality and hashing of syntax trees: blind to spans and layout, and (by
//! default) to docs and comments, optionally up to a consistent renaming of variables.
//!
//! One mechanism covers every node: the [`structural!`] macro below generates, for each AST
//! struct, [`Structural::eq_in`], [`Structural::hash_in`] and [`Structural::walk_mut`] from
//! a list of its fields, and destructures the struct with that list and no `..`, so adding a
//! field to the AST without saying how it compares is a compile error. The enums are matched
//! by hand the same way: every variant destructured in full, `self` matched without a
//! wildcard arm. [`Structural::walk_mut`] (every span and variable, mutably) is generated
//! the same way, and [`Module::without_spans`] is that walk.
//!
//! What compares equal, per [`Equivalence`]:
//! * spans never matter; docs and `//` comments only with `comments: true` (text only);
//! * with `renaming: true`, variables are equal up to a consistent one-to-one renaming within a
//!   scope: an item (a TRP's or concept's parameters are seen by its rules), and each clause of
//!   a predicate (which sees nothing of its declaration's parameter names). Two trees compared
//!   on their own (two literals, say) are one scope. `_` is equal to `_` in either mode;
//! * numbers compare as `f64` values (so `-0 == 0`) with the same unit; with
//!   `angles_in_radians: true`, `deg` is converted to radians first, so `180 deg` equals
//!   `3.141592653589793 rad`. NaN (which neither the parser nor the builder produces) is equal
//!   to NaN, so that equality stays an equivalence relation. Hashing is consistent with all
//!   of this: `-0` and `0` hash alike, all NaNs hash alike, equal trees hash alike in the same
//!   mode.

use std::collections::HashMap;
use std::hash::{Hash, Hasher};

use crate::ast::*;

/// What structural comparison ignores. [`Equivalence::STRUCTURAL`] (the default) ignores
/// spans, layout, docs and comments and nothing else.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Equivalence {
    /// Variables are equal up to consistent renaming within each scope.
    pub renaming: bool,
    /// Docs and comments must be equal too (their text; spans never).
    pub comments: bool,
    /// Degrees are compared as radians (`180 deg` = `3.14.. rad`), as the compiler reads them.
    pub angles_in_radians: bool,
}

impl Equivalence {
    /// Span-, layout-, doc- and comment-blind; variables by name; numbers as written.
    pub const STRUCTURAL: Equivalence = Equivalence {
        renaming: false,
        comments: false,
        angles_in_radians: false,
    };
    /// As [`Equivalence::STRUCTURAL`], and variables up to consistent renaming.
    pub const UP_TO_RENAMING: Equivalence = Equivalence {
        renaming: true,
        ..Equivalence::STRUCTURAL
    };
    /// Everything but spans: what a print/parse round trip must keep.
    pub const WITH_COMMENTS: Equivalence = Equivalence {
        comments: true,
        ..Equivalence::STRUCTURAL
    };

    /// Are `a` and `b` equal in this mode?
    pub fn eq<T: Structural + ?Sized>(self, a: &T, b: &T) -> bool {
        a.eq_in(b, &mut EqCx::new(self))
    }

    /// Feeds `t` to `state`, consistently with [`Equivalence::eq`] in this mode.
    pub fn hash<T: Structural + ?Sized, H: Hasher>(self, t: &T, state: &mut H) {
        t.hash_in(state, &mut HashCx::new(self));
    }

    /// `t`'s hash with the standard library's fixed-key hasher: the same on every run.
    pub fn hash_u64<T: Structural + ?Sized>(self, t: &T) -> u64 {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.hash(t, &mut h);
        h.finish()
    }
}

/// A node seen through an [`Equivalence`], for use as a `HashMap`/`HashSet` key. Two keys
/// compare in the left one's mode; keep one mode per map.
#[derive(Debug, Clone, Copy)]
pub struct Structurally<'a, T: ?Sized>(pub &'a T, pub Equivalence);

impl<T: Structural + ?Sized> PartialEq for Structurally<'_, T> {
    fn eq(&self, other: &Self) -> bool {
        self.1.eq(self.0, other.0)
    }
}

impl<T: Structural + ?Sized> Eq for Structurally<'_, T> {}

impl<T: Structural + ?Sized> Hash for Structurally<'_, T> {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.1.hash(self.0, state);
    }
}

/// Variable names seen so far in the current scope, numbered by first occurrence.
#[derive(Debug, Default)]
struct Names(HashMap<String, u32>);

/// The state of one equality test: the mode, and for renaming the bijection built so far.
#[derive(Debug)]
pub struct EqCx {
    mode: Equivalence,
    left: Names,
    right: Names,
    next: u32,
}

impl EqCx {
    pub fn new(mode: Equivalence) -> Self {
        EqCx {
            mode,
            left: Names::default(),
            right: Names::default(),
            next: 0,
        }
    }

    /// Two variable occurrences: equal by name, or with renaming, consistently paired.
    fn var(&mut self, a: &str, b: &str) -> bool {
        if !self.mode.renaming {
            return a == b;
        }
        match (self.left.0.get(a), self.right.0.get(b)) {
            (Some(x), Some(y)) => x == y,
            (None, None) => {
                self.left.0.insert(a.to_string(), self.next);
                self.right.0.insert(b.to_string(), self.next);
                self.next += 1;
                true
            }
            _ => false,
        }
    }

    /// Runs `f` in a fresh variable scope, restoring the outer one after.
    fn scoped(&mut self, f: impl FnOnce(&mut Self) -> bool) -> bool {
        if !self.mode.renaming {
            return f(self);
        }
        let left = std::mem::take(&mut self.left);
        let right = std::mem::take(&mut self.right);
        let next = std::mem::replace(&mut self.next, 0);
        let r = f(self);
        self.left = left;
        self.right = right;
        self.next = next;
        r
    }
}

/// The state of one hash: the mode, and for renaming the first-occurrence numbering.
#[derive(Debug)]
pub struct HashCx {
    mode: Equivalence,
    names: Names,
}

impl HashCx {
    pub fn new(mode: Equivalence) -> Self {
        HashCx {
            mode,
            names: Names::default(),
        }
    }

    fn var<H: Hasher>(&mut self, name: &str, state: &mut H) {
        if !self.mode.renaming {
            name.hash(state);
            return;
        }
        let next = self.names.0.len() as u32;
        let n = *self.names.0.entry(name.to_string()).or_insert(next);
        n.hash(state);
    }

    fn scoped(&mut self, f: impl FnOnce(&mut Self)) {
        if !self.mode.renaming {
            return f(self);
        }
        let outer = std::mem::take(&mut self.names);
        f(self);
        self.names = outer;
    }
}

/// Structural equality, hashing and span clearing of one kind of node (see the module doc).
pub trait Structural {
    fn eq_in(&self, other: &Self, cx: &mut EqCx) -> bool;
    fn hash_in<H: Hasher>(&self, state: &mut H, cx: &mut HashCx);
    /// Walks the node mutably: `visit` sees every span and every variable (each occurrence
    /// of a variable in a term, and each parameter name), in source order.
    fn walk_mut<V: VisitMut>(&mut self, visit: &mut V);

    /// Sets every span in the node to `Span::default()` and every id to [`AstId::DUMMY`].
    fn clear_spans(&mut self)
    where
        Self: Sized,
    {
        self.walk_mut(&mut ClearSpans);
    }
}

/// What [`Structural::walk_mut`] calls back; each does nothing unless overridden.
pub trait VisitMut {
    fn span(&mut self, _span: &mut Span) {}
    /// A node's id, before its children's (so numbering in walk order is preorder).
    fn id(&mut self, _id: &mut AstId) {}
    /// A variable occurrence (`Term::Var`) or a parameter name (the name, not its type).
    fn var(&mut self, _name: &mut Ident) {}
}

struct ClearSpans;

impl VisitMut for ClearSpans {
    fn span(&mut self, span: &mut Span) {
        *span = Span::default();
    }
    fn id(&mut self, id: &mut AstId) {
        *id = AstId::DUMMY;
    }
}

// ---------------------------------------------------------------------------------------
// Leaves and containers

macro_rules! leaf {
    ($($t:ty),*) => {$(
        impl Structural for $t {
            fn eq_in(&self, other: &Self, _: &mut EqCx) -> bool {
                self == other
            }
            fn hash_in<H: Hasher>(&self, state: &mut H, _: &mut HashCx) {
                self.hash(state);
            }
            fn walk_mut<V: VisitMut>(&mut self, _: &mut V) {}
        }
    )*};
}

leaf!(String, Mode, CmpOp, usize);

impl Structural for Span {
    fn eq_in(&self, _: &Self, _: &mut EqCx) -> bool {
        true
    }
    fn hash_in<H: Hasher>(&self, _: &mut H, _: &mut HashCx) {}
    fn walk_mut<V: VisitMut>(&mut self, visit: &mut V) {
        visit.span(self);
    }
}

/// Ids are where a node is, not what it is: never compared.
impl Structural for AstId {
    fn eq_in(&self, _: &Self, _: &mut EqCx) -> bool {
        true
    }
    fn hash_in<H: Hasher>(&self, _: &mut H, _: &mut HashCx) {}
    fn walk_mut<V: VisitMut>(&mut self, visit: &mut V) {
        visit.id(self);
    }
}

impl<T: Structural> Structural for Vec<T> {
    fn eq_in(&self, other: &Self, cx: &mut EqCx) -> bool {
        self.len() == other.len() && self.iter().zip(other).all(|(a, b)| a.eq_in(b, cx))
    }
    fn hash_in<H: Hasher>(&self, state: &mut H, cx: &mut HashCx) {
        self.len().hash(state);
        for x in self {
            x.hash_in(state, cx);
        }
    }
    fn walk_mut<V: VisitMut>(&mut self, visit: &mut V) {
        for x in self {
            x.walk_mut(visit);
        }
    }
}

impl<T: Structural> Structural for Option<T> {
    fn eq_in(&self, other: &Self, cx: &mut EqCx) -> bool {
        match (self, other) {
            (Some(a), Some(b)) => a.eq_in(b, cx),
            (None, None) => true,
            _ => false,
        }
    }
    fn hash_in<H: Hasher>(&self, state: &mut H, cx: &mut HashCx) {
        match self {
            Some(x) => {
                1u8.hash(state);
                x.hash_in(state, cx);
            }
            None => 0u8.hash(state),
        }
    }
    fn walk_mut<V: VisitMut>(&mut self, visit: &mut V) {
        if let Some(x) = self {
            x.walk_mut(visit);
        }
    }
}

impl<T: Structural> Structural for Box<T> {
    fn eq_in(&self, other: &Self, cx: &mut EqCx) -> bool {
        (**self).eq_in(other, cx)
    }
    fn hash_in<H: Hasher>(&self, state: &mut H, cx: &mut HashCx) {
        (**self).hash_in(state, cx);
    }
    fn walk_mut<V: VisitMut>(&mut self, visit: &mut V) {
        (**self).walk_mut(visit);
    }
}

/// A number in its comparison class: the value (degrees as radians when asked; `-0` as `0`,
/// every NaN as one NaN) and the unit it is then in.
fn number_key(value: f64, unit: Option<Unit>, mode: Equivalence) -> (f64, Option<Unit>) {
    let (v, u) = match unit {
        Some(Unit::Deg) if mode.angles_in_radians => (value.to_radians(), Some(Unit::Rad)),
        other => (value, other),
    };
    let v = if v == 0.0 {
        0.0
    } else if v.is_nan() {
        f64::NAN
    } else {
        v
    };
    (v, u)
}

fn numbers_eq(a: (f64, Option<Unit>), b: (f64, Option<Unit>), mode: Equivalence) -> bool {
    let (x, u) = number_key(a.0, a.1, mode);
    let (y, w) = number_key(b.0, b.1, mode);
    u == w && (x == y || (x.is_nan() && y.is_nan()))
}

fn hash_number<H: Hasher>(value: f64, unit: Option<Unit>, state: &mut H, mode: Equivalence) {
    let (v, u) = number_key(value, unit, mode);
    v.to_bits().hash(state);
    u.hash(state);
}

// ---------------------------------------------------------------------------------------
// Structs: one line per struct, every field named with how it compares.
//
// `node`: recursively; `trivia`: docs and comments, compared only with `comments: true`;
// `span`: never compared, cleared by `clear_spans`; `id`: the same, listed first so that the
// walk sees a node's id before its children's; `binder`: an `Ident` naming a variable
// (a parameter), compared as a variable. `scope` before the struct makes it a variable
// scope.

macro_rules! field_eq {
    (node, $a:expr, $b:expr, $cx:ident) => {
        $a.eq_in($b, $cx)
    };
    (trivia, $a:expr, $b:expr, $cx:ident) => {
        !$cx.mode.comments || $a.eq_in($b, $cx)
    };
    (span, $a:expr, $b:expr, $cx:ident) => {{
        let _ = ($a, $b);
        true
    }};
    (id, $a:expr, $b:expr, $cx:ident) => {{
        let _ = ($a, $b);
        true
    }};
    (binder, $a:expr, $b:expr, $cx:ident) => {
        $cx.var(&$a.name, &$b.name)
    };
}

macro_rules! field_hash {
    (node, $a:expr, $state:ident, $cx:ident) => {
        $a.hash_in($state, $cx)
    };
    (trivia, $a:expr, $state:ident, $cx:ident) => {
        if $cx.mode.comments {
            $a.hash_in($state, $cx)
        }
    };
    (span, $a:expr, $state:ident, $cx:ident) => {
        let _ = $a;
    };
    (id, $a:expr, $state:ident, $cx:ident) => {
        let _ = $a;
    };
    (binder, $a:expr, $state:ident, $cx:ident) => {
        $cx.var(&$a.name, $state)
    };
}

/// Every kind of field is walked (comments have spans too); a binder is also a variable.
macro_rules! field_walk {
    (binder, $a:expr, $visit:ident) => {{
        $visit.var($a);
        $a.walk_mut($visit)
    }};
    ($kind:ident, $a:expr, $visit:ident) => {
        $a.walk_mut($visit)
    };
}

macro_rules! structural {
    ($(#[$scope:ident])? $name:ident { $($field:ident: $kind:ident),* $(,)? }) => {
        impl Structural for $name {
            fn eq_in(&self, other: &Self, cx: &mut EqCx) -> bool {
                let $name { $($field),* } = self;
                structural!(@scope eq $($scope)?, cx, |cx: &mut EqCx| {
                    true $(&& field_eq!($kind, $field, &other.$field, cx))*
                })
            }
            fn hash_in<H: Hasher>(&self, state: &mut H, cx: &mut HashCx) {
                let $name { $($field),* } = self;
                structural!(@scope hash $($scope)?, cx, |cx: &mut HashCx| {
                    $(field_hash!($kind, $field, state, cx);)*
                })
            }
            fn walk_mut<V: VisitMut>(&mut self, visit: &mut V) {
                let $name { $($field),* } = self;
                $(field_walk!($kind, $field, visit);)*
            }
        }
    };
    (@scope $op:ident scope, $cx:ident, $f:expr) => {
        $cx.scoped($f)
    };
    (@scope eq, $cx:ident, $f:expr) => {
        ($f)($cx)
    };
    (@scope hash, $cx:ident, $f:expr) => {
        ($f)($cx)
    };
}

structural!(Ident {
    id: id,
    name: node,
    span: span
});
structural!(Comment {
    text: node,
    span: span
});
structural!(Module {
    docs: trivia,
    items: node,
    trailing_comments: trivia,
    errors: node,
    span: span
});
structural!(ErrorNode {
    item: node,
    span: span,
    kind: node
});
structural!(
    #[scope]
    Item {
        id: id,
        docs: trivia,
        comments: trivia,
        kind: node,
        span: span
    }
);
structural!(UseDecl {
    path: node,
    names: node
});
structural!(EnumDecl {
    name: node,
    variants: node,
    trailing_comments: trivia
});
structural!(Variant {
    docs: trivia,
    comments: trivia,
    name: node,
    span: span
});
structural!(TypeRef { name: node });
structural!(Param {
    id: id,
    mode: node,
    name: binder,
    ty: node,
    span: span
});
structural!(PredDecl {
    name: node,
    params: node,
    result: node,
    body: node
});
structural!(
    #[scope]
    Clause {
        id: id,
        docs: trivia,
        comments: trivia,
        head: node,
        args: node,
        result: node,
        body: node,
        span: span,
    }
);
structural!(ConceptDecl {
    name: node,
    params: node,
    result: node,
    rules: node,
    trailing_comments: trivia
});
structural!(ValueRule {
    id: id,
    docs: trivia,
    comments: trivia,
    value: node,
    body: node,
    span: span
});
structural!(TrpDecl {
    name: node,
    params: node,
    result: node,
    rules: node,
    trailing_comments: trivia
});
structural!(TrpRule {
    id: id,
    docs: trivia,
    comments: trivia,
    kind: node,
    span: span
});
structural!(ActionRef {
    name: node,
    args: node,
    span: span
});
structural!(LearnDecl {
    target: node,
    entries: node,
    trailing_comments: trivia
});
structural!(LearnEntry {
    id: id,
    comments: trivia,
    kind: node,
    span: span
});
structural!(GrammarDecl {
    name: node,
    rules: node,
    trailing_comments: trivia
});
structural!(GrammarRule {
    id: id,
    docs: trivia,
    comments: trivia,
    head: node,
    body: node,
    span: span
});
structural!(ModeDecl {
    name: node,
    args: node,
    result: node
});
structural!(ModeArg {
    mode: node,
    ty: node,
    span: span
});
structural!(Setting {
    name: node,
    value: node,
    span: span
});

impl Structural for Unit {
    fn eq_in(&self, other: &Self, _: &mut EqCx) -> bool {
        self == other
    }
    fn hash_in<H: Hasher>(&self, state: &mut H, _: &mut HashCx) {
        self.hash(state);
    }
    fn walk_mut<V: VisitMut>(&mut self, _: &mut V) {}
}

// ---------------------------------------------------------------------------------------
// Enums: `self` matched exhaustively (a new variant is a compile error), each variant
// destructured in full, the discriminant hashed first.

impl Structural for ItemKind {
    fn eq_in(&self, other: &Self, cx: &mut EqCx) -> bool {
        match self {
            ItemKind::Use(a) => matches!(other, ItemKind::Use(b) if a.eq_in(b, cx)),
            ItemKind::Enum(a) => matches!(other, ItemKind::Enum(b) if a.eq_in(b, cx)),
            ItemKind::Pred(a) => matches!(other, ItemKind::Pred(b) if a.eq_in(b, cx)),
            ItemKind::Concept(a) => matches!(other, ItemKind::Concept(b) if a.eq_in(b, cx)),
            ItemKind::Trp(a) => matches!(other, ItemKind::Trp(b) if a.eq_in(b, cx)),
            ItemKind::Learn(a) => matches!(other, ItemKind::Learn(b) if a.eq_in(b, cx)),
            ItemKind::Grammar(a) => matches!(other, ItemKind::Grammar(b) if a.eq_in(b, cx)),
        }
    }
    fn hash_in<H: Hasher>(&self, state: &mut H, cx: &mut HashCx) {
        std::mem::discriminant(self).hash(state);
        match self {
            ItemKind::Use(a) => a.hash_in(state, cx),
            ItemKind::Enum(a) => a.hash_in(state, cx),
            ItemKind::Pred(a) => a.hash_in(state, cx),
            ItemKind::Concept(a) => a.hash_in(state, cx),
            ItemKind::Trp(a) => a.hash_in(state, cx),
            ItemKind::Learn(a) => a.hash_in(state, cx),
            ItemKind::Grammar(a) => a.hash_in(state, cx),
        }
    }
    fn walk_mut<V: VisitMut>(&mut self, visit: &mut V) {
        match self {
            ItemKind::Use(a) => a.walk_mut(visit),
            ItemKind::Enum(a) => a.walk_mut(visit),
            ItemKind::Pred(a) => a.walk_mut(visit),
            ItemKind::Concept(a) => a.walk_mut(visit),
            ItemKind::Trp(a) => a.walk_mut(visit),
            ItemKind::Learn(a) => a.walk_mut(visit),
            ItemKind::Grammar(a) => a.walk_mut(visit),
        }
    }
}

impl Structural for ErrorNodeKind {
    fn eq_in(&self, other: &Self, cx: &mut EqCx) -> bool {
        match (self, other) {
            (ErrorNodeKind::Item(a), ErrorNodeKind::Item(b)) => a.eq_in(b, cx),
            (ErrorNodeKind::TrpRule(a), ErrorNodeKind::TrpRule(b)) => a.eq_in(b, cx),
            (ErrorNodeKind::ValueRule(a), ErrorNodeKind::ValueRule(b)) => a.eq_in(b, cx),
            (ErrorNodeKind::Clause(a), ErrorNodeKind::Clause(b)) => a.eq_in(b, cx),
            (ErrorNodeKind::LearnEntry(a), ErrorNodeKind::LearnEntry(b)) => a.eq_in(b, cx),
            (
                ErrorNodeKind::Item(_)
                | ErrorNodeKind::TrpRule(_)
                | ErrorNodeKind::ValueRule(_)
                | ErrorNodeKind::Clause(_)
                | ErrorNodeKind::LearnEntry(_),
                _,
            ) => false,
        }
    }
    fn hash_in<H: Hasher>(&self, state: &mut H, cx: &mut HashCx) {
        match self {
            ErrorNodeKind::Item(a) => {
                0u8.hash(state);
                a.hash_in(state, cx)
            }
            ErrorNodeKind::TrpRule(a) => {
                1u8.hash(state);
                a.hash_in(state, cx)
            }
            ErrorNodeKind::ValueRule(a) => {
                2u8.hash(state);
                a.hash_in(state, cx)
            }
            ErrorNodeKind::Clause(a) => {
                3u8.hash(state);
                a.hash_in(state, cx)
            }
            ErrorNodeKind::LearnEntry(a) => {
                4u8.hash(state);
                a.hash_in(state, cx)
            }
        }
    }
    fn walk_mut<V: VisitMut>(&mut self, visit: &mut V) {
        match self {
            ErrorNodeKind::Item(a) => a.walk_mut(visit),
            ErrorNodeKind::TrpRule(a) => a.walk_mut(visit),
            ErrorNodeKind::ValueRule(a) => a.walk_mut(visit),
            ErrorNodeKind::Clause(a) => a.walk_mut(visit),
            ErrorNodeKind::LearnEntry(a) => a.walk_mut(visit),
        }
    }
}

impl Structural for UseNames {
    fn eq_in(&self, other: &Self, cx: &mut EqCx) -> bool {
        match self {
            UseNames::Glob(_) => matches!(other, UseNames::Glob(_)),
            UseNames::Names(a) => matches!(other, UseNames::Names(b) if a.eq_in(b, cx)),
        }
    }
    fn hash_in<H: Hasher>(&self, state: &mut H, cx: &mut HashCx) {
        std::mem::discriminant(self).hash(state);
        match self {
            UseNames::Glob(_) => {}
            UseNames::Names(a) => a.hash_in(state, cx),
        }
    }
    fn walk_mut<V: VisitMut>(&mut self, visit: &mut V) {
        match self {
            UseNames::Glob(span) => span.walk_mut(visit),
            UseNames::Names(a) => a.walk_mut(visit),
        }
    }
}

impl Structural for PredBody {
    fn eq_in(&self, other: &Self, cx: &mut EqCx) -> bool {
        match self {
            PredBody::Extern => matches!(other, PredBody::Extern),
            PredBody::Clauses {
                clauses,
                trailing_comments,
            } => {
                let PredBody::Clauses {
                    clauses: c2,
                    trailing_comments: t2,
                } = other
                else {
                    return false;
                };
                clauses.eq_in(c2, cx) && field_eq!(trivia, trailing_comments, t2, cx)
            }
        }
    }
    fn hash_in<H: Hasher>(&self, state: &mut H, cx: &mut HashCx) {
        std::mem::discriminant(self).hash(state);
        match self {
            PredBody::Extern => {}
            PredBody::Clauses {
                clauses,
                trailing_comments,
            } => {
                clauses.hash_in(state, cx);
                field_hash!(trivia, trailing_comments, state, cx);
            }
        }
    }
    fn walk_mut<V: VisitMut>(&mut self, visit: &mut V) {
        match self {
            PredBody::Extern => {}
            PredBody::Clauses {
                clauses,
                trailing_comments,
            } => {
                clauses.walk_mut(visit);
                trailing_comments.walk_mut(visit);
            }
        }
    }
}

impl Structural for TrpRuleKind {
    fn eq_in(&self, other: &Self, cx: &mut EqCx) -> bool {
        match self {
            TrpRuleKind::Goal { condition } => {
                matches!(other, TrpRuleKind::Goal { condition: c2 } if condition.eq_in(c2, cx))
            }
            TrpRuleKind::Action { action, condition } => {
                let TrpRuleKind::Action {
                    action: a2,
                    condition: c2,
                } = other
                else {
                    return false;
                };
                action.eq_in(a2, cx) && condition.eq_in(c2, cx)
            }
        }
    }
    fn hash_in<H: Hasher>(&self, state: &mut H, cx: &mut HashCx) {
        std::mem::discriminant(self).hash(state);
        match self {
            TrpRuleKind::Goal { condition } => condition.hash_in(state, cx),
            TrpRuleKind::Action { action, condition } => {
                action.hash_in(state, cx);
                condition.hash_in(state, cx);
            }
        }
    }
    fn walk_mut<V: VisitMut>(&mut self, visit: &mut V) {
        match self {
            TrpRuleKind::Goal { condition } => condition.walk_mut(visit),
            TrpRuleKind::Action { action, condition } => {
                action.walk_mut(visit);
                condition.walk_mut(visit);
            }
        }
    }
}

impl Structural for GrammarSymbol {
    fn eq_in(&self, other: &Self, cx: &mut EqCx) -> bool {
        match self {
            GrammarSymbol::NonTerminal(a) => {
                matches!(other, GrammarSymbol::NonTerminal(b) if a.eq_in(b, cx))
            }
            GrammarSymbol::Terminal {
                trp,
                action,
                span,
                id,
            } => {
                let GrammarSymbol::Terminal {
                    trp: t2,
                    action: a2,
                    span: s2,
                    id: i2,
                } = other
                else {
                    return false;
                };
                field_eq!(span, span, s2, cx)
                    && field_eq!(id, id, i2, cx)
                    && trp.eq_in(t2, cx)
                    && action.eq_in(a2, cx)
            }
        }
    }
    fn hash_in<H: Hasher>(&self, state: &mut H, cx: &mut HashCx) {
        std::mem::discriminant(self).hash(state);
        match self {
            GrammarSymbol::NonTerminal(a) => a.hash_in(state, cx),
            GrammarSymbol::Terminal { trp, action, .. } => {
                trp.hash_in(state, cx);
                action.hash_in(state, cx);
            }
        }
    }
    fn walk_mut<V: VisitMut>(&mut self, visit: &mut V) {
        match self {
            GrammarSymbol::NonTerminal(a) => a.walk_mut(visit),
            GrammarSymbol::Terminal {
                trp,
                action,
                span,
                id,
            } => {
                id.walk_mut(visit);
                trp.walk_mut(visit);
                action.walk_mut(visit);
                span.walk_mut(visit);
            }
        }
    }
}

impl Structural for LearnEntryKind {
    fn eq_in(&self, other: &Self, cx: &mut EqCx) -> bool {
        match self {
            LearnEntryKind::Head(a) => matches!(other, LearnEntryKind::Head(b) if a.eq_in(b, cx)),
            LearnEntryKind::Body(a) => matches!(other, LearnEntryKind::Body(b) if a.eq_in(b, cx)),
            LearnEntryKind::Compare(a) => {
                matches!(other, LearnEntryKind::Compare(b) if a.eq_in(b, cx))
            }
            LearnEntryKind::Set(a) => matches!(other, LearnEntryKind::Set(b) if a.eq_in(b, cx)),
        }
    }
    fn hash_in<H: Hasher>(&self, state: &mut H, cx: &mut HashCx) {
        std::mem::discriminant(self).hash(state);
        match self {
            LearnEntryKind::Head(a) | LearnEntryKind::Body(a) => a.hash_in(state, cx),
            LearnEntryKind::Compare(a) => a.hash_in(state, cx),
            LearnEntryKind::Set(a) => a.hash_in(state, cx),
        }
    }
    fn walk_mut<V: VisitMut>(&mut self, visit: &mut V) {
        match self {
            LearnEntryKind::Head(a) | LearnEntryKind::Body(a) => a.walk_mut(visit),
            LearnEntryKind::Compare(a) => a.walk_mut(visit),
            LearnEntryKind::Set(a) => a.walk_mut(visit),
        }
    }
}

impl Structural for Literal {
    fn eq_in(&self, other: &Self, cx: &mut EqCx) -> bool {
        match self {
            Literal::Call {
                name,
                args,
                span,
                id,
            } => {
                let Literal::Call {
                    name: n2,
                    args: a2,
                    span: s2,
                    id: i2,
                } = other
                else {
                    return false;
                };
                field_eq!(span, span, s2, cx)
                    && field_eq!(id, id, i2, cx)
                    && name.eq_in(n2, cx)
                    && args.eq_in(a2, cx)
            }
            Literal::Compare {
                lhs,
                op,
                rhs,
                span,
                id,
            } => {
                let Literal::Compare {
                    lhs: l2,
                    op: o2,
                    rhs: r2,
                    span: s2,
                    id: i2,
                } = other
                else {
                    return false;
                };
                field_eq!(span, span, s2, cx)
                    && field_eq!(id, id, i2, cx)
                    && lhs.eq_in(l2, cx)
                    && op == o2
                    && rhs.eq_in(r2, cx)
            }
            Literal::Not { body, span, id } => {
                let Literal::Not {
                    body: b2,
                    span: s2,
                    id: i2,
                } = other
                else {
                    return false;
                };
                field_eq!(span, span, s2, cx) && field_eq!(id, id, i2, cx) && body.eq_in(b2, cx)
            }
        }
    }
    fn hash_in<H: Hasher>(&self, state: &mut H, cx: &mut HashCx) {
        std::mem::discriminant(self).hash(state);
        match self {
            Literal::Call {
                name,
                args,
                span,
                id,
            } => {
                field_hash!(span, span, state, cx);
                field_hash!(id, id, state, cx);
                name.hash_in(state, cx);
                args.hash_in(state, cx);
            }
            Literal::Compare {
                lhs,
                op,
                rhs,
                span,
                id,
            } => {
                field_hash!(span, span, state, cx);
                field_hash!(id, id, state, cx);
                lhs.hash_in(state, cx);
                op.hash_in(state, cx);
                rhs.hash_in(state, cx);
            }
            Literal::Not { body, span, id } => {
                field_hash!(span, span, state, cx);
                field_hash!(id, id, state, cx);
                body.hash_in(state, cx);
            }
        }
    }
    fn walk_mut<V: VisitMut>(&mut self, visit: &mut V) {
        match self {
            Literal::Call {
                name,
                args,
                span,
                id,
            } => {
                id.walk_mut(visit);
                span.walk_mut(visit);
                name.walk_mut(visit);
                args.walk_mut(visit);
            }
            Literal::Compare {
                lhs,
                op,
                rhs,
                span,
                id,
            } => {
                id.walk_mut(visit);
                span.walk_mut(visit);
                lhs.walk_mut(visit);
                op.walk_mut(visit);
                rhs.walk_mut(visit);
            }
            Literal::Not { body, span, id } => {
                id.walk_mut(visit);
                span.walk_mut(visit);
                body.walk_mut(visit);
            }
        }
    }
}

impl Structural for Term {
    fn eq_in(&self, other: &Self, cx: &mut EqCx) -> bool {
        match self {
            Term::Var(a) => matches!(other, Term::Var(b) if cx.var(&a.name, &b.name)),
            Term::Wildcard { span, id } => {
                let Term::Wildcard { span: s2, id: i2 } = other else {
                    return false;
                };
                field_eq!(span, span, s2, cx) && field_eq!(id, id, i2, cx)
            }
            Term::Number {
                value,
                unit,
                span,
                id,
            } => {
                let Term::Number {
                    value: v2,
                    unit: u2,
                    span: s2,
                    id: i2,
                } = other
                else {
                    return false;
                };
                field_eq!(span, span, s2, cx)
                    && field_eq!(id, id, i2, cx)
                    && numbers_eq((*value, *unit), (*v2, *u2), cx.mode)
            }
            Term::Symbol(a) => matches!(other, Term::Symbol(b) if a.eq_in(b, cx)),
            Term::Call {
                name,
                args,
                span,
                id,
            } => {
                let Term::Call {
                    name: n2,
                    args: a2,
                    span: s2,
                    id: i2,
                } = other
                else {
                    return false;
                };
                field_eq!(span, span, s2, cx)
                    && field_eq!(id, id, i2, cx)
                    && name.eq_in(n2, cx)
                    && args.eq_in(a2, cx)
            }
        }
    }
    fn hash_in<H: Hasher>(&self, state: &mut H, cx: &mut HashCx) {
        std::mem::discriminant(self).hash(state);
        match self {
            Term::Var(a) => cx.var(&a.name, state),
            Term::Wildcard { span, id } => {
                field_hash!(span, span, state, cx);
                field_hash!(id, id, state, cx);
            }
            Term::Number {
                value,
                unit,
                span,
                id,
            } => {
                field_hash!(span, span, state, cx);
                field_hash!(id, id, state, cx);
                hash_number(*value, *unit, state, cx.mode);
            }
            Term::Symbol(a) => a.hash_in(state, cx),
            Term::Call {
                name,
                args,
                span,
                id,
            } => {
                field_hash!(span, span, state, cx);
                field_hash!(id, id, state, cx);
                name.hash_in(state, cx);
                args.hash_in(state, cx);
            }
        }
    }
    fn walk_mut<V: VisitMut>(&mut self, visit: &mut V) {
        match self {
            Term::Var(a) => {
                visit.var(a);
                a.walk_mut(visit);
            }
            Term::Symbol(a) => a.walk_mut(visit),
            Term::Wildcard { span, id } => {
                id.walk_mut(visit);
                span.walk_mut(visit);
            }
            Term::Number {
                value: _,
                unit: _,
                span,
                id,
            } => {
                id.walk_mut(visit);
                span.walk_mut(visit);
            }
            Term::Call {
                name,
                args,
                span,
                id,
            } => {
                id.walk_mut(visit);
                span.walk_mut(visit);
                name.walk_mut(visit);
                args.walk_mut(visit);
            }
        }
    }
}

impl Module {
    /// A clone with every `Span` set to `Span::default()` (docs and comments kept), so that
    /// `==` compares structure, comments included. Comparing with
    /// [`Equivalence::WITH_COMMENTS`] says the same without the copy.
    pub fn without_spans(&self) -> Module {
        let mut m = self.clone();
        m.clear_spans();
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse;

    fn module(src: &str) -> Module {
        let p = parse(src);
        assert!(p.errors.is_empty(), "{:?}", p.errors);
        p.module
    }

    fn lit(src: &str) -> Literal {
        let m = module(&format!("trp t(S: State) -> Action {{ a :- {src}. }}"));
        let ItemKind::Trp(t) = &m.items[0].kind else {
            panic!("not a trp")
        };
        let TrpRuleKind::Action { condition, .. } = &t.rules[0].kind else {
            panic!("not an action rule")
        };
        condition[0].clone()
    }

    fn same(mode: Equivalence, a: &Module, b: &Module) -> bool {
        let eq = mode.eq(a, b);
        if eq {
            assert_eq!(
                mode.hash_u64(a),
                mode.hash_u64(b),
                "equal trees, different hashes"
            );
        }
        eq
    }

    #[test]
    fn layout_comments_and_spans_do_not_matter() {
        let a = module("trp w(S: State) -> Action {\n    go_fwd :- p(S), D <= 0.5 m.\n}\n");
        let b =
            module("// hi\n/// doc\ntrp   w( S :State)->Action{go_fwd:-p(S),\n D<=0.50 m. // x\n}");
        assert!(same(Equivalence::STRUCTURAL, &a, &b));
        assert!(!Equivalence::WITH_COMMENTS.eq(&a, &b));
        let c = module("trp w(S: State) -> Action {\n    go_fwd :- p(S), D < 0.5 m.\n}\n");
        assert!(!same(Equivalence::STRUCTURAL, &a, &c));
    }

    #[test]
    fn renaming_is_per_scope_and_one_to_one() {
        let a = module("trp w(S: State) -> Action { go :- p(S, D), D > 1 m. }");
        let b = module("trp w(T: State) -> Action { go :- p(T, E), E > 1 m. }");
        assert!(!same(Equivalence::STRUCTURAL, &a, &b));
        assert!(same(Equivalence::UP_TO_RENAMING, &a, &b));
        // Not one-to-one: two variables cannot become one.
        let c = module("trp w(S: State) -> Action { go :- p(S, S), S > 1 m. }");
        assert!(!same(Equivalence::UP_TO_RENAMING, &a, &c));
        // The TRP's parameter is seen by its rules: renaming it alone changes meaning.
        let d = module("trp w(T: State) -> Action { go :- p(S, D), D > 1 m. }");
        assert!(!same(Equivalence::UP_TO_RENAMING, &a, &d));
        // Each clause of a predicate is its own scope.
        let p = module("pred q(+S: State) { q(S) :- r(S). q(X) :- r(X). }");
        let q = module("pred q(+A: State) { q(B) :- r(B). q(B) :- r(B). }");
        assert!(same(Equivalence::UP_TO_RENAMING, &p, &q));
        assert!(!same(Equivalence::STRUCTURAL, &p, &q));
    }

    #[test]
    fn numbers_compare_as_values_and_hash_consistently() {
        let mode = Equivalence::STRUCTURAL;
        let zero = lit("D = 0 m");
        let minus_zero = match zero.clone() {
            Literal::Compare {
                lhs, op, span, id, ..
            } => Literal::Compare {
                lhs,
                op,
                rhs: Term::Number {
                    value: -0.0,
                    unit: Some(Unit::M),
                    span,
                    id,
                },
                span,
                id,
            },
            other => other,
        };
        assert!(mode.eq(&zero, &minus_zero));
        assert_eq!(mode.hash_u64(&zero), mode.hash_u64(&minus_zero));
        assert!(!mode.eq(&lit("D = 0 m"), &lit("D = 0 rad")));
        assert!(!mode.eq(&lit("D = 0 m"), &lit("D = 0")));
        let deg = lit("A = 180 deg");
        let rad = lit(&format!("A = {} rad", std::f64::consts::PI));
        assert!(!mode.eq(&deg, &rad));
        let radians = Equivalence {
            angles_in_radians: true,
            ..mode
        };
        assert!(radians.eq(&deg, &rad));
        assert_eq!(radians.hash_u64(&deg), radians.hash_u64(&rad));
        let nan = |v: f64| Term::Number {
            value: v,
            unit: None,
            span: Span::default(),
            id: AstId::DUMMY,
        };
        assert!(mode.eq(&nan(f64::NAN), &nan(-f64::NAN)));
        assert_eq!(
            mode.hash_u64(&nan(f64::NAN)),
            mode.hash_u64(&nan(-f64::NAN))
        );
        assert!(!mode.eq(&nan(f64::NAN), &nan(1.0)));
    }

    #[test]
    fn structurally_keys_a_map() {
        let mut set = std::collections::HashSet::new();
        let a = lit("p(S, _)");
        let b = lit("p( S,_ )");
        let c = lit("p(T, _)");
        set.insert(Structurally(&a, Equivalence::STRUCTURAL));
        assert!(set.contains(&Structurally(&b, Equivalence::STRUCTURAL)));
        assert!(!set.contains(&Structurally(&c, Equivalence::STRUCTURAL)));
    }

    #[test]
    fn without_spans_clears_every_span_and_keeps_comments() {
        let a = module("// c\ntrp w(S: State) -> Action { go :- p(S). }");
        let b = module("// c\n\n\ntrp w(S:State)->Action{go:-p(S).}");
        assert_ne!(a, b);
        assert_eq!(a.without_spans(), b.without_spans());
        let c = module("// d\ntrp w(S: State) -> Action { go :- p(S). }");
        assert_ne!(a.without_spans(), c.without_spans());
    }
}
