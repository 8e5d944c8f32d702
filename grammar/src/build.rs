//! Building syntax trees in code: for learners, fixes and tests that make programs as data
//! rather than as text.
//!
//! Every constructor checks the names it is given against the lexer (a predicate name must
//! lex as one lower-case name that is not a keyword, a variable as one upper-case or
//! `_`-prefixed name, ...) and returns a [`BuildError`] naming the offending text, never
//! panics; numbers must be finite. Spans are left at `Span::default()`, docs and comments
//! empty (add them with [`Item::with_docs`], [`Item::with_comment`] and the like), so a built
//! tree is exactly one the parser could have built from the printout of it, up to spans.
//! [`Vars`] hands out fresh, readable variable names (`S`, `D`, `A`, `D1`, ...).
//!
//! ```
//! use trp_grammar::ast::{CmpOp, Unit};
//! use trp_grammar::build::{self, Vars};
//!
//! # fn main() -> Result<(), trp_grammar::build::BuildError> {
//! let s = build::param(None, "S", "State")?;
//! let mut vars = Vars::from_params(std::slice::from_ref(&s));
//! let d = vars.fresh_for_type("Meters");
//! let rule = build::action(
//!     "turn_left",
//!     vec![
//!         build::call("closest_obst", vec![build::var("S")?, build::wildcard(), d.clone(), build::wildcard()])?,
//!         build::compare(d, CmpOp::Le, build::quantity(0.49, Some(Unit::M))?),
//!     ],
//! )?;
//! let module = build::module(vec![build::trp("wander", vec![s], vec![rule, build::action("go_fwd", vec![])?])?]);
//! assert_eq!(
//!     trp_grammar::print(&module),
//!     "trp wander(S: State) -> Action {\n    turn_left :- closest_obst(S, _, D, _), D <= 0.49 m.\n    go_fwd.\n}\n"
//! );
//! assert!(build::call("Closest", vec![]).is_err());
//! # Ok(())
//! # }
//! ```

use std::collections::HashSet;
use std::fmt;

use logos::Logos;

use crate::ast::*;
use crate::lexer::Token;

/// Why a node could not be built: `what` the text was meant to be, the text, and why it is
/// not one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BuildError {
    pub what: &'static str,
    pub text: String,
    pub reason: String,
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "`{}` is not a valid {}: {}",
            self.text, self.what, self.reason
        )
    }
}

impl std::error::Error for BuildError {}

pub type BuildResult<T> = Result<T, BuildError>;

fn error(what: &'static str, text: &str, reason: impl Into<String>) -> BuildError {
    BuildError {
        what,
        text: text.to_string(),
        reason: reason.into(),
    }
}

fn ident(name: &str) -> Ident {
    Ident::new(name, Span::default())
}

/// The kinds of name the language distinguishes by spelling.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Spelling {
    /// `[a-z][A-Za-z0-9_]*`, not a keyword.
    Lower,
    /// `[A-Z][A-Za-z0-9_]*`.
    Upper,
    /// Upper or `_`-prefixed (`_D`), not the bare `_`.
    Variable,
}

