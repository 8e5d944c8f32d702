//! MCAP written by trp, end to end: `trp sim --trace X.mcap`, `trp record --format mcap` and
//! `trp abstract` reading them back. The round trip keeps everything a high-level trace is
//! made of except what the ROS messages define as float32 (a LaserScan's ranges and angles)
//! and the heading, which travels as a quaternion: the MCAP's trace equals the JSON Lines
//! trace of the same run with just those values put through float32 and a quaternion (the
//! same records, landmarks, kinds, flags and actions; every number to 1e-12, relative: the
//! JSON Lines reader's decimal parsing is itself off by an ulp at times, MCAP's binary floats
//! are not), and has the same actions as the unchanged JSON Lines trace.

use crate::support::trp;
use std::path::Path;
use trp_learn::carmen::wrap_angle;
use trp_learn::rosbag::write::quaternion_of_yaw;
use trp_learn::rosbag::Bag;

fn f32ed(v: &mut serde_json::Value) {
    if let Some(x) = v.as_f64() {
        *v = serde_json::json!(f64::from(x as f32));
    }
}

/// The raw JSON Lines trace at `from` as its MCAP copy carries it, written to `to`.
fn as_mcap_carries_it(from: &Path, to: &Path) {
    let text = std::fs::read_to_string(from).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let mut r: serde_json::Value = serde_json::from_str(line).unwrap();
        let scan = &mut r["scan"];
        for k in ["angle_min", "angle_increment", "range_min", "range_max"] {
            f32ed(&mut scan[k]);
        }
        let a = scan["angle_min"].as_f64().unwrap();
        scan["angle_min"] = serde_json::json!(wrap_angle(a));
        for x in scan["ranges"].as_array_mut().unwrap() {
            f32ed(x);
        }
        let theta = r["pose"]["theta"].as_f64().unwrap();
        r["pose"]["theta"] = serde_json::json!(quaternion_of_yaw(theta).yaw());
        out.push_str(&serde_json::to_string(&r).unwrap());
        out.push('\n');
    }
    std::fs::write(to, out).unwrap();
}

