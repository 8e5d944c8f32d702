//! `parse`: source text to a [`Module`] plus syntax errors. It never fails.
//!
//! The pipeline: lex (comments are tokens) -> split off the comments -> bound the nesting
//! depth (dropping over-deep regions, E0006) -> the LR parser generated from `trp.lalrpop`,
//! with error recovery -> re-attach the comments to the nodes by byte position. Tokens that
//! the lexer or the depth guard dropped already have an error, so the parser error that their
//! absence causes next is suppressed: one mistake, one error.

use lalrpop_util::{lalrpop_mod, ErrorRecovery, ParseError};

use crate::ast::{Module, Span};
use crate::comments;
use crate::error::{self, SyntaxError};
use crate::lexer::{self, CommentTok, LexError, Spanned, Token};

lalrpop_mod!(
    #[allow(clippy::all, clippy::pedantic, unused_qualifications, unused_parens)]
    pub(crate) grammar,
    "/trp.rs"
);

/// How many levels of `(`, `{` and `not` may nest. Real programs need a handful; the bound
/// keeps every recursive walk of the tree (printer, checker, `Drop`) far from the stack limit.
pub const MAX_DEPTH: usize = 64;

/// At most this many errors are reported per file; a file with more is rarely `.trp` at all.
pub const MAX_ERRORS: usize = 100;

/// The result of [`parse`]: the module that could be parsed, and every syntax error.
#[derive(Debug, Clone)]
pub struct Parsed {
    pub module: Module,
    pub errors: Vec<SyntaxError>,
}

impl Parsed {
    pub fn is_ok(&self) -> bool {
        self.errors.is_empty()
    }
}

