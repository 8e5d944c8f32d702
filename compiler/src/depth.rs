//! Static nesting depth: reject programs the interpreter would abandon as nested too deeply.
//!
//! The interpreter ([`crate::interp`]) counts one level for every TRP, concept and predicate
//! call, every `not` and every generator, and abandons a tick past [`MAX_DEPTH`] levels. The
//! checker has already proved the program non-recursive, so the deepest nesting of every TRP is
//! a fixed number: this module computes it on the lowered IR, exactly as the interpreter counts
//! (a predicate call or a `landmark` generator stays open while the rest of its condition runs,
//! because later literals are tried for each of its solutions), and reports each TRP that would
//! exceed the limit with the chain of calls that does.
//!
//! Iterative (a topological order of the call graph), so a chain of 200 000 predicates cannot
//! overflow the stack.

use crate::codes;
use crate::diagnostics::Diagnostic;
use crate::interp::MAX_DEPTH;
use crate::ir::{ActionTarget, Cond, MemoCall, Op, Program, RuleKind};
use crate::load::Loaded;
use crate::symbols::{DefKind, Symbols};

/// A TRP, concept or predicate of the IR, as one index: TRPs first, then concepts, then
/// predicates.
type Node = usize;

/// What one definition costs in nesting levels.
#[derive(Debug, Clone, Copy, Default)]
struct Cost {
    /// The deepest level reached while it runs, its own level included.
    peak: u64,
    /// For a predicate: the levels still open when its solution is handed to the rest of the
    /// caller's condition (its own level plus its clause's open generators and calls).
    open: u64,
    /// The callee on the deepest path, if the deepest point is inside one.
    via: Option<Node>,
}

struct Nodes<'p> {
    program: &'p Program,
    concepts: usize,
    preds: usize,
}

impl Nodes<'_> {
    fn trp(&self, i: u32) -> Node {
        i as usize
    }
    fn concept(&self, i: u32) -> Node {
        self.program.trps.len() + i as usize
    }
    fn pred(&self, i: u32) -> Node {
        self.program.trps.len() + self.concepts + i as usize
    }
    fn len(&self) -> usize {
        self.program.trps.len() + self.concepts + self.preds
    }

    /// The conditions of a node (with the TRP it delegates to, per rule).
    fn conds(&self, node: Node) -> Vec<(&Cond, Option<Node>)> {
        let t = self.program.trps.len();
        if let Some(trp) = self.program.trps.get(node) {
            return trp
                .rules
                .iter()
                .map(|r| {
                    let to = match &r.kind {
                        RuleKind::Action(ActionTarget::Trp { trp, .. }) => Some(self.trp(trp.0)),
                        _ => None,
                    };
                    (&r.cond, to)
                })
                .collect();
        }
        if let Some(c) = node
            .checked_sub(t)
            .and_then(|i| self.program.concepts.get(i))
        {
            return c.rules.iter().map(|r| (&r.cond, None)).collect();
        }
        if let Some(p) = node
            .checked_sub(t + self.concepts)
            .and_then(|i| self.program.preds.get(i))
        {
            return p.clauses.iter().map(|c| (&c.body, None)).collect();
        }
        Vec::new()
    }

    fn name(&self, node: Node) -> &str {
        let t = self.program.trps.len();
        if let Some(trp) = self.program.trps.get(node) {
            return &trp.name;
        }
        if let Some(c) = node
            .checked_sub(t)
            .and_then(|i| self.program.concepts.get(i))
        {
            return &c.name;
        }
        node.checked_sub(t + self.concepts)
            .and_then(|i| self.program.preds.get(i))
            .map_or("?", |p| p.name.as_str())
    }

    /// The node an op calls (through a memo slot too).
    fn callee(&self, op: &Op) -> Option<Node> {
        match op {
            Op::EvalConcept { concept, .. } => Some(self.concept(concept.0)),
            Op::EvalTrp { trp, .. } => Some(self.trp(trp.0)),
            Op::CallPred { pred, .. } => Some(self.pred(pred.0)),
            Op::Memo { slot, .. } => match self.program.memo_slot(*slot).map(|s| &s.call) {
                Some(MemoCall::Concept { concept, .. }) => Some(self.concept(concept.0)),
                Some(MemoCall::Trp { trp, .. }) => Some(self.trp(trp.0)),
                _ => None,
            },
            _ => None,
        }
    }

    /// Every node a condition calls, `not`s included.
    fn callees(&self, cond: &Cond, out: &mut Vec<Node>) {
        for op in &cond.ops {
            if let Op::Not(inner) = op {
                self.callees(inner, out);
            } else if let Some(n) = self.callee(op) {
                out.push(n);
            }
        }
    }
}

