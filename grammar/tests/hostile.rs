//! Hostile input: nothing a file can contain may crash, overflow the stack or hang the parser.
//! Tests run on the test harness's threads (2 MiB stacks), so unbounded recursion anywhere
//! (parser actions, printer, `Drop`) would show up here.

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trp_grammar::{decode_source, parse, print, MAX_DEPTH, MAX_ERRORS};

fn codes(src: &str) -> Vec<&'static str> {
    parse(src).errors.iter().map(|e| e.code).collect()
}

fn in_trp(condition: &str) -> String {
    format!("trp t(S: State) -> Action {{\n    go_fwd :- {condition}.\n    stop.\n}}\n")
}

#[test]
fn hundred_thousand_nots_give_one_depth_error() {
    let src = in_trp(&format!("{}p(S)", "not ".repeat(100_000)));
    let parsed = parse(&src);
    let codes: Vec<_> = parsed.errors.iter().map(|e| e.code).collect();
    assert_eq!(codes, ["E0006"]);
    // The rest of the file still parses, and printing the (bounded) tree is safe.
    assert_eq!(parsed.module.items.len(), 1);
    assert!(print(&parsed.module).contains("stop."));
}

#[test]
fn hundred_thousand_nested_not_parens() {
    let n = 100_000;
    let src = in_trp(&format!("{}p(S){}", "not (".repeat(n), ")".repeat(n)));
    assert_eq!(codes(&src), ["E0006"]);
}

#[test]
fn hundred_thousand_nested_calls_and_bare_parens() {
    let n = 100_000;
    let calls = in_trp(&format!("{}X{} = a", "f(".repeat(n), ")".repeat(n)));
    assert_eq!(codes(&calls), ["E0006"]);
    // A `(` cannot start an item (E0001), and the nesting is reported once (E0006).
    let parens = format!("{}{}", "(".repeat(n), ")".repeat(n));
    assert_eq!(codes(&parens), ["E0001", "E0006"]);
    let unclosed = "{".repeat(n);
    assert_eq!(codes(&unclosed), ["E0001", "E0006"]);
}

#[test]
fn nesting_just_under_the_limit_is_fine() {
    // The block's `{` is one level; the `not`s fill the rest.
    let src = in_trp(&format!("{}p(S)", "not ".repeat(MAX_DEPTH - 1)));
    assert_eq!(codes(&src), Vec::<&str>::new());
    let src = in_trp(&format!("{}p(S)", "not ".repeat(MAX_DEPTH)));
    assert_eq!(codes(&src), ["E0006"]);
}

#[test]
fn megabyte_lines() {
    let comment = format!("// {}\nenum Zone {{ a }}\n", "x".repeat(1 << 20));
    let parsed = parse(&comment);
    assert!(parsed.errors.is_empty());
    assert_eq!(parsed.module.items[0].comments[0].text.len(), 1 << 20);

    let lits = vec!["p(S)"; 150_000].join(", ");
    let parsed = parse(&in_trp(&lits));
    assert!(parsed.errors.is_empty());
    let printed = print(&parsed.module);
    assert_eq!(printed.lines().count(), 150_000 + 4);

    let name = format!("a{}", "b".repeat(1 << 20));
    let parsed = parse(&format!("enum Zone {{ {name} }}"));
    assert!(parsed.errors.is_empty());
}

#[test]
fn nul_bytes_and_bidi_characters() {
    assert_eq!(codes("enum Zone { a\0, b }"), ["E0003"]);
    assert_eq!(codes(&"\0".repeat(100_000)), ["E0003"]);
    assert_eq!(codes("// fine \u{202E} evil\nenum Zone { a }"), ["E0004"]);
    assert_eq!(codes("enum Zone { a, \u{2067}b }"), ["E0004"]);
    // Every override and isolate is caught.
    for c in ('\u{202A}'..='\u{202E}').chain('\u{2066}'..='\u{2069}') {
        assert_eq!(
            codes(&format!("/// {c}\nenum Z {{ a }}")),
            ["E0004"],
            "{c:?}"
        );
    }
}

#[test]
fn invalid_utf8_reports_the_first_bad_byte() {
    let err = decode_source(b"enum Zone { a }\n\xff\xfe").unwrap_err();
    assert_eq!((err.code, err.span.start, err.span.end), ("E0007", 16, 17));
    let truncated = decode_source(b"enum Z { \xe2\x82").unwrap_err();
    assert_eq!((truncated.span.start, truncated.span.end), (9, 11));
    assert_eq!(decode_source(b"enum Z { a }").ok(), Some("enum Z { a }"));
}

#[test]
fn overflowing_numbers() {
    assert_eq!(codes(&in_trp("X > 1e400 m")), ["E0005"]);
    assert_eq!(
        codes(&in_trp(&format!("X > {} m", "9".repeat(400)))),
        ["E0005"]
    );
    assert_eq!(
        codes(&in_trp(&format!("X > 0.{}1 m", "0".repeat(400)))),
        Vec::<&str>::new()
    );
}

/// A seeded soup of every token kind, `len` bytes long.
fn token_soup(seed: u64, len: usize) -> String {
    const TOKENS: &[&str] = &[
        "use", "enum", "pred", "extern", "concept", "trp", "goal", "learn", "head", "body",
        "compare", "set", "not", "go_fwd", "S", "_", "_X", "0.49", "-1.51", "m", "rad", "(", ")",
        "{", "}", ",", ";", ".", ":", "::", ":-", "->", "+", "-", "#", "*", "<", "<=", ">", ">=",
        "=", "!=", "// c\n", "/// d\n", "//! m\n", "\n", "§", "\0",
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = String::with_capacity(len + 16);
    while out.len() < len {
        out.push_str(TOKENS[rng.gen_range(0..TOKENS.len())]);
        out.push(' ');
    }
    out
}

#[test]
fn ten_megabytes_of_random_tokens() {
    let src = token_soup(7, 10 << 20);
    let parsed = parse(&src);
    assert!(!parsed.errors.is_empty());
    assert!(parsed.errors.len() <= MAX_ERRORS + 1);
}

#[test]
fn errors_are_capped() {
    let src = "enum ;\n".repeat(10_000);
    let parsed = parse(&src);
    assert_eq!(parsed.errors.len(), MAX_ERRORS + 1);
    assert_eq!(parsed.errors.last().map(|e| e.code), Some("E0010"));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: RngSeed::Fixed(0x7270), ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..2000)) {
        if let Ok(src) = decode_source(&bytes) {
            let parsed = parse(src);
            for e in &parsed.errors {
                prop_assert!(e.span.end as usize <= src.len());
                prop_assert!(e.span.start <= e.span.end);
            }
        }
    }

    #[test]
    fn arbitrary_text_never_panics(src in "\\PC{0,400}") {
        let parsed = parse(&src);
        if parsed.errors.is_empty() {
            // Whatever parsed cleanly formats to a fixed point.
            let printed = print(&parsed.module);
            prop_assert_eq!(print(&parse(&printed).module), printed);
        }
    }

    #[test]
    fn token_soups_never_panic(seed in any::<u64>(), len in 0usize..4000) {
        let src = token_soup(seed, len);
        let parsed = parse(&src);
        for e in &parsed.errors {
            prop_assert!(e.span.end as usize <= src.len());
            prop_assert!(src.is_char_boundary(e.span.start as usize));
            prop_assert!(src.is_char_boundary(e.span.end as usize));
        }
    }
}
