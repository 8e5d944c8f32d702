//! ROS bags end to end: trp's readers against an independent reader (values recorded from the
//! Python `rosbags` package in tests/data/rosbag-golden.json by tests/data/rosbag-golden.py),
//! `trp abstract` and `trp info` on every real bag, the db3 and MCAP copies of one recording
//! giving the same high-level trace byte for byte, ROS 1 chunks recompressed with bz2 and lz4,
//! and hostile bags made from real ones: each must be an error naming the file, the topic and
//! the message index, never a panic.

use crate::support::{real_data, root, trp};
use std::path::{Path, PathBuf};
use trp_learn::rosbag::msgs::{self, Kind, Msg};
use trp_learn::rosbag::raw::{self, BagOptions};
use trp_learn::rosbag::{ros1, Bag};

const BAGS: [&str; 6] = [
    "ros2/obstacle-avoider",
    "ros2/obstacle-avoider-mcap",
    "ros2/person_follower",
    "ros2/drive_square",
    "ros1/person_follower_demo.bag",
    "ros1/test_drive.bag",
];

/// The label distribution of each bag from its commands (go_fwd, go_backward, turn_left,
/// turn_right, stop), as in the book's table. A command that moves and turns faster than half
/// the recording's top commanded turn rate is a turn (the avoider steers hard while always
/// commanding 0.5 m/s forward); otherwise the paper's rule, translation first.
const LABELS: [[usize; 5]; 6] = [
    [28, 0, 58, 67, 0],
    [28, 0, 58, 67, 0],
    [35, 0, 93, 21, 32],
    [52, 0, 96, 0, 37],
    [25, 0, 56, 9, 106],
    [18, 6, 17, 12, 7],
];

fn bags() -> Option<PathBuf> {
    Some(real_data()?.join("rosbags"))
}

