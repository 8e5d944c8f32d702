//! One grammar per sequence: repeatedly the pair of maximum support becomes a rule and its
//! occurrences are replaced by the rule's non-terminal, until no pair repeats `t` times.
//!
//! # Why pairs (and how longer n-grams arise)
//!
//! The paper grows candidate n-grams by length, Apriori style, keeping only those whose support
//! can still beat the current maximum. Support is anti-monotone: every non-overlapping
//! occurrence of an n-gram contains a non-overlapping occurrence of its first pair, so no
//! n-gram is more frequent than its pairs and the maximum support is always reached by a pair.
//! Read literally (a longer candidate is kept only if it can be *higher*), the paper's step
//! therefore always selects a pair, which is Re-Pair's step; that is what this module does,
//! with Re-Pair's data structures so that nothing is ever rescanned.
//!
//! N-grams longer than two arise as rules over non-terminals: for `a b c` repeated, `R1 -> a b`
//! is made first and then `R2 -> R1 c` with the same support. When [`InduceOptions::flatten`]
//! is set (the default), a rule used exactly once, inside another rule's body, is inlined
//! there afterwards, so the result is `R2 -> a b c`: the flat n-gram the paper's rules show.
//! Rules used from the start sequence are never inlined into it, so `S` keeps the Re-Pair
//! guarantee that no pair occurs `t` times in it.
//!
//! # Tie-breaks
//!
//! Among pairs of equal support the one whose first remaining occurrence is leftmost wins (a
//! position holds one pair occurrence, so this is a total order). Occurrences are replaced left
//! to right; for a pair `x x` inside a run of `x` that gives `⌊len/2⌋` replacements, which is
//! exactly the pair's support.
//!
//! # Data structures and cost
//!
//! The sequence is a doubly linked list over the input positions, one 16-byte record each
//! (symbol, neighbours, and the id of the pair whose occurrence starts there). Replacing one
//! occurrence touches only the two neighbouring pairs (their supports drop by one, or for runs
//! `x x` by what the shrunken run loses) and creates the two pairs with the new non-terminal.
//! All of a pair's occurrences arise in one pass (the input's in the first, a pair with the
//! new symbol `x` in `x`'s pass), left to right; so once a pass is over, the occurrences of each
//! pair it made that reached support `t` are written, in position order, to one contiguous
//! segment of an arena (a counting sort of the pass's appends). Pairs below `t` then are dead:
//! a pair of two existing symbols never gains an occurrence, so they keep only their support
//! counter (4 bytes). Occurrences are deleted lazily: a segment entry counts only while its
//! position still records that pair, so losing an occurrence costs nothing beyond the position
//! record the replacement touches anyway, and a pass reads its pair's positions from an array
//! instead of chasing list links. A max-heap keyed by (support, leftmost occurrence) holds one
//! entry per pair of support `≥ t`; an existing pair's key only gets worse, so an entry found
//! stale on top is pushed again with its current key (lazy update). Every change is O(1) plus
//! heap operations, O(n log n) over the whole induction; the heap stays small (its pairs are
//! the repeated ones), and what grows with `n` is the cache misses of touching positions at
//! random places (BENCHMARKS.md).

use super::{Grammar, Sym, Terminal};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

#[cfg(test)]
mod oracle;
#[cfg(test)]
mod tests;

/// Parameters of the induction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InduceOptions {
    /// The minimum support `t` for a pair to become a rule (at least 2).
    pub min_support: u32,
    /// Inline rules used exactly once inside another rule's body (see the module docs).
    pub flatten: bool,
}

impl Default for InduceOptions {
    fn default() -> Self {
        Self {
            min_support: 2,
            flatten: true,
        }
    }
}

const NIL: u32 = u32::MAX;

/// The longest sequence induced: positions and pair ids are u32, and a sequence of `n` symbols
/// makes at most `3n` pairs (`n - 1` adjacencies, two new pairs per replacement, at most
/// `n - 1` replacements). Longer input is cut here; it would not fit the rest of the pipeline.
const MAX_LEN: usize = (u32::MAX / 3 - 1) as usize;

