//! The induction as it was before the array-based engine (a heap of pairs and doubly linked
//! occurrence lists threaded through 32-byte position records), kept unchanged as the test
//! oracle: the engine in the parent module must return the same grammar on every input.

use super::{inline_single_use, InduceOptions};
use crate::foseq::{Grammar, Sym, Terminal};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

const NIL: u32 = u32::MAX;

/// A pair of symbols (terminals and rule symbols in one id space) and its occurrences.
#[derive(Debug, Clone)]
struct Pair {
    left: u32,
    right: u32,
    /// Non-overlapping occurrences (for `x x`, `⌊len/2⌋` summed over runs).
    support: u32,
    head: u32,
    tail: u32,
}

/// Everything about one input position, in one aligned 32-byte record: replacing an
/// occurrence touches a handful of positions spread over the sequence, and one cache line
/// each is what keeps a million-symbol induction fast. (Lazy deletion from singly linked
/// lists in a separate node arena, tried instead, was 1.45x slower: traversals then touch
/// the arena and the positions both.)
#[derive(Debug, Clone, Copy)]
#[repr(C, align(32))]
struct Pos {
    /// Symbol at this live position: terminals below `terminals`, rule `k` at `terminals + k`.
    sym: u32,
    prev: u32,
    next: u32,
    /// The pair whose occurrence starts here (with `next`), or NIL.
    pair_at: u32,
    occ_prev: u32,
    occ_next: u32,
    /// For runs of one symbol, valid at the run's two ends: its length and the other end.
    run_len: u32,
    run_other: u32,
}

struct Engine {
    pos: Vec<Pos>,
    pairs: Vec<Pair>,
    heap: BinaryHeap<(u32, Reverse<u32>, u32)>,
    /// Pairs `(c, X)` and `(X, c)` of the rule symbol `X` being made, indexed by `c`; a slot
    /// is valid when its stamp is `X`.
    with_left: Vec<(u32, u32)>,
    with_right: Vec<(u32, u32)>,
    /// The pairs made by the current pass (kept to reuse the allocation).
    made: Vec<u32>,
    terminals: u32,
    min_support: u32,
}

/// Induce the grammar of one sequence. The result derives `seq` exactly; no pair occurs
/// `min_support` times (non-overlapping) in its start sequence.
pub(super) fn induce(seq: &[Terminal], options: &InduceOptions) -> Grammar {
    let min_support = options.min_support.max(2);
    // Positions are u32; a longer sequence is cut into u32-sized blocks would be needed, but a
    // sequence of 4 billion terms does not fit the rest of the pipeline either.
    let n = seq.len().min(NIL as usize - 1);
    let seq = &seq[..n];
    if n < 2 {
        return Grammar::from_parts(Vec::new(), seq.iter().map(|&t| Sym::T(t)).collect());
    }
    let terminals = seq.iter().copied().max().map_or(0, |m| m.saturating_add(1));
    let mut e = Engine::new(seq, terminals, min_support);
    let mut rules: Vec<(u32, u32)> = Vec::new();
    while let Some((support, Reverse(head), id)) = e.heap.pop() {
        let p = &e.pairs[id as usize];
        if p.support < min_support {
            continue;
        }
        if p.support != support || p.head != head {
            let key = (p.support, Reverse(p.head), id);
            e.heap.push(key);
            continue;
        }
        let Some(x) = u32::try_from(rules.len())
            .ok()
            .and_then(|k| terminals.checked_add(k))
            .filter(|&x| x != NIL)
        else {
            break;
        };
        rules.push((p.left, p.right));
        e.replace(id, x);
    }
    e.finish(&rules, options.flatten)
}

impl Engine {
    fn new(seq: &[Terminal], terminals: u32, min_support: u32) -> Self {
        let n = seq.len();
        let mut e = Engine {
            pos: seq
                .iter()
                .enumerate()
                .map(|(i, &sym)| {
                    let i = i as u32;
                    Pos {
                        sym,
                        prev: i.wrapping_sub(1),
                        next: i + 1,
                        pair_at: NIL,
                        occ_prev: NIL,
                        occ_next: NIL,
                        run_len: 1,
                        run_other: i,
                    }
                })
                .collect(),
            pairs: Vec::new(),
            heap: BinaryHeap::new(),
            with_left: Vec::new(),
            with_right: Vec::new(),
            made: Vec::new(),
            terminals,
            min_support,
        };
        e.pos[0].prev = NIL;
        e.pos[n - 1].next = NIL;
        // Runs of equal symbols.
        let mut start = 0;
        for i in 1..=n {
            if i == n || seq[i] != seq[start] {
                let len = (i - start) as u32;
                e.pos[start].run_len = len;
                e.pos[i - 1].run_len = len;
                e.pos[start].run_other = (i - 1) as u32;
                e.pos[i - 1].run_other = start as u32;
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
                *slot = e.pairs.len() as u32;
                e.pairs.push(Pair {
                    left: key.0,
                    right: key.1,
                    support: 0,
                    head: NIL,
                    tail: NIL,
                });
            }
            let id = *slot;
            e.append(id, i as u32);
            if key.0 != key.1 {
                e.pairs[id as usize].support += 1;
            } else if e.pos[i].run_other > i as u32 {
                // i starts a run of key.0.
                e.pairs[id as usize].support += e.pos[i].run_len / 2;
            }
        }
        for (id, p) in e.pairs.iter().enumerate() {
            if p.support >= min_support {
                e.heap.push((p.support, Reverse(p.head), id as u32));
            }
        }
        e
    }

