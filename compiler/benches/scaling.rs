//! Scaling of `trp check` on hostile and large inputs (issue 14, rows 1 and 2): time and peak
//! heap at N and 4N, so that BENCHMARKS.md can give the ratio 4N/N (4 for linear, 16 for
//! quadratic). Peak heap is measured by a counting global allocator in this binary, once per
//! size outside the timed loop, and printed as `peak ...` lines.
//!
//! Run: `cargo bench -p trp-compiler --bench scaling -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::fmt::Write as _;

#[global_allocator]
static GLOBAL: trp_alloc_count::Counting = trp_alloc_count::Counting;

/// Peak heap bytes above the level before `f`, while `f` runs.
fn peak_of<T>(f: impl FnOnce() -> T) -> usize {
    trp_alloc_count::peak_bytes(f).1
}

/// Row 1: `n` separated bad characters (`! ! ! ...`), 2 bytes each.
fn bad_characters(n: usize) -> String {
    "! ".repeat(n)
}

/// Row 2: one TRP with `n` rules, each a distinct threshold on the goal distance.
fn many_rules(n: usize) -> String {
    let mut s = String::from("use nav::{State, goal_dist, in_goal};\n\ntrp t(S: State) -> Action {\n    goal in_goal(S).\n");
    for i in 0..n {
        let action = ["go_fwd", "turn_left", "turn_right", "go_backward"][i % 4];
        let _ = writeln!(
            s,
            "    {action} :- goal_dist(S) > {}.{:03} m.",
            i / 1000,
            i % 1000
        );
    }
    s.push_str("    stop.\n}\n");
    s
}

fn report_peaks(name: &str, sizes: [usize; 2], make: fn(usize) -> String) {
    let peaks = sizes.map(|n| {
        let text = make(n);
        peak_of(|| trp_compiler::compile_source("bench.trp", &text))
    });
    eprintln!(
        "peak {name}: N={} {} B, 4N={} {} B, ratio 4N/N {:.2}",
        sizes[0],
        peaks[0],
        sizes[1],
        peaks[1],
        peaks[1] as f64 / peaks[0].max(1) as f64
    );
}

/// A benchmarked row: its name, N and 4N, and the input of a size.
type Row = (&'static str, [usize; 2], fn(usize) -> String);

fn bench(c: &mut Criterion) {
    let rows: [Row; 2] = [
        (
            "row1_bad_characters",
            [1_000_000, 4_000_000],
            bad_characters,
        ),
        ("row2_rules_in_one_trp", [5_000, 20_000], many_rules),
    ];
    for (name, sizes, make) in rows {
        report_peaks(name, sizes, make);
        let mut group = c.benchmark_group(name);
        group.sample_size(10);
        for n in sizes {
            let text = make(n);
            group.bench_with_input(BenchmarkId::from_parameter(n), &text, |b, text| {
                b.iter(|| trp_compiler::compile_source("bench.trp", text))
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