/// `name` if it lexes as exactly one token of the `spelling`; otherwise why not.
fn checked(what: &'static str, name: &str, spelling: Spelling) -> BuildResult<Ident> {
    let mut tokens = Token::lexer(name);
    let first = tokens.next();
    let whole = tokens.span().start == 0 && tokens.span().end == name.len();
    let rest = tokens.next();
    let expected = match spelling {
        Spelling::Lower => {
            "it must start with a lower-case letter (a-z) followed by letters, digits or `_`"
        }
        Spelling::Upper => {
            "it must start with an upper-case letter (A-Z) followed by letters, digits or `_`"
        }
        Spelling::Variable => {
            "it must start with an upper-case letter or `_` followed by letters, digits or `_`"
        }
    };
    let token = match (first, rest) {
        (Some(Ok(token)), None) if whole => token,
        _ if name.is_empty() => return Err(error(what, name, "it is empty")),
        _ => return Err(error(what, name, expected)),
    };
    let ok = match (spelling, token) {
        (Spelling::Lower, Token::Lower(_)) => true,
        (Spelling::Upper | Spelling::Variable, Token::Upper(_)) => true,
        (Spelling::Variable, Token::UnderscoreVar(_)) => true,
        (Spelling::Variable, Token::Wildcard) => {
            return Err(error(
                what,
                name,
                "`_` alone is the anonymous variable: use `build::wildcard()`",
            ));
        }
        _ => false,
    };
    if ok {
        Ok(ident(name))
    } else if spelling == Spelling::Lower && name.bytes().all(|b| b.is_ascii_lowercase()) {
        Err(error(what, name, "it is a keyword"))
    } else {
        Err(error(what, name, expected))
    }
}

fn lower(what: &'static str, name: &str) -> BuildResult<Ident> {
    checked(what, name, Spelling::Lower)
}

fn type_ref(name: &str) -> BuildResult<TypeRef> {
    Ok(TypeRef {
        name: checked("type name", name, Spelling::Upper)?,
    })
}

/// Comment or doc text: one line, no characters the lexer refuses. Trailing whitespace is
/// dropped (the lexer drops it too, so the tree reads back the same).
fn line_text(what: &'static str, text: &str) -> BuildResult<String> {
    if let Some(c) = text
        .chars()
        .find(|&c| c == '\n' || c == '\r' || crate::lexer::is_forbidden(c))
    {
        return Err(error(
            what,
            text,
            format!("it contains {c:?}; one line of text without control characters, please"),
        ));
    }
    Ok(text.trim_end().to_string())
}

// ---------------------------------------------------------------------------------------
// Terms

/// A variable: `S`, `Dist`, `_D`.
pub fn var(name: &str) -> BuildResult<Term> {
    Ok(Term::Var(checked(
        "variable name",
        name,
        Spelling::Variable,
    )?))
}

/// The anonymous variable `_`.
pub fn wildcard() -> Term {
    Term::Wildcard {
        span: Span::default(),
        id: AstId::DUMMY,
    }
}

/// A number, with or without a unit: `0.49 m`, `-90 deg`, `5`. It must be finite.
pub fn quantity(value: f64, unit: Option<Unit>) -> BuildResult<Term> {
    if !value.is_finite() {
        return Err(error("number", &value.to_string(), "it must be finite"));
    }
    Ok(Term::Number {
        value,
        unit,
        span: Span::default(),
        id: AstId::DUMMY,
    })
}

/// A number without a unit.
pub fn number(value: f64) -> BuildResult<Term> {
    quantity(value, None)
}

/// A constant: an enum value, an action or a boolean (`obstacle`, `go_fwd`, `true`).
pub fn symbol(name: &str) -> BuildResult<Term> {
    Ok(Term::Symbol(lower("constant", name)?))
}

/// The value of a function: `front_zone(S)`, `dist(L)`.
pub fn apply(name: &str, args: Vec<Term>) -> BuildResult<Term> {
    Ok(Term::Call {
        name: lower("function name", name)?,
        args,
        span: Span::default(),
        id: AstId::DUMMY,
    })
}

// ---------------------------------------------------------------------------------------
// Literals

/// A relational call: `closest_obst(S, _, D, _)`.
pub fn call(name: &str, args: Vec<Term>) -> BuildResult<Literal> {
    Ok(Literal::Call {
        name: lower("predicate name", name)?,
        args,
        span: Span::default(),
        id: AstId::DUMMY,
    })
}

/// A comparison: `D <= 0.49 m`.
pub fn compare(lhs: Term, op: CmpOp, rhs: Term) -> Literal {
    Literal::Compare {
        lhs,
        op,
        rhs,
        span: Span::default(),
        id: AstId::DUMMY,
    }
}

