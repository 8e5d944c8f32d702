//! Parsing a sequence with a grammar's rules and scoring grammars: `eval(G) = Σ_j c_j/(c_j+f_j)`.
//!
//! # What "parse" means
//!
//! A parse of a sequence `s` by a grammar `G` is a segmentation of `s` into consecutive pieces,
//! each either the yield (full terminal expansion) of one rule of `G`, nested rules included,
//! or a single item the rules do not explain. `c` is the number of items inside rule pieces
//! (covered), `f` the rest (failed). The parse is *exact*: among all segmentations it has the
//! most covered items, then the fewest pieces, then at each position the longest match, then
//! the lowest-numbered rule, so it is unique.
//!
//! The start sequence `S` is not used: it derives only its own sequence, while the rules are
//! the reusable parts (the paper turns them into the alternatives of the learned task). A
//! grammar's own sequence is therefore covered exactly as far as its rules reach.
//!
//! A dynamic program over positions with a trie of the rule yields: from each position the
//! trie is walked along the sequence, so the cost is `O(|s| · L)` for `L` the longest yield.
//! An empty sequence contributes 0 to `eval`.

use super::{Grammar, Terminal};
use std::collections::HashMap;

/// One piece of a parse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Piece {
    /// Items `start..start + len` are the yield of rule `rule` (0-based: `R{rule+1}`).
    Rule {
        /// The rule.
        rule: u32,
        /// First item.
        start: usize,
        /// Number of items.
        len: usize,
    },
    /// Item `at` explained by no rule.
    Item {
        /// Its position.
        at: usize,
    },
}

/// The parse of one sequence.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Parse {
    /// The pieces, left to right.
    pub pieces: Vec<Piece>,
    /// Items covered by rules (`c`).
    pub covered: usize,
    /// Items not covered (`f`).
    pub failed: usize,
}

impl Parse {
    /// `c / (c + f)`, 0 for an empty sequence.
    pub fn score(&self) -> f64 {
        let total = self.covered + self.failed;
        if total == 0 {
            0.0
        } else {
            self.covered as f64 / total as f64
        }
    }
}

/// A trie of rule yields, reusable over many sequences.
#[derive(Debug, Clone)]
pub struct Matcher {
    /// Child of (node, terminal).
    edges: HashMap<(u32, Terminal), u32>,
    /// The lowest-numbered rule whose yield ends at each node, if any.
    rule_at: Vec<Option<u32>>,
}

impl Matcher {
    /// The matcher of `grammar`'s rules.
    pub fn new(grammar: &Grammar) -> Self {
        let mut m = Matcher {
            edges: HashMap::new(),
            rule_at: vec![None],
        };
        for (r, y) in grammar.yields().iter().enumerate() {
            let mut node = 0u32;
            for &t in y {
                let next = m.rule_at.len() as u32;
                node = *m.edges.entry((node, t)).or_insert(next);
                if node == next {
                    m.rule_at.push(None);
                }
            }
            let slot = &mut m.rule_at[node as usize];
            if slot.is_none() {
                *slot = Some(r as u32);
            }
        }
        m
    }

    /// The exact parse of `seq` (see the module docs).
    pub fn parse(&self, seq: &[Terminal]) -> Parse {
        let n = seq.len();
        // best[i] = (covered, -pieces) over seq[..i]; from[i] = the piece ending at i.
        let mut best: Vec<(usize, isize)> = vec![(0, isize::MIN); n + 1];
        let mut from: Vec<Piece> = vec![Piece::Item { at: 0 }; n + 1];
        best[0] = (0, 0);
        for i in 0..n {
            let (c, p) = best[i];
            relax(
                &mut best,
                &mut from,
                i + 1,
                (c, p - 1),
                Piece::Item { at: i },
            );
            let mut node = 0u32;
            // Matches from i in increasing length; a later (longer) equal candidate is kept
            // only when strictly better, which prefers the earlier ones at equal score.
            for (k, &t) in seq[i..].iter().enumerate() {
                match self.edges.get(&(node, t)) {
                    Some(&next) => node = next,
                    None => break,
                }
                if let Some(rule) = self.rule_at[node as usize] {
                    let len = k + 1;
                    let piece = Piece::Rule {
                        rule,
                        start: i,
                        len,
                    };
                    relax(&mut best, &mut from, i + len, (c + len, p - 1), piece);
                }
            }
        }
        let mut pieces = Vec::new();
        let mut i = n;
        while i > 0 {
            let piece = from[i];
            i = match piece {
                Piece::Item { at } => at,
                Piece::Rule { start, .. } => start,
            };
            pieces.push(piece);
        }
        pieces.reverse();
        let covered = best[n].0;
        Parse {
            pieces,
            covered,
            failed: n - covered,
        }
    }
}

fn relax(
    best: &mut [(usize, isize)],
    from: &mut [Piece],
    at: usize,
    value: (usize, isize),
    piece: Piece,
) {
    if value > best[at] {
        best[at] = value;
        from[at] = piece;
    }
}

/// The exact parse of `seq` by `grammar`'s rules.
pub fn parse(grammar: &Grammar, seq: &[Terminal]) -> Parse {
    Matcher::new(grammar).parse(seq)
}

/// `eval(G) = Σ_j c_j / (c_j + f_j)` over `sequences`.
pub fn eval(grammar: &Grammar, sequences: &[Vec<Terminal>]) -> f64 {
    let m = Matcher::new(grammar);
    sequences.iter().map(|s| m.parse(s).score()).sum()
}
