//! Where comments and docs attach (the rules in book/src/reference/syntax.md), and the error
//! code table that `trp explain` prints.

use trp_grammar::ast::*;
use trp_grammar::{parse, SYNTAX_CODES};

fn ok(src: &str) -> Module {
    let parsed = parse(src);
    assert!(parsed.errors.is_empty(), "{:#?}", parsed.errors);
    parsed.module
}

fn texts(comments: &[Comment]) -> Vec<&str> {
    comments.iter().map(|c| c.text.as_str()).collect()
}

fn trp(m: &Module, i: usize) -> &TrpDecl {
    match &m.items[i].kind {
        ItemKind::Trp(t) => t,
        other => panic!("item {i} is not a trp: {other:?}"),
    }
}

#[test]
fn docs_and_comments_before_items_and_rules() {
    let m = ok("//! the module
// about wander
/// Wanders.
trp wander(S: State) -> Action {
    // first
    /// go forward
    go_fwd. // after go_fwd
    stop.
    // at the end
}
// file end
");
    assert_eq!(m.docs, ["the module"]);
    assert_eq!(m.items[0].docs, ["Wanders."]);
    assert_eq!(texts(&m.items[0].comments), ["about wander"]);
    let t = trp(&m, 0);
    assert_eq!(t.rules[0].docs, ["go forward"]);
    // An end-of-line comment belongs to the node whose line it ends.
    assert_eq!(texts(&t.rules[0].comments), ["first", "after go_fwd"]);
    assert!(t.rules[1].comments.is_empty());
    assert_eq!(texts(&t.trailing_comments), ["at the end"]);
    assert_eq!(texts(&m.trailing_comments), ["file end"]);
}

#[test]
fn end_of_line_comments_stay_with_their_line() {
    let m = ok("use nav::*; // the standard library
enum Zone {
    obstacle, // in front
    obstacle_free,
} // zones
trp wander(S: State) -> Action {
    go_fwd.
    stop. // last resort
}
");
    assert_eq!(texts(&m.items[0].comments), ["the standard library"]);
    let ItemKind::Enum(e) = &m.items[1].kind else {
        panic!("not enum")
    };
    assert_eq!(texts(&e.variants[0].comments), ["in front"]);
    assert!(e.variants[1].comments.is_empty());
    assert_eq!(texts(&m.items[1].comments), ["zones"]);
    assert!(m.items[2].comments.is_empty());
    let t = trp(&m, 2);
    assert_eq!(texts(&t.rules[1].comments), ["last resort"]);
    assert!(t.trailing_comments.is_empty());
}

#[test]
fn comments_inside_a_rule_or_header_go_to_that_node() {
    let m = ok("trp wander(S: State // the state
) -> Action {
    go_fwd :- p(S), // why p
        q(S).
}
");
    assert_eq!(texts(&m.items[0].comments), ["the state"]);
    assert_eq!(texts(&trp(&m, 0).rules[0].comments), ["why p"]);
}

#[test]
fn misplaced_docs_become_comments() {
    let m = ok("enum A { a }
//! late module doc
learn wander {
    /// not documentable
    compare Meters;
    /// after the last entry
}
");
    assert!(m.docs.is_empty());
    assert_eq!(texts(&m.items[1].comments), ["late module doc"]);
    let ItemKind::Learn(l) = &m.items[1].kind else {
        panic!("not learn")
    };
    assert_eq!(texts(&l.entries[0].comments), ["not documentable"]);
    assert_eq!(texts(&l.trailing_comments), ["after the last entry"]);
}

#[test]
fn variant_docs_and_comment_only_files() {
    let m = ok("enum Zone {
    /// in front
    obstacle,
    // free
    obstacle_free,
}");
    let ItemKind::Enum(e) = &m.items[0].kind else {
        panic!("not enum")
    };
    assert_eq!(e.variants[0].docs, ["in front"]);
    assert_eq!(texts(&e.variants[1].comments), ["free"]);

    let only = ok("//! just docs\n// and a comment\n");
    assert_eq!(only.docs, ["just docs"]);
    assert_eq!(texts(&only.trailing_comments), ["and a comment"]);
}

#[test]
fn comment_spans_are_the_comment_bytes() {
    let src = "enum A { a }\n// tail\n";
    let m = ok(src);
    let span = m.trailing_comments[0].span;
    assert_eq!(&src[span.range()], "// tail");
}

#[test]
fn every_emitted_code_is_explained_once() {
    let codes: Vec<&str> = SYNTAX_CODES.iter().map(|c| c.0).collect();
    let mut sorted = codes.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(sorted, codes, "codes are unique and in order");
    for (code, title, long) in SYNTAX_CODES {
        assert!(code.starts_with("E00") && code.len() == 5, "{code}");
        assert!(!title.is_empty() && !title.contains('\n'), "{code}");
        assert!(long.len() > 40, "{code} needs a real explanation");
    }
    let samples = [
        "enum A { a b }",
        "enum A { a § }",
        "enum A { a\0 }",
        "enum A { a \u{202E} }",
        "trp t(S: State) -> Action { go :- X > 1e999. }",
        "trp t(S: State) -> Action { go :- X > 1 cm. }",
        "use nav;",
    ];
    for src in samples {
        for e in parse(src).errors {
            assert!(codes.contains(&e.code), "{} is not in SYNTAX_CODES", e.code);
        }
    }
}
