//! The semantic model kept after checking: ids for every node, lookups both ways, what names
//! mean, the types of terms; and `check_module` on a tree built in memory.

use trp_compiler::semantics::{NodeId, NodeKind};
use trp_compiler::symbols::{CheckedType, DefKind};
use trp_compiler::types::Res;
use trp_grammar::ast::{CmpOp, Unit};
use trp_grammar::build;

const WANDER: &str = "use nav::{State, closest_obst};

enum Zone { obstacle, obstacle_free }

concept front_zone(S: State) -> Zone {
    obstacle :- closest_obst(S, _, D, _), D <= 0.49 m.
    obstacle_free.
}

trp wander(S: State) -> Action {
    go_fwd :- front_zone(S) = obstacle_free.
    turn_left :- front_zone(S) = obstacle, closest_obst(S, _, _, A), A <= -1.51 rad.
    turn_right.
}
";

/// The file id of the root named `name`.
fn root_file(c: &trp_compiler::Compilation, name: &str) -> usize {
    (0..c.files.len())
        .find(|&f| c.files.name(f) == name)
        .expect("the root file")
}

fn at(text: &str, needle: &str, nth: usize) -> usize {
    text.match_indices(needle)
        .nth(nth)
        .map(|(i, _)| i)
        .unwrap_or_else(|| panic!("no {needle} #{nth}"))
}

#[test]
fn offsets_find_nodes_and_names_find_their_definitions() {
    let c = trp_compiler::compile_source("wander.trp", WANDER);
    assert!(!c.has_errors(), "{}", c.render(false, Default::default()));
    let sem = &c.semantics;
    let file = root_file(&c, "wander.trp");
    // Hover on `front_zone` in wander's first rule: a name that means the concept.
    let offset = at(WANDER, "front_zone", 1) + 3;
    let id = sem.node_at(file, offset).expect("a node there");
    assert_eq!(sem.node(id).map(|n| n.kind), Some(NodeKind::Name));
    let def = sem.definition(id).expect("resolved");
    assert_eq!(sem.symbols.def(def).kind, DefKind::Concept);
    // Go to definition: the concept's own name, and back to a span in the text.
    let target = sem.definition_node(def).expect("the defining name");
    let (f, span) = sem.span(target).expect("a span");
    assert_eq!((f, &WANDER[span.range()]), (file, "front_zone"));
    assert_eq!(span.start as usize, at(WANDER, "front_zone", 0));
    // Both uses in wander refer to it.
    assert_eq!(sem.references(def).len(), 2);
    // Hover on the variable `A`: a term of type Radians; on `D`: Meters.
    let a = sem.node_at(file, at(WANDER, "A <=", 0)).expect("A");
    assert_eq!(sem.type_of(a), Some(CheckedType::Radians));
    let d = sem.node_at(file, at(WANDER, "D <=", 0)).expect("D");
    assert_eq!(sem.type_of(d), Some(CheckedType::Meters));
    // A constant resolves to its enum value, typed by its enum.
    let free = sem
        .node_at(file, at(WANDER, "obstacle_free", 1))
        .expect("obstacle_free");
    let Some(Res::Variant(zone, 1)) = sem.resolution(free) else {
        panic!("{:?}", sem.resolution(free));
    };
    assert_eq!(sem.type_of(free), Some(CheckedType::Enum(zone)));
    // An action name resolves to the action.
    let turn = sem
        .node_at(file, at(WANDER, "turn_right", 0))
        .expect("turn_right");
    assert!(matches!(sem.resolution(turn), Some(Res::Action(_))));
}

#[test]
fn every_node_is_found_at_its_own_span() {
    let c = trp_compiler::compile_source("wander.trp", WANDER);
    let sem = &c.semantics;
    let file = root_file(&c, "wander.trp");
    let module = sem.module_of_file(file).expect("the root");
    let nodes = sem.nodes(module);
    assert!(nodes.len() > 50, "{} nodes", nodes.len());
    for (i, n) in nodes.iter().enumerate() {
        let id = NodeId::new(module, n.id);
        assert_eq!(sem.node(id), Some(n));
        assert_eq!(sem.span(id), Some((file, n.span)));
        // The innermost node at a node's start lies within it.
        let found = sem.node_at(file, n.span.start as usize).expect("a node");
        let inner = sem.node(found).expect("found").span;
        assert!(
            inner.start >= n.span.start && inner.end <= n.span.end,
            "{i} {n:?}: {inner:?}"
        );
        if let Some(p) = n.parent {
            let parent = sem.node(NodeId::new(module, p)).expect("the parent");
            assert!(parent.span.start <= n.span.start && n.span.end <= parent.span.end);
            assert_eq!(parent.depth + 1, n.depth);
        }
    }
}

