//! Snapshot tests, Gleam style: each snapshot shows the source above what came out of it, so
//! a reviewer sees both. Parse errors for a dozen typical typos (one typo, one error), and a
//! messy file formatted into canonical layout.

use trp_grammar::ast::{ItemKind, Module, PredBody};
use trp_grammar::{format, parse, SyntaxError};

/// `line:column` (1-based, columns in characters) of a byte offset.
fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let before = src.get(..offset).unwrap_or(src);
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// The errors as a reader sees them: code, message, position, the line with carets, help.
fn render(src: &str, errors: &[SyntaxError]) -> String {
    let mut out = String::new();
    for e in errors {
        let (line, col) = line_col(src, e.span.start as usize);
        let text = src.lines().nth(line - 1).unwrap_or("");
        let width = src
            .get(e.span.range())
            .map_or(1, |s| s.lines().next().unwrap_or("").chars().count().max(1));
        out.push_str(&format!("error[{}]: {}\n", e.code, e.message));
        out.push_str(&format!("  --> {line}:{col}\n"));
        out.push_str(&format!("   | {text}\n"));
        out.push_str(&format!(
            "   | {}{}\n",
            " ".repeat(col - 1),
            "^".repeat(width)
        ));
        for (span, note) in &e.labels {
            let (l, c) = line_col(src, span.start as usize);
            out.push_str(&format!("   = note at {l}:{c}: {note}\n"));
        }
        if let Some(help) = &e.help {
            out.push_str(&format!("   = help: {help}\n"));
        }
    }
    out
}

/// What survived recovery: each item with its number of rules (or entries, variants).
fn outline(module: &Module) -> String {
    let mut out = String::new();
    for item in &module.items {
        let line = match &item.kind {
            ItemKind::Use(u) => format!("use {}", u.path.len()),
            ItemKind::Enum(e) => format!("enum {} ({} variants)", e.name.name, e.variants.len()),
            ItemKind::Pred(p) => match &p.body {
                PredBody::Extern => format!("extern pred {}", p.name.name),
                PredBody::Clauses { clauses, .. } => {
                    format!("pred {} ({} clauses)", p.name.name, clauses.len())
                }
            },
            ItemKind::Concept(c) => format!("concept {} ({} rules)", c.name.name, c.rules.len()),
            ItemKind::Trp(t) => format!("trp {} ({} rules)", t.name.name, t.rules.len()),
            ItemKind::Learn(l) => format!("learn {} ({} entries)", l.target.name, l.entries.len()),
            ItemKind::Grammar(g) => format!("grammar {} ({} rules)", g.name.name, g.rules.len()),
        };
        out.push_str(&line);
        out.push('\n');
    }
    out
}

fn errors_snapshot(src: &str) -> String {
    let parsed = parse(src);
    format!(
        "----- SOURCE CODE\n{src}\n----- ERRORS\n{}----- ITEMS PARSED\n{}",
        render(src, &parsed.errors),
        outline(&parsed.module)
    )
}

macro_rules! typo {
    ($name:ident, $src:expr) => {
        #[test]
        fn $name() {
            insta::assert_snapshot!(errors_snapshot($src));
        }
    };
}

typo!(
    missing_dot_between_rules,
    "trp wander(S: State) -> Action {
    go_fwd :- front_zone(S) = obstacle_free
    turn_left :- front_zone(S) = obstacle.
    turn_right.
}
"
);

typo!(
    missing_dot_on_last_rule,
    "trp wander(S: State) -> Action {
    go_fwd :- front_zone(S) = obstacle_free.
    turn_right :- front_zone(S) = obstacle
}

learn wander {
    compare Meters, Radians
}
"
);

typo!(
    missing_closing_brace,
    "concept front_zone(S: State) -> Zone {
    obstacle :- closest_obst(S, _, D, _), D <= 0.49 m.
    obstacle_free.

trp wander(S: State) -> Action {
    go_fwd.
}
"
);

