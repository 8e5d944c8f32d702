//! The abstract syntax tree of a `.trp` module.
//!
//! Every node carries the byte [`Span`] of the source it came from. Comments are kept: `///`
//! doc comments attach to the item, rule or variant that follows them, and ordinary `//`
//! comments attach to the next node as `comments` (or to the enclosing block's or module's
//! `trailing_comments` when nothing follows), so the canonical printer can put them back.
//!
//! Naming convention (it is what lets the parser tell variables from constants, and it is the
//! convention of Prolog and Aleph, so learned output reads like the paper): variables and type
//! names start with an upper-case letter or `_`; predicates, TRPs, enum values and actions start
//! with a lower-case letter.
//!
//! Every node the semantic model talks about (items, parameters, rules, literals, terms and
//! names) has an [`AstId`]: its number within its module, given by one walk over the tree when
//! it is parsed ([`crate::parse`]) or built ([`crate::build::module`]), or by
//! [`Module::number_nodes`] after an edit. Ids, not spans, tell nodes apart: a built tree's
//! spans are all empty, and an edit moves every span after it.
//!
//! Equality of trees ignores nothing: compare [`Module::without_spans`] when spans and ids
//! must not matter (the print/parse round trip).

/// A half-open byte range `start..end` into the source text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct Span {
    pub start: u32,
    pub end: u32,
}

impl Span {
    pub fn new(start: usize, end: usize) -> Self {
        Span {
            start: start as u32,
            end: end as u32,
        }
    }

    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span {
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }

    pub fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// A node's identity within its module (see the module docs). [`AstId::DUMMY`] until the
/// tree is numbered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct AstId(pub u32);

impl AstId {
    /// Not numbered yet: what every constructor gives before [`Module::number_nodes`].
    pub const DUMMY: AstId = AstId(u32::MAX);

    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl Default for AstId {
    fn default() -> Self {
        AstId::DUMMY
    }
}

/// A name as written, with its span. Lower-case names are predicates, TRPs, enum values and
/// actions; upper-case names are variables and types.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Ident {
    pub name: String,
    pub span: Span,
    pub id: AstId,
}

impl Ident {
    /// A name not numbered yet, at `span`.
    pub fn new(name: impl Into<String>, span: Span) -> Ident {
        Ident {
            name: name.into(),
            span,
            id: AstId::DUMMY,
        }
    }
}

/// A `//` comment (text without the slashes, trimmed of one leading space).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Comment {
    pub text: String,
    pub span: Span,
}

/// Doc comment lines (`///`), one string per line, without the slashes and one leading space.
pub type Docs = Vec<String>;

/// One `.trp` file.
#[derive(Debug, Clone, PartialEq)]
pub struct Module {
    /// `//!` module doc lines at the top of the file.
    pub docs: Docs,
    pub items: Vec<Item>,
    /// Comments after the last item.
    pub trailing_comments: Vec<Comment>,
    /// What the parser kept of the parts it could not build (see [`ErrorNode`]); empty
    /// when the module has no syntax errors.
    pub errors: Vec<ErrorNode>,
    pub span: Span,
}

/// An error node: what the parser kept of a rule, clause or item it could not build (one
/// being typed), for editors. Its tokens up to the syntax error were completed just enough to
/// parse (unclosed brackets closed, a missing term as `_`, a missing `.`), the tail after the
/// error dropped; completed parts have empty spans, real tokens their own. The checker and the
/// printer ignore error nodes (the module has syntax errors).
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorNode {
    /// The kept item the broken rule or clause belongs to (an index into `items`); `None` for
    /// a broken item.
    pub item: Option<usize>,
    /// The source of the broken part, from its first token to where parsing resumed.
    pub span: Span,
    pub kind: ErrorNodeKind,
}

