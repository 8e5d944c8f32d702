//! Which diagnostics a user is shown, and in what order: every pass's diagnostics and the
//! lints' findings sorted by place, at most [`crate::MAX_DIAGNOSTICS_PER_FILE`] a file, then
//! one diagnostic per capped file saying how many were left out.
//!
//! Findings are rendered here, and only those shown: a file can hold tens of thousands of
//! findings (a generated TRP whose every rule is shadowed), and rendering all of them to
//! throw away all but a hundred made the check's time and memory grow with them.

use crate::codes;
use crate::diagnostics::{Diagnostic, Severity};
use crate::lints::Finding;
use crate::MAX_DIAGNOSTICS_PER_FILE;
use std::cmp::Reverse;
use std::collections::{BTreeMap, HashMap};

/// A diagnostic made by a pass, or a lint's finding not rendered yet.
enum Entry<'f> {
    Ready(Diagnostic),
    Found(&'f Finding<'f>),
}

impl Entry<'_> {
    fn file(&self) -> Option<usize> {
        match self {
            Entry::Ready(d) => d.primary.as_ref().map(|l| l.file),
            Entry::Found(f) => Some(f.place().0),
        }
    }

    /// File, then offset, then errors before warnings at one offset; diagnostics without a
    /// place sort with the first file's start.
    fn key(&self) -> (usize, u32, Reverse<Severity>) {
        match self {
            Entry::Ready(d) => match &d.primary {
                Some(l) => (l.file, l.span.start, Reverse(d.severity)),
                None => (0, 0, Reverse(d.severity)),
            },
            Entry::Found(f) => {
                let (file, span) = f.place();
                (file, span.start, Reverse(Severity::Warning))
            }
        }
    }

    fn is_error(&self) -> bool {
        match self {
            Entry::Ready(d) => d.is_error(),
            Entry::Found(_) => false,
        }
    }

    fn into_diagnostic(self) -> Diagnostic {
        match self {
            Entry::Ready(d) => d,
            Entry::Found(f) => f.render(),
        }
    }
}

/// The diagnostics shown, from the passes' `diagnostics` and the lints' `findings`, which
/// ran after the first `lints_at` of them; and how many errors and warnings were left out.
/// The sort is stable, so diagnostics at one place keep the order of the passes.
pub(crate) fn shown(
    mut diagnostics: Vec<Diagnostic>,
    lints_at: usize,
    findings: &[Finding<'_>],
) -> (Vec<Diagnostic>, (usize, usize)) {
    let after_lints = diagnostics.split_off(lints_at.min(diagnostics.len()));
    let mut entries: Vec<Entry> = diagnostics
        .into_iter()
        .map(Entry::Ready)
        .chain(findings.iter().map(Entry::Found))
        .chain(after_lints.into_iter().map(Entry::Ready))
        .collect();
    entries.sort_by_key(Entry::key);

    let mut hidden = (0, 0);
    let mut per_file: HashMap<Option<usize>, usize> = HashMap::new();
    let mut dropped: BTreeMap<Option<usize>, (usize, bool)> = BTreeMap::new();
    let mut out = Vec::new();
    for entry in entries {
        let file = entry.file();
        let n = per_file.entry(file).or_insert(0);
        *n += 1;
        if *n <= MAX_DIAGNOSTICS_PER_FILE {
            out.push(entry.into_diagnostic());
            continue;
        }
        let error = entry.is_error();
        let e = dropped.entry(file).or_insert((0, false));
        e.0 += 1;
        e.1 |= error;
        if error {
            hidden.0 += 1;
        } else {
            hidden.1 += 1;
        }
    }
    for (file, (count, any_error)) in dropped {
        let mut d = if any_error {
            Diagnostic::error(
                codes::TOO_MANY_DIAGNOSTICS,
                format!("{count} more diagnostics in this file are not shown"),
            )
        } else {
            Diagnostic::warning(
                codes::TOO_MANY_DIAGNOSTICS,
                format!("{count} more warnings in this file are not shown"),
            )
        };
        if let Some(f) = file {
            d = d.at(f, trp_grammar::ast::Span::new(0, 0), "in this file");
        }
        out.push(d.note(format!(
            "only the first {MAX_DIAGNOSTICS_PER_FILE} diagnostics of a file are shown; fix those first"
        )));
    }
    (out, hidden)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use trp_grammar::ast::Span;

    /// What the check did before findings were deferred: render every finding, put them after
    /// the first `lints_at` diagnostics, sort stably by place, cap each file.
    fn render_everything(
        diagnostics: Vec<Diagnostic>,
        lints_at: usize,
        findings: &[Finding<'_>],
    ) -> (Vec<Diagnostic>, (usize, usize)) {
        let mut all = diagnostics;
        let rest = all.split_off(lints_at.min(all.len()));
        all.extend(findings.iter().map(Finding::render));
        all.extend(rest);
        shown(all, usize::MAX, &[])
    }

    fn diagnostic(file: usize, start: usize, error: bool) -> Diagnostic {
        let d = if error {
            Diagnostic::error("E0102", format!("error at {start}"))
        } else {
            Diagnostic::warning("W0003", format!("warning at {start}"))
        };
        d.at(file, Span::new(start, start + 1), "here")
    }

    fn finding(file: usize, start: usize, by: usize) -> Finding<'static> {
        Finding::Shadowed {
            file,
            rule: Span::new(start, start + 4),
            by: Span::new(by, by + 4),
            by_unconditional: by.is_multiple_of(2),
        }
    }

    #[test]
    fn a_file_of_shadowed_rules_shows_the_first_hundred_and_counts_the_rest() {
        let findings: Vec<Finding> = (0..20_000).map(|i| finding(0, 10 + 10 * i, 0)).collect();
        let (out, hidden) = shown(Vec::new(), 0, &findings);
        assert_eq!(out.len(), MAX_DIAGNOSTICS_PER_FILE + 1);
        assert_eq!(hidden, (0, 20_000 - MAX_DIAGNOSTICS_PER_FILE));
        for (i, d) in out[..MAX_DIAGNOSTICS_PER_FILE].iter().enumerate() {
            assert_eq!(d.code, codes::SHADOWED_RULE);
            assert_eq!(
                d.primary.as_ref().map(|l| l.span.start),
                Some(10 + 10 * i as u32)
            );
        }
        let last = &out[MAX_DIAGNOSTICS_PER_FILE];
        assert_eq!(last.code, codes::TOO_MANY_DIAGNOSTICS);
        assert_eq!(
            last.message,
            "19900 more warnings in this file are not shown"
        );
    }

    proptest! {
        /// Deferring changes nothing a user sees: the same diagnostics, in the same order,
        /// with the same counts left out, as rendering every finding first.
        #[test]
        fn deferred_rendering_shows_what_rendering_everything_showed(
            passes in proptest::collection::vec((0..3usize, 0..400usize, any::<bool>()), 0..150),
            lints in proptest::collection::vec((0..3usize, 0..400usize, 0..400usize), 0..300),
            lints_at in 0..160usize,
        ) {
            let diagnostics: Vec<Diagnostic> =
                passes.iter().map(|&(f, s, e)| diagnostic(f, s, e)).collect();
            let findings: Vec<Finding> = lints.iter().map(|&(f, s, b)| finding(f, s, b)).collect();
            let expected = render_everything(diagnostics.clone(), lints_at, &findings);
            prop_assert_eq!(shown(diagnostics, lints_at, &findings), expected);
        }
    }
}
