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
//! (symbol, neighbours, and the label of the pair whose occurrence starts there). Replacing
//! one occurrence touches only the two neighbouring pairs (their supports drop by one, or for
//! runs `x x` by what the shrunken run loses) and creates the two pairs with the new
//! non-terminal.
//!
//! All of a pair's occurrences arise in one pass (the input's in the first, a pair with the
//! new symbol `x` in `x`'s pass), left to right. A pair of the pass becomes a *candidate* the
//! moment its support reaches `t`: a dense number, its key (support, leftmost occurrence) in
//! a small array that stays in the cache, its few occurrences so far relabelled while their
//! records are still cached, its later ones labelled so from the start. When the pass ends,
//! each candidate's occurrences are copied in position order to one contiguous segment of an
//! arena (a counting sort of the pass's appends, reading no position record), and those
//! still of support `t` enter the queue. A pair that never reached `t` is dead (a pair of
//! two existing symbols never gains an occurrence): it keeps its label and nothing else, and
//! its losses cost nothing. (The first pass, over the whole input, decides at its end.)
//! Occurrences are deleted lazily: a segment entry counts only while its position still
//! carries that candidate's label, so a pass reads its positions from an array (prefetched a
//! few ahead, their misses overlapping) instead of chasing list links, and losing an
//! occurrence touches no other position.
//!
//! Candidates wait in a queue keyed by (support, leftmost occurrence): of support at least
//! 64 in a 4-ary max-heap (`queue.rs`), below it in one bucket per support. The
//! buckets are taken from the top once the heap is empty (no new pair can beat the pair it
//! comes from); a bucket's candidates are sorted once by leftmost occurrence when its turn
//! comes, and those that join it or whose key changed meanwhile wait in a small heap beside
//! the sorted ones. An existing pair's key only gets worse, so an entry found stale when
//! taken is entered again with its current key (lazy update). Every change is O(1) plus
//! queue operations, O(n log n) over the whole induction at most; what grows faster than `n`
//! in practice is the cost of cache misses (BENCHMARKS.md).
//!
//! The three per-position tables (position records, run ends, occurrence segments: 36 bytes
//! a symbol) are read at random places, so on Linux they live on transparent huge pages
//! (`induce/arena.rs`): with 4 KB pages nearly every such read at 10^6 symbols also missed
//! the TLB.
//!
//! The engine this replaced (occurrence lists threaded through 32-byte position records, one
//! binary heap) is kept as the tests' oracle (`induce/oracle.rs`): the same grammar on every
//! input.

use super::{Grammar, Sym, Terminal};
use arena::Arena;
use queue::{key, unkey, Queue};
use std::collections::HashMap;

mod arena;
#[cfg(test)]
mod oracle;
mod queue;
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
/// `Pos::pair_at` of an occurrence of the `k`-th pair ever made, until it becomes a candidate:
/// `PASS + k`. A pair that ended its pass without reaching `t` keeps that label: it can never be chosen,
/// so its support is no longer kept and its occurrences need no relabelling.
const PASS: u32 = 1 << 31;

/// The longest sequence induced: a sequence of `n` symbols makes at most `3n` pairs (`n - 1`
/// adjacencies, two new pairs per replacement, at most `n - 1` replacements), and pair and
/// candidate numbers must stay below [`PASS`]. Longer input is cut here; it would not fit the
/// rest of the pipeline.
const MAX_LEN: usize = (PASS / 3 - 2) as usize;

/// One input position (a merged-away one keeps `pair_at == NIL` and is never reached again).
/// Four to a cache line: the neighbours a replacement touches are often in the same one.
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C, align(16))]
struct Pos {
    /// Terminals below `terminals`, rule `k` at `terminals + k`.
    sym: u32,
    prev: u32,
    next: u32,
    /// The pair whose occurrence starts here (with `next`): a candidate's index, `PASS + k`
    /// (a pair of the current pass, or a dead one), or NIL (the last position).
    pair_at: u32,
}

/// A pair that reached support `t` during its pass: its symbols and its occurrences
/// `occ[cursor..end]`, in position order (the entries before `cursor` are known stale).
#[derive(Debug, Clone, Copy)]
struct Candidate {
    left: u32,
    right: u32,
    cursor: u32,
    end: u32,
}

