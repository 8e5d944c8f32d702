//! Parsing valid programs: the reference example and every item kind, checked node by node.

use trp_grammar::ast::*;
use trp_grammar::parse;

fn ok(src: &str) -> Module {
    let parsed = parse(src);
    assert!(
        parsed.errors.is_empty(),
        "unexpected errors: {:#?}",
        parsed.errors
    );
    parsed.module
}

#[test]
fn reference_example_parses() {
    let m = ok(include_str!("fixtures/wander.trp"));
    assert_eq!(
        m.docs,
        vec!["examples/nav/wander.trp: the paper's wander TRP (Sec. V)."]
    );
    let kinds: Vec<&str> = m
        .items
        .iter()
        .map(|i| match &i.kind {
            ItemKind::Use(_) => "use",
            ItemKind::Enum(_) => "enum",
            ItemKind::Pred(_) => "pred",
            ItemKind::Concept(_) => "concept",
            ItemKind::Trp(_) => "trp",
            ItemKind::Learn(_) => "learn",
            ItemKind::Grammar(_) => "grammar",
        })
        .collect();
    assert_eq!(kinds, ["use", "enum", "concept", "trp", "learn"]);
    let ItemKind::Trp(trp) = &m.items[3].kind else {
        panic!("not a trp")
    };
    assert_eq!(trp.name.name, "wander");
    assert_eq!(trp.rules.len(), 3);
    assert_eq!(
        m.items[3].docs,
        vec!["Move through the environment without collisions."]
    );
    let TrpRuleKind::Action { action, condition } = &trp.rules[1].kind else {
        panic!()
    };
    assert_eq!(action.name.name, "turn_left");
    assert_eq!(condition.len(), 3);
    let Literal::Compare { rhs, op, .. } = &condition[2] else {
        panic!()
    };
    assert_eq!(*op, CmpOp::Le);
    assert!(matches!(rhs, Term::Number { value, unit: Some(Unit::Rad), .. } if *value == -1.51));
}

#[test]
fn reference_example_prints_back_to_itself() {
    let src = include_str!("fixtures/wander.trp");
    let printed = trp_grammar::print(&ok(src));
    assert_eq!(printed, src);
}

#[test]
fn spans_cover_exactly_the_node_text() {
    let src = include_str!("fixtures/wander.trp");
    let m = ok(src);
    let text = |span: Span| &src[span.range()];
    assert_eq!(m.span, Span::new(0, src.len()));
    assert!(text(m.items[1].span) == "enum Zone { obstacle, obstacle_free }");
    let ItemKind::Enum(e) = &m.items[1].kind else {
        panic!()
    };
    assert_eq!(text(e.variants[1].span), "obstacle_free");

    let ItemKind::Concept(c) = &m.items[2].kind else {
        panic!()
    };
    assert_eq!(text(c.params[0].span), "S: State");
    assert_eq!(text(c.rules[1].span), "obstacle_free.");

    let ItemKind::Trp(t) = &m.items[3].kind else {
        panic!()
    };
    assert!(text(m.items[3].span).starts_with("trp wander(S: State)"));
    assert!(text(m.items[3].span).ends_with('}'));
    let rule = &t.rules[1];
    assert_eq!(
        text(rule.span),
        "turn_left :- front_zone(S) = obstacle, closest_obst(S, _, _, A), A <= -1.51 rad."
    );
    let TrpRuleKind::Action { action, condition } = &rule.kind else {
        panic!()
    };
    assert_eq!(text(action.span), "turn_left");
    assert_eq!(text(condition[0].span()), "front_zone(S) = obstacle");
    assert_eq!(text(condition[1].span()), "closest_obst(S, _, _, A)");
    let Literal::Compare { lhs, rhs, .. } = &condition[2] else {
        panic!()
    };
    assert_eq!(text(lhs.span()), "A");
    assert_eq!(text(rhs.span()), "-1.51 rad");
    let Literal::Call { args, .. } = &condition[1] else {
        panic!()
    };
    assert_eq!(text(args[1].span()), "_");

    let ItemKind::Learn(l) = &m.items[4].kind else {
        panic!()
    };
    assert_eq!(text(l.entries[0].span), "head wander(+State) -> #Action;");
    let LearnEntryKind::Head(head) = &l.entries[0].kind else {
        panic!()
    };
    assert_eq!(text(head.args[0].span), "+State");
    let LearnEntryKind::Set(settings) = &l.entries[4].kind else {
        panic!()
    };
    assert_eq!(text(settings[0].span), "noise = 0.05");
}

