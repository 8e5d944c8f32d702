//! The lexer: source text to tokens with byte spans (logos).
//!
//! Comments are tokens (the parser strips them and re-attaches them by position), whitespace
//! is skipped. Decisions the language reference leaves to us:
//!
//! * A `-` directly followed by a digit always starts a number (`-1.51`): the language has no
//!   subtraction, and a mode `-` is always followed by an upper-case name.
//! * Units are not tokens: `0.49 m` is a number followed by the lower-case name `m`; the parser
//!   decides whether it is a unit.
//! * Bad input never panics: an unknown character, a NUL byte, a bidirectional control
//!   character (anywhere, comments included) or a number that overflows becomes a
//!   [`SyntaxError`] and the offending text is dropped. Runs of adjacent bad characters give
//!   one error.
//! * Lines end with LF or CR LF. A CR not followed by LF (old Mac line endings) is one error
//!   (E0012) at the first such CR, since the file would otherwise read as one long line; the
//!   rest is lexed as usual (a lone CR is whitespace).

use logos::Logos;

use crate::ast::Span;
use crate::error::{self, SyntaxError};

/// Why logos could not make a token; turned into a [`SyntaxError`] by [`lex`].
#[derive(Debug, Clone, PartialEq, Default)]
pub enum LexError {
    /// No token starts here (classified by the character: NUL, bidi or other).
    #[default]
    Unknown,
    /// A finite-looking literal that is infinite as an f64.
    NumberOverflow,
    /// A comment contains a NUL byte or bidi control character at this byte offset within it.
    BadCharInComment { offset: usize, ch: char },
}

/// The three kinds of `//` comment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommentKind {
    /// `// ...`
    Line,
    /// `/// ...`: documents the next item, variant or rule.
    Doc,
    /// `//! ...`: documents the module.
    ModuleDoc,
}

/// A comment token: its kind and its text without the slashes, one leading space and
/// trailing whitespace.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CommentTok<'s> {
    pub kind: CommentKind,
    pub text: &'s str,
}

