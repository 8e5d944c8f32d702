//! Scaling of reading a gzip bomb of newlines (issue 14, row 8): `trp abstract`'s reader
//! (`trp_learn::source::open`) on gzips of N and 4N MiB of newlines, time and peak heap. Both
//! stop at the 1 MiB cap on a run of blank lines, so the ratio 4N/N is about 1. Peak heap is
//! measured by a counting global allocator in this binary, once per size, printed as `peak`.
//!
//! Run: `cargo bench -p trp-learn --bench input -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::io::Write as _;
use std::path::Path;

#[global_allocator]
static GLOBAL: trp_alloc_count::Counting = trp_alloc_count::Counting;

fn gzip_of_newlines(path: &Path, mib: usize) {
    let file = std::fs::File::create(path).expect("create");
    let mut gz = flate2::write::GzEncoder::new(file, flate2::Compression::best());
    let chunk = vec![b'\n'; 1 << 20];
    for _ in 0..mib {
        gz.write_all(&chunk).expect("write");
    }
    gz.finish().expect("finish");
}

/// Read every record (there are none): the error that ends it, and how many items came.
fn read_all(path: &Path) -> (usize, bool) {
    let records = trp_learn::source::open(
        path,
        trp_learn::source::Format::Auto,
        trp_learn::carmen::CarmenOptions::default(),
        None,
    )
    .expect("open");
    let mut items = 0;
    let mut failed = false;
    for item in records {
        items += 1;
        failed |= item.is_err();
    }
    (items, failed)
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("tempdir");
    let sizes = [16usize, 64];
    let paths = sizes.map(|mib| {
        let p = dir.path().join(format!("newlines-{mib}.jsonl.gz"));
        gzip_of_newlines(&p, mib);
        p
    });
    let peaks = paths.clone().map(|p| {
        let ((_, failed), peak) = trp_alloc_count::peak_bytes(|| read_all(&p));
        assert!(failed, "the blank-line cap stops the read with an error");
        peak
    });
    eprintln!(
        "peak row8_gzip_newlines: N={} MiB {} B, 4N={} MiB {} B, ratio 4N/N {:.2}",
        sizes[0],
        peaks[0],
        sizes[1],
        peaks[1],
        peaks[1] as f64 / peaks[0].max(1) as f64
    );
    let mut group = c.benchmark_group("row8_gzip_newlines");
    group.sample_size(10);
    for (mib, path) in sizes.iter().zip(&paths) {
        group.bench_with_input(BenchmarkId::from_parameter(mib), path, |b, p| {
            b.iter(|| read_all(p))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