#[derive(Debug, Clone, PartialEq)]
pub enum ErrorNodeKind {
    /// An item dropped whole (its header broken, or its block not closed).
    Item(Box<Item>),
    TrpRule(TrpRule),
    ValueRule(ValueRule),
    Clause(Clause),
    /// An entry of a `learn` block (`head`, `body`, `compare`, `set`).
    LearnEntry(LearnEntry),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    pub docs: Docs,
    pub comments: Vec<Comment>,
    pub kind: ItemKind,
    pub span: Span,
    pub id: AstId,
}

#[derive(Debug, Clone, PartialEq)]
pub enum ItemKind {
    Use(UseDecl),
    Enum(EnumDecl),
    Pred(PredDecl),
    Concept(ConceptDecl),
    Trp(TrpDecl),
    Learn(LearnDecl),
    Grammar(GrammarDecl),
}

/// `use nav::{State, closest_obst};`, `use wander::wander;` or `use nav::*;`.
///
/// `path` names a module: `nav` is the standard library, any other path is a file relative to
/// the importing file (`use a::b::{x};` reads `a/b.trp`).
#[derive(Debug, Clone, PartialEq)]
pub struct UseDecl {
    pub path: Vec<Ident>,
    pub names: UseNames,
}

#[derive(Debug, Clone, PartialEq)]
pub enum UseNames {
    /// `use m::*;`
    Glob(Span),
    /// `use m::x;` (one name, printed without braces) or `use m::{x, y};`
    Names(Vec<Ident>),
}

/// `enum Zone { obstacle, obstacle_free }`
#[derive(Debug, Clone, PartialEq)]
pub struct EnumDecl {
    pub name: Ident,
    pub variants: Vec<Variant>,
    pub trailing_comments: Vec<Comment>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Variant {
    pub docs: Docs,
    pub comments: Vec<Comment>,
    pub name: Ident,
    pub span: Span,
}

/// The mode of an argument: `+` input (bound on call), `-` output (bound by the call), `#` a
/// constant (in learning bias: the learner may put a constant there).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mode {
    In,
    Out,
    Const,
}

/// A type as written: `State`, `Meters`, `Zone`, ...
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct TypeRef {
    pub name: Ident,
}

/// `+S: State` in a parameter list. A parameter without a mode is an input.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    pub mode: Option<Mode>,
    pub name: Ident,
    pub ty: TypeRef,
    pub span: Span,
    pub id: AstId,
}

/// A relational predicate (background knowledge) or, with a `-> T` result, a function.
///
/// ```text
/// extern pred closest_obst(+S: State, -L: Landmark, -D: Meters, -A: Radians);
/// extern pred dist(L: Landmark) -> Meters;
/// pred near(+S: State, -L: Landmark) {
///     near(S, L) :- landmark(S, L), dist(L) <= 1.0 m.
/// }
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PredDecl {
    pub name: Ident,
    pub params: Vec<Param>,
    pub result: Option<TypeRef>,
    pub body: PredBody,
}

#[derive(Debug, Clone, PartialEq)]
pub enum PredBody {
    /// `extern pred ...;`: implemented by the runtime (the `nav` library) or the host.
    Extern,
    Clauses {
        clauses: Vec<Clause>,
        trailing_comments: Vec<Comment>,
    },
}

/// A Horn clause `head(Args) :- body.` or a fact `head(Args).` For a predicate with a result,
/// the head is `head(Args) = Value`.
#[derive(Debug, Clone, PartialEq)]
pub struct Clause {
    pub docs: Docs,
    pub comments: Vec<Comment>,
    pub head: Ident,
    pub args: Vec<Term>,
    pub result: Option<Term>,
    pub body: Vec<Literal>,
    pub span: Span,
    pub id: AstId,
}

/// `concept front_zone(S: State) -> Zone { obstacle :- ... . obstacle_free. }`: a function
/// from the parameters to a value, given by ordered rules; the first rule whose body holds
/// gives the value.
#[derive(Debug, Clone, PartialEq)]
pub struct ConceptDecl {
    pub name: Ident,
    pub params: Vec<Param>,
    pub result: TypeRef,
    pub rules: Vec<ValueRule>,
    pub trailing_comments: Vec<Comment>,
}