/// Negation as failure of a non-empty conjunction: `not p(X)`, `not (p(X), X > 1 m)`.
pub fn not(body: Vec<Literal>) -> BuildResult<Literal> {
    if body.is_empty() {
        return Err(error("negation", "not ()", "it needs at least one literal"));
    }
    Ok(Literal::Not {
        body,
        span: Span::default(),
        id: AstId::DUMMY,
    })
}

// ---------------------------------------------------------------------------------------
// Rules

/// A clause of a predicate: `head(args) :- body.` (a fact when `body` is empty).
pub fn clause(head: &str, args: Vec<Term>, body: Vec<Literal>) -> BuildResult<Clause> {
    Ok(Clause {
        docs: Vec::new(),
        comments: Vec::new(),
        head: lower("predicate name", head)?,
        args,
        result: None,
        body,
        span: Span::default(),
        id: AstId::DUMMY,
    })
}

/// A clause of a predicate with a result: `head(args) = result :- body.`
pub fn clause_with_result(
    head: &str,
    args: Vec<Term>,
    result: Term,
    body: Vec<Literal>,
) -> BuildResult<Clause> {
    let mut c = clause(head, args, body)?;
    c.result = Some(result);
    Ok(c)
}

/// A rule of a concept: `value :- body.`
pub fn value_rule(value: Term, body: Vec<Literal>) -> ValueRule {
    ValueRule {
        docs: Vec::new(),
        comments: Vec::new(),
        value,
        body,
        span: Span::default(),
        id: AstId::DUMMY,
    }
}

fn trp_rule(kind: TrpRuleKind) -> TrpRule {
    TrpRule {
        docs: Vec::new(),
        comments: Vec::new(),
        kind,
        span: Span::default(),
        id: AstId::DUMMY,
    }
}

/// The goal rule of a TRP: `goal condition.`
pub fn goal(condition: Vec<Literal>) -> TrpRule {
    trp_rule(TrpRuleKind::Goal { condition })
}

/// `action :- condition.`: a primitive action, or a TRP called with this TRP's parameters.
pub fn action(name: &str, condition: Vec<Literal>) -> BuildResult<TrpRule> {
    Ok(trp_rule(TrpRuleKind::Action {
        action: ActionRef {
            name: lower("action name", name)?,
            args: None,
            span: Span::default(),
        },
        condition,
    }))
}

/// `trp_name(args) :- condition.`: a TRP called with explicit arguments.
pub fn action_with_args(
    name: &str,
    args: Vec<Term>,
    condition: Vec<Literal>,
) -> BuildResult<TrpRule> {
    let mut rule = action(name, condition)?;
    if let TrpRuleKind::Action { action, .. } = &mut rule.kind {
        action.args = Some(args);
    }
    Ok(rule)
}

// ---------------------------------------------------------------------------------------
// Items

/// A parameter `+S: State`; `mode` `None` is written without a sign (an input).
pub fn param(mode: Option<Mode>, name: &str, ty: &str) -> BuildResult<Param> {
    Ok(Param {
        mode,
        name: checked("parameter name", name, Spelling::Upper)?,
        ty: type_ref(ty)?,
        span: Span::default(),
        id: AstId::DUMMY,
    })
}

fn item(kind: ItemKind) -> Item {
    Item {
        docs: Vec::new(),
        comments: Vec::new(),
        kind,
        span: Span::default(),
        id: AstId::DUMMY,
    }
}

fn use_path(path: &[&str]) -> BuildResult<Vec<Ident>> {
    if path.is_empty() {
        return Err(error("module path", "", "it needs at least one segment"));
    }
    path.iter().map(|s| lower("module name", s)).collect()
}

