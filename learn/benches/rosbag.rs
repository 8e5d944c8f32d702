//! Bag reading benchmarks on the real obstacle-avoider recording (../shared/data or
//! `TRP_REAL_DATA`), as SQLite (`.db3`) and as MCAP (zstd chunks):
//!
//! * `rosbag/decode/db3`, `rosbag/decode/mcap`: open the file and decode every message of the
//!   types trp reads (LaserScan, Odometry, Twist, TFMessage; 1,060 of them), in messages/s.
//! * the baseline: the Python `rosbags` reader decoding the same messages of the same files,
//!   timed by `benches/rosbag.py` in the same run when `TRP_ROSBAGS_PYTHON` names a Python
//!   with `rosbags` installed (its figures are printed before criterion's).
//!
//! Without the data the benchmarks print a note and measure nothing.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use std::path::{Path, PathBuf};
use trp_learn::rosbag::msgs;
use trp_learn::rosbag::Bag;

fn avoider() -> Option<(PathBuf, PathBuf)> {
    let dir = std::env::var_os("TRP_REAL_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"))
        .join("rosbags/ros2");
    let db3 = dir.join("obstacle-avoider/obstacle-avoider_0.db3");
    let mcap = dir.join("obstacle-avoider-mcap/obstacle-avoider-mcap.mcap");
    if db3.is_file() && mcap.is_file() {
        Some((db3, mcap))
    } else {
        eprintln!("note: {} missing; nothing measured", dir.display());
        None
    }
}

/// Decode every message trp reads; the number decoded.
fn decode_all(path: &Path) -> u64 {
    let bag = Bag::open(path).expect("open the bag");
    let mut n = 0u64;
    bag.read(&mut |topics, m| {
        let t = &topics[m.topic];
        if let (Some(kind), Some(enc)) = (t.kind, t.encoding) {
            black_box(msgs::decode(kind, m.data, enc).map_err(|e| e.to_string())?);
            n += 1;
        }
        Ok(())
    })
    .expect("read the bag");
    n
}

fn python_baseline(files: &[&Path]) {
    let Some(python) = std::env::var_os("TRP_ROSBAGS_PYTHON") else {
        eprintln!("note: TRP_ROSBAGS_PYTHON unset; the Python rosbags baseline is not run");
        return;
    };
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/rosbag.py");
    match std::process::Command::new(python)
        .arg(script)
        .args(files)
        .output()
    {
        Ok(out) if out.status.success() => {
            for line in String::from_utf8_lossy(&out.stdout).lines() {
                let f: Vec<&str> = line.split('\t').collect();
                if let [path, n, secs, rate] = f.as_slice() {
                    eprintln!("python rosbags: {path}: {n} messages in {secs} s = {rate} msgs/s");
                }
            }
        }
        Ok(out) => eprintln!(
            "note: the Python baseline failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ),
        Err(e) => eprintln!("note: the Python baseline did not run: {e}"),
    }
}

fn decoding(c: &mut Criterion) {
    let Some((db3, mcap)) = avoider() else { return };
    python_baseline(&[&db3, &mcap]);
    let mut group = c.benchmark_group("rosbag");
    for (name, path) in [("decode/db3", &db3), ("decode/mcap", &mcap)] {
        let n = decode_all(path);
        group.throughput(Throughput::Elements(n));
        group.bench_function(name, |b| b.iter(|| black_box(decode_all(path))));
    }
    group.finish();
}

criterion_group!(benches, decoding);
criterion_main!(benches);
