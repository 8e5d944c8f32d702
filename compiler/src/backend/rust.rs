//! The Rust code generator: the typed IR as static Rust over `trp_runtime`.
//!
//! A [`Visitor`] over [`walk`]: each definition becomes one function (`trpN_name`,
//! `conceptN_name`, `predN_name`), each memo slot a function reading a per-tick slot. Inside a
//! body, ops become statements in evaluation order, exactly as the interpreter runs them:
//!
//! * a deterministic op is a `let .. else` or an `if` that jumps to the *failure target*
//!   (the innermost generator's `continue`, or the end of the rule's block);
//! * `landmark(S, L)` is a `for` over the state's landmarks whose body is the rest of the
//!   condition (early exit on the first solution);
//! * a predicate call passes the rest of the condition to the predicate's function as a
//!   closure called once per solution (`k`), monomorphised, so backtracking into the
//!   predicate's clauses and their generators is plain control flow with no heap;
//! * `not (..)` is a labelled block setting a flag when its inside holds.
//!
//! Registers are typed locals (`f64`, `Landmark`, a generated enum, ...); registers of type
//! `State` disappear (there is one state per tick, `s`). Every op first counts a step against
//! the interpreter's [`MAX_STEPS`] budget, in the interpreter's order, so both give up on the
//! same states. Every function is generic over `const B: bool` (`Cx<B>`): `decide` runs the
//! counting copy (`true`) only on states where the tick's static step bound
//! ([`super::budget`]) does not fit the budget; elsewhere no fault of the budget is possible
//! and the copy that counts nothing runs. Nesting needs no run-time check: [`crate::depth`]
//! has already bounded it.

use super::names::{camel, f64_lit, snake, str_lit};
use super::BackendError;
use crate::interp::MAX_STEPS;
use crate::ir::visit::{walk, Body, Def, OpFold, Visitor};
use crate::ir::{
    ActionTarget, CmpOp, ConceptId, Cond, MemoCall, MemoId, Op, Operand, Param, PredId, PredMode,
    Program, Reg, RegType, RuleKind, Source, TrpId, Value,
};
use std::fmt::Write as _;
use trp_runtime::nav::Builtin;
use trp_runtime::{Action, LandmarkKind};

/// The path under which the generated code names the runtime crate.
const RT: &str = "::trp_runtime";

/// Chains up to this long are copied out of `decide` whole (then cut to their length).
const SHORT_CHAIN: u64 = 8;

/// Chains up to this long are written at constant indices (see [`Gen::prelude`]).
const CONSTANT_CHAIN: u64 = 4;

/// A TRP, concept or memo slot whose code, with everything it calls inlined, takes at most
/// this many ops (each call site counted) is marked `#[inline(always)]`: a small hierarchy
/// becomes one function per tickable TRP, whose memo state and calls the optimiser sees
/// through. Larger ones stay calls, so code grows by at most this much per call site.
const INLINE_OPS: u64 = 256;

/// Generate the module body (items only; the caller adds the header and formats).
pub fn items(program: &Program) -> Result<String, BackendError> {
    let mut g = Gen {
        p: program,
        out: String::new(),
        error: None,
        helpers: std::collections::BTreeSet::new(),
        bound_uses: std::collections::BTreeSet::new(),
        replays: std::collections::BTreeSet::new(),
        replay_of: Vec::new(),
        cx_at: 0,
        reach: Reach::default(),
    };
    g.reach = reachable(program);
    g.replay_of = replay_slots(program, &g.reach);
    g.prelude()?;
    walk(program, &mut g);
    if let Some(e) = g.error {
        return Err(e);
    }
    // `Cx` holds what the bodies turned out to need (the bounds of some slots): written last,
    // in its place after the prelude's enums.
    let cx = g.cx_items()?;
    g.out.insert_str(g.cx_at, &cx);
    g.memo_fns()?;
    if !g.bound_uses.is_empty() {
        g.out.push_str(BOUNDED_ITEM);
    }
    for (name, text) in HELPERS {
        if g.helpers.contains(name) {
            g.out.push_str(text);
        }
    }
    Ok(g.out)
}

struct Gen<'p> {
    p: &'p Program,
    out: String,
    error: Option<BackendError>,
    /// The comparison helpers some body calls.
    helpers: std::collections::BTreeSet<&'static str>,
    /// The bounded comparisons some body makes: (memo slot, helper), see [`bounded_regs`].
    bound_uses: std::collections::BTreeSet<(usize, &'static str)>,
    /// The TRP memo slots whose firings and steps a delegation replays (see [`replay_slots`]).
    replays: std::collections::BTreeSet<usize>,
    /// By TRP: the reachable memo slot of that TRP on the state, if any.
    replay_of: Vec<Option<usize>>,
    /// Where in `out` the per-tick context `Cx` goes.
    cx_at: usize,
    /// What a tick can reach; nothing else is generated (it would be dead code).
    reach: Reach,
}

/// Definitions and memo slots reachable from the tickable TRPs.
#[derive(Default)]
struct Reach {
    trps: Vec<bool>,
    concepts: Vec<bool>,
    preds: Vec<bool>,
    memos: Vec<bool>,
    /// The nodes whose function is `#[inline(always)]` (see [`INLINE_OPS`]).
    inline: std::collections::BTreeSet<Node>,
}

/// A node of the call graph.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Node {
    Trp(usize),
    Concept(usize),
    Pred(usize),
    Memo(usize),
}

/// The call graph's edges, collected by one [`walk`].
struct Edges {
    current: Option<Node>,
    edges: Vec<(Node, Node)>,
    /// Ops per definition, for the inlined sizes.
    ops: std::collections::BTreeMap<Node, u64>,
}

impl Visitor for Edges {
    fn enter_def(&mut self, def: Def<'_>) {
        self.current = Some(match def {
            Def::Trp(id, _) => Node::Trp(id.0 as usize),
            Def::Concept(id, _) => Node::Concept(id.0 as usize),
            Def::Pred(id, _) => Node::Pred(id.0 as usize),
        });
    }

    fn enter_body(&mut self, body: &Body<'_>) {
        if let (Some(from), Body::TrpRule { rule, .. }) = (self.current, body) {
            if let RuleKind::Action(ActionTarget::Trp { trp, .. }) = &rule.kind {
                self.edges.push((from, Node::Trp(trp.0 as usize)));
            }
        }
    }

    fn op(&mut self, _body: &Body<'_>, _index: usize, op: &Op) {
        let Some(from) = self.current else { return };
        *self.ops.entry(from).or_insert(0) += 1;
        let to = match op {
            Op::EvalConcept { concept, .. } => Node::Concept(concept.0 as usize),
            Op::EvalTrp { trp, .. } => Node::Trp(trp.0 as usize),
            Op::CallPred { pred, .. } => Node::Pred(pred.0 as usize),
            Op::Memo { slot, .. } => Node::Memo(slot.0 as usize),
            _ => return,
        };
        self.edges.push((from, to));
    }
}

fn reachable(p: &Program) -> Reach {
    let mut e = Edges {
        current: None,
        edges: Vec::new(),
        ops: std::collections::BTreeMap::new(),
    };
    walk(p, &mut e);
    for (i, slot) in p.memo_slots.iter().enumerate() {
        match &slot.call {
            MemoCall::Concept { concept, .. } => e
                .edges
                .push((Node::Memo(i), Node::Concept(concept.0 as usize))),
            MemoCall::Trp { trp, .. } => e.edges.push((Node::Memo(i), Node::Trp(trp.0 as usize))),
            MemoCall::Builtin { .. } => {}
        }
    }
    e.edges.sort();
    let mut r = Reach {
        trps: vec![false; p.trps.len()],
        concepts: vec![false; p.concepts.len()],
        preds: vec![false; p.preds.len()],
        memos: vec![false; p.memo_slots.len()],
        inline: inline_nodes(&e),
    };
    let mut stack: Vec<Node> = (0..p.trps.len())
        .filter(|&i| p.trps[i].params.iter().all(|q| q.ty == RegType::State))
        .map(Node::Trp)
        .collect();
    while let Some(n) = stack.pop() {
        let seen = match n {
            Node::Trp(i) => r.trps.get_mut(i),
            Node::Concept(i) => r.concepts.get_mut(i),
            Node::Pred(i) => r.preds.get_mut(i),
            Node::Memo(i) => r.memos.get_mut(i),
        };
        match seen {
            Some(s) if !*s => *s = true,
            _ => continue,
        }
        let start = e.edges.partition_point(|(from, _)| *from < n);
        for (from, to) in e.edges.iter().skip(start) {
            if *from != n {
                break;
            }
            stack.push(*to);
        }
    }
    r
}

/// The TRPs, concepts and memo slots whose code with its callees inlined (one op each, one
/// per memo slot, each call site counted again) takes at most [`INLINE_OPS`] ops; never a
/// node on a cycle of calls (the checker rejects those; this does not rely on it).
/// `edges` must be sorted.
fn inline_nodes(e: &Edges) -> std::collections::BTreeSet<Node> {
    use std::collections::BTreeMap;
    /// The inlined size of `n`, saturating; `None` while `n` is being sized (a cycle).
    fn size(e: &Edges, n: Node, sizes: &mut BTreeMap<Node, Option<u64>>) -> u64 {
        match sizes.get(&n) {
            Some(Some(s)) => return *s,
            Some(None) => return u64::MAX,
            None => {}
        }
        sizes.insert(n, None);
        let mut total = 1 + e.ops.get(&n).copied().unwrap_or(0);
        let start = e.edges.partition_point(|(from, _)| *from < n);
        for (from, to) in e.edges.iter().skip(start) {
            if *from != n {
                break;
            }
            total = total.saturating_add(size(e, *to, sizes));
        }
        sizes.insert(n, Some(total));
        total
    }
    let mut sizes = BTreeMap::new();
    let nodes: std::collections::BTreeSet<Node> = e
        .edges
        .iter()
        .flat_map(|&(a, b)| [a, b])
        .chain(e.ops.keys().copied())
        .collect();
    nodes
        .into_iter()
        .filter(|&n| !matches!(n, Node::Pred(_)) && size(e, n, &mut sizes) <= INLINE_OPS)
        .collect()
}

/// `#[inline(always)]` for a node that [`inline_nodes`] chose, else nothing.
fn inline_attr(reach: &Reach, n: Node) -> &'static str {
    if reach.inline.contains(&n) {
        "#[inline(always)]\n"
    } else {
        ""
    }
}

fn bad(what: impl Into<String>) -> BackendError {
    BackendError::Unsupported(what.into())
}

/// The Rust type of an IR type; `None` for `State`, which is never stored.
fn rust_ty(p: &Program, ty: RegType) -> Option<String> {
    Some(match ty {
        RegType::State => return None,
        RegType::Landmark => format!("{RT}::Landmark"),
        RegType::Pose => format!("{RT}::Pose"),
        RegType::Point => format!("{RT}::Point"),
        RegType::Meters | RegType::Radians | RegType::Real => "f64".into(),
        RegType::Bool => "bool".into(),
        RegType::Action => format!("{RT}::Action"),
        RegType::LandmarkKind => format!("{RT}::LandmarkKind"),
        RegType::Enum(e) => enum_name(p, e.0 as usize),
    })
}

