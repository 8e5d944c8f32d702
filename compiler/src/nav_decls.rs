//! The nav built-ins as `.trp` declarations: built as AST from the runtime's table
//! (`trp_runtime::nav::Builtin`) and written by the one printer, so the runtime holds only
//! data and `nav.trp` can be checked against it (see the test below and `tests/examples.rs`).

use trp_grammar::ast::{Item, Mode};
use trp_grammar::build::{self, BuildResult};
use trp_runtime::nav::{Builtin, NavMode};

/// `extern pred dist(+L: Landmark) -> Meters;`, with the built-in's doc line.
pub fn declaration(b: Builtin) -> BuildResult<Item> {
    let sig = b.signature();
    let params = sig
        .params
        .iter()
        .map(|p| {
            let mode = match p.mode {
                NavMode::In => Mode::In,
                NavMode::Out => Mode::Out,
            };
            build::param(Some(mode), p.name, p.ty.name())
        })
        .collect::<BuildResult<Vec<_>>>()?;
    build::extern_pred(b.name(), params, sig.result.map(|t| t.name()))?.with_docs(&[b.doc()])
}

/// The declaration's one line, as the printer writes it (without its doc comment).
pub fn declaration_line(b: Builtin) -> BuildResult<String> {
    let mut item = declaration(b)?;
    item.docs.clear();
    Ok(trp_grammar::print_item(&item).trim_end().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_prints_as_the_source_declares_it() {
        assert_eq!(
            declaration_line(Builtin::ClosestObst).expect("builds"),
            "extern pred closest_obst(+S: State, -L: Landmark, -D: Meters, -A: Radians);"
        );
        assert_eq!(
            declaration_line(Builtin::Dist).expect("builds"),
            "extern pred dist(+L: Landmark) -> Meters;"
        );
        for b in Builtin::ALL {
            let item = declaration(b).expect("every built-in's names are valid");
            let text = trp_grammar::print_item(&item);
            assert!(text.starts_with(&format!("/// {}\n", b.doc())), "{text}");
            // What the printer writes parses back to the same declaration.
            let parsed = trp_grammar::parse(&text);
            assert!(parsed.errors.is_empty(), "{text}");
            assert_eq!(
                trp_grammar::print(&parsed.module),
                text,
                "{} does not round-trip",
                b.name()
            );
        }
    }

    /// The embedded `nav.trp` the checker reads declares exactly the runtime's built-ins, in
    /// the table's order, each as the printer writes it.
    #[test]
    fn nav_trp_declares_the_runtime_table() {
        let declared: Vec<&str> = crate::load::NAV_SOURCE
            .lines()
            .filter(|l| l.starts_with("extern pred"))
            .collect();
        let table: Vec<String> = Builtin::ALL
            .iter()
            .map(|b| declaration_line(*b).expect("builds"))
            .collect();
        assert_eq!(declared, table);
    }
}