#[derive(Logos, Debug, Clone, Copy, PartialEq)]
#[logos(skip r"[ \t\r\n\f]+")]
#[logos(error = LexError)]
pub enum Token<'s> {
    #[token("use")]
    Use,
    #[token("enum")]
    Enum,
    #[token("pred")]
    Pred,
    #[token("extern")]
    Extern,
    #[token("concept")]
    Concept,
    #[token("trp")]
    Trp,
    #[token("goal")]
    Goal,
    #[token("learn")]
    Learn,
    #[token("grammar")]
    Grammar,
    #[token("head")]
    Head,
    #[token("body")]
    Body,
    #[token("compare")]
    Compare,
    #[token("set")]
    Set,
    #[token("not")]
    Not,

    /// `[a-z][A-Za-z0-9_]*`: predicates, TRPs, enum values, actions, modules, units.
    #[regex("[a-z][A-Za-z0-9_]*")]
    Lower(&'s str),
    /// `[A-Z][A-Za-z0-9_]*`: variables and types.
    #[regex("[A-Z][A-Za-z0-9_]*")]
    Upper(&'s str),
    /// `_Name`: a named variable that starts with `_`.
    #[regex("_[A-Za-z0-9_]+")]
    UnderscoreVar(&'s str),
    /// `_`: the anonymous variable.
    #[token("_")]
    Wildcard,
    /// `5`, `-1.51`, `1e-3`.
    #[regex("-?[0-9]+", lex_number)]
    Number(f64),

    #[token("(")]
    LParen,
    #[token(")")]
    RParen,
    #[token("{")]
    LBrace,
    #[token("}")]
    RBrace,
    #[token(",")]
    Comma,
    #[token(";")]
    Semi,
    #[token(".")]
    Dot,
    #[token(":")]
    Colon,
    #[token("::")]
    PathSep,
    #[token(":-")]
    If,
    #[token("->")]
    Arrow,
    #[token("+")]
    Plus,
    #[token("-")]
    Minus,
    #[token("#")]
    Hash,
    #[token("*")]
    Star,
    #[token("<")]
    Lt,
    #[token("<=")]
    Le,
    #[token(">")]
    Gt,
    #[token(">=")]
    Ge,
    #[token("=")]
    Eq,
    #[token("!=")]
    Ne,

    #[regex("//[^\n]*", lex_comment)]
    Comment(CommentTok<'s>),
}

/// Extends the integer part logos matched with an optional fraction (`.` and a digit: `1.`
/// followed by anything else is `1` then `.`, the end of a rule) and exponent, by hand, so
/// that no backtracking is needed.
fn lex_number<'s>(lex: &mut logos::Lexer<'s, Token<'s>>) -> Result<f64, LexError> {
    let rest = lex.remainder().as_bytes();
    let mut extra = 0;
    if rest.first() == Some(&b'.') && rest.get(1).is_some_and(u8::is_ascii_digit) {
        extra = 1 + count_digits(&rest[1..]);
    }
    if matches!(rest.get(extra), Some(b'e' | b'E')) {
        let sign = usize::from(matches!(rest.get(extra + 1), Some(b'+' | b'-')));
        let digits = rest.get(extra + 1 + sign..).map_or(0, count_digits);
        if digits > 0 {
            extra += 1 + sign + digits;
        }
    }
    lex.bump(extra);
    let value: f64 = lex.slice().parse().map_err(|_| LexError::NumberOverflow)?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(LexError::NumberOverflow)
    }
}

fn count_digits(bytes: &[u8]) -> usize {
    bytes.iter().take_while(|b| b.is_ascii_digit()).count()
}

fn lex_comment<'s>(lex: &mut logos::Lexer<'s, Token<'s>>) -> Result<CommentTok<'s>, LexError> {
    let slice = lex.slice();
    if let Some((offset, ch)) = slice.char_indices().find(|&(_, c)| is_forbidden(c)) {
        return Err(LexError::BadCharInComment { offset, ch });
    }
    let (kind, body) = if let Some(rest) = slice.strip_prefix("//!") {
        (CommentKind::ModuleDoc, rest)
    } else if let Some(rest) = slice.strip_prefix("///").filter(|r| !r.starts_with('/')) {
        (CommentKind::Doc, rest)
    } else {
        (CommentKind::Line, &slice[2..])
    };
    let text = body.strip_prefix(' ').unwrap_or(body).trim_end();
    Ok(CommentTok { kind, text })
}

/// Characters rejected anywhere in a source file: NUL and the bidirectional overrides and
/// isolates (Trojan Source).
pub fn is_forbidden(c: char) -> bool {
    c == '\0' || is_bidi(c)
}

pub fn is_bidi(c: char) -> bool {
    matches!(c, '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}')
}

/// A token with its byte span.
pub type Spanned<'s> = (usize, Token<'s>, usize);

/// Lexes the whole source: the tokens (comments included) and every lexical error.
pub fn lex(source: &str) -> (Vec<Spanned<'_>>, Vec<SyntaxError>) {
    let lexed = lex_bounded(source, usize::MAX);
    (lexed.tokens, lexed.errors)
}

/// What [`lex_bounded`] returns.
#[derive(Debug)]
pub struct Lexed<'s> {
    /// The tokens, comments included; none after [`Lexed::cut_at`].
    pub tokens: Vec<Spanned<'s>>,
    /// At most the cap of errors, in source order.
    pub errors: Vec<SyntaxError>,
    /// How many further lexical errors there are past the cap (counted, not kept).
    pub more_errors: usize,
    /// Where the cap was reached: tokens stop here, since nothing after it can be shown.
    pub cut_at: Option<usize>,
}

