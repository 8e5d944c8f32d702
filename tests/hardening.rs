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
