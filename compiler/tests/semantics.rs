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
        let id = NodeId {
            module,
            index: i as u32,
        };
        assert_eq!(sem.span(id), Some((file, n.span)));
        // The innermost node at a node's start lies within it.
        let found = sem.node_at(file, n.span.start as usize).expect("a node");
        let inner = sem.node(found).expect("found").span;
        assert!(
            inner.start >= n.span.start && inner.end <= n.span.end,
            "{i} {n:?}: {inner:?}"
        );
        if let Some(p) = n.parent {
            let parent = nodes[p as usize].span;
            assert!(parent.start <= n.span.start && n.span.end <= parent.end);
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
    let typed: Vec<_> = (0..c.semantics.nodes(root).len() as u32)
        .map(|index| NodeId {
            module: root,
            index,
        })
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