fn enum_name(p: &Program, i: usize) -> String {
    camel("E", i, p.enums.get(i).map_or("", |e| e.name.as_str()))
}

fn variant_name(p: &Program, e: usize, v: usize) -> String {
    let name = p
        .enums
        .get(e)
        .and_then(|e| e.variants.get(v))
        .map_or("", String::as_str);
    camel("V", v, name)
}

fn trp_fn(p: &Program, i: usize) -> String {
    snake("trp", i, p.trps.get(i).map_or("", |t| t.name.as_str()))
}

fn concept_fn(p: &Program, i: usize) -> String {
    snake(
        "concept",
        i,
        p.concepts.get(i).map_or("", |c| c.name.as_str()),
    )
}

fn pred_fn(p: &Program, i: usize) -> String {
    snake("pred", i, p.preds.get(i).map_or("", |c| c.name.as_str()))
}

fn action_path(a: Action) -> String {
    let v = match a {
        Action::GoFwd => "GoFwd",
        Action::GoBackward => "GoBackward",
        Action::TurnLeft => "TurnLeft",
        Action::TurnRight => "TurnRight",
        Action::Stop => "Stop",
        Action::Nil => "Nil",
    };
    format!("{RT}::Action::{v}")
}

fn kind_path(k: LandmarkKind) -> String {
    let v = match k {
        LandmarkKind::Left => "Left",
        LandmarkKind::Right => "Right",
        LandmarkKind::Corner => "Corner",
        LandmarkKind::Wall => "Wall",
        LandmarkKind::Obstacle => "Obstacle",
        LandmarkKind::Moving => "Moving",
    };
    format!("{RT}::LandmarkKind::{v}")
}

/// Some value of type `ty`, constant, for a memo slot's place before it is computed.
fn default_expr(p: &Program, ty: RegType) -> Result<String, BackendError> {
    let zero = f64_lit(0.0);
    Ok(match ty {
        RegType::State => return Err(bad("a shared subterm of type State")),
        RegType::Landmark => format!(
            "{RT}::Landmark {{ dist: {zero}, angle: {zero}, attr: {zero}, kind: {} }}",
            kind_path(LandmarkKind::Left)
        ),
        RegType::Pose => format!("{RT}::Pose {{ x: {zero}, y: {zero}, theta: {zero} }}"),
        RegType::Point => format!("{RT}::Point {{ x: {zero}, y: {zero} }}"),
        RegType::Meters | RegType::Radians | RegType::Real => zero,
        RegType::Bool => "false".into(),
        RegType::Action => action_path(Action::Stop),
        RegType::LandmarkKind => kind_path(LandmarkKind::Left),
        RegType::Enum(e) => {
            let i = e.0 as usize;
            if p.enums.get(i).is_none_or(|e| e.variants.is_empty()) {
                return Err(bad("a shared subterm of an enum without variants"));
            }
            format!("{}::{}", enum_name(p, i), variant_name(p, i, 0))
        }
    })
}

/// A constant as a Rust expression (`None` for the state, which is `s`).
fn const_expr(p: &Program, v: &Value) -> String {
    match v {
        Value::Num(n) => f64_lit(*n),
        Value::Bool(b) => b.to_string(),
        Value::Action(a) => action_path(*a),
        Value::Kind(k) => kind_path(*k),
        Value::Landmark(l) => format!(
            "{RT}::Landmark {{ dist: {}, angle: {}, attr: {}, kind: {} }}",
            f64_lit(l.dist),
            f64_lit(l.angle),
            f64_lit(l.attr),
            kind_path(l.kind)
        ),
        Value::Pose(q) => format!(
            "{RT}::Pose {{ x: {}, y: {}, theta: {} }}",
            f64_lit(q.x),
            f64_lit(q.y),
            f64_lit(q.theta)
        ),
        Value::Point(q) => format!("{RT}::Point {{ x: {}, y: {} }}", f64_lit(q.x), f64_lit(q.y)),
        Value::State => "s".into(),
        Value::Enum(e, i) => format!(
            "{}::{}",
            enum_name(p, e.0 as usize),
            variant_name(p, e.0 as usize, *i as usize)
        ),
    }
}

/// `#[doc = ".."]` lines for a definition: its documentation and where it came from.
fn doc_attr(lines: &[String]) -> String {
    lines
        .iter()
        .map(|l| format!("#[doc = {}]\n", str_lit(&format!(" {l}"))))
        .collect()
}

fn source_line(s: &Source) -> String {
    format!("`{}` ({}:{})", s.text, s.file, s.line)
}

/// A definition's documentation lines: its header, then each rule (or clause) numbered as in
/// the chain of fired rules, with where it is written.
fn def_docs<'a>(
    header: &Source,
    what: &str,
    parts: impl Iterator<Item = &'a Source>,
) -> Vec<String> {
    let mut docs = vec![source_line(header)];
    for (k, part) in parts.enumerate() {
        docs.push(format!("{what} {k}: {}", source_line(part)));
    }
    docs
}

/// A tuple type or pattern of `items` (`T` for one, `(A, B)` for more).
fn tuple(items: &[String]) -> String {
    match items {
        [one] => one.clone(),
        _ => format!("({})", items.join(", ")),
    }
}