/// An occurrence of a pair made by the current pass, in the order made: its label then, its
/// position, and the previous append of the same (not yet candidate) pair.
#[derive(Debug, Clone, Copy)]
struct Append {
    label: u32,
    at: u32,
    prev: u32,
}

/// A candidate's key. `support` counts non-overlapping occurrences (for `x x`, `⌊len/2⌋`
/// summed over runs); `head` is its leftmost occurrence, or NIL once that is lost (found
/// again, when asked for, from the candidate's segment).
#[derive(Debug, Clone, Copy)]
struct Stat {
    support: u32,
    head: u32,
}

/// The tables are borrowed from arenas `induce` owns, so an access costs what a `Vec`'s does.
struct Engine<'a> {
    pos: &'a mut [Pos],
    /// For runs of one symbol of length at least 2, at the run's two ends: its length and
    /// the other end. Elsewhere stale or zero; a run is recognised by its symbols first.
    runs: &'a mut [[u32; 2]],
    candidates: Vec<Candidate>,
    /// The candidates' supports and first occurrences, by index: what every replacement and
    /// every heap entry checks, kept apart from the rest so that it stays in the cache.
    stat: Vec<Stat>,
    /// The candidates' occurrence segments, `occ[..occ_len]`. The first pass's take at most
    /// `n - 1` entries, a later pass's at most its appends (two per replacement, and there
    /// are at most `n - 1` replacements in all): `3n` entries always suffice, reserved once
    /// (untouched pages cost nothing) rather than regrown and copied.
    occ: &'a mut [u32],
    occ_len: u32,
    /// The candidates of support at least [`HIGH`]: a max-heap keyed by (support, leftmost
    /// occurrence, index), lazily updated.
    heap: Queue,
    /// The candidates of support `s` below [`HIGH`], once the heap is empty, one level at a
    /// time from the top: `buckets[s]` holds every candidate whose support was `s` when it
    /// was put there (its support may have dropped since: it moves down when next seen).
    buckets: Vec<Vec<u32>>,
    /// The level being taken (0 while the heap is not empty): its candidates sorted by
    /// leftmost occurrence when it began (`sweep`, as `head << 32 | index`, read from
    /// `sweep_at`), and those that joined it or whose leftmost occurrence moved since (`side`,
    /// keyed like the heap).
    level: u32,
    sweep: Vec<u64>,
    sweep_at: usize,
    side: Queue,
    /// Pairs `(c, X)` and `(X, c)` of the rule symbol `X` being made, indexed by `c`; a slot
    /// is valid when its stamp is `X`.
    with_left: Vec<(u32, u32)>,
    with_right: Vec<(u32, u32)>,
    /// The current pass: the label of its first pair (later ones follow), the symbols and
    /// supports of the pairs it made, and its appends (label, position) in order.
    base: u32,
    made: Vec<(u32, u32)>,
    made_support: Vec<u32>,
    appends: Vec<Append>,
    /// Per pair made by the current pass: its candidate number once its support reached `t`
    /// (NIL before), and its latest append before that (NIL if none).
    made_cand: Vec<u32>,
    made_last: Vec<u32>,
    /// The rule symbol the current pass makes, and its first candidate.
    x: u32,
    first: u32,
    /// Scratch for the end of a pass: per made pair of the first pass, its new `pair_at` and
    /// its appends; per new candidate of a later pass, its appends (in `.1`).
    remap: Vec<(u32, u32)>,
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
    let (mut pos, mut runs, mut occ) = (Arena::zeroed(n), Arena::zeroed(n), Arena::zeroed(3 * n));
    let mut e = Engine::new(seq, terminals, min_support, &mut pos, &mut runs, &mut occ);
    let mut rules: Vec<(u32, u32)> = Vec::new();
    while let Some((support, head, c)) = e.next_entry() {
        let Some(&cand) = e.candidates.get(c as usize) else {
            continue;
        };
        let now = e.stat[c as usize].support;
        if now < min_support {
            continue;
        }
        let first = e.head(c);
        if now != support || first != head {
            // Its key got worse since the entry was made: enter it again as it is now.
            e.schedule(c);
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

impl<'a> Engine<'a> {
    /// The engine over `seq`, its tables in `pos` and `runs` (`n` zeroed records each) and
    /// `occ` (`3n`).
    fn new(
        seq: &[Terminal],
        terminals: u32,
        min_support: u32,
        pos: &'a mut [Pos],
        runs: &'a mut [[u32; 2]],
        occ: &'a mut [u32],
    ) -> Self {
        let n = seq.len();
        let last = (n - 1) as u32;
        for (i, (slot, &sym)) in pos.iter_mut().zip(seq).enumerate() {
            let i = i as u32;
            *slot = Pos {
                sym,
                prev: i.wrapping_sub(1),
                next: if i == last { NIL } else { i + 1 },
                pair_at: NIL,
            };
        }
        let mut e = Engine {
            pos,
            runs,
            candidates: Vec::new(),
            stat: Vec::new(),
            occ,
            occ_len: 0,
            heap: Queue::default(),
            buckets: vec![Vec::new(); HIGH as usize],
            level: 0,
            sweep: Vec::new(),
            sweep_at: 0,
            side: Queue::default(),
            with_left: Vec::new(),
            with_right: Vec::new(),
            made: Vec::new(),
            base: PASS,
            made_support: Vec::new(),
            appends: Vec::new(),
            made_cand: Vec::new(),
            made_last: Vec::new(),
            x: NIL,
            first: 0,
            remap: Vec::new(),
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
        // Every adjacency is an occurrence; supports: one each, runs ⌊len/2⌋. The input's
        // pairs are the first pass's; their numbers come from a dense table for alphabets of
        // up to 2048 terms, else from a hash map.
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
                *slot = e.made.len() as u32;
                e.made.push(key);
                e.made_support.push(0);
            }
            let k = *slot;
            e.pos[i].pair_at = PASS + k;
            if key.0 != key.1 {
                e.made_support[k as usize] += 1;
            } else if i == 0 || seq[i - 1] != key.0 {
                // i starts a run of key.0.
                e.made_support[k as usize] += e.runs[i][0] / 2;
            }
        }
        e.end_first_pass();
        e
    }

    /// Enter candidate `c` (of support at least `t`, leftmost occurrence known) in the queue
    /// by its current key.
    fn schedule(&mut self, c: u32) {
        let Some(&Stat { support, head }) = self.stat.get(c as usize) else {
            return;
        };
        if support >= HIGH {
            self.heap.push(key(support, head, c));
        } else if support == self.level {
            self.side.push(key(support, head, c));
        } else if let Some(bucket) = self.buckets.get_mut(support as usize) {
            bucket.push(c);
        }
    }

    /// The entry of greatest key, as (support, leftmost occurrence, candidate); it may be
    /// out of date (the caller checks it against the candidate's current key).
    fn next_entry(&mut self) -> Option<(u32, u32, u32)> {
        if let Some(k) = self.heap.pop() {
            return Some(unkey(k));
        }
        loop {
            if self.level == 0 {
                // The heap is spent: no support reaches HIGH any more.
                self.level = HIGH;
            } else {
                // The least leftmost occurrence among the level's sweep and side entries.
                let front = self.sweep.get(self.sweep_at).copied();
                let side = self.side.peek().map(unkey);
                match (front, side) {
                    (Some(f), Some((_, h, _))) if (f >> 32) as u32 > h => {}
                    (Some(f), _) => {
                        self.sweep_at += 1;
                        return Some((self.level, (f >> 32) as u32, f as u32));
                    }
                    (None, Some(_)) => {}
                    (None, None) => {
                        if self.level <= self.min_support {
                            return None;
                        }
                        self.level -= 1;
                        self.begin_level();
                        continue;
                    }
                }
                return self.side.pop().map(unkey);
            }
            self.level -= 1;
            self.begin_level();
        }
    }

    /// Start taking the level `self.level`: its bucket's candidates still of that support,
    /// sorted by leftmost occurrence; the others move down to their bucket (or drop out).
    fn begin_level(&mut self) {
        let level = self.level;
        let Some(bucket) = self.buckets.get_mut(level as usize).map(std::mem::take) else {
            return;
        };
        self.sweep.clear();
        self.sweep_at = 0;
        for &c in &bucket {
            let support = self.stat.get(c as usize).map_or(0, |s| s.support);
            if support < self.min_support {
                continue;
            }
            if support < level {
                if let Some(lower) = self.buckets.get_mut(support as usize) {
                    lower.push(c);
                }
                continue;
            }
            let head = self.head(c);
            self.sweep.push((u64::from(head) << 32) | u64::from(c));
        }
        self.sweep.sort_unstable();
        // Keep the allocation for the next time this level fills.
        let mut bucket = bucket;
        bucket.clear();
        if let Some(slot) = self.buckets.get_mut(level as usize) {
            *slot = bucket;
        }
    }

    /// The leftmost remaining occurrence of candidate `c` (skipping the stale entries of its
    /// segment for good when the one known is lost).
    fn head(&mut self, c: u32) -> u32 {
        let (Some(stat), Some(cand)) = (
            self.stat.get_mut(c as usize),
            self.candidates.get_mut(c as usize),
        ) else {
            return NIL;
        };
        if stat.head != NIL {
            return stat.head;
        }
        while cand.cursor < cand.end {
            let i = self.occ[cand.cursor as usize];
            if self.pos[i as usize].pair_at == c {
                stat.head = i;
                return i;
            }
            cand.cursor += 1;
        }
        NIL
    }

    /// The pair `(c, x)` (`right_side == false`) or `(x, c)` of the new symbol `x`, as its
    /// `pair_at` label.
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
        let v = self.base + self.made.len() as u32;
        self.made.push(if right_side { (x, c) } else { (c, x) });
        self.made_support.push(0);
        self.made_cand.push(NIL);
        self.made_last.push(NIL);
        table[c as usize] = (x, v);
        v
    }

    /// Record that the pair of label `v`, made by this pass, occurs at `at` (after setting
    /// `pos[at].pair_at = v`).
    #[inline]
    fn append(&mut self, v: u32, at: u32) {
        let mut prev = NIL;
        if let Some(last) = self.made_last.get_mut(v.wrapping_sub(self.base) as usize) {
            // (A candidate's label is below `base`: it keeps no chain.)
            prev = *last;
            *last = self.appends.len() as u32;
        }
        self.appends.push(Append { label: v, at, prev });
    }

    /// The pair of `pair_at` value `v` (not NIL) loses its occurrence at `i`, and `by` of its
    /// support (a dead pair's is not kept).
    #[inline]
    fn lose(&mut self, v: u32, i: u32, by: u32) {
        if v < PASS {
            if let Some(stat) = self.stat.get_mut(v as usize) {
                stat.support = stat.support.wrapping_sub(by);
                if stat.head == i {
                    stat.head = NIL;
                }
            }
        } else if let Some(s) = self
            .made_support
            .get_mut(v.wrapping_sub(self.base) as usize)
        {
            // (A dead pair's label is below `base`: the subtraction wraps, nothing is kept.)
            *s = s.wrapping_sub(by);
        }
    }

    /// The pair of label `v`, made by this pass, gains `by` of support; on reaching `t` it
    /// becomes a candidate at once.
    #[inline]
    fn gain(&mut self, v: u32, by: u32) {
        if v < PASS {
            if let Some(stat) = self.stat.get_mut(v as usize) {
                stat.support += by;
            }
            return;
        }
        let k = v.wrapping_sub(self.base) as usize;
        if let Some(s) = self.made_support.get_mut(k) {
            *s += by;
            if *s >= self.min_support {
                self.promote(k);
            }
        }
    }

    /// The `k`-th pair made by this pass reached support `t`: it becomes the next candidate,
    /// the symbol table hands out its number from now on, and its occurrences so far (found
    /// through their appends, made moments ago and still in the cache) are relabelled. So the
    /// end of the pass touches no position record: a pair's final support can only drop
    /// below `t` again, and such a candidate is simply never entered in the queue.
    fn promote(&mut self, k: usize) {
        let (Some(&(left, right)), Some(&support)) = (self.made.get(k), self.made_support.get(k))
        else {
            return;
        };
        let c = push_candidate(&mut self.candidates, &mut self.stat, left, right, support);
        let v = self.base + k as u32;
        if let Some(slot) = self.made_cand.get_mut(k) {
            *slot = c;
        }
        // `(s, x)` is kept by `with_left[s]`, `(x, s)` by `with_right[s]` (`(x, x)` by the one
        // that made it).
        let x = self.x;
        for (table, s, side) in [
            (&mut self.with_left, left, right),
            (&mut self.with_right, right, left),
        ] {
            if side == x {
                if let Some(slot) = table.get_mut(s as usize).filter(|slot| **slot == (x, v)) {
                    slot.1 = c;
                }
            }
        }
        let mut a = self.made_last.get(k).copied().unwrap_or(NIL);
        while let Some(&Append { at, prev, .. }) = self.appends.get(a as usize) {
            if let Some(p) = self.pos.get_mut(at as usize) {
                if p.pair_at == v {
                    p.pair_at = c;
                }
            }
            a = prev;
        }
    }

    /// Replace every occurrence of candidate `c`, left to right, by the new symbol `x`.
    fn replace(&mut self, c: u32, x: u32) {
        let Some(&Candidate {
            left: a,
            right: b,
            cursor,
            end,
        }) = self.candidates.get(c as usize)
        else {
            return;
        };
        self.made.clear();
        self.made_support.clear();
        self.made_cand.clear();
        self.made_last.clear();
        self.appends.clear();
        self.x = x;
        self.first = self.candidates.len() as u32;
        for k in cursor..end {
            // Two stages: the record of the occurrence PREFETCH ahead, and the neighbours of
            // the one half as far ahead (whose record should have arrived by now).
            if k + PREFETCH < end {
                prefetch(self.pos, self.occ[(k + PREFETCH) as usize]);
            }
            if k + PREFETCH / 2 < end {
                if let Some(r) = self.pos.get(self.occ[(k + PREFETCH / 2) as usize] as usize) {
                    prefetch(self.pos, r.prev);
                    prefetch(self.pos, r.next.wrapping_add(1));
                }
            }
            let i = self.occ[k as usize];
            if self.pos[i as usize].pair_at != c {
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
                    self.shrink_run(lp, p, start, p);
                } else {
                    self.lose(lp, p, 1);
                }
            }
            // The right neighbour's pair (b, s[q]) loses this occurrence.
            let rp = self.pos[j as usize].pair_at;
            if q != NIL && rp != NIL {
                if rp == c {
                    // The overlapping next occurrence of `x x` in a run: consumed with it.
                } else if self.pos[q as usize].sym == b {
                    // The run of b starts at j.
                    let end = self.runs[j as usize][1];
                    self.shrink_run(rp, j, end, q);
                } else {
                    self.lose(rp, j, 1);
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
                self.append(np, p);
                if cp == x {
                    // p ends the run of x made so far; extend it to i.
                    let pp = self.pos[p as usize].prev;
                    let [len, start] = if pp != NIL && self.pos[pp as usize].sym == x {
                        self.runs[p as usize]
                    } else {
                        [1, p]
                    };
                    // An odd run made even gains one occurrence.
                    self.gain(np, len % 2);
                    self.set_run(start, i, len + 1);
                } else {
                    self.gain(np, 1);
                }
            }
            if q != NIL {
                let cq = self.pos[q as usize].sym;
                let nq = self.fresh(x, cq, true);
                self.pos[i as usize].pair_at = nq;
                self.append(nq, i);
                self.gain(nq, 1);
            }
        }
        self.stat[c as usize].support = 0;
        self.end_pass();
    }

    /// The end of a replacement pass: the candidates it made get their occurrences, from the
    /// pass's appends in order, copied to a segment of `occ` each (a counting sort; entries
    /// lost meanwhile are copied too and skipped when read), and those still of support `t`
    /// enter the queue. Position records are read only to find each one's first occurrence.
    fn end_pass(&mut self) {
        let first = self.first as usize;
        let new = self.candidates.len() - first;
        self.base += self.made.len() as u32;
        if new == 0 {
            return;
        }
        let base = self.base - self.made.len() as u32;
        let made_cand = &self.made_cand;
        let candidate = |v: u32| {
            if v < PASS {
                v
            } else {
                made_cand
                    .get(v.wrapping_sub(base) as usize)
                    .copied()
                    .unwrap_or(NIL)
            }
        };
        // Per new candidate, its appends (an upper bound of its segment).
        self.remap.clear();
        self.remap.resize(new, (0, 0));
        for a in &self.appends {
            if let Some(slot) = candidate(a.label)
                .checked_sub(first as u32)
                .and_then(|c| self.remap.get_mut(c as usize))
            {
                slot.1 += 1;
            }
        }
        let mut total = self.occ_len;
        for (cand, &(_, n)) in self.candidates[first..].iter_mut().zip(&self.remap) {
            cand.cursor = total;
            cand.end = total;
            total += n;
        }
        debug_assert!(total as usize <= self.occ.len(), "3n entries suffice");
        self.occ_len = total;
        for a in &self.appends {
            let c = candidate(a.label);
            if c == NIL {
                continue;
            }
            if let Some(cand) = self.candidates.get_mut(c as usize) {
                self.occ[cand.end as usize] = a.at;
                cand.end += 1;
            }
        }
        for c in first..self.candidates.len() {
            if self.stat[c].support >= self.min_support && self.head(c as u32) != NIL {
                self.schedule(c as u32);
            }
        }
    }

    /// The end of the first pass (the input's pairs): the pairs that reached `t` become
    /// candidates (numbered in the order made, entered in the queue); their occurrences are
    /// relabelled and copied in position order to a segment of `occ` each (a counting sort,
    /// two sequential sweeps). The others are dead and keep their labels.
    fn end_first_pass(&mut self) {
        let count = self.pos.len() - 1;
        let append = |pos: &[Pos], i: usize| (pos[i].pair_at, i as u32);
        let base = self.base;
        // Per pair made: its candidate number (NIL if dead) and its appends.
        self.remap.clear();
        self.remap.resize(self.made.len(), (NIL, 0));
        let first = self.candidates.len();
        for (slot, (&(left, right), &support)) in self
            .remap
            .iter_mut()
            .zip(self.made.iter().zip(&self.made_support))
        {
            if support >= self.min_support {
                slot.0 = push_candidate(&mut self.candidates, &mut self.stat, left, right, support);
            }
        }
        if self.candidates.len() > first {
            for i in 0..count {
                let (v, _) = append(self.pos, i);
                let slot = &mut self.remap[(v - base) as usize];
                if slot.0 != NIL {
                    slot.1 += 1;
                }
            }
            // Segments: upper bounds (the appends, standing or not by now).
            let mut total = self.occ_len;
            for &(c, n) in &self.remap {
                if let Some(cand) = self.candidates.get_mut(c as usize) {
                    cand.cursor = total;
                    cand.end = total;
                    total += n;
                }
            }
            debug_assert!(total as usize <= self.occ.len(), "3n entries suffice");
            self.occ_len = total;
            for i in 0..count {
                let (v, p) = append(self.pos, i);
                let to = self.remap[(v - base) as usize].0;
                let at = &mut self.pos[p as usize].pair_at;
                if to == NIL || *at != v {
                    continue;
                }
                *at = to;
                let cand = &mut self.candidates[to as usize];
                self.occ[cand.end as usize] = p;
                cand.end += 1;
            }
        }
        self.base += self.made.len() as u32;
        for c in first..self.candidates.len() {
            let cand = self.candidates[c];
            if cand.cursor < cand.end {
                self.stat[c].head = self.occ[cand.cursor as usize];
                self.schedule(c as u32);
            }
        }
    }

    /// A run of one symbol loses the end opposite `keep_end` (and its pair the occurrence at
    /// `lost`), and now ends at `new_end`.
    fn shrink_run(&mut self, pair: u32, lost: u32, keep_end: u32, new_end: u32) {
        let len = self.runs[keep_end as usize][0];
        self.lose(pair, lost, len / 2 - (len - 1) / 2);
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

/// Candidates of support at least this are kept in a heap; below it, in one bucket per
/// support. Most candidates have small supports, and a bucket's are sorted once, in order.
const HIGH: u32 = 64;

/// How many occurrences ahead a pass asks for the position records it will read: the pass
/// reads them from an array, so their cache misses can overlap instead of coming one by one.
const PREFETCH: u32 = 16;

/// Ask for `pos[i]`'s cache line without waiting for it (a hint: no effect on results).
#[inline(always)]
fn prefetch(pos: &[Pos], i: u32) {
    #[cfg(target_arch = "x86_64")]
    if let Some(p) = pos.get(i as usize) {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        // SAFETY: SSE is part of the x86_64 baseline, and a prefetch is only a hint: it never
        // faults and reads nothing the program sees (the pointer comes from a live reference).
        unsafe { _mm_prefetch::<_MM_HINT_T0>(std::ptr::from_ref(p).cast::<i8>()) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (pos, i);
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

/// Enter the pair `(left, right)` of support `support` as a new candidate, not yet in the
/// queue; its number.
fn push_candidate(
    candidates: &mut Vec<Candidate>,
    stat: &mut Vec<Stat>,
    left: u32,
    right: u32,
    support: u32,
) -> u32 {
    let c = candidates.len() as u32;
    candidates.push(Candidate {
        left,
        right,
        cursor: 0,
        end: 0,
    });
    stat.push(Stat { support, head: NIL });
    c
}
