//! The TRP hierarchy as data, for drawing it as the paper's Fig. 1: TRPs and primitive
//! actions are nodes, each rule an edge from its TRP to what it does, labelled with its
//! condition; a `goal` rule's condition is written inside its TRP. [`Hierarchy::dot`] is the
//! Graphviz text (`trp compile --emit dot`). Pure.

use crate::ir::{ActionTarget, Program, RuleKind, TrpId};

/// A node: a TRP or a primitive action.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Node {
    Trp {
        name: String,
        /// The conditions of its `goal` rules.
        goals: Vec<String>,
    },
    Action(String),
}

/// A rule, drawn from its TRP (`from`, an index into `nodes`) to its target.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Edge {
    pub from: usize,
    pub to: usize,
    /// The rule's position in its TRP (0-based, a goal rule counts).
    pub rule: usize,
    /// The condition as written (`true` for an unconditional rule).
    pub condition: String,
}

/// The hierarchy below one or more TRPs.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Hierarchy {
    pub nodes: Vec<Node>,
    pub edges: Vec<Edge>,
}

/// The condition of a rule from its one-line text `head :- cond.` (`true` without one).
fn condition(text: &str) -> String {
    let text = text.trim().trim_end_matches('.');
    match text.split_once(":-") {
        Some((_, c)) => c.trim().to_string(),
        None => match text.strip_prefix("goal") {
            Some(c) => c.trim().to_string(),
            None => "true".into(),
        },
    }
}

impl Hierarchy {
    /// The TRPs reachable from `roots` by delegation (every TRP when `roots` is empty).
    pub fn of(program: &Program, roots: &[TrpId]) -> Hierarchy {
        let mut h = Hierarchy::default();
        let mut trp_node: Vec<Option<usize>> = vec![None; program.trps.len()];
        let mut action_node: Vec<(String, usize)> = Vec::new();
        let mut todo: Vec<usize> = if roots.is_empty() {
            (0..program.trps.len()).rev().collect()
        } else {
            roots.iter().rev().map(|t| t.0 as usize).collect()
        };
        let mut order = Vec::new();
        // Number the TRPs in visiting order, depth first from the roots.
        while let Some(t) = todo.pop() {
            let Some(trp) = program.trps.get(t) else {
                continue;
            };
            if trp_node.get(t).copied().flatten().is_some() {
                continue;
            }
            trp_node[t] = Some(h.nodes.len());
            h.nodes.push(Node::Trp {
                name: trp.name.clone(),
                goals: trp
                    .rules
                    .iter()
                    .filter(|r| r.kind == RuleKind::Goal)
                    .map(|r| condition(&r.source.text))
                    .collect(),
            });
            order.push(t);
            for r in trp.rules.iter().rev() {
                if let RuleKind::Action(ActionTarget::Trp { trp: callee, .. }) = &r.kind {
                    todo.push(callee.0 as usize);
                }
            }
        }
        for t in order {
            let (Some(trp), Some(from)) = (program.trps.get(t), trp_node[t]) else {
                continue;
            };
            for (rule, r) in trp.rules.iter().enumerate() {
                let to = match &r.kind {
                    RuleKind::Goal => continue,
                    RuleKind::Action(ActionTarget::Trp { trp: callee, .. }) => {
                        match trp_node.get(callee.0 as usize).copied().flatten() {
                            Some(n) => n,
                            None => continue,
                        }
                    }
                    RuleKind::Action(ActionTarget::Primitive(a)) => {
                        match action_node.iter().find(|(n, _)| n == a.name()) {
                            Some((_, i)) => *i,
                            None => {
                                let i = h.nodes.len();
                                h.nodes.push(Node::Action(a.name().to_string()));
                                action_node.push((a.name().to_string(), i));
                                i
                            }
                        }
                    }
                };
                h.edges.push(Edge {
                    from,
                    to,
                    rule,
                    condition: condition(&r.source.text),
                });
            }
        }
        h
    }

    /// Graphviz `dot` text: TRPs as rounded boxes (with their goals), actions as ellipses,
    /// each rule an edge labelled `N: condition` (N its place in the TRP, the priority).
    pub fn dot(&self) -> String {
        let mut out = String::from(
            "digraph trp {\n  rankdir=TB;\n  node [fontname=\"Helvetica\"];\n  edge [fontname=\"Helvetica\", fontsize=10];\n",
        );
        for (i, n) in self.nodes.iter().enumerate() {
            match n {
                Node::Trp { name, goals } => {
                    let mut label = name.clone();
                    for g in goals {
                        label.push_str(&format!("\ngoal: {g}"));
                    }
                    out.push_str(&format!(
                        "  n{i} [shape=box, style=\"rounded,bold\", label={}];\n",
                        dot_str(&label)
                    ));
                }
                Node::Action(name) => out.push_str(&format!(
                    "  n{i} [shape=ellipse, label={}];\n",
                    dot_str(name)
                )),
            }
        }
        for e in &self.edges {
            out.push_str(&format!(
                "  n{} -> n{} [label={}];\n",
                e.from,
                e.to,
                dot_str(&format!("{}: {}", e.rule, e.condition))
            ));
        }
        out.push_str("}\n");
        out
    }
}

/// A Graphviz quoted string: `"` and `\` escaped, newlines as `\n` (centred lines).
fn dot_str(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if c.is_control() => {}
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conditions_come_from_the_rule_text() {
        assert_eq!(
            condition("turn_left :- rear(S), A < 1 rad."),
            "rear(S), A < 1 rad"
        );
        assert_eq!(condition("goal in_goal(S)."), "in_goal(S)");
        assert_eq!(condition("wander."), "true");
        assert_eq!(dot_str("a \"b\"\n\\"), "\"a \\\"b\\\"\\n\\\\\"");
    }

    #[test]
    fn goto_is_drawn_with_its_two_skills() {
        let c = crate::compile_files(&[std::path::PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../examples/nav/goto.trp"
        ))]);
        let p = c.program.expect("goto compiles");
        let top = p.trp_by_name("goto").expect("goto");
        let h = Hierarchy::of(&p, &[top]);
        let names: Vec<&str> = h
            .nodes
            .iter()
            .filter_map(|n| match n {
                Node::Trp { name, .. } => Some(name.as_str()),
                Node::Action(_) => None,
            })
            .collect();
        assert_eq!(names, ["goto", "wander", "orient"]);
        assert!(matches!(&h.nodes[0], Node::Trp { goals, .. } if goals == &["in_goal(S)"]));
        // goto: 3 delegations; wander: 3 primitives; orient: 2 primitives and wander.
        assert_eq!(h.edges.len(), 3 + 3 + 3);
        let dot = h.dot();
        assert!(dot.contains("label=\"1: orient(S) = nil\""), "{dot}");
    }
}