/// One live input position (a merged-away one keeps `pair_at == NIL` and is never reached).
/// Four to a cache line: the neighbours a replacement touches are usually in the same one.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(16))]
struct Pos {
    /// Terminals below `terminals`, rule `k` at `terminals + k`.
    sym: u32,
    prev: u32,
    next: u32,
    /// The pair whose occurrence starts here (with `next`), or NIL at the last position.
    pair_at: u32,
}

/// A pair that reached support `t`: its symbols and its occurrences `occ[cursor..end]` (the
/// entries before `cursor` are known to be stale).
#[derive(Debug, Clone, Copy)]
struct Candidate {
    pair: u32,
    left: u32,
    right: u32,
    cursor: u32,
    end: u32,
}

struct Engine {
    pos: Vec<Pos>,
    /// For runs of one symbol of length at least 2, at the run's two ends: its length and
    /// the other end. Elsewhere stale or zero; a run is recognised by its symbols first.
    runs: Vec<[u32; 2]>,
    /// The support of every pair ever made, by pair id (non-overlapping occurrences; for
    /// `x x`, `⌊len/2⌋` summed over runs). Only candidates' supports matter once their pass
    /// is over.
    support: Vec<u32>,
    candidates: Vec<Candidate>,
    /// The candidates' occurrence segments.
    occ: Vec<u32>,
    /// Max-heap of (support, leftmost occurrence, candidate index).
    heap: BinaryHeap<(u32, Reverse<u32>, u32)>,
    /// Pairs `(c, X)` and `(X, c)` of the rule symbol `X` being made, indexed by `c`; a slot
    /// is valid when its stamp is `X`.
    with_left: Vec<(u32, u32)>,
    with_right: Vec<(u32, u32)>,
    /// The current pass: the symbols of the pairs it made (ids from `base` on), and its
    /// appends (pair id, position) in order.
    made: Vec<(u32, u32)>,
    appends: Vec<(u32, u32)>,
    /// Scratch for the counting sort of appends.
    counts: Vec<u32>,
    terminals: u32,
    min_support: u32,
}

/// Induce the grammar of one sequence. The result derives `seq` exactly; no pair occurs
/// `min_support` times (non-overlapping) in its start sequence.
pub fn induce(seq: &[Terminal], options: &InduceOptions) -> Grammar {
    let min_support = options.min_support.max(2);
    let n = seq.len().min(MAX_LEN);
    let seq = &seq[..n];
    if n < 2 {
        return Grammar::from_parts(Vec::new(), seq.iter().map(|&t| Sym::T(t)).collect());
    }
    let terminals = seq.iter().copied().max().map_or(0, |m| m.saturating_add(1));
    let mut e = Engine::new(seq, terminals, min_support);
    let mut rules: Vec<(u32, u32)> = Vec::new();
    while let Some((support, Reverse(head), c)) = e.heap.pop() {
        let Some(&cand) = e.candidates.get(c as usize) else {
            continue;
        };
        let now = e.support[cand.pair as usize];
        if now < min_support {
            continue;
        }
        let first = e.head(c);
        if now != support || first != head {
            e.heap.push((now, Reverse(first), c));
            continue;
        }
        let Some(x) = u32::try_from(rules.len())
            .ok()
            .and_then(|k| terminals.checked_add(k))
            .filter(|&x| x != NIL)
        else {
            break;
        };
        rules.push((cand.left, cand.right));
        e.replace(c, x);
    }
    e.finish(&rules, options.flatten)
}

