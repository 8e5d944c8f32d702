//! trp-grammar: the `.trp` language from source text to a syntax tree and back.
//!
//! Parsing never fails: [`parse`] returns a [`ast::Module`] and a list of syntax errors,
//! recovering so that one typo gives one error. Printing is canonical:
//! `parse(&print(m)).module.without_spans() == m.without_spans()` for every error-free module.

pub mod ast;
mod comments;
pub mod error;
pub mod lexer;
mod parser;
pub mod printer;
mod strip_spans;

pub use error::{decode_source, SyntaxError, SYNTAX_CODES};
pub use parser::{parse, Parsed, MAX_DEPTH, MAX_ERRORS};
pub use printer::{format, print};
