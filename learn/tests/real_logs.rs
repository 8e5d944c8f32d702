//! The four real CARMEN logs of `../shared/data/logs` parse without error, and abstraction of
//! the Freiburg 079 log gives a plausible action distribution and landmark counts.
//!
//! The data is found through `TRP_REAL_DATA` or `../shared/data` relative to the repository
//! root; with `CI=true` missing data fails the tests, otherwise they are skipped.

use std::path::PathBuf;
use trp_learn::abstraction::{AbstractOptions, Abstractor, Summary};
use trp_learn::carmen::{CarmenOptions, CarmenReader, CarmenStats};
use trp_learn::input;
use trp_runtime::trace::RawRecord;
use trp_runtime::Action;

fn real_logs() -> Option<PathBuf> {
    let dir = std::env::var_os("TRP_REAL_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"));
    if dir.is_dir() {
        return Some(dir.join("logs"));
    }
    assert!(
        !std::env::var("CI").is_ok_and(|v| v == "true"),
        "real data missing at {} (CI=true)",
        dir.display()
    );
    eprintln!("skipping: real data missing at {}", dir.display());
    None
}

fn read_log(name: &str) -> Option<(Vec<RawRecord>, CarmenStats)> {
    let path = real_logs()?.join(name);
    let file = input::open(&path, None).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = CarmenReader::new(file, path.display().to_string(), CarmenOptions::default());
    let records = reader
        .by_ref()
        .map(|r| r.map(|(_, rec)| rec).unwrap_or_else(|e| panic!("{e}")))
        .collect();
    Some((records, reader.stats()))
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn all_four_logs_parse_without_error() {
    for (name, scans, beams) in [
        ("freiburg-079-corrected.log.gz", 4791, 360),
        ("intel-corrected.log.gz", 910, 180),
        ("aces-corrected.log.gz", 440, 180),
        ("csail-robotlaser1.log.gz", 686, 361),
    ] {
        let Some((records, stats)) = read_log(name) else {
            return;
        };
        assert_eq!(records.len(), scans, "{name}: {stats:?}");
        assert!(
            records.iter().all(|r| r.scan.ranges.len() == beams),
            "{name}"
        );
        assert!(
            records.windows(2).all(|p| p[0].t <= p[1].t),
            "{name}: time goes back"
        );
        if stats.odom_lines > 0 {
            // The "-corrected" logs echo one ODOM after every scan.
            assert_eq!(stats.echoed_odom_skipped, stats.scans, "{name}");
        }
        eprintln!("{name}: {stats:?}");
    }
}

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn freiburg_079_abstracts_to_a_plausible_distribution() {
    let Some((records, _)) = read_log("freiburg-079-corrected.log.gz") else {
        return;
    };
    let mut abstractor = Abstractor::new(AbstractOptions::default());
    let mut out = Vec::new();
    for r in &records {
        abstractor.push(r, &mut out);
    }
    abstractor.finish(&mut out);
    let mut summary = Summary::default();
    for r in &out {
        summary.add(r);
    }
    eprintln!("freiburg-079: {summary}");
    assert_eq!(summary.records, 4791);
    // The paper-style target is go_fwd 73%, stop 13%, turn_left 9%, turn_right 5%.
    for (action, target) in [
        (Action::GoFwd, 0.73),
        (Action::Stop, 0.13),
        (Action::TurnLeft, 0.09),
        (Action::TurnRight, 0.05),
    ] {
        let share = summary.share(action);
        assert!(
            (share - target).abs() < 0.06,
            "{action}: {share:.3} vs {target}"
        );
    }
    assert_eq!(
        summary.share(Action::GoBackward),
        0.0,
        "the robot never reverses"
    );
    // The paper's landmarks gave a median of 29 a scan; obstacle landmarks (one per cluster of
    // returns no other landmark represents, at most 16 a scan) bring it to about 45.
    let (median, max) = summary.landmarks_per_scan().expect("records");
    assert!((3.0..=56.0).contains(&median), "median {median}");
    assert!(max <= 120, "max {max}");
}
