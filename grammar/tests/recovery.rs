//! Partial trees for editing: each source below has a rule, clause or item being typed; the
//! snapshot shows the error nodes the parser keeps (kind, the source they cover, and the
//! partial tree printed), beside the syntax errors, which recovery does not change.

use trp_grammar::ast::{ErrorNodeKind, Module};

const CASES: &[(&str, &str)] = &[
    (
        "call_being_typed",
        "use nav::{State, closest_obst};\ntrp w(S: State) -> Action {\n    go_fwd :- closest_obst(S, L, D, \n    stop.\n}\n",
    ),
    (
        "condition_after_if",
        "trp w(S: State) -> Action {\n    turn_left :- \n}\n",
    ),
    (
        "comparison_without_rhs",
        "trp w(S: State) -> Action {\n    goal in_goal(S).\n    go_fwd :- goal_dist(S) < .\n    stop.\n}\n",
    ),
    (
        "missing_comma",
        "concept z(S: State) -> Zone {\n    obstacle :- closest_obst(S, _, D, _) D <= 0.49 m.\n    free.\n}\n",
    ),
    (
        "clause_being_typed",
        "pred near(+S: State, -L: Landmark) {\n    near(S, L) :- landmark(S, L), dist(L) <= \n}\n",
    ),
    (
        "trp_not_closed",
        "enum Zone { a, b }\n\ntrp w(S: State) -> Action {\n    go_fwd :- front(S) = a.\n    turn_left :- front(S\n",
    ),
    (
        "header_being_typed",
        "trp w(S: State -> Action {\n    go_fwd.\n}\n\ntrp v(S: State) -> Action { stop. }\n",
    ),
    ("nothing_to_keep", "trp w(S: State) -> Action {\n    :- go_fwd.\n}\n"),
    (
        "learn_mode_being_typed",
        "learn w {\n    head w(+State) -> #Action;\n    body closest_obst(+State, -\n}\n",
    ),
    (
        "learn_result_being_typed",
        "learn w {\n    head w(+State) -> \n}\n",
    ),
    (
        "learn_setting_without_value",
        "learn w {\n    head w(+State) -> #Action;\n    set noise = 0.05, minpos = \n}\n",
    ),
    (
        "learn_compare_after_comma",
        "learn w {\n    compare Meters, \n}\n",
    ),
    (
        "learn_missing_semicolon_between_entries",
        "learn w {\n    head w(+State) -> #Action\n    set noise = 0.05;\n}\n",
    ),
    (
        "learn_block_not_closed",
        "trp w(S: State) -> Action { go_fwd. }\n\nlearn w {\n    head w(+State) -> #Action;\n    body goal_dist(+State\n",
    ),
];

fn describe(src: &str, m: &Module) -> String {
    let mut out = String::new();
    for e in &m.errors {
        let text = src.get(e.span.range()).unwrap_or("?");
        let (kind, printed) = match &e.kind {
            ErrorNodeKind::Item(i) => ("item", trp_grammar::print_item(i)),
            ErrorNodeKind::TrpRule(r) => ("trp rule", trp_grammar::print_trp_rule(r)),
            ErrorNodeKind::ValueRule(r) => ("value rule", trp_grammar::print_value_rule(r)),
            ErrorNodeKind::Clause(c) => ("clause", trp_grammar::print_clause(c)),
            ErrorNodeKind::LearnEntry(e) => ("learn entry", trp_grammar::print_learn_entry(e)),
        };
        out.push_str(&format!(
            "{kind} (in item {:?}) over {text:?}\n  {}\n",
            e.item,
            printed.trim_end().replace('\n', "\n  ")
        ));
    }
    if m.errors.is_empty() {
        out.push_str("no error nodes\n");
    }
    out
}

#[test]
fn partial_trees_of_what_is_being_typed() {
    let mut all = String::new();
    for (name, src) in CASES {
        let parsed = trp_grammar::parse(src);
        assert!(
            !parsed.errors.is_empty(),
            "{name} should have a syntax error"
        );
        all.push_str(&format!("== {name}\n"));
        for e in &parsed.errors {
            all.push_str(&format!("error {}: {}\n", e.code, e.message));
        }
        all.push_str(&describe(src, &parsed.module));
        // Every real token keeps its span: a named node's span shows its own text.
        for e in &parsed.module.errors {
            assert!(e.span.end as usize <= src.len());
        }
    }
    insta::assert_snapshot!(all);
}

#[test]
fn an_error_free_module_has_no_error_nodes() {
    let src = "trp w(S: State) -> Action {\n    go_fwd.\n}\n";
    assert!(trp_grammar::parse(src).module.errors.is_empty());
}
