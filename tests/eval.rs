//! End-to-end tests of `trp eval`: controllers that cannot do a task fail it on every world
//! (spinning, driving straight ahead, stopping at once), the teachers succeed on every world
//! of their task, runs replay byte for byte whatever the threads, the JSON validates against
//! the schema the book documents, four merged shards equal one whole run, bad command
//! lines and inputs exit 2 and 1 with messages that say why, the operator puts the robot down
//! only where it could have driven (office run 0, where it once went through a wall), and
//! `trp sim` and `trp record` start only where `trp eval` could.
//!
//! CI time matters: few runs, short episodes; the 100-run tables come from a release run (the
//! command is in book/src/reference/eval.md).

use crate::support::{real_data, root, trp};
use std::path::Path;
use std::process::Command;

const TASKS: [&str; 5] = ["wander", "orient", "leave_trap", "follow", "goto"];

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The worlds of every split made for `task`, as files (the real-data ones only when the data
/// is there).
fn task_worlds(task: &str) -> Vec<String> {
    let text = std::fs::read_to_string(root().join("examples/worlds/manifest.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let have_real = v["worlds"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w["real_data"] == true)
        && real_data().is_some();
    v["worlds"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|w| {
            w["skills"].as_array().unwrap().iter().any(|s| s == task)
                && (w["real_data"] != true || have_real)
        })
        .map(|w| format!("examples/worlds/{}", w["file"].as_str().unwrap()))
        .collect()
}

/// Run `trp eval` and return its JSON report.
fn eval(extra: &[&str], task: &str, worlds: &[String], runs: usize) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("out.json");
    let runs = runs.to_string();
    let mut args = vec![
        "eval",
        "--task",
        task,
        "--runs",
        &runs,
        "--json",
        json.to_str().unwrap(),
        "--worlds",
    ];
    args.extend(worlds.iter().map(String::as_str));
    args.extend_from_slice(extra);
    let o = trp(&args);
    assert!(o.status.success(), "trp {args:?}: {}", stderr(&o));
    serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap()
}

fn program(dir: &Path, name: &str, rules: &str) -> String {
    let p = dir.join(format!("{name}.trp"));
    std::fs::write(
        &p,
        format!("use nav::{{State}};\n\ntrp {name}(S: State) -> Action {{\n    {rules}\n}}\n"),
    )
    .unwrap();
    p.to_str().unwrap().to_owned()
}

/// Every world row of the report has no success.
fn fails_everywhere(report: &serde_json::Value, what: &str) {
    let task = &report["tasks"][0];
    for w in task["worlds"].as_array().unwrap() {
        assert!(w["runs"].as_u64().unwrap() > 0, "{what}: {w}");
        assert_eq!(w["success"], 0, "{what} succeeded: {w}");
    }
}

#[test]
fn spinning_on_the_spot_fails_wander_on_every_world() {
    let dir = tempfile::tempdir().unwrap();
    let p = program(dir.path(), "spin", "turn_left.");
    let worlds = task_worlds("wander");
    let r = eval(
        &["--program", &p, "--trp", "spin", "--ticks", "200"],
        "wander",
        &worlds,
        2 * worlds.len(),
    );
    fails_everywhere(&r, "turn_left at wander");
    for run in r["runs"].as_array().unwrap() {
        assert!(
            ["idle", "stuck"].contains(&run["outcome"].as_str().unwrap()),
            "{run}"
        );
    }
}

#[test]
fn driving_straight_on_and_stopping_at_once_fail_every_task_on_every_world() {
    let dir = tempfile::tempdir().unwrap();
    let fwd = program(dir.path(), "ahead", "go_fwd.");
    let stop = program(dir.path(), "halt", "stop.");
    for task in TASKS {
        let worlds = task_worlds(task);
        for (p, name) in [(&fwd, "ahead"), (&stop, "halt")] {
            let r = eval(
                &["--program", p, "--trp", name, "--seed", "3"],
                task,
                &worlds,
                worlds.len(),
            );
            fails_everywhere(&r, &format!("{name} at {task}"));
        }
    }
}

#[test]
fn teachers_succeed_on_every_world_of_their_task() {
    // The full >= 99% figure per world comes from a release run of 100+ runs per world
    // (BENCHMARKS.md); here a few runs per world, every one of which must succeed.
    for task in TASKS {
        let worlds = task_worlds(task);
        let r = eval(
            &["--demo", task, "--seed", "11"],
            task,
            &worlds,
            2 * worlds.len(),
        );
        for w in r["tasks"][0]["worlds"].as_array().unwrap() {
            assert_eq!(w["success"], w["runs"], "demo {task}: {w}");
        }
    }
}

fn run_json(args: &[&str], threads: &str) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("out.json");
    let mut all: Vec<&str> = args.to_vec();
    all.extend_from_slice(&["--json", json.to_str().unwrap()]);
    let o = Command::new(env!("CARGO_BIN_EXE_trp"))
        .args(&all)
        .env("RAYON_NUM_THREADS", threads)
        .current_dir(root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::read(json).unwrap()
}

const GOTO_RUN: [&str; 13] = [
    "eval",
    "--task",
    "goto",
    "--demo",
    "goto",
    "--worlds",
    "examples/worlds/office.yaml",
    "examples/worlds/people_hall.yaml",
    "--runs",
    "6",
    "--seed",
    "5",
    "--ticks=800",
];

#[test]
fn runs_replay_byte_for_byte_whatever_the_threads_and_validate_against_the_schema() {
    let one = run_json(&GOTO_RUN, "1");
    let two = run_json(&GOTO_RUN, "2");
    assert_eq!(one, two, "the report depends on the thread count");
    assert_eq!(one, run_json(&GOTO_RUN, "2"));
    let schema_text =
        std::fs::read_to_string(root().join("book/src/reference/eval.schema.json")).unwrap();
    let schema: serde_json::Value = serde_json::from_str(&schema_text).unwrap();
    let validator = jsonschema::validator_for(&schema).expect("a valid JSON Schema");
    let report: serde_json::Value = serde_json::from_slice(&one).unwrap();
    let errors: Vec<String> = validator
        .iter_errors(&report)
        .map(|e| format!("{} at {}", e, e.instance_path))
        .collect();
    assert!(errors.is_empty(), "{errors:#?}");
    assert_eq!(report["runs"].as_array().unwrap().len(), 6);
    // The schema has teeth: a report without `ci95` or with a rate above 1 is refused.
    let mut bad = report.clone();
    bad["tasks"][0].as_object_mut().unwrap().remove("ci95");
    assert!(!validator.is_valid(&bad));
    let mut bad = report.clone();
    bad["tasks"][0]["rate"] = serde_json::json!(1.5);
    assert!(!validator.is_valid(&bad));
}

/// `--guide route`: guided runs replay byte for byte, say so in the report (which still
/// validates), keep the task's real goal, and a guided shard does not merge with an unguided
/// one.
#[test]
fn guided_runs_replay_are_judged_on_the_goal_and_do_not_merge_with_unguided_ones() {
    let mut guided: Vec<&str> = GOTO_RUN.to_vec();
    guided.push("--guide=route");
    let one = run_json(&guided, "1");
    assert_eq!(
        one,
        run_json(&guided, "2"),
        "a guided report depends on the threads"
    );
    let report: serde_json::Value = serde_json::from_slice(&one).unwrap();
    assert_eq!(report["experiment"]["guidance"], "route");
    let schema_text =
        std::fs::read_to_string(root().join("book/src/reference/eval.schema.json")).unwrap();
    let schema: serde_json::Value = serde_json::from_str(&schema_text).unwrap();
    assert!(jsonschema::validator_for(&schema)
        .unwrap()
        .is_valid(&report));
    // The same starts and goals as the unguided runs: only what the robot is told differs.
    let plain: serde_json::Value = serde_json::from_slice(&run_json(&GOTO_RUN, "2")).unwrap();
    assert!(plain["experiment"].get("guidance").is_none());
    for (g, p) in report["runs"]
        .as_array()
        .unwrap()
        .iter()
        .zip(plain["runs"].as_array().unwrap())
    {
        assert_eq!((&g["start"], &g["goal"]), (&p["start"], &p["goal"]));
    }
    // The teacher, told where it would steer itself, still reaches the goal.
    assert_eq!(report["tasks"][0]["success"], 6, "{}", report["tasks"][0]);
    // A guided and an unguided shard are not one experiment.
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.json"), dir.path().join("b.json"));
    let mut first: Vec<&str> = guided.clone();
    first.push("--shard=1/2");
    let mut second: Vec<&str> = GOTO_RUN.to_vec();
    second.push("--shard=2/2");
    std::fs::write(&a, run_json(&first, "1")).unwrap();
    std::fs::write(&b, run_json(&second, "1")).unwrap();
    let o = trp(&["eval", "merge", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("guidance must agree"), "{}", stderr(&o));
    // An unknown guidance is refused by name.
    let o = trp(&[
        "eval", "--task", "goto", "--demo", "goto", "--worlds", "test", "--runs", "1", "--guide",
        "gps",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("unknown guidance `gps`"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn four_merged_shards_equal_one_whole_run_byte_for_byte() {
    let whole = run_json(&GOTO_RUN, "2");
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    // Given out of order, as a scheduler finishes them.
    for k in [3, 1, 4, 2] {
        let shard = format!("--shard={k}/4");
        let mut args: Vec<&str> = GOTO_RUN.to_vec();
        args.push(&shard);
        let bytes = run_json(&args, "1");
        let f = dir.path().join(format!("shard-{k}.json"));
        std::fs::write(&f, bytes).unwrap();
        files.push(f.to_str().unwrap().to_owned());
    }
    let merged = dir.path().join("merged.json");
    let mut args = vec!["eval", "merge", "-o", merged.to_str().unwrap()];
    args.extend(files.iter().map(String::as_str));
    let o = trp(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(&merged).unwrap(), whole);
    // Three of four shards are not the whole experiment.
    let o = trp(&["eval", "merge", &files[0], &files[1], &files[2]]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("missing"), "{}", stderr(&o));
}

#[test]
fn sample_runs_are_drawn_and_bad_command_lines_and_inputs_say_why() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("svg");
    let o = trp(&[
        "eval",
        "--task",
        "wander",
        "--demo",
        "wander",
        "--worlds",
        "examples/worlds/office.yaml",
        "--runs",
        "2",
        "--ticks",
        "100",
        "--svg-dir",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("| wander | demo wander (cautious) | 2 |"),
        "{out}"
    );
    let drawn: Vec<_> = std::fs::read_dir(&svg).unwrap().collect();
    assert_eq!(drawn.len(), 2);
    // Usage errors exit 2.
    for bad in [
        vec![
            "eval", "--task", "wander", "--demo", "wander", "--runs", "2",
        ],
        vec![
            "eval", "--task", "fly", "--demo", "wander", "--worlds", "x", "--runs", "2",
        ],
        vec![
            "eval", "--task", "wander", "--demo", "wander", "--worlds", "x", "--runs", "0",
        ],
        vec![
            "eval", "--task", "wander", "--demo", "wander", "--worlds", "x", "--runs", "2",
            "--shard", "5/4",
        ],
    ] {
        let o = trp(&bad);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
    }
    // Errors in the inputs exit 1 and name the file.
    let o = trp(&[
        "eval",
        "--task",
        "leave_trap",
        "--demo",
        "leave_trap",
        "--worlds",
        "examples/worlds/office.yaml",
        "--runs",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("office.yaml") && stderr(&o).contains("trap"),
        "{}",
        stderr(&o)
    );
    let o = trp(&[
        "eval",
        "--task",
        "wander",
        "--demo",
        "wander",
        "--worlds",
        "nowhere.yaml",
        "--runs",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("nowhere.yaml"), "{}", stderr(&o));
    let not_json = dir.path().join("bad.json");
    std::fs::write(&not_json, "{\"tasks\": 3}").unwrap();
    let o = trp(&["eval", "merge", not_json.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("bad.json"), "{}", stderr(&o));
}

/// A building drawn as outlines on a larger sheet (most of the sheet is outside), with a
/// door-less hollow wall across it and a sealed 1 m closet: the floor plan on which, before
/// `trp sim` and `trp record` drew their starts as `trp eval` does, most random starts lay
/// outside the building.
const OUTLINE_PLAN: &str = r#"
name: outline_plan
bounds: {min: [0, 0], max: [20, 16]}
walls:
  - {from: [5, 4], to: [15, 4]}
  - {from: [15, 4], to: [15, 12]}
  - {from: [15, 12], to: [5, 12]}
  - {from: [5, 12], to: [5, 4]}
  - {from: [10, 4], to: [10, 9]}
  - {from: [10.3, 4], to: [10.3, 9]}
  - {from: [10, 9], to: [10.3, 9]}
  - {from: [6, 10], to: [7, 10]}
  - {from: [7, 10], to: [7, 11]}
  - {from: [7, 11], to: [6, 11]}
  - {from: [6, 11], to: [6, 10]}
"#;

/// Whether a summary's start lies in the plan's main free space: inside the outer wall with
/// room, not in the hollow wall, not in the closet.
fn inside_the_plan(start: &serde_json::Value) -> bool {
    let (x, y) = (start["x"].as_f64().unwrap(), start["y"].as_f64().unwrap());
    let inside = x > 5.25 && x < 14.75 && y > 4.25 && y < 11.75;
    let hollow = x > 9.75 && x < 10.55 && y < 9.25;
    let closet = x > 5.75 && x < 7.25 && y > 9.75 && y < 11.25;
    inside && !hollow && !closet
}

/// `trp sim` and `trp record` without `--start` start only where `trp eval` could: on a floor
/// plan drawn as outlines, never outside the building, in a hollow wall or a closet; and
/// `trp sim --seed S` starts (and aims) where `trp eval --seed S`'s first run does.
#[test]
fn sim_and_record_start_inside_the_building_as_eval_does() {
    let dir = tempfile::tempdir().unwrap();
    let world = dir.path().join("plan.yaml");
    std::fs::write(&world, OUTLINE_PLAN).unwrap();
    let world = world.to_str().unwrap();
    for task in ["wander", "goto"] {
        let out = dir.path().join(format!("rec-{task}"));
        let o = trp(&[
            "record",
            "--world",
            world,
            "--demo",
            task,
            "--episodes",
            "30",
            "--ticks",
            "1",
            "--seed",
            "5",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "record: {}", stderr(&o));
        let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&o.stdout)
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(lines.len(), 30);
        for l in &lines {
            assert!(inside_the_plan(&l["start"]), "record {task}: {l}");
        }
    }
    for seed in 0..6 {
        let seed = seed.to_string();
        let o = trp(&[
            "sim", "--world", world, "--demo", "goto", "--ticks", "1", "--seed", &seed,
        ]);
        assert!(
            o.status.code() == Some(0) || o.status.code() == Some(3),
            "sim: {}",
            stderr(&o)
        );
        let sim: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert!(inside_the_plan(&sim["start"]), "sim seed {seed}: {sim}");
        let report = eval(
            &["--demo", "goto", "--ticks", "1", "--seed", &seed],
            "goto",
            &[world.to_owned()],
            1,
        );
        let run = &report["runs"][0];
        assert_eq!(run["start"], sim["start"], "seed {seed}");
        assert_eq!(run["goal"], sim["goal"], "seed {seed}");
    }
}

/// The operator moves drawn in a run's picture, (from, to): an orange ring where it lifted the
/// robot, then a dashed line, then an orange dot where it put it down.
fn operator_moves(svg: &str) -> Vec<((f64, f64), (f64, f64))> {
    let attr = |s: &str, name: &str| -> f64 {
        let at = s.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
        s[at..at + s[at..].find('"').unwrap()].parse().unwrap()
    };
    svg.split("<circle")
        .skip(1)
        .filter(|c| c.contains("#fb8c00"))
        .collect::<Vec<_>>()
        .chunks(2)
        .map(|pair| {
            let (ring, dot) = (pair[0], pair[1]);
            assert!(ring.contains("fill=\"none\"") && !dot.contains("fill=\"none\""));
            (
                (attr(ring, "cx"), attr(ring, "cy")),
                (attr(dot, "cx"), attr(dot, "cy")),
            )
        })
        .collect()
}

/// The run the operator defect was found in (BENCHMARKS.md, goto after issue 10): office run 0
/// of the hand-written goto, seed 1, where the operator put the robot down 1 m away through a
/// wall, in the next room. Every move of that run goes where the robot could have driven: the planner's route from where it was lifted is within the operator's
/// range (2 m, and a cell's slack).
#[test]
fn the_operator_of_office_run_0_puts_the_robot_down_where_it_could_drive() {
    use trp_sim::eval::space::Arena;
    let dir = tempfile::tempdir().unwrap();
    let svgs = dir.path().join("svg");
    let o = trp(&[
        "eval",
        "--task",
        "goto",
        "--program",
        "examples/nav/goto.trp",
        "--trp",
        "goto",
        "--worlds",
        "examples/worlds/office.yaml",
        "--runs",
        "1",
        "--seed",
        "1",
        "--svg-dir",
        svgs.to_str().unwrap(),
        "--svg-samples",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let world = trp_sim::World::load(&root().join("examples/worlds/office.yaml")).unwrap();
    let arena = Arena::new(&world);
    let planner = &arena.planner;
    let (w, h) = planner.dims();
    let mut moves = 0;
    for entry in std::fs::read_dir(&svgs).unwrap() {
        let svg = std::fs::read_to_string(entry.unwrap().path()).unwrap();
        for ((fx, fy), (tx, ty)) in operator_moves(&svg) {
            let (from, to) = (
                trp_runtime::Point { x: fx, y: fy },
                trp_runtime::Point { x: tx, y: ty },
            );
            let field = planner.distance_field(to, trp_sim::robot::RADIUS + 0.01);
            let d = |p: trp_runtime::Point, q: trp_runtime::Point| (p.x - q.x).hypot(p.y - q.y);
            let route = (0..w * h)
                .filter(|&k| d(planner.cell_centre(k), from) <= 0.16)
                .map(|k| f64::from(field[k]) + d(planner.cell_centre(k), from))
                .fold(f64::INFINITY, f64::min);
            assert!(
                route <= 2.3,
                "the operator lifted the robot at ({fx}, {fy}) and put it down at ({tx}, {ty}): \
                 {route:.2} m to drive"
            );
            moves += 1;
        }
    }
    assert!(moves > 0, "no operator moves to check");
}