/// `use nav::{State, closest_obst};` (`use nav::wander;` for one name).
pub fn use_names(path: &[&str], names: &[&str]) -> BuildResult<Item> {
    let path = use_path(path)?;
    if names.is_empty() {
        return Err(error(
            "import list",
            "{}",
            "it needs at least one name (or use `use_glob`)",
        ));
    }
    let names = names
        .iter()
        .map(|n| {
            lower("imported name", n)
                .or_else(|_| checked("imported name", n, Spelling::Upper))
                .map_err(|_| {
                    error(
                        "imported name",
                        n,
                        "it must be a lower-case name that is not a keyword (a predicate, \
                         concept or TRP) or an upper-case one (a type)",
                    )
                })
        })
        .collect::<BuildResult<Vec<_>>>()?;
    Ok(item(ItemKind::Use(UseDecl {
        path,
        names: UseNames::Names(names),
    })))
}

/// `use nav::*;`
pub fn use_glob(path: &[&str]) -> BuildResult<Item> {
    Ok(item(ItemKind::Use(UseDecl {
        path: use_path(path)?,
        names: UseNames::Glob(Span::default()),
    })))
}

/// `enum Zone { obstacle, obstacle_free }`
pub fn enumeration(name: &str, variants: &[&str]) -> BuildResult<Item> {
    let name = checked("enum name", name, Spelling::Upper)?;
    let variants = variants
        .iter()
        .map(|v| {
            Ok(Variant {
                docs: Vec::new(),
                comments: Vec::new(),
                name: lower("enum value", v)?,
                span: Span::default(),
            })
        })
        .collect::<BuildResult<Vec<_>>>()?;
    Ok(item(ItemKind::Enum(EnumDecl {
        name,
        variants,
        trailing_comments: Vec::new(),
    })))
}

fn pred_decl(
    name: &str,
    params: Vec<Param>,
    result: Option<&str>,
    body: PredBody,
) -> BuildResult<Item> {
    Ok(item(ItemKind::Pred(PredDecl {
        name: lower("predicate name", name)?,
        params,
        result: result.map(type_ref).transpose()?,
        body,
    })))
}

/// `extern pred name(params) -> result;`
pub fn extern_pred(name: &str, params: Vec<Param>, result: Option<&str>) -> BuildResult<Item> {
    pred_decl(name, params, result, PredBody::Extern)
}

/// `pred name(params) -> result { clauses }`
pub fn pred(
    name: &str,
    params: Vec<Param>,
    result: Option<&str>,
    clauses: Vec<Clause>,
) -> BuildResult<Item> {
    pred_decl(
        name,
        params,
        result,
        PredBody::Clauses {
            clauses,
            trailing_comments: Vec::new(),
        },
    )
}

/// `concept name(params) -> result { rules }`
pub fn concept(
    name: &str,
    params: Vec<Param>,
    result: &str,
    rules: Vec<ValueRule>,
) -> BuildResult<Item> {
    Ok(item(ItemKind::Concept(ConceptDecl {
        name: lower("concept name", name)?,
        params,
        result: type_ref(result)?,
        rules,
        trailing_comments: Vec::new(),
    })))
}

/// `trp name(params) -> Action { rules }`
pub fn trp(name: &str, params: Vec<Param>, rules: Vec<TrpRule>) -> BuildResult<Item> {
    Ok(item(ItemKind::Trp(TrpDecl {
        name: lower("TRP name", name)?,
        params,
        result: type_ref("Action")?,
        rules,
        trailing_comments: Vec::new(),
    })))
}

/// `learn target { entries }`; make the entries with [`head_mode`], [`body_mode`],
/// [`compare_types`] and [`settings`].
pub fn learn(target: &str, entries: Vec<LearnEntryKind>) -> BuildResult<Item> {
    Ok(item(ItemKind::Learn(LearnDecl {
        target: lower("learning target", target)?,
        entries: entries
            .into_iter()
            .map(|kind| LearnEntry {
                comments: Vec::new(),
                kind,
                span: Span::default(),
                id: AstId::DUMMY,
            })
            .collect(),
        trailing_comments: Vec::new(),
    })))
}