impl Gen<'_> {
    fn prelude(&mut self) -> Result<(), BackendError> {
        let p = self.p;
        let mut o = String::new();
        let depths = crate::depth::chain_depths(p);
        let tickable: Vec<usize> = (0..p.trps.len())
            .filter(|&i| p.trps[i].params.iter().all(|q| q.ty == RegType::State))
            .collect();
        let cap = tickable
            .iter()
            .filter_map(|&i| depths.get(i).copied())
            .max()
            .unwrap_or(1)
            .max(1);
        let names: Vec<String> = p.trps.iter().map(|t| str_lit(&t.name)).collect();
        let n = p.trps.len();
        let _ = writeln!(
            o,
            "/// The TRPs by index, as in [`{RT}::Firing::trp`].\n\
             pub const TRP_NAMES: [&str; {n}] = [{}];",
            names.join(", ")
        );
        let rules: Vec<String> = p
            .trps
            .iter()
            .map(|t| {
                let each: Vec<String> = t
                    .rules
                    .iter()
                    .map(|r| {
                        format!(
                            "({}, {}, {})",
                            str_lit(&r.source.text),
                            str_lit(&r.source.file),
                            r.source.line
                        )
                    })
                    .collect();
                format!("&[{}]", each.join(", "))
            })
            .collect();
        let _ = writeln!(
            o,
            "/// Per TRP (as in [`TRP_NAMES`]), per rule (as in [`{RT}::Firing::rule`]): its source\n\
             /// text, file and line, to explain a decision.\n\
             pub const RULES: [&[(&str, &str, u32)]; {n}] = [{}];",
            rules.join(", ")
        );
        let _ = writeln!(
            o,
            "/// The longest chain of fired rules a tick records (from the program's delegation depth).\n\
             pub const CHAIN_CAPACITY: usize = {cap};\n\
             /// Most ops one tick evaluates before it gives up, as the interpreter's `MAX_STEPS`.\n\
             pub const MAX_STEPS: u64 = {MAX_STEPS};"
        );
        // A short chain is written at constant places only (a compare per slot), so that the
        // optimiser can keep a tick's chains, and the context holding them, in registers.
        let push = if cap <= CONSTANT_CHAIN {
            "for (k, slot) in self.buf.iter_mut().enumerate() {\n\
             if k == self.len { *slot = firing; }\n}\n\
             if self.len < CHAIN_CAPACITY { self.len += 1; }"
        } else {
            "if let Some(slot) = self.buf.get_mut(self.len) {\n*slot = firing;\nself.len += 1;\n}"
        };
        o.push_str(
            RUNTIME_ITEMS
                .replace("$RT", RT)
                .replace("$PUSH", push)
                .as_str(),
        );
        if self.reach.memos.iter().any(|&m| m) {
            o.push_str(SLOT_ITEMS);
        }
        // User enums.
        for (i, e) in p.enums.iter().enumerate() {
            let _ = writeln!(
                o,
                "{}#[derive(Debug, Clone, Copy, PartialEq, Eq)]\npub enum {} {{",
                doc_attr(&[format!("`enum {}`", e.name)]),
                enum_name(p, i)
            );
            for (v, name) in e.variants.iter().enumerate() {
                let _ = writeln!(
                    o,
                    "{}{},",
                    doc_attr(&[format!("`{name}`")]),
                    variant_name(p, i, v)
                );
            }
            o.push_str("}\n");
        }
        self.out.push_str(&o);
        self.cx_at = self.out.len();
        let mut o = String::new();
        // The entry point.
        let mut arms = String::new();
        let mut bounded = false;
        for &i in &tickable {
            // Where the tick's static step bound (see `budget`) fits the budget on this
            // state, a copy of the code that counts no steps.
            let bound = super::budget::tick_bound(p, crate::ir::TrpId(i as u32));
            if let Some(b) = bound {
                bounded = true;
                let coeffs: Vec<String> = b.0.iter().map(|c| format!("{c}")).collect();
                let _ = writeln!(
                    arms,
                    "{i} if fits(&[{}], n) => {}(&mut Cx::<false>::new(), s, Some(&mut chain)),",
                    coeffs.join(", "),
                    trp_fn(p, i)
                );
            }
            let _ = writeln!(
                arms,
                "{i} => {}(&mut Cx::<true>::new(), s, Some(&mut chain)),",
                trp_fn(p, i)
            );
        }
        let n = if bounded {
            "// The state's size, for the step bounds.\nlet n = s.landmarks.len() as u64;\n"
        } else {
            ""
        };
        // A short chain is copied whole and then cut to its length, the same pushes on every
        // tick (a loop to the length is a branch on the outcome); a long one only as far as
        // it goes. One push each: a call of `memcpy` costs more than these few firings, and
        // a wider copy would stall on the narrow stores that wrote them.
        let copy = if cap <= SHORT_CHAIN {
            "// Every slot, then the length: no branch on how many rules fired.\n\
             for &firing in &chain.buf { out.chain.push(firing); }\n\
             out.chain.truncate(chain.len);\n"
        } else {
            "for &firing in chain.buf.iter().take(chain.len) { out.chain.push(firing); }\n"
        };
        let _ = writeln!(
            o,
            "/// Tick TRP number `trp` (an index into [`TRP_NAMES`]) on `s` into `out`: the action,\n\
             /// the chain of fired rules, and `no_rule` (then the action is `stop`) when no rule applies,\n\
             /// when `trp` cannot be ticked (unknown, or a parameter other than the state), or when the\n\
             /// tick gives up (the returned fault). Allocates nothing once `out.chain` has room for\n\
             /// [`CHAIN_CAPACITY`] firings.\n\
             pub fn decide(trp: u32, s: &{RT}::State, out: &mut {RT}::Decision) -> Result<(), Fault> {{\n\
             {n}let mut chain = Chain::new();\n\
             let result = match trp {{\n{arms}_ => Ok(None),\n}};\n\
             out.chain.clear();\n\
             {copy}\
             match result {{\n\
             Ok(Some(action)) => {{ out.action = action; out.no_rule = false; Ok(()) }}\n\
             Ok(None) => {{ out.action = {RT}::Action::Stop; out.no_rule = true; Ok(()) }}\n\
             Err(fault) => {{ out.action = {RT}::Action::Stop; out.no_rule = true; Err(fault) }}\n\
             }}\n}}"
        );
        if bounded {
            let _ = writeln!(
                o,
                "/// Whether a tick whose steps are at most `bound` (a polynomial in the number of\n\
                 /// landmarks, lowest power first) on a state of `n` landmarks fits [`MAX_STEPS`].\n\
                 fn fits(bound: &[u64], n: u64) -> bool {{\n\
                 bound.iter().rev().fold(0u64, |acc, &c| acc.saturating_mul(n).saturating_add(c)) <= MAX_STEPS\n}}"
            );
        }
        let tick_list: Vec<String> = tickable.iter().map(|i| i.to_string()).collect();
        let _ = writeln!(
            o,
            "/// The TRPs [`decide`] can tick: those whose every parameter is the state.\n\
             pub const TICKABLE: [u32; {}] = [{}];",
            tickable.len(),
            tick_list.join(", ")
        );
        self.out.push_str(&o);
        Ok(())
    }

    /// The per-tick context: the step count, one slot per shared subterm, and the bounds of
    /// the slots that bodies compare with constants only.
    fn cx_items(&self) -> Result<String, BackendError> {
        let p = self.p;
        let mut o = String::new();
        o.push_str("/// What one tick keeps: its step count and the shared subterms computed so far. `B`: the\n/// tick counts steps against [`MAX_STEPS`]; `false` where [`decide`] proved the budget cannot\n/// be reached on the state (then nothing reads the count).\nstruct Cx<const B: bool> {\n    steps: u64,\n");
        let mut init = String::from("steps: 0,");
        if !self.replays.is_empty() {
            o.push_str("    inner: u64,\n");
            init.push_str(" inner: 0,");
        }
        for (i, _) in p.memo_slots.iter().enumerate() {
            if !self.reach.memos.get(i).copied().unwrap_or(false) {
                continue;
            }
            let tys = self.memo_types(i)?;
            let defaults = self.memo_defaults(i)?;
            let _ = writeln!(o, "    s{i}: u8,\n    m{i}: {},", tuple_or_unit(&tys));
            let _ = write!(init, " s{i}: UNSET, m{i}: {},", tuple_or_unit(&defaults));
            if self.bound_uses.iter().any(|&(slot, _)| slot == i) {
                let _ = writeln!(o, "    g{i}: (f64, f64),");
                let _ = write!(init, " g{i}: (0.0, 0.0),");
            }
            if self.replays.contains(&i) {
                let _ = writeln!(o, "    c{i}: Chain,\n    d{i}: u64,");
                let _ = write!(init, " c{i}: Chain::new(), d{i}: 0,");
            }
        }
        o.push_str("}\n");
        // The bodies are written by now: `tally` only where a loop counts without testing.
        let tally = if self.out.contains("cx.tally();") {
            "/// One step known to fit the budget (nothing when not counting).\n\
             #[inline(always)]\n    fn tally(&mut self) {\n if B { self.steps += 1; }\n}\n"
        } else {
            ""
        };
        let _ = writeln!(
            o,
            "impl<const B: bool> Cx<B> {{\n    const fn new() -> Self {{ Cx {{ {init} }} }}\n\
             /// One step, failing past the budget (nothing when not counting).\n\
             #[inline(always)]\n    fn step(&mut self) -> Result<(), Fault> {{\n\
             if B {{\n self.steps += 1;\n if self.steps > MAX_STEPS {{ return Err(Fault::TooManySteps); }}\n}}\nOk(())\n}}\n{tally}}}"
        );
        Ok(o)
    }

    fn memo_types(&self, slot: usize) -> Result<Vec<String>, BackendError> {
        let p = self.p;
        let op = Op::Memo {
            slot: crate::ir::MemoId(slot as u32),
            outputs: Vec::new(),
        };
        let types = p
            .op_types(&op)
            .ok_or_else(|| bad(format!("memo slot {slot} names something missing")))?;
        types
            .writes
            .iter()
            .map(|t| rust_ty(p, *t).ok_or_else(|| bad("a shared subterm of type State")))
            .collect()
    }

    /// A value of each output type of memo slot `slot`, for its place in `Cx` before it is
    /// computed (never read then: its state byte says so).
    fn memo_defaults(&self, slot: usize) -> Result<Vec<String>, BackendError> {
        let p = self.p;
        let op = Op::Memo {
            slot: crate::ir::MemoId(slot as u32),
            outputs: Vec::new(),
        };
        let types = p
            .op_types(&op)
            .ok_or_else(|| bad(format!("memo slot {slot} names something missing")))?;
        types.writes.iter().map(|t| default_expr(p, *t)).collect()
    }

    fn memo_fns(&mut self) -> Result<(), BackendError> {
        let p = self.p;
        for (i, slot) in p.memo_slots.iter().enumerate() {
            if !self.reach.memos.get(i).copied().unwrap_or(false) {
                continue;
            }
            let tys = self.memo_types(i)?;
            let ty = tuple_or_unit(&tys);
            // A test's slot holds `()`: name the value, not the (unit) field.
            let ready = if tys.is_empty() {
                "()".to_string()
            } else {
                format!("cx.m{i}")
            };
            let compute = match &slot.call {
                MemoCall::Builtin { builtin, inputs } => {
                    let ins: Vec<String> = inputs.iter().map(|v| const_expr(p, v)).collect();
                    let call = builtin_expr(*builtin, &ins)?;
                    match call {
                        BuiltinExpr::Option(e) => e,
                        BuiltinExpr::Test(e) => format!("({e}).then_some(())"),
                        BuiltinExpr::Value(e) => format!("Some({e})"),
                    }
                }
                MemoCall::Concept { concept, args } => {
                    let c = p
                        .concept(*concept)
                        .ok_or_else(|| bad("memo of a missing concept"))?;
                    let args = call_args(
                        p,
                        c.params.iter().map(|q| q.ty),
                        args.iter().map(|v| const_expr(p, v)),
                    );
                    format!("{}(cx, s{args})?", concept_fn(p, concept.0 as usize))
                }
                MemoCall::Trp { trp, args } => {
                    let t = p.trp(*trp).ok_or_else(|| bad("memo of a missing TRP"))?;
                    let args = call_args(
                        p,
                        t.params.iter().map(|q| q.ty),
                        args.iter().map(|v| const_expr(p, v)),
                    );
                    let chain = if self.replays.contains(&i) {
                        "Some(&mut chain)"
                    } else {
                        "None"
                    };
                    format!("{}(cx, s, {chain}{args})?", trp_fn(p, trp.0 as usize))
                }
            };
            // With replays, each slot that counts steps keeps `inner` (the steps spent in
            // subterms, outermost ones only) and a replayed slot its firings and the steps a
            // second run would take: this run's less those of the subterms it computed first.
            // The firings are copied one by one, as they were pushed: a wider copy would read
            // across several recent stores and stall.
            let counts = !self.replays.is_empty() && !matches!(slot.call, MemoCall::Builtin { .. });
            let compute = if self.replays.contains(&i) {
                format!(
                    "{{\nlet (s0, i0) = (cx.steps, cx.inner);\nlet mut chain = Chain::new();\n\
                     let v = {compute};\n\
                     if B {{\n\
                     cx.d{i} = (cx.steps - s0).saturating_sub(cx.inner.saturating_sub(i0));\n\
                     cx.inner = i0 + (cx.steps - s0);\n}}\n\
                     cx.c{i}.len = 0;\ncx.c{i}.extend(&chain);\nv\n}}"
                )
            } else if counts {
                format!(
                    "{{\nlet (s0, i0) = (cx.steps, cx.inner);\nlet v = {compute};\n\
                     if B {{ cx.inner = i0 + (cx.steps - s0); }}\nv\n}}"
                )
            } else {
                compute
            };
            // The ready case is a byte test inlined at each use; the rest is out of line
            // unless the slot's code is small.
            let inline = inline_attr(&self.reach, Node::Memo(i));
            let _ = writeln!(
                self.out,
                "/// Shared subterm {i}, computed at most once per tick.\n\
                 #[inline(always)]\n\
                 fn memo{i}<const B: bool>(cx: &mut Cx<B>, s: &{RT}::State) -> Result<Option<{ty}>, Fault> {{\n\
                 if cx.s{i} == READY {{ Ok(Some({ready})) }} else {{ memo{i}_compute(cx, s) }}\n}}\n\
                 /// Shared subterm {i} when not computed yet (or failed, or being computed).\n\
                 {inline}fn memo{i}_compute<const B: bool>(cx: &mut Cx<B>, s: &{RT}::State) -> Result<Option<{ty}>, Fault> {{\n\
                 match cx.s{i} {{\n\
                 FAILED => return Ok(None),\n\
                 BUSY => return Err(Fault::MemoCycle),\n\
                 _ => {{}}\n}}\n\
                 cx.s{i} = BUSY;\n\
                 let v = {compute};\n\
                 match v {{ Some(v) => {{ cx.m{i} = v; cx.s{i} = READY; }} None => cx.s{i} = FAILED }}\n\
                 Ok(v)\n}}"
            );
            self.bounded_fns(i);
            if self.replays.contains(&i) {
                let (trp, ty) = match &slot.call {
                    MemoCall::Trp { trp, .. } => (trp_fn(p, trp.0 as usize), tuple_or_unit(&tys)),
                    _ => return Err(bad("a replay of a memo slot that is not a TRP")),
                };
                let _ = writeln!(
                    self.out,
                    "/// A delegation to `{trp}` on the state: when shared subterm {i} (the same\n\
                     /// call) is known, its firings and its steps replayed, the same as running it\n\
                     /// again (it would read only known subterms) unless that would pass\n\
                     /// [`MAX_STEPS`]; else run.\n\
                     #[inline(always)]\n\
                     fn memo{i}_delegate<const B: bool>(cx: &mut Cx<B>, s: &{RT}::State, chain: Option<&mut Chain>) -> Result<Option<{ty}>, Fault> {{\n\
                     let known = cx.s{i} == READY || cx.s{i} == FAILED;\n\
                     if known && (!B || cx.steps <= MAX_STEPS.saturating_sub(cx.d{i})) {{\n\
                     if B {{ cx.steps += cx.d{i}; }}\n\
                     if let Some(c) = chain {{ c.extend(&cx.c{i}); }}\n\
                     return Ok(if cx.s{i} == READY {{ Some(cx.m{i}) }} else {{ None }});\n}}\n\
                     {trp}(cx, s, chain)\n}}"
                );
            }
        }
        if !self.replays.is_empty() {
            self.out.push_str(
                "impl Chain {\n    /// Append `other`'s firings (as many as fit, as pushing them would).\n    #[inline(always)]\n    fn extend(&mut self, other: &Chain) {\n        for &f in other.buf.iter().take(other.len) {\n            self.push(f);\n        }\n    }\n}\n",
            );
        }
        Ok(())
    }

    /// For a `goal_angle` slot that bodies compare with constants only (see [`bounded_regs`]):
    /// its bounds, computed once per tick without `atan2`, and one function per comparison
    /// made, which tests the bounds and computes the angle only when they do not decide.
    fn bounded_fns(&mut self, i: usize) {
        let ops: Vec<&'static str> = self
            .bound_uses
            .iter()
            .filter(|&&(slot, _)| slot == i)
            .map(|&(_, op)| op)
            .collect();
        if ops.is_empty() {
            return;
        }
        // A built-in's slot is never busy and has a value once bounded: the NaN of
        // `memo{i}_value` is never used.
        let _ = writeln!(
            self.out,
            "/// Shared subterm {i} (`goal_angle`) where it is only compared with constants: its\n\
             /// bounds, from [`{RT}::nav::goal_angle_bounds`], once per tick; `false` when it has\n\
             /// no value (no goal), as [`memo{i}`] would fail.\n\
             #[inline(always)]\n\
             fn memo{i}_bounded<const B: bool>(cx: &mut Cx<B>, s: &{RT}::State) -> bool {{\n\
             if cx.s{i} == UNSET {{\n\
             match {RT}::nav::goal_angle_bounds(s) {{ Some(b) => {{ cx.g{i} = b; cx.s{i} = BOUNDED; }} None => cx.s{i} = FAILED }}\n}}\n\
             cx.s{i} != FAILED\n}}\n\
             /// Shared subterm {i}'s value, once [`memo{i}_bounded`] found it has one (inlined,\n\
             /// so that no call takes the context's address).\n\
             #[inline(always)]\n\
             fn memo{i}_value<const B: bool>(cx: &mut Cx<B>, s: &{RT}::State) -> f64 {{\n\
             match memo{i}(cx, s) {{ Ok(Some(v)) => v, _ => f64::NAN }}\n}}"
        );
        for op in ops {
            // When the bounds hold the value (finite), `yes` implies the comparison and
            // `no` its negation; NaN bounds decide neither.
            let (yes, no) = match op {
                "lt" => ("hi < c", "lo >= c"),
                "le" => ("hi <= c", "lo > c"),
                "gt" => ("lo > c", "hi <= c"),
                _ => ("lo >= c", "hi < c"),
            };
            let _ = writeln!(
                self.out,
                "/// `{op}(memo{i}, c)` by the bounds when they decide it, else by the value.\n\
                 #[inline(always)]\n\
                 fn memo{i}_{op}<const B: bool>(cx: &mut Cx<B>, s: &{RT}::State, c: f64) -> bool {{\n\
                 if cx.s{i} == BOUNDED {{\n\
                 let (lo, hi) = cx.g{i};\n\
                 if {yes} {{ return true; }}\n\
                 if {no} {{ return false; }}\n}}\n\
                 {op}(memo{i}_value(cx, s), c)\n}}"
            );
        }
    }

    fn def(&mut self, def: Def<'_>) -> Result<(), BackendError> {
        let p = self.p;
        let live = |v: &Vec<bool>, i: u32| v.get(i as usize).copied().unwrap_or(false);
        let reached = match def {
            Def::Trp(id, _) => live(&self.reach.trps, id.0),
            Def::Concept(id, _) => live(&self.reach.concepts, id.0),
            Def::Pred(id, _) => live(&self.reach.preds, id.0),
        };
        if !reached {
            return Ok(());
        }
        match def {
            Def::Trp(id, t) => {
                let i = id.0 as usize;
                let mut params = String::new();
                let used = used_params(
                    t.params.len(),
                    t.rules.iter().map(|r| (&r.cond, reads_after_trp(&r.kind))),
                );
                for (k, q) in t.params.iter().enumerate() {
                    if let Some(ty) = rust_ty(p, q.ty) {
                        let name = if used.get(k).copied().unwrap_or(false) {
                            format!("r{k}")
                        } else {
                            format!("_r{k}")
                        };
                        let _ = write!(params, ", {name}: {ty}");
                    }
                }
                let mut f = FnGen::new(p);
                f.replay_of = self.replay_of.clone();
                let mut body = String::new();
                for (index, rule) in t.rules.iter().enumerate() {
                    let b = Body::TrpRule {
                        trp: id,
                        def: t,
                        index,
                        rule,
                    };
                    let done = f.body(&b, &mut body)?;
                    if done {
                        break;
                    }
                }
                let tail = if f.ended { "" } else { "Ok(None)" };
                let (cx, s) = f.fn_params();
                self.helpers.extend(f.helpers.iter().copied());
                self.bound_uses.extend(f.bound_uses.iter().copied());
                self.replays.extend(f.replays.iter().copied());
                let chain = if t.rules.is_empty() {
                    "_chain"
                } else {
                    "mut chain"
                };
                let docs = def_docs(&t.source, "rule", t.rules.iter().map(|r| &r.source));
                let _ = writeln!(
                    self.out,
                    "{}{}#[allow(clippy::too_many_arguments, clippy::approx_constant, clippy::collapsible_if, clippy::needless_option_as_deref)]\n\
                     fn {}<const B: bool>({cx}: &mut Cx<B>, {s}: &{RT}::State, {chain}: Option<&mut Chain>{params}) -> Result<Option<{RT}::Action>, Fault> {{\n{body}{tail}\n}}",
                    doc_attr(&docs),
                    inline_attr(&self.reach, Node::Trp(i)),
                    trp_fn(p, i)
                );
            }
            Def::Concept(id, c) => {
                let i = id.0 as usize;
                let result = rust_ty(p, c.result).ok_or_else(|| bad("a concept of type State"))?;
                let used = used_params(
                    c.params.len(),
                    c.rules
                        .iter()
                        .map(|r| (&r.cond, std::slice::from_ref(&r.value))),
                );
                let mut params = String::new();
                for (k, q) in c.params.iter().enumerate() {
                    if let Some(ty) = rust_ty(p, q.ty) {
                        let name = if used.get(k).copied().unwrap_or(false) {
                            format!("r{k}")
                        } else {
                            format!("_r{k}")
                        };
                        let _ = write!(params, ", {name}: {ty}");
                    }
                }
                let mut f = FnGen::new(p);
                f.replay_of = self.replay_of.clone();
                let mut body = String::new();
                for (index, rule) in c.rules.iter().enumerate() {
                    let b = Body::ConceptRule {
                        concept: id,
                        def: c,
                        index,
                        rule,
                    };
                    if f.body(&b, &mut body)? {
                        break;
                    }
                }
                let tail = if f.ended { "" } else { "Ok(None)" };
                let (cx, s) = f.fn_params();
                self.helpers.extend(f.helpers.iter().copied());
                self.bound_uses.extend(f.bound_uses.iter().copied());
                self.replays.extend(f.replays.iter().copied());
                let docs = def_docs(&c.source, "rule", c.rules.iter().map(|r| &r.source));
                let _ = writeln!(
                    self.out,
                    "{}{}#[allow(clippy::too_many_arguments, clippy::approx_constant, clippy::collapsible_if, clippy::needless_option_as_deref)]\n\
                     fn {}<const B: bool>({cx}: &mut Cx<B>, {s}: &{RT}::State{params}) -> Result<Option<{result}>, Fault> {{\n{body}{tail}\n}}",
                    doc_attr(&docs),
                    inline_attr(&self.reach, Node::Concept(i)),
                    concept_fn(p, i)
                );
            }
            Def::Pred(id, d) => {
                let i = id.0 as usize;
                let mut params = String::new();
                let mut outs = Vec::new();
                let mut n_in = 0;
                for q in &d.params {
                    match q.mode {
                        PredMode::In => {
                            if let Some(ty) = rust_ty(p, q.ty) {
                                let _ = write!(params, ", in{n_in}: {ty}");
                            }
                            n_in += 1;
                        }
                        PredMode::Out => outs.push(
                            rust_ty(p, q.ty)
                                .ok_or_else(|| bad("a predicate output of type State"))?,
                        ),
                    }
                }
                if let Some(r) = d.result {
                    outs.push(
                        rust_ty(p, r).ok_or_else(|| bad("a predicate result of type State"))?,
                    );
                }
                let mut f = FnGen::new(p);
                f.replay_of = self.replay_of.clone();
                let mut body = String::new();
                for (index, clause) in d.clauses.iter().enumerate() {
                    let b = Body::Clause {
                        pred: id,
                        def: d,
                        index,
                        clause,
                    };
                    f.body(&b, &mut body)?;
                }
                let (cx, s) = f.fn_params();
                self.helpers.extend(f.helpers.iter().copied());
                self.bound_uses.extend(f.bound_uses.iter().copied());
                self.replays.extend(f.replays.iter().copied());
                let k = if d.clauses.is_empty() { "_k" } else { "mut k" };
                let mut docs = def_docs(&d.source, "clause", d.clauses.iter().map(|c| &c.source));
                docs.push("Calls `k` with each solution in turn until `k` accepts one.".into());
                let mut k_params = vec!["&mut Cx<B>".to_string()];
                k_params.extend(outs);
                let _ = writeln!(
                    self.out,
                    "{}#[allow(clippy::too_many_arguments, clippy::approx_constant, clippy::collapsible_if, clippy::needless_option_as_deref)]\n\
                     fn {}<const B: bool, K>({cx}: &mut Cx<B>, {s}: &{RT}::State{params}, {k}: K) -> Result<bool, Fault>\n\
                     where K: FnMut({}) -> Result<bool, Fault> {{\n{body}Ok(false)\n}}",
                    doc_attr(&docs),
                    pred_fn(p, i),
                    k_params.join(", ")
                );
            }
        }
        Ok(())
    }
}

