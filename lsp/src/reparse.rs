//! Incremental re-parsing: after an edit inside one item of a file that parsed cleanly, parse
//! only that item's lines and splice the result into the previous tree, instead of parsing
//! the whole file again (the parser is the largest single part of a check: about 40 % of
//! the instructions of a check of 10,000 rules).
//!
//! The result must be exactly what `trp_grammar::parse` gives on the whole new text (spans,
//! comments and node ids included), since the compiler checks it as that. It is, when:
//!
//! * the previous tree has no syntax errors (so the file is a plain sequence of items, and
//!   the depth guard and the error caps of the parser have nothing to do at item boundaries);
//! * the edit lies within one item's *lines*: from the line after the previous item's end to
//!   the newline after this item's end, which are the comments `comments::attach` gives to
//!   this item (a comment on the previous item's last line is the previous item's, one after
//!   this item's end on the same line is this item's);
//! * no other item starts or ends on those lines;
//! * those lines alone parse without errors to exactly one item, without a `//!` module doc
//!   (unless it is the first item) or trailing comments (unless it is the last).
//!
//! Tokens cannot span a newline (comments are line comments), so lexing the lines alone gives
//! the same tokens as lexing them in the file. Anything else falls back to a whole parse.
//! The property test in `tests/incremental.rs` compares the two on random edit sequences.

use trp_grammar::ast::{Module, Span};
use trp_grammar::{Parsed, Structural, VisitMut};

/// Where a text differs from an earlier one (its *base*): `base[start..old_end]` became
/// `text[start..new_end]`; before `start` and after the ends the two are the same.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Changed {
    pub start: usize,
    pub old_end: usize,
    pub new_end: usize,
}

impl Changed {
    /// One edit of the base: `base[start..end]` replaced by `len` bytes.
    pub fn edit(start: usize, end: usize, len: usize) -> Self {
        let end = end.max(start);
        Changed {
            start,
            old_end: end,
            new_end: start + len,
        }
    }

    /// This change followed by an edit of its result: `current[start..end]` replaced by
    /// `len` bytes. The region grows to cover both.
    pub fn then(self, start: usize, end: usize, len: usize) -> Self {
        let end = end.max(start);
        let first = self.start.min(start);
        // The later end, in the current text; past `new_end` the current text is the base's
        // suffix, so it maps back to the base by the difference of the two ends.
        let current_end = self.new_end.max(end);
        Changed {
            start: first,
            old_end: self.old_end + (current_end - self.new_end),
            new_end: current_end + len - (end - start),
        }
    }
}

/// The position of the first `\n` at or after `at` (the text's length if none).
fn line_end(text: &str, at: usize) -> usize {
    text.as_bytes()
        .get(at..)
        .and_then(|rest| rest.iter().position(|&b| b == b'\n'))
        .map_or(text.len(), |i| at + i)
}

/// Moves every span by `by` bytes.
struct Shift(i64);

impl VisitMut for Shift {
    fn span(&mut self, span: &mut Span) {
        let at = |x: u32| u32::try_from(i64::from(x) + self.0).unwrap_or(0);
        *span = Span {
            start: at(span.start),
            end: at(span.end),
        };
    }
}

