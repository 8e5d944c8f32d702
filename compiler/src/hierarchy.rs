//! The TRP hierarchy and recursion.
//!
//! TRPs delegate to TRPs (as actions) and read other TRPs' outputs (`wander(S) = go_fwd`);
//! concepts and predicates call each other. All these references must form an acyclic graph:
//! a TRP that reaches itself would never settle on an action, and recursive predicates and
//! concepts are rejected so that every tick does bounded work (a design decision recorded in
//! the language reference). Each cycle is reported once, with a label at every edge.

use crate::codes;
use crate::diagnostics::Diagnostic;
use crate::graph::Graph;
use crate::load::Loaded;
use crate::symbols::{DefKind, Symbols};
use crate::types::Resolutions;

pub fn check(loaded: &Loaded, symbols: &Symbols, res: &Resolutions, diags: &mut Vec<Diagnostic>) {
    let mut graph = Graph::new(symbols.defs.len());
    for r in &res.refs {
        if symbols.def(r.to).kind != DefKind::Enum {
            graph.add_edge(r.from.index(), r.to.index());
        }
    }
    for cycle in graph.cycles() {
        let defs: Vec<_> = cycle.iter().map(|&i| &symbols.defs[i]).collect();
        let through_trp = defs.iter().any(|d| d.kind == DefKind::Trp);
        let mut edges = Vec::new();
        for (i, &from) in cycle.iter().enumerate() {
            let to = cycle[(i + 1) % cycle.len()];
            if let Some(r) = res
                .refs
                .iter()
                .find(|r| r.from.index() == from && r.to.index() == to)
            {
                let file = loaded.modules[symbols.defs[from].module].file;
                let verb = if r.as_action { "delegates to" } else { "uses" };
                edges.push((
                    file,
                    r.span,
                    format!(
                        "`{}` {verb} `{}`",
                        symbols.defs[from].name, symbols.defs[to].name
                    ),
                ));
            }
        }
        let mut edges = edges.into_iter();
        let Some((file, span, first)) = edges.next() else {
            continue;
        };
        let names: Vec<String> = defs
            .iter()
            .chain(defs.first())
            .map(|d| format!("`{}`", d.name))
            .collect();
        let mut d = if through_trp {
            Diagnostic::error(codes::TRP_CYCLE, "the TRP hierarchy has a cycle")
                .at(file, span, first)
                .note(format!("the cycle: {}", names.join(" -> ")))
                .note("a TRP may delegate only to TRPs below it, so every tick ends in a primitive action")
                .help("break the cycle: let the lower TRP do the work itself, or test a concept instead of a TRP's output")
        } else {
            Diagnostic::error(codes::RECURSION, "recursive definitions are not supported")
                .at(file, span, first)
                .note(format!("the cycle: {}", names.join(" -> ")))
                .note("predicates and concepts may not call themselves, directly or through others, so every tick does bounded work")
                .help("unfold the recursion into a fixed number of literals, or use a generator such as `landmark(S, L)`")
        };
        for (file, span, what) in edges {
            d = d.label(file, span, what);
        }
        diags.push(d);
    }
}
