//! The one canonical layout of `.trp` text: [`print`] and [`format`] for modules, and
//! `print_item`, `print_clause`, `print_trp_rule`, `print_literal`, `print_term`,
//! [`print_quantity`], ... (or the [`Print`] trait) for any one node, laid out exactly as
//! inside a printed module, so that every tool writing `.trp` text writes it one way.
//!
//! Layout: 4-space indent; one blank line between items, except that consecutive `use` lines
//! stay together; one rule per line, `head :- lit, lit.`, and when that is longer than
//! [`MAX_WIDTH`] columns, `head :-` then each literal on its own line indented 8; comments on
//! their own line before the node they were attached to; numbers shortest-round-trip (`0.49`,
//! `5`, `-1.51`, never `-0`, `1e-7` for very small or large magnitudes). Printing is
//! idempotent and `parse(print(m))` gives back `m` (spans aside).
//!
//! `print` trusts the tree to be one the parser could have built: names that lex as the right
//! kind of name and are not keywords, comment text without newlines, a non-empty `use` path,
//! `not` with a non-empty body. Learners that build trees by hand must keep to that (the
//! round-trip property test generates exactly such trees).

use std::fmt::Write as _;

use crate::ast::*;
use crate::error::SyntaxError;

/// Lines longer than this are broken (rules: one literal per line; enums: one variant per line).
pub const MAX_WIDTH: usize = 100;

const INDENT: &str = "    ";
const BODY_INDENT: &str = "        ";

/// Prints `module` in canonical layout.
pub fn print(module: &Module) -> String {
    let mut out = String::new();
    for doc in &module.docs {
        doc_line(&mut out, "", "//!", doc);
    }
    let mut previous: Option<&Item> = None;
    for item in &module.items {
        let grouped_use = matches!(
            (previous.map(|p| &p.kind), &item.kind),
            (Some(ItemKind::Use(_)), ItemKind::Use(_))
        );
        if (previous.is_some() && !grouped_use) || (previous.is_none() && !module.docs.is_empty()) {
            out.push('\n');
        }
        write_item(&mut out, item);
        previous = Some(item);
    }
    if !module.trailing_comments.is_empty() && (!module.items.is_empty() || !module.docs.is_empty())
    {
        out.push('\n');
    }
    comment_lines(&mut out, "", &module.trailing_comments);
    out
}

/// Prints one item (with its docs and comments) as it appears in a canonical module, ending
/// in a newline: `enum Zone { obstacle, obstacle_free }\n`.
pub fn print_item(item: &Item) -> String {
    let mut out = String::new();
    write_item(&mut out, item);
    out
}

/// One clause of a predicate, as laid out inside its block (without indent, docs or
/// comments): `near(S, L) :- landmark(S, L), dist(L) <= 1 m.` A rule too wide for
/// [`MAX_WIDTH`] is broken one literal per line, the continuation lines indented 8.
pub fn print_clause(c: &Clause) -> String {
    clause(c)
}

/// One rule of a concept: `obstacle :- closest_obst(S, _, D, _), D <= 0.49 m.`
pub fn print_value_rule(r: &ValueRule) -> String {
    rule(&term(&r.value), &r.body)
}

/// One rule of a TRP: `goal in_goal(S).`, `go_fwd :- front_zone(S) = obstacle_free.`
pub fn print_trp_rule(r: &TrpRule) -> String {
    trp_rule(r)
}

/// One rule of a `grammar` block: `R1 -> orient(turn_left) wander(go_fwd).` A rule too wide
/// for [`MAX_WIDTH`] is `R1 ->` then its symbols filled onto lines indented 8.
pub fn print_grammar_rule(r: &GrammarRule) -> String {
    grammar_rule(r)
}

/// One entry of a `learn` block: `head wander(+State) -> #Action;`
pub fn print_learn_entry(e: &LearnEntry) -> String {
    learn_entry(&e.kind)
}

/// A mode declaration of a `learn` block: `closest_obst(+State, -Landmark, -Meters, -Radians)`.
pub fn print_mode_decl(m: &ModeDecl) -> String {
    mode_decl(m)
}

/// A parameter list without the parentheses: `+S: State, -D: Meters`.
pub fn print_params(ps: &[Param]) -> String {
    params(ps)
}

/// One parameter: `+S: State`.
pub fn print_param(p: &Param) -> String {
    params(std::slice::from_ref(p))
}

