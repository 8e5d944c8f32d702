//! Random checked programs for the backend's equivalence tests, from the literal table of the
//! language's lowering tests (compiler/tests/lowering_props.rs: mode-correct literals over
//! built-ins, a concept, two backtracking predicates and a TRP used as a value), drawn with a
//! seeded ChaCha8 stream so every build writes the same programs.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How many programs one build compiles (one crate for all of them).
pub const COUNT: usize = 48;
/// The stream's seed.
pub const SEED: u64 = 11;

/// Literals that are mode-correct on their own (each binds what it reads); `{d}` a distance,
/// `{a}` an angle in radians, `{g}` one in degrees.
const LITERALS: &[&str] = &[
    "closest_obst(S, _, D, A), D <= {d} m",
    "closest_obst(S, L, _, _), attr(L) > {d} m",
    "closest_obst(S, _, _, A), A > {a} rad",
    "closest_obst(S, _, _, A), A < {g} deg",
    "landmark(S, L), kind(L) = corner, dist(L) < {d} m",
    "landmark(S, L), angle(L) >= {a} rad",
    "front_zone(S) = obstacle",
    "front_zone(S) = obstacle_free",
    "not in_goal(S)",
    "in_goal_within(S, {d} m)",
    "goal_dist(S) > {d} m",
    "goal_angle(S) < {a} rad",
    "rear(S)",
    "not (closest_obst(S, _, D, _), D < {d} m)",
    "near(S, L), kind(L) != wall",
    "clearance(S) > {d} m",
    "helper(S) = go_fwd",
    "closest_obst(S, _, goal_dist(S), _)",
    "closest_obst(S, L, _, _), landmark(S, L)",
    "closest_obst(S, _, {d} m, _)",
    "landmark(S, L), near(S, L), attr(L) > {d} m",
    "not (landmark(S, L), kind(L) = wall, dist(L) < {d} m)",
    "landmark(S, L), landmark(S, M), dist(L) < dist(M), angle(M) > {a} rad",
];

const ACTIONS: &[&str] = &[
    "go_fwd",
    "go_backward",
    "turn_left",
    "turn_right",
    "stop",
    "helper",
];

pub const PRELUDE: &str = "use nav::{State, Landmark, Meters, closest_obst, landmark, dist, angle, attr, kind, goal_dist, goal_angle, in_goal, in_goal_within, rear};

enum Zone { obstacle, obstacle_free }

concept front_zone(S: State) -> Zone {
    obstacle :- closest_obst(S, _, D, _), D <= 0.49 m.
    obstacle_free.
}

pred near(+S: State, -L: Landmark) {
    near(S, L) :- landmark(S, L), dist(L) <= 1 m.
    near(S, L) :- closest_obst(S, L, _, _).
}

pred clearance(+S: State) -> Meters {
    clearance(S) = D :- closest_obst(S, _, D, _).
}

trp helper(S: State) -> Action {
    turn_left :- rear(S).
    go_fwd.
}
";

fn literal(rng: &mut ChaCha8Rng) -> String {
    let lit = LITERALS[rng.gen_range(0..LITERALS.len())];
    let d: f64 = rng.gen_range(0.1..3.0);
    let a: f64 = rng.gen_range(-3.0..3.0);
    let g: f64 = rng.gen_range(-170.0..170.0);
    lit.replace("{d}", &format!("{d:.2}"))
        .replace("{a}", &format!("{a:.2}"))
        .replace("{g}", &format!("{g:.1}"))
}

fn rule(rng: &mut ChaCha8Rng) -> String {
    let action = ACTIONS[rng.gen_range(0..ACTIONS.len())];
    let n = rng.gen_range(0..4);
    // Each literal binds its own variables: number them per literal.
    let body: Vec<String> = (0..n)
        .map(|i| {
            literal(rng)
                .replace('D', &format!("D{i}"))
                .replace('A', &format!("A{i}"))
                .replace('L', &format!("L{i}"))
                .replace('M', &format!("M{i}"))
        })
        .collect();
    if body.is_empty() {
        format!("    {action}.\n")
    } else {
        format!("    {action} :- {}.\n", body.join(", "))
    }
}

/// `count` programs, each the prelude and a TRP `top` of one to five random rules between a
/// goal and a final `stop`.
pub fn generate(count: usize, seed: u64) -> Vec<String> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let rules: String = (0..rng.gen_range(1..6)).map(|_| rule(&mut rng)).collect();
            format!("{PRELUDE}\ntrp top(S: State) -> Action {{\n    goal in_goal(S).\n{rules}    stop.\n}}\n")
        })
        .collect()
}