/// Lexes keeping at most `max_errors` errors. Past the cap the rest of the file is still
/// scanned, to count its errors, but neither tokens nor errors are kept: a file of millions of
/// bad characters costs memory for `max_errors` errors, not for every character (issue 14).
pub fn lex_bounded(source: &str, max_errors: usize) -> Lexed<'_> {
    // Real files have about one token per 3 to 4 bytes; the guess is capped so that a file
    // of nothing but bad characters does not reserve room for tokens it never has.
    let mut tokens = Vec::with_capacity((source.len() / 3 + 16).min(1 << 14));
    let mut errors: Vec<SyntaxError> = Vec::new();
    let mut lexer = Token::lexer(source);
    // Editors on Windows may start a UTF-8 file with a byte-order mark: it is not text.
    if source.starts_with('\u{FEFF}') {
        lexer.bump('\u{FEFF}'.len_utf8());
    }
    if let Some(e) = lone_carriage_return(source) {
        errors.push(e);
    }
    let mut more_errors = 0usize;
    let mut cut_at = None;
    // The last bad run past the cap (code, end), to merge runs as below without keeping them.
    let mut last_dropped: Option<(&'static str, usize)> = None;
    while let Some(result) = lexer.next() {
        let range = lexer.span();
        match result {
            Ok(token) if cut_at.is_none() => tokens.push((range.start, token, range.end)),
            Ok(_) => {}
            Err(err) if cut_at.is_some() => {
                let code = error_code(source, range.start, &err);
                match last_dropped {
                    Some((c, end))
                        if c == code && end == range.start && code != error::INVALID_NUMBER => {}
                    _ => more_errors += 1,
                }
                last_dropped = Some((code, range.end));
            }
            Err(err) => {
                let new = classify(source, range.start, range.end, err);
                let full = errors.len() >= max_errors;
                match errors.last_mut() {
                    // A run of the same bad character class is one error.
                    Some(last)
                        if last.code == new.code
                            && last.span.end == new.span.start
                            && new.code != error::INVALID_NUMBER =>
                    {
                        last.span.end = new.span.end;
                    }
                    _ if full => {
                        // This error starts past the cap: it and everything after it is
                        // only counted.
                        cut_at = Some(range.start);
                        more_errors += 1;
                        last_dropped = Some((new.code, range.end));
                    }
                    _ => errors.push(new),
                }
            }
        }
    }
    Lexed {
        tokens,
        errors,
        more_errors,
        cut_at,
    }
}

/// The code [`classify`] gives, without building the message.
fn error_code(source: &str, start: usize, err: &LexError) -> &'static str {
    match err {
        LexError::NumberOverflow => error::INVALID_NUMBER,
        LexError::BadCharInComment { ch: '\0', .. } => error::NUL_BYTE,
        LexError::BadCharInComment { .. } => error::BIDI_CHARACTER,
        LexError::Unknown => match source.get(start..).and_then(|s| s.chars().next()) {
            Some('\0') => error::NUL_BYTE,
            Some(c) if is_bidi(c) => error::BIDI_CHARACTER,
            _ => error::INVALID_CHARACTER,
        },
    }
}

/// The first carriage return not followed by a line feed, as an error.
fn lone_carriage_return(source: &str) -> Option<SyntaxError> {
    let bytes = source.as_bytes();
    let at = bytes
        .iter()
        .enumerate()
        .find(|&(i, &b)| b == b'\r' && bytes.get(i + 1) != Some(&b'\n'))
        .map(|(i, _)| i)?;
    let message = if bytes.contains(&b'\n') {
        format!("carriage return (CR) without a line feed at byte offset {at}")
    } else {
        "the file uses CR (old Mac) line endings".to_string()
    };
    Some(
        SyntaxError::new(error::CR_LINE_ENDING, message, Span::new(at, at + 1)).with_help(
            "lines must end with LF or CR LF; convert the file, e.g. `tr '\\r' '\\n' < old.trp > new.trp`",
        ),
    )
}

