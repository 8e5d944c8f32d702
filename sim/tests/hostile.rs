//! Hostile world and map files (the red-team findings): each is a fast, clear error naming the
//! file and what is wrong, never a hang, an abort or a run on nonsense.

use std::path::PathBuf;
use trp_sim::World;

/// A fresh folder under the system temp dir for one test.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("trp-sim-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn load_err(path: &std::path::Path) -> String {
    match World::load(path) {
        Ok(_) => panic!("{} loaded", path.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn only_regular_files_of_bounded_size_are_read() {
    let dir = folder("files");
    // A device: refused, not read until memory runs out.
    let e = load_err(std::path::Path::new("/dev/zero"));
    assert!(
        e.contains("/dev/zero") && e.contains("not a regular file"),
        "{e}"
    );
    // A directory.
    let e = load_err(&dir);
    assert!(e.contains("is a directory"), "{e}");
    // A FIFO with no writer: refused at once, not blocked on.
    let fifo = dir.join("pipe.yaml");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        let e = load_err(&fifo);
        assert!(e.contains("named pipe") && e.contains("pipe.yaml"), "{e}");
    }
    // A 5 GB sparse file: refused by its size.
    let big = dir.join("big.yaml");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(5 << 30)
        .unwrap();
    let e = load_err(&big);
    assert!(e.contains("big.yaml") && e.contains("64 MiB limit"), "{e}");
    // A map image that is a device.
    let map = dir.join("m.yaml");
    std::fs::write(&map, "image: /dev/zero\nresolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n").unwrap();
    let e = load_err(&map);
    assert!(
        e.contains("/dev/zero") && e.contains("not a regular file"),
        "{e}"
    );
}

#[test]
fn deep_nesting_is_rejected_at_once() {
    let dir = folder("deep");
    let deep = dir.join("deep.yaml");
    let n = 100_000;
    std::fs::write(
        &deep,
        format!("walls: {}{}\n", "[".repeat(n), "]".repeat(n)),
    )
    .unwrap();
    let started = std::time::Instant::now();
    let e = load_err(&deep);
    assert!(
        started.elapsed().as_secs_f64() < 2.0,
        "took {:?}",
        started.elapsed()
    );
    assert!(
        e.contains("deep.yaml") && e.contains("line 1") && e.contains("nested more than 64"),
        "{e}"
    );
    // Deep block nesting (indentation and `- ` markers) too.
    let block = dir.join("block.yaml");
    let mut text = String::from("walls:\n");
    for k in 0..80 {
        text.push_str(&" ".repeat(2 * k + 2));
        text.push_str("-\n");
    }
    std::fs::write(&block, text).unwrap();
    let e = load_err(&block);
    assert!(
        e.contains("block.yaml") && e.contains("nested more than 64"),
        "{e}"
    );
    let dashes = dir.join("dashes.yaml");
    std::fs::write(&dashes, format!("walls:\n{}x\n", "- ".repeat(80))).unwrap();
    assert!(load_err(&dashes).contains("nested more than 64"));
    // Brackets in quoted strings, comments and block scalars are not nesting.
    let fine = dir.join("fine.yaml");
    std::fs::write(
        &fine,
        format!(
            "name: \"{b}\" # {b}\nwalls: [{{from: [0, 0], to: [4, 0]}}, {{from: [0, 0], to: [0, 4]}}] # {b}\nboxes:\n  - center: [2, 2]\n    size: [1, 1]\n",
            b = "[{".repeat(100)
        ),
    )
    .unwrap();
    World::load(&fine).unwrap_or_else(|e| panic!("{e}"));
    let scalar = dir.join("scalar.yaml");
    std::fs::write(
        &scalar,
        format!("name: |\n  {}\nwalls: [{{from: [0, 0], to: [4, 0]}}]\nbounds: {{min: [0, -1], max: [4, 4]}}\n", "[".repeat(100)),
    )
    .unwrap();
    World::load(&scalar).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn maps_with_too_many_cells_are_refused_before_decoding() {
    let dir = folder("cells");
    // 6000 x 5000 = 30 M cells, declared by the header (the pixels are not even there).
    std::fs::write(dir.join("big.pgm"), b"P5\n6000 5000\n255\n").unwrap();
    std::fs::write(
        dir.join("big.yaml"),
        "image: big.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    let e = load_err(&dir.join("big.yaml"));
    assert!(
        e.contains("big.pgm") && e.contains("6000 x 5000") && e.contains("more than the 25000000"),
        "{e}"
    );
}

fn world_err(name: &str, text: &str) -> String {
    let dir = folder(name);
    let path = dir.join(format!("{name}.yaml"));
    std::fs::write(&path, text).unwrap();
    load_err(&path)
}

#[test]
fn far_out_coordinates_and_sizes_are_rejected_at_load() {
    let room = "bounds: {min: [0, 0], max: [10, 10]}\n";
    for (name, extra, field) in [
        (
            "wall",
            "walls: [{from: [0, 0], to: [1e17, 0]}]\n",
            "walls[0].to",
        ),
        (
            "box",
            "boxes: [{center: [1e7, 1], size: [1, 1]}]\n",
            "boxes[0].center",
        ),
        (
            "boxsize",
            "boxes: [{center: [1, 1], size: [1e300, 1]}]\n",
            "boxes[0].size",
        ),
        (
            "poly",
            "polygons: [{points: [[0, 0], [1, 0], [0, -1e9]]}]\n",
            "polygons[0].points[2]",
        ),
        (
            "region",
            "regions: [{name: s, kind: start, min: [0, 0], max: [1e300, 1]}]\n",
            "regions[0]",
        ),
        (
            "mover",
            "movers: [{path: [[1, 1], [1e17, 1]]}]\n",
            "movers[0].path[1]",
        ),
        ("goal", "goal: [1e17, 1]\n", "goal"),
        ("start", "robot: {start: [-1e17, 1, 0]}\n", "robot.start"),
        ("range", "laser: {max_range: 1e300}\n", "laser.max_range"),
        ("odom", "odometry: {noise: 1e308}\n", "odometry.noise"),
    ] {
        let e = world_err(name, &format!("{room}{extra}"));
        assert!(e.contains(&format!("{name}.yaml: {field}:")), "{name}: {e}");
    }
    let e = world_err(
        "bounds",
        "bounds: {min: [-1e300, -1e300], max: [1e300, 1e300]}\n",
    );
    assert!(e.contains("bounds:") && e.contains("1e6"), "{e}");
    // Maps: far origins, absurd resolutions and a map that reaches beyond the limit.
    let dir = folder("maporigin");
    std::fs::write(dir.join("m.pgm"), b"P5\n3 2\n255\n\xff\xff\xff\xff\xff\xff").unwrap();
    for (name, origin, resolution, field) in [
        ("o17", "[1e17, 0, 0]", "0.1", "origin"),
        ("o308", "[1e308, 1e308, 0]", "0.1", "origin"),
        ("rhuge", "[0, 0, 0]", "1e300", "resolution"),
        ("rtiny", "[0, 0, 0]", "1e-300", "resolution"),
        ("reach", "[999999, 0, 0]", "1", "resolution"),
    ] {
        let path = dir.join(format!("{name}.yaml"));
        std::fs::write(&path, format!("image: m.pgm\nresolution: {resolution}\norigin: {origin}\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")).unwrap();
        let e = load_err(&path);
        assert!(e.contains(&format!("{name}.yaml: {field}:")), "{name}: {e}");
    }
}

#[test]
fn a_huge_start_heading_never_gives_nan_poses() {
    use std::sync::Arc;
    use trp_runtime::{Action, Pose};
    let dir = folder("heading");
    let path = dir.join("w.yaml");
    std::fs::write(&path, "bounds: {min: [0, 0], max: [10, 10]}\n").unwrap();
    let world = Arc::new(World::load(&path).unwrap());
    let mut rng = trp_sim::rng::episode_rng(0, 0);
    let start = Pose {
        x: 5.0,
        y: 5.0,
        theta: 1e308,
    };
    let mut sim = trp_sim::Sim::new(world, start, None, &mut rng);
    for a in [
        Action::GoFwd,
        Action::TurnLeft,
        Action::GoFwd,
        Action::TurnRight,
    ] {
        sim.step(a);
        let p = sim.pose();
        assert!(
            p.x.is_finite() && p.y.is_finite() && p.theta.is_finite(),
            "{p:?}"
        );
        assert!(p.theta > -std::f64::consts::PI && p.theta <= std::f64::consts::PI);
    }
    // The world file's start: its heading is normalised; a huge one is an error.
    std::fs::write(
        &path,
        "bounds: {min: [0, 0], max: [10, 10]}\nrobot: {start: [5, 5, 540]}\n",
    )
    .unwrap();
    let theta = World::load(&path).unwrap().robot_start.unwrap().theta;
    assert!((theta - std::f64::consts::PI).abs() < 1e-12, "{theta}");
    let e = world_err(
        "theta",
        "bounds: {min: [0, 0], max: [10, 10]}\nrobot: {start: [5, 5, 1e308]}\n",
    );
    assert!(e.contains("theta.yaml: robot.start:"), "{e}");
}

#[test]
fn starts_inside_boxes_and_polygons_are_errors_and_never_drawn() {
    use trp_sim::demo::Skill;
    use trp_sim::episode;
    let dir = folder("solids");
    let path = dir.join("box.yaml");
    std::fs::write(
        &path,
        "bounds: {min: [0, 0], max: [10, 10]}\nboxes: [{center: [5, 5], size: [4, 4]}]\nrobot: {start: [5, 5, 0]}\n",
    )
    .unwrap();
    let world = World::load(&path).unwrap();
    let mut rng = trp_sim::rng::episode_rng(0, 0);
    let e = episode::setup(&world, Skill::Wander, None, None, &mut rng)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("box.yaml") && e.contains("the start (5, 5) is inside an obstacle (boxes[0])"),
        "{e}"
    );
    // A polygon too, given by the caller.
    std::fs::write(
        &path,
        "bounds: {min: [0, 0], max: [10, 10]}\npolygons: [{points: [[1, 1], [9, 1], [5, 9]]}]\n",
    )
    .unwrap();
    let world = World::load(&path).unwrap();
    let start = trp_runtime::Pose {
        x: 5.0,
        y: 3.0,
        theta: 0.0,
    };
    let e = episode::setup(&world, Skill::Wander, Some(start), None, &mut rng)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("(5, 3) is inside an obstacle (polygons[0])"),
        "{e}"
    );
    // Random starts are drawn outside: many seeds, never inside the triangle.
    for seed in 0..40 {
        let mut rng = trp_sim::rng::episode_rng(seed, 0);
        let (s, _) = episode::setup(&world, Skill::Wander, None, None, &mut rng).unwrap();
        let p = trp_sim::geometry::pt(s.x, s.y);
        assert!(world.obstacle_at(p).is_none(), "seed {seed}: start {s:?}");
    }
    // A box over the whole world leaves no room at all.
    std::fs::write(
        &path,
        "bounds: {min: [0, 0], max: [10, 10]}\nboxes: [{center: [5, 5], size: [30, 30]}]\n",
    )
    .unwrap();
    let world = World::load(&path).unwrap();
    let e = episode::setup(&world, Skill::Goto, None, None, &mut rng)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no free place"), "{e}");
}

#[test]
fn an_unreachable_goal_is_an_error_before_the_episode_saying_why() {
    use trp_sim::demo::Skill;
    use trp_sim::episode;
    let dir = folder("goals");
    let path = dir.join("enclosed.yaml");
    // A closed square of walls round (8, 8) and a desk box.
    std::fs::write(
        &path,
        "bounds: {min: [0, 0], max: [10, 10]}\nwalls:\n  - {from: [7, 7], to: [9, 7]}\n  - {from: [9, 7], to: [9, 9]}\n  - {from: [9, 9], to: [7, 9]}\n  - {from: [7, 9], to: [7, 7]}\nboxes: [{center: [3, 7], size: [2, 1]}]\ngoal: [8, 8]\nrobot: {start: [2, 2, 0]}\n",
    )
    .unwrap();
    let world = World::load(&path).unwrap();
    let started = std::time::Instant::now();
    let mut rng = trp_sim::rng::episode_rng(0, 0);
    let e = episode::setup(&world, Skill::Goto, None, None, &mut rng)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("enclosed.yaml: the goal (8, 8) is not reachable from the start (2, 2)"),
        "{e}"
    );
    let goal = |x: f64, y: f64| Some(trp_runtime::Point { x, y });
    for (g, why) in [
        (
            goal(1000.0, 1000.0),
            "the goal (1000, 1000) is outside the world (bounds (0, 0) to (10, 10))",
        ),
        (
            goal(3.0, 7.0),
            "the goal (3, 7) is inside an obstacle (boxes[0])",
        ),
        (
            goal(8.0, 6.9),
            "the goal (8, 6.9) is too close to an obstacle",
        ),
    ] {
        let e = episode::setup(&world, Skill::Goto, None, g, &mut rng)
            .unwrap_err()
            .to_string();
        assert!(e.contains(why), "{e}");
    }
    // A reachable one is fine; orient needs only to face its goal.
    episode::setup(&world, Skill::Goto, None, goal(5.0, 5.0), &mut rng).unwrap();
    episode::setup(&world, Skill::Orient, None, None, &mut rng).unwrap();
    // Random starts are redrawn until the given goal is reachable from one.
    std::fs::write(
        &path,
        "bounds: {min: [0, 0], max: [10, 10]}\nwalls:\n  - {from: [5, 0], to: [5, 10]}\ngoal: [8, 5]\n",
    )
    .unwrap();
    let world = World::load(&path).unwrap();
    for seed in 0..10 {
        let mut rng = trp_sim::rng::episode_rng(seed, 0);
        let (s, _) = episode::setup(&world, Skill::Goto, None, None, &mut rng).unwrap();
        assert!(s.x > 5.0, "seed {seed}: start {s:?} cannot reach the goal");
    }
    assert!(
        started.elapsed().as_secs_f64() < 10.0,
        "{:?}",
        started.elapsed()
    );
}