/// A literal: `closest_obst(S, _, D, _)`, `D <= 0.49 m`, `not (p(X), X > 1 m)`.
pub fn print_literal(lit: &Literal) -> String {
    literal(lit)
}

/// A conjunction on one line, comma-separated: `landmark(S, L), dist(L) <= 1 m`.
pub fn print_literals(lits: &[Literal]) -> String {
    literals(lits)
}

/// A term: `S`, `_`, `0.49 m`, `obstacle`, `front_zone(S)`.
pub fn print_term(t: &Term) -> String {
    term(t)
}

/// A number with its unit as a literal reads: `0.49 m`, `-90 deg`, `5`.
pub fn print_quantity(value: f64, unit: Option<Unit>) -> String {
    match unit {
        Some(u) => format!("{} {}", number(value), u.symbol()),
        None => number(value),
    }
}

/// A mode sign: `+`, `-` or `#`.
pub fn print_mode(m: Mode) -> &'static str {
    mode(m)
}

/// Any node the printer can lay out, for code generic over node kinds. Each impl is the
/// matching `print_*` function.
pub trait Print {
    fn print(&self) -> String;
}

impl Print for Module {
    fn print(&self) -> String {
        print(self)
    }
}

impl Print for Item {
    fn print(&self) -> String {
        print_item(self)
    }
}

impl Print for Clause {
    fn print(&self) -> String {
        print_clause(self)
    }
}

impl Print for ValueRule {
    fn print(&self) -> String {
        print_value_rule(self)
    }
}

impl Print for TrpRule {
    fn print(&self) -> String {
        print_trp_rule(self)
    }
}

impl Print for GrammarRule {
    fn print(&self) -> String {
        print_grammar_rule(self)
    }
}

impl Print for LearnEntry {
    fn print(&self) -> String {
        print_learn_entry(self)
    }
}

impl Print for ModeDecl {
    fn print(&self) -> String {
        print_mode_decl(self)
    }
}

impl Print for Param {
    fn print(&self) -> String {
        print_param(self)
    }
}

impl Print for Literal {
    fn print(&self) -> String {
        print_literal(self)
    }
}

impl Print for Term {
    fn print(&self) -> String {
        print_term(self)
    }
}

/// Parses and prints `source` canonically; refuses (returning the errors) when it has syntax
/// errors, so that formatting never loses text.
pub fn format(source: &str) -> Result<String, Vec<SyntaxError>> {
    let parsed = crate::parse(source);
    if parsed.errors.is_empty() {
        Ok(print(&parsed.module))
    } else {
        Err(parsed.errors)
    }
}

fn doc_line(out: &mut String, indent: &str, marker: &str, text: &str) {
    out.push_str(indent);
    out.push_str(marker);
    if !text.is_empty() {
        out.push(' ');
        out.push_str(text);
    }
    out.push('\n');
}

fn comment_lines(out: &mut String, indent: &str, comments: &[Comment]) {
    for c in comments {
        doc_line(out, indent, "//", &c.text);
    }
}

/// Comments first, then docs, so that the docs stay right above what they document.
fn leading(out: &mut String, indent: &str, docs: &[String], comments: &[Comment]) {
    comment_lines(out, indent, comments);
    for d in docs {
        doc_line(out, indent, "///", d);
    }
}