fn classify(source: &str, start: usize, end: usize, err: LexError) -> SyntaxError {
    let span = Span::new(start, end);
    match err {
        LexError::NumberOverflow => SyntaxError::new(
            error::INVALID_NUMBER,
            format!(
                "number `{}` is too large: it overflows to infinity",
                source.get(start..end).unwrap_or("")
            ),
            span,
        )
        .with_help("the largest finite number is about 1.8e308"),
        LexError::BadCharInComment { offset, ch } => {
            let at = start + offset;
            forbidden_char_error(ch, Span::new(at, at + ch.len_utf8()), " in a comment")
        }
        LexError::Unknown => {
            let ch = source.get(start..).and_then(|s| s.chars().next());
            match ch {
                Some(c) if is_forbidden(c) => forbidden_char_error(c, span, ""),
                Some('\u{FEFF}') => SyntaxError::new(
                    error::INVALID_CHARACTER,
                    "byte order mark (U+FEFF) in the middle of the file",
                    span,
                )
                .with_help(
                    "a byte order mark may only start a file (were files joined?); delete it",
                ),
                Some(c) => SyntaxError::new(
                    error::INVALID_CHARACTER,
                    format!("unexpected character `{}`", c.escape_debug()),
                    span,
                )
                .with_help(char_help(c)),
                None => SyntaxError::new(error::INVALID_CHARACTER, "unexpected end of input", span),
            }
        }
    }
}

fn forbidden_char_error(c: char, span: Span, place: &str) -> SyntaxError {
    if c == '\0' {
        SyntaxError::new(error::NUL_BYTE, format!("NUL byte{place}"), span)
            .with_help("source files are text; remove the NUL byte")
    } else {
        SyntaxError::new(
            error::BIDI_CHARACTER,
            format!(
                "bidirectional control character U+{:04X}{place}",
                u32::from(c)
            ),
            span,
        )
        .with_help("it can make the code display differently from how it is read; delete it")
    }
}