/// Parses a `.trp` source. Items with syntax errors are left out of the module (or, for an
/// error inside a rule, clause or learning entry, just that part); each error is in `errors`,
/// sorted by position.
pub fn parse(source: &str) -> Parsed {
    if u32::try_from(source.len()).is_err() {
        // Spans are u32 byte offsets; refuse rather than report wrong positions.
        return Parsed {
            module: empty_module(""),
            errors: vec![SyntaxError::new(
                error::FILE_TOO_LARGE,
                format!("the file is {} bytes; the limit is 4 GiB", source.len()),
                Span::default(),
            )],
        };
    }
    // Past the cap nothing more is shown, so neither the lexer nor the parser keeps more than
    // about that many errors: memory stays bounded on a file of millions of mistakes.
    let lexed = lexer::lex_bounded(source, MAX_ERRORS + 1);
    let (all_tokens, mut errors) = (lexed.tokens, lexed.errors);
    let mut more_errors = lexed.more_errors;
    let mut cut_at = lexed.cut_at;
    // Positions right after a dropped bad token: a parser error there is a consequence.
    let mut suppress_at: Vec<usize> = errors.iter().map(|e| e.span.end as usize).collect();

    let mut comment_toks: Vec<(Span, CommentTok<'_>)> = Vec::new();
    let capacity = all_tokens.len();
    let code_tokens = all_tokens
        .into_iter()
        .filter_map(|(start, token, end)| match token {
            Token::Comment(c) => {
                comment_toks.push((Span::new(start, end), c));
                None
            }
            other => Some((start, other, end)),
        });
    let tokens = bound_depth(code_tokens, capacity, &mut errors, &mut suppress_at);
    if let Some(at) = cut_at {
        // The parser's end-of-input error at the cut is a consequence of the cut.
        suppress_at.push(at);
    }
    suppress_at.sort_unstable();

    // Parser errors that may be suppressed as consequences are kept besides the cap.
    let mut recovered = Recovered::new(MAX_ERRORS + 1 + 2 * suppress_at.len());
    let mut reported: Vec<SyntaxError> = Vec::new();
    let braces = Braces::new(&tokens);
    // Where each token ends, to point right after the token before an error.
    let token_ends: Vec<u32> = tokens.iter().map(|t| t.2 as u32).collect();
    let block_opens: Vec<usize> = braces.opens.iter().map(|b| b.0).collect();
    // Once the parser has found more errors than can be shown, it reads no further.
    let full = recovered.full.clone();
    let parser_cut = std::rc::Rc::new(std::cell::Cell::new(None::<usize>));
    let parser_cut_in = parser_cut.clone();
    // By reference: the partial trees of error nodes re-read the tokens afterwards.
    let stream = tokens.iter().copied().take_while(move |tok| {
        if full.get() {
            parser_cut_in.set(Some(tok.0));
            false
        } else {
            true
        }
    });
    let result = grammar::ModuleParser::new().parse(
        &mut recovered,
        &mut reported,
        stream.map(Ok::<_, LexError>),
    );
    if let Some(at) = parser_cut.get() {
        cut_at = Some(cut_at.map_or(at, |c| c.min(at)));
        suppress_at.push(at);
        suppress_at.sort_unstable();
    }
    let context = ErrorContext {
        source,
        suppress_at: &suppress_at,
        braces: &braces,
        token_ends: &token_ends,
    };
    let mut module = match result {
        Ok(module) => *module,
        // Recovery at item level accepts any input up to the end of the file, so this is only
        // reached if recovery itself gives up; report the error rather than fail.
        Err(err) => {
            context.push(err, &mut errors);
            empty_module(source)
        }
    };
    module.span = Span::new(0, source.len());
    more_errors += recovered.more;
    // Where the parser met each error, for the partial trees (the reported message may point
    // elsewhere, e.g. after the token before).
    let mut error_at: Vec<usize> = recovered.kept.iter().map(error_location).collect();
    error_at.extend(reported.iter().map(|e| e.span.start as usize));
    for err in recovered.kept {
        context.push(err, &mut errors);
    }
    errors.extend(reported);
    if !error_at.is_empty() {
        module.errors = crate::recover::error_nodes(&module, &tokens, &error_at);
    }
    comments::attach(&mut module, source, comment_toks, &block_opens);
    // Ids last: error nodes' partial trees are numbered with the rest.
    module.number_nodes();

    errors.sort_by_key(|e| (e.span.start, e.span.end));
    if errors.len() > MAX_ERRORS || more_errors > 0 {
        let rest = errors.len().saturating_sub(MAX_ERRORS) + more_errors;
        errors.truncate(MAX_ERRORS);
        let at = errors.last().map_or(Span::default(), |e| e.span);
        let message = match cut_at {
            // Past the cut the parser did not run: its errors there are not counted.
            Some(cut) => format!(
                "at least {rest} more syntax errors not shown; the file was not parsed past line {}",
                line_of(source, cut)
            ),
            None => format!("{rest} more syntax errors not shown"),
        };
        errors.push(SyntaxError::new(error::TOO_MANY_ERRORS, message, at));
    }
    Parsed { module, errors }
}

/// The byte offset at which the parser met an error.
fn error_location(e: &ParseError<usize, Token<'_>, LexError>) -> usize {
    match e {
        ParseError::InvalidToken { location } | ParseError::UnrecognizedEof { location, .. } => {
            *location
        }
        ParseError::UnrecognizedToken { token, .. } | ParseError::ExtraToken { token } => token.0,
        ParseError::User { .. } => 0,
    }
}

/// The 1-based line of byte offset `at`.
fn line_of(source: &str, at: usize) -> usize {
    let prefix = source.get(..at).unwrap_or(source);
    prefix.bytes().filter(|&b| b == b'\n').count() + 1
}

type Error<'s> = ParseError<usize, Token<'s>, LexError>;

/// The grammar's error-recovery sink: keeps the first `cap` parser errors (without the tokens
/// recovery dropped, which [`ErrorContext::push`] never reads) and counts the rest; `full`
/// tells the token stream to end once the cap is passed.
pub(crate) struct Recovered<'s> {
    kept: Vec<Error<'s>>,
    more: usize,
    cap: usize,
    full: std::rc::Rc<std::cell::Cell<bool>>,
}

impl<'s> Recovered<'s> {
    pub(crate) fn new(cap: usize) -> Self {
        Recovered {
            kept: Vec::new(),
            more: 0,
            cap,
            full: std::rc::Rc::default(),
        }
    }

    pub(crate) fn push(&mut self, recovery: ErrorRecovery<usize, Token<'s>, LexError>) {
        if self.kept.len() < self.cap {
            self.kept.push(recovery.error);
        } else {
            self.more += 1;
            self.full.set(true);
        }
    }

    /// No error was pushed (a repair of an error node parsed cleanly).
    pub(crate) fn is_empty(&self) -> bool {
        self.kept.is_empty() && self.more == 0
    }
}