/// The parse of `text`, made from `base_module` (the clean parse of `base_text`) by
/// re-parsing only the item that `changed` touched; `None` when the conditions in the module
/// doc do not hold and the caller must parse the whole text.
pub fn reparse(
    base_text: &str,
    mut base_module: Module,
    changed: Changed,
    text: &str,
) -> Option<Parsed> {
    if !base_module.errors.is_empty()
        || changed.old_end > base_text.len()
        || changed.new_end > text.len()
        || u32::try_from(text.len()).is_err()
    {
        return None;
    }
    let items = &base_module.items;
    // The first item whose lines reach the edit.
    let i = items.partition_point(|it| line_end(base_text, it.span.end as usize) < changed.start);
    let this = items.get(i)?;
    let last = i + 1 == items.len();
    let start = match i.checked_sub(1).and_then(|p| items.get(p)) {
        Some(prev) => line_end(base_text, prev.span.end as usize) + 1,
        None => 0,
    };
    let end = if last {
        base_text.len()
    } else {
        line_end(base_text, this.span.end as usize)
    };
    let next_start = items.get(i + 1).map(|n| n.span.start as usize);
    if start > this.span.start as usize
        || start > changed.start
        || changed.old_end > end
        || next_start.is_some_and(|n| n <= end)
    {
        return None;
    }
    // `end` is at or after the edit's old end: in the unchanged suffix.
    let new_end = end - changed.old_end + changed.new_end;
    let lines = text.get(start..new_end)?;
    let parsed = trp_grammar::parse(lines);
    let mut piece = parsed.module;
    if !parsed.errors.is_empty()
        || !piece.errors.is_empty()
        || piece.items.len() != 1
        || (i > 0 && !piece.docs.is_empty())
        || (!last && !piece.trailing_comments.is_empty())
    {
        return None;
    }
    let to_file = &mut Shift(start as i64);
    for c in &mut piece.trailing_comments {
        c.walk_mut(to_file);
    }
    let mut item = piece.items.pop()?;
    item.walk_mut(to_file);
    let delta = changed.new_end as i64 - changed.old_end as i64;
    if delta != 0 {
        let after = &mut Shift(delta);
        for it in base_module.items.iter_mut().skip(i + 1) {
            it.walk_mut(after);
        }
        if !last {
            for c in &mut base_module.trailing_comments {
                c.walk_mut(after);
            }
        }
    }
    if i == 0 {
        base_module.docs = piece.docs;
    }
    if last {
        base_module.trailing_comments = piece.trailing_comments;
    }
    *base_module.items.get_mut(i)? = item;
    base_module.span = Span::new(0, text.len());
    base_module.number_nodes();
    Some(Parsed {
        module: base_module,
        errors: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// What gets inserted: pieces of `.trp`, comments of every kind, and characters that
    /// break it.
    const PIECES: [&str; 22] = [
        "(",
        ")",
        ".",
        ",",
        ":-",
        " ",
        "\n",
        "S",
        "go_fwd",
        "\u{e9}",
        "{",
        "}",
        "not ",
        "1.5 m",
        "9",
        "= obstacle",
        " // why\n",
        "/// doc\n",
        "//! module doc\n",
        "// ",
        "\ntrp z(S: State) -> Action { stop. }\n",
        "}\n\n",
    ];

    /// Programs to edit: the examples, and one with comments at every place they can go.
    fn texts() -> Vec<String> {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/nav");
        let mut paths: Vec<_> = std::fs::read_dir(dir)
            .expect("examples/nav")
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "trp"))
            .collect();
        paths.sort();
        let mut v: Vec<String> = paths
            .iter()
            .map(|p| std::fs::read_to_string(p).expect("an example"))
            .collect();
        v.push(
            "//! A module.\nuse nav::{State, closest_obst}; // tail\n// before\n\
             enum Zone { obstacle, obstacle_free } // zone\n\n/// Doc.\n\
             concept front_zone(S: State) -> Zone {\n    // in\n    obstacle :- closest_obst(S, _, D, _), D <= 0.49 m. // end\n    obstacle_free.\n}\n\
             // between\n\ntrp a(S: State) -> Action {\n    go_fwd :- front_zone(S) = obstacle_free.\n    stop.\n} // after\n// trailing\n"
                .to_string(),
        );
        v
    }

    fn floor(text: &str, at: usize) -> usize {
        crate::text::floor_boundary(text, at)
    }

    /// Edit, and whenever the re-parse answers, its answer is the whole parse's; the whole
    /// parse is the next base, as in the server. Returns how many re-parses answered.
    fn run(text: &str, edits: &[Vec<(f64, usize, usize)>]) -> Result<usize, TestCaseError> {
        let mut text = text.to_string();
        let mut answered = 0;
        for batch in edits {
            let base = trp_grammar::parse(&text);
            let base_text = text.clone();
            let mut changed: Option<Changed> = None;
            for &(at, delete, piece) in batch {
                let start = floor(&text, (at * text.len() as f64) as usize);
                let end = floor(&text, start + delete).max(start);
                let insert = PIECES[piece % PIECES.len()];
                text.replace_range(start..end, insert);
                changed = Some(match changed {
                    None => Changed::edit(start, end, insert.len()),
                    Some(c) => c.then(start, end, insert.len()),
                });
            }
            let Some(changed) = changed else { continue };
            // The changed region is right: the texts agree outside it.
            prop_assert_eq!(&base_text[..changed.start], &text[..changed.start]);
            prop_assert_eq!(&base_text[changed.old_end..], &text[changed.new_end..]);
            let whole = trp_grammar::parse(&text);
            if base.is_ok() {
                if let Some(re) = reparse(&base_text, base.module, changed, &text) {
                    answered += 1;
                    prop_assert!(whole.is_ok(), "a re-parse answered for a broken text");
                    prop_assert_eq!(&re.module, &whole.module, "text:\n{}", text);
                }
            }
        }
        Ok(answered)
    }

    fn edit() -> impl Strategy<Value = (f64, usize, usize)> {
        (
            0.0..1.0f64,
            prop_oneof![3 => Just(0usize), 1 => 1..12usize],
            0..64usize,
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

        #[test]
        fn reparse_equals_a_whole_parse(
            which in 0..64usize,
            edits in prop::collection::vec(prop::collection::vec(edit(), 1..4), 1..12),
        ) {
            let texts = texts();
            run(&texts[which % texts.len()], &edits)?;
        }
    }

    /// The property above must not hold only because the re-parse always declines: on
    /// edits inside a rule it answers, and so does every program's first edit here.
    #[test]
    fn edits_inside_an_item_are_reparsed() {
        for text in texts() {
            let at = text.find(":-").expect("a rule") as f64 / text.len() as f64;
            // `:-` replaced by `:-` is a real edit of the region, and a clean one.
            let answered = run(&text, &[vec![(at, 2, 4)]]).expect("equal");
            assert_eq!(answered, 1, "{text}");
        }
    }

    #[test]
    fn changes_compose() {
        // "abcdef": replace "cd" by "XYZ" -> "abXYZef", then "bX" by "" -> "aYZef".
        let c = Changed::edit(2, 4, 3).then(1, 3, 0);
        assert_eq!(
            c,
            Changed {
                start: 1,
                old_end: 4,
                new_end: 3
            }
        );
        let base = "abcdef";
        let now = "aYZef";
        assert_eq!(&base[..c.start], &now[..c.start]);
        assert_eq!(&base[c.old_end..], &now[c.new_end..]);
    }
}