fn write_item(out: &mut String, item: &Item) {
    leading(out, "", &item.docs, &item.comments);
    match &item.kind {
        ItemKind::Use(u) => {
            out.push_str("use ");
            out.push_str(&path(&u.path));
            out.push_str("::");
            match &u.names {
                UseNames::Glob(_) => out.push('*'),
                UseNames::Names(names) => match names.as_slice() {
                    [one] => out.push_str(&one.name),
                    many => {
                        out.push('{');
                        out.push_str(&join(many.iter().map(|n| n.name.clone())));
                        out.push('}');
                    }
                },
            }
            out.push_str(";\n");
        }
        ItemKind::Enum(e) => write_enum(out, e),
        ItemKind::Pred(p) => {
            let mut header = String::new();
            if matches!(p.body, PredBody::Extern) {
                header.push_str("extern ");
            }
            let _ = write!(header, "pred {}({})", p.name.name, params(&p.params));
            if let Some(r) = &p.result {
                let _ = write!(header, " -> {}", r.name.name);
            }
            match &p.body {
                PredBody::Extern => {
                    out.push_str(&header);
                    out.push_str(";\n");
                }
                PredBody::Clauses {
                    clauses,
                    trailing_comments,
                } => {
                    let lines: Vec<(String, &[String], &[Comment])> = clauses
                        .iter()
                        .map(|c| (clause(c), c.docs.as_slice(), c.comments.as_slice()))
                        .collect();
                    block(out, &header, &lines, trailing_comments);
                }
            }
        }
        ItemKind::Concept(c) => {
            let header = format!(
                "concept {}({}) -> {}",
                c.name.name,
                params(&c.params),
                c.result.name.name
            );
            let lines: Vec<(String, &[String], &[Comment])> = c
                .rules
                .iter()
                .map(|r| {
                    (
                        rule(&term(&r.value), &r.body),
                        r.docs.as_slice(),
                        r.comments.as_slice(),
                    )
                })
                .collect();
            block(out, &header, &lines, &c.trailing_comments);
        }
        ItemKind::Trp(t) => {
            let header = format!(
                "trp {}({}) -> {}",
                t.name.name,
                params(&t.params),
                t.result.name.name
            );
            let lines: Vec<(String, &[String], &[Comment])> = t
                .rules
                .iter()
                .map(|r| (trp_rule(r), r.docs.as_slice(), r.comments.as_slice()))
                .collect();
            block(out, &header, &lines, &t.trailing_comments);
        }
        ItemKind::Learn(l) => {
            let header = format!("learn {}", l.target.name);
            let lines: Vec<(String, &[String], &[Comment])> = l
                .entries
                .iter()
                .map(|e| (learn_entry(&e.kind), &[][..], e.comments.as_slice()))
                .collect();
            block(out, &header, &lines, &l.trailing_comments);
        }
        ItemKind::Grammar(g) => {
            let header = format!("grammar {}", g.name.name);
            let lines: Vec<(String, &[String], &[Comment])> = g
                .rules
                .iter()
                .map(|r| (grammar_rule(r), r.docs.as_slice(), r.comments.as_slice()))
                .collect();
            block(out, &header, &lines, &g.trailing_comments);
        }
    }
}

/// `header {`, one indented entry per line (each already laid out), `}`.
fn block(
    out: &mut String,
    header: &str,
    lines: &[(String, &[String], &[Comment])],
    trailing: &[Comment],
) {
    out.push_str(header);
    if lines.is_empty() && trailing.is_empty() {
        out.push_str(" {}\n");
        return;
    }
    out.push_str(" {\n");
    for (text, docs, comments) in lines {
        leading(out, INDENT, docs, comments);
        out.push_str(INDENT);
        out.push_str(text);
        out.push('\n');
    }
    comment_lines(out, INDENT, trailing);
    out.push_str("}\n");
}

fn write_enum(out: &mut String, e: &EnumDecl) {
    let names: Vec<String> = e.variants.iter().map(|v| v.name.name.clone()).collect();
    let one_line = if names.is_empty() {
        format!("enum {} {{}}", e.name.name)
    } else {
        format!("enum {} {{ {} }}", e.name.name, join(names.iter().cloned()))
    };
    let annotated = e
        .variants
        .iter()
        .any(|v| !v.docs.is_empty() || !v.comments.is_empty());
    if one_line.len() <= MAX_WIDTH && !annotated && e.trailing_comments.is_empty() {
        out.push_str(&one_line);
        out.push('\n');
        return;
    }
    let _ = writeln!(out, "enum {} {{", e.name.name);
    for v in &e.variants {
        leading(out, INDENT, &v.docs, &v.comments);
        let _ = writeln!(out, "{INDENT}{},", v.name.name);
    }
    comment_lines(out, INDENT, &e.trailing_comments);
    out.push_str("}\n");
}

fn path(segments: &[Ident]) -> String {
    segments
        .iter()
        .map(|s| s.name.as_str())
        .collect::<Vec<_>>()
        .join("::")
}

fn join(parts: impl Iterator<Item = String>) -> String {
    parts.collect::<Vec<_>>().join(", ")
}

fn mode(m: Mode) -> &'static str {
    match m {
        Mode::In => "+",
        Mode::Out => "-",
        Mode::Const => "#",
    }
}

fn params(ps: &[Param]) -> String {
    join(ps.iter().map(|p| {
        format!(
            "{}{}: {}",
            p.mode.map_or("", mode),
            p.name.name,
            p.ty.name.name
        )
    }))
}

fn clause(c: &Clause) -> String {
    let mut head = format!("{}({})", c.head.name, terms(&c.args));
    if let Some(r) = &c.result {
        let _ = write!(head, " = {}", term(r));
    }
    rule(&head, &c.body)
}