impl Engine {
    fn new(seq: &[Terminal], terminals: u32, min_support: u32) -> Self {
        let n = seq.len();
        let last = (n - 1) as u32;
        let mut e = Engine {
            pos: seq
                .iter()
                .enumerate()
                .map(|(i, &sym)| {
                    let i = i as u32;
                    Pos {
                        sym,
                        prev: i.wrapping_sub(1),
                        next: if i == last { NIL } else { i + 1 },
                        pair_at: NIL,
                    }
                })
                .collect(),
            runs: vec![[0, 0]; n],
            support: Vec::new(),
            candidates: Vec::new(),
            occ: Vec::new(),
            heap: BinaryHeap::new(),
            with_left: Vec::new(),
            with_right: Vec::new(),
            made: Vec::new(),
            appends: Vec::new(),
            counts: Vec::new(),
            terminals,
            min_support,
        };
        // Runs of equal symbols (length 2 or more).
        let mut start = 0;
        for i in 1..=n {
            if i == n || seq[i] != seq[start] {
                if i - start >= 2 {
                    let len = (i - start) as u32;
                    e.runs[start] = [len, (i - 1) as u32];
                    e.runs[i - 1] = [len, start as u32];
                }
                start = i;
            }
        }
        // Every adjacency is an occurrence; supports: one each, runs ⌊len/2⌋. Pair ids come
        // from a dense table for alphabets of up to 2048 terms, else from a hash map.
        let dense = terminals <= 2048;
        let mut table: Vec<u32> = if dense {
            vec![NIL; (terminals * terminals) as usize]
        } else {
            Vec::new()
        };
        let mut ids: HashMap<(u32, u32), u32> = HashMap::new();
        for i in 0..n - 1 {
            let key = (seq[i], seq[i + 1]);
            let slot = if dense {
                &mut table[(key.0 * terminals + key.1) as usize]
            } else {
                ids.entry(key).or_insert(NIL)
            };
            if *slot == NIL {
                *slot = e.support.len() as u32;
                e.support.push(0);
                e.made.push(key);
            }
            let id = *slot;
            e.pos[i].pair_at = id;
            if key.0 != key.1 {
                e.support[id as usize] += 1;
            } else if i == 0 || seq[i - 1] != key.0 {
                // i starts a run of key.0.
                e.support[id as usize] += e.runs[i][0] / 2;
            }
        }
        let pos = &e.pos;
        let appends = (0..n - 1).map(|i| (pos[i].pair_at, i as u32));
        index_pass(
            0,
            appends,
            &mut e.counts,
            &mut e.occ,
            &e.support,
            &e.made,
            min_support,
            &mut e.candidates,
        );
        e.made.clear();
        e.push_candidates(0);
        e
    }

    /// The leftmost remaining occurrence of candidate `c` (skipping the stale entries for good).
    fn head(&mut self, c: u32) -> u32 {
        let Some(cand) = self.candidates.get_mut(c as usize) else {
            return NIL;
        };
        while cand.cursor < cand.end {
            let i = self.occ[cand.cursor as usize];
            if self.pos[i as usize].pair_at == cand.pair {
                return i;
            }
            cand.cursor += 1;
        }
        NIL
    }

    /// Push the candidates from index `from` on into the heap.
    fn push_candidates(&mut self, from: usize) {
        for c in from..self.candidates.len() {
            let c = c as u32;
            let head = self.head(c);
            let pair = self.candidates[c as usize].pair;
            self.heap
                .push((self.support[pair as usize], Reverse(head), c));
        }
    }

    /// The pair `(c, x)` (`right_side == false`) or `(x, c)` of the new symbol `x`.
    fn fresh(&mut self, x: u32, c: u32, right_side: bool) -> u32 {
        let table = if right_side {
            &mut self.with_right
        } else {
            &mut self.with_left
        };
        if table.len() <= c as usize {
            table.resize(c as usize + 1, (NIL, NIL));
        }
        let slot = table[c as usize];
        if slot.0 == x {
            return slot.1;
        }
        let id = self.support.len() as u32;
        self.support.push(0);
        self.made.push(if right_side { (x, c) } else { (c, x) });
        table[c as usize] = (x, id);
        id
    }

