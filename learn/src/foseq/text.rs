//! The text forms of FOSeq's input and output.
//!
//! Input: one sequence a line, terms separated by spaces or tabs; blank lines and lines whose
//! first non-blank character is `#` are skipped. A term is a name (`in_goal`) or a name with
//! arguments (`orient(turn_left)`, `f(a,b)`), names being `[A-Za-z_][A-Za-z0-9_]*`; the
//! paper's `State` argument is left out, as in `trp`'s traces.
//!
//! Output: a `grammar` block of the language ([`grammar_block`], printed by the one printer):
//! the rules some demonstration's parse uses, `R1 -> orient(turn_left) wander(go_fwd).`, then
//! one start rule `S -> ...` per distinct parse of a demonstration. [`Display`] is the bare
//! text form (`R1 -> a b` / `S -> ...`) for messages and tests.

use super::parse::Matcher;
use super::{Grammar, Piece, Sym, Symbols, Terminal};
use std::fmt;
use trp_grammar::ast::{GrammarSymbol, Item};
use trp_grammar::build;

/// A bad term in the input, with its 1-based line and column.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}, column {column}: {message}")]
pub struct SequenceError {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (characters).
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

/// A sequence read from text, with the line it came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Sequence {
    /// 1-based line number.
    pub line: usize,
    /// Its terms.
    pub terms: Vec<Terminal>,
}

/// Read sequences from `text`, interning terms in `symbols`. Every bad term is reported.
pub fn read_sequences(
    text: &str,
    symbols: &mut Symbols,
) -> Result<Vec<Sequence>, Vec<SequenceError>> {
    let mut out = Vec::new();
    let mut errors = Vec::new();
    for (l, line) in text.lines().enumerate() {
        match read_line(line, l + 1, symbols) {
            Ok(Some(s)) => out.push(s),
            Ok(None) => {}
            Err(mut e) => errors.append(&mut e),
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

/// Read line number `line` (1-based) of a sequences file: `None` for a blank or `#` line.
pub fn read_line(
    text: &str,
    line: usize,
    symbols: &mut Symbols,
) -> Result<Option<Sequence>, Vec<SequenceError>> {
    let trimmed = text.trim_start();
    if trimmed.is_empty() || trimmed.starts_with('#') {
        return Ok(None);
    }
    let mut terms = Vec::new();
    let mut errors = Vec::new();
    let mut column = 1;
    for piece in text.split_inclusive([' ', '\t', '\r']) {
        let term = piece.trim_end_matches([' ', '\t', '\r']);
        if !term.is_empty() {
            match check_term(term) {
                Ok(()) => terms.push(symbols.intern(term)),
                Err((offset, message)) => errors.push(SequenceError {
                    line,
                    column: column + offset,
                    message: format!("term `{}`: {message}", shorten(term)),
                }),
            }
        }
        column += piece.chars().count();
    }
    if errors.is_empty() {
        Ok(Some(Sequence { line, terms }))
    } else {
        Err(errors)
    }
}

fn shorten(term: &str) -> String {
    const MAX: usize = 40;
    if term.chars().count() <= MAX {
        term.to_owned()
    } else {
        let mut s: String = term.chars().take(MAX).collect();
        s.push_str("...");
        s
    }
}

/// `name` or `name(arg,...)`, each argument a name or a number; the error is a character
/// offset into the term and a message.
fn check_term(term: &str) -> Result<(), (usize, String)> {
    let chars: Vec<char> = term.chars().collect();
    let name_end = ident(&chars, 0).ok_or((0, "expected a name".to_owned()))?;
    if name_end == chars.len() {
        return Ok(());
    }
    if chars.get(name_end) != Some(&'(') {
        return Err((
            name_end,
            format!("unexpected `{}` after the name", chars[name_end]),
        ));
    }
    let mut i = name_end + 1;
    loop {
        let end = ident(&chars, i)
            .or_else(|| number(&chars, i))
            .ok_or((i, "expected an argument (a name or a number)".to_owned()))?;
        i = end;
        match chars.get(i) {
            Some(',') => i += 1,
            Some(')') if i + 1 == chars.len() => return Ok(()),
            Some(')') => return Err((i + 1, "text after the closing `)`".to_owned())),
            Some(c) => return Err((i, format!("expected `,` or `)`, found `{c}`"))),
            None => return Err((i, "missing `)`".to_owned())),
        }
    }
}

fn ident(chars: &[char], at: usize) -> Option<usize> {
    let first = *chars.get(at)?;
    if !(first.is_ascii_alphabetic() || first == '_') {
        return None;
    }
    let len = chars[at..]
        .iter()
        .take_while(|c| c.is_ascii_alphanumeric() || **c == '_')
        .count();
    Some(at + len)
}

fn number(chars: &[char], at: usize) -> Option<usize> {
    let mut i = at;
    if chars.get(i) == Some(&'-') {
        i += 1;
    }
    let digits = chars[i.min(chars.len())..]
        .iter()
        .take_while(|c| c.is_ascii_digit() || **c == '.')
        .count();
    (digits > 0).then_some(i + digits)
}

/// A grammar printed with its symbols (see [`Grammar::display`]).
pub struct Display<'a> {
    pub(super) grammar: &'a Grammar,
    pub(super) symbols: &'a Symbols,
}

impl Display<'_> {
    fn sym(&self, f: &mut fmt::Formatter<'_>, s: Sym) -> fmt::Result {
        match s {
            Sym::T(t) => f.write_str(self.symbols.name(t)),
            Sym::N(r) => write!(f, "R{}", u64::from(r) + 1),
        }
    }

    fn line(&self, f: &mut fmt::Formatter<'_>, head: &str, body: &[Sym]) -> fmt::Result {
        f.write_str(head)?;
        f.write_str(" ->")?;
        for &s in body {
            f.write_str(" ")?;
            self.sym(f, s)?;
        }
        f.write_str("\n")
    }
}

impl fmt::Display for Display<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, body) in self.grammar.rules().iter().enumerate() {
            self.line(f, &format!("R{}", k + 1), body)?;
        }
        self.line(f, "S", self.grammar.start())
    }
}