/// `value :- body.` or `value.`
#[derive(Debug, Clone, PartialEq)]
pub struct ValueRule {
    pub docs: Docs,
    pub comments: Vec<Comment>,
    pub value: Term,
    pub body: Vec<Literal>,
    pub span: Span,
    pub id: AstId,
}

/// `trp wander(S: State) -> Action { goal ... . go_fwd :- ... . }`
#[derive(Debug, Clone, PartialEq)]
pub struct TrpDecl {
    pub name: Ident,
    pub params: Vec<Param>,
    /// Always `Action` today; kept so the checker can say so when it is not.
    pub result: TypeRef,
    pub rules: Vec<TrpRule>,
    pub trailing_comments: Vec<Comment>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct TrpRule {
    pub docs: Docs,
    pub comments: Vec<Comment>,
    pub kind: TrpRuleKind,
    pub span: Span,
    pub id: AstId,
}

#[derive(Debug, Clone, PartialEq)]
pub enum TrpRuleKind {
    /// `goal in_goal(S).`: when the condition holds the TRP answers `nil`. Only valid first.
    Goal { condition: Vec<Literal> },
    /// `action :- condition.` or `action.` (always applies).
    Action {
        action: ActionRef,
        condition: Vec<Literal>,
    },
}

/// A primitive (`go_fwd`) or a TRP, with explicit arguments (`orient(S)`) or none (`orient`,
/// meaning: called with this TRP's own parameters).
#[derive(Debug, Clone, PartialEq)]
pub struct ActionRef {
    pub name: Ident,
    pub args: Option<Vec<Term>>,
    pub span: Span,
}

/// `learn wander { head ...; body ...; compare ...; set ...; }`: the learning bias (Aleph's
/// modeh/modeb, comparable types and settings) for the learners.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnDecl {
    pub target: Ident,
    pub entries: Vec<LearnEntry>,
    pub trailing_comments: Vec<Comment>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct LearnEntry {
    pub comments: Vec<Comment>,
    pub kind: LearnEntryKind,
    pub span: Span,
    pub id: AstId,
}

#[derive(Debug, Clone, PartialEq)]
pub enum LearnEntryKind {
    /// `head wander(+State) -> #Action;`
    Head(ModeDecl),
    /// `body closest_obst(+State, -Landmark, -Meters, -Radians);`
    Body(ModeDecl),
    /// `compare Meters, Radians;`: the learner may compare values of these types with constants.
    Compare(Vec<TypeRef>),
    /// `set noise = 0.05, minpos = 5;`
    Set(Vec<Setting>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct ModeDecl {
    pub name: Ident,
    pub args: Vec<ModeArg>,
    pub result: Option<ModeArg>,
}

/// `+State`, `-Meters`, `#Action`.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeArg {
    pub mode: Mode,
    pub ty: TypeRef,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    pub name: Ident,
    pub value: Term,
    pub span: Span,
}

/// `grammar goto { R1 -> orient(turn_left) wander(go_fwd). S -> R1 R1 in_goal(nil). }`: a
/// FOSeq grammar over the terms `trp(action)` of demonstrations (Sec. VI of the paper). The
/// start symbol is `S`; non-terminals are upper-case names, terminals name a TRP and an action
/// it outputs (`in_goal(nil)` marks the task's goal).
#[derive(Debug, Clone, PartialEq)]
pub struct GrammarDecl {
    /// The task the grammar describes (the hierarchical TRP learned from it, say `goto`).
    pub name: Ident,
    pub rules: Vec<GrammarRule>,
    pub trailing_comments: Vec<Comment>,
}

/// `R1 -> orient(turn_left) wander(go_fwd).`
#[derive(Debug, Clone, PartialEq)]
pub struct GrammarRule {
    pub docs: Docs,
    pub comments: Vec<Comment>,
    /// The non-terminal defined (`S`, `R1`).
    pub head: Ident,
    /// At least one symbol.
    pub body: Vec<GrammarSymbol>,
    pub span: Span,
    pub id: AstId,
}

/// One symbol of a grammar rule's body.
#[derive(Debug, Clone, PartialEq)]
pub enum GrammarSymbol {
    /// `R1`: a non-terminal, defined by a rule of the same grammar.
    NonTerminal(Ident),
    /// `orient(turn_left)`: the TRP `trp` giving `action`.
    Terminal {
        trp: Ident,
        action: Ident,
        span: Span,
        id: AstId,
    },
}

impl GrammarSymbol {
    pub fn span(&self) -> Span {
        match self {
            GrammarSymbol::NonTerminal(id) => id.span,
            GrammarSymbol::Terminal { span, .. } => *span,
        }
    }
}

/// One literal of a condition (a conjunction, comma-separated).
#[derive(Debug, Clone, PartialEq)]
pub enum Literal {
    /// `closest_obst(S, _, D, _)`, `in_goal(S)`: a relational call; outputs bind variables.
    Call {
        name: Ident,
        args: Vec<Term>,
        span: Span,
        id: AstId,
    },
    /// `D <= 0.49 m`, `front_zone(S) = obstacle`.
    Compare {
        lhs: Term,
        op: CmpOp,
        rhs: Term,
        span: Span,
        id: AstId,
    },
    /// `not p(X)` or `not (p(X), X > 1 m)`: negation as failure.
    Not {
        body: Vec<Literal>,
        span: Span,
        id: AstId,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CmpOp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

impl CmpOp {
    pub fn symbol(self) -> &'static str {
        match self {
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
            CmpOp::Eq => "=",
            CmpOp::Ne => "!=",
        }
    }
}

/// A unit on a number literal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Unit {
    /// Metres.
    M,
    /// Radians.
    Rad,
    /// Degrees (converted to radians by the compiler).
    Deg,
}

impl Unit {
    pub fn symbol(self) -> &'static str {
        match self {
            Unit::M => "m",
            Unit::Rad => "rad",
            Unit::Deg => "deg",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Term {
    /// `S`, `Dist`: a variable (upper-case or `_`-prefixed name).
    Var(Ident),
    /// `_`: an anonymous variable, each occurrence distinct.
    Wildcard { span: Span, id: AstId },
    /// `0.49 m`, `-1.51 rad`, `5`. `value` is the number as written (degrees stay degrees).
    Number {
        value: f64,
        unit: Option<Unit>,
        span: Span,
        id: AstId,
    },
    /// `obstacle`, `go_fwd`, `true`: a lower-case constant (enum value, action, boolean).
    Symbol(Ident),
    /// `front_zone(S)`, `dist(L)`: the value of a function (concept, TRP, or predicate with a
    /// result).
    Call {
        name: Ident,
        args: Vec<Term>,
        span: Span,
        id: AstId,
    },
}

impl Term {
    pub fn span(&self) -> Span {
        match self {
            Term::Var(id) | Term::Symbol(id) => id.span,
            Term::Wildcard { span, .. } | Term::Number { span, .. } | Term::Call { span, .. } => {
                *span
            }
        }
    }

    /// The term's id (a variable's or constant's is its name's).
    pub fn id(&self) -> AstId {
        match self {
            Term::Var(name) | Term::Symbol(name) => name.id,
            Term::Wildcard { id, .. } | Term::Number { id, .. } | Term::Call { id, .. } => *id,
        }
    }
}

impl Literal {
    pub fn span(&self) -> Span {
        match self {
            Literal::Call { span, .. }
            | Literal::Compare { span, .. }
            | Literal::Not { span, .. } => *span,
        }
    }

    pub fn id(&self) -> AstId {
        match self {
            Literal::Call { id, .. } | Literal::Compare { id, .. } | Literal::Not { id, .. } => *id,
        }
    }
}