/// `grammar name { rules }`; make the rules with [`grammar_rule`].
pub fn grammar(name: &str, rules: Vec<GrammarRule>) -> BuildResult<Item> {
    Ok(item(ItemKind::Grammar(GrammarDecl {
        name: lower("grammar name", name)?,
        rules,
        trailing_comments: Vec::new(),
    })))
}

/// `head -> body.`: a rule of a `grammar` block (the body not empty).
pub fn grammar_rule(head: &str, body: Vec<GrammarSymbol>) -> BuildResult<GrammarRule> {
    let head = checked("non-terminal", head, Spelling::Upper)?;
    if body.is_empty() {
        return Err(error(
            "grammar rule",
            &format!("{} -> .", head.name),
            "it needs at least one symbol",
        ));
    }
    Ok(GrammarRule {
        docs: Vec::new(),
        comments: Vec::new(),
        head,
        body,
        span: Span::default(),
        id: AstId::DUMMY,
    })
}

/// `R1`: a non-terminal of a grammar.
pub fn non_terminal(name: &str) -> BuildResult<GrammarSymbol> {
    Ok(GrammarSymbol::NonTerminal(checked(
        "non-terminal",
        name,
        Spelling::Upper,
    )?))
}

/// `orient(turn_left)`: the TRP `trp` giving `action`.
pub fn terminal(trp: &str, action: &str) -> BuildResult<GrammarSymbol> {
    Ok(GrammarSymbol::Terminal {
        trp: lower("TRP name", trp)?,
        action: lower("action name", action)?,
        span: Span::default(),
        id: AstId::DUMMY,
    })
}

fn mode_decl(
    name: &str,
    args: &[(Mode, &str)],
    result: Option<(Mode, &str)>,
) -> BuildResult<ModeDecl> {
    let arg = |&(mode, ty): &(Mode, &str)| {
        Ok(ModeArg {
            mode,
            ty: type_ref(ty)?,
            span: Span::default(),
        })
    };
    Ok(ModeDecl {
        name: lower("predicate name", name)?,
        args: args.iter().map(arg).collect::<BuildResult<_>>()?,
        result: result.as_ref().map(arg).transpose()?,
    })
}

/// `head wander(+State) -> #Action;`
pub fn head_mode(
    name: &str,
    args: &[(Mode, &str)],
    result: Option<(Mode, &str)>,
) -> BuildResult<LearnEntryKind> {
    Ok(LearnEntryKind::Head(mode_decl(name, args, result)?))
}

/// `body closest_obst(+State, -Landmark, -Meters, -Radians);`
pub fn body_mode(
    name: &str,
    args: &[(Mode, &str)],
    result: Option<(Mode, &str)>,
) -> BuildResult<LearnEntryKind> {
    Ok(LearnEntryKind::Body(mode_decl(name, args, result)?))
}

/// `compare Meters, Radians;`
pub fn compare_types(types: &[&str]) -> BuildResult<LearnEntryKind> {
    if types.is_empty() {
        return Err(error(
            "compare entry",
            "compare;",
            "it needs at least one type",
        ));
    }
    Ok(LearnEntryKind::Compare(
        types
            .iter()
            .map(|t| type_ref(t))
            .collect::<BuildResult<_>>()?,
    ))
}

/// `set noise = 0.05, minpos = 5;`
pub fn settings(settings: Vec<(&str, Term)>) -> BuildResult<LearnEntryKind> {
    if settings.is_empty() {
        return Err(error("set entry", "set;", "it needs at least one setting"));
    }
    Ok(LearnEntryKind::Set(
        settings
            .into_iter()
            .map(|(name, value)| {
                Ok(Setting {
                    name: lower("setting name", name)?,
                    value,
                    span: Span::default(),
                })
            })
            .collect::<BuildResult<_>>()?,
    ))
}

