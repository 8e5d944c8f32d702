//! One rule's search: clauses evaluated on the cached facts, exact cut points, best-first
//! refinement.
//!
//! A clause is a list of [`CLit`]s read left to right as nested loops over each instance's
//! fact rows (existential variables, as the interpreter runs a rule). Its coverage is a bitset
//! over the examples, computed in parallel and only over the examples its parent covers (a
//! refinement covers a subset).
//!
//! Refinement adds one literal: an instance of the seed's bottom clause whose inputs are bound,
//! with each `#` output set to a value that the examples still covered take; or `X <= c` /
//! `X >= c` for a bound variable of a `compare` type, `c` the best cut point of the covered
//! examples' values (per example the least value of `X` over its solutions for `<=`, the
//! greatest for `>=`, so the cut is exact for existential variables too). Among cuts the
//! learner takes the one with the best score whose rule is acceptable (else the best score),
//! ties to the more general cut; a cut must leave out at least `minpos` of the clause's
//! examples (dropping fewer fits single noisy examples). The constant written is the number
//! with the fewest decimals that separates the same examples.
//!
//! Best-first: the open clause with the best score is refined first (ties: fewer literals,
//! then the earlier made); a clause is not refined when even losing every negative could not
//! beat the best acceptable rule so far ([`Settings::bound`]), and the search stops after
//! `nodes` clauses. The best acceptable clause wins (ties: fewer literals, then the earlier).

use super::bottom::{Facts, Input, Instances, HEAD};
use super::{RegType, Settings, Value};
use fixedbitset::FixedBitSet;
use rayon::prelude::*;
use std::cell::RefCell;
use std::cmp::{Ordering, Reverse};
use std::collections::{BTreeSet, BinaryHeap, HashMap};
use std::sync::Arc;

/// A literal of a clause under search.
#[derive(Debug, Clone, PartialEq)]
pub enum CLit {
    /// Instance `inst`; `consts[k]` fixes `#` output `k` of the instance (by output position).
    Call {
        inst: u32,
        consts: Vec<(u32, Value)>,
    },
    /// `var <= c` (`le`) or `var >= c`.
    Cmp { var: u32, le: bool, c: f64 },
}

pub type Clause = Vec<CLit>;

/// Run `lits` on one state's facts; `on` is called with the binding of each solution and
/// returns whether to stop. Returns whether it stopped.
pub fn solve(
    insts: &Instances,
    facts: &Facts,
    lits: &[CLit],
    bind: &mut [Option<Value>],
    on: &mut dyn FnMut(&[Option<Value>]) -> bool,
) -> bool {
    let Some((first, rest)) = lits.split_first() else {
        return on(bind);
    };
    match first {
        CLit::Cmp { var, le, c } => {
            let ok = match bind.get(*var as usize).copied().flatten() {
                Some(Value::Num(x)) => {
                    if *le {
                        x <= *c
                    } else {
                        x >= *c
                    }
                }
                _ => false,
            };
            ok && solve(insts, facts, rest, bind, on)
        }
        CLit::Call { inst, consts } => {
            let Some(i) = insts.insts.get(*inst as usize) else {
                return false;
            };
            let width = i.width();
            let nin = i.var_inputs as usize;
            'rows: for row in facts.rows(*inst as usize, width) {
                let mut k = 0;
                for input in &i.inputs {
                    if let Input::Var(v) = input {
                        if bind.get(*v as usize).copied().flatten() != row.get(k).copied() {
                            continue 'rows;
                        }
                        k += 1;
                    }
                }
                for (pos, value) in consts {
                    if row.get(nin + *pos as usize) != Some(value) {
                        continue 'rows;
                    }
                }
                for (pos, out) in i.outputs.iter().enumerate() {
                    if let Some(slot) = bind.get_mut(*out as usize) {
                        *slot = row.get(nin + pos).copied();
                    }
                }
                let stop = solve(insts, facts, rest, bind, on);
                for out in &i.outputs {
                    if let Some(slot) = bind.get_mut(*out as usize) {
                        *slot = None;
                    }
                }
                if stop {
                    return true;
                }
            }
            false
        }
    }
}

