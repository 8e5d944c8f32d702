//! FOSeq grammar induction (`trp_learn::foseq::induce`) on sequences of 10^4, 10^5 and 10^6
//! symbols, two kinds of input (`structured`, `random`: see `support/foseq_inputs.rs`).
//!
//! Baseline in the same run, `count_pairs/N`: one pass counting the sequence's adjacent pairs in
//! a hash map, the least any pair-based induction must do once.
//!
//! Run by `cargo test --benches` (no `--bench` argument: criterion's test mode, once each, in
//! the unoptimised profile) only the 10^4 size is run, to keep CI quick.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::collections::HashMap;
use trp_learn::foseq::{induce, InduceOptions};

#[path = "support/foseq_inputs.rs"]
mod inputs;
use inputs::{random, structured};

fn count_pairs(seq: &[u32]) -> usize {
    let mut counts: HashMap<(u32, u32), u32> = HashMap::new();
    for w in seq.windows(2) {
        *counts.entry((w[0], w[1])).or_default() += 1;
    }
    counts.len()
}

/// `FOSEQ_ONCE=KIND/N` (KIND `structured` or `random`): one induction and exit, for
/// `valgrind --tool=callgrind --toggle-collect='*foseq*induce*'` instruction counts per symbol.
fn once(spec: &str) -> bool {
    let Some((kind, n)) = spec.split_once('/') else {
        return false;
    };
    let Ok(n) = n.parse::<usize>() else {
        return false;
    };
    let seq = match kind {
        "structured" => structured(n, 7),
        "random" => random(n, 11),
        _ => return false,
    };
    let started = std::time::Instant::now();
    let cpu = on_cpu_ns();
    let g = induce(black_box(&seq), &InduceOptions::default());
    let cpu = on_cpu_ns().zip(cpu).map(|(b, a)| b.saturating_sub(a));
    let took = started.elapsed();
    println!(
        "{kind}/{n}: {} rules, |S| = {}, on CPU {} ms, {:.1} ms",
        g.rules().len(),
        g.start().len(),
        cpu.map_or("?".to_owned(), |ns| format!("{:.1}", ns as f64 / 1e6)),
        took.as_secs_f64() * 1e3
    );
    true
}

/// This thread's time on a CPU so far (Linux: `/proc/thread-self/schedstat`), which unlike
/// the wall clock leaves out the time other processes held the CPU on a loaded machine.
fn on_cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

fn bench(c: &mut Criterion) {
    if let Ok(spec) = std::env::var("FOSEQ_ONCE") {
        if once(&spec) {
            return;
        }
        eprintln!("FOSEQ_ONCE={spec}: expected structured/N or random/N");
        std::process::exit(2);
    }
    let mut group = c.benchmark_group("foseq");
    group.sample_size(10);
    let measuring = std::env::args().any(|a| a == "--bench");
    let sizes: &[usize] = if measuring {
        &[10_000, 100_000, 1_000_000]
    } else {
        &[10_000]
    };
    for &n in sizes {
        group.throughput(Throughput::Elements(n as u64));
        let s = structured(n, 7);
        let r = random(n, 11);
        group.bench_with_input(BenchmarkId::new("count_pairs", n), &s, |b, s| {
            b.iter(|| count_pairs(black_box(s)))
        });
        group.bench_with_input(BenchmarkId::new("structured", n), &s, |b, s| {
            b.iter(|| induce(black_box(s), &InduceOptions::default()))
        });
        group.bench_with_input(BenchmarkId::new("random", n), &r, |b, r| {
            b.iter(|| induce(black_box(r), &InduceOptions::default()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