    /// Replace every occurrence of candidate `c`, left to right, by the new symbol `x`.
    fn replace(&mut self, c: u32, x: u32) {
        let Some(&Candidate {
            pair: id,
            left: a,
            right: b,
            cursor,
            end,
        }) = self.candidates.get(c as usize)
        else {
            return;
        };
        let base = self.support.len() as u32;
        self.made.clear();
        self.appends.clear();
        for k in cursor..end {
            let i = self.occ[k as usize];
            if self.pos[i as usize].pair_at != id {
                // Lost since it was recorded (for `x x`: consumed with the one before it).
                continue;
            }
            let Pos {
                prev: p, next: j, ..
            } = self.pos[i as usize];
            let q = self.pos[j as usize].next;
            // The left neighbour's pair (s[p], a) loses this occurrence.
            if p != NIL && self.pos[p as usize].pair_at != NIL {
                let lp = self.pos[p as usize].pair_at;
                if self.pos[p as usize].sym == a {
                    // a != b here (for a == b, i starts its run): the run of a ends at i.
                    let start = self.runs[i as usize][1];
                    self.shrink_run(lp, start, p);
                } else {
                    self.support[lp as usize] -= 1;
                }
            }
            // The right neighbour's pair (b, s[q]) loses this occurrence.
            let rp = self.pos[j as usize].pair_at;
            if q != NIL && rp != NIL {
                if rp == id {
                    // The overlapping next occurrence of `x x` in a run: consumed with it.
                } else if self.pos[q as usize].sym == b {
                    // The run of b starts at j.
                    let end = self.runs[j as usize][1];
                    self.shrink_run(rp, end, q);
                } else {
                    self.support[rp as usize] -= 1;
                }
            }
            // Merge j into i.
            self.pos[j as usize].pair_at = NIL;
            self.pos[i as usize].sym = x;
            self.pos[i as usize].next = q;
            self.pos[i as usize].pair_at = NIL;
            if q != NIL {
                self.pos[q as usize].prev = i;
            }
            if p != NIL {
                let cp = self.pos[p as usize].sym;
                let np = self.fresh(x, cp, false);
                self.pos[p as usize].pair_at = np;
                self.appends.push((np, p));
                if cp == x {
                    // p ends the run of x made so far; extend it to i.
                    let pp = self.pos[p as usize].prev;
                    let [len, start] = if pp != NIL && self.pos[pp as usize].sym == x {
                        self.runs[p as usize]
                    } else {
                        [1, p]
                    };
                    // An odd run made even gains one occurrence.
                    self.support[np as usize] += len % 2;
                    self.set_run(start, i, len + 1);
                } else {
                    self.support[np as usize] += 1;
                }
            }
            if q != NIL {
                let cq = self.pos[q as usize].sym;
                let nq = self.fresh(x, cq, true);
                self.pos[i as usize].pair_at = nq;
                self.appends.push((nq, i));
                self.support[nq as usize] += 1;
            }
        }
        self.support[id as usize] = 0;
        let from = self.candidates.len();
        let appends = self.appends.iter().copied();
        index_pass(
            base,
            appends,
            &mut self.counts,
            &mut self.occ,
            &self.support,
            &self.made,
            self.min_support,
            &mut self.candidates,
        );
        self.push_candidates(from);
    }

    /// A run of one symbol loses the end opposite `keep_end` and now ends at `new_end`.
    fn shrink_run(&mut self, pair: u32, keep_end: u32, new_end: u32) {
        let len = self.runs[keep_end as usize][0];
        self.support[pair as usize] -= len / 2 - (len - 1) / 2;
        self.set_run(keep_end, new_end, len - 1);
    }

    fn set_run(&mut self, one: u32, other: u32, len: u32) {
        self.runs[one as usize] = [len, other];
        self.runs[other as usize] = [len, one];
    }