/// The deepest level reached while `cond` runs and the levels open when it succeeds, both
/// relative to where it starts, with the callee on the deepest path.
fn cond_cost(nodes: &Nodes<'_>, costs: &[Cost], cond: &Cond) -> Cost {
    let mut cur = 0u64;
    let mut best = Cost::default();
    let consider = |best: &mut Cost, level: u64, via: Option<Node>| {
        if level > best.peak {
            best.peak = level;
            best.via = via;
        }
    };
    for op in &cond.ops {
        match op {
            Op::ForEachLandmark { .. } => {
                cur = cur.saturating_add(1);
                consider(&mut best, cur, None);
            }
            Op::Not(inner) => {
                let c = cond_cost(nodes, costs, inner);
                consider(
                    &mut best,
                    cur.saturating_add(1).saturating_add(c.peak),
                    c.via,
                );
            }
            Op::CallPred { .. } => {
                let Some(n) = nodes.callee(op) else { continue };
                let c = costs.get(n).copied().unwrap_or_default();
                consider(&mut best, cur.saturating_add(c.peak), Some(n));
                cur = cur.saturating_add(c.open);
            }
            _ => {
                if let Some(n) = nodes.callee(op) {
                    let c = costs.get(n).copied().unwrap_or_default();
                    consider(&mut best, cur.saturating_add(c.peak), Some(n));
                }
            }
        }
    }
    if cur > best.peak {
        best.peak = cur;
        best.via = None;
    }
    best.open = cur;
    best
}

/// Every node in an order where callees come before their callers (a cycle, which the checker
/// rejects before lowering, is cut where it is found).
fn callees_first(nodes: &Nodes<'_>) -> Vec<Node> {
    let n = nodes.len();
    let mut succ: Vec<Vec<Node>> = vec![Vec::new(); n];
    for (node, s) in succ.iter_mut().enumerate() {
        for (cond, to) in nodes.conds(node) {
            nodes.callees(cond, s);
            s.extend(to);
        }
    }
    // 0 new, 1 on the stack, 2 done
    let mut mark = vec![0u8; n];
    let mut order = Vec::with_capacity(n);
    for start in 0..n {
        if mark[start] != 0 {
            continue;
        }
        mark[start] = 1;
        let mut stack: Vec<(Node, usize)> = vec![(start, 0)];
        while let Some(&mut (v, ref mut pos)) = stack.last_mut() {
            if let Some(&w) = succ[v].get(*pos) {
                *pos += 1;
                if w < n && mark[w] == 0 {
                    mark[w] = 1;
                    stack.push((w, 0));
                }
            } else {
                mark[v] = 2;
                order.push(v);
                stack.pop();
            }
        }
    }
    order
}

fn costs(nodes: &Nodes<'_>) -> Vec<Cost> {
    let mut costs = vec![Cost::default(); nodes.len()];
    for node in callees_first(nodes) {
        let mut cost = Cost::default();
        for (cond, to) in nodes.conds(node) {
            let mut c = cond_cost(nodes, &costs, cond);
            if let Some(t) = to {
                let d = costs.get(t).copied().unwrap_or_default();
                if d.peak > c.peak {
                    c.peak = d.peak;
                    c.via = Some(t);
                }
            }
            if c.peak > cost.peak {
                cost.peak = c.peak;
                cost.via = c.via;
            }
            cost.open = cost.open.max(c.open);
        }
        // The node's own level.
        cost.peak = cost.peak.saturating_add(1);
        cost.open = cost.open.saturating_add(1);
        costs[node] = cost;
    }
    costs
}

/// The deepest nesting each TRP of `program` reaches when it is ticked (1 for a TRP whose rules
/// call nothing), by TRP index.
pub fn trp_depths(program: &Program) -> Vec<u64> {
    let nodes = Nodes {
        program,
        concepts: program.concepts.len(),
        preds: program.preds.len(),
    };
    let costs = costs(&nodes);
    (0..program.trps.len()).map(|t| costs[t].peak).collect()
}

