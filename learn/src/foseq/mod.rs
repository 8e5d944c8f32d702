//! FOSeq (Sec. VI of the paper): grammar induction over sequences of applicable TRPs, the
//! evaluation of grammars by how much of every sequence they parse, and the generalisation of
//! the best grammar by adaptation rules drawn from the most dissimilar good grammars.
//!
//! Pure algorithm, no I/O. The steps, one module each:
//!
//! * [`applicable`]: a demonstration's steps to terms `trp(action)` naming the basic TRP
//!   that explains each step (FOSeq's input).
//! * [`induce`]: one grammar per sequence, Re-Pair style (a linked sequence, per-pair
//!   occurrence segments and a lazily updated priority queue; counts updated as replacements
//!   happen), with the paper's maximum-support rule and its tie-breaks.
//! * [`parse`]: the exact parse of a sequence by a grammar's rules (maximum coverage, a
//!   dynamic program over a trie of rule yields) and `eval(G) = Σ_j c_j / (c_j + f_j)`.
//! * [`generalise`]: scoring every grammar on every sequence, keeping the best `b`, and
//!   adapting the best one (modify a rule, add a rule) while its score improves.
//! * [`hierarchy`]: demonstrations of a task to a hierarchical TRP: labelling, the grammar,
//!   and the ILP learner on the segmentation, with the basic TRPs' outputs as background.
//! * [`text`]: reading sequences (one a line, space-separated terms) and writing grammars as
//!   `grammar` blocks of the language (or the bare text `R1 -> a b` / `S -> ...`).
//!
//! Terms are interned once ([`Symbols`]) so that grammars of different sequences share
//! terminals and can be compared.

pub mod applicable;
pub mod generalise;
pub mod hierarchy;
pub mod induce;
pub mod parse;
pub mod text;

use std::collections::HashMap;
use std::fmt;

pub use generalise::{learn, Adaptation, LearnOptions, Learned};
pub use induce::{induce, InduceOptions};
pub use parse::{eval, parse, Parse, Piece};

/// A terminal: an interned term such as `orient(turn_left)`.
pub type Terminal = u32;

/// The interned terms of a set of sequences.
#[derive(Debug, Default, Clone)]
pub struct Symbols {
    names: Vec<String>,
    index: HashMap<String, Terminal>,
}

impl Symbols {
    /// An empty table.
    pub fn new() -> Self {
        Self::default()
    }

    /// The terminal of `name`, added if new.
    pub fn intern(&mut self, name: &str) -> Terminal {
        if let Some(&t) = self.index.get(name) {
            return t;
        }
        // More than 4 billion distinct terms cannot come from a file we can hold in memory.
        let t = Terminal::try_from(self.names.len()).unwrap_or(Terminal::MAX);
        self.names.push(name.to_owned());
        self.index.insert(name.to_owned(), t);
        t
    }

    /// The terminal of `name` if interned.
    pub fn get(&self, name: &str) -> Option<Terminal> {
        self.index.get(name).copied()
    }

    /// The name of terminal `t` (`?` for a terminal not from this table).
    pub fn name(&self, t: Terminal) -> &str {
        self.names.get(t as usize).map_or("?", String::as_str)
    }

    /// How many terms are interned.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether no term is interned.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }
}

/// A grammar symbol: a terminal or a reference to rule `N(k)` (printed `R{k+1}`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Sym {
    /// A term of the sequences.
    T(Terminal),
    /// The rule at this index of [`Grammar::rules`].
    N(u32),
}

/// A grammar: rules `R1 ... Rk` (each body at least two symbols, referring only to rules
/// before it, so the grammar is acyclic by construction) and a start sequence `S`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Grammar {
    rules: Vec<Vec<Sym>>,
    start: Vec<Sym>,
}

/// Why [`Grammar::new`] refused a grammar.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GrammarError {
    /// A rule body with fewer than two symbols.
    #[error("rule R{rule} has {len} symbol(s); a rule needs at least two")]
    ShortBody {
        /// 1-based rule number.
        rule: usize,
        /// Its length.
        len: usize,
    },
    /// A body referring to itself or a later rule (or one that does not exist).
    #[error("rule R{rule} refers to R{target}, which is not an earlier rule")]
    ForwardReference {
        /// 1-based rule number (0 for the start sequence).
        rule: usize,
        /// 1-based number of the referenced rule.
        target: u64,
    },
}

impl Grammar {
    /// A grammar from rule bodies and a start sequence; rules may refer only to earlier rules
    /// and the start sequence to any rule.
    pub fn new(rules: Vec<Vec<Sym>>, start: Vec<Sym>) -> Result<Self, GrammarError> {
        for (k, body) in rules.iter().enumerate() {
            if body.len() < 2 {
                return Err(GrammarError::ShortBody {
                    rule: k + 1,
                    len: body.len(),
                });
            }
            for s in body {
                if let Sym::N(r) = *s {
                    if r as usize >= k {
                        return Err(GrammarError::ForwardReference {
                            rule: k + 1,
                            target: u64::from(r) + 1,
                        });
                    }
                }
            }
        }
        for s in &start {
            if let Sym::N(r) = *s {
                if r as usize >= rules.len() {
                    return Err(GrammarError::ForwardReference {
                        rule: 0,
                        target: u64::from(r) + 1,
                    });
                }
            }
        }
        Ok(Self { rules, start })
    }

    /// Built by the learners, whose output keeps the invariants by construction.
    pub(crate) fn from_parts(rules: Vec<Vec<Sym>>, start: Vec<Sym>) -> Self {
        debug_assert!(Self::new(rules.clone(), start.clone()).is_ok());
        Self { rules, start }
    }

    /// The rule bodies, `rules()[k]` being `R{k+1}`.
    pub fn rules(&self) -> &[Vec<Sym>] {
        &self.rules
    }

    /// The start sequence `S`.
    pub fn start(&self) -> &[Sym] {
        &self.start
    }

    /// The terminal string of every rule, in rule order (bottom-up, so each body's rules are
    /// already expanded).
    pub fn yields(&self) -> Vec<Vec<Terminal>> {
        let mut out: Vec<Vec<Terminal>> = Vec::with_capacity(self.rules.len());
        for body in &self.rules {
            let mut y = Vec::new();
            for s in body {
                match *s {
                    Sym::T(t) => y.push(t),
                    Sym::N(r) => y.extend_from_slice(&out[r as usize]),
                }
            }
            out.push(y);
        }
        out
    }

    /// The terminal string the start sequence derives.
    pub fn expand(&self) -> Vec<Terminal> {
        let yields = self.yields();
        let mut out = Vec::new();
        for s in &self.start {
            match *s {
                Sym::T(t) => out.push(t),
                Sym::N(r) => out.extend_from_slice(&yields[r as usize]),
            }
        }
        out
    }

    /// Total size: the symbols of all bodies and of the start sequence.
    pub fn size(&self) -> usize {
        self.rules.iter().map(Vec::len).sum::<usize>() + self.start.len()
    }

    /// A view that prints the grammar with `symbols` (see [`text`]).
    pub fn display<'a>(&'a self, symbols: &'a Symbols) -> text::Display<'a> {
        text::Display {
            grammar: self,
            symbols,
        }
    }
}

impl fmt::Display for Sym {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Sym::T(t) => write!(f, "#{t}"),
            Sym::N(r) => write!(f, "R{}", u64::from(*r) + 1),
        }
    }
}

#[cfg(test)]
mod tests;