fn empty_module(source: &str) -> Module {
    Module {
        docs: Vec::new(),
        items: Vec::new(),
        trailing_comments: Vec::new(),
        errors: Vec::new(),
        span: Span::new(0, source.len()),
    }
}

/// Drops regions nested deeper than [`MAX_DEPTH`]: from an over-deep `(` or `{` to its
/// matching close, and over-deep `not`s. Depth counts open brackets plus the run of `not`s
/// just before (so `not not not p` and `not (not (p))` both count).
fn bound_depth<'s>(
    tokens: impl Iterator<Item = Spanned<'s>>,
    capacity: usize,
    errors: &mut Vec<SyntaxError>,
    suppress_at: &mut Vec<usize>,
) -> Vec<Spanned<'s>> {
    let mut kept = Vec::with_capacity(capacity);
    let mut depth = 0usize;
    let mut not_run = 0usize;
    // While skipping an over-deep bracket: the depth to come back to, and where it started.
    let mut skipping: Option<(usize, usize)> = None;
    let mut reported = false;
    let mut report = |errors: &mut Vec<SyntaxError>, start: usize, end: usize| {
        if !reported {
            reported = true;
            errors.push(
                SyntaxError::new(
                    error::NESTING_TOO_DEEP,
                    format!(
                        "nesting too deep: more than {MAX_DEPTH} levels of `(`, `{{` and `not`"
                    ),
                    Span::new(start, end),
                )
                .with_help("the over-deep part is skipped; simplify the condition"),
            );
        }
    };
    for tok in tokens {
        let (start, token, end) = tok;
        if let Some((target, _)) = skipping {
            match token {
                Token::LParen | Token::LBrace => depth += 1,
                Token::RParen | Token::RBrace => depth = depth.saturating_sub(1),
                _ => {}
            }
            if depth == target {
                skipping = None;
                suppress_at.push(end);
            }
            continue;
        }
        match token {
            Token::LParen | Token::LBrace => {
                if depth + not_run >= MAX_DEPTH {
                    report(errors, start, end);
                    skipping = Some((depth, start));
                    depth += 1;
                    continue;
                }
                depth += 1;
            }
            Token::RParen | Token::RBrace => {
                depth = depth.saturating_sub(1);
                not_run = 0;
            }
            Token::Not => {
                if depth + not_run >= MAX_DEPTH {
                    report(errors, start, end);
                    suppress_at.push(end);
                    continue;
                }
                not_run += 1;
            }
            _ => not_run = 0,
        }
        kept.push((start, token, end));
    }
    if let Some((_, start)) = skipping {
        // The over-deep region runs to the end of the file: the parser's end-of-input error
        // is a consequence too.
        suppress_at.push(start);
    }
    kept
}

/// Every `{` with its matching `}` (if any) and its enclosing `{`, to point at the block a
/// missing `}` leaves open.
struct Braces {
    /// `(position of the '{', position of its '}' or usize::MAX, index of the parent)`.
    opens: Vec<(usize, usize, Option<usize>)>,
}

impl Braces {
    fn new(tokens: &[Spanned<'_>]) -> Self {
        let mut opens: Vec<(usize, usize, Option<usize>)> = Vec::new();
        let mut stack: Vec<usize> = Vec::new();
        for (start, token, _) in tokens {
            match token {
                Token::LBrace => {
                    opens.push((*start, usize::MAX, stack.last().copied()));
                    stack.push(opens.len() - 1);
                }
                Token::RBrace => {
                    if let Some(open) = stack.pop().and_then(|i| opens.get_mut(i)) {
                        open.1 = *start;
                    }
                }
                _ => {}
            }
        }
        Braces { opens }
    }

    /// The innermost `{` before `pos` that is still open at `pos`. Walks up the parents, at
    /// most the nesting limit.
    fn unclosed_at(&self, pos: usize) -> Option<usize> {
        let mut idx = self.opens.partition_point(|o| o.0 < pos).checked_sub(1);
        while let Some(i) = idx {
            let (open, close, parent) = *self.opens.get(i)?;
            if close > pos {
                return Some(open);
            }
            idx = parent;
        }
        None
    }
}

/// What converting a parser error needs to know about the file.
struct ErrorContext<'a> {
    source: &'a str,
    /// Positions right after dropped tokens, sorted.
    suppress_at: &'a [usize],
    braces: &'a Braces,
    /// The end of every token the parser saw, in order.
    token_ends: &'a [u32],
}