/// The states of a memo slot, when the program has memo slots.
const SLOT_ITEMS: &str = r#"
/// A shared subterm not computed yet in this tick.
const UNSET: u8 = 0;
/// A shared subterm being computed (needing itself would be a cycle).
const BUSY: u8 = 1;
/// A shared subterm that has no value in this tick.
const FAILED: u8 = 2;
/// A shared subterm whose value is kept.
const READY: u8 = 3;
"#;

/// The state of a slot whose bounds are known but not its value, when some slot has bounds.
const BOUNDED_ITEM: &str =
    "/// A shared subterm whose bounds are kept, not its value yet.\nconst BOUNDED: u8 = 4;\n";

/// The comparison helpers, each emitted when used (`!(a < b)` reads wrongly to clippy).
const HELPERS: [(&str, &str); 5] = [
    ("lt", "#[inline(always)]\nfn lt(a: f64, b: f64) -> bool { a < b }\n"),
    ("le", "#[inline(always)]\nfn le(a: f64, b: f64) -> bool { a <= b }\n"),
    ("gt", "#[inline(always)]\nfn gt(a: f64, b: f64) -> bool { a > b }\n"),
    ("ge", "#[inline(always)]\nfn ge(a: f64, b: f64) -> bool { a >= b }\n"),
    (
        "fixed",
        "/// A comparison whose outcome the types decide (a call, so no branch looks dead).\n#[inline(always)]\nfn fixed(outcome: bool) -> bool { outcome }\n",
    ),
];