fn trp_rule(r: &TrpRule) -> String {
    match &r.kind {
        TrpRuleKind::Goal { condition } => {
            let one = format!("goal {}.", literals(condition));
            if INDENT.len() + one.len() <= MAX_WIDTH || condition.len() < 2 {
                one
            } else {
                broken("goal", condition)
            }
        }
        TrpRuleKind::Action { action, condition } => {
            let mut head = action.name.name.clone();
            if let Some(args) = &action.args {
                let _ = write!(head, "({})", terms(args));
            }
            rule(&head, condition)
        }
    }
}

fn grammar_symbol(s: &GrammarSymbol) -> String {
    match s {
        GrammarSymbol::NonTerminal(n) => n.name.clone(),
        GrammarSymbol::Terminal { trp, action, .. } => format!("{}({})", trp.name, action.name),
    }
}

/// `R1 -> a b.` on one line, or `R1 ->` then the symbols filled to [`MAX_WIDTH`], indented 8
/// (a start rule holds a whole demonstration).
fn grammar_rule(r: &GrammarRule) -> String {
    let symbols: Vec<String> = r.body.iter().map(grammar_symbol).collect();
    let one = format!("{} -> {}.", r.head.name, symbols.join(" "));
    if INDENT.len() + one.len() <= MAX_WIDTH {
        return one;
    }
    let mut s = format!("{} ->", r.head.name);
    let mut width = MAX_WIDTH; // forces a new line before the first symbol
    for (i, sym) in symbols.iter().enumerate() {
        let end = usize::from(i + 1 == symbols.len());
        if width + 1 + sym.len() + end > MAX_WIDTH {
            s.push('\n');
            s.push_str(BODY_INDENT);
            width = BODY_INDENT.len() + sym.len();
        } else {
            s.push(' ');
            width += 1 + sym.len();
        }
        s.push_str(sym);
    }
    s.push('.');
    s
}

/// `head.` or `head :- body.`, broken one literal per line when too wide.
fn rule(head: &str, body: &[Literal]) -> String {
    if body.is_empty() {
        return format!("{head}.");
    }
    let one = format!("{head} :- {}.", literals(body));
    if INDENT.len() + one.len() <= MAX_WIDTH || body.len() < 2 {
        one
    } else {
        broken(&format!("{head} :-"), body)
    }
}

fn broken(head: &str, body: &[Literal]) -> String {
    let mut s = head.to_string();
    for (i, lit) in body.iter().enumerate() {
        s.push('\n');
        s.push_str(BODY_INDENT);
        s.push_str(&literal(lit));
        s.push(if i + 1 == body.len() { '.' } else { ',' });
    }
    s
}

fn learn_entry(kind: &LearnEntryKind) -> String {
    match kind {
        LearnEntryKind::Head(m) => format!("head {};", mode_decl(m)),
        LearnEntryKind::Body(m) => format!("body {};", mode_decl(m)),
        LearnEntryKind::Compare(types) => {
            format!(
                "compare {};",
                join(types.iter().map(|t| t.name.name.clone()))
            )
        }
        LearnEntryKind::Set(settings) => format!(
            "set {};",
            join(
                settings
                    .iter()
                    .map(|s| format!("{} = {}", s.name.name, term(&s.value)))
            )
        ),
    }
}

fn mode_decl(m: &ModeDecl) -> String {
    let arg = |a: &ModeArg| format!("{}{}", mode(a.mode), a.ty.name.name);
    let mut s = format!("{}({})", m.name.name, join(m.args.iter().map(arg)));
    if let Some(r) = &m.result {
        let _ = write!(s, " -> {}", arg(r));
    }
    s
}

fn literals(lits: &[Literal]) -> String {
    join(lits.iter().map(literal))
}

fn literal(lit: &Literal) -> String {
    match lit {
        Literal::Call { name, args, .. } => format!("{}({})", name.name, terms(args)),
        Literal::Compare { lhs, op, rhs, .. } => {
            format!("{} {} {}", term(lhs), op.symbol(), term(rhs))
        }
        Literal::Not { body, .. } => match body.as_slice() {
            [one] => format!("not {}", literal(one)),
            many => format!("not ({})", literals(many)),
        },
    }
}

fn terms(ts: &[Term]) -> String {
    join(ts.iter().map(term))
}

