//! The backend's benchmark: one tick of goto (wander and orient below it) on states with 30
//! landmarks, compiled and interpreted in the same run; and the standalone controller's work
//! per real FR079 scan: landmark extraction by the runtime + the compiled decision, and the
//! whole of a `trp build` controller's loop (parse the CARMEN line, extract, decide, write the
//! JSON line).
//!
//! `cargo bench -p native-controller --bench backend`

use criterion::{black_box, criterion_group, criterion_main, BatchSize, Criterion};
use native_controller::goto;
use std::path::PathBuf;
use std::sync::Arc;
use trp_compiler::interp::Interpreter;
use trp_runtime::{Controller, Point, State};

#[path = "support/tick_states.rs"]
mod tick_states;
use tick_states::states;

/// The next state's index (a compare, not a division: the harness should cost little).
fn next(i: usize, n: usize) -> usize {
    if i + 1 >= n {
        0
    } else {
        i + 1
    }
}

fn interpreter() -> Interpreter {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../nav/goto.trp");
    let c = trp_compiler::compile_files(&[path]);
    let program = Arc::new(c.program.expect("goto compiles"));
    let top = program.trp_by_name("goto").expect("goto");
    Interpreter::new(program, top).expect("interpreter")
}

fn goto_tick(c: &mut Criterion) {
    let states = states();
    let mut group = c.benchmark_group("goto_tick_30_landmarks");
    let mut native = goto::Native::new("goto").expect("goto");
    let mut out = native.new_decision();
    let mut i = 0usize;
    group.bench_function("compiled", |b| {
        b.iter(|| {
            i = next(i, states.len());
            native.tick_into(black_box(&states[i]), &mut out);
            black_box(out.action)
        })
    });
    let mut interp = interpreter();
    let mut out = interp.new_decision();
    group.bench_function("interpreted", |b| {
        b.iter(|| {
            i = next(i, states.len());
            interp.tick_into(black_box(&states[i]), &mut out);
            black_box(out.action)
        })
    });
    group.finish();
}

/// Extraction + decision per real scan, as the standalone controller does it.
fn per_scan(c: &mut Criterion) {
    use trp_learn::carmen::{CarmenOptions, CarmenReader};
    let dir = std::env::var_os("TRP_REAL_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"));
    let path = dir.join("logs/freiburg-079-corrected.log.gz");
    let Ok(file) = trp_learn::input::open(&path, None) else {
        eprintln!("skipping per_scan: {} missing", path.display());
        return;
    };
    let reader = CarmenReader::new(file, path.display().to_string(), CarmenOptions::default());
    let raws: Vec<_> = reader
        .take(500)
        .filter_map(|r| r.ok().map(|(_, r)| r))
        .collect();
    let params = trp_runtime::landmarks::LandmarkParams::default();
    let mut native = goto::Native::new("goto").expect("goto");
    let mut out = native.new_decision();
    let mut tracker = trp_runtime::tracker::Tracker::default();
    let mut state = State {
        goal: Some(Point { x: 5.0, y: 0.0 }),
        ..State::default()
    };
    let mut i = 0usize;
    c.bench_function("fr079_scan_extract_and_decide", |b| {
        b.iter_batched_ref(
            || (),
            |_| {
                i = (i + 1) % raws.len();
                let raw = &raws[i];
                state.robot = raw.pose;
                tracker.perceive(raw.t, raw.pose, &raw.scan, &params, &mut state.landmarks);
                native.tick_into(&state, &mut out);
                black_box(out.action)
            },
            BatchSize::SmallInput,
        )
    });
}

/// The standalone controller's loop (`trp_standalone::run`, what `trp build` links) over
/// FR079's lines: parse, extract, decide, write the JSON line; per scan.
fn standalone_per_scan(c: &mut Criterion) {
    use std::io::Read;
    let dir = std::env::var_os("TRP_REAL_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"));
    let path = dir.join("logs/freiburg-079-corrected.log.gz");
    let Ok(mut file) = trp_learn::input::open(&path, None) else {
        eprintln!("skipping standalone_per_scan: {} missing", path.display());
        return;
    };
    let mut text = String::new();
    file.read_to_string(&mut text).expect("FR079");
    // 200 scans and the lines between them.
    let mut chunk = String::new();
    let mut scans = 0u64;
    for line in text.lines() {
        if line.starts_with("FLASER") {
            if scans == 200 {
                break;
            }
            scans += 1;
        }
        chunk.push_str(line);
        chunk.push('\n');
    }
    let program = trp_standalone::Program {
        trp_names: &goto::TRP_NAMES,
        rules: &goto::RULES,
    };
    let options = trp_standalone::Options {
        explain: true,
        goal: Some(Point { x: 5.0, y: 0.0 }),
    };
    let mut group = c.benchmark_group("fr079_standalone");
    group.throughput(criterion::Throughput::Elements(scans));
    group.bench_function("line_to_json_200_scans", |b| {
        b.iter(|| {
            let mut native = goto::Native::new("goto").expect("goto");
            let summary = trp_standalone::run(
                &mut native,
                &program,
                &options,
                &mut chunk.as_bytes(),
                &mut std::io::sink(),
                &mut std::io::sink(),
            )
            .expect("run");
            assert_eq!(summary.decided, scans);
        })
    });
    group.finish();
}

criterion_group!(benches, goto_tick, per_scan, standalone_per_scan);
criterion_main!(benches);