impl ErrorContext<'_> {
    /// The last dropped region ends at or before `pos` with only whitespace between: the
    /// error at `pos` is a consequence of the drop, already reported.
    fn follows_dropped(&self, pos: usize) -> bool {
        let idx = self.suppress_at.partition_point(|&p| p <= pos);
        idx > 0
            && self
                .suppress_at
                .get(idx - 1)
                .and_then(|&p| self.source.get(p..pos))
                .is_some_and(|gap| gap.trim().is_empty())
    }

    /// A `.` or `;` forgotten at the end of a line: point right after the line's last token.
    fn label_missing_terminator(&self, e: &mut SyntaxError, pos: usize) {
        let Some(terminator) = ["`.`", "`;`"]
            .into_iter()
            .find(|t| e.expected.iter().any(|x| x == t))
        else {
            return;
        };
        let idx = self
            .token_ends
            .partition_point(|&end| (end as usize) <= pos);
        let Some(prev_end) = idx.checked_sub(1).and_then(|i| self.token_ends.get(i)) else {
            return;
        };
        let prev_end = *prev_end as usize;
        let on_later_line = self
            .source
            .get(prev_end..pos)
            .is_some_and(|gap| gap.contains('\n'));
        if on_later_line {
            e.labels.push((
                Span::new(prev_end, prev_end),
                format!("{terminator} expected after this"),
            ));
        }
    }

    /// Points at the block that a missing `}` leaves open.
    fn label_unclosed(&self, e: &mut SyntaxError, pos: usize) {
        if e.expected.iter().any(|x| x == "`}`") {
            if let Some(open) = self.braces.unclosed_at(pos) {
                e.labels.push((
                    Span::new(open, open + 1),
                    "this block is not closed".to_string(),
                ));
            }
        }
    }

    fn push(&self, err: ParseError<usize, Token<'_>, LexError>, errors: &mut Vec<SyntaxError>) {
        let source = self.source;
        match err {
            ParseError::UnrecognizedToken {
                token: (start, token, end),
                expected,
            } => {
                if self.follows_dropped(start) {
                    return;
                }
                let expected = describe_expected(&expected);
                let found = describe_token(&token, source.get(start..end).unwrap_or(""));
                let mut e = SyntaxError::new(
                    error::UNEXPECTED_TOKEN,
                    format!("expected {}, found {found}", join_expected(&expected)),
                    Span::new(start, end),
                );
                e.help = help_for(&expected, &token);
                e.expected = expected;
                if starts_item(&token) {
                    self.label_unclosed(&mut e, start);
                }
                self.label_missing_terminator(&mut e, start);
                errors.push(e);
            }
            ParseError::UnrecognizedEof { location, expected } => {
                if self.suppress_at.last().is_some_and(|&p| p >= location)
                    || self.follows_dropped(location)
                {
                    return;
                }
                let expected = describe_expected(&expected);
                let mut e = SyntaxError::new(
                    error::UNEXPECTED_TOKEN,
                    format!(
                        "expected {}, found the end of the file",
                        join_expected(&expected)
                    ),
                    Span::new(location, location),
                );
                e.help = help_for(&expected, &Token::RBrace);
                e.expected = expected;
                self.label_unclosed(&mut e, location);
                errors.push(e);
            }
            ParseError::InvalidToken { location } => errors.push(SyntaxError::new(
                error::INVALID_CHARACTER,
                "invalid token",
                Span::new(location, location + 1),
            )),
            ParseError::ExtraToken {
                token: (start, token, end),
            } => errors.push(SyntaxError::new(
                error::UNEXPECTED_TOKEN,
                format!(
                    "unexpected {}",
                    describe_token(&token, source.get(start..end).unwrap_or(""))
                ),
                Span::new(start, end),
            )),
            // The token stream never yields errors: lexical errors were reported and dropped.
            ParseError::User { .. } => {}
        }
    }
}

fn starts_item(token: &Token<'_>) -> bool {
    matches!(
        token,
        Token::Use
            | Token::Enum
            | Token::Pred
            | Token::Extern
            | Token::Concept
            | Token::Trp
            | Token::Learn
            | Token::Grammar
    )
}

