//! Memory of parsing a file of millions of mistakes is bounded by the error cap, not by the
//! number of mistakes (issue 14, row 1). A counting global allocator measures the peak of
//! live heap bytes during one `parse`.

#[global_allocator]
static GLOBAL: trp_alloc_count::Counting = trp_alloc_count::Counting;

use trp_alloc_count::peak_bytes as peak_during;

/// A class of hostile file: its name and the file with `n` mistakes.
type Class = (&'static str, fn(usize) -> String);

/// One test function: the allocator's counters are global, tests in parallel would mix.
#[test]
fn memory_is_bounded_by_the_error_cap() {
    // Each class of hostile file at N and 4N mistakes: lexical errors (separated bad
    // characters, bad characters between names) and parser errors (a rule-level error each).
    let classes: [Class; 3] = [
        ("bad characters", |n| "! ".repeat(n)),
        ("bad characters between names", |n| "a! ".repeat(n)),
        ("broken rules", |n| {
            format!("trp a(S: State) -> Action {{ {}}}", ") . ".repeat(n))
        }),
    ];
    for (name, make) in classes {
        let mut peaks = Vec::new();
        for n in [50_000, 200_000] {
            let text = make(n);
            let (parsed, peak) = peak_during(|| trp_grammar::parse(&text));
            assert_eq!(parsed.errors.len(), trp_grammar::MAX_ERRORS + 1, "{name}");
            let last = parsed.errors.last().map(|e| e.message.clone());
            assert!(
                last.as_deref()
                    .is_some_and(|m| m.contains("more syntax errors not shown")),
                "{name}: {last:?}"
            );
            peaks.push((n, text.len(), peak));
        }
        let (n0, len0, p0) = peaks[0];
        let (n1, len1, p1) = peaks[1];
        if name == "bad characters" {
            // Nothing but mistakes: no token is kept, so memory does not grow with the file.
            assert!(p1 < 1 << 20, "{name}: {p1} bytes at {n1}");
            assert!(
                p1 <= p0 + (64 << 10),
                "{name}: {p0} B at {n0}, {p1} B at {n1}"
            );
        } else {
            // The parser still holds the file's tokens (about 40 bytes each, twice while the
            // comments are split off), so memory grows with the text, linearly; the errors
            // past the cap (each once ~250 bytes with its expected-token list) are not kept.
            assert!(
                p1 < 64 * len1,
                "{name}: {p1} bytes for {len1} bytes of text"
            );
            assert!(
                p1 as f64 <= 4.5 * (p0 as f64) * (len1 as f64 / (4 * len0) as f64),
                "{name}: {p0} B at {n0}, {p1} B at {n1}: more than linear"
            );
        }
    }
}
