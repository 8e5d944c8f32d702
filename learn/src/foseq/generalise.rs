//! The whole of FOSeq over a set of sequences: one grammar each, every grammar scored on every
//! sequence, the best `b` kept, and the best one generalised by adaptation rules.
//!
//! # Selection
//!
//! `eval(G_i) = Σ_j c_ij / (c_ij + f_ij)` over all sequences (see [`super::parse`]). The
//! grammars are ranked by score (ties: the earlier sequence); the best `b` are kept and the
//! first of them is the seed.
//!
//! # The differences and the order they are used in
//!
//! Rules are compared by their yields (terminal strings), since rule numbers mean nothing
//! across grammars. The difference of a good grammar `G_k` with the seed is the set of its
//! rules whose yields are not yields of the seed. The other kept grammars are visited most
//! dissimilar first (most such rules), then by the largest gap in score to the seed (the
//! paper's "highest difference in the evaluation list"), then in sequence order.
//!
//! # Adaptation rules
//!
//! From each visited grammar `G_k` two kinds of edit are proposed to the current grammar:
//!
//! * **modify a rule**: a rule of the current grammar whose yield is one edit (substitute,
//!   insert or delete one item) away from the yield of a rule of `G_k` in the difference takes
//!   that yield as its body; this is how `orient(turn_left) wander(go_fwd)` becomes
//!   `orient(turn_right) wander(go_fwd)` where the other demonstrations turned right;
//! * **add a rule**: a rule of the difference is added, its body the flat yield.
//!
//! Each round evaluates every proposal on all sequences. If some modification raises the score,
//! the one raising it most is applied (ties: the lower rule, then the first body); only when
//! no modification helps is the best improving addition applied. Modifications come first
//! because they keep the grammar as small as the seed while reusing its structure; an
//! addition never lowers coverage, so preferring by score alone would always add. Rounds
//! repeat until no proposal from `G_k` raises the score, then the next grammar is visited.
//! Every applied edit raises the score strictly, so this terminates. The result's start sequence is the seed's sequence
//! parsed with the final rules (rule pieces become their non-terminals), so the generalised
//! grammar still derives the seed's demonstration exactly.

use super::parse::Matcher;
use super::{induce, Grammar, InduceOptions, Piece, Sym, Terminal};
use std::collections::HashSet;

/// Parameters of [`learn`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LearnOptions {
    /// The induction of each sequence's grammar.
    pub induce: InduceOptions,
    /// How many of the best grammars are kept (`b`, at least 1).
    pub keep_best: usize,
}

impl Default for LearnOptions {
    fn default() -> Self {
        Self {
            induce: InduceOptions::default(),
            keep_best: 3,
        }
    }
}

/// One applied adaptation.
#[derive(Debug, Clone, PartialEq)]
pub enum Adaptation {
    /// Rule `rule` (0-based) took the body `to` (was `from`), from sequence `source`'s grammar.
    Modify {
        /// The rule changed.
        rule: usize,
        /// Its old yield.
        from: Vec<Terminal>,
        /// Its new body (flat).
        to: Vec<Terminal>,
        /// The grammar the new body came from (its sequence's index).
        source: usize,
        /// `eval` after the edit.
        score: f64,
    },
    /// A new rule (appended) with this flat body, from sequence `source`'s grammar.
    Add {
        /// Its body.
        body: Vec<Terminal>,
        /// The grammar it came from.
        source: usize,
        /// `eval` after the edit.
        score: f64,
    },
}

/// What FOSeq learned from a set of sequences.
#[derive(Debug, Clone)]
pub struct Learned {
    /// The grammar of each sequence.
    pub grammars: Vec<Grammar>,
    /// `coverage[i][j]`: `c/(c+f)` of grammar `i` on sequence `j`.
    pub coverage: Vec<Vec<f64>>,
    /// `eval` of each grammar.
    pub scores: Vec<f64>,
    /// The kept grammars, best first (`best[0]` is the seed).
    pub best: Vec<usize>,
    /// The adaptations applied to the seed, in order.
    pub adaptations: Vec<Adaptation>,
    /// The generalised grammar.
    pub grammar: Grammar,
    /// Its `eval`.
    pub score: f64,
    /// Its `c/(c+f)` on each sequence.
    pub final_coverage: Vec<f64>,
}