/// lalrpop lists terminals as quoted grammar strings; show them as a reader would.
fn describe_expected(expected: &[String]) -> Vec<String> {
    let mut out: Vec<String> = expected
        .iter()
        .map(|t| {
            let bare = t.trim_matches('"');
            match bare {
                "lower-case name" | "number" => format!("a {bare}"),
                "upper-case name" => "an upper-case name".to_string(),
                "`_`-prefixed name" => "a `_`-prefixed name".to_string(),
                other => format!("`{}`", other.replace("\\\"", "\"")),
            }
        })
        .collect();
    out.dedup();
    out
}

/// The message's list: the five tokens that start a term are said as "a term".
fn join_expected(expected: &[String]) -> String {
    const TERM_STARTS: [&str; 5] = [
        "a lower-case name",
        "an upper-case name",
        "a `_`-prefixed name",
        "`_`",
        "a number",
    ];
    let mut condensed: Vec<String> = expected.to_vec();
    if TERM_STARTS.iter().all(|t| expected.iter().any(|e| e == t)) {
        condensed.retain(|e| !TERM_STARTS.contains(&e.as_str()));
        condensed.insert(0, "a term (a name, `_` or a number)".to_string());
    }
    match condensed.as_slice() {
        [] => "nothing more".to_string(),
        [one] => one.clone(),
        [a, b] => format!("{a} or {b}"),
        many => format!("one of {}", many.join(", ")),
    }
}

fn describe_token(token: &Token<'_>, text: &str) -> String {
    match token {
        Token::Lower(n) => format!("`{n}`"),
        Token::Upper(n) | Token::UnderscoreVar(n) => format!("`{n}`"),
        Token::Number(_) => format!("the number `{text}`"),
        _ if is_keyword(token) => format!("the keyword `{text}`"),
        _ => format!("`{text}`"),
    }
}

fn is_keyword(token: &Token<'_>) -> bool {
    matches!(
        token,
        Token::Use
            | Token::Enum
            | Token::Pred
            | Token::Extern
            | Token::Concept
            | Token::Trp
            | Token::Goal
            | Token::Learn
            | Token::Grammar
            | Token::Head
            | Token::Body
            | Token::Compare
            | Token::Set
            | Token::Not
    )
}

fn help_for(expected: &[String], found: &Token<'_>) -> Option<String> {
    let has = |s: &str| expected.iter().any(|e| e == s);
    if starts_item(found) && has("`}`") {
        return Some("the block before this item is missing its closing `}`".to_string());
    }
    if matches!(found, Token::Eq) && has("a number") {
        return Some("equality is a single `=`".to_string());
    }
    if matches!(found, Token::LParen) && has("`=`") && has("`<`") {
        return Some(
            "only lower-case names can be called: predicates, concepts and TRPs start with a \
             lower-case letter"
                .to_string(),
        );
    }
    if is_keyword(found) && has("a lower-case name") {
        return Some("keywords cannot be used as names".to_string());
    }
    if matches!(found, Token::Upper(_)) && has("a lower-case name") && !has("an upper-case name") {
        return Some(
            "predicates, TRPs, enum values and actions are lower-case; upper-case names are \
             variables and types"
                .to_string(),
        );
    }
    if matches!(found, Token::Lower(_)) && has("an upper-case name") && !has("a lower-case name") {
        return Some("variables and types start with an upper-case letter".to_string());
    }
    if has("`.`") && !matches!(found, Token::Dot) {
        return Some("rules and clauses end with `.`".to_string());
    }
    if has("`;`") && !matches!(found, Token::Semi) {
        return Some("`use`, `extern pred` and learning entries end with `;`".to_string());
    }
    None
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_count_past_the_cap_is_exact_for_lexical_errors() {
        let text = "! ".repeat(1000);
        let parsed = super::parse(&text);
        assert_eq!(parsed.errors.len(), super::MAX_ERRORS + 1);
        let last = parsed.errors.last().map(|e| e.message.as_str());
        assert_eq!(
            last,
            Some("at least 900 more syntax errors not shown; the file was not parsed past line 1")
        );
        let (_, errors) = crate::lexer::lex(&text);
        assert_eq!(errors.len(), 1000, "the unbounded lexer keeps every error");
    }

    #[test]
    fn below_the_cap_nothing_is_cut() {
        let text = "! ".repeat(50) + "\ntrp a(S: State) -> Action { go_fwd. }\n";
        let parsed = super::parse(&text);
        assert_eq!(parsed.errors.len(), 50);
        assert_eq!(parsed.module.items.len(), 1);
    }
}