#[test]
fn a_built_module_is_checked_and_its_nodes_do_not_collide() -> Result<(), build::BuildError> {
    let s = build::param(None, "S", "State")?;
    let d = build::var("D")?;
    let near = build::action(
        "turn_left",
        vec![
            build::call(
                "closest_obst",
                vec![
                    build::var("S")?,
                    build::wildcard(),
                    d.clone(),
                    build::wildcard(),
                ],
            )?,
            build::compare(d, CmpOp::Le, build::quantity(0.5, Some(Unit::M))?),
        ],
    )?;
    let module = build::module(vec![
        build::use_names(&["nav"], &["State", "closest_obst"])?,
        build::trp(
            "w",
            vec![s.clone()],
            vec![near, build::action("go_fwd", vec![])?],
        )?,
    ]);
    let c = trp_compiler::check_module("built.trp", &module);
    assert!(!c.has_errors(), "{}", c.render(false, Default::default()));
    let program = c.program.as_ref().expect("a program");
    assert_eq!(program.trps[0].rules.len(), 2);
    // The checked tree is the built one.
    let root = c
        .semantics
        .module_of_file(root_file(&c, "built.trp"))
        .expect("root");
    let checked = &c.semantics.loaded.modules[root].ast;
    assert!(
        trp_grammar::Equivalence::STRUCTURAL.eq(checked, &module),
        "{checked:#?}\n{module:#?}"
    );
    // The two uses of D are distinct nodes with distinct spans, both typed Meters (as is the
    // literal `0.5 m`).
    let text = c.files.source(root_file(&c, "built.trp"));
    let typed: Vec<_> = c
        .semantics
        .nodes(root)
        .iter()
        .map(|n| NodeId::new(root, n.id))
        .filter(|&id| c.semantics.type_of(id) == Some(CheckedType::Meters))
        .collect();
    assert_eq!(typed.len(), 3, "{typed:?}");
    let names: Vec<&str> = typed
        .iter()
        .filter_map(|&id| c.semantics.span(id))
        .map(|(_, span)| &text[span.range()])
        .collect();
    assert_eq!(names, ["D", "D", "0.5 m"]);
    assert_ne!(c.semantics.span(typed[0]), c.semantics.span(typed[1]));

    // A built module with a mistake gets a diagnostic pointing into its printed text.
    let bad = build::module(vec![build::trp(
        "w",
        vec![s],
        vec![build::action(
            "go_fwd",
            vec![build::call("clsest_obst", vec![build::var("S")?])?],
        )?],
    )?]);
    let c = trp_compiler::check_module("built.trp", &bad);
    let text = c.render(false, Default::default());
    assert!(text.contains("error[E0102]"), "{text}");
    assert!(text.contains("--> built.trp:2:"), "{text}");
    Ok(())
}