/// Why a grammar cannot be written as a `grammar` block.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BlockError {
    /// A term that is not `trp(action)` (two lower-case names).
    #[error("term `{term}` is not a terminal `trp(action)` of a grammar block")]
    NotATerminal {
        /// The term.
        term: String,
    },
    /// The block's name is not a lower-case name.
    #[error("{0}")]
    Name(String),
}

/// A grammar as it is written in a `.trp` file (see [`grammar_block`]), and what was left out.
#[derive(Debug, Clone)]
pub struct Block {
    /// The `grammar` item.
    pub item: Item,
    /// Rules of the grammar no demonstration's parse uses (dropped; they change no score).
    pub dropped_rules: usize,
    /// How many start rules (distinct parses of the demonstrations).
    pub starts: usize,
}

/// `grammar name { ... }`: the rules of `grammar` that a parse of some sequence uses
/// (directly or inside another used rule), renumbered `R1..` in their order, and one rule `S`
/// per distinct parse of `sequences` with those rules, in sequence order (items no rule
/// covers stay terminals). So the block derives every demonstration exactly and every rule
/// in it is reachable from `S`. Dropping an unused rule changes no parse: the parse is of
/// maximum coverage and did not use it.
pub fn grammar_block(
    name: &str,
    grammar: &Grammar,
    sequences: &[Vec<Terminal>],
    symbols: &Symbols,
) -> Result<Block, BlockError> {
    let rules_only = Grammar::from_parts(grammar.rules().to_vec(), Vec::new());
    let m = Matcher::new(&rules_only);
    let mut starts: Vec<Vec<Sym>> = Vec::new();
    for seq in sequences {
        let start: Vec<Sym> = m
            .parse(seq)
            .pieces
            .iter()
            .map(|p| match *p {
                Piece::Rule { rule, .. } => Sym::N(rule),
                Piece::Item { at } => Sym::T(seq[at]),
            })
            .collect();
        if !start.is_empty() && !starts.contains(&start) {
            starts.push(start);
        }
    }
    // Used rules: those in a start, then (rules refer only to earlier ones) their bodies'.
    let k = grammar.rules().len();
    let mut used = vec![false; k];
    for s in starts.iter().flatten() {
        if let Sym::N(r) = *s {
            used[r as usize] = true;
        }
    }
    for r in (0..k).rev() {
        if used[r] {
            for s in &grammar.rules()[r] {
                if let Sym::N(q) = *s {
                    used[q as usize] = true;
                }
            }
        }
    }
    let mut number = vec![0usize; k];
    let mut next = 0;
    for r in 0..k {
        if used[r] {
            next += 1;
            number[r] = next;
        }
    }
    let symbol = |s: Sym| -> Result<GrammarSymbol, BlockError> {
        match s {
            Sym::N(r) => build::non_terminal(&format!("R{}", number[r as usize]))
                .map_err(|e| BlockError::Name(e.to_string())),
            Sym::T(t) => terminal(symbols.name(t)),
        }
    };
    let mut rules = Vec::new();
    for (r, body) in grammar.rules().iter().enumerate() {
        if used[r] {
            let body = body.iter().map(|&s| symbol(s)).collect::<Result<_, _>>()?;
            rules.push(
                build::grammar_rule(&format!("R{}", number[r]), body)
                    .map_err(|e| BlockError::Name(e.to_string()))?,
            );
        }
    }
    for start in &starts {
        let body = start.iter().map(|&s| symbol(s)).collect::<Result<_, _>>()?;
        rules.push(build::grammar_rule("S", body).map_err(|e| BlockError::Name(e.to_string()))?);
    }
    let item = build::grammar(name, rules).map_err(|e| BlockError::Name(e.to_string()))?;
    Ok(Block {
        item,
        dropped_rules: k - next,
        starts: starts.len(),
    })
}

/// `orient(turn_left)` as a grammar terminal.
fn terminal(term: &str) -> Result<GrammarSymbol, BlockError> {
    let bad = || BlockError::NotATerminal {
        term: shorten(term),
    };
    let (trp, rest) = term.split_once('(').ok_or_else(bad)?;
    let action = rest.strip_suffix(')').ok_or_else(bad)?;
    build::terminal(trp, action).map_err(|_| bad())
}