/// A binding with only the head's state bound.
pub fn fresh_binding(insts: &Instances) -> Vec<Option<Value>> {
    let mut b = vec![None; insts.vars.len()];
    if let Some(h) = b.get_mut(HEAD as usize) {
        *h = Some(Value::State);
    }
    b
}

/// Whether `clause` holds on `facts`.
pub fn holds(insts: &Instances, facts: &Facts, clause: &[CLit]) -> bool {
    let mut b = fresh_binding(insts);
    solve(insts, facts, clause, &mut b, &mut |_| true)
}

/// The variables a clause binds (the head's state and every call's outputs).
pub fn bound_vars(insts: &Instances, clause: &[CLit]) -> Vec<bool> {
    let mut bound = vec![false; insts.vars.len()];
    bound[HEAD as usize] = true;
    for l in clause {
        if let CLit::Call { inst, .. } = l {
            if let Some(i) = insts.insts.get(*inst as usize) {
                for o in &i.outputs {
                    bound[*o as usize] = true;
                }
            }
        }
    }
    bound
}

/// First-match class of each example under a learned list.
pub fn classify(insts: &Instances, facts: &[Facts], learned: &super::Learned) -> Vec<u32> {
    let default = learned.rules.last().map_or(0, |r| r.class);
    facts
        .par_iter()
        .map(|f| {
            for (rule, clause) in learned.rules.iter().zip(&learned.clauses) {
                if holds(insts, f, clause) {
                    return rule.class;
                }
            }
            default
        })
        .collect()
}

/// What one rule's search works on.
pub struct Space<'a> {
    pub insts: &'a Instances,
    pub facts: &'a [Facts],
    pub settings: &'a Settings,
    pub compare: &'a [RegType],
    /// Coverage, value sweeps and `#` tuples of clause *components* over every example, kept
    /// for the whole covering (facts never change, so neither do these).
    cache: RefCell<Cache>,
}

/// Per `#` value tuple, in order of first appearance (example order), the examples where some
/// solution takes it.
type Tuples = Vec<(Vec<Value>, FixedBitSet)>;

#[derive(Default)]
struct Cache {
    cover: HashMap<String, Arc<FixedBitSet>>,
    extremes: HashMap<String, Arc<Vec<(u32, f64)>>>,
    collect: HashMap<String, Arc<Tuples>>,
}

impl<'a> Space<'a> {
    pub fn new(
        insts: &'a Instances,
        facts: &'a [Facts],
        settings: &'a Settings,
        compare: &'a [RegType],
    ) -> Self {
        Space {
            insts,
            facts,
            settings,
            compare,
            cache: RefCell::default(),
        }
    }

    /// A new covering step (kept for callers; the caches hold over all examples, so they stay
    /// valid when the remaining examples change).
    pub fn new_step(&self) {}
}

/// A clause with its coverage among the examples searched.
#[derive(Debug, Clone)]
pub struct Found {
    pub clause: Clause,
    pub covered: FixedBitSet,
    pub p: usize,
    pub n: usize,
    pub score: f64,
}

struct Node {
    found: Found,
}

/// Heap key: best score first, then fewer literals, then the earlier made.
#[derive(PartialEq)]
struct Key(f64, Reverse<usize>, Reverse<usize>);
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Key {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0
            .total_cmp(&other.0)
            .then(self.1.cmp(&other.1))
            .then(self.2.cmp(&other.2))
    }
}

/// A canonical text of a clause's literal set, to skip clauses met in another order.
fn clause_key(clause: &[CLit]) -> String {
    let mut parts: Vec<String> = clause
        .iter()
        .map(|l| match l {
            CLit::Call { inst, consts } => format!("c{inst}{consts:?}"),
            // A threshold may be cut at several points (`Space::cuts`), so its value counts.
            CLit::Cmp { var, le, c } => format!("k{var}{le}{:x}", c.to_bits()),
        })
        .collect();
    parts.sort();
    parts.join(";")
}

