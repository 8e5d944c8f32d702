//! The JSON Lines traces keep every float exactly: a raw or a high-level record written by
//! the trace writers and read back by the readers holds the same `f64` bit for bit. The
//! writers print the shortest decimal that identifies each number; reading it back must give
//! that number again, which needs serde_json's correctly rounded parsing (its
//! `float_roundtrip` feature; without it a 17-digit number is at times read an ulp off).

use proptest::prelude::*;
use trp_learn::trace::{JsonlReader, RawTraceWriter, TraceWriter};
use trp_runtime::trace::{Odom, RawRecord, TraceRecord};
use trp_runtime::{Action, Landmark, LandmarkKind, Point, Pose, Scan, State};

/// Any finite float of any magnitude: random bit patterns (most with 17 significant digits,
/// the hardest to read back) and the usual kinds of value.
fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<u64>()
            .prop_map(f64::from_bits)
            .prop_filter("finite", |v| v.is_finite()),
        -1e3f64..1e3,
        0.0f64..1.0,
        Just(0.1 + 0.2),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(f64::MAX),
    ]
}

/// A bearing: within a turn either way, as the readers require.
fn bearing() -> impl Strategy<Value = f64> {
    -std::f64::consts::TAU..std::f64::consts::TAU
}

fn read_back<T: trp_learn::trace::JsonlRecord>(bytes: &[u8]) -> T {
    let mut reader = JsonlReader::<_, T>::new(bytes, "t.jsonl");
    let (_, record) = reader
        .next()
        .expect("one record")
        .unwrap_or_else(|e| panic!("{e}\n{}", String::from_utf8_lossy(bytes)));
    assert!(reader.next().is_none());
    record
}

fn bits(xs: &[f64]) -> Vec<u64> {
    xs.iter().map(|x| x.to_bits()).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn a_raw_records_floats_survive_write_then_read_exactly(
        t in any_f64(),
        xy in (any_f64(), any_f64()),
        theta in bearing(),
        odom in (any_f64(), any_f64()),
        angle_min in bearing(),
        increment in 1e-4f64..0.017,
        range in (0.0f64..0.5, 0.5f64..80.0),
        ranges in proptest::collection::vec(0.0f64..80.0, 1..50),
        sonar in proptest::collection::vec(any_f64(), 0..6),
        goal in (any_f64(), any_f64()),
    ) {
        let record = RawRecord {
            t,
            pose: Pose { x: xy.0, y: xy.1, theta },
            odom: Odom { v: odom.0, w: odom.1 },
            scan: Scan {
                angle_min,
                angle_increment: increment,
                range_min: range.0,
                range_max: range.1,
                ranges,
            },
            sonar: Some(sonar),
            goal: Some(Point { x: goal.0, y: goal.1 }),
            action: Some(Action::GoFwd),
        };
        let mut w = RawTraceWriter::new(Vec::new());
        w.write(&record).unwrap();
        let back: RawRecord = read_back(&w.into_inner());
        let flat = |r: &RawRecord| {
            let mut v = vec![
                r.t, r.pose.x, r.pose.y, r.pose.theta, r.odom.v, r.odom.w,
                r.scan.angle_min, r.scan.angle_increment, r.scan.range_min, r.scan.range_max,
            ];
            v.extend(&r.scan.ranges);
            v.extend(r.sonar.iter().flatten());
            v.extend(r.goal.iter().flat_map(|g| [g.x, g.y]));
            v
        };
        prop_assert_eq!(bits(&flat(&back)), bits(&flat(&record)));
    }

    #[test]
    fn a_high_level_records_floats_survive_write_then_read_exactly(
        t in any_f64(),
        xy in (any_f64(), any_f64()),
        theta in bearing(),
        marks in proptest::collection::vec((0.0f64..50.0, bearing(), 0.0f64..20.0), 0..20),
    ) {
        let record = TraceRecord {
            t,
            state: State {
                robot: Pose { x: xy.0, y: xy.1, theta },
                goal: Some(Point { x: xy.1, y: t }),
                landmarks: marks
                    .iter()
                    .map(|&(dist, angle, attr)| Landmark { dist, angle, attr, kind: LandmarkKind::Wall })
                    .collect(),
                ..Default::default()
            },
            action: Action::TurnLeft,
        };
        let mut w = TraceWriter::new(Vec::new());
        w.write(&record).unwrap();
        let back: TraceRecord = read_back(&w.into_inner());
        let flat = |r: &TraceRecord| {
            let mut v = vec![r.t, r.state.robot.x, r.state.robot.y, r.state.robot.theta];
            v.extend(r.state.goal.iter().flat_map(|g| [g.x, g.y]));
            v.extend(r.state.landmarks.iter().flat_map(|l| [l.dist, l.angle, l.attr]));
            v
        };
        prop_assert_eq!(bits(&flat(&back)), bits(&flat(&record)));
    }
}

/// A number the fast parser reads an ulp off (found by the property above before the
/// feature was on): written as 17 digits, read back as itself.
#[test]
fn a_seventeen_digit_number_reads_back_as_itself() {
    let x = 11.582854671194891_f64;
    let text = serde_json::to_string(&x).unwrap();
    let back: f64 = serde_json::from_str(&text).unwrap();
    assert_eq!(back.to_bits(), x.to_bits(), "{text}");
}
