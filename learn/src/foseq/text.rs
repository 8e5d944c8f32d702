//! The text forms of FOSeq's input and output.
//!
//! Input: one sequence a line, terms separated by spaces or tabs; blank lines and lines whose
//! first non-blank character is `#` are skipped. A term is a name (`in_goal`) or a name with
//! arguments (`orient(turn_left)`, `f(a,b)`), names being `[A-Za-z_][A-Za-z0-9_]*`; the
//! paper's `State` argument is left out, as in `trp`'s traces.
//!
//! Output: one rule a line, `R1 -> orient(turn_left) wander(go_fwd)`, then the start sequence
//! `S -> ...`. This is the text form until the language has a `grammar` block.

use super::{Grammar, Sym, Symbols, Terminal};
use std::fmt;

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
