//! Regression tests for the new-user and red-team findings on the command line (issue 14):
//! one test per finding, named by what the user sees. The classes of case stay here, not only
//! the one input that was reported.

use crate::support::trp;

const WORLD: &str = "examples/worlds/cluttered.yaml";

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn path(p: &std::path::Path) -> &str {
    p.to_str().expect("utf-8 temp path")
}

fn record(out: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "record", "--world", WORLD, "--demo", "wander", "--ticks", "5", "-o", out,
    ];
    args.extend_from_slice(extra);
    trp(&args)
}

fn episodes_in(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn record_refuses_a_folder_holding_an_earlier_run_unless_forced() {
    // Row 5: episodes of an earlier run were overwritten silently, and stale ones left beside.
    let dir = tempfile::tempdir().unwrap();
    let out = path(dir.path());
    let first = record(out, &["--episodes", "3"]);
    assert!(first.status.success(), "{}", stderr(&first));
    let before = std::fs::read(dir.path().join("episode-000.jsonl")).unwrap();
    let again = record(out, &["--episodes", "2", "--seed", "9"]);
    assert_eq!(again.status.code(), Some(1));
    assert!(
        stderr(&again).contains("earlier run") && stderr(&again).contains("--force"),
        "{}",
        stderr(&again)
    );
    assert_eq!(
        std::fs::read(dir.path().join("episode-000.jsonl")).unwrap(),
        before,
        "a refused run changes nothing"
    );
    // Other files in the folder are the user's: never touched.
    std::fs::write(dir.path().join("notes.txt"), "mine").unwrap();
    let forced = record(out, &["--episodes", "2", "--seed", "9", "--force"]);
    assert!(forced.status.success(), "{}", stderr(&forced));
    assert_eq!(
        episodes_in(dir.path()),
        ["episode-000.jsonl", "episode-001.jsonl", "notes.txt"],
        "no stale episode of the old run is left beside the new"
    );
}

#[test]
fn record_into_a_file_or_an_unwritable_place_fails_before_any_work() {
    // Row 17: `-o FILE` said "cannot create the folder: File exists"; errors came after work.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a.jsonl");
    std::fs::write(&file, "x").unwrap();
    let o = record(path(&file), &[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("is a file"), "{}", stderr(&o));
    let under_file = file.join("sub");
    let o = record(path(&under_file), &[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains(path(&under_file)) && stderr(&o).contains("cannot create the folder"),
        "{}",
        stderr(&o)
    );
    assert!(stdout(&o).is_empty(), "no episode ran: {}", stdout(&o));
}

#[test]
fn record_to_standard_output_streams_the_episodes_and_summaries_go_to_stderr() {
    // Row 7: `record -o -` made a folder named `-`.
    let o = record("-", &["--episodes", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines.len() >= 2, "{}", stdout(&o));
    for line in &lines {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert!(
            v.get("scan").is_some(),
            "raw records only on stdout: {line}"
        );
    }
    let starts = lines
        .iter()
        .filter(|l| l.starts_with("{\"t\":0.0,") || l.starts_with("{\"t\":0,"))
        .count();
    assert_eq!(starts, 2, "two episodes, each from t = 0");
    assert!(stderr(&o).contains("\"success\""), "{}", stderr(&o));
    assert!(!std::path::Path::new("-").exists());
}

#[test]
fn zero_and_endless_counts_are_usage_errors() {
    // Rows 9 and 10: `--ticks 0` was a successful wander, `--ticks u64::MAX` ran without end,
    // `--episodes 0` said "0/0 succeeded".
    for args in [
        &["sim", "--world", WORLD, "--demo", "wander", "--ticks", "0"][..],
        &[
            "sim",
            "--world",
            WORLD,
            "--demo",
            "wander",
            "--ticks",
            "18446744073709551615",
        ],
        &[
            "record",
            "--world",
            WORLD,
            "--demo",
            "wander",
            "--episodes",
            "0",
            "-o",
            "x",
        ],
        &["teleop", "--world", WORLD, "--ticks", "0", "-o", "x.jsonl"],
    ] {
        let o = trp(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("at least 1") || stderr(&o).contains("limit"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
    assert!(!std::path::Path::new("x").exists());
}

#[test]
fn sim_refuses_two_outputs_in_one_file_and_writes_dash_to_stdout() {
    // Row 6: `--svg X --trace X` let the SVG replace the trace. Row 7: `-` made a file.
    let dir = tempfile::tempdir().unwrap();
    let x = dir.path().join("run.out");
    let sim = |extra: &[&str]| {
        let mut args = vec![
            "sim", "--world", WORLD, "--demo", "wander", "--ticks", "5", "--seed", "2",
        ];
        args.extend_from_slice(extra);
        trp(&args)
    };
    let o = sim(&["--svg", path(&x), "--trace", path(&x)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("name the same file"), "{}", stderr(&o));
    assert!(!x.exists(), "nothing written");
    let o = sim(&["--svg", "-", "--trace", "-"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("standard output"), "{}", stderr(&o));

    let o = sim(&["--trace", "-"]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    assert!(stderr(&o).contains("\"outcome\""), "summary on stderr");
    let file = dir.path().join("run.jsonl");
    let to_file = sim(&["--trace", path(&file)]);
    assert!(matches!(to_file.status.code(), Some(0 | 3)));
    assert_eq!(
        o.stdout,
        std::fs::read(&file).unwrap(),
        "the same trace on stdout as in a file"
    );
    let o = sim(&["--svg", "-"]);
    assert!(
        stdout(&o).trim_start().starts_with("<svg"),
        "{}",
        stdout(&o)
    );
    assert!(!std::path::Path::new("-").exists());
}

#[test]
fn sim_exit_code_tells_a_failed_episode_from_a_successful_one() {
    // New user, item 5: `sim` exited 0 when the episode failed.
    let run = |program: &str, trp_name: &str| {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("p.trp");
        std::fs::write(&file, program).unwrap();
        let o = trp(&[
            "sim",
            "--world",
            WORLD,
            "--program",
            path(&file),
            "--trp",
            trp_name,
            "--task",
            "wander",
            "--seed",
            "4",
            "--ticks",
            "300",
        ]);
        let v: serde_json::Value = serde_json::from_str(stdout(&o).trim())
            .unwrap_or_else(|e| panic!("{e}: {} {}", stdout(&o), stderr(&o)));
        (o.status.code(), v["success"] == true)
    };
    // Turning on the spot never collides; whether wander counts it a success is the
    // simulator's judgement: the exit code must agree with the summary either way.
    let (code, success) = run(
        "trp spin(S: State) -> Action {\n    turn_left.\n}\n",
        "spin",
    );
    assert_eq!(code, Some(if success { 0 } else { 3 }));
    let (code, success) = run("trp ram(S: State) -> Action {\n    go_fwd.\n}\n", "ram");
    assert!(!success, "driving straight into the clutter fails wander");
    assert_eq!(code, Some(3));
}

#[test]
fn style_is_refused_where_it_means_nothing() {
    // Row 22: `--style daring --demo goto` was ignored silently.
    let base = [
        "--world", WORLD, "--demo", "goto", "--style", "daring", "--ticks", "5",
    ];
    for (cmd, extra) in [("record", &["-o", "x"][..]), ("sim", &[][..])] {
        let args: Vec<&str> = [cmd].iter().chain(&base).chain(extra).copied().collect();
        let o = trp(&args);
        assert_eq!(o.status.code(), Some(1), "{cmd}: {}", stderr(&o));
        assert!(stderr(&o).contains("has no style"), "{cmd}: {}", stderr(&o));
    }
    assert!(!std::path::Path::new("x").exists());
}

#[test]
fn start_headings_are_degrees_as_in_world_files() {
    // New user, item 5: `--start X,Y,THETA` was radians while `robot.start` is degrees.
    let o = trp(&[
        "sim", "--world", WORLD, "--demo", "wander", "--ticks", "1", "--start", "1,6,90",
    ]);
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let theta = v["start"]["theta"].as_f64().unwrap();
    assert!((theta - std::f64::consts::FRAC_PI_2).abs() < 1e-3, "{v}");
    let o = trp(&[
        "sim",
        "--world",
        WORLD,
        "--demo",
        "wander",
        "--ticks",
        "1",
        "--start",
        "1,6,1.5708rad",
    ]);
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert!((v["start"]["theta"].as_f64().unwrap() - theta).abs() < 1e-3);
}

// ---------------------------------------------------------------------------------------------
// The remaining red-team rows. Hostile inputs live in tests/data/hostile/ (small) or are
// generated here (large); each case names the row it guards.

const HOSTILE: &str = "tests/data/hostile";

fn hostile(name: &str) -> String {
    format!("{HOSTILE}/{name}")
}

/// `(arguments, exit code, texts stderr must hold)`: one row of a table-driven check.
type Case<'a> = (Vec<String>, i32, Vec<&'a str>);

fn run_cases(cases: &[Case<'_>]) {
    for (args, code, wanted) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = trp(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(*code), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        for w in wanted {
            assert!(err.contains(w), "{args:?}: expected {w:?} in\n{err}");
        }
    }
}

fn args(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

#[test]
fn check_on_millions_of_bad_characters_stops_collecting_at_the_cap() {
    // Row 1: 30M bad characters took 7.5 GB. The memory bound itself is measured in
    // grammar/tests/bounded_errors.rs (a counting allocator); here, the user's view: the cap
    // and the count, for each class (lexical, between names, parser errors).
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in [
        ("bad.trp", "! ".repeat(200_000)),
        ("between.trp", "a! ".repeat(200_000)),
        (
            "rules.trp",
            format!("trp a(S: State) -> Action {{ {}}}", ") . ".repeat(100_000)),
        ),
    ] {
        let file = dir.path().join(name);
        std::fs::write(&file, text).unwrap();
        let o = trp(&["check", path(&file)]);
        assert_eq!(o.status.code(), Some(1), "{name}: {}", stderr(&o));
        let all = format!("{}{}", stdout(&o), stderr(&o));
        assert!(
            all.contains("more syntax errors not shown")
                || all.contains("more diagnostics in this file are not shown"),
            "{name}: {}",
            &all[all.len().saturating_sub(600)..]
        );
    }
}

#[test]
fn abstract_on_a_gzip_bomb_of_newlines_stops_early_with_a_clear_error() {
    // Row 8: 2 GiB of newlines (a 2 MB gzip) took 24 s before "no records found". Here 64 MiB
    // of newlines (64 KiB compressed), and blank lines after a record, class by class.
    use std::io::Write as _;
    let dir = tempfile::tempdir().unwrap();
    let record =
        std::fs::read_to_string(crate::support::root().join(hostile("raw_one_record.jsonl")))
            .unwrap();
    for (name, head) in [("blank.jsonl.gz", ""), ("tail.jsonl.gz", record.as_str())] {
        let file = dir.path().join(name);
        let mut gz = flate2::write::GzEncoder::new(
            std::fs::File::create(&file).unwrap(),
            flate2::Compression::best(),
        );
        gz.write_all(head.as_bytes()).unwrap();
        let chunk = vec![b'\n'; 1 << 20];
        for _ in 0..64 {
            gz.write_all(&chunk).unwrap();
        }
        gz.finish().unwrap();
        let out = dir.path().join("out.jsonl");
        let o = trp(&["abstract", path(&file), "-o", path(&out)]);
        assert_eq!(o.status.code(), Some(1), "{name}: {}", stderr(&o));
        let first = if head.is_empty() { 1 } else { 3 };
        assert!(
            stderr(&o).contains(&format!("lines {first} to "))
                && stderr(&o).contains("MiB of blank lines in a row"),
            "{name}: {}",
            stderr(&o)
        );
        assert!(!out.exists(), "{name}: no output on failure");
    }
}

#[test]
fn a_world_with_impossible_laser_movers_or_map_is_refused_in_its_units() {
    // Rows 11, 14, 15.
    let sim = |world: &str| {
        args(&[
            "sim",
            "--world",
            &hostile(world),
            "--demo",
            "wander",
            "--ticks",
            "3",
        ])
    };
    run_cases(&[
        (
            sim("world_mover_inside_box.yaml"),
            1,
            vec![
                "movers[0].random_walk",
                "mover `trapped`",
                "inside a solid obstacle",
            ],
        ),
        (
            sim("world_fov_0.yaml"),
            1,
            vec!["laser.fov_deg", "0 degrees", "at most 360 degrees"],
        ),
        (
            sim("world_fov_720.yaml"),
            1,
            vec!["laser.fov_deg", "720 degrees"],
        ),
        (
            sim("world_mover_radius_0.yaml"),
            1,
            vec!["movers[0].radius", "more than 0 and less than 5 m"],
        ),
        (
            sim("map_negate_2.yaml"),
            1,
            vec!["negate", "is 2; must be 0 or 1"],
        ),
        (
            sim("map_without_image.yaml"),
            1,
            vec!["image", "missing", "needs `image:`"],
        ),
    ]);
    // A random walker whose area is only partly inside the box starts in the free part.
    let o = trp(&sim("world_mover_half_in_box.yaml")
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>());
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
}

#[test]
fn tick_on_raw_traces_carmen_logs_empty_files_and_impossible_states_says_what_they_are() {
    // Rows 12, 13 (states), 23.
    let dir = tempfile::tempdir().unwrap();
    let program = dir.path().join("a.trp");
    std::fs::write(
        &program,
        "use nav::{State};\n\ntrp a(S: State) -> Action {\n    go_fwd.\n}\n",
    )
    .unwrap();
    let tick = |states: &str| {
        args(&[
            "tick",
            path(&program),
            "--trp",
            "a",
            "--states",
            &hostile(states),
        ])
    };
    run_cases(&[
        (
            tick("raw_one_record.jsonl"),
            1,
            vec![
                "raw_one_record.jsonl:1:",
                "this is a raw trace",
                "trp abstract",
            ],
        ),
        (
            tick("carmen_nbsp_separator.log"),
            1,
            vec!["this is a raw trace (a CARMEN log)", "trp abstract"],
        ),
        (
            tick("states_empty.jsonl"),
            1,
            vec!["states_empty.jsonl: the file is empty"],
        ),
        (
            tick("state_landmark_angle_1e300.jsonl"),
            1,
            vec![
                "state_landmark_angle_1e300.jsonl:2:",
                "landmarks[0].angle",
                "1e300 is not a bearing",
            ],
        ),
        (
            tick("state_landmark_dist_negative.jsonl"),
            1,
            vec!["landmarks[0].dist", "-5 is negative"],
        ),
    ]);
    // Blank lines only: still nothing to tick.
    let blank = dir.path().join("blank.jsonl");
    std::fs::write(&blank, "\n\n  \n").unwrap();
    let o = trp(&[
        "tick",
        path(&program),
        "--trp",
        "a",
        "--states",
        path(&blank),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no states found"), "{}", stderr(&o));
}

#[test]
fn abstract_rejects_impossible_scans_naming_file_line_and_field() {
    // Rows 13 (raw traces), 21 (CARMEN), 24 (a BOM inside a JSON Lines file).
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.jsonl");
    let abs = |input: &str| args(&["abstract", &hostile(input), "-o", path(&out)]);
    run_cases(&[
        (
            abs("raw_angle_min_1e308.jsonl"),
            1,
            vec![
                "raw_angle_min_1e308.jsonl:1:",
                "scan.angle_min",
                "1e308 is not a bearing",
            ],
        ),
        (
            abs("raw_angle_increment_0.jsonl"),
            1,
            vec!["scan.angle_increment", "is 0"],
        ),
        (
            abs("raw_angle_increment_1e300.jsonl"),
            1,
            vec!["scan.angle_increment", "more than a full turn"],
        ),
        (
            abs("carmen_nbsp_separator.log"),
            1,
            vec!["carmen_nbsp_separator.log:2:", "U+00A0"],
        ),
        (
            abs("robotlaser1_negative_range.log"),
            1,
            vec![
                "robotlaser1_negative_range.log:2:",
                "ROBOTLASER1.maximum_range",
                "-80",
            ],
        ),
        (
            abs("robotlaser1_zero_fov.log"),
            1,
            vec!["ROBOTLASER1.fov", "found 0"],
        ),
        (
            abs("raw_bom_second_line.jsonl"),
            1,
            vec!["raw_bom_second_line.jsonl:2:", "byte order mark"],
        ),
    ]);
    // Skipping bad records goes on, and says how many were skipped (a warning, never silent).
    let o = trp(&[
        "abstract",
        &hostile("carmen_nbsp_separator.log"),
        "-o",
        path(&out),
        "--skip-bad",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("skipped 1 bad record"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn check_messages_suggest_use_articles_and_name_a_bom() {
    // Rows 19 (an empty file) and 24.
    run_cases(&[
        (
            args(&["check", &hostile("use_stat.trp")]),
            1,
            vec!["no definition `Stat`", "`State`"],
        ),
        (
            args(&["check", &hostile("enum_twice.trp")]),
            1,
            vec!["first defined here as an enum"],
        ),
        (
            args(&["check", &hostile("bom_in_the_middle.trp")]),
            1,
            vec!["bom_in_the_middle.trp:2:1", "byte order mark (U+FEFF)"],
        ),
        (args(&["check", &hostile("empty.trp")]), 1, vec!["E0130"]),
        (
            args(&["fmt", &hostile("empty.trp")]),
            1,
            vec!["E0130", "is empty"],
        ),
        (
            args(&["fmt", "--check", &hostile("empty.trp")]),
            1,
            vec!["E0130"],
        ),
    ]);
}

#[test]
fn fmt_on_a_full_disk_says_so_once() {
    // Row 19: the message repeated the file name. /dev/full stands in for a full disk.
    if !std::path::Path::new("/dev/full").exists() {
        eprintln!("skipping: no /dev/full");
        return;
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_trp"))
        .args(["fmt", "-"])
        .current_dir(crate::support::root())
        .stdin(std::fs::File::open(crate::support::root().join("examples/nav/wander.trp")).unwrap())
        .stdout(
            std::fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .unwrap(),
        )
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("No space left on device"), "{err}");
}

/// A raw trace of `records` ticks of `beams` beams each, one line per record.
fn raw_trace(records: usize, beams: usize, pose: (f64, f64), t0: f64) -> String {
    // A room's worth of smooth readings: a few landmarks, whatever the beam count.
    let ranges: Vec<String> = (0..beams)
        .map(|i| format!("{:.3}", 2.0 + (i as f64 / beams as f64 * 3.0).sin()))
        .collect();
    let inc = std::f64::consts::PI / (beams.max(2) - 1) as f64;
    let mut text = String::new();
    for k in 0..records {
        text.push_str(&format!(
            "{{\"t\":{},\"pose\":{{\"x\":{},\"y\":{},\"theta\":0.0}},\"odom\":{{\"v\":0.1,\"w\":0.0}},\
             \"scan\":{{\"angle_min\":-1.5707963,\"angle_increment\":{inc:e},\"range_min\":0.02,\
             \"range_max\":8.0,\"ranges\":[{}]}}}}\n",
            t0 + k as f64 * 0.1,
            pose.0 + k as f64 * 0.01,
            pose.1,
            ranges.join(",")
        ));
    }
    text
}

#[test]
fn render_validates_every_and_bounds_its_output() {
    // Row 16: `--every 0` was accepted; a 1M-beam scan gave a 339 MB SVG from 5 MB; extreme
    // poses gave captions of 300 digits or `-inf s`.
    let dir = tempfile::tempdir().unwrap();
    let small = dir.path().join("small.jsonl");
    std::fs::write(&small, raw_trace(3, 5, (0.0, 0.0), 0.0)).unwrap();
    let svg = dir.path().join("out.svg");
    let o = trp(&["render", path(&small), "--every", "0", "-o", path(&svg)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("at least 1"), "{}", stderr(&o));

    let wide = dir.path().join("wide.jsonl");
    std::fs::write(&wide, raw_trace(2, 1_000_000, (0.0, 0.0), 0.0)).unwrap();
    let input_len = std::fs::metadata(&wide).unwrap().len();
    for extra in [&["--tick", "0"][..], &["--every", "1"][..]] {
        let mut a = vec!["render", path(&wide), "-o", path(&svg)];
        a.extend_from_slice(extra);
        let o = trp(&a);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        let len = std::fs::metadata(&svg).unwrap().len();
        assert!(
            len < 1 << 20 && len < input_len / 8,
            "{extra:?}: a {len}-byte SVG from {input_len} bytes"
        );
    }

    let far = dir.path().join("far.jsonl");
    let mut text = raw_trace(1, 5, (0.0, 0.0), -1e308);
    text.push_str(&raw_trace(1, 5, (1e300, -1e300), 1e308));
    std::fs::write(&far, text).unwrap();
    let o = trp(&["render", path(&far), "-o", path(&svg)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("were drawn at that limit"),
        "{}",
        stderr(&o)
    );
    let drawn = std::fs::read_to_string(&svg).unwrap();
    assert!(!drawn.contains("inf") && !drawn.contains("NaN"), "{drawn}");
    assert!(
        !drawn.contains("0000000000000000"),
        "no number of hundreds of digits: {drawn}"
    );
}

#[test]
fn abstract_killed_by_a_signal_leaves_no_temporary_file() {
    // Row 18: a 0-byte temp file was left. SIGTERM and SIGINT, each while the output is open.
    for (signal, code) in [("-TERM", 143), ("-INT", 130)] {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("long.jsonl");
        std::fs::write(&input, raw_trace(20_000, 181, (0.0, 0.0), 0.0)).unwrap();
        let out_dir = dir.path().join("out");
        std::fs::create_dir(&out_dir).unwrap();
        let out = out_dir.join("abs.jsonl");
        let child = std::process::Command::new(env!("CARGO_BIN_EXE_trp"))
            .args(["abstract", path(&input), "-o", path(&out)])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Wait until the temporary output exists (the run is under way), then signal.
        let started = std::time::Instant::now();
        while std::fs::read_dir(&out_dir).unwrap().count() == 0 {
            assert!(
                started.elapsed() < std::time::Duration::from_secs(60),
                "no temporary file appeared"
            );
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        let status = std::process::Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(status.success());
        let result = child.wait_with_output().unwrap();
        let left: Vec<_> = std::fs::read_dir(&out_dir).unwrap().collect();
        if result.status.code() == Some(0) {
            // Finished before the signal arrived: the output is complete, nothing else.
            assert_eq!(left.len(), 1);
            continue;
        }
        assert_eq!(result.status.code(), Some(code), "{}", stderr(&result));
        assert!(left.is_empty(), "{signal}: left {left:?}");
        assert!(
            stderr(&result).contains("interrupted"),
            "{}",
            stderr(&result)
        );
    }
}