#[test]
fn a_world_too_large_to_plan_in_says_so() {
    use trp_sim::demo::Skill;
    use trp_sim::episode;
    let e = world_err(
        "probe",
        "bounds: {min: [0, 0], max: [10, 10]}\nlaser: {beams: 1}\n",
    );
    assert!(e.contains("laser.beams"), "{e}");
    let dir = folder("huge");
    let path = dir.join("huge.yaml");
    std::fs::write(
        &path,
        "bounds: {min: [-1e6, -1e6], max: [1e6, 1e6]}\nwalls: [{from: [0, 0], to: [1, 0]}]\nrobot: {start: [5, 5, 0]}\n",
    )
    .unwrap();
    let world = World::load(&path).unwrap();
    let mut rng = trp_sim::rng::episode_rng(0, 0);
    let e = episode::setup(&world, Skill::Goto, None, None, &mut rng)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("too large to plan in") && e.contains("4000000 cells"),
        "{e}"
    );
}

#[test]
fn coordinates_in_messages_and_summaries_are_rounded_to_millimetres() {
    use trp_sim::geometry::metres;
    assert_eq!(metres(8.0), "8");
    assert_eq!(metres(1.23456), "1.235");
    assert_eq!(metres(-0.0001), "0");
    assert_eq!(metres(1e300), "1e300");
    assert!(metres(-123456789.0).len() < 20);
    use std::sync::Arc;
    use trp_sim::demo::{demonstrator, Skill, WanderStyle};
    use trp_sim::episode::{self, Driver, RunOptions};
    let dir = folder("summary");
    let path = dir.join("w.yaml");
    std::fs::write(&path, "bounds: {min: [0, 0], max: [10, 10]}\n").unwrap();
    let world = Arc::new(World::load(&path).unwrap());
    let mut rng = trp_sim::rng::episode_rng(3, 0);
    let (start, goal) = episode::setup(&world, Skill::Goto, None, None, &mut rng).unwrap();
    let mut sim = trp_sim::Sim::new(world, start, goal, &mut rng);
    let mut teacher = demonstrator(
        Skill::Goto,
        WanderStyle::Cautious,
        trp_sim::rng::split(&mut rng),
    );
    let options = RunOptions {
        skill: Skill::Goto,
        max_ticks: 30,
        stop_on_collision: false,
    };
    let s = episode::run(
        &mut sim,
        &mut Driver::Teacher(teacher.as_mut()),
        &mut trp_sim::Perception::without_landmarks(),
        &options,
        0,
        |_| Ok(()),
    )
    .unwrap();
    let g = s.goal.unwrap();
    for v in [s.start.x, s.start.y, s.end.x, s.end.y, g.x, g.y] {
        assert_eq!(v, (v * 1000.0).round() / 1000.0, "{s:?}");
    }
    assert_eq!(s.end.theta, (s.end.theta * 1e4).round() / 1e4, "{s:?}");
}