const RUNTIME_ITEMS: &str = r#"
/// Why a tick gave up (the action is then `stop` with `no_rule`), as the interpreter's faults.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// More than [`MAX_STEPS`] ops in one tick.
    TooManySteps,
    /// A shared subterm needed its own value.
    MemoCycle,
}
/// The chain of fired rules of one tick, in a fixed buffer.
#[derive(Clone, Copy)]
struct Chain {
    buf: [$RT::Firing; CHAIN_CAPACITY],
    len: usize,
}
impl Chain {
    const fn new() -> Self {
        Chain { buf: [$RT::Firing { trp: 0, rule: 0 }; CHAIN_CAPACITY], len: 0 }
    }
    #[inline]
    fn push(&mut self, firing: $RT::Firing) {
        // The capacity is the program's deepest delegation; a longer chain cannot happen.
        $PUSH
    }
}
/// A TRP hierarchy compiled to Rust, as a [`Controller`]: ticks TRP `top`.
///
/// [`Controller`]: $RT::Controller
#[derive(Debug, Clone, Default)]
pub struct Native {
    top: u32,
    faulted_ticks: u64,
    first_fault: Option<Fault>,
    last_fault: Option<Fault>,
}
impl Native {
    /// A controller ticking the TRP called `name`, if [`decide`] can tick it.
    pub fn new(name: &str) -> Option<Self> {
        let top = TICKABLE.iter().copied().find(|&i| TRP_NAMES.get(i as usize) == Some(&name))?;
        Some(Native { top, faulted_ticks: 0, first_fault: None, last_fault: None })
    }
    /// The TRP this controller ticks.
    pub fn top(&self) -> u32 {
        self.top
    }
    /// Why the last tick gave up, if it did.
    pub fn fault(&self) -> Option<Fault> {
        self.last_fault
    }
    /// How many ticks gave up so far, and why the first did.
    pub fn faults(&self) -> (u64, Option<Fault>) {
        (self.faulted_ticks, self.first_fault)
    }
}
impl $RT::Controller for Native {
    fn tick(&mut self, state: &$RT::State) -> $RT::Decision {
        let mut decision = $RT::Decision::with_chain_capacity(CHAIN_CAPACITY);
        self.tick_into(state, &mut decision);
        decision
    }
    fn tick_into(&mut self, state: &$RT::State, out: &mut $RT::Decision) {
        self.last_fault = decide(self.top, state, out).err();
        if let Some(fault) = self.last_fault {
            self.faulted_ticks += 1;
            self.first_fault.get_or_insert(fault);
        }
    }
    fn new_decision(&self) -> $RT::Decision {
        $RT::Decision::with_chain_capacity(CHAIN_CAPACITY)
    }
    fn trp_name(&self, trp: u32) -> &str {
        TRP_NAMES.get(trp as usize).copied().unwrap_or("<unknown>")
    }
}
"#;

fn tuple_or_unit(tys: &[String]) -> String {
    if tys.is_empty() {
        "()".into()
    } else {
        tuple(tys)
    }
}

/// `, a, b` for the arguments whose parameter type is not `State`.
fn call_args(
    p: &Program,
    params: impl Iterator<Item = RegType>,
    args: impl Iterator<Item = String>,
) -> String {
    params
        .zip(args)
        .filter(|(t, _)| rust_ty(p, *t).is_some())
        .map(|(_, a)| format!(", {a}"))
        .collect()
}

fn reads_after_trp(kind: &RuleKind) -> &[Operand] {
    match kind {
        RuleKind::Action(ActionTarget::Trp { args, .. }) => args,
        _ => &[],
    }
}

/// Which of the first `n` registers (the parameters) any body reads.
fn used_params<'a>(
    n: usize,
    bodies: impl Iterator<Item = (&'a crate::ir::Cond, &'a [Operand])>,
) -> Vec<bool> {
    let mut used = vec![false; n];
    for (cond, after) in bodies {
        let mut read = Vec::new();
        reads_of(&cond.ops, &mut read);
        read.extend(after.iter().filter_map(reg_of));
        for r in read {
            if let Some(u) = used.get_mut(r.0 as usize) {
                *u = true;
            }
        }
    }
    used
}

fn reg_of(o: &Operand) -> Option<Reg> {
    match o {
        Operand::Reg(r) => Some(*r),
        Operand::Const(_) => None,
    }
}

/// Every register read by `ops`, inside `not`s too.
fn reads_of(ops: &[Op], out: &mut Vec<Reg>) {
    for op in ops {
        out.extend(op.reads().filter_map(reg_of));
        if let Op::Not(inner) = op {
            reads_of(&inner.ops, out);
        }
    }
}

/// The registers of a body that hold a `goal_angle` memo slot and that the body only compares
/// with numbers (`<`, `<=`, `>`, `>=`), each written once and read by nothing after the
/// condition: those comparisons can test the slot's cheap bounds first and compute the angle
/// only when a number lies between them (see `nav::goal_angle_bounds`). By register: the slot.
fn bounded_regs(p: &Program, ops: &[Op], after: &[Operand], n: usize) -> Vec<Option<usize>> {
    fn all_ops<'a>(ops: &'a [Op], out: &mut Vec<&'a Op>) {
        for op in ops {
            out.push(op);
            if let Op::Not(inner) = op {
                all_ops(&inner.ops, out);
            }
        }
    }
    let mut list = Vec::new();
    all_ops(ops, &mut list);
    let mut slot_of: Vec<Option<usize>> = vec![None; n];
    let mut writes = vec![0u32; n];
    for op in &list {
        for r in op.writes() {
            if let Some(w) = writes.get_mut(r.0 as usize) {
                *w += 1;
            }
        }
        if let Op::Memo { slot, outputs } = op {
            let is_angle = matches!(
                p.memo_slots.get(slot.0 as usize).map(|m| &m.call),
                Some(MemoCall::Builtin {
                    builtin: Builtin::GoalAngle,
                    ..
                })
            );
            if let ([r], true) = (outputs.as_slice(), is_angle) {
                if let Some(x) = slot_of.get_mut(r.0 as usize) {
                    *x = Some(slot.0 as usize);
                }
            }
        }
    }
    let mut ok: Vec<bool> = slot_of.iter().map(|s| s.is_some()).collect();
    for (r, w) in writes.iter().enumerate() {
        if *w != 1 {
            if let Some(x) = ok.get_mut(r) {
                *x = false;
            }
        }
    }
    for o in after {
        if let Some(x) = reg_of(o).and_then(|r| ok.get_mut(r.0 as usize)) {
            *x = false;
        }
    }
    for op in &list {
        let numeric_compare = matches!(
            op,
            Op::Compare {
                lhs: Operand::Reg(_),
                op: CmpOp::Lt | CmpOp::Le | CmpOp::Gt | CmpOp::Ge,
                rhs: Operand::Const(Value::Num(_))
            } | Op::Compare {
                lhs: Operand::Const(Value::Num(_)),
                op: CmpOp::Lt | CmpOp::Le | CmpOp::Gt | CmpOp::Ge,
                rhs: Operand::Reg(_)
            }
        );
        if numeric_compare {
            continue;
        }
        for o in op.reads() {
            if let Some(x) = reg_of(o).and_then(|r| ok.get_mut(r.0 as usize)) {
                *x = false;
            }
        }
    }
    slot_of
        .into_iter()
        .zip(ok)
        .map(|(s, ok)| if ok { s } else { None })
        .collect()
}

/// By TRP: the reachable memo slot that holds that TRP on the state (all its arguments the
/// state), which a delegation to it may replay once known.
fn replay_slots(p: &Program, reach: &Reach) -> Vec<Option<usize>> {
    let mut of = vec![None; p.trps.len()];
    for (i, slot) in p.memo_slots.iter().enumerate() {
        if !reach.memos.get(i).copied().unwrap_or(false) {
            continue;
        }
        if let MemoCall::Trp { trp, args } = &slot.call {
            if args.iter().all(|a| *a == Value::State) {
                if let Some(x) = of.get_mut(trp.0 as usize) {
                    x.get_or_insert(i);
                }
            }
        }
    }
    of
}

/// The most steps one pass over `ops` takes (one per op, a `not`'s inside included), when
/// nothing in them counts steps of its own: tests, moves, built-ins and built-in memo slots
/// only (no generator, concept, TRP or predicate, whose steps are not bounded here).
fn flat_steps(p: &Program, ops: &[Op]) -> Option<u64> {
    let mut n = 0u64;
    for op in ops {
        n += match op {
            Op::Compare { .. } | Op::Move { .. } | Op::CallBuiltin { .. } => 1,
            Op::Memo { slot, .. } => match p.memo_slots.get(slot.0 as usize).map(|m| &m.call) {
                Some(MemoCall::Builtin { .. }) => 1,
                _ => return None,
            },
            Op::Not(inner) => 1 + flat_steps(p, &inner.ops)?,
            Op::ForEachLandmark { .. }
            | Op::EvalConcept { .. }
            | Op::EvalTrp { .. }
            | Op::CallPred { .. } => return None,
        };
    }
    Some(n)
}

/// What a built-in call is in Rust.
enum BuiltinExpr {
    /// `Option<outputs>`.
    Option(String),
    /// A test, no outputs.
    Test(String),
    /// Always one output.
    Value(String),
}

fn builtin_expr(b: Builtin, args: &[String]) -> Result<BuiltinExpr, BackendError> {
    let arg = |i: usize| -> Result<&String, BackendError> {
        args.get(i)
            .ok_or_else(|| bad(format!("`{}` without its argument {i}", b.name())))
    };
    let nav = format!("{RT}::nav");
    Ok(match b {
        Builtin::ClosestObst => BuiltinExpr::Option(format!("{nav}::closest_obst(s)")),
        Builtin::ClosestMoving => BuiltinExpr::Option(format!("{nav}::closest_moving(s)")),
        Builtin::GoalDist => BuiltinExpr::Option(format!("{nav}::goal_dist(s)")),
        Builtin::GoalAngle => BuiltinExpr::Option(format!("{nav}::goal_angle(s)")),
        Builtin::InGoal => BuiltinExpr::Test(format!("{nav}::in_goal(s)")),
        Builtin::Rear => BuiltinExpr::Test(format!("{nav}::rear(s)")),
        Builtin::InGoalWithin => {
            BuiltinExpr::Test(format!("{nav}::in_goal_within(s, {})", arg(1)?))
        }
        Builtin::Dist => BuiltinExpr::Value(format!("{nav}::dist(&{})", arg(0)?)),
        Builtin::Angle => BuiltinExpr::Value(format!("{nav}::angle(&{})", arg(0)?)),
        Builtin::Attr => BuiltinExpr::Value(format!("{nav}::attr(&{})", arg(0)?)),
        Builtin::Kind => BuiltinExpr::Value(format!("{nav}::kind(&{})", arg(0)?)),
        Builtin::Landmark => {
            return Err(bad(
                "the generator `landmark` as a plain call (lowering makes it a loop)",
            ))
        }
    })
}