/// A module of these items, without module docs, its nodes numbered
/// ([`Module::number_nodes`]: the ids the parse of its printout gets too).
pub fn module(items: Vec<Item>) -> Module {
    let mut m = Module {
        docs: Vec::new(),
        items,
        trailing_comments: Vec::new(),
        errors: Vec::new(),
        span: Span::default(),
    };
    m.number_nodes();
    m
}

// ---------------------------------------------------------------------------------------
// Docs and comments

fn comment(text: &str) -> BuildResult<Comment> {
    Ok(Comment {
        text: line_text("comment", text)?,
        span: Span::default(),
    })
}

macro_rules! annotations {
    ($($node:ty),*) => {$(
        impl $node {
            /// Appends `///` doc lines (each one line of text).
            pub fn with_docs(mut self, lines: &[&str]) -> BuildResult<Self> {
                for l in lines {
                    self.docs.push(line_text("doc line", l)?);
                }
                Ok(self)
            }

            /// Appends a `//` comment, printed on its own line before the node.
            pub fn with_comment(mut self, text: &str) -> BuildResult<Self> {
                self.comments.push(comment(text)?);
                Ok(self)
            }
        }
    )*};
}

annotations!(Item, Clause, ValueRule, TrpRule, Variant);

impl Module {
    /// Appends `//!` module doc lines.
    pub fn with_docs(mut self, lines: &[&str]) -> BuildResult<Self> {
        for l in lines {
            self.docs.push(line_text("doc line", l)?);
        }
        Ok(self)
    }

    /// Appends a `//` comment after the last item.
    pub fn with_trailing_comment(mut self, text: &str) -> BuildResult<Self> {
        self.trailing_comments.push(comment(text)?);
        Ok(self)
    }
}

// ---------------------------------------------------------------------------------------
// Fresh variables

/// Hands out variable names not used yet in one rule or clause: a stem (`D`), then the stem
/// numbered (`D1`, `D2`, ...), skipping every name reserved or handed out before.
#[derive(Debug, Clone, Default)]
pub struct Vars {
    used: HashSet<String>,
}

impl Vars {
    pub fn new() -> Self {
        Vars::default()
    }

    /// A generator for the rules of a TRP or concept, whose parameters are in scope.
    pub fn from_params(params: &[Param]) -> Self {
        let mut vars = Vars::new();
        for p in params {
            vars.reserve(&p.name.name);
        }
        vars
    }

    /// Marks `name` as taken (a variable already in the rule).
    pub fn reserve(&mut self, name: &str) {
        self.used.insert(name.to_string());
    }

    /// A fresh variable named after `stem`. The stem is made a valid variable name: its
    /// letters, digits and `_` kept, the first letter upper-cased, `X` when nothing is left.
    pub fn fresh(&mut self, stem: &str) -> Term {
        let mut base: String = stem
            .chars()
            .filter(|c| c.is_ascii_alphanumeric() || *c == '_')
            .skip_while(|c| c.is_ascii_digit() || *c == '_')
            .collect();
        if let Some(first) = base.get(..1) {
            base = first.to_ascii_uppercase() + &base[1..];
        } else {
            base = "X".to_string();
        }
        let name = if self.used.contains(&base) {
            (1u64..)
                .map(|i| format!("{base}{i}"))
                .find(|n| !self.used.contains(n))
                .unwrap_or_default()
        } else {
            base
        };
        self.used.insert(name.clone());
        Term::Var(ident(&name))
    }

