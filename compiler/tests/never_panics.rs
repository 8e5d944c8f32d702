//! Property tests: nothing a user can write makes the checker panic.
//!
//! Arbitrary bytes go through the whole pipeline (loading, decoding, parsing, checking,
//! lowering, both renderings); so do "token soups" drawn from the language's own vocabulary,
//! which reach far deeper into the checker than random bytes do.

use proptest::prelude::*;
use std::path::PathBuf;
use trp_compiler::{compile_paths_with, compile_source, MemoryLoader, MessageFormat};

const TOKENS: &[&str] = &[
    "use",
    "nav",
    "::",
    "{",
    "}",
    "(",
    ")",
    ",",
    ";",
    ".",
    ":-",
    "->",
    ":",
    "*",
    "enum",
    "pred",
    "extern",
    "concept",
    "trp",
    "goal",
    "learn",
    "head",
    "body",
    "compare",
    "set",
    "not",
    "+",
    "-",
    "#",
    "<",
    "<=",
    ">",
    ">=",
    "=",
    "!=",
    "S",
    "L",
    "D",
    "A",
    "_",
    "_X",
    "State",
    "Landmark",
    "Meters",
    "Radians",
    "Real",
    "Bool",
    "Action",
    "Zone",
    "LandmarkKind",
    "closest_obst",
    "landmark",
    "dist",
    "angle",
    "kind",
    "goal_dist",
    "goal_angle",
    "in_goal",
    "rear",
    "wander",
    "orient",
    "front_zone",
    "obstacle",
    "obstacle_free",
    "go_fwd",
    "stop",
    "turn_left",
    "nil",
    "true",
    "corner",
    "0.5",
    "-1.51",
    "m",
    "rad",
    "deg",
    "1e3",
    "\n",
    "w",
    "z",
    "p",
];

fn soup() -> impl Strategy<Value = String> {
    prop::collection::vec(prop::sample::select(TOKENS), 0..120).prop_map(|t| t.join(" "))
}

/// A valid-looking prefix that makes the soup more likely to reach bodies.
const PRELUDE: &str = "use nav::{State, Landmark, closest_obst, landmark, dist, kind, in_goal};\nenum Zone { obstacle, obstacle_free }\n";

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..2000)) {
        let loader = MemoryLoader::new().with("x.trp", bytes);
        let c = compile_paths_with(&[PathBuf::from("x.trp")], &loader);
        let _ = c.render(false, MessageFormat::Human);
        let _ = c.render(true, MessageFormat::Json);
    }

    #[test]
    fn token_soup_never_panics(body in soup()) {
        let text = format!("{PRELUDE}{body}");
        let c = compile_source("soup.trp", &text);
        let _ = c.render(false, MessageFormat::Human);
        let _ = c.render(false, MessageFormat::Json);
    }

    #[test]
    fn rules_of_soup_inside_a_trp_never_panic(body in soup(), body2 in soup()) {
        let text = format!("{PRELUDE}trp w(S: State) -> Action {{\n go_fwd :- {body}.\n {body2}.\n stop.\n}}\n");
        let c = compile_source("rules.trp", &text);
        let _ = c.render(false, MessageFormat::Human);
        // Without errors there is a program, and with errors there is none.
        prop_assert_eq!(c.program.is_some(), !c.has_errors());
    }
}