impl Visitor for Gen<'_> {
    fn enter_def(&mut self, def: Def<'_>) {
        if self.error.is_some() {
            return;
        }
        if let Err(e) = self.def(def) {
            self.error = Some(e);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Bodies.

/// Where a failing op goes.
#[derive(Clone, Copy)]
enum Fail {
    /// `break 'bN;` out of a rule's, clause's or `not`'s block.
    Break(u32),
    /// `continue 'lN;`: the next solution of the innermost generator.
    Continue(u32),
    /// `return Ok(false)` from a continuation closure: no (more) solutions here.
    ReturnFalse,
}

/// What the innermost success does, by the kind of condition.
#[derive(Clone)]
enum Level {
    /// A TRP rule, concept rule or predicate clause; `found` names the variable a closure
    /// records the values into (bodies with predicate calls).
    Body,
    /// The inside of `not`: set `var`, leave block `label`.
    Not { var: String, label: u32 },
}

#[derive(Clone)]
struct Ctx {
    level: Level,
    in_closure: bool,
    fail: Fail,
}

/// How a body ends when its condition holds.
enum Finish {
    /// A TRP rule: push the firing, then answer.
    Trp {
        trp: u32,
        rule: u32,
        kind: RuleKind,
    },
    Concept,
    Clause,
}

struct FnGen<'p> {
    p: &'p Program,
    labels: u32,
    used_labels: Vec<bool>,
    /// The last body always ends the function (an unconditional rule): nothing follows.
    ended: bool,
    uses_cx: bool,
    uses_s: bool,
    helpers: std::collections::BTreeSet<&'static str>,
    // Per body:
    regs: Vec<RegType>,
    read: Vec<bool>,
    /// Per register: the `goal_angle` memo slot it holds, when the body only compares it with
    /// constants (it is then never bound; see [`bounded_regs`]).
    bounded: Vec<Option<usize>>,
    /// The bounded comparisons made: (memo slot, helper).
    bound_uses: std::collections::BTreeSet<(usize, &'static str)>,
    /// Steps are counted without a test: inside a landmark loop that fits the budget.
    unchecked: bool,
    /// As [`Gen::replay_of`].
    replay_of: Vec<Option<usize>>,
    /// The memo slots a delegation here replays.
    replays: std::collections::BTreeSet<usize>,
    finish: Option<Finish>,
    after: Vec<Operand>,
}

/// What follows an op in [`FnGen::seq`]: the rest of its condition, the level it is in, and
/// whether its code is the function's tail.
#[derive(Clone, Copy)]
struct Next<'a> {
    rest: &'a [Op],
    ctx: &'a Ctx,
    tail: bool,
}

/// One op's code, through the IR's one fold ([`OpFold`], as the interpreter, the validator
/// and the listing take ops apart): each method hands the op's fields, what follows it and
/// the step count written before it to the `FnGen` method that writes its code.
struct OpCode<'g, 'p, 'a> {
    g: &'g mut FnGen<'p>,
    next: Next<'a>,
    /// The code before the op (its step count).
    s: String,
}

impl<'o> OpFold<'o> for OpCode<'_, '_, '_> {
    type Out = Result<String, BackendError>;

    fn call_builtin(
        &mut self,
        builtin: Builtin,
        inputs: &'o [Operand],
        outputs: &'o [Reg],
    ) -> Self::Out {
        let s = std::mem::take(&mut self.s);
        self.g
            .call_builtin_code(&builtin, inputs, outputs, self.next, s)
    }

    fn for_each_landmark(&mut self, _state: &'o Operand, out: &'o Reg) -> Self::Out {
        let s = std::mem::take(&mut self.s);
        self.g.for_each_landmark_code(out, self.next, s)
    }

    fn call_pred(&mut self, pred: PredId, inputs: &'o [Operand], outputs: &'o [Reg]) -> Self::Out {
        let s = std::mem::take(&mut self.s);
        self.g.call_pred_code(&pred, inputs, outputs, self.next, s)
    }

    fn eval_concept(&mut self, concept: ConceptId, args: &'o [Operand], out: &'o Reg) -> Self::Out {
        let s = std::mem::take(&mut self.s);
        self.g.eval_concept_code(&concept, args, out, self.next, s)
    }

    fn eval_trp(&mut self, trp: TrpId, args: &'o [Operand], out: &'o Reg) -> Self::Out {
        let s = std::mem::take(&mut self.s);
        self.g.eval_trp_code(&trp, args, out, self.next, s)
    }

    fn compare(&mut self, lhs: &'o Operand, op: CmpOp, rhs: &'o Operand) -> Self::Out {
        let s = std::mem::take(&mut self.s);
        self.g.compare_code(lhs, &op, rhs, self.next, s)
    }

    fn move_to(&mut self, dst: &'o Reg, src: &'o Operand) -> Self::Out {
        let s = std::mem::take(&mut self.s);
        self.g.move_to_code(dst, src, self.next, s)
    }

    fn not(&mut self, inner: &'o Cond) -> Self::Out {
        let s = std::mem::take(&mut self.s);
        self.g.not_code(inner, self.next, s)
    }

    fn memo(&mut self, slot: MemoId, outputs: &'o [Reg]) -> Self::Out {
        let s = std::mem::take(&mut self.s);
        self.g.memo_code(&slot, outputs, self.next, s)
    }
}

impl<'p> FnGen<'p> {
    fn new(p: &'p Program) -> Self {
        FnGen {
            p,
            labels: 0,
            used_labels: Vec::new(),
            ended: false,
            uses_cx: false,
            uses_s: false,
            helpers: std::collections::BTreeSet::new(),
            regs: Vec::new(),
            read: Vec::new(),
            bounded: Vec::new(),
            bound_uses: std::collections::BTreeSet::new(),
            unchecked: false,
            replay_of: Vec::new(),
            replays: std::collections::BTreeSet::new(),
            finish: None,
            after: Vec::new(),
        }
    }

    fn fn_params(&self) -> (&'static str, &'static str) {
        (
            if self.uses_cx { "cx" } else { "_cx" },
            if self.uses_s { "s" } else { "_s" },
        )
    }

    fn label(&mut self) -> u32 {
        self.labels += 1;
        self.used_labels.push(false);
        self.labels - 1
    }

    fn use_label(&mut self, l: u32) {
        if let Some(u) = self.used_labels.get_mut(l as usize) {
            *u = true;
        }
    }

    fn label_used(&self, l: u32) -> bool {
        self.used_labels.get(l as usize).copied().unwrap_or(false)
    }

    fn ty(&self, r: Reg) -> Result<RegType, BackendError> {
        self.regs
            .get(r.0 as usize)
            .copied()
            .ok_or_else(|| bad(format!("register r{} without a type", r.0)))
    }

    fn is_read(&self, r: Reg) -> bool {
        self.read.get(r.0 as usize).copied().unwrap_or(false)
    }

    fn bounded_slot(&self, r: Reg) -> Option<usize> {
        self.bounded.get(r.0 as usize).copied().flatten()
    }

    /// A comparison of a bounded register with a number: (slot, helper, the number), the
    /// comparison turned round when the number comes first.
    fn bounded_compare(
        &self,
        lhs: &Operand,
        cmp: CmpOp,
        rhs: &Operand,
    ) -> Option<(usize, &'static str, f64)> {
        let (r, c, flipped) = match (lhs, rhs) {
            (Operand::Reg(r), Operand::Const(Value::Num(c))) => (*r, *c, false),
            (Operand::Const(Value::Num(c)), Operand::Reg(r)) => (*r, *c, true),
            _ => return None,
        };
        let slot = self.bounded_slot(r)?;
        let helper = match (cmp, flipped) {
            (CmpOp::Lt, false) | (CmpOp::Gt, true) => "lt",
            (CmpOp::Le, false) | (CmpOp::Ge, true) => "le",
            (CmpOp::Gt, false) | (CmpOp::Lt, true) => "gt",
            (CmpOp::Ge, false) | (CmpOp::Le, true) => "ge",
            (CmpOp::Eq | CmpOp::Ne, _) => return None,
        };
        Some((slot, helper, c))
    }

