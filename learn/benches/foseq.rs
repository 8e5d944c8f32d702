//! FOSeq grammar induction (`trp_learn::foseq::induce`) on sequences of 10^4, 10^5 and 10^6
//! symbols, two kinds of input, both from a seeded ChaCha8 stream:
//!
//! * `structured`: a demonstration-like sequence over 32 terms: motifs of 2 to 6 terms (turning
//!   towards a goal, wandering around an obstacle, ...) drawn at random, with one term in ten
//!   replaced by a random one;
//! * `random`: 32 terms drawn uniformly (little structure: the most rules per symbol).
//!
//! Baseline in the same run, `count_pairs/N`: one pass counting the sequence's adjacent pairs in
//! a hash map, the least any pair-based induction must do once.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use trp_learn::foseq::{induce, InduceOptions};

const ALPHABET: u32 = 32;

fn structured(n: usize, seed: u64) -> Vec<u32> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let motifs: Vec<Vec<u32>> = (0..12)
        .map(|_| {
            let len = rng.gen_range(2..=6);
            (0..len).map(|_| rng.gen_range(0..ALPHABET)).collect()
        })
        .collect();
    let mut out = Vec::with_capacity(n + 6);
    while out.len() < n {
        let m = &motifs[rng.gen_range(0..motifs.len())];
        for &t in m {
            out.push(if rng.gen_bool(0.1) {
                rng.gen_range(0..ALPHABET)
            } else {
                t
            });
        }
    }
    out.truncate(n);
    out
}

fn random(n: usize, seed: u64) -> Vec<u32> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| rng.gen_range(0..ALPHABET)).collect()
}

fn count_pairs(seq: &[u32]) -> usize {
    let mut counts: HashMap<(u32, u32), u32> = HashMap::new();
    for w in seq.windows(2) {
        *counts.entry((w[0], w[1])).or_default() += 1;
    }
    counts.len()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("foseq");
    group.sample_size(10);
    for &n in &[10_000usize, 100_000, 1_000_000] {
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
