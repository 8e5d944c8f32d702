//! Concept learning: front_zone learned from labelled snapshots gives the paper's
//! `obstacle :- closest_obst(S, _, D, _), D <= 0.49 m.` then the default value; bad labels and
//! unlearnable biases are errors that say what is wrong.

use std::sync::Arc;
use trp_learn::concept::{self, LabelledRecord};
use trp_learn::ilp::{self, LearnError};
use trp_learn::trace::{JsonlReader, TraceError};

#[path = "common/paper.rs"]
#[allow(dead_code)]
mod paper;

const SOURCE: &str = "\
use nav::{State, Landmark, Meters, Radians, closest_obst, rear};

enum Zone { obstacle, obstacle_free }

/// What is in front of the robot.
concept front_zone(S: State) -> Zone {
    obstacle_free.
}

learn front_zone {
    head front_zone(+State) -> #Zone;
    body closest_obst(+State, -Landmark, -Meters, -Radians);
    body rear(+State);
    compare Meters, Radians;
    set noise = 0.05, minpos = 5;
}
";

fn problem(source: &str) -> ilp::Problem {
    let compiled = trp_compiler::compile_source("zone.trp", source);
    assert!(
        !compiled.has_errors(),
        "{}",
        compiled.render(false, trp_compiler::MessageFormat::Human)
    );
    let program = Arc::new(compiled.program.clone().expect("compiles"));
    let bias = ilp::bias::root_biases(&compiled)[0];
    ilp::bias::problem(&compiled, bias, program).expect("bias")
}

/// Snapshots labelled from ground truth: an obstacle within 0.49 m, 3% of labels flipped.
fn snapshots(n: usize, seed: u64) -> Vec<LabelledRecord> {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed + 100);
    paper::states(n, seed)
        .into_iter()
        .map(|(state, _)| {
            let near = trp_runtime::nav::closest_obst(&state).is_some_and(|(_, d, _)| d <= 0.49);
            let flip = rng.gen_bool(0.03);
            let label = if near != flip {
                "obstacle"
            } else {
                "obstacle_free"
            };
            LabelledRecord {
                t: None,
                state,
                action: None,
                label: label.into(),
            }
        })
        .collect()
}

#[test]
fn front_zone_is_learned_from_labelled_snapshots() {
    let mut p = problem(SOURCE);
    for r in snapshots(2_000, 7) {
        concept::add(&mut p, r).expect("a Zone value");
    }
    let learned = ilp::learn(&p).expect("learns");
    let parsed = trp_grammar::parse(SOURCE);
    let mut module = parsed.module;
    assert!(ilp::emit::replace_rules(
        &mut module,
        &learned,
        &p.program,
        vec![]
    ));
    let text = trp_grammar::print(&module);
    // The concept's rules name the rarer value (obstacle, 840 of 2,000) at the labels' cut;
    // the commonest is the default. (The rule also bounds the bearing at 1.562 rad, a cut
    // that sheds a few flipped labels at the edge of the half circle.)
    assert!(
        text.contains("obstacle :- closest_obst(S, _, D, A), A <= 1.562 rad, D <= 0.49 m."),
        "{text}"
    );
    assert!(text.contains("    obstacle_free.\n}"), "{text}");
    assert_eq!(learned.rules.len(), 2, "{text}");
}

#[test]
fn a_label_that_is_no_value_is_an_error_naming_the_values() {
    let mut p = problem(SOURCE);
    let mut r = snapshots(1, 1).remove(0);
    r.label = "wall".into();
    let err = concept::add(&mut p, r).unwrap_err();
    assert_eq!(
        err,
        "label `wall` is not a value of `front_zone` (`obstacle`, `obstacle_free`)"
    );
}

#[test]
fn a_bad_snapshot_names_its_line_and_field() {
    let text = "{\"state\":{\"robot\":{\"x\":0,\"y\":0,\"theta\":0},\"rear\":false,\"goal\":null,\"landmarks\":[]},\"label\":\"obstacle\"}\n{\"state\":{\"robot\":{\"x\":0,\"y\":0},\"rear\":false,\"goal\":null,\"landmarks\":[]},\"label\":\"obstacle\"}\n";
    let reader: JsonlReader<_, LabelledRecord> = JsonlReader::new(text.as_bytes(), "snaps.jsonl");
    let items: Vec<_> = reader.collect();
    assert!(items[0].is_ok());
    let err = items[1].as_ref().unwrap_err();
    assert!(
        matches!(err, TraceError::BadRecord { line: 2, .. }),
        "{err}"
    );
    assert!(
        err.to_string()
            .starts_with("snaps.jsonl:2: field 'state.robot'"),
        "{err}"
    );
}

#[test]
fn a_mode_that_never_holds_is_an_error() {
    let mut p = problem(SOURCE);
    for mut r in snapshots(50, 3) {
        r.state.rear = false;
        concept::add(&mut p, r).expect("a Zone value");
    }
    match ilp::learn(&p) {
        Err(LearnError::ModeNeverHolds { name, origin }) => {
            assert_eq!(name, "rear");
            assert_eq!(origin, "zone.trp:13");
        }
        other => panic!("expected ModeNeverHolds, got {other:?}"),
    }
}

#[test]
fn no_positives_is_an_error() {
    let mut p = problem(SOURCE);
    p.settings.minpos = 1000;
    for r in snapshots(50, 3) {
        concept::add(&mut p, r).expect("a Zone value");
    }
    assert!(matches!(
        ilp::learn(&p),
        Err(LearnError::NoPositives { .. })
    ));
}

/// Over every landmark (a generator), a concept's rules name its rarer value and the
/// commonest is the default: no existential rule "some landmark is far: free" for the value
/// nearly every state takes.
#[test]
fn over_every_landmark_a_concept_names_its_rarer_value() {
    const BIAS: &str = "\
use nav::{State, Landmark, Meters, landmark, dist};

enum Zone { obstacle, obstacle_free }

concept front_zone(S: State) -> Zone {
    obstacle_free.
}

learn front_zone {
    head front_zone(+State) -> #Zone;
    body landmark(+State, -Landmark);
    body dist(+Landmark) -> -Meters;
    compare Meters;
    set noise = 0.05, minpos = 5;
}
";
    let mut p = problem(BIAS);
    let snaps = snapshots(2_000, 11);
    let obstacles = snaps.iter().filter(|r| r.label == "obstacle").count();
    for r in snaps {
        concept::add(&mut p, r).expect("a Zone value");
    }
    let learned = ilp::learn(&p).expect("learns");
    let common = u32::from(obstacles * 2 < 2_000);
    let (default, rules) = learned.rules.split_last().expect("a default");
    assert_eq!(default.class, common, "the default is the commonest value");
    assert!(!rules.is_empty());
    assert!(
        rules.iter().all(|r| r.class != common),
        "every rule names the rarer value"
    );
    // Deterministic: the same problem learns the same list.
    assert_eq!(ilp::learn(&p).expect("learns").rules, learned.rules);
}