typo!(
    unbalanced_paren_in_call,
    "trp wander(S: State) -> Action {
    go_fwd :- closest_obst(S, _, D, _, D > 1 m.
    stop.
}
"
);

typo!(
    upper_case_predicate,
    "trp wander(S: State) -> Action {
    go_fwd :- Front_zone(S) = obstacle_free.
    stop.
}
"
);

typo!(
    lower_case_variable_in_param,
    "concept near(s: State) -> Bool {
    true.
}
"
);

typo!(
    keyword_as_name,
    "enum Part { head, body, tail }
"
);

typo!(
    unknown_unit,
    "trp wander(S: State) -> Action {
    go_fwd :- closest_obst(S, _, D, _), D > 50 cm.
}
"
);

typo!(
    double_equals,
    "trp wander(S: State) -> Action {
    go_fwd :- front_zone(S) == obstacle_free.
    stop.
}
"
);

typo!(
    unicode_less_or_equal,
    "concept front_zone(S: State) -> Zone {
    obstacle :- closest_obst(S, _, D, _), D ≤ 0.49 m.
    obstacle_free.
}
"
);

typo!(
    missing_semicolon_in_learn,
    "learn wander {
    head wander(+State) -> #Action
    body closest_obst(+State, -Landmark, -Meters, -Radians);
    compare Meters;
}
"
);

typo!(
    use_without_names,
    "use nav;
use nav::{State, closest_obst};
"
);

typo!(
    missing_arrow_in_trp,
    "trp wander(S: State) Action {
    go_fwd.
}

enum Zone { obstacle, obstacle_free }
"
);

typo!(
    trailing_comma_in_body,
    "pred near(+S: State, -L: Landmark) {
    near(S, L) :- landmark(S, L), .
}
"
);

typo!(
    unterminated_file,
    "trp wander(S: State) -> Action {
    go_fwd :- front_zone(S) = obstacle_free"
);

typo!(
    bidi_in_comment,
    "// all clear \u{202E} ;)
trp wander(S: State) -> Action {
    go_fwd.
}
"
);

#[test]
fn messy_file_formats_canonically() {
    let messy = "//!   A messy module.
use nav::{State};use nav::{closest_obst, Meters} ;
use nav :: *;
enum   Zone{obstacle,obstacle_free,}
// about the concept
/// Doc for front_zone.
concept front_zone( S : State )->Zone{
  obstacle:-closest_obst(S,_,D,_),D<=0.490 m.
      /// the default
  obstacle_free .
  // trailing in block
}
extern pred dist(L: Landmark)->Meters;
trp wander(S:State)->Action{goal at_goal(S).
go_fwd:-front_zone(S)=obstacle_free,not(blocked(S),D>1e-7m),not not free(S).
turn_left :- front_zone(S) = obstacle, closest_obst(S, _, _, A), A <= -1.51 rad, A >= -3.14 rad, dist(L) > 0 m.
orient(S). // explicit arguments
    stop .}
learn wander{head wander(+State)->#Action;
  // settings for Aleph
set noise=0.050,minpos=5.0;compare Meters,Radians;}
enum Long { alpha_variant_one, beta_variant_two, gamma_variant_three, delta_variant_four, epsilon_five }
// the end
";
    let formatted = match format(messy) {
        Ok(text) => text,
        Err(errors) => panic!("{}", render(messy, &errors)),
    };
    assert_eq!(format(&formatted).ok().as_deref(), Some(formatted.as_str()));
    insta::assert_snapshot!(format!(
        "----- SOURCE CODE\n{messy}\n----- FORMATTED\n{formatted}"
    ));
}

#[test]
fn format_refuses_files_with_errors() {
    let errors = format("enum Zone { a b }").unwrap_err();
    assert_eq!(errors.len(), 1);
    assert_eq!(errors[0].code, "E0001");
}
