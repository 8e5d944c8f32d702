//! Syntax errors: what the lexer and parser report, their codes (E0001..E0099) and the
//! long explanations that `trp explain` prints.
//!
//! Errors carry byte spans only; turning them into rendered diagnostics (file name, line,
//! column, source excerpt) is the compiler's job, so this crate stays free of I/O.

use crate::ast::Span;

/// One syntax error, with everything a diagnostic renderer needs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SyntaxError {
    /// `E0001`..`E0099`; see [`SYNTAX_CODES`].
    pub code: &'static str,
    /// One line, e.g. "expected one of `.`, `,`, found `)`".
    pub message: String,
    /// The primary span (the offending token or character).
    pub span: Span,
    /// Secondary spans with a short note each (e.g. "this `not` starts the nesting").
    pub labels: Vec<(Span, String)>,
    /// What the parser would have accepted here, as printed tokens (`` `.` ``, "a name").
    pub expected: Vec<String>,
    /// A suggestion, when there is an obvious one.
    pub help: Option<String>,
}

impl SyntaxError {
    pub fn new(code: &'static str, message: impl Into<String>, span: Span) -> Self {
        SyntaxError {
            code,
            message: message.into(),
            span,
            labels: Vec::new(),
            expected: Vec::new(),
            help: None,
        }
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    pub fn with_label(mut self, span: Span, note: impl Into<String>) -> Self {
        self.labels.push((span, note.into()));
        self
    }
}

impl std::fmt::Display for SyntaxError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "error[{}]: {} (bytes {}..{})",
            self.code, self.message, self.span.start, self.span.end
        )
    }
}

impl std::error::Error for SyntaxError {}

pub const UNEXPECTED_TOKEN: &str = "E0001";
pub const INVALID_CHARACTER: &str = "E0002";
pub const NUL_BYTE: &str = "E0003";
pub const BIDI_CHARACTER: &str = "E0004";
pub const INVALID_NUMBER: &str = "E0005";
pub const NESTING_TOO_DEEP: &str = "E0006";
pub const INVALID_UTF8: &str = "E0007";
pub const UNKNOWN_UNIT: &str = "E0008";
pub const USE_WITHOUT_NAMES: &str = "E0009";
pub const TOO_MANY_ERRORS: &str = "E0010";
pub const FILE_TOO_LARGE: &str = "E0011";
pub const CR_LINE_ENDING: &str = "E0012";

/// `(code, one-line title, long explanation in markdown with an example)` for every syntax
/// error code, in code order.
pub const SYNTAX_CODES: &[(&str, &str, &str)] = &[
    (
        UNEXPECTED_TOKEN,
        "unexpected token",
        "The parser found a token that cannot appear at this point. The message lists what \
would have been accepted.\n\nExample:\n\n```trp\ntrp wander(S: State) -> Action {\n    go_fwd :- \
front_zone(S) = obstacle_free   // missing `.`\n    turn_left.\n}\n```\n\nEvery rule, clause and \
concept rule ends with `.`; `use`, `extern pred` and learning-bias entries end with `;`.",
    ),
    (
        INVALID_CHARACTER,
        "invalid character",
        "A character that is not part of the language (outside a comment). Names are ASCII: \
`[a-z][A-Za-z0-9_]*` or `[A-Z_][A-Za-z0-9_]*`.\n\nExample:\n\n```trp\nconcept near(S: State) -> \
Bool { true :- dist(S) ≤ 1 m. }   // write `<=`\n```",
    ),
    (
        NUL_BYTE,
        "NUL byte in source",
        "The file contains a NUL byte (U+0000). Source files are text; a NUL usually means \
the file is binary or was truncated while written. Remove the byte.",
    ),
    (
        BIDI_CHARACTER,
        "bidirectional control character",
        "The file contains a Unicode bidirectional override or isolate character \
(U+202A..U+202E, U+2066..U+2069). They make text display in a different order than it is \
read (\"Trojan Source\", CVE-2021-42574), so they are rejected everywhere, in comments too.\n\n\
Example: a comment `// ok \\u{202E} ;)` can hide code visually. Delete the character.",
    ),
    (
        INVALID_NUMBER,
        "invalid number",
        "A number literal that is not a finite 64-bit float, e.g. `1e999` overflows to \
infinity.\n\nExample:\n\n```trp\ngo_fwd :- closest_obst(S, _, D, _), D > 1e400 m.   // use a \
representable value\n```",
    ),
    (
        NESTING_TOO_DEEP,
        "nesting too deep",
        "More than 64 levels of `(`, `{` and `not` are nested. Deeper nesting is never needed \
by a real program, and bounding it keeps the parser, printer and checker safe from stack \
overflow. The over-deep part is skipped.\n\nExample: `not not not ... p(S)` with 100 `not`s; \
`not not p(S)` is just `p(S)`.",
    ),
    (
        INVALID_UTF8,
        "invalid UTF-8",
        "The file is not valid UTF-8. The error points at the first bad byte. Re-save the file \
as UTF-8.",
    ),
    (
        UNKNOWN_UNIT,
        "unit not recognised",
        "A number is followed by a name that is not a unit. The units are `m` (metres), `rad` \
(radians) and `deg` (degrees, converted to radians).\n\nExample:\n\n```trp\ngo_fwd :- \
closest_obst(S, _, D, _), D > 50 cm.   // write `0.5 m`\n```",
    ),
    (
        USE_WITHOUT_NAMES,
        "`use` without names",
        "A `use` must name a module and what to import from it.\n\nExample:\n\n```trp\nuse nav;  \
           // error\nuse nav::*;          // everything\nuse nav::{State, closest_obst};\n```",
    ),
    (
        TOO_MANY_ERRORS,
        "too many syntax errors",
        "The file has so many syntax errors that the rest were not reported; usually it is \
not a `.trp` file at all. Fix the first errors and parse again.",
    ),
    (
        FILE_TOO_LARGE,
        "file too large",
        "Source files are limited to 4 GiB (4,294,967,295 bytes), because positions in the \
file are stored as 32-bit byte offsets. A `.trp` program is never that large: the file is \
probably not a program. Split generated programs into modules (`use a::b::*;`).",
    ),
    (
        CR_LINE_ENDING,
        "carriage return without line feed",
        "Lines end with LF (Unix) or CR LF (Windows). A carriage return (CR) not followed by \
LF is an error: files with old Mac line endings (CR only) would otherwise read as one line, so \
that a first `//` comment swallowed the whole program and line numbers were wrong. The error \
points at the first such CR; the file is not checked or formatted further until it is \
converted.\n\nFix: convert the line endings, e.g. `tr '\\r' '\\n' < old.trp > new.trp`, or \
save the file with LF line endings.",
    ),
];

/// Checks that `bytes` are UTF-8 and returns them as text; invalid UTF-8 is reported (E0007)
/// with the span of the first bad byte.
pub fn decode_source(bytes: &[u8]) -> Result<&str, SyntaxError> {
    std::str::from_utf8(bytes).map_err(|err| {
        let at = err.valid_up_to();
        let len = err.error_len().unwrap_or(bytes.len() - at).max(1);
        let what = match err.error_len() {
            Some(_) => "invalid UTF-8 byte sequence",
            None => "the file ends in the middle of a UTF-8 character",
        };
        SyntaxError::new(
            INVALID_UTF8,
            format!("{what} at byte offset {at}"),
            Span::new(at, (at + len).min(bytes.len())),
        )
        .with_help("source files must be UTF-8; re-save the file as UTF-8")
    })
}