fn term(t: &Term) -> String {
    match t {
        Term::Var(id) | Term::Symbol(id) => id.name.clone(),
        Term::Wildcard { .. } => "_".to_string(),
        Term::Number { value, unit, .. } => print_quantity(*value, *unit),
        Term::Call { name, args, .. } => format!("{}({})", name.name, terms(args)),
    }
}

/// Shortest text that reads back as exactly `value`: plain decimals for everyday magnitudes,
/// `1e-7` style outside `1e-5 ..= 1e16`, and `0` for both zeros.
pub fn number(value: f64) -> String {
    if value == 0.0 {
        return "0".to_string();
    }
    let magnitude = value.abs();
    if (1e-5..1e16).contains(&magnitude) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each node printer gives exactly the text that node has inside the printed module.
    #[test]
    fn nodes_print_as_inside_their_module() {
        let src = "\
/// Near.
pred near(+S: State, -L: Landmark) {
    near(S, L) :- landmark(S, L), dist(L) <= 1 m.
}

concept zone(S: State) -> Zone {
    obstacle :- closest_obst(S, _, D, _), D <= 0.49 m.
    free.
}

trp w(S: State) -> Action {
    goal in_goal(S).
    turn(S) :- not (p(S), q(S)), a(S) != -90 deg.
}

learn w {
    head w(+State) -> #Action;
    set noise = 0.05;
}
";
        let parsed = crate::parse(src);
        assert!(parsed.errors.is_empty(), "{:?}", parsed.errors);
        assert_eq!(print(&parsed.module), src);
        let items = &parsed.module.items;
        assert_eq!(
            print_item(&items[0]),
            "/// Near.\npred near(+S: State, -L: Landmark) {\n    near(S, L) :- landmark(S, L), dist(L) <= 1 m.\n}\n"
        );
        let ItemKind::Pred(p) = &items[0].kind else {
            panic!("not a pred")
        };
        assert_eq!(print_params(&p.params), "+S: State, -L: Landmark");
        assert_eq!(p.params[1].print(), "-L: Landmark");
        let PredBody::Clauses { clauses, .. } = &p.body else {
            panic!("extern")
        };
        assert_eq!(
            print_clause(&clauses[0]),
            "near(S, L) :- landmark(S, L), dist(L) <= 1 m."
        );
        assert_eq!(
            print_literals(&clauses[0].body),
            "landmark(S, L), dist(L) <= 1 m"
        );
        let ItemKind::Concept(c) = &items[1].kind else {
            panic!("not a concept")
        };
        assert_eq!(
            c.rules[0].print(),
            "obstacle :- closest_obst(S, _, D, _), D <= 0.49 m."
        );
        assert_eq!(print_value_rule(&c.rules[1]), "free.");
        let ItemKind::Trp(t) = &items[2].kind else {
            panic!("not a trp")
        };
        assert_eq!(print_trp_rule(&t.rules[0]), "goal in_goal(S).");
        let TrpRuleKind::Action { condition, .. } = &t.rules[1].kind else {
            panic!("goal")
        };
        assert_eq!(print_literal(&condition[0]), "not (p(S), q(S))");
        let Literal::Compare { rhs, .. } = &condition[1] else {
            panic!("not a comparison")
        };
        assert_eq!(print_term(rhs), "-90 deg");
        let ItemKind::Learn(l) = &items[3].kind else {
            panic!("not learn")
        };
        assert_eq!(
            print_learn_entry(&l.entries[0]),
            "head w(+State) -> #Action;"
        );
        let LearnEntryKind::Head(m) = &l.entries[0].kind else {
            panic!("not head")
        };
        assert_eq!(print_mode_decl(m), "w(+State) -> #Action");
        assert_eq!(print_quantity(-0.0, Some(Unit::M)), "0 m");
        assert_eq!(print_quantity(1.5e-7, Some(Unit::Rad)), "1.5e-7 rad");
        assert_eq!(print_quantity(5.0, None), "5");
    }

    #[test]
    fn numbers_are_shortest_and_stable() {
        let cases = [
            (0.49, "0.49"),
            (-1.51, "-1.51"),
            (5.0, "5"),
            (0.05, "0.05"),
            (-0.0, "0"),
            (0.0, "0"),
            (1e-7, "1e-7"),
            (-2.5e-9, "-2.5e-9"),
            (1e20, "1e20"),
            (123456.0, "123456"),
            (0.1 + 0.2, "0.30000000000000004"),
        ];
        for (value, text) in cases {
            assert_eq!(number(value), text);
            assert_eq!(text.parse::<f64>().ok(), Some(value));
        }
    }
}