/// Built nodes all have the empty span; the model tells them apart by id, and the ids of the
/// built tree are the ids of the checked one, so a learner reads the model with its own tree.
#[test]
fn built_nodes_with_equal_spans_get_distinct_resolutions() -> Result<(), build::BuildError> {
    use trp_grammar::ast::{ItemKind, Literal, Span, Term, TrpRuleKind};
    let s = build::param(None, "S", "State")?;
    let zone = |value: &str| -> Result<_, build::BuildError> {
        Ok(build::compare(
            build::apply("z", vec![build::var("S")?])?,
            CmpOp::Eq,
            build::symbol(value)?,
        ))
    };
    let module = build::module(vec![
        build::use_names(&["nav"], &["State", "closest_obst"])?,
        build::enumeration("Zone", &["obstacle", "obstacle_free"])?,
        build::concept(
            "z",
            vec![s.clone()],
            "Zone",
            vec![
                build::value_rule(
                    build::symbol("obstacle")?,
                    vec![
                        build::call(
                            "closest_obst",
                            vec![
                                build::var("S")?,
                                build::wildcard(),
                                build::var("D")?,
                                build::wildcard(),
                            ],
                        )?,
                        build::compare(
                            build::var("D")?,
                            CmpOp::Le,
                            build::quantity(0.5, Some(Unit::M))?,
                        ),
                    ],
                ),
                build::value_rule(build::symbol("obstacle_free")?, vec![]),
            ],
        )?,
        build::trp(
            "w",
            vec![s],
            vec![
                build::action("turn_left", vec![zone("obstacle")?])?,
                build::action("go_fwd", vec![zone("obstacle_free")?])?,
            ],
        )?,
    ]);
    let c = trp_compiler::check_module("built.trp", &module);
    assert!(!c.has_errors(), "{}", c.render(false, Default::default()));
    let sem = &c.semantics;
    let root = sem
        .module_of_file(root_file(&c, "built.trp"))
        .expect("root");

    // From the built tree: each TRP rule's action name and the constant it compares with.
    let ItemKind::Trp(w) = &module.items[3].kind else {
        panic!("item 3 is the TRP")
    };
    let mut actions = Vec::new();
    let mut constants = Vec::new();
    let mut calls = Vec::new();
    for rule in &w.rules {
        let TrpRuleKind::Action { action, condition } = &rule.kind else {
            panic!("an action rule")
        };
        actions.push(&action.name);
        let [Literal::Compare { lhs, rhs, .. }] = condition.as_slice() else {
            panic!("one comparison")
        };
        let (Term::Call { name, .. }, Term::Symbol(value)) = (lhs, rhs) else {
            panic!("z(S) = value")
        };
        calls.push(name);
        constants.push(value);
    }
    // Equal spans: keyed by span, each pair would be one entry.
    for pair in [&actions, &constants, &calls] {
        assert_eq!(pair[0].span, Span::default());
        assert_eq!(pair[0].span, pair[1].span);
        assert_ne!(pair[0].id, pair[1].id);
    }
    let res = |name: &trp_grammar::ast::Ident| sem.resolution(NodeId::new(root, name.id));
    let (Some(Res::Action(a0)), Some(Res::Action(a1))) = (res(actions[0]), res(actions[1])) else {
        panic!("{:?} {:?}", res(actions[0]), res(actions[1]))
    };
    assert_eq!((a0.name(), a1.name()), ("turn_left", "go_fwd"));
    let (Some(Res::Variant(e0, 0)), Some(Res::Variant(e1, 1))) =
        (res(constants[0]), res(constants[1]))
    else {
        panic!("{:?} {:?}", res(constants[0]), res(constants[1]))
    };
    assert_eq!(e0, e1);
    assert_eq!(sem.symbols.def(e0).name, "Zone");
    // Both calls name the concept, and both are references to it.
    let (Some(Res::Def(z0)), Some(Res::Def(z1))) = (res(calls[0]), res(calls[1])) else {
        panic!("{:?} {:?}", res(calls[0]), res(calls[1]))
    };
    assert_eq!(z0, z1);
    assert_eq!(sem.symbols.def(z0).kind, DefKind::Concept);
    let refs = sem.references(z0);
    assert_eq!(
        refs,
        vec![
            NodeId::new(root, calls[0].id),
            NodeId::new(root, calls[1].id)
        ]
    );
    // Types by the built tree's ids: each constant typed by the enum.
    let ty = |name: &trp_grammar::ast::Ident| sem.type_of(NodeId::new(root, name.id));
    assert_eq!(ty(constants[0]), Some(CheckedType::Enum(e0)));
    assert_eq!(ty(constants[1]), Some(CheckedType::Enum(e0)));
    // And the checked tree's node of each built id is the same kind of node, with a real span.
    let text = c.files.source(root_file(&c, "built.trp"));
    for (name, word) in [(actions[0], "turn_left"), (constants[1], "obstacle_free")] {
        let (_, span) = sem.span(NodeId::new(root, name.id)).expect("in the table");
        assert_eq!(&text[span.range()], word);
    }
    Ok(())
}
