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