/// The longest chain of fired rules a tick of each TRP records (1 for a TRP that delegates to
/// no other), by TRP index: the depth of the delegation hierarchy below it, never more than
/// [`MAX_DEPTH`]. The interpreter sizes a [`trp_runtime::Decision`]'s chain from it, so a tick
/// never grows the chain.
pub fn chain_depths(program: &Program) -> Vec<u64> {
    let nodes = Nodes {
        program,
        concepts: program.concepts.len(),
        preds: program.preds.len(),
    };
    let trps = program.trps.len();
    let mut depth = vec![0u64; trps];
    // Callees first, so a delegate's depth is known before its delegators'. (A cycle, which
    // the checker rejects, would only make a depth an underestimate: the chain then grows.)
    for node in callees_first(&nodes).into_iter().filter(|&n| n < trps) {
        let below = program.trps[node]
            .rules
            .iter()
            .filter_map(|r| match &r.kind {
                RuleKind::Action(ActionTarget::Trp { trp, .. }) => {
                    depth.get(trp.0 as usize).copied()
                }
                _ => None,
            })
            .max()
            .unwrap_or(0);
        depth[node] = below.saturating_add(1).min(u64::from(MAX_DEPTH));
    }
    depth
}

/// Names shown at most in a chain: the first and last few.
const CHAIN_SHOWN: usize = 12;

/// Report every TRP whose ticks would nest deeper than [`MAX_DEPTH`]; true if any does.
pub fn check(
    loaded: &Loaded,
    symbols: &Symbols,
    program: &Program,
    diags: &mut Vec<Diagnostic>,
) -> bool {
    let nodes = Nodes {
        program,
        concepts: program.concepts.len(),
        preds: program.preds.len(),
    };
    let costs = costs(&nodes);
    let limit = u64::from(MAX_DEPTH);
    // Where each TRP is defined, in the order lowering numbered them.
    let trp_defs: Vec<_> = symbols
        .ids()
        .map(|id| symbols.def(id))
        .filter(|d| d.kind == DefKind::Trp)
        .collect();
    let mut found = false;
    for (t, trp) in program.trps.iter().enumerate() {
        let depth = costs[t].peak;
        if depth <= limit {
            continue;
        }
        found = true;
        let mut chain = vec![t];
        let mut through_other = false;
        let mut cur = t;
        while let Some(next) = costs.get(cur).and_then(|c| c.via) {
            if chain.len() > nodes.len() {
                break;
            }
            if next < program.trps.len() && next != t && costs[next].peak > limit {
                through_other = true;
                break;
            }
            chain.push(next);
            cur = next;
        }
        // The TRP it reaches is reported itself; fixing that fixes this one.
        if through_other {
            continue;
        }
        let names: Vec<String> = chain
            .iter()
            .map(|&n| format!("`{}`", nodes.name(n)))
            .collect();
        let shown = if names.len() > CHAIN_SHOWN {
            let head = &names[..CHAIN_SHOWN / 2];
            let tail = &names[names.len() - CHAIN_SHOWN / 2..];
            format!(
                "{} -> ... ({} more) -> {}",
                head.join(" -> "),
                names.len() - CHAIN_SHOWN,
                tail.join(" -> ")
            )
        } else {
            names.join(" -> ")
        };
        let mut d = Diagnostic::error(
            codes::TOO_DEEP,
            format!(
                "ticking `{}` nests calls {depth} levels deep; the interpreter allows {limit}",
                trp.name
            ),
        );
        if let Some(def) = trp_defs.get(t).filter(|d| d.name == trp.name) {
            let file = loaded.modules[def.module].file;
            d = d.at(file, def.span, format!("{depth} levels deep when ticked"));
        } else {
            d = d.note(format!("in {}:{}", trp.source.file, trp.source.line));
        }
        diags.push(
            d.note(format!("the deepest path: {shown}"))
                .note("every call of a TRP, concept or predicate, every `not` and every generator (`landmark(S, L)`) is one level, and a predicate call or generator stays open while the rest of its condition runs")
                .help("flatten the chain: let a predicate test several literals itself instead of calling the next one, or split a long condition into concepts"),
        );
    }
    found
}