/// `a` and `b` are the same JSON but for numbers within 1e-12 (relative above 1).
fn same_json(a: &serde_json::Value, b: &serde_json::Value, at: &str) -> Result<(), String> {
    use serde_json::Value as V;
    match (a, b) {
        (V::Number(x), V::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            if (x - y).abs() <= 1e-12 * x.abs().max(1.0) {
                Ok(())
            } else {
                Err(format!("{at}: {x} and {y}"))
            }
        }
        (V::Array(x), V::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .try_for_each(|(i, (x, y))| same_json(x, y, &format!("{at}[{i}]"))),
        (V::Object(x), V::Object(y)) if x.len() == y.len() => {
            x.iter().try_for_each(|(k, v)| match y.get(k) {
                Some(w) => same_json(v, w, &format!("{at}.{k}")),
                None => Err(format!("{at}.{k}: missing")),
            })
        }
        _ if a == b => Ok(()),
        _ => Err(format!("{at}: {a} and {b}")),
    }
}

fn records(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn abstract_(input: &Path, output: &Path) -> String {
    let out = trp(&[
        "abstract",
        input.to_str().unwrap(),
        "-o",
        output.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{stderr}");
    stderr
}

fn actions(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            v["action"].as_str().unwrap().to_string()
        })
        .collect()
}

/// The JSON ticks of an MCAP file trp wrote.
fn ticks(path: &Path) -> Vec<serde_json::Value> {
    let bag = Bag::open(path).unwrap();
    let mut out = Vec::new();
    bag.read(&mut |topics, m| {
        if topics[m.topic].name == "/trp/tick" {
            out.push(serde_json::from_slice(m.data).unwrap());
        }
        Ok(())
    })
    .unwrap();
    out
}

fn round_trip(run: &[&str], name: &str) -> Vec<serde_json::Value> {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let (mcap, jsonl) = (
        d.join(format!("{name}.mcap")),
        d.join(format!("{name}.jsonl")),
    );
    for trace in [&mcap, &jsonl] {
        let mut args = run.to_vec();
        args.extend(["--trace", trace.to_str().unwrap()]);
        let out = trp(&args);
        // 0 success, 3 the episode failed its task: both wrote the trace.
        assert!(
            matches!(out.status.code(), Some(0 | 3)),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let (from_mcap, from_jsonl, from_carried) = (d.join("m.hl"), d.join("j.hl"), d.join("c.hl"));
    let report = abstract_(&mcap, &from_mcap);
    assert!(
        report.contains("actions: trp's decisions from /trp/tick"),
        "{report}"
    );
    abstract_(&jsonl, &from_jsonl);
    let carried = d.join("carried.jsonl");
    as_mcap_carries_it(&jsonl, &carried);
    abstract_(&carried, &from_carried);
    let (m, c) = (records(&from_mcap), records(&from_carried));
    assert!(!m.is_empty());
    assert_eq!(m.len(), c.len());
    for (i, (m, c)) in m.iter().zip(&c).enumerate() {
        if let Err(e) = same_json(m, c, &format!("record {i}")) {
            panic!("{name}: the MCAP's high-level trace differs from the JSON Lines one: {e}");
        }
    }
    assert_eq!(actions(&from_mcap), actions(&from_jsonl));
    // The same run writes the same bytes.
    let again = d.join("again.mcap");
    let mut args = run.to_vec();
    args.extend(["--trace", again.to_str().unwrap()]);
    trp(&args);
    assert!(std::fs::read(&again).unwrap() == std::fs::read(&mcap).unwrap());
    ticks(&mcap)
}

#[test]
fn a_demonstration_round_trips_through_mcap() {
    let ticks = round_trip(
        &[
            "sim",
            "--world",
            "examples/worlds/autolab.yaml",
            "--demo",
            "goto",
            "--seed",
            "3",
            "--ticks",
            "200",
        ],
        "goto",
    );
    assert_eq!(ticks.len(), 201);
    assert_eq!(ticks[0]["chain"][0]["trp"], "goto");
    assert!(ticks[0]["goal"]["x"].is_number());
    assert!(ticks[0]["sonar"].as_array().is_some_and(|s| !s.is_empty()));
}

#[test]
fn a_program_round_trips_through_mcap_with_its_rule_chains() {
    let ticks = round_trip(
        &[
            "sim",
            "--world",
            "examples/worlds/cluttered.yaml",
            "--program",
            "examples/nav/wander.trp",
            "--trp",
            "wander",
            "--seed",
            "1",
            "--ticks",
            "150",
        ],
        "wander",
    );
    assert!(!ticks.is_empty());
    for t in &ticks {
        let chain = t["chain"].as_array().unwrap();
        assert_eq!(chain[0]["trp"], "wander", "{t}");
        assert!(chain[0]["rule"].is_u64());
    }
}

#[test]
fn record_writes_one_mcap_per_episode() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("eps");
    let out = trp(&[
        "record",
        "--world",
        "examples/worlds/autolab.yaml",
        "--demo",
        "wander",
        "--episodes",
        "2",
        "--ticks",
        "30",
        "--format",
        "mcap",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for e in ["episode-000.mcap", "episode-001.mcap"] {
        let hl = tmp.path().join(format!("{e}.hl"));
        abstract_(&dir.join(e), &hl);
        assert!(!actions(&hl).is_empty());
    }
    // A second run into the same folder, in either format, is refused without --force.
    let again = trp(&[
        "record",
        "--world",
        "examples/worlds/autolab.yaml",
        "--demo",
        "wander",
        "--episodes",
        "1",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(again.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&again.stderr).contains("earlier run"));
    let stdout = trp(&[
        "record",
        "--world",
        "examples/worlds/autolab.yaml",
        "--demo",
        "wander",
        "--format",
        "mcap",
        "-o",
        "-",
    ]);
    assert!(!stdout.status.success());
    assert!(String::from_utf8_lossy(&stdout.stderr).contains("MCAP episodes are files"));
}
