//! Positions: byte offsets (what the compiler's spans are) to and from LSP positions (line and
//! UTF-16 column, what the protocol speaks), and incremental edits of a document's text.
//!
//! Every conversion clamps: a position past the end of a line or of the file, or inside a
//! character, maps to the nearest valid offset, so no client message can make a lookup panic.

use lsp_types::{Position, Range, TextDocumentContentChangeEvent};

/// The start offsets of a text's lines, for conversions both ways.
#[derive(Debug, Clone)]
pub struct LineIndex {
    /// Byte offset at which each line starts (line 0 at 0).
    starts: Vec<usize>,
}

impl LineIndex {
    pub fn new(text: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { starts }
    }

    /// The LSP position of byte `offset` (clamped to the text and to a char boundary).
    pub fn position(&self, text: &str, offset: usize) -> Position {
        let offset = floor_boundary(text, offset);
        let line = self
            .starts
            .partition_point(|&s| s <= offset)
            .saturating_sub(1);
        let start = self.starts.get(line).copied().unwrap_or(0);
        let col: usize = text
            .get(start..offset)
            .map_or(0, |s| s.chars().map(char::len_utf16).sum());
        Position::new(line as u32, col as u32)
    }

    pub fn range(&self, text: &str, start: usize, end: usize) -> Range {
        Range::new(self.position(text, start), self.position(text, end))
    }

    /// The byte offset of an LSP position; a column past the line's end gives the line's end
    /// (before its newline), a line past the end gives the end of the text.
    pub fn offset(&self, text: &str, pos: Position) -> usize {
        let Some(&start) = self.starts.get(pos.line as usize) else {
            return text.len();
        };
        let end = self
            .starts
            .get(pos.line as usize + 1)
            .map_or(text.len(), |&next| next - 1);
        let line = text.get(start..end).unwrap_or("");
        let mut units = 0usize;
        for (i, c) in line.char_indices() {
            if units >= pos.character as usize {
                return start + i;
            }
            units += c.len_utf16();
        }
        // A `\r` before the newline is not part of the line's columns.
        let line_end = if line.ends_with('\r') { end - 1 } else { end };
        if units == pos.character as usize {
            start + line.len()
        } else {
            line_end
        }
    }
}

/// The largest char boundary `<= offset` inside `text`.
pub fn floor_boundary(text: &str, offset: usize) -> usize {
    let mut b = offset.min(text.len());
    while b > 0 && !text.is_char_boundary(b) {
        b -= 1;
    }
    b
}

/// Apply one `didChange` content change (a whole-text replacement or a range edit); for a
/// range edit, the bytes `start..end` that were replaced and the length of what replaced them.
pub fn apply_change(
    text: &mut String,
    change: &TextDocumentContentChangeEvent,
) -> Option<(usize, usize, usize)> {
    match change.range {
        None => {
            text.clone_from(&change.text);
            None
        }
        Some(range) => {
            let index = LineIndex::new(text);
            let start = index.offset(text, range.start);
            let end = index.offset(text, range.end).max(start);
            text.replace_range(start..end, &change.text);
            Some((start, end, change.text.len()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_round_trip_over_multibyte_text() {
        let text = "ab\n\u{e9}\u{1F600}x\r\ny";
        let idx = LineIndex::new(text);
        for (offset, _) in text.char_indices() {
            let p = idx.position(text, offset);
            assert_eq!(idx.offset(text, p), offset, "offset {offset} via {p:?}");
        }
        // U+1F600 is two UTF-16 units.
        assert_eq!(
            idx.position(text, text.find('x').unwrap()),
            Position::new(1, 3)
        );
        // Past the end of a line: the line's end, before `\r\n`.
        assert_eq!(
            idx.offset(text, Position::new(1, 99)),
            text.find('\r').unwrap()
        );
        assert_eq!(idx.offset(text, Position::new(9, 0)), text.len());
    }

    #[test]
    fn range_edits_apply() {
        let mut text = "go_fwd.\nstop.\n".to_string();
        let change = TextDocumentContentChangeEvent {
            range: Some(Range::new(Position::new(1, 0), Position::new(1, 4))),
            range_length: None,
            text: "turn_left".into(),
        };
        apply_change(&mut text, &change);
        assert_eq!(text, "go_fwd.\nturn_left.\n");
    }
}