    /// A fresh variable for a value of type `ty`, named as the paper names them: `S` for a
    /// `State`, `L` a `Landmark`, `D` a distance (`Meters`), `A` an angle (`Radians`), `Z` a
    /// `Zone`; otherwise the type's initial.
    pub fn fresh_for_type(&mut self, ty: &str) -> Term {
        let stem = match ty {
            "Meters" => "D",
            "Radians" => "A",
            other => other.get(..1).unwrap_or("X"),
        };
        self.fresh(stem)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn name(t: &Term) -> &str {
        match t {
            Term::Var(id) => &id.name,
            _ => "",
        }
    }

    #[test]
    fn names_are_checked_by_the_lexer() {
        assert!(call("closest_obst", vec![]).is_ok());
        let e = call("Closest", vec![]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "`Closest` is not a valid predicate name: it must start with a lower-case letter (a-z) followed by letters, digits or `_`"
        );
        assert_eq!(call("not", vec![]).unwrap_err().reason, "it is a keyword");
        assert_eq!(call("", vec![]).unwrap_err().reason, "it is empty");
        assert!(call("a b", vec![]).is_err());
        assert!(call("a(", vec![]).is_err());
        assert!(call("é", vec![]).is_err());
        assert!(var("S").is_ok() && var("_D").is_ok() && var("Dist_2").is_ok());
        assert!(var("_").unwrap_err().reason.contains("wildcard"));
        assert!(var("s").is_err());
        assert!(param(None, "_S", "State").is_err());
        assert!(param(None, "S", "state").is_err());
        assert!(enumeration("Zone", &["obstacle", "Free"]).is_err());
        assert!(use_names(&[], &["x"]).is_err());
        assert!(use_names(&["nav"], &["State", "closest_obst"]).is_ok());
        assert!(use_names(&["nav"], &["not"])
            .unwrap_err()
            .reason
            .contains("keyword"));
        assert!(use_names(&["Nav"], &["x"]).is_err());
        assert!(not(vec![]).is_err());
        assert!(number(f64::NAN).is_err() && quantity(f64::INFINITY, Some(Unit::M)).is_err());
        assert!(symbol("go_fwd").is_ok());
        let item = trp("w", vec![], vec![]).and_then(|i| i.with_comment("two\nlines"));
        assert!(item.is_err());
    }

    #[test]
    fn fresh_names_are_readable_and_distinct() {
        let s = param(None, "S", "State").unwrap();
        let mut vars = Vars::from_params(&[s]);
        assert_eq!(name(&vars.fresh_for_type("State")), "S1");
        assert_eq!(name(&vars.fresh_for_type("Meters")), "D");
        assert_eq!(name(&vars.fresh_for_type("Radians")), "A");
        assert_eq!(name(&vars.fresh_for_type("Meters")), "D1");
        vars.reserve("D2");
        assert_eq!(name(&vars.fresh("D")), "D3");
        assert_eq!(name(&vars.fresh("landmark")), "Landmark");
        assert_eq!(name(&vars.fresh("")), "X");
        assert_eq!(name(&vars.fresh("_9")), "X1");
        assert!(var(name(&vars.fresh("a-b c"))).is_ok());
    }

    #[test]
    fn built_trees_print_as_expected() {
        let m = module(vec![
            use_names(&["nav"], &["State"]).unwrap(),
            use_glob(&["lib", "zones"]).unwrap(),
            enumeration("Zone", &["obstacle", "obstacle_free"]).unwrap(),
            extern_pred(
                "dist",
                vec![param(None, "L", "Landmark").unwrap()],
                Some("Meters"),
            )
            .unwrap(),
            learn(
                "w",
                vec![
                    head_mode("w", &[(Mode::In, "State")], Some((Mode::Const, "Action"))).unwrap(),
                    compare_types(&["Meters"]).unwrap(),
                    settings(vec![("noise", number(0.05).unwrap())]).unwrap(),
                ],
            )
            .unwrap()
            .with_docs(&["Bias.  "])
            .unwrap(),
        ]);
        assert_eq!(
            crate::print(&m),
            "use nav::State;\nuse lib::zones::*;\n\nenum Zone { obstacle, obstacle_free }\n\n\
             extern pred dist(L: Landmark) -> Meters;\n\n/// Bias.\nlearn w {\n    \
             head w(+State) -> #Action;\n    compare Meters;\n    set noise = 0.05;\n}\n"
        );
    }
}
