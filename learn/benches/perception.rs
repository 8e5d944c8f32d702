//! Perception benchmarks on the real Freiburg 079 log (../shared/data or `TRP_REAL_DATA`):
//!
//! * `extract/fr079`: landmark extraction of one 360-beam scan, cycling over all 4,791 scans,
//!   against `baseline/sum_valid`: one plain pass over the same scans that only sums the valid
//!   ranges (the least any extractor must do).
//! * `perceive/fr079`: the same scans in the log's order through `tracker::Tracker::perceive`
//!   (extraction plus the moving-landmark test against the scan half a second before), with
//!   the records' times and poses.
//! * `abstract/fr079`: the whole log through the CARMEN reader and the abstraction (landmarks,
//!   rear, smoothed labels), from the compressed file to high-level records, in scans/s,
//!   against `read/fr079`: decompressing and parsing the log alone.
//!
//! Without the data the benchmarks print a note and measure nothing.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use std::path::{Path, PathBuf};
use trp_learn::abstraction::{AbstractOptions, Abstractor};
use trp_learn::carmen::{CarmenOptions, CarmenReader};
use trp_learn::input;
use trp_runtime::landmarks::{extract_into, LandmarkParams, Scratch};
use trp_runtime::tracker::Tracker;
use trp_runtime::Scan;

fn fr079() -> Option<PathBuf> {
    let dir = std::env::var_os("TRP_REAL_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"));
    let path = dir.join("logs/freiburg-079-corrected.log.gz");
    if path.is_file() {
        Some(path)
    } else {
        eprintln!("note: {} missing; nothing measured", path.display());
        None
    }
}

fn scans(path: &Path) -> Vec<Scan> {
    records(path).into_iter().map(|r| r.scan).collect()
}

fn records(path: &Path) -> Vec<trp_runtime::trace::RawRecord> {
    let file = input::open(path, None).expect("open FR079");
    CarmenReader::new(file, "fr079", CarmenOptions::default())
        .filter_map(|r| r.ok().map(|(_, rec)| rec))
        .collect()
}

fn extraction(c: &mut Criterion) {
    let Some(path) = fr079() else { return };
    let scans = scans(&path);
    let params = LandmarkParams::default();
    let mut group = c.benchmark_group("perception");
    group.throughput(Throughput::Elements(1));
    let mut i = 0;
    group.bench_function("baseline/sum_valid", |b| {
        b.iter(|| {
            let scan = &scans[i % scans.len()];
            i += 1;
            let sum: f64 = scan
                .ranges
                .iter()
                .filter(|r| r.is_finite() && **r >= scan.range_min && **r < scan.range_max)
                .sum();
            black_box(sum)
        })
    });
    let mut scratch = Scratch::default();
    let mut out = Vec::new();
    let mut i = 0;
    group.bench_function("extract/fr079", |b| {
        b.iter(|| {
            let scan = &scans[i % scans.len()];
            i += 1;
            extract_into(black_box(scan), &params, &mut scratch, &mut out);
            black_box(out.len())
        })
    });
    let records = records(&path);
    let mut tracker = Tracker::default();
    let mut i = 0;
    group.bench_function("perceive/fr079", |b| {
        b.iter(|| {
            // Each pass over the log starts again (its time goes back: the tracker forgets).
            let r = &records[i % records.len()];
            i += 1;
            tracker.perceive(r.t, r.pose, black_box(&r.scan), &params, &mut out);
            black_box(out.len())
        })
    });
    group.finish();
}

fn abstraction(c: &mut Criterion) {
    let Some(path) = fr079() else { return };
    let n = scans(&path).len() as u64;
    let mut group = c.benchmark_group("perception");
    group.sample_size(10);
    group.throughput(Throughput::Elements(n));
    // Baseline: only decompress and parse the log, the part abstraction cannot avoid.
    group.bench_function("read/fr079", |b| {
        b.iter(|| {
            let file = input::open(&path, None).expect("open FR079");
            let reader = CarmenReader::new(file, "fr079", CarmenOptions::default());
            black_box(
                reader
                    .flatten()
                    .map(|(_, raw)| raw.scan.ranges.len())
                    .sum::<usize>(),
            )
        })
    });
    group.bench_function("abstract/fr079", |b| {
        b.iter(|| {
            let file = input::open(&path, None).expect("open FR079");
            let mut abstractor = Abstractor::new(AbstractOptions::default());
            let mut out = Vec::new();
            let mut count = 0usize;
            let reader = CarmenReader::new(file, "fr079", CarmenOptions::default());
            for (_, raw) in reader.flatten() {
                abstractor.push(&raw, &mut out);
                count += out.len();
                out.clear();
            }
            abstractor.finish(&mut out);
            black_box(count + out.len())
        })
    });
    group.finish();
}

criterion_group!(benches, extraction, abstraction);
criterion_main!(benches);
