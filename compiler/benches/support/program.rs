//! The generated 10,000-rule program that the compiler's check bench and the language
//! server's latency bench and edit profile all measure (`trp-lsp` includes this file by path,
//! so the two crates cannot drift apart).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;

/// 1,000 TRPs of 10 rules each (learned TRPs have a handful to a few dozen rules), thresholds
/// drawn from a seeded generator; on its last rule each TRP delegates to the previous one, in
/// hierarchies ten deep (a deeper chain would be E0133: nested past the interpreter's limit).
pub fn program(rules: usize) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut s = String::from(
        "use nav::{State, closest_obst, goal_dist, goal_angle, in_goal, landmark, dist, kind};\n\n\
         enum Zone { obstacle, obstacle_free }\n\n\
         concept front_zone(S: State) -> Zone {\n    obstacle :- closest_obst(S, _, D, _), D <= 0.49 m.\n    obstacle_free.\n}\n\n",
    );
    let per = 10;
    for t in 0..rules / per {
        let _ = writeln!(s, "trp t{t}(S: State) -> Action {{");
        let _ = writeln!(s, "    goal in_goal(S).");
        for r in 0..per - 2 {
            let d: f64 = rng.gen_range(0.1..3.0);
            let a: f64 = rng.gen_range(-3.0..3.0);
            let action = ["go_fwd", "turn_left", "turn_right", "go_backward"][r % 4];
            let _ = match r % 3 {
                0 => writeln!(s, "    {action} :- front_zone(S) = obstacle, closest_obst(S, _, D, A), D <= {d:.2} m, A > {a:.2} rad."),
                1 => writeln!(s, "    {action} :- goal_dist(S) > {d:.2} m, goal_angle(S) < {a:.2} rad."),
                _ => writeln!(s, "    {action} :- landmark(S, L), kind(L) = corner, dist(L) < {d:.2} m."),
            };
        }
        if t % 10 == 0 {
            let _ = writeln!(s, "    stop.");
        } else {
            let _ = writeln!(s, "    t{}.", t - 1);
        }
        let _ = writeln!(s, "}}\n");
    }
    s
}
