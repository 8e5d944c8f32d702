//! trp-grammar: the `.trp` language from source text to a syntax tree and back.
//!
//! Parsing never fails: [`parse`] returns a [`ast::Module`] and a list of syntax errors,
//! recovering so that one typo gives one error. Printing is canonical:
//! `parse(&print(m)).module.without_spans() == m.without_spans()` for every error-free module.
//!
//! ```
//! let parsed = trp_grammar::parse("enum Zone{obstacle,obstacle_free}\ntrp w(S:State)->Action{go_fwd.}");
//! assert!(parsed.errors.is_empty());
//! assert_eq!(
//!     trp_grammar::print(&parsed.module),
//!     "enum Zone { obstacle, obstacle_free }\n\ntrp w(S: State) -> Action {\n    go_fwd.\n}\n"
//! );
//!
//! let broken = trp_grammar::parse("enum Zone { obstacle obstacle_free }");
//! assert_eq!(broken.errors[0].code, "E0001");
//! assert_eq!(broken.errors[0].message, "expected `}` or `,`, found `obstacle_free`");
//! ```
//!
//! Every node the semantic model names has an [`ast::AstId`], numbered by [`parse`] and
//! [`build::module`] (see [`ast`]).
//!
//! The grammar, comment attachment and layout rules are in `book/src/reference/syntax.md`.

pub mod ast;
pub mod build;
mod comments;
pub mod equiv;
pub mod error;
mod ids;
pub mod lexer;
mod parser;
pub mod printer;
mod recover;

pub use equiv::{Equivalence, Structural, Structurally, VisitMut};
pub use error::{decode_source, SyntaxError, SYNTAX_CODES};
pub use parser::{parse, Parsed, MAX_DEPTH, MAX_ERRORS};
pub use printer::{
    format, number as print_number, print, print_clause, print_item, print_learn_entry,
    print_literal, print_literals, print_mode, print_mode_decl, print_param, print_params,
    print_quantity, print_term, print_trp_rule, print_value_rule, Print,
};
