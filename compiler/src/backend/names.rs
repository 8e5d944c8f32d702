//! Escaping for generated Rust: every identifier, literal and comment that carries text from
//! `.trp` source (or a file name) goes through here, so no source text can inject Rust.
//!
//! Identifiers are *made*, never copied: a fixed prefix, the definition's index (which alone
//! makes them unique) and the source name reduced to `[a-z0-9_]` (or CamelCase for types),
//! so a name like `fn`, `self`, `r#x` or `crate` can never become a keyword or a raw
//! identifier. Text goes into string literals whose every character outside printable ASCII,
//! and every `"` and `\`, is a `\u{..}` or `\` escape.

/// A snake-case identifier: `prefix{index}_{name}` with `name` reduced to lower-case ASCII
/// letters, digits and single underscores (`trp0_goto`, `concept1_front_zone`).
pub fn snake(prefix: &str, index: usize, name: &str) -> String {
    let mut out = format!("{prefix}{index}");
    let mut tail = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            tail.push(c.to_ascii_lowercase());
        } else if !tail.ends_with('_') {
            tail.push('_');
        }
    }
    let tail = tail.trim_matches('_');
    if !tail.is_empty() {
        out.push('_');
        out.push_str(tail);
    }
    out
}

/// A CamelCase identifier: `{prefix}{index}{Name}` from the ASCII letters and digits of
/// `name`, words capitalised (`E0Zone`, `V1ObstacleFree`).
pub fn camel(prefix: &str, index: usize, name: &str) -> String {
    let mut out = format!("{prefix}{index}");
    let mut upper = true;
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            if upper {
                out.push(c.to_ascii_uppercase());
            } else {
                out.push(c);
            }
            upper = c.is_ascii_digit();
        } else {
            upper = true;
        }
    }
    out
}

/// A Rust string literal (with its quotes) of `text`: printable ASCII is kept, `"` and `\`
/// are escaped, everything else (newlines, bidirectional controls, any non-ASCII character)
/// becomes `\u{..}`.
pub fn str_lit(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            ' '..='~' => out.push(c),
            _ => out.push_str(&format!("\\u{{{:x}}}", c as u32)),
        }
    }
    out.push('"');
    out
}

/// Text safe inside a `//` line comment: printable ASCII kept, everything else (a newline
/// would end the comment) escaped as in [`str_lit`], without quotes.
pub fn comment_text(text: &str) -> String {
    let lit = str_lit(text);
    lit.get(1..lit.len().saturating_sub(1))
        .unwrap_or_default()
        .to_string()
}

/// An `f64` literal that reads back as exactly `v` (`0.49_f64`, `-1.51_f64`, `f64::NAN`).
pub fn f64_lit(v: f64) -> String {
    if v.is_nan() {
        "f64::NAN".into()
    } else if v == f64::INFINITY {
        "f64::INFINITY".into()
    } else if v == f64::NEG_INFINITY {
        "f64::NEG_INFINITY".into()
    } else {
        // `{:?}` is the shortest text that parses back to the same bits; it always has a `.`
        // or an exponent, so the suffix makes it a float literal.
        format!("{v:?}_f64")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identifiers_never_carry_keywords_or_punctuation() {
        assert_eq!(snake("trp", 0, "goto"), "trp0_goto");
        assert_eq!(snake("pred", 3, "fn"), "pred3_fn");
        assert_eq!(snake("pred", 3, "r#self*/"), "pred3_r_self");
        assert_eq!(snake("c", 1, "___"), "c1");
        assert_eq!(camel("E", 0, "zone_kind"), "E0ZoneKind");
        assert_eq!(camel("V", 2, "self"), "V2Self");
        assert_eq!(camel("V", 2, "a1b"), "V2A1B");
    }

    #[test]
    fn literals_escape_everything_but_printable_ascii() {
        assert_eq!(str_lit(r#"a"b\c"#), r#""a\"b\\c""#);
        assert_eq!(str_lit("x\n*/\u{202e}"), r#""x\u{a}*/\u{202e}""#);
        assert_eq!(comment_text("a\nb"), r"a\u{a}b");
        assert_eq!(f64_lit(-1.51), "-1.51_f64");
        assert_eq!(f64_lit(1e-7), "1e-7_f64");
        assert_eq!(f64_lit(3.0), "3.0_f64");
        assert_eq!(f64_lit(f64::NAN), "f64::NAN");
        for v in [0.1, -0.0, 1e300, 5e-324, 0.49, std::f64::consts::PI] {
            let text = f64_lit(v);
            let back: f64 = text.trim_end_matches("_f64").parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{text}");
        }
    }
}