    fn step(&mut self) -> &'static str {
        self.uses_cx = true;
        if self.unchecked {
            "cx.tally();\n"
        } else {
            "cx.step()?;\n"
        }
    }

    /// An operand as an expression.
    fn operand(&mut self, o: &Operand) -> Result<String, BackendError> {
        Ok(match o {
            Operand::Const(v) => {
                if *v == Value::State {
                    self.uses_s = true;
                }
                const_expr(self.p, v)
            }
            Operand::Reg(r) => {
                if self.ty(*r)? == RegType::State {
                    self.uses_s = true;
                    "s".into()
                } else {
                    format!("r{}", r.0)
                }
            }
        })
    }

    fn operand_ty(&self, o: &Operand) -> Result<RegType, BackendError> {
        match o {
            Operand::Const(v) => Ok(v.ty()),
            Operand::Reg(r) => self.ty(*r),
        }
    }

    /// The binding pattern of a written register: `rN`, or `_` when nothing reads it.
    fn bind(&self, r: Reg) -> String {
        if self.is_read(r) {
            format!("r{}", r.0)
        } else {
            "_".into()
        }
    }

    fn fail_stmt(&mut self, ctx: &Ctx, tail: bool) -> String {
        match ctx.fail {
            Fail::Break(l) => {
                self.use_label(l);
                format!("break 'b{l};\n")
            }
            Fail::Continue(l) => {
                self.use_label(l);
                format!("continue 'l{l};\n")
            }
            Fail::ReturnFalse if tail => "Ok(false)\n".into(),
            Fail::ReturnFalse => "return Ok(false);\n".into(),
        }
    }

    /// Generate one body into `out`; true when it always ends the function.
    fn body(&mut self, b: &Body<'_>, out: &mut String) -> Result<bool, BackendError> {
        self.regs = b.regs().to_vec();
        let mut read = Vec::new();
        reads_of(&b.cond().ops, &mut read);
        self.after = b.reads_after().to_vec();
        read.extend(self.after.iter().filter_map(reg_of));
        self.read = vec![false; (b.frame_size() as usize).max(self.regs.len())];
        for r in read {
            if let Some(x) = self.read.get_mut(r.0 as usize) {
                *x = true;
            }
        }
        self.bounded = bounded_regs(self.p, &b.cond().ops, &self.after, self.regs.len());
        let mut text = String::new();
        match b {
            Body::TrpRule {
                trp, index, rule, ..
            } => {
                self.finish = Some(Finish::Trp {
                    trp: trp.0,
                    rule: *index as u32,
                    kind: rule.kind.clone(),
                });
            }
            Body::ConceptRule { .. } => {
                self.finish = Some(Finish::Concept);
            }
            Body::Clause { clause, .. } => {
                self.finish = Some(Finish::Clause);
                // Bind the caller's inputs to the clause's input registers.
                for (k, r) in clause.inputs.iter().enumerate() {
                    let ty = self.ty(*r)?;
                    if ty != RegType::State && self.is_read(*r) {
                        let _ = writeln!(text, "let r{} = in{k};", r.0);
                    }
                }
            }
        }
        let has_closure =
            contains_pred_call(&b.cond().ops) && !matches!(self.finish, Some(Finish::Clause));
        if has_closure {
            let _ = writeln!(text, "let mut found = {};", self.found_init()?);
        }
        let label = self.label();
        let ctx = Ctx {
            level: Level::Body,
            in_closure: false,
            fail: Fail::Break(label),
        };
        let inner = self.seq(&b.cond().ops, &ctx, false)?;
        let always = !self.label_used(label) && !matches!(self.finish, Some(Finish::Clause));
        if always {
            // The condition cannot fail: this body ends the function; write it as the tail.
            let inner = self.seq(&b.cond().ops, &ctx, true)?;
            text.push_str(&inner);
            self.ended = true;
        } else {
            let _ = writeln!(text, "'b{label}: {{\n{inner}}}");
        }
        out.push_str(&text);
        Ok(always)
    }

    fn found_init(&self) -> Result<String, BackendError> {
        let mut values = 0;
        for o in &self.after {
            if self.operand_ty(o)? != RegType::State {
                values += 1;
            }
        }
        Ok(if values == 0 { "false" } else { "None" }.into())
    }

    /// The values a body's success needs (delegation arguments, concept value, clause outputs).
    fn after_exprs(&mut self) -> Result<Vec<String>, BackendError> {
        let after = self.after.clone();
        after.iter().map(|o| self.operand(o)).collect()
    }

    /// Those of them that are not the state, with their types.
    fn after_values(&mut self) -> Result<Vec<(String, String)>, BackendError> {
        let after = self.after.clone();
        let mut out = Vec::new();
        for o in &after {
            let ty = self.operand_ty(o)?;
            if let Some(t) = rust_ty(self.p, ty) {
                out.push((self.operand(o)?, t));
            }
        }
        Ok(out)
    }

    /// The body's success with its values in `vals` (one per entry of `after`, the state as
    /// `s`): diverges except for a clause, whose continuation may refuse.
    fn direct(&mut self, vals: &[String], tail: bool) -> Result<String, BackendError> {
        let p = self.p;
        let ret = |e: String| {
            if tail {
                format!("{e}\n")
            } else {
                format!("return {e};\n")
            }
        };
        Ok(match &self.finish {
            Some(Finish::Trp { trp, rule, kind }) => {
                let push = format!(
                    "if let Some(c) = chain.as_deref_mut() {{ c.push({RT}::Firing {{ trp: {trp}, rule: {rule} }}); }}\n"
                );
                match kind {
                    RuleKind::Goal => {
                        push + &ret(format!("Ok(Some({}))", action_path(Action::Nil)))
                    }
                    RuleKind::Action(ActionTarget::Primitive(a)) => {
                        push + &ret(format!("Ok(Some({}))", action_path(*a)))
                    }
                    RuleKind::Action(ActionTarget::Trp { trp: callee, .. }) => {
                        let t = p
                            .trp(*callee)
                            .ok_or_else(|| bad("delegation to a missing TRP"))?;
                        let args =
                            call_args(p, t.params.iter().map(|q| q.ty), vals.iter().cloned());
                        self.uses_cx = true;
                        self.uses_s = true;
                        let on_state = t.params.iter().all(|q| q.ty == RegType::State);
                        let slot = self.replay_of.get(callee.0 as usize).copied().flatten();
                        match slot {
                            Some(i) if on_state => {
                                self.replays.insert(i);
                                push + &ret(format!("memo{i}_delegate(cx, s, chain)"))
                            }
                            _ => {
                                push + &ret(format!(
                                    "{}(cx, s, chain{args})",
                                    trp_fn(p, callee.0 as usize)
                                ))
                            }
                        }
                    }
                }
            }
            Some(Finish::Concept) => {
                let v = vals
                    .first()
                    .ok_or_else(|| bad("a concept rule without a value"))?;
                ret(format!("Ok(Some({v}))"))
            }
            Some(Finish::Clause) => {
                let types: Vec<RegType> = self
                    .after
                    .clone()
                    .iter()
                    .map(|o| self.operand_ty(o))
                    .collect::<Result<_, _>>()?;
                let args: String = types
                    .iter()
                    .zip(vals)
                    .filter(|(t, _)| **t != RegType::State)
                    .map(|(_, v)| format!(", {v}"))
                    .collect();
                self.uses_cx = true;
                "if k(cx".to_string() + &args + ")? { return Ok(true); }\n"
            }
            None => return Err(bad("a body without an end")),
        })
    }

    /// The innermost success of `ctx`.
    fn success(&mut self, ctx: &Ctx, tail: bool) -> Result<String, BackendError> {
        match (&ctx.level, ctx.in_closure) {
            (Level::Not { var, label }, false) => {
                self.use_label(*label);
                Ok(format!("{var} = true;\nbreak 'b{label};\n"))
            }
            (Level::Not { var, .. }, true) => Ok(if tail {
                format!("{var} = true;\nOk(true)\n")
            } else {
                format!("{var} = true;\nreturn Ok(true);\n")
            }),
            (Level::Body, false) => {
                let vals = self.after_exprs()?;
                let mut s = self.direct(&vals, tail)?;
                if matches!(self.finish, Some(Finish::Clause)) {
                    s.push_str(&self.fail_stmt(ctx, tail));
                }
                Ok(s)
            }
            (Level::Body, true) => {
                if matches!(self.finish, Some(Finish::Clause)) {
                    let vals = self.after_exprs()?;
                    let mut s = self.direct(&vals, tail)?;
                    s.push_str(&self.fail_stmt(ctx, tail));
                    return Ok(s);
                }
                let vals = self.after_values()?;
                let record = if vals.is_empty() {
                    "found = true;\n".to_string()
                } else {
                    let v: Vec<String> = vals.iter().map(|(e, _)| e.clone()).collect();
                    format!("found = Some({});\n", tuple(&v))
                };
                Ok(record
                    + if tail {
                        "Ok(true)\n"
                    } else {
                        "return Ok(true);\n"
                    })
            }
        }
    }

    /// After a predicate call accepted a solution: leave this level successfully.
    fn propagate(&mut self, ctx: &Ctx, tail: bool) -> Result<String, BackendError> {
        if ctx.in_closure {
            return Ok("return Ok(true);\n".into());
        }
        match &ctx.level {
            Level::Not { label, .. } => {
                self.use_label(*label);
                Ok(format!("break 'b{label};\n"))
            }
            Level::Body => {
                if matches!(self.finish, Some(Finish::Clause)) {
                    return Ok("return Ok(true);\n".into());
                }
                // The closure recorded the values in `found`; name them f0, f1, ... and finish.
                let after = self.after.clone();
                let mut vals = Vec::new();
                let mut pats = Vec::new();
                for (i, o) in after.iter().enumerate() {
                    if self.operand_ty(o)? == RegType::State {
                        self.uses_s = true;
                        vals.push("s".to_string());
                    } else {
                        vals.push(format!("f{i}"));
                        pats.push(format!("f{i}"));
                    }
                }
                let inner = self.direct(&vals, false)?;
                let _ = tail;
                Ok(if pats.is_empty() {
                    format!("if found {{\n{inner}}}\n")
                } else {
                    format!("if let Some({}) = found {{\n{inner}}}\n", tuple(&pats))
                })
            }
        }
    }

    /// `f(cx, s{extra}, args...)?`: a call of a concept's or TRP's function with `args` for
    /// its `params` (`extra` is what follows the state: a TRP's `None` for no chain).
    fn call_expr(
        &mut self,
        f: &str,
        extra: &str,
        params: &[Param],
        args: &[Operand],
    ) -> Result<String, BackendError> {
        let rendered = self.operands(args)?;
        let a = call_args(self.p, params.iter().map(|q| q.ty), rendered.into_iter());
        self.uses_s = true;
        Ok(format!("{f}(cx, s{extra}{a})?"))
    }

    /// Each operand as a Rust expression, in order.
    fn operands(&mut self, ops: &[Operand]) -> Result<Vec<String>, BackendError> {
        ops.iter().map(|o| self.operand(o)).collect()
    }

    /// `ops` in `ctx`: statements that always end by diverging (success or failure).
    fn seq(&mut self, ops: &[Op], ctx: &Ctx, tail: bool) -> Result<String, BackendError> {
        let Some((op, rest)) = ops.split_first() else {
            return self.success(ctx, tail);
        };
        let s = String::from(self.step());
        op.fold(&mut OpCode {
            g: self,
            next: Next { rest, ctx, tail },
            s,
        })
    }

    /// [`Op::Compare`]: a test that fails the level, against a bounded bearing where it can.
    fn compare_code(
        &mut self,
        lhs: &Operand,
        cmp: &CmpOp,
        rhs: &Operand,
        next: Next<'_>,
        mut s: String,
    ) -> Result<String, BackendError> {
        let Next { rest, ctx, tail } = next;
        if self.bounded_compare(lhs, *cmp, rhs).is_some() {
            let (slot, helper, c) = self
                .bounded_compare(lhs, *cmp, rhs)
                .ok_or_else(|| bad("a bounded comparison"))?;
            self.uses_s = true;
            self.helpers.insert(helper);
            self.bound_uses.insert((slot, helper));
            let f = self.fail_stmt(ctx, false);
            let _ = write!(
                s,
                "if !memo{slot}_{helper}(cx, s, {}) {{\n{f}}}\n",
                f64_lit(c)
            );
            s.push_str(&self.seq(rest, ctx, tail)?);
            return Ok(s);
        }

        let (lt, rt) = (self.operand_ty(lhs)?, self.operand_ty(rhs)?);
        let (l, r) = (self.operand(lhs)?, self.operand(rhs)?);
        let test = if lt.is_numeric() && rt.is_numeric() {
            let helper = match cmp {
                CmpOp::Lt => "lt",
                CmpOp::Le => "le",
                CmpOp::Gt => "gt",
                CmpOp::Ge => "ge",
                CmpOp::Eq | CmpOp::Ne => "",
            };
            if !helper.is_empty() {
                self.helpers.insert(helper);
            }
            match cmp {
                CmpOp::Eq => format!("{l} != {r}"),
                CmpOp::Ne => format!("{l} == {r}"),
                _ => format!("!{helper}({l}, {r})"),
            }
        } else if lt == rt && lt != RegType::State && !lt.is_numeric() {
            match cmp {
                CmpOp::Eq => format!("{l} != {r}"),
                CmpOp::Ne => format!("{l} == {r}"),
                _ => {
                    self.helpers.insert("fixed");
                    "!fixed(false)".into()
                }
            }
        } else {
            // Values of the state (always equal) or of different types (never equal).
            let equal = lt == RegType::State && rt == RegType::State;
            let holds = match cmp {
                CmpOp::Eq => equal,
                CmpOp::Ne => !equal,
                _ => false,
            };
            self.helpers.insert("fixed");
            format!("!fixed({holds})")
        };
        let f = self.fail_stmt(ctx, false);
        let _ = write!(s, "if {test} {{\n{f}}}\n");
        s.push_str(&self.seq(rest, ctx, tail)?);
        Ok(s)
    }

    /// [`Op::Move`]: a `let` when the destination is read.
    fn move_to_code(
        &mut self,
        dst: &Reg,
        src: &Operand,
        next: Next<'_>,
        mut s: String,
    ) -> Result<String, BackendError> {
        let Next { rest, ctx, tail } = next;
        if self.ty(*dst)? != RegType::State && self.is_read(*dst) {
            let v = self.operand(src)?;
            let _ = writeln!(s, "let r{} = {v};", dst.0);
        }
        s.push_str(&self.seq(rest, ctx, tail)?);
        Ok(s)
    }

    /// [`Op::CallBuiltin`]: the built-in's expression, its outputs bound.
    fn call_builtin_code(
        &mut self,
        builtin: &Builtin,
        inputs: &[Operand],
        outputs: &[Reg],
        next: Next<'_>,
        mut s: String,
    ) -> Result<String, BackendError> {
        let Next { rest, ctx, tail } = next;
        let ins = self.operands(inputs)?;
        self.uses_s = true;
        let expr = builtin_expr(*builtin, &ins)?;
        s.push_str(&self.bind_option(expr, outputs, ctx)?);
        s.push_str(&self.seq(rest, ctx, tail)?);
        Ok(s)
    }

    /// [`Op::Memo`]: the slot's value (a bounded bearing's test where the slot is one).
    fn memo_code(
        &mut self,
        slot: &MemoId,
        outputs: &[Reg],
        next: Next<'_>,
        mut s: String,
    ) -> Result<String, BackendError> {
        let Next { rest, ctx, tail } = next;
        if outputs.len() == 1
            && outputs
                .first()
                .is_some_and(|r| self.bounded_slot(*r) == Some(slot.0 as usize))
        {
            self.uses_s = true;
            let f = self.fail_stmt(ctx, false);
            let _ = write!(s, "if !memo{}_bounded(cx, s) {{\n{f}}}\n", slot.0);
            s.push_str(&self.seq(rest, ctx, tail)?);
            return Ok(s);
        }

        self.uses_s = true;
        let call = format!("memo{}(cx, s)?", slot.0);
        s.push_str(&self.bind_option(BuiltinExpr::Option(call), outputs, ctx)?);
        s.push_str(&self.seq(rest, ctx, tail)?);
        Ok(s)
    }

    /// [`Op::EvalConcept`]: a call of the concept's function.
    fn eval_concept_code(
        &mut self,
        concept: &ConceptId,
        args: &[Operand],
        out: &Reg,
        next: Next<'_>,
        mut s: String,
    ) -> Result<String, BackendError> {
        let Next { rest, ctx, tail } = next;
        let p = self.p;
        let c = p
            .concept(*concept)
            .ok_or_else(|| bad("a missing concept"))?;
        let f = concept_fn(p, concept.0 as usize);
        let call = self.call_expr(&f, "", &c.params, args)?;
        s.push_str(&self.bind_option(BuiltinExpr::Option(call), &[*out], ctx)?);
        s.push_str(&self.seq(rest, ctx, tail)?);
        Ok(s)
    }

    /// [`Op::EvalTrp`]: a call of the TRP's function, without a chain.
    fn eval_trp_code(
        &mut self,
        trp: &TrpId,
        args: &[Operand],
        out: &Reg,
        next: Next<'_>,
        mut s: String,
    ) -> Result<String, BackendError> {
        let Next { rest, ctx, tail } = next;
        let p = self.p;
        let t = p.trp(*trp).ok_or_else(|| bad("a missing TRP"))?;
        let f = trp_fn(p, trp.0 as usize);
        let call = self.call_expr(&f, ", None", &t.params, args)?;
        s.push_str(&self.bind_option(BuiltinExpr::Option(call), &[*out], ctx)?);
        s.push_str(&self.seq(rest, ctx, tail)?);
        Ok(s)
    }

    /// [`Op::Not`]: the inner condition in a labelled block; holding fails the level.
    fn not_code(
        &mut self,
        inner: &Cond,
        next: Next<'_>,
        mut s: String,
    ) -> Result<String, BackendError> {
        let Next { rest, ctx, tail } = next;
        let label = self.label();
        let var = format!("held{label}");
        let inner_ctx = Ctx {
            level: Level::Not {
                var: var.clone(),
                label,
            },
            in_closure: false,
            fail: Fail::Break(label),
        };
        let body = self.seq(&inner.ops, &inner_ctx, false)?;
        let f = self.fail_stmt(ctx, false);
        let _ = write!(
            s,
            "let mut {var} = false;\n'b{label}: {{\n{body}}}\nif {var} {{\n{f}}}\n"
        );
        s.push_str(&self.seq(rest, ctx, tail)?);
        Ok(s)
    }

    /// [`Op::ForEachLandmark`]: the rest of the condition in a loop over the landmarks.
    fn for_each_landmark_code(
        &mut self,
        out: &Reg,
        next: Next<'_>,
        mut s: String,
    ) -> Result<String, BackendError> {
        let Next { rest, ctx, tail } = next;
        let p = self.p;
        let label = self.label();
        let inner_ctx = Ctx {
            fail: Fail::Continue(label),
            ..ctx.clone()
        };
        let body = self.seq(rest, &inner_ctx, false)?;
        let bind = self.bind(*out);
        self.uses_s = true;
        if self.label_used(label) {
            let pat = if bind == "_" {
                "_".to_string()
            } else {
                format!("&{bind}")
            };
            let each = format!("'l{label}: for {pat} in &s.landmarks {{\n{body}}}\n");
            match (self.unchecked, flat_steps(p, rest)) {
                (false, Some(k)) => {
                    // Each pass takes at most `k` steps and calls nothing that counts
                    // steps: when the whole walk fits the budget, a copy that counts
                    // without testing (the same count, the same outcome).
                    self.unchecked = true;
                    let fast = self.seq(rest, &inner_ctx, false);
                    self.unchecked = false;
                    let fast = fast?;
                    let _ = write!(
                            s,
                            "if !B || cx.steps <= MAX_STEPS.saturating_sub({k}u64.saturating_mul(s.landmarks.len() as u64)) {{\n\
                             'l{label}: for {pat} in &s.landmarks {{\n{fast}}}\n}} else {{\n{each}}}\n"
                        );
                }
                _ => s.push_str(&each),
            }
        } else if bind == "_" {
            // Nothing after the landmark can fail: the first one (if any) is the solution.
            let _ = write!(s, "if !s.landmarks.is_empty() {{\n{body}}}\n");
        } else {
            let _ = write!(
                s,
                "if let Some(&{bind}) = s.landmarks.first() {{\n{body}}}\n"
            );
        }
        s.push_str(&self.fail_stmt(ctx, tail));
        Ok(s)
    }

    /// [`Op::CallPred`]: the rest of the condition as the continuation of the predicate's function.
    fn call_pred_code(
        &mut self,
        pred: &PredId,
        inputs: &[Operand],
        outputs: &[Reg],
        next: Next<'_>,
        mut s: String,
    ) -> Result<String, BackendError> {
        let Next { rest, ctx, tail } = next;
        let p = self.p;
        let d = p.pred(*pred).ok_or_else(|| bad("a missing predicate"))?;
        let in_types: Vec<RegType> = d
            .params
            .iter()
            .filter(|q| q.mode == PredMode::In)
            .map(|q| q.ty)
            .collect();
        let rendered = self.operands(inputs)?;
        let a = call_args(p, in_types.into_iter(), rendered.into_iter());
        let mut out_types: Vec<RegType> = d
            .params
            .iter()
            .filter(|q| q.mode == PredMode::Out)
            .map(|q| q.ty)
            .collect();
        out_types.extend(d.result);
        if out_types.len() != outputs.len() {
            return Err(bad(format!(
                "a call of `{}` with the wrong outputs",
                d.name
            )));
        }
        let inner_ctx = Ctx {
            level: ctx.level.clone(),
            in_closure: true,
            fail: Fail::ReturnFalse,
        };
        let body = self.seq(rest, &inner_ctx, true)?;
        let needs_cx = !rest.is_empty() || matches!(self.finish, Some(Finish::Clause));
        let mut params = vec![format!("{}: &mut Cx<B>", if needs_cx { "cx" } else { "_" })];
        for (r, t) in outputs.iter().zip(&out_types) {
            if let Some(ty) = rust_ty(p, *t) {
                params.push(format!("{}: {ty}", self.bind(*r)));
            }
        }
        self.uses_s = true;
        let prop = self.propagate(ctx, tail)?;
        let f = self.fail_stmt(ctx, tail);
        let _ = write!(
            s,
            "if {}(cx, s{a}, |{}| -> Result<bool, Fault> {{\n{body}}})? {{\n{prop}}}\n{f}",
            pred_fn(p, pred.0 as usize),
            params.join(", ")
        );
        Ok(s)
    }

    /// Bind the outputs of an `Option`-valued call (or a test, or an infallible value) to
    /// `outputs`, failing when there is no value.
    fn bind_option(
        &mut self,
        e: BuiltinExpr,
        outputs: &[Reg],
        ctx: &Ctx,
    ) -> Result<String, BackendError> {
        let f = self.fail_stmt(ctx, false);
        let pats: Vec<String> = outputs.iter().map(|r| self.bind(*r)).collect();
        let any_read = pats.iter().any(|p| p != "_");
        Ok(match e {
            BuiltinExpr::Test(t) => format!("if !{t} {{\n{f}}}\n"),
            BuiltinExpr::Value(v) => {
                if any_read {
                    format!("let {} = {v};\n", tuple(&pats))
                } else {
                    String::new()
                }
            }
            BuiltinExpr::Option(o) => {
                if outputs.is_empty() || !any_read {
                    format!("if {o}.is_none() {{\n{f}}}\n")
                } else {
                    format!("let Some({}) = {o} else {{\n{f}}};\n", tuple(&pats))
                }
            }
        })
    }
}

fn contains_pred_call(ops: &[Op]) -> bool {
    ops.iter().any(|op| matches!(op, Op::CallPred { .. }))
}