#[cfg(test)]
mod tests {
    use crate::{compile_source, MessageFormat};

    fn chain(n: usize) -> String {
        let mut s = String::from("use nav::State;\n");
        for i in 0..n {
            s.push_str(&format!(
                "pred p{i}(X: State) {{ p{i}(X) :- p{}(X). }}\n",
                i + 1
            ));
        }
        s.push_str(&format!("pred p{n}(X: State) {{ p{n}(_). }}\n"));
        s.push_str("trp a(S: State) -> Action { stop :- p0(S). go_fwd. }\n");
        s
    }

    fn depth_of(src: &str, trp: &str) -> u64 {
        let c = compile_source("d.trp", src);
        let p = c
            .program
            .as_ref()
            .unwrap_or_else(|| panic!("{}", c.render(false, MessageFormat::Human)));
        let t = p.trp_by_name(trp).expect("trp");
        super::trp_depths(p)[t.0 as usize]
    }

    #[test]
    fn a_chain_within_the_limit_compiles_and_counts_every_level() {
        // a (1) -> p0 (2) -> ... -> p100 (102)
        assert_eq!(depth_of(&chain(100), "a"), 102);
    }

    #[test]
    fn a_chain_past_the_limit_is_an_error_naming_the_chain() {
        let c = compile_source("d.trp", &chain(300));
        assert!(c.program.is_none());
        let text = c.render(false, MessageFormat::Human);
        assert!(text.contains("error[E0133]"), "{text}");
        assert!(text.contains("302 levels deep"), "{text}");
        assert!(text.contains("`a` -> `p0` -> `p1`"), "{text}");
        assert!(text.contains("-> `p300`"), "{text}");
    }

    #[test]
    fn sequential_predicate_calls_stay_open() {
        let mut s = String::from("use nav::State;\npred q(X: State) { q(_). }\n");
        s.push_str("trp a(S: State) -> Action { stop :- ");
        s.push_str(&["q(S)"; 10].join(", "));
        s.push_str(". go_fwd. }\n");
        // a (1), then ten calls of q, each still open when the next starts.
        assert_eq!(depth_of(&s, "a"), 11);
    }

    /// Tick `trp` once on an empty state: whether the interpreter faulted.
    fn faults(src: &str, trp: &str) -> Option<crate::interp::Fault> {
        use trp_runtime::Controller;
        let c = compile_source("d.trp", src);
        let p = c.program.expect("compiles");
        let t = p.trp_by_name(trp).expect("trp");
        let mut i = crate::interp::Interpreter::new(std::sync::Arc::new(p), t).expect("interp");
        let state: trp_runtime::State = serde_json::from_str(
            r#"{"robot":{"x":0,"y":0,"theta":0},"goal":{"x":1,"y":0},"landmarks":[{"kind":"corner","dist":1,"angle":0,"attr":0}],"rear":false}"#,
        )
        .expect("state");
        i.tick(&state);
        i.fault()
    }

    #[test]
    fn the_count_agrees_with_the_interpreter_at_the_limit() {
        // Exactly 128 levels: accepted, and the interpreter does not fault.
        assert_eq!(depth_of(&chain(126), "a"), 128);
        assert_eq!(faults(&chain(126), "a"), None);
        let mixed = |n: usize| {
            let mut s =
                String::from("use nav::{State, landmark, Landmark};\npred q(X: State) { q(_). }\n");
            s.push_str("trp a(S: State) -> Action { stop :- landmark(S, L), not q(S), ");
            s.push_str(&vec!["q(S)"; n].join(", "));
            s.push_str(". go_fwd. }\n");
            s
        };
        // a 1, landmark 1, the calls of q n: `not q(S)` reaches 3 levels and closes again.
        assert_eq!(depth_of(&mixed(126), "a"), 128);
        assert_eq!(faults(&mixed(126), "a"), None);
        let c = compile_source("d.trp", &mixed(127));
        assert!(
            c.program.is_none(),
            "{}",
            c.render(false, MessageFormat::Human)
        );
        assert!(compile_source("d.trp", &chain(127)).program.is_none());
    }

    #[test]
    fn a_long_chain_does_not_overflow_the_checker() {
        let c = compile_source("d.trp", &chain(20_000));
        assert_eq!(c.error_count(), 1);
    }
}