/// Run FOSeq on `sequences` (no sequences gives empty results).
pub fn learn(sequences: &[Vec<Terminal>], options: &LearnOptions) -> Learned {
    let grammars: Vec<Grammar> = sequences
        .iter()
        .map(|s| induce(s, &options.induce))
        .collect();
    let coverage: Vec<Vec<f64>> = grammars
        .iter()
        .map(|g| {
            let m = Matcher::new(g);
            sequences.iter().map(|s| m.parse(s).score()).collect()
        })
        .collect();
    let scores: Vec<f64> = coverage.iter().map(|row| row.iter().sum()).collect();
    let mut ranked: Vec<usize> = (0..grammars.len()).collect();
    ranked.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]).then(a.cmp(&b)));
    ranked.truncate(options.keep_best.max(1));
    let best = ranked;
    let Some(&seed) = best.first() else {
        return Learned {
            grammars,
            coverage,
            scores,
            best,
            adaptations: Vec::new(),
            grammar: Grammar::default(),
            score: 0.0,
            final_coverage: Vec::new(),
        };
    };

    let mut rules: Vec<Vec<Sym>> = grammars[seed].rules().to_vec();
    let mut score = scores[seed];
    let mut adaptations = Vec::new();
    let seed_yields: HashSet<Vec<Terminal>> = grammars[seed].yields().into_iter().collect();
    let mut others: Vec<(usize, usize)> = best[1..]
        .iter()
        .map(|&k| {
            let diff = grammars[k]
                .yields()
                .iter()
                .filter(|y| !seed_yields.contains(*y))
                .count();
            (k, diff)
        })
        .collect();
    others.sort_by(|&(a, da), &(b, db)| {
        db.cmp(&da)
            .then((scores[seed] - scores[b]).total_cmp(&(scores[seed] - scores[a])))
            .then(a.cmp(&b))
    });
    for &(k, _) in &others {
        loop {
            let current = Grammar::from_parts(rules.clone(), Vec::new());
            let ours = current.yields();
            let known: HashSet<&Vec<Terminal>> = ours.iter().collect();
            let theirs: Vec<Vec<Terminal>> = grammars[k]
                .yields()
                .into_iter()
                .filter(|y| !known.contains(y))
                .collect();
            // Best improving modification and best improving addition, kept apart.
            let mut best_edits: [Option<(f64, Adaptation, Vec<Vec<Sym>>)>; 2] = [None, None];
            let mut consider = |edit: Adaptation, candidate: Vec<Vec<Sym>>| {
                let g = Grammar::from_parts(candidate.clone(), Vec::new());
                let m = Matcher::new(&g);
                let s: f64 = sequences.iter().map(|q| m.parse(q).score()).sum();
                let kind = usize::from(matches!(edit, Adaptation::Add { .. }));
                let beats = match &best_edits[kind] {
                    Some((b, _, _)) => s > *b,
                    None => s > score,
                };
                if beats {
                    let edit = match edit {
                        Adaptation::Modify {
                            rule,
                            from,
                            to,
                            source,
                            ..
                        } => Adaptation::Modify {
                            rule,
                            from,
                            to,
                            source,
                            score: s,
                        },
                        Adaptation::Add { body, source, .. } => Adaptation::Add {
                            body,
                            source,
                            score: s,
                        },
                    };
                    best_edits[kind] = Some((s, edit, candidate));
                }
            };
            for (r, y) in ours.iter().enumerate() {
                for t in &theirs {
                    if one_edit_apart(y, t) {
                        let mut candidate = rules.clone();
                        candidate[r] = t.iter().map(|&x| Sym::T(x)).collect();
                        let edit = Adaptation::Modify {
                            rule: r,
                            from: y.clone(),
                            to: t.clone(),
                            source: k,
                            score: 0.0,
                        };
                        consider(edit, candidate);
                    }
                }
            }
            for t in &theirs {
                let mut candidate = rules.clone();
                candidate.push(t.iter().map(|&x| Sym::T(x)).collect());
                let edit = Adaptation::Add {
                    body: t.clone(),
                    source: k,
                    score: 0.0,
                };
                consider(edit, candidate);
            }
            let [modify, add] = best_edits;
            match modify.or(add) {
                Some((s, edit, candidate)) => {
                    rules = candidate;
                    score = s;
                    adaptations.push(edit);
                }
                None => break,
            }
        }
    }

    let rules_only = Grammar::from_parts(rules, Vec::new());
    let m = Matcher::new(&rules_only);
    let final_coverage: Vec<f64> = sequences.iter().map(|s| m.parse(s).score()).collect();
    let seed_parse = m.parse(&sequences[seed]);
    let start = seed_parse
        .pieces
        .iter()
        .map(|p| match *p {
            Piece::Rule { rule, .. } => Sym::N(rule),
            Piece::Item { at } => Sym::T(sequences[seed][at]),
        })
        .collect();
    let grammar = Grammar::from_parts(rules_only.rules().to_vec(), start);
    Learned {
        grammars,
        coverage,
        scores,
        best,
        adaptations,
        grammar,
        score,
        final_coverage,
    }
}

/// Whether `a` becomes `b` by substituting, inserting or deleting exactly one item.
fn one_edit_apart(a: &[Terminal], b: &[Terminal]) -> bool {
    let (short, long) = if a.len() <= b.len() { (a, b) } else { (b, a) };
    match long.len() - short.len() {
        0 => a.iter().zip(b).filter(|(x, y)| x != y).count() == 1,
        1 => {
            let p = short.iter().zip(long).take_while(|(x, y)| x == y).count();
            short[p..] == long[p + 1..]
        }
        _ => false,
    }
}
