//! End-to-end tests of `trp record`, `trp sim` and the example worlds: recordings replay byte
//! for byte, summaries are one JSON line, bad input is a clear error, and every example
//! world (and the real maps) loads and runs.

use crate::support::{real_data, root, trp};

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn two_recordings_with_the_same_seed_are_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for out in [&a, &b] {
        let o = trp(&[
            "record",
            "--world",
            "examples/worlds/people_hall.yaml",
            "--demo",
            "wander",
            "--episodes",
            "2",
            "--seed",
            "7",
            "--ticks",
            "150",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let lines: Vec<&str> = std::str::from_utf8(&o.stdout).unwrap().lines().collect();
        assert_eq!(lines.len(), 2, "one summary per episode");
        for line in lines {
            let v: serde_json::Value = serde_json::from_str(line).unwrap();
            assert_eq!(v["skill"], "wander");
            assert!(v["ticks"].as_u64().unwrap() <= 150);
        }
    }
    for name in ["episode-000.jsonl", "episode-001.jsonl"] {
        let x = std::fs::read(a.join(name)).unwrap();
        let y = std::fs::read(b.join(name)).unwrap();
        assert!(!x.is_empty());
        assert_eq!(x, y, "{name} differs between two runs with the same seed");
    }
    assert_ne!(
        std::fs::read(a.join("episode-000.jsonl")).unwrap(),
        std::fs::read(a.join("episode-001.jsonl")).unwrap()
    );
}

#[test]
fn recorded_traces_are_raw_records_with_the_demonstrators_actions() {
    let dir = tempfile::tempdir().unwrap();
    let o = trp(&[
        "record",
        "--world",
        "examples/worlds/rooms_doors.yaml",
        "--demo",
        "goto",
        "--episodes",
        "1",
        "--seed",
        "1",
        "-o",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(summary["outcome"], "goal");
    let text = std::fs::read_to_string(dir.path().join("episode-000.jsonl")).unwrap();
    let records: Vec<trp_runtime::trace::RawRecord> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(records.len() as u64, summary["ticks"].as_u64().unwrap() + 1);
    assert!(records
        .iter()
        .all(|r| r.action.is_some() && r.scan.ranges.len() == 361 && r.goal.is_some()));
    assert!(records
        .iter()
        .any(|r| r.action == Some(trp_runtime::Action::GoFwd)));
}

#[test]
fn sim_runs_a_trp_and_prints_a_one_line_summary_and_an_svg() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("run.svg");
    let o = trp(&[
        "sim",
        "--world",
        "examples/worlds/cluttered.yaml",
        "--program",
        "examples/nav/wander.trp",
        "--trp",
        "wander",
        "--seed",
        "3",
        "--ticks",
        "200",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert_eq!(out.lines().count(), 1, "{out}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    for key in ["outcome", "ticks", "collisions", "distance"] {
        assert!(v.get(key).is_some(), "summary lacks {key}: {out}");
    }
    assert!(
        ["completed", "collision", "no_rule"].contains(&v["outcome"].as_str().unwrap()),
        "{out}"
    );
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert!(
        picture.starts_with("<svg") && picture.contains("<polyline"),
        "not an SVG path picture"
    );
}

#[test]
fn sim_with_given_start_and_goal_reaches_it_with_the_goto_teacher() {
    let o = trp(&[
        "sim",
        "--world",
        "examples/worlds/corridor_l.yaml",
        "--demo",
        "goto",
        "--start",
        "2,2,0",
        "--goal",
        "12,10",
        "--seed",
        "0",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(v["outcome"], "goal", "{v}");
    assert_eq!(v["collisions"], 0);
    assert!(v["distance"].as_f64().unwrap() > 15.0);
}

#[test]
fn bad_worlds_and_arguments_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.yaml");
    std::fs::write(
        &bad,
        "walls:\n  - {from: [0, 0], to: [5, 0]}\n  - {from: [0, 0], too: [0, 5]}\n",
    )
    .unwrap();
    let o = trp(&["sim", "--world", bad.to_str().unwrap(), "--demo", "wander"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("bad.yaml") && e.contains("walls[1]") && e.contains("too"),
        "{e}"
    );

    let radius = dir.path().join("radius.yaml");
    std::fs::write(&radius, "walls: [{from: [0, 0], to: [5, 0]}, {from: [0, 0], to: [0, 5]}]\nmovers: [{radius: -1, path: [[1, 1]]}]\n").unwrap();
    let e = stderr(&trp(&[
        "sim",
        "--world",
        radius.to_str().unwrap(),
        "--demo",
        "wander",
    ]));
    assert!(e.contains("movers[0].radius"), "{e}");

    // A closed box too small for the robot: no free cell is an error, not a hang.
    let tiny = dir.path().join("tiny.yaml");
    std::fs::write(&tiny, "walls: [{from: [0, 0], to: [0.4, 0]}, {from: [0.4, 0], to: [0.4, 0.4]}, {from: [0.4, 0.4], to: [0, 0.4]}, {from: [0, 0.4], to: [0, 0]}]\n").unwrap();
    let o = trp(&["sim", "--world", tiny.to_str().unwrap(), "--demo", "goto"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("no free place"), "{}", stderr(&o));

    let o = trp(&[
        "sim",
        "--world",
        "examples/worlds/office.yaml",
        "--demo",
        "goto",
        "--start",
        "1,2",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("X,Y,THETA"), "{}", stderr(&o));

    let o = trp(&[
        "record",
        "--world",
        "examples/worlds/office.yaml",
        "--demo",
        "fly",
        "-o",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unknown skill `fly`"), "{}", stderr(&o));

    let o = trp(&[
        "sim",
        "--world",
        "examples/worlds/nowhere.yaml",
        "--demo",
        "wander",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("nowhere.yaml"), "{}", stderr(&o));
}

#[test]
fn every_example_world_in_the_manifest_loads_and_runs() {
    let text = std::fs::read_to_string(root().join("examples/worlds/manifest.json")).unwrap();
    let manifest: serde_json::Value = serde_json::from_str(&text).unwrap();
    let worlds = manifest["worlds"].as_array().unwrap();
    assert!(worlds.len() >= 10);
    let splits: Vec<&str> = worlds
        .iter()
        .map(|w| w["split"].as_str().unwrap())
        .collect();
    assert!(splits.contains(&"train") && splits.contains(&"test"));
    for w in worlds {
        if w["real_data"] == true && real_data().is_none() {
            continue;
        }
        let file = format!("examples/worlds/{}", w["file"].as_str().unwrap());
        let skill = w["skills"][0].as_str().unwrap();
        let o = trp(&[
            "sim", "--world", &file, "--demo", skill, "--seed", "5", "--ticks", "100",
        ]);
        // 100 ticks may end before the task does: exit 3 says the episode ran and failed.
        assert!(
            matches!(o.status.code(), Some(0 | 3)),
            "{file}: {}",
            stderr(&o)
        );
        let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
        assert_eq!(v["collisions"], 0, "{file}: {v}");
        assert_eq!(
            o.status.code() == Some(0),
            v["success"] == true,
            "{file}: {v}"
        );
    }
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn the_real_maps_load_and_run() {
    let Some(data) = real_data() else { return };
    for map in ["willow-full.yaml", "stage_autolab.yaml", "stage_cave.yaml"] {
        let path = data.join("maps").join(map);
        let o = trp(&[
            "sim",
            "--world",
            path.to_str().unwrap(),
            "--demo",
            "wander",
            "--seed",
            "2",
            "--ticks",
            "100",
        ]);
        assert!(o.status.success(), "{map}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
        assert_eq!(v["outcome"], "completed", "{map}: {v}");
    }
    // A random start and a random reachable goal on a real map with islands of free space.
    let willow = data.join("maps/willow-full.yaml");
    for seed in ["1", "2"] {
        let o = trp(&[
            "sim",
            "--world",
            willow.to_str().unwrap(),
            "--demo",
            "goto",
            "--seed",
            seed,
        ]);
        assert!(o.status.success(), "seed {seed}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
        assert_eq!(v["outcome"], "goal", "seed {seed}: {v}");
    }
}

#[test]
fn huge_start_poses_are_usage_errors_and_never_give_nan() {
    for start in ["2,2,1e308", "1e300,1,0"] {
        let o = trp(&[
            "sim",
            "--world",
            "examples/worlds/office.yaml",
            "--demo",
            "goto",
            "--start",
            start,
            "--ticks",
            "20",
        ]);
        assert_eq!(o.status.code(), Some(2), "{start}: {}", stderr(&o));
        assert!(stderr(&o).contains("too large"), "{}", stderr(&o));
        // A short message, not a 300-digit number.
        assert!(stderr(&o).len() < 600, "{}", stderr(&o));
    }
    // A large but sane heading is normalised: the summary and trace hold numbers only.
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("t.jsonl");
    let o = trp(&[
        "sim",
        "--world",
        "examples/worlds/office.yaml",
        "--demo",
        "wander",
        "--start",
        "2,2,100000",
        "--ticks",
        "20",
        "--trace",
        trace.to_str().unwrap(),
    ]);
    // 20 ticks may be too short for wander's distance criterion: 3 is a failed episode.
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let text = std::fs::read_to_string(&trace).unwrap();
    for out in [stdout(&o).as_str(), text.as_str()] {
        for field in ["x", "y", "theta", "distance", "v", "w"] {
            assert!(
                !out.contains(&format!("\"{field}\":null")),
                "{field}: {out}"
            );
        }
    }
}

#[test]
fn a_start_inside_a_desk_box_names_the_obstacle() {
    let o = trp(&[
        "sim",
        "--world",
        "examples/worlds/office.yaml",
        "--demo",
        "goto",
        "--start",
        "8,1.5,0",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("office.yaml") && e.contains("the start (8, 1.5) is inside an obstacle (boxes["),
        "{e}"
    );
}

#[test]
fn unreachable_goals_are_errors_at_once_not_idle_episodes() {
    let started = std::time::Instant::now();
    for (goal, why) in [
        ("1000,1000", "the goal (1000, 1000) is outside the world"),
        ("5,2", "the goal (5, 2) is"),
    ] {
        let o = trp(&[
            "sim",
            "--world",
            "examples/worlds/office.yaml",
            "--demo",
            "goto",
            "--goal",
            goal,
        ]);
        assert_eq!(o.status.code(), Some(1), "{goal}: {}", stdout(&o));
        assert!(stderr(&o).contains(why), "{goal}: {}", stderr(&o));
    }
    let dir = tempfile::tempdir().unwrap();
    let world = dir.path().join("enclosed.yaml");
    std::fs::write(
        &world,
        "bounds: {min: [0,0], max: [10,10]}\nwalls:\n  - {from: [7,7], to: [9,7]}\n  - {from: [9,7], to: [9,9]}\n  - {from: [9,9], to: [7,9]}\n  - {from: [7,9], to: [7,7]}\ngoal: [8, 8]\nrobot: {start: [2, 2, 0]}\n",
    )
    .unwrap();
    for cmd in ["sim", "record"] {
        let out = dir.path().join("rec");
        let mut args = vec![cmd, "--world", world.to_str().unwrap(), "--demo", "goto"];
        if cmd == "record" {
            args.extend(["--episodes", "1", "-o", out.to_str().unwrap()]);
        }
        let o = trp(&args);
        assert_eq!(o.status.code(), Some(1), "{cmd}: {}", stdout(&o));
        assert!(
            stderr(&o).contains("the goal (8, 8) is not reachable from the start (2, 2)"),
            "{cmd}: {}",
            stderr(&o)
        );
    }
    assert!(started.elapsed().as_secs() < 20, "{:?}", started.elapsed());
}
