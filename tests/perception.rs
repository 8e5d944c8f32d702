//! End-to-end tests of perception and traces: `trp abstract` and `trp render` on the corrupted
//! input corpus (tests/data/perception), on traces written by the streaming writer, and on the
//! real CARMEN logs.

use crate::support::{real_data, root, trp};
use std::io::Write;
use std::path::{Path, PathBuf};
use trp_learn::trace::{JsonlRecord, RawTraceWriter};
use trp_runtime::trace::{Odom, RawRecord, TraceRecord};
use trp_runtime::{Action, LandmarkKind, Pose, Scan};

fn corpus(name: &str) -> String {
    format!("tests/data/perception/{name}")
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Every corrupted input gives a clear error naming file, line and field, and exit 1.
#[test]
fn each_corrupted_input_is_a_clear_error() {
    let cases: &[(&str, &str)] = &[
        (
            "cut_short.log.gz",
            "cut_short.log.gz: the compressed stream is cut short (truncated .gz file)",
        ),
        (
            "corrupt.log.gz",
            "corrupt.log.gz: the compressed stream is corrupt",
        ),
        (
            "gzip_twice.log.gz",
            "gzip_twice.log.gz: the file is compressed twice",
        ),
        (
            "bad_time.log",
            "bad_time.log:5: field 'FLASER.ipc_timestamp': 1e308 s is out of line with the scans \
             before and after it (line 4: 10.5 s; line 6: 11 s)",
        ),
        (
            "bad_param.log",
            "bad_param.log:2: field 'PARAM.robot_front_laser_max': expected the no-return range \
             of FLASER scans, a number of metres above 0.02, found \"abc\"",
        ),
        ("empty.jsonl", "empty.jsonl: the file is empty"),
        ("empty.log", "empty.log: the file is empty"),
        (
            "nan_inf.jsonl",
            "nan_inf.jsonl:2: field 'scan.ranges[1]': expected a number, found \"NaN\"",
        ),
        (
            "non_numeric.jsonl",
            "non_numeric.jsonl:2: field 'scan.ranges[17]': invalid type: string \"abc\", expected a number",
        ),
        (
            "non_numeric.log",
            "non_numeric.log:2: field 'FLASER.ranges[17]': expected a number, found \"abc\"",
        ),
        ("non_utf8.jsonl", "non_utf8.jsonl:2: not valid UTF-8"),
        ("non_utf8.log", "non_utf8.log:2: not valid UTF-8"),
        (
            "truncated_last_line.jsonl",
            "truncated_last_line.jsonl:3: field 'scan.ranges': truncated last line",
        ),
        (
            "truncated_middle_line.jsonl",
            "truncated_middle_line.jsonl:2: field 'scan.ranges': the record ends early",
        ),
        (
            "wrong_beam_count.log",
            "wrong_beam_count.log:2: field 'FLASER.num_readings': says 180 readings, so the line should have 190 fields",
        ),
    ];
    for (file, want) in cases {
        let out = trp(&["abstract", &corpus(file), "-o", "-"]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{file}: {err}");
        assert!(err.contains(want), "{file}: want {want:?} in\n{err}");
        assert!(!err.contains("panicked"), "{file}: {err}");
    }
}

/// With `--skip-bad` the bad records are skipped and counted, the good ones kept.
#[test]
fn skip_bad_counts_what_it_skips() {
    let cases: &[(&str, u64, u64)] = &[
        ("nan_inf.jsonl", 1, 2),
        ("non_numeric.jsonl", 2, 1),
        ("non_numeric.log", 2, 2),
        ("non_utf8.jsonl", 1, 1),
        ("non_utf8.log", 2, 1),
        ("truncated_last_line.jsonl", 2, 1),
        ("truncated_middle_line.jsonl", 2, 1),
        ("wrong_beam_count.log", 2, 2),
        ("bad_time.log", 7, 1),
        ("bad_param.log", 2, 1),
    ];
    for &(file, records, skipped) in cases {
        let out = trp(&["abstract", &corpus(file), "-o", "-", "--skip-bad"]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(0), "{file}: {err}");
        let unit = if skipped == 1 { "record" } else { "records" };
        assert!(
            err.contains(&format!("warning: skipped {skipped} bad {unit}")),
            "{file}: {err}"
        );
        let written = String::from_utf8_lossy(&out.stdout).lines().count() as u64;
        assert_eq!(written, records, "{file}: {err}");
    }
}

/// A UTF-8 byte order mark at the start of a raw trace or a CARMEN log is dropped: the input
/// reads as the same file without it (not as a CARMEN log of unknown lines).
#[test]
fn a_byte_order_mark_is_ignored() {
    for (bom, plain) in [("bom.jsonl", "good.jsonl"), ("bom.log", "good.log")] {
        let with = trp(&["abstract", &corpus(bom), "-o", "-"]);
        assert_eq!(with.status.code(), Some(0), "{bom}: {}", stderr(&with));
        let without = trp(&["abstract", &corpus(plain), "-o", "-"]);
        assert_eq!(
            without.status.code(),
            Some(0),
            "{plain}: {}",
            stderr(&without)
        );
        assert_eq!(
            String::from_utf8_lossy(&with.stdout),
            String::from_utf8_lossy(&without.stdout),
            "{bom}"
        );
        assert_eq!(String::from_utf8_lossy(&with.stdout).lines().count(), 3);
    }
    let out = trp(&["render", &corpus("bom.jsonl"), "-o", "-"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

/// A high-level trace given to `trp abstract` is named as such at its first record, not
/// reported as a raw record missing `pose`, and reading stops there (with `--skip-bad` too).
#[test]
fn a_high_level_trace_is_already_abstracted() {
    for extra in [None, Some("--skip-bad")] {
        let mut args = vec![
            "abstract",
            "tests/data/perception/high_level.jsonl",
            "-o",
            "-",
        ];
        args.extend(extra);
        let out = trp(&args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(
            err.contains(
                "high_level.jsonl:1: this is a high-level trace (records with `state`), \
                 already abstracted"
            ),
            "{err}"
        );
        assert!(!err.contains("missing field"), "{err}");
        assert!(!err.contains("--skip-bad"), "{err}");
        assert!(out.stdout.is_empty());
    }
}

/// One corrupted scan timestamp (1e308) costs that scan, not the labels of the whole log: the
/// other scans keep their times and their motion (0.4 m/s, so go_fwd).
#[test]
fn one_bad_timestamp_does_not_relabel_the_log() {
    let out = trp(&["abstract", &corpus("bad_time.log"), "-o", "-", "--skip-bad"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        err.contains("bad_time.log:5: field 'FLASER.ipc_timestamp'"),
        "{err}"
    );
    assert!(!err.contains("kept the previous time"), "{err}");
    let records = high_level(&out.stdout);
    let times: Vec<f64> = records.iter().map(|r| r.t).collect();
    assert_eq!(times, [0.0, 0.25, 0.5, 1.0, 1.25, 1.5, 1.75]);
    assert!(
        records.iter().all(|r| r.action == Action::GoFwd),
        "{:?}",
        records.iter().map(|r| r.action).collect::<Vec<_>>()
    );
}

/// A jump of the clock that the scans after it confirm (two logs run together) is kept, and
/// noted.
#[test]
fn a_confirmed_jump_of_the_clock_is_kept_and_noted() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("two_runs.log");
    let ranges = vec!["1.5"; 180].join(" ");
    let mut text = String::new();
    // Eight scans from t = 5000 s, then eight from t = 20 s (the second log's clock).
    for (i, start) in [(0, 5000.0), (8, 20.0)]
        .into_iter()
        .flat_map(|(i0, t0)| (0..8).map(move |k| (i0 + k, t0 + 0.25 * k as f64)))
    {
        let x = 0.1 * i as f64;
        text += &format!("FLASER 180 {ranges} {x} 0 0 {x} 0 0 {start} h {start}\n");
    }
    std::fs::write(&path, text).expect("write");
    let out = trp(&["abstract", &path.to_string_lossy(), "-o", "-"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.contains("note: the clock jumped 1 time"), "{err}");
    assert_eq!(high_level(&out.stdout).len(), 16);
}

/// Readings that are NaN/inf in a CARMEN log, or null in a raw trace, are invalid readings,
/// not bad records.
#[test]
fn invalid_readings_are_not_errors() {
    for (file, records) in [("nan_inf.log", 3), ("null_readings.jsonl", 2)] {
        let out = trp(&["abstract", &corpus(file), "-o", "-"]);
        assert_eq!(out.status.code(), Some(0), "{file}: {}", stderr(&out));
        assert_eq!(
            String::from_utf8_lossy(&out.stdout).lines().count(),
            records
        );
    }
}

/// A file of one enormous line is reported, not read into memory; the next line is still read.
#[test]
fn an_enormous_line_is_reported_and_skipped() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("huge.log");
    let mut file = std::io::BufWriter::new(std::fs::File::create(&path).expect("create"));
    file.write_all(b"FLASER 180 ").expect("write");
    let chunk = "1.5 ".repeat(1 << 16);
    // 65 MiB: just over the 64 MiB cap.
    for _ in 0..(65 << 20) / chunk.len() {
        file.write_all(chunk.as_bytes()).expect("write");
    }
    file.write_all(b"\n").expect("write");
    let ranges = vec!["1.5"; 180].join(" ");
    writeln!(file, "FLASER 180 {ranges} 0 0 0 0 0 0 1.0 h 1.0").expect("write");
    drop(file);
    let path = path.to_string_lossy().into_owned();
    let out = trp(&["abstract", &path, "-o", "-"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("huge.log:1: line of "), "{err}");
    assert!(err.contains("bytes is longer than the limit"), "{err}");
    let out = trp(&["abstract", &path, "-o", "-", "--skip-bad"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 1);
}

/// A corridor-like raw trace written with the streaming writer: two walls 1 m either side.
fn write_corridor_trace(path: &Path, ticks: usize, action: Option<Action>) {
    let mut w = RawTraceWriter::create(path).expect("create trace");
    for i in 0..ticks {
        let ranges = (0..181)
            .map(|b| {
                let a = (-90.0 + b as f64).to_radians();
                let s = a.sin().abs();
                if s < 1e-9 {
                    f64::INFINITY
                } else {
                    (1.0 / s).min(8.0)
                }
            })
            .collect();
        w.write(&RawRecord {
            t: i as f64 * 0.1,
            pose: Pose {
                x: 0.05 * i as f64,
                y: 0.0,
                theta: 0.0,
            },
            odom: Odom { v: 0.5, w: 0.0 },
            scan: Scan {
                angle_min: -std::f64::consts::FRAC_PI_2,
                angle_increment: 1f64.to_radians(),
                range_min: 0.02,
                range_max: 8.0,
                ranges,
            },
            sonar: Some(vec![3.0; 8]),
            goal: None,
            action,
        })
        .expect("write record");
    }
}

fn high_level(stdout: &[u8]) -> Vec<TraceRecord> {
    String::from_utf8_lossy(stdout)
        .lines()
        .map(|l| TraceRecord::parse_line(l).expect("a high-level record"))
        .collect()
}

#[test]
fn a_written_raw_trace_abstracts_to_walls_and_labels() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("corridor.jsonl");
    write_corridor_trace(&path, 30, Some(Action::TurnLeft));
    let p = path.to_string_lossy();
    let out = trp(&["abstract", &p, "-o", "-", "--goal", "5,-1.5"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let records = high_level(&out.stdout);
    assert_eq!(records.len(), 30);
    for r in &records {
        // The recorded action wins; the two side walls are found, 1 m away.
        assert_eq!(r.action, Action::TurnLeft);
        assert_eq!(r.state.goal.map(|g| (g.x, g.y)), Some((5.0, -1.5)));
        assert!(!r.state.rear);
        let walls: Vec<_> = r
            .state
            .landmarks
            .iter()
            .filter(|l| l.kind == LandmarkKind::Wall)
            .collect();
        assert_eq!(walls.len(), 2, "{:?}", r.state.landmarks);
        assert!(
            walls.iter().all(|w| (w.dist - 1.0).abs() < 0.05),
            "{walls:?}"
        );
    }
    let out = trp(&["abstract", &p, "-o", "-", "--relabel"]);
    assert!(high_level(&out.stdout)
        .iter()
        .all(|r| r.action == Action::GoFwd));
    let out = trp(&[
        "abstract",
        &p,
        "-o",
        "-",
        "--relabel",
        "--v-threshold",
        "0.6",
    ]);
    assert!(high_level(&out.stdout)
        .iter()
        .all(|r| r.action == Action::Stop));
}

#[test]
fn bad_options_are_refused() {
    let good = corpus("good.jsonl");
    for (args, want) in [
        (vec!["--window=-1"], "--window must be a finite number >= 0"),
        (
            vec!["--v-threshold", "NaN"],
            "--v-threshold must be a finite number",
        ),
        (vec!["--goal", "1;2"], "expected X,Y"),
    ] {
        let mut all = vec!["abstract", good.as_str(), "-o", "-"];
        all.extend(args);
        let out = trp(&all);
        assert_ne!(out.status.code(), Some(0));
        assert!(stderr(&out).contains(want), "{}", stderr(&out));
    }
}

/// Devices and directories are refused, not read forever.
#[test]
fn only_regular_files_are_read() {
    for path in ["/dev/zero", "tests/data/perception"] {
        let out = trp(&["abstract", path, "-o", "-"]);
        assert_eq!(out.status.code(), Some(1), "{path}");
        assert!(
            stderr(&out).contains("not a regular file"),
            "{}",
            stderr(&out)
        );
    }
}

/// Writing the output over the input would destroy it: refused, the input left alone.
#[test]
fn the_output_cannot_be_the_input() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("t.jsonl");
    std::fs::copy(root().join(corpus("good.jsonl")), &path).expect("copy");
    let before = std::fs::read(&path).expect("read");
    let p = path.to_string_lossy();
    let out = trp(&["abstract", &p, "-o", &p]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("is the input"), "{}", stderr(&out));
    assert_eq!(std::fs::read(&path).expect("read"), before);
}

#[test]
fn render_draws_a_tick_and_a_path() {
    let dir = tempfile::tempdir().expect("tempdir");
    let raw = dir.path().join("corridor.jsonl");
    write_corridor_trace(&raw, 30, None);
    let raw = raw.to_string_lossy().into_owned();
    let tick = dir.path().join("tick.svg").to_string_lossy().into_owned();
    let out = trp(&["render", &raw, "--tick", "3", "-o", &tick]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let svg = std::fs::read_to_string(&tick).expect("svg");
    assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
    assert!(svg.contains("tick 3, t = 0.30 s"), "{svg}");
    for label in [
        "left discontinuity",
        "right discontinuity",
        "corner",
        "wall",
    ] {
        assert!(svg.contains(label), "legend lacks {label}");
    }
    // One dot per beam that returns (range under 8 m), plus the legend's dot.
    let returns = (0..181)
        .filter(|b| (-90.0 + *b as f64).to_radians().sin().abs() > 1.0 / 8.0)
        .count();
    assert_eq!(svg.matches(r##"fill="#9e9e9e""##).count(), returns + 1);

    let out = trp(&["render", &raw, "--tick", "30", "-o", &tick]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("no tick 30: the trace has 30 ticks (0 to 29)"));

    // The high-level trace draws the path with its landmarks.
    let hl = dir.path().join("hl.jsonl").to_string_lossy().into_owned();
    let out = trp(&["abstract", &raw, "-o", &hl]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let out = trp(&["render", &hl, "--every", "5", "-o", "-"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let svg = String::from_utf8_lossy(&out.stdout);
    assert!(svg.contains("<polyline"), "{svg}");
    assert!(svg.contains("30 ticks over 2.9 s"), "{svg}");
}

fn real_log(name: &str) -> Option<PathBuf> {
    Some(real_data()?.join("logs").join(name))
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn the_real_logs_abstract_without_error() {
    for (name, scans) in [
        ("freiburg-079-corrected.log.gz", 4791),
        ("intel-corrected.log.gz", 910),
        ("aces-corrected.log.gz", 440),
        ("csail-robotlaser1.log.gz", 686),
    ] {
        let Some(log) = real_log(name) else {
            return;
        };
        let out = trp(&["abstract", &log.to_string_lossy(), "-o", "-"]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(0), "{name}: {err}");
        assert!(err.contains(&format!("{scans} records")), "{name}: {err}");
        let records = high_level(&out.stdout);
        assert_eq!(records.len(), scans);
        assert!(records.iter().all(|r| !r.state.landmarks.is_empty()));
    }
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn freiburg_079_renders_as_a_building() {
    let Some(log) = real_log("freiburg-079-corrected.log.gz") else {
        return;
    };
    let out = trp(&[
        "render",
        &log.to_string_lossy(),
        "--every",
        "100",
        "-o",
        "-",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let svg = String::from_utf8_lossy(&out.stdout);
    assert!(svg.contains("4791 ticks over 1061"));
    assert!(
        svg.matches("<polygon").count() > 1000,
        "landmarks are drawn"
    );
}

/// The synthetic corridor log (a 2 m corridor, a box ahead on the left, the corridor's end
/// 6 m ahead) abstracted, one line per landmark: the golden that a reviewer reads. The
/// obstacles are the clusters no paper landmark covers: pieces of the corridor's end beside
/// the wall fitted there, and at 0.50 s the box's nearest point (its edges are the two
/// discontinuities).
#[test]
fn the_corridor_log_abstracts_to_the_expected_landmarks() {
    let out = trp(&["abstract", &corpus("corridor.log"), "-o", "-"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let mut listing = String::new();
    for r in high_level(&out.stdout) {
        listing += &format!("t={:.2} {} rear={}\n", r.t, r.action, r.state.rear);
        for l in &r.state.landmarks {
            listing += &format!(
                "  {:<8} {:5.2} m {:6.1} deg attr {:4.2}\n",
                l.kind.name(),
                l.dist,
                l.angle.to_degrees(),
                l.attr
            );
        }
    }
    insta::assert_snapshot!(listing, @r"
    t=0.00 go_fwd rear=false
      left      3.01 m    4.0 deg attr 3.00
      right     3.06 m   11.0 deg attr 1.75
      wall      1.00 m  -90.0 deg attr 3.27
      wall      6.00 m    0.0 deg attr 1.26
      wall      1.00 m   90.0 deg attr 3.27
      obstacle  5.24 m  -11.0 deg attr 0.00
      obstacle  5.76 m  -10.0 deg attr 1.35
    t=0.25 go_fwd rear=false
      left      2.88 m    4.0 deg attr 3.00
      right     2.93 m   11.0 deg attr 1.88
      wall      1.00 m  -90.0 deg attr 3.27
      wall      5.88 m   -0.0 deg attr 1.24
      wall      1.00 m   90.0 deg attr 3.27
      obstacle  5.24 m  -11.0 deg attr 0.00
      obstacle  5.76 m  -10.0 deg attr 1.32
    t=0.50 go_fwd rear=false
      left      2.87 m    4.0 deg attr 2.89
      right     2.81 m   12.0 deg attr 1.63
      wall      1.00 m  -90.0 deg attr 3.27
      wall      5.75 m    0.0 deg attr 1.21
      wall      1.00 m   90.0 deg attr 3.27
      obstacle  5.24 m  -11.0 deg attr 0.00
      obstacle  2.76 m    5.0 deg attr 0.40
    ");
}

// ---------------------------------------------------------------------------------------------
// Perception checks: nothing the laser sees is invisible to the program, and moving landmarks.

/// How the nearest landmark compares with the nearest valid reading over many scans.
#[derive(Debug, Default)]
struct NearestStats {
    scans: u64,
    /// Largest `closest_obst` distance minus the nearest reading (the landmark farther), metres.
    farther: f64,
    /// Smallest difference (the landmark nearer than any reading when negative), metres.
    nearer: f64,
    /// Where the largest `farther` was seen.
    worst: String,
}

impl NearestStats {
    fn add(&mut self, scan: &Scan, landmarks: &[trp_runtime::Landmark], at: impl Fn() -> String) {
        let reading = (0..scan.ranges.len())
            .filter(|&i| scan.is_valid(i) && scan.ranges[i] > 0.0)
            .map(|i| scan.ranges[i])
            .fold(f64::INFINITY, f64::min);
        if !reading.is_finite() {
            return;
        }
        self.scans += 1;
        let state = trp_runtime::State {
            landmarks: landmarks.to_vec(),
            ..Default::default()
        };
        let nearest = trp_runtime::nav::closest_obst(&state).map_or(f64::INFINITY, |(_, d, _)| d);
        let diff = nearest - reading;
        if diff > self.farther || self.scans == 1 {
            self.farther = self.farther.max(diff);
            self.worst = at();
        }
        self.nearer = self.nearer.min(diff);
    }

    /// The check: in no scan is the nearest landmark farther than the nearest reading by more
    /// than 0.05 m. (It may be nearer: the paper's corners are where two fitted lines meet,
    /// which for a corner pointing at the robot lies in front of its readings; the figure is
    /// printed.)
    fn check(&self, source: &str) {
        eprintln!(
            "{source}: {} scans; nearest landmark minus nearest reading: worst {:+.4} m \
             (farther, at {}), {:+.4} m (nearer)",
            self.scans, self.farther, self.worst, self.nearer
        );
        assert!(self.scans > 0, "{source}: no scans");
        assert!(
            self.farther <= 0.05,
            "{source}: the nearest landmark is {:+.4} m farther than the nearest reading \
             (at {})",
            self.farther,
            self.worst
        );
    }
}

/// Over every scan of the real FR079 log, abstracted as `trp abstract` does (with its moving
/// landmarks), the nearest landmark is within 0.05 m of the nearest valid reading.
#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn fr079_nearest_landmark_is_the_nearest_reading() {
    let Some(log) = real_log("freiburg-079-corrected.log.gz") else {
        return;
    };
    let records = trp_learn::source::open(
        &log,
        trp_learn::source::Format::Auto,
        trp_learn::carmen::CarmenOptions::default(),
        None,
    )
    .expect("open FR079");
    let mut abstractor =
        trp_learn::abstraction::Abstractor::new(trp_learn::abstraction::AbstractOptions::default());
    let mut stats = NearestStats::default();
    let mut moving = 0u64;
    for record in records {
        let (line, raw) = record.expect("FR079 reads without error");
        let state = abstractor.state_of(&raw);
        moving += state
            .landmarks
            .iter()
            .filter(|l| l.kind == LandmarkKind::Moving)
            .count() as u64;
        stats.add(&raw.scan, &state.landmarks, || format!("line {line}"));
    }
    assert_eq!(stats.scans, 4791);
    eprintln!("FR079: {moving} moving landmarks in {} scans", stats.scans);
    stats.check("FR079");
}

/// The test worlds of the manifest (a world needing real data only when it is there) and the
/// real maps, as paths.
fn test_worlds() -> Vec<PathBuf> {
    let text = std::fs::read_to_string(root().join("examples/worlds/manifest.json"))
        .expect("read manifest");
    let manifest: serde_json::Value = serde_json::from_str(&text).expect("manifest is JSON");
    let data = real_data();
    let mut worlds: Vec<PathBuf> = manifest["worlds"]
        .as_array()
        .expect("worlds")
        .iter()
        .filter(|w| w["split"] == "test")
        .filter(|w| w["real_data"] != true || data.is_some())
        .map(|w| {
            root()
                .join("examples/worlds")
                .join(w["file"].as_str().expect("file"))
        })
        .collect();
    if let Some(data) = data {
        for map in ["willow-full.yaml", "stage_autolab.yaml", "stage_cave.yaml"] {
            worlds.push(data.join("maps").join(map));
        }
    }
    worlds
}

/// What one simulated scan holds, with the ground truth to judge it.
struct Tick<'a> {
    sim: &'a trp_sim::Sim,
    state: &'a trp_runtime::State,
}

/// Drive `skill`'s teacher through `world` for `scans` ticks in all (episodes of at most
/// `episode_ticks`, seeded), calling `each` on every tick with the state a program sees.
fn drive(
    world: &Path,
    skill: trp_sim::Skill,
    scans: u64,
    episode_ticks: u64,
    mut each: impl FnMut(&Tick<'_>),
) {
    use std::sync::Arc;
    let w = Arc::new(trp_sim::World::load(world).expect("load world"));
    let mut done = 0;
    let mut perception = trp_sim::Perception::with_landmarks();
    for episode in 0.. {
        let mut rng = trp_sim::rng::episode_rng(79, episode);
        let (start, goal) = trp_sim::episode::setup(&w, skill, None, None, &mut rng)
            .unwrap_or_else(|e| panic!("{}: {e}", world.display()));
        let mut sim = trp_sim::Sim::new(Arc::clone(&w), start, goal, &mut rng);
        let mut teacher = trp_sim::demonstrator(
            skill,
            trp_sim::WanderStyle::Cautious,
            trp_sim::rng::split(&mut rng),
        );
        for _ in 0..episode_ticks {
            let state = perception.state(&sim);
            each(&Tick {
                sim: &sim,
                state: &state,
            });
            done += 1;
            if done >= scans {
                return;
            }
            teacher.observe(&sim);
            let action = teacher.tick(&state).action;
            if action == Action::Nil {
                break;
            }
            sim.step(action);
        }
    }
}

fn nearest_on_simulated_worlds(scans_per_world: u64) {
    for world in test_worlds() {
        let name = world
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        let mut stats = NearestStats::default();
        drive(
            &world,
            trp_sim::Skill::Wander,
            scans_per_world,
            500,
            |tick| {
                stats.add(tick.sim.scan(), &tick.state.landmarks, || {
                    let p = tick.sim.pose();
                    format!("tick {} at ({:.2}, {:.2})", tick.sim.tick(), p.x, p.y)
                })
            },
        );
        stats.check(&name);
    }
}

/// On every test world and real map, over scans of the wander teacher's episodes, the nearest
/// landmark is within 0.05 m of the nearest valid reading. 120 scans a world here; the
/// 10,000 of the issue's check run in `..._10000_scans` (`cargo test --release -- --ignored`).
#[test]
fn simulated_nearest_landmark_is_the_nearest_reading() {
    nearest_on_simulated_worlds(120);
}

#[test]
#[ignore = "10,000 scans a world: run in release with --ignored"]
fn simulated_nearest_landmark_is_the_nearest_reading_10000_scans() {
    nearest_on_simulated_worlds(10_000);
}

/// Counts of the moving-landmark check over one world.
#[derive(Debug, Default)]
struct MovingStats {
    /// Scans where the leader is visible (3 readings or more on it), and where one of its
    /// landmarks is marked moving.
    leader_visible: u64,
    leader_moving: u64,
    /// Moving landmarks, and those on no mover (a wall or a box marked moving).
    moving: u64,
    false_moving: u64,
    /// Where the first false one was seen.
    first_false: String,
}

impl MovingStats {
    fn add(&mut self, tick: &Tick<'_>) {
        let sim = tick.sim;
        let pose = sim.pose();
        let world_of = |dist: f64, angle: f64| {
            let a = pose.theta + angle;
            (pose.x + dist * a.cos(), pose.y + dist * a.sin())
        };
        // A point on a disc's surface, allowing for the laser's noise.
        let on = |p: (f64, f64), disc: &trp_sim::sim::Mover| {
            let d = (p.0 - disc.pos.x).hypot(p.1 - disc.pos.y);
            d <= disc.spec.radius + 0.1
        };
        if let Some(leader) = sim.leader() {
            let scan = sim.scan();
            let hits = (0..scan.ranges.len())
                .filter(|&i| scan.is_valid(i))
                .filter(|&i| on(world_of(scan.ranges[i], scan.angle(i)), leader))
                .count();
            if hits >= 3 {
                self.leader_visible += 1;
                let marked = tick.state.landmarks.iter().any(|l| {
                    l.kind == LandmarkKind::Moving && on(world_of(l.dist, l.angle), leader)
                });
                self.leader_moving += u64::from(marked);
            }
        }
        for l in &tick.state.landmarks {
            if l.kind != LandmarkKind::Moving {
                continue;
            }
            self.moving += 1;
            let p = world_of(l.dist, l.angle);
            let on_mover = sim.movers().iter().chain(sim.leader()).any(|m| on(p, m));
            if !on_mover {
                self.false_moving += 1;
                if self.first_false.is_empty() {
                    self.first_false = format!(
                        "tick {} robot ({:.2}, {:.2}), landmark at ({:.2}, {:.2})",
                        sim.tick(),
                        pose.x,
                        pose.y,
                        p.0,
                        p.1
                    );
                }
            }
        }
    }
}

/// On every follow world (driven by the follow teacher) and the worlds with people (by the
/// wander teacher), the leader is marked moving in at least 95% of the scans where it is
/// visible, and nothing but a mover is ever marked moving.
#[test]
fn moving_landmarks_are_the_leader_and_people_never_walls() {
    use trp_sim::Skill;
    let dir = root().join("examples/worlds");
    let mut worlds = vec![
        (dir.join("leader_corridor.yaml"), Skill::Follow),
        (dir.join("leader_loop.yaml"), Skill::Follow),
        (dir.join("leader_turns.yaml"), Skill::Follow),
        (dir.join("leader_doors.yaml"), Skill::Follow),
        (dir.join("people_hall.yaml"), Skill::Wander),
        (dir.join("office.yaml"), Skill::Wander),
        (dir.join("warehouse.yaml"), Skill::Wander),
        (dir.join("plaza_people.yaml"), Skill::Wander),
    ];
    if real_data().is_some() {
        worlds.push((dir.join("willow_people.yaml"), Skill::Wander));
    }
    for (world, skill) in worlds {
        let name = world
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        let mut stats = MovingStats::default();
        let scans = if skill == Skill::Follow { 700 } else { 300 };
        drive(&world, skill, scans, 350, |tick| stats.add(tick));
        let share = stats.leader_moving as f64 / stats.leader_visible.max(1) as f64;
        eprintln!(
            "{name}: leader visible in {} scans, marked moving in {} ({:.1}%); {} moving \
             landmarks, {} on no mover{}",
            stats.leader_visible,
            stats.leader_moving,
            100.0 * share,
            stats.moving,
            stats.false_moving,
            if stats.first_false.is_empty() {
                String::new()
            } else {
                format!(" (first: {})", stats.first_false)
            }
        );
        assert_eq!(stats.false_moving, 0, "{name}: {}", stats.first_false);
        if skill == Skill::Follow {
            assert!(stats.leader_visible > 600, "{name}: {stats:?}");
            assert!(share >= 0.95, "{name}: {stats:?}");
        }
    }
}