    fn append(&mut self, id: u32, i: u32) {
        let p = &mut self.pairs[id as usize];
        self.pos[i as usize].pair_at = id;
        self.pos[i as usize].occ_next = NIL;
        self.pos[i as usize].occ_prev = p.tail;
        if p.tail == NIL {
            p.head = i;
        } else {
            self.pos[p.tail as usize].occ_next = i;
        }
        p.tail = i;
    }

    /// Unlink the occurrence at `i`, returning its pair.
    fn unlink(&mut self, i: u32) -> u32 {
        let id = self.pos[i as usize].pair_at;
        let (op, on) = (self.pos[i as usize].occ_prev, self.pos[i as usize].occ_next);
        let p = &mut self.pairs[id as usize];
        if op == NIL {
            p.head = on;
        } else {
            self.pos[op as usize].occ_next = on;
        }
        if on == NIL {
            p.tail = op;
        } else {
            self.pos[on as usize].occ_prev = op;
        }
        self.pos[i as usize].pair_at = NIL;
        id
    }

    /// The pair `(c, x)` (`right_side == false`) or `(x, c)` of the new symbol `x`.
    fn fresh(&mut self, x: u32, c: u32, right_side: bool, made: &mut Vec<u32>) -> u32 {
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
        let id = self.pairs.len() as u32;
        let (left, right) = if right_side { (x, c) } else { (c, x) };
        self.pairs.push(Pair {
            left,
            right,
            support: 0,
            head: NIL,
            tail: NIL,
        });
        table[c as usize] = (x, id);
        made.push(id);
        id
    }

    /// Replace every occurrence of pair `id`, left to right, by the new symbol `x`.
    fn replace(&mut self, id: u32, x: u32) {
        let (a, b) = {
            let p = &self.pairs[id as usize];
            (p.left, p.right)
        };
        let mut made = std::mem::take(&mut self.made);
        made.clear();
        loop {
            let i = self.pairs[id as usize].head;
            if i == NIL {
                break;
            }
            let j = self.pos[i as usize].next;
            let p = self.pos[i as usize].prev;
            let q = self.pos[j as usize].next;
            self.unlink(i);
            // The left neighbour's pair (s[p], a) loses this occurrence.
            if p != NIL && self.pos[p as usize].pair_at != NIL {
                let lp = self.unlink(p);
                if self.pos[p as usize].sym == a {
                    // a != b here (for a == b, i starts its run): the run of a ends at i.
                    let start = self.pos[i as usize].run_other;
                    self.shrink_run(lp, start, p);
                } else {
                    self.pairs[lp as usize].support -= 1;
                }
            }
            // The right neighbour's pair (b, s[q]) loses this occurrence.
            if q != NIL && self.pos[j as usize].pair_at != NIL {
                let rp = self.unlink(j);
                if rp == id {
                    // The overlapping next occurrence of `x x` in a run: consumed with it.
                } else if self.pos[q as usize].sym == b {
                    // The run of b starts at j.
                    let end = self.pos[j as usize].run_other;
                    self.shrink_run(rp, end, q);
                } else {
                    self.pairs[rp as usize].support -= 1;
                }
            }
            // Merge j into i.
            self.pos[i as usize].sym = x;
            self.pos[i as usize].next = q;
            if q != NIL {
                self.pos[q as usize].prev = i;
            }
            self.pos[i as usize].run_len = 1;
            self.pos[i as usize].run_other = i;
            if p != NIL {
                let c = self.pos[p as usize].sym;
                let np = self.fresh(x, c, false, &mut made);
                self.append(np, p);
                if c == x {
                    // p ends the run of x made so far; extend it to i.
                    let start = self.pos[p as usize].run_other;
                    let len = self.pos[p as usize].run_len;
                    // An odd run made even gains one occurrence.
                    self.pairs[np as usize].support += len % 2;
                    self.set_run(start, i, len + 1);
                } else {
                    self.pairs[np as usize].support += 1;
                }
            }
            if q != NIL {
                let c = self.pos[q as usize].sym;
                let nq = self.fresh(x, c, true, &mut made);
                self.append(nq, i);
                self.pairs[nq as usize].support += 1;
            }
        }
        self.pairs[id as usize].support = 0;
        for &id in &made {
            let p = &self.pairs[id as usize];
            if p.support >= self.min_support {
                self.heap.push((p.support, Reverse(p.head), id));
            }
        }
        self.made = made;
    }

    /// A run of one symbol loses the end opposite `keep_end` and now ends at `new_end`.
    fn shrink_run(&mut self, pair: u32, keep_end: u32, new_end: u32) {
        let len = self.pos[keep_end as usize].run_len;
        self.pairs[pair as usize].support -= len / 2 - (len - 1) / 2;
        self.set_run(keep_end, new_end, len - 1);
    }

    fn set_run(&mut self, one: u32, other: u32, len: u32) {
        self.pos[one as usize].run_len = len;
        self.pos[other as usize].run_len = len;
        self.pos[one as usize].run_other = other;
        self.pos[other as usize].run_other = one;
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
