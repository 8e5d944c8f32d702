//! The standalone controller's readers (`trp-standalone`) against `trp abstract`'s
//! (`trp-learn`): the same scans, poses and times from FR079's CARMEN log, scan by scan, and
//! the same records (or both a refusal) from every raw-trace line of the test corpus. The
//! standalone reader streams (no look-ahead), so this is what keeps the two in step.

#[allow(dead_code)] // each test crate uses part of the shared helpers
mod support;

use support::repo;
use trp_learn::carmen::{CarmenOptions, CarmenReader};
use trp_learn::trace::JsonlRecord;
use trp_runtime::trace::RawRecord;

#[test]
#[cfg_attr(
    trp_no_real_data,
    ignore = "real data missing: set TRP_REAL_DATA to the data folder (see the book, Testing)"
)]
fn fr079_scans_are_read_as_trp_abstract_reads_them() {
    use std::io::Read;
    let dir = std::env::var_os("TRP_REAL_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| repo().join("../shared/data"));
    if !dir.is_dir() {
        assert!(
            !std::env::var("CI").is_ok_and(|v| v == "true"),
            "real data missing at {} (CI=true)",
            dir.display()
        );
        eprintln!("skipping: real data missing at {}", dir.display());
        return;
    }
    let path = dir.join("logs/freiburg-079-corrected.log.gz");
    let mut text = String::new();
    trp_learn::input::open(&path, None)
        .unwrap()
        .read_to_string(&mut text)
        .unwrap();
    let learned: Vec<RawRecord> = CarmenReader::new(
        text.as_bytes(),
        path.display().to_string(),
        CarmenOptions::default(),
    )
    .map(|r| r.unwrap().1)
    .collect();
    let mut stream = trp_standalone::carmen::Stream::default();
    let streamed: Vec<_> = text
        .lines()
        .filter_map(|l| stream.line(l).unwrap())
        .collect();
    assert_eq!(learned.len(), streamed.len());
    assert!(learned.len() > 4000, "{} scans", learned.len());
    for (i, (a, b)) in learned.iter().zip(&streamed).enumerate() {
        // Compared as text: NaN readings are equal there.
        assert_eq!(
            format!("{:?}", (a.t, a.pose, &a.scan)),
            format!("{:?}", (b.t, b.pose, &b.scan)),
            "scan {i}"
        );
    }
}

#[test]
fn raw_trace_lines_are_read_as_trp_abstract_reads_them() {
    let mut lines = 0;
    let mut refused = 0;
    for sub in ["tests/data/perception", "tests/data/hostile"] {
        let mut files: Vec<_> = std::fs::read_dir(repo().join(sub))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "jsonl"))
            .collect();
        files.sort();
        for file in files {
            let bytes = std::fs::read(&file).unwrap();
            let Ok(text) = String::from_utf8(bytes) else {
                continue; // not UTF-8: refused by both before parsing
            };
            for line in text
                .lines()
                .map(|l| l.trim_start_matches('\u{feff}').trim())
            {
                if line.is_empty() || !line.starts_with('{') {
                    continue;
                }
                lines += 1;
                let a = RawRecord::parse_line(line);
                let b = trp_standalone::raw::parse(line);
                match (a, b) {
                    // Compared as text: a no-return reading is NaN in both.
                    (Ok(a), Ok(b)) => assert_eq!(
                        format!("{:?}", (a.t, a.pose, &a.scan, &a.sonar, a.goal)),
                        format!("{:?}", (b.t, b.pose, &b.scan, &b.sonar, b.goal)),
                        "{}: {line}",
                        file.display()
                    ),
                    (Err(_), Err(_)) => refused += 1,
                    (a, b) => panic!(
                        "{}: trp abstract {:?}, standalone {:?}: {line}",
                        file.display(),
                        a.map(|_| "accepts"),
                        b.map(|_| "accepts")
                    ),
                }
            }
        }
    }
    assert!(
        lines > 20 && refused > 5,
        "{lines} lines, {refused} refused"
    );
}