/// The exact text of a clause, cut values included (a cache key; literal order kept, as it is
/// the order solutions are enumerated in).
fn exact_key(clause: &[CLit]) -> String {
    let mut s = String::new();
    for l in clause {
        match l {
            CLit::Call { inst, consts } => s.push_str(&format!("c{inst}{consts:?};")),
            CLit::Cmp { var, le, c } => s.push_str(&format!("k{var}{le}{:x};", c.to_bits())),
        }
    }
    s
}

/// The clause's independent components: groups of literals linked by shared variables (the
/// head's state links nothing). Solutions of different components never constrain each
/// other, so a clause holds exactly where every component does.
fn components(insts: &Instances, clause: &[CLit]) -> Vec<Vec<CLit>> {
    // The component of each variable, by the literal that bound it.
    let mut group_of_var: HashMap<u32, usize> = HashMap::new();
    let mut parent: Vec<usize> = (0..clause.len()).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for (at, lit) in clause.iter().enumerate() {
        let mut reads: Vec<u32> = Vec::new();
        let mut writes: Vec<u32> = Vec::new();
        match lit {
            CLit::Cmp { var, .. } => reads.push(*var),
            CLit::Call { inst, .. } => {
                if let Some(i) = insts.insts.get(*inst as usize) {
                    for x in &i.inputs {
                        if let Input::Var(v) = x {
                            if *v != HEAD {
                                reads.push(*v);
                            }
                        }
                    }
                    writes.extend(i.outputs.iter().copied());
                }
            }
        }
        for v in reads {
            if let Some(&g) = group_of_var.get(&v) {
                let (a, b) = (find(&mut parent, g), find(&mut parent, at));
                if a != b {
                    // The earlier literal stays the representative.
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
        for v in writes {
            group_of_var.insert(v, at);
        }
    }
    let mut groups: Vec<(usize, Vec<CLit>)> = Vec::new();
    for (at, lit) in clause.iter().enumerate() {
        let root = find(&mut parent, at);
        match groups.iter_mut().find(|(r, _)| *r == root) {
            Some((_, g)) => g.push(lit.clone()),
            None => groups.push((root, vec![lit.clone()])),
        }
    }
    groups.into_iter().map(|(_, g)| g).collect()
}

impl Space<'_> {
    fn count(&self, covered: &FixedBitSet, pos: &FixedBitSet) -> (usize, usize) {
        let all = covered.count_ones(..);
        let p = covered.intersection_count(pos);
        (p, all - p)
    }

    fn found(&self, clause: Clause, covered: FixedBitSet, pos: &FixedBitSet) -> Found {
        let (p, n) = self.count(&covered, pos);
        let score = self.settings.score(p, n, clause.len());
        Found {
            clause,
            covered,
            p,
            n,
            score,
        }
    }

    /// The examples of `parent` on which `clause` holds: `parent` intersected with each
    /// component's coverage of all examples (computed once, then cached).
    fn cover(&self, parent: &FixedBitSet, clause: &[CLit]) -> FixedBitSet {
        let mut covered = parent.clone();
        for comp in components(self.insts, clause) {
            covered.intersect_with(&self.component_cover(&comp));
        }
        covered
    }

    /// Every example on which one component holds.
    fn component_cover(&self, comp: &[CLit]) -> Arc<FixedBitSet> {
        let key = exact_key(comp);
        if let Some(hit) = self.cache.borrow().cover.get(&key) {
            return hit.clone();
        }
        let got = Arc::new(self.cover_all(comp));
        self.cache.borrow_mut().cover.insert(key, got.clone());
        got
    }

    /// Whether `clause` holds, example by example, as one bitset: a single literal without
    /// `#` values is its instance's holding set; otherwise the clause is solved on each
    /// example's facts, in parallel, in word-sized chunks so no thread shares a word.
    fn cover_all(&self, clause: &[CLit]) -> FixedBitSet {
        let n = self.facts.len();
        let mut out = FixedBitSet::with_capacity(n);
        let words: Vec<usize> = self
            .facts
            .par_chunks(usize::BITS as usize)
            .map_init(
                || fresh_binding(self.insts),
                |b, chunk| {
                    let mut w = 0usize;
                    for (k, f) in chunk.iter().enumerate() {
                        // `solve` unbinds what it bound, so the buffer is reusable.
                        if solve(self.insts, f, clause, b, &mut |_| true) {
                            w |= 1 << k;
                        }
                    }
                    w
                },
            )
            .collect();
        for (wi, w) in words.into_iter().enumerate() {
            let mut w = w;
            while w != 0 {
                let k = w.trailing_zeros() as usize;
                out.insert(wi * usize::BITS as usize + k);
                w &= w - 1;
            }
        }
        out
    }

    /// Per `#` tuple of `vars` over the solutions of `comp` (a component), the examples taking
    /// it, in order of first appearance.
    fn collect(&self, comp: &[CLit], vars: &[u32]) -> Arc<Tuples> {
        let key = format!("{}|{vars:?}", exact_key(comp));
        if let Some(hit) = self.cache.borrow().collect.get(&key) {
            return hit.clone();
        }
        let got = Arc::new(self.collect_uncached(comp, vars));
        self.cache.borrow_mut().collect.insert(key, got.clone());
        got
    }

    fn collect_uncached(&self, comp: &[CLit], vars: &[u32]) -> Tuples {
        const W: usize = usize::BITS as usize;
        // Per chunk of one bitset word: each tuple met and the word of examples taking it.
        let chunks: Vec<Vec<(Vec<Value>, usize)>> = self
            .facts
            .par_chunks(W)
            .map_init(
                || (fresh_binding(self.insts), Vec::<Value>::new()),
                |(b, t), chunk| {
                    let mut found: Vec<(Vec<Value>, usize)> = Vec::new();
                    for (k, f) in chunk.iter().enumerate() {
                        solve(self.insts, f, comp, b, &mut |b| {
                            t.clear();
                            t.extend(
                                vars.iter()
                                    .filter_map(|v| b.get(*v as usize).copied().flatten()),
                            );
                            if t.len() == vars.len() {
                                match found.iter_mut().find(|(u, _)| u == t) {
                                    Some((_, w)) => *w |= 1 << k,
                                    None => found.push((t.clone(), 1 << k)),
                                }
                            }
                            false
                        });
                    }
                    found
                },
            )
            .collect();
        let mut out: Tuples = Vec::new();
        for (ci, found) in chunks.into_iter().enumerate() {
            for (t, w) in found {
                let set = match out.iter_mut().position(|(u, _)| *u == t) {
                    Some(i) => &mut out[i].1,
                    None => {
                        out.push((t, FixedBitSet::with_capacity(self.facts.len())));
                        let last = out.len() - 1;
                        &mut out[last].1
                    }
                };
                let mut w = w;
                while w != 0 {
                    set.insert(ci * W + w.trailing_zeros() as usize);
                    w &= w - 1;
                }
            }
        }
        // In order of first appearance (example order), whatever the chunk order found.
        out.sort_by_key(|(_, set)| set.ones().next());
        out
    }

    /// Per example on which `comp` (a component) holds, the least (`le`) or greatest value of
    /// `var` over its solutions, sorted once from the side the comparison keeps (ascending for
    /// `<=`; ties by example order). A cut on any subset of examples is a scan of this list.
    fn sorted_extremes(&self, comp: &[CLit], var: u32, le: bool) -> Arc<Vec<(u32, f64)>> {
        let key = format!("{}|{var}{le}", exact_key(comp));
        if let Some(hit) = self.cache.borrow().extremes.get(&key) {
            return hit.clone();
        }
        let mut vals = self.extremes_uncached(comp, var, le);
        // One sort on integer keys: the value's total-order bits (negated for `>=`, so both
        // sides sort ascending), then the example.
        vals.par_sort_unstable_by_key(|&(e, x)| {
            let k = ordered_bits(x);
            (if le { k } else { !k }, e)
        });
        let vals = Arc::new(vals);
        self.cache.borrow_mut().extremes.insert(key, vals.clone());
        vals
    }

    fn extremes_uncached(&self, comp: &[CLit], var: u32, le: bool) -> Vec<(u32, f64)> {
        self.facts
            .par_iter()
            .enumerate()
            .map_init(
                || fresh_binding(self.insts),
                |b, (e, f)| {
                    let mut best: Option<f64> = None;
                    solve(self.insts, f, comp, b, &mut |b| {
                        if let Some(Some(Value::Num(x))) = b.get(var as usize) {
                            if !x.is_nan() {
                                best = Some(match best {
                                    Some(y) if le => y.min(*x),
                                    Some(y) => y.max(*x),
                                    None => *x,
                                });
                            }
                        }
                        false
                    });
                    best.map(|x| (e as u32, x))
                },
            )
            .flatten()
            .collect()
    }

    /// The component of `clause` that binds `var` (the literals linked to its producer).
    fn component_of(&self, clause: &[CLit], var: u32) -> Vec<CLit> {
        let binds = |l: &CLit| match l {
            CLit::Call { inst, .. } => self
                .insts
                .insts
                .get(*inst as usize)
                .is_some_and(|i| i.outputs.contains(&var)),
            CLit::Cmp { .. } => false,
        };
        components(self.insts, clause)
            .into_iter()
            .find(|c| c.iter().any(binds))
            .unwrap_or_default()
    }

    /// The cuts `var <= c` (`le`) or `var >= c` refining `parent_clause` (covering `parent`):
    /// the best one first, then the widest cuts keeping [`KEEP_POSITIVES`] of the parent's
    /// positives (those that differ from the best and from each other); empty when no cut
    /// separates anything.
    ///
    /// The best cut alone is not enough for a rule with several thresholds: a literal that is
    /// only half of an interval (`D <= 0.9 m` of "some landmark within 0.9 m and 0.45 rad of
    /// straight ahead") scores badly on its own, so the best cut of the first threshold is a
    /// narrow one and the interval is never reached. The wider cuts give the search those
    /// halves to refine.
    fn cuts(
        &self,
        parent: &FixedBitSet,
        parent_clause: &[CLit],
        var: u32,
        le: bool,
        pos: &FixedBitSet,
    ) -> Vec<Found> {
        let comp = self.component_of(parent_clause, var);
        let vals = self.sorted_extremes(&comp, var, le);
        let total = parent.count_ones(..);
        let positives = parent.intersection_count(pos);
        let len = parent_clause.len() + 1;
        let (mut p, mut n) = (0usize, 0usize);
        // (acceptable, score, coverage, index in `vals` of the last kept example)
        let mut best: Option<(bool, f64, usize, usize)> = None;
        // Per share of KEEP_POSITIVES, the first cut keeping that share (an index in `vals`).
        let mut wide: Vec<Option<usize>> = vec![None; KEEP_POSITIVES.len()];
        // The examples of `parent`, in the order the comparison keeps them.
        let mut it = vals
            .iter()
            .enumerate()
            .filter(|(_, (e, _))| parent.contains(*e as usize))
            .peekable();
        while let Some(&(_, &(_, v))) = it.peek() {
            let mut last = 0;
            while let Some(&(k, &(e, x))) = it.peek() {
                if x != v {
                    break;
                }
                if pos.contains(e as usize) {
                    p += 1;
                } else {
                    n += 1;
                }
                last = k;
                it.next();
            }
            // A cut must leave out at least `minpos` examples: one that only drops a few is
            // fitting the noise of single examples, not a boundary.
            if p + n + self.settings.minpos.max(1) > total {
                break;
            }
            let acc = self.settings.acceptable(p, n);
            let score = self.settings.score(p, n, len);
            let better = match best {
                None => true,
                Some((ba, bs, bc, _)) => {
                    (acc, score, p + n).partial_cmp(&(ba, bs, bc)) == Some(Ordering::Greater)
                }
            };
            if better {
                best = Some((acc, score, p + n, last));
            }
            for (share, slot) in KEEP_POSITIVES.iter().zip(wide.iter_mut()) {
                if slot.is_none() && p as f64 >= share * positives as f64 && p > 0 {
                    *slot = Some(last);
                }
            }
        }
        let Some((_, _, _, best_last)) = best else {
            return Vec::new();
        };
        let mut lasts = vec![best_last];
        for last in wide.into_iter().flatten() {
            if !lasts.contains(&last) {
                lasts.push(last);
            }
        }
        lasts
            .into_iter()
            .map(|last| {
                let inner = vals[last].1;
                let outer = vals[last + 1..]
                    .iter()
                    .find(|(e, _)| parent.contains(*e as usize))
                    .map(|(_, x)| *x);
                let c = match outer {
                    Some(outer) if le => simplest_at_least(inner, outer),
                    Some(outer) => -simplest_at_least(-inner, -outer),
                    None => inner,
                };
                let mut covered = FixedBitSet::with_capacity(self.facts.len());
                for (e, _) in &vals[..=last] {
                    if parent.contains(*e as usize) {
                        covered.insert(*e as usize);
                    }
                }
                let mut clause = parent_clause.to_vec();
                clause.push(CLit::Cmp { var, le, c });
                self.found(clause, covered, pos)
            })
            .collect()
    }

    /// The children of a clause.
    fn refine(
        &self,
        node: &Found,
        seed: &[bool],
        pos: &FixedBitSet,
        seen: &mut BTreeSet<String>,
    ) -> Vec<Found> {
        let mut out = Vec::new();
        let bound = bound_vars(self.insts, &node.clause);
        let used: Vec<u32> = node
            .clause
            .iter()
            .filter_map(|l| match l {
                CLit::Call { inst, .. } => Some(*inst),
                CLit::Cmp { .. } => None,
            })
            .collect();
        for (ii, inst) in self.insts.insts.iter().enumerate() {
            if !seed.get(ii).copied().unwrap_or(false) || used.contains(&(ii as u32)) {
                continue;
            }
            let inputs_bound = inst.inputs.iter().all(|i| match i {
                Input::Var(v) => bound[*v as usize],
                Input::Const(_) => true,
            });
            if !inputs_bound {
                continue;
            }
            let const_outs: Vec<(u32, u32)> = inst
                .outputs
                .iter()
                .enumerate()
                .filter(|(_, v)| self.insts.vars[**v as usize].constant)
                .map(|(k, v)| (k as u32, *v))
                .collect();
            let mut clause = node.clause.clone();
            clause.push(CLit::Call {
                inst: ii as u32,
                consts: vec![],
            });
            if const_outs.is_empty() {
                if !seen.insert(clause_key(&clause)) {
                    continue;
                }
                let covered = self.cover(&node.covered, &clause);
                out.push(self.found(clause, covered, pos));
                continue;
            }
            // One child per tuple of `#` values the covered examples take, in order of first
            // appearance (example order), so the choice is deterministic.
            let vars: Vec<u32> = const_outs.iter().map(|(_, v)| *v).collect();
            // The component of the new literal (the last of its group, as groups keep order).
            let comp = components(self.insts, &clause)
                .into_iter()
                .find(|g| g.last() == clause.last())
                .unwrap_or_default();
            let tuples = self.collect(&comp, &vars);
            let mut children: Vec<(usize, &Vec<Value>, FixedBitSet)> = Vec::new();
            for (t, set) in tuples.iter() {
                let mut covered = node.covered.clone();
                covered.intersect_with(set);
                if let Some(first) = covered.ones().next() {
                    children.push((first, t, covered));
                }
            }
            children.sort_by_key(|(first, _, _)| *first);
            for (_, t, covered) in children {
                let mut c = node.clause.clone();
                c.push(CLit::Call {
                    inst: ii as u32,
                    consts: const_outs
                        .iter()
                        .map(|(k, _)| *k)
                        .zip(t.iter().copied())
                        .collect(),
                });
                if !seen.insert(clause_key(&c)) {
                    continue;
                }
                out.push(self.found(c, covered, pos));
            }
        }
        for (v, var) in self.insts.vars.iter().enumerate() {
            if !bound[v] || var.constant || !self.compare.contains(&var.ty) {
                continue;
            }
            for le in [true, false] {
                let dup = node
                    .clause
                    .iter()
                    .any(|l| matches!(l, CLit::Cmp { var: w, le: l2, .. } if *w == v as u32 && *l2 == le));
                if dup {
                    continue;
                }
                for f in self.cuts(&node.covered, &node.clause, v as u32, le, pos) {
                    if seen.insert(clause_key(&f.clause)) {
                        out.push(f);
                    }
                }
            }
        }
        out
    }

    /// The best acceptable rule for the class whose examples are `pos`, among the examples in
    /// `remaining`, saturating `seed` (an example of the class).
    pub fn best_rule(
        &self,
        remaining: &FixedBitSet,
        pos: &FixedBitSet,
        seed: usize,
    ) -> Option<Found> {
        let seed_facts = self.facts.get(seed)?;
        let bottom: Vec<bool> = (0..self.insts.insts.len())
            .map(|i| seed_facts.holds(i))
            .collect();
        let max_body = self.settings.clauselength.saturating_sub(1);
        let root = self.found(Vec::new(), remaining.clone(), pos);
        let mut nodes: Vec<Option<Node>> = vec![Some(Node { found: root })];
        let mut heap = BinaryHeap::new();
        heap.push((
            Key(nodes[0].as_ref()?.found.score, Reverse(0), Reverse(0)),
            0usize,
        ));
        let mut seen: BTreeSet<String> = BTreeSet::new();
        seen.insert(String::new());
        let mut best: Option<Found> = None;
        let mut evaluated = 0usize;
        'search: while let Some((_, at)) = heap.pop() {
            let Some(node) = nodes.get_mut(at).and_then(Option::take) else {
                continue;
            };
            let f = &node.found;
            if f.clause.len() >= max_body || f.p < self.settings.minpos.max(1) {
                continue;
            }
            if let Some(b) = &best {
                if self.settings.bound(f.p, f.clause.len()) <= b.score {
                    continue;
                }
            }
            for child in self.refine(f, &bottom, pos, &mut seen) {
                evaluated += 1;
                if child.p == 0 {
                    continue;
                }
                if self.settings.acceptable(child.p, child.n) {
                    let better = match &best {
                        None => true,
                        Some(b) => {
                            child.score > b.score
                                || (child.score == b.score && child.clause.len() < b.clause.len())
                        }
                    };
                    if better {
                        best = Some(child.clone());
                    }
                }
                let id = nodes.len();
                let key = Key(child.score, Reverse(child.clause.len()), Reverse(id));
                nodes.push(Some(Node { found: child }));
                heap.push((key, id));
                if evaluated >= self.settings.nodes {
                    break 'search;
                }
            }
        }
        best
    }
}

/// The shares of a clause's positives that the wider cuts of a threshold keep (besides the
/// best cut): see `Space::cuts`.
pub const KEEP_POSITIVES: [f64; 3] = [0.75, 0.9, 1.0];

/// `x`'s bits mapped so that unsigned order is `f64::total_cmp` order.
fn ordered_bits(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | (1 << 63)
    }
}

/// The number with the fewest decimals in `[lo, hi)` (`lo` itself when none is shorter).
pub fn simplest_at_least(lo: f64, hi: f64) -> f64 {
    if lo.partial_cmp(&hi) != Some(Ordering::Less) {
        return lo;
    }
    for d in 0..=15 {
        let scale = 10f64.powi(d);
        let t = (lo * scale).ceil() / scale;
        if t >= lo && t < hi {
            return t;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::simplest_at_least;

    #[test]
    fn simplest_number_in_an_interval() {
        assert_eq!(simplest_at_least(-0.3561, -0.3443), -0.35);
        assert_eq!(simplest_at_least(0.4871, 0.4932), 0.49);
        assert_eq!(simplest_at_least(0.2, 5.0), 1.0);
        assert_eq!(simplest_at_least(1.0, 1.0), 1.0);
        assert_eq!(simplest_at_least(0.123456, 0.123457), 0.123456);
    }
}