#[test]
fn every_item_kind_and_form() {
    let m = ok("use nav::*;
use a::b::c;
use nav::State;
extern pred dist(L: Landmark) -> Meters;
pred near(+S: State, -L: Landmark) {
    near(S, L) :- landmark(S, L), dist(L) <= 1.0 m.
    far(S) = X :- not (near(S, _), X > 30 deg).
    fact().
}
trp orient(S: State) -> Action {
    goal heading_ok(S).
    wander.
    orient(S, 1e-3).
    stop().
}
");
    let ItemKind::Use(glob) = &m.items[0].kind else {
        panic!()
    };
    assert!(matches!(glob.names, UseNames::Glob(_)));
    let ItemKind::Use(nested) = &m.items[1].kind else {
        panic!()
    };
    assert_eq!(
        nested
            .path
            .iter()
            .map(|p| p.name.as_str())
            .collect::<Vec<_>>(),
        ["a", "b"]
    );
    assert!(matches!(&nested.names, UseNames::Names(n) if n[0].name == "c"));
    let ItemKind::Pred(ext) = &m.items[3].kind else {
        panic!()
    };
    assert!(matches!(ext.body, PredBody::Extern));
    assert_eq!(
        ext.result.as_ref().map(|t| t.name.name.as_str()),
        Some("Meters")
    );
    let ItemKind::Pred(near) = &m.items[4].kind else {
        panic!()
    };
    assert_eq!(near.params[0].mode, Some(Mode::In));
    assert_eq!(near.params[1].mode, Some(Mode::Out));
    let PredBody::Clauses { clauses, .. } = &near.body else {
        panic!()
    };
    assert_eq!(clauses.len(), 3);
    assert!(matches!(clauses[1].result, Some(Term::Var(_))));
    let Literal::Not { body, .. } = &clauses[1].body[0] else {
        panic!()
    };
    assert_eq!(body.len(), 2);
    assert!(matches!(
        body[1],
        Literal::Compare { rhs: Term::Number { value, unit: Some(Unit::Deg), .. }, .. } if value == 30.0
    ));
    assert!(clauses[2].args.is_empty() && clauses[2].body.is_empty());
    let ItemKind::Trp(t) = &m.items[5].kind else {
        panic!()
    };
    assert!(matches!(t.rules[0].kind, TrpRuleKind::Goal { .. }));
    let actions: Vec<Option<usize>> = t.rules[1..]
        .iter()
        .map(|r| match &r.kind {
            TrpRuleKind::Action { action, .. } => action.args.as_ref().map(Vec::len),
            TrpRuleKind::Goal { .. } => panic!("goal"),
        })
        .collect();
    assert_eq!(actions, [None, Some(2), Some(0)]);
}

/// Every `trp` code block of the language reference parses and is in canonical layout, so the
/// reference cannot drift from the parser.
#[test]
fn language_reference_examples_are_canonical() {
    let doc = include_str!("../../book/src/reference/language.md");
    let blocks: Vec<&str> = doc
        .split("```trp\n")
        .skip(1)
        .filter_map(|rest| rest.split("```").next())
        .collect();
    assert!(!blocks.is_empty(), "no ```trp block in language.md");
    for block in blocks {
        assert_eq!(trp_grammar::format(block).as_deref(), Ok(block));
    }
}