    /// The grammar: rules in creation order, single-use rules inlined into bodies if asked.
    fn finish(&self, rules: &[(u32, u32)], flatten: bool) -> Grammar {
        let t = self.terminals;
        let as_sym = |s: u32| if s < t { Sym::T(s) } else { Sym::N(s - t) };
        let mut start = Vec::new();
        let mut i = 0;
        while i != NIL {
            start.push(as_sym(self.pos[i as usize].sym));
            i = self.pos[i as usize].next;
        }
        let bodies: Vec<Vec<Sym>> = rules
            .iter()
            .map(|&(l, r)| vec![as_sym(l), as_sym(r)])
            .collect();
        if flatten {
            inline_single_use(bodies, start)
        } else {
            Grammar::from_parts(bodies, start)
        }
    }
}

/// The end of a pass: the pairs it made (ids `base..`, symbols in `made`) that reached
/// `min_support` become candidates, their occurrences copied from the pass's `appends` (in
/// position order per pair) into one segment each of `occ`, by a counting sort.
#[allow(clippy::too_many_arguments)]
fn index_pass(
    base: u32,
    appends: impl Iterator<Item = (u32, u32)> + Clone,
    counts: &mut Vec<u32>,
    occ: &mut Vec<u32>,
    support: &[u32],
    made: &[(u32, u32)],
    min_support: u32,
    candidates: &mut Vec<Candidate>,
) {
    let live = |id: u32| support[id as usize] >= min_support;
    counts.clear();
    counts.resize(made.len(), 0);
    for (id, _) in appends.clone() {
        if live(id) {
            counts[(id - base) as usize] += 1;
        }
    }
    let mut total = occ.len() as u32;
    for (k, (count, &(left, right))) in counts.iter_mut().zip(made).enumerate() {
        let pair = base + k as u32;
        if live(pair) {
            candidates.push(Candidate {
                pair,
                left,
                right,
                cursor: total,
                end: total + *count,
            });
            *count = total;
            total += candidates.last().map_or(0, |c| c.end - c.cursor);
        }
    }
    occ.resize(total as usize, 0);
    for (id, i) in appends {
        if live(id) {
            let slot = &mut counts[(id - base) as usize];
            occ[*slot as usize] = i;
            *slot += 1;
        }
    }
}

/// Inline every rule referenced exactly once, from another rule's body, into that body; keep
/// the rest, renumbered in creation order.
fn inline_single_use(bodies: Vec<Vec<Sym>>, start: Vec<Sym>) -> Grammar {
    let k = bodies.len();
    let mut in_bodies = vec![0u32; k];
    let mut in_start = vec![0u32; k];
    for body in &bodies {
        for s in body {
            if let Sym::N(r) = *s {
                in_bodies[r as usize] += 1;
            }
        }
    }
    for s in &start {
        if let Sym::N(r) = *s {
            in_start[r as usize] += 1;
        }
    }
    let inlined: Vec<bool> = (0..k)
        .map(|r| in_start[r] == 0 && in_bodies[r] == 1)
        .collect();
    // Bodies refer to earlier rules only, so one pass in order sees expanded bodies.
    let mut expanded: Vec<Vec<Sym>> = Vec::with_capacity(k);
    let mut new_index = vec![NIL; k];
    let mut kept = 0u32;
    for (r, body) in bodies.iter().enumerate() {
        let mut out = Vec::with_capacity(body.len());
        for s in body {
            match *s {
                Sym::N(c) if inlined[c as usize] => {
                    out.append(&mut expanded[c as usize]);
                }
                Sym::N(c) => out.push(Sym::N(new_index[c as usize])),
                Sym::T(_) => out.push(*s),
            }
        }
        if !inlined[r] {
            new_index[r] = kept;
            kept += 1;
        }
        expanded.push(out);
    }
    let rules: Vec<Vec<Sym>> = expanded
        .into_iter()
        .zip(&inlined)
        .filter(|(_, &gone)| !gone)
        .map(|(b, _)| b)
        .collect();
    let start = start
        .into_iter()
        .map(|s| match s {
            Sym::N(c) => Sym::N(new_index[c as usize]),
            t => t,
        })
        .collect();
    Grammar::from_parts(rules, start)
}
