//! trp-grammar: the `.trp` language from source text to a syntax tree and back.
//!
//! Parsing never fails: it returns a [`ast::Module`] and a list of syntax errors, recovering
//! so that one typo gives one error. Printing is canonical: `parse(print(m)) == m`.

pub mod ast;