fn golden() -> serde_json::Value {
    let text = std::fs::read_to_string(root().join("tests/data/rosbag-golden.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// A golden float (Python's repr of the double, as text) equals ours exactly.
fn same(ours: f64, golden: &serde_json::Value) -> bool {
    let g: f64 = golden
        .as_str()
        .and_then(|t| t.parse().ok())
        .expect("a float as text");
    ours == g || (ours.is_nan() && g.is_nan())
}

/// The decoded /scan messages and /odom messages of a bag.
fn decoded(
    path: &Path,
) -> (
    Vec<msgs::LaserScan>,
    Vec<msgs::Odometry>,
    Vec<(String, u64)>,
) {
    let bag = Bag::open(path).unwrap();
    let (mut scans, mut odoms) = (Vec::new(), Vec::new());
    let topics = bag
        .read(&mut |topics, m| {
            let t = &topics[m.topic];
            let (Some(kind), Some(enc)) = (t.kind, t.encoding) else {
                return Ok(());
            };
            match (t.name.as_str(), kind) {
                ("/scan", Kind::LaserScan) | ("/odom", Kind::Odometry) => {
                    match msgs::decode(kind, m.data, enc).map_err(|e| e.to_string())? {
                        Msg::LaserScan(s) => scans.push(s),
                        Msg::Odometry(o) => odoms.push(o),
                        _ => {}
                    }
                }
                _ => {}
            }
            Ok(())
        })
        .unwrap();
    let mut counts: Vec<(String, u64)> = Vec::new();
    for t in topics {
        match counts.iter_mut().find(|(n, _)| *n == t.name) {
            Some((_, c)) => *c += t.count,
            None => counts.push((t.name, t.count)),
        }
    }
    counts.sort();
    (scans, odoms, counts)
}

fn check_scan(bag: &str, which: &str, s: &msgs::LaserScan, g: &serde_json::Value) {
    assert_eq!(
        s.header.stamp,
        g["stamp"].as_i64().unwrap(),
        "{bag} {which} stamp"
    );
    assert_eq!(s.header.frame_id, g["frame_id"].as_str().unwrap());
    for (name, ours) in [
        ("angle_min", s.angle_min),
        ("angle_max", s.angle_max),
        ("angle_increment", s.angle_increment),
        ("range_min", s.range_min),
        ("range_max", s.range_max),
    ] {
        assert!(same(f64::from(ours), &g[name]), "{bag} {which} {name}");
    }
    let ranges = g["ranges"].as_array().unwrap();
    assert_eq!(s.ranges.len(), ranges.len(), "{bag} {which} beams");
    for (i, (r, gr)) in s.ranges.iter().zip(ranges).enumerate() {
        assert!(
            same(f64::from(*r), gr),
            "{bag} {which} ranges[{i}]: {r} vs {gr}"
        );
    }
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn the_readers_match_an_independent_reader_to_the_float() {
    let Some(dir) = bags() else { return };
    let golden = golden();
    for bag in BAGS {
        let g = &golden[bag];
        let (scans, odoms, counts) = decoded(&dir.join(bag));
        let want: Vec<(String, u64)> = g["counts"]
            .as_object()
            .unwrap()
            .iter()
            .map(|(k, v)| (k.clone(), v.as_u64().unwrap()))
            .collect();
        assert_eq!(counts, want, "{bag}: messages per topic");
        check_scan(bag, "first scan", scans.first().unwrap(), &g["first_scan"]);
        check_scan(bag, "last scan", scans.last().unwrap(), &g["last_scan"]);
        let poses = g["odom"].as_array().unwrap();
        assert_eq!(odoms.len(), poses.len(), "{bag}: odometry messages");
        for (i, (o, p)) in odoms.iter().zip(poses).enumerate() {
            let p = p.as_array().unwrap();
            assert_eq!(
                o.header.stamp,
                p[0].as_i64().unwrap(),
                "{bag} odom[{i}] stamp"
            );
            let ours = [
                o.position.x,
                o.position.y,
                o.position.z,
                o.orientation.x,
                o.orientation.y,
                o.orientation.z,
                o.orientation.w,
            ];
            for (k, v) in ours.iter().enumerate() {
                assert!(
                    same(*v, &p[k + 1]),
                    "{bag} odom[{i}][{k}]: {v} vs {}",
                    p[k + 1]
                );
            }
        }
    }
}

fn abstract_bag(input: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "abstract",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    trp(&args)
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn every_real_bag_abstracts_and_the_db3_and_mcap_copies_agree_byte_for_byte() {
    let Some(dir) = bags() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for (i, bag) in BAGS.iter().enumerate() {
        let out = tmp.path().join(format!("{i}.jsonl"));
        let run = abstract_bag(&dir.join(bag), &out, &[]);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "{bag}: {stderr}");
        assert!(stderr.contains("scan topic: /scan"), "{bag}: {stderr}");
        assert!(
            stderr.contains("command topic: /cmd_vel"),
            "{bag}: {stderr}"
        );
        assert!(
            stderr.contains("laser mounting: base_laser_link -> base_link"),
            "{bag}: {stderr}"
        );
        let text = std::fs::read_to_string(&out).unwrap();
        let mut counts = [0usize; 5];
        for line in text.lines() {
            let r: serde_json::Value = serde_json::from_str(line).unwrap();
            let a = r["action"].as_str().unwrap();
            let i = ["go_fwd", "go_backward", "turn_left", "turn_right", "stop"]
                .iter()
                .position(|&x| x == a)
                .unwrap();
            counts[i] += 1;
        }
        assert_eq!(counts, LABELS[i], "{bag}: labels (the book's table)");
        eprintln!("{bag}:\n{stderr}");
        outputs.push(text);
    }
    assert_eq!(outputs[0], outputs[1], "the db3 and MCAP avoider differ");
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn trp_info_reports_topics_counts_and_the_laser() {
    let Some(dir) = bags() else { return };
    for (bag, storage, scans) in [
        ("ros2/obstacle-avoider", "sqlite3", 153),
        (
            "ros2/obstacle-avoider-mcap/obstacle-avoider-mcap.mcap",
            "mcap",
            153,
        ),
        ("ros1/test_drive.bag", "rosbag v2.0", 60),
    ] {
        let run = trp(&["info", dir.join(bag).to_str().unwrap()]);
        let out = String::from_utf8_lossy(&run.stdout);
        assert!(
            run.status.success(),
            "{bag}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        assert!(
            out.contains(&format!("Storage id:        {storage}")),
            "{out}"
        );
        assert!(out.contains("Topic: /scan "), "{out}");
        assert!(
            out.contains(&format!(
                "Laser /scan (frame base_laser_link): {scans} scans, 361 beams, field of view 360.0 deg (-180.0 to 180.0 deg, 1.00 deg steps), ranges 0.02-5.00 m declared"
            )),
            "{out}"
        );
    }
    let run = trp(&["info", dir.join("ros2/obstacle-avoider").to_str().unwrap()]);
    let out = String::from_utf8_lossy(&run.stdout);
    assert!(out.contains("Duration:          32.448 s"), "{out}");
    assert!(out.contains("Not read:          485 messages of 3 types (neato2_interfaces/msg/Accel: 166, neato2_interfaces/msg/Bump: 166, sensor_msgs/msg/PointCloud2: 153)"), "{out}");
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn ros1_chunks_compressed_with_bz2_and_lz4_read_the_same() {
    let Some(dir) = bags() else { return };
    let original = dir.join("ros1/test_drive.bag");
    let bytes = std::fs::read(&original).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let plain = raw::read(&Bag::open(&original).unwrap(), &BagOptions::default()).unwrap();
    for compression in ["bz2", "lz4"] {
        let packed = ros1::recompress(&bytes, compression).unwrap();
        assert_ne!(packed, bytes);
        let path = tmp.path().join(format!("{compression}.bag"));
        std::fs::write(&path, packed).unwrap();
        let read = raw::read(&Bag::open(&path).unwrap(), &BagOptions::default()).unwrap();
        assert_eq!(read.records, plain.records, "{compression}");
        assert_eq!(read.topics, plain.topics, "{compression}");
    }
}

/// The CDR bytes of message `index` of `topic` in a db3 file.
fn db3_message(db: &rusqlite::Connection, topic: &str, index: u64) -> (i64, Vec<u8>) {
    db.query_row(
        "SELECT m.id, m.data FROM messages m JOIN topics t ON m.topic_id = t.id \
         WHERE t.name = ?1 ORDER BY m.timestamp, m.id LIMIT 1 OFFSET ?2",
        rusqlite::params![topic, index as i64],
        |r| Ok((r.get(0)?, r.get(1)?)),
    )
    .unwrap()
}

fn copy_db3(dir: &Path, tmp: &Path, name: &str) -> PathBuf {
    let to = tmp.join(name);
    std::fs::copy(
        dir.join("ros2/obstacle-avoider/obstacle-avoider_0.db3"),
        &to,
    )
    .unwrap();
    let mut perms = std::fs::metadata(&to).unwrap().permissions();
    #[allow(clippy::permissions_set_readonly_false)]
    perms.set_readonly(false);
    std::fs::set_permissions(&to, perms).unwrap();
    to
}

/// `trp abstract` fails (exit 1) with a message holding every one of `needles`.
fn fails_naming(path: &Path, needles: &[&str]) {
    let out = path.with_extension("jsonl");
    let run = abstract_bag(path, &out, &[]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{}: {stderr}", path.display());
    assert!(!stderr.contains("panicked"), "{stderr}");
    for n in needles {
        assert!(
            stderr.contains(n),
            "{}: no {n:?} in {stderr}",
            path.display()
        );
    }
    assert!(!out.exists(), "no output is left behind");
    eprintln!("{stderr}");
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn hostile_bags_are_errors_naming_file_topic_and_message() {
    let Some(dir) = bags() else { return };
    let tmp = tempfile::tempdir().unwrap();

    // A truncated MCAP file.
    let mcap =
        std::fs::read(dir.join("ros2/obstacle-avoider-mcap/obstacle-avoider-mcap.mcap")).unwrap();
    let cut = tmp.path().join("truncated.mcap");
    std::fs::write(&cut, &mcap[..mcap.len() * 3 / 5]).unwrap();
    fails_naming(
        &cut,
        &["truncated.mcap", "mcap:", "after topic /", "message "],
    );

    // A LaserScan claiming 10^9 beams: the length of `ranges` of /scan message 5.
    let beams = copy_db3(&dir, tmp.path(), "beams.db3");
    {
        let db = rusqlite::Connection::open(&beams).unwrap();
        let (id, mut data) = db3_message(&db, "/scan", 5);
        // header: 4 encapsulation + 8 stamp, then frame_id (u32 length + bytes), padding to 4,
        // then 7 float32 before the ranges' length.
        let flen = u32::from_le_bytes(data[12..16].try_into().unwrap()) as usize;
        let at = (16 + flen).div_ceil(4) * 4 + 28;
        data[at..at + 4].copy_from_slice(&1_000_000_000u32.to_le_bytes());
        db.execute(
            "UPDATE messages SET data = ?1 WHERE id = ?2",
            rusqlite::params![data, id],
        )
        .unwrap();
    }
    fails_naming(
        &beams,
        &[
            "beams.db3",
            "topic /scan, message 5",
            "field 'ranges'",
            "1000000000 elements",
        ],
    );

    // CDR string lengths claiming more data than exists: /odom message 3's child_frame_id.
    let lengths = copy_db3(&dir, tmp.path(), "lengths.db3");
    {
        let db = rusqlite::Connection::open(&lengths).unwrap();
        let (id, mut data) = db3_message(&db, "/odom", 3);
        let flen = u32::from_le_bytes(data[12..16].try_into().unwrap()) as usize;
        let at = (16 + flen).div_ceil(4) * 4;
        data[at..at + 4].copy_from_slice(&0x7fff_ffffu32.to_le_bytes());
        db.execute(
            "UPDATE messages SET data = ?1 WHERE id = ?2",
            rusqlite::params![data, id],
        )
        .unwrap();
    }
    fails_naming(
        &lengths,
        &[
            "lengths.db3",
            "topic /odom, message 3",
            "field 'child_frame_id'",
            "remain",
        ],
    );

    // A bag with no laser topic.
    let nolaser = copy_db3(&dir, tmp.path(), "nolaser.db3");
    {
        let db = rusqlite::Connection::open(&nolaser).unwrap();
        db.execute_batch(
            "DELETE FROM messages WHERE topic_id IN \
               (SELECT id FROM topics WHERE type = 'sensor_msgs/msg/LaserScan'); \
             DELETE FROM topics WHERE type = 'sensor_msgs/msg/LaserScan';",
        )
        .unwrap();
    }
    fails_naming(
        &nolaser,
        &[
            "nolaser.db3",
            "no sensor_msgs/LaserScan topic",
            "/odom (nav_msgs/msg/Odometry)",
        ],
    );

    // A corrupt SQLite page: a page of the messages table overwritten.
    let corrupt = copy_db3(&dir, tmp.path(), "corrupt.db3");
    {
        let mut bytes = std::fs::read(&corrupt).unwrap();
        let page = u16::from_be_bytes([bytes[16], bytes[17]]) as usize;
        let at = (bytes.len() / page / 2) * page;
        bytes[at..at + page].fill(0xA5);
        std::fs::write(&corrupt, bytes).unwrap();
    }
    fails_naming(
        &corrupt,
        &["corrupt.db3", "sqlite:", "after topic /", "message "],
    );
}

/// How many of `trp tick`'s decisions over `states` agree with the labels.
fn agreement(program: &Path, states: &Path) -> (usize, usize) {
    let out = trp(&[
        "tick",
        "--trp",
        "wander",
        "--states",
        states.to_str().unwrap(),
        program.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let agree = lines.iter().filter(|l| l["agrees"] == true).count();
    (agree, lines.len())
}

/// The obstacle avoider learned into a wander from its first 70% of scans and tested on the
/// last 30% (`--range`), the figures of the book's table; the two parts make the whole.
#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn the_avoider_learns_into_a_wander_from_its_first_70_percent() {
    let Some(dir) = bags() else { return };
    let bag = dir.join("ros2/obstacle-avoider");
    let tmp = tempfile::tempdir().unwrap();
    let (whole, first, last) = (
        tmp.path().join("whole.jsonl"),
        tmp.path().join("learn.jsonl"),
        tmp.path().join("test.jsonl"),
    );
    for (out, range) in [
        (&whole, None),
        (&first, Some("0..70%")),
        (&last, Some("70%..")),
    ] {
        let extra: Vec<&str> = range.map(|r| vec!["--range", r]).unwrap_or_default();
        let run = abstract_bag(&bag, out, &extra);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
    let text = |p: &Path| std::fs::read_to_string(p).unwrap();
    assert_eq!(text(&first) + &text(&last), text(&whole));
    assert_eq!(text(&first).lines().count(), 107);

    let learned = tmp.path().join("learned.trp");
    let run = trp(&[
        "learn",
        "tests/data/rosbag-wander.trp",
        "--examples",
        first.to_str().unwrap(),
        "-o",
        learned.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let program = text(&learned);
    assert!(
        program.contains("turn_left :- closest_obst(S, _, _, A), A <= -1.16 rad."),
        "{program}"
    );
    assert_eq!(agreement(&learned, &first), (52, 107));
    assert_eq!(agreement(&learned, &last), (23, 46));
    let hand = crate::support::root().join("examples/nav/wander.trp");
    assert_eq!(agreement(&hand, &first), (26, 107));
    assert_eq!(agreement(&hand, &last), (9, 46));
    // The paper's bias with `rear` is refused: it holds in no scan here.
    let refused = trp(&[
        "learn",
        "examples/nav/wander.trp",
        "--examples",
        first.to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&refused.stderr).contains("body `rear` holds in no example"));
}