fn char_help(c: char) -> String {
    match c {
        '≤' => "write `<=`".into(),
        '≥' => "write `>=`".into(),
        '≠' | '!' => "write `!=` for \"not equal\"".into(),
        '"' | '\'' => "the language has no strings".into(),
        '/' => "comments start with `//`".into(),
        c if !c.is_ascii() => "names and operators are ASCII".into(),
        _ => "this character is not part of the language".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lone_carriage_return_is_one_error_and_crlf_is_fine() {
        let (_, errors) = lex("//! doc\rtrp a(S: State) -> Action {\r    stop.\r}\r");
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert_eq!(errors[0].code, error::CR_LINE_ENDING);
        assert_eq!(errors[0].message, "the file uses CR (old Mac) line endings");
        assert_eq!(errors[0].span, Span::new(7, 8));
        let (_, errors) = lex("// a\r\ntrp a(S: State) -> Action { stop. }\r\n");
        assert!(errors.is_empty(), "{errors:?}");
        let (tokens, errors) = lex("trp\n a \r b\n");
        assert_eq!(errors.len(), 1);
        assert!(
            errors[0].message.contains("byte offset 7"),
            "{}",
            errors[0].message
        );
        assert_eq!(tokens.len(), 3);
    }

    fn kinds(src: &str) -> Vec<Token<'_>> {
        let (tokens, errors) = lex(src);
        assert!(errors.is_empty(), "{errors:?}");
        tokens.into_iter().map(|(_, t, _)| t).collect()
    }

    fn codes(src: &str) -> Vec<(&'static str, u32, u32)> {
        lex(src)
            .1
            .into_iter()
            .map(|e| (e.code, e.span.start, e.span.end))
            .collect()
    }

    #[test]
    fn names_keywords_and_wildcards() {
        assert_eq!(
            kinds("trp wander go_fwd S _ _X notx not"),
            vec![
                Token::Trp,
                Token::Lower("wander"),
                Token::Lower("go_fwd"),
                Token::Upper("S"),
                Token::Wildcard,
                Token::UnderscoreVar("_X"),
                Token::Lower("notx"),
                Token::Not,
            ]
        );
    }

    #[test]
    fn numbers_with_sign_fraction_exponent() {
        assert_eq!(
            kinds("5 0.49 -1.51 1e-3 2E+2 7e"),
            vec![
                Token::Number(5.0),
                Token::Number(0.49),
                Token::Number(-1.51),
                Token::Number(0.001),
                Token::Number(200.0),
                Token::Number(7.0),
                Token::Lower("e"),
            ]
        );
    }

    #[test]
    fn number_then_rule_end_dot() {
        assert_eq!(
            kinds("1. 1.5."),
            vec![
                Token::Number(1.0),
                Token::Dot,
                Token::Number(1.5),
                Token::Dot
            ]
        );
    }

    #[test]
    fn unit_is_a_plain_name() {
        assert_eq!(
            kinds("0.49m 30 deg"),
            vec![
                Token::Number(0.49),
                Token::Lower("m"),
                Token::Number(30.0),
                Token::Lower("deg")
            ]
        );
    }

    #[test]
    fn punctuation_longest_match() {
        assert_eq!(
            kinds(":: :- : -> - <= < >= > != = -L"),
            vec![
                Token::PathSep,
                Token::If,
                Token::Colon,
                Token::Arrow,
                Token::Minus,
                Token::Le,
                Token::Lt,
                Token::Ge,
                Token::Gt,
                Token::Ne,
                Token::Eq,
                Token::Minus,
                Token::Upper("L"),
            ]
        );
    }

    #[test]
    fn comment_kinds_and_text() {
        let tokens = kinds("//! mod\n/// doc  \n// line\n//tight\n//// four\n///");
        let comments: Vec<_> = tokens
            .into_iter()
            .map(|t| match t {
                Token::Comment(c) => (c.kind, c.text),
                other => panic!("not a comment: {other:?}"),
            })
            .collect();
        assert_eq!(
            comments,
            vec![
                (CommentKind::ModuleDoc, "mod"),
                (CommentKind::Doc, "doc"),
                (CommentKind::Line, "line"),
                (CommentKind::Line, "tight"),
                (CommentKind::Line, "// four"),
                (CommentKind::Doc, ""),
            ]
        );
    }

    #[test]
    fn spans_are_bytes() {
        let (tokens, _) = lex("é_x  S");
        assert_eq!(tokens.last().map(|t| (t.0, t.2)), Some((6, 7)));
    }

    #[test]
    fn unknown_characters_merge_into_one_error() {
        assert_eq!(codes("a §§§ b"), vec![("E0002", 2, 8)]);
        assert_eq!(codes("a ≤ b ! c"), vec![("E0002", 2, 5), ("E0002", 8, 9)]);
    }

    #[test]
    fn nul_and_bidi_everywhere() {
        assert_eq!(codes("a\0b"), vec![("E0003", 1, 2)]);
        assert_eq!(codes("a \u{202E} b"), vec![("E0004", 2, 5)]);
        assert_eq!(codes("// ok \u{2066} x\nb"), vec![("E0004", 6, 9)]);
        assert_eq!(codes("/// a\0"), vec![("E0003", 5, 6)]);
    }

    #[test]
    fn overflowing_number() {
        assert_eq!(codes("X > 1e999 m"), vec![("E0005", 4, 9)]);
        assert_eq!(kinds("1e308"), vec![Token::Number(1e308)]);
    }

    #[test]
    fn leading_byte_order_mark_is_skipped() {
        let (tokens, errors) = lex("\u{FEFF}enum");
        assert!(errors.is_empty());
        assert_eq!(tokens, vec![(3, Token::Enum, 7)]);
        assert_eq!(codes("enum \u{FEFF}"), vec![("E0002", 5, 8)]);
    }

    #[test]
    fn empty_and_whitespace() {
        assert!(kinds("").is_empty());
        assert!(kinds(" \n\t\r\n").is_empty());
    }
}
