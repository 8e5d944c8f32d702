//! Learning time of the ordered ILP learner on the paper-shaped wander problem at 1,617,
//! 16,170 and 161,700 states (the generator is `tests/common/paper.rs`). Problems are built
//! outside the measured loop; each iteration is one whole `ilp::learn`: facts of every state
//! (the interpreter evaluating `front_zone`, nav's `closest_obst`), the searches and the
//! covering. The baseline `facts_only` is the facts pass alone.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::time::Duration;
use trp_learn::ilp;

#[path = "../tests/common/paper.rs"]
#[allow(dead_code)]
mod paper;

fn learning(c: &mut Criterion) {
    let mut group = c.benchmark_group("ilp_learn_wander");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    // `cargo test --benches` runs each benchmark once in a debug build; 161,700 states take
    // minutes there, so that size runs only under `cargo bench` (which passes `--bench`).
    let full = std::env::args().any(|a| a == "--bench");
    let sizes: &[usize] = if full {
        &[1_617, 16_170, 161_700]
    } else {
        &[1_617, 16_170]
    };
    for &n in sizes {
        let problem = paper::problem(n, 1);
        // Baseline: one pass of the background knowledge over every state (the facts), the
        // least any learner that looks at each state once must do.
        group.bench_with_input(BenchmarkId::new("facts_only", n), &problem, |b, p| {
            b.iter(|| {
                let bg = ilp::background::Background::new(&p.program, &p.modes).expect("bg");
                let insts = ilp::bottom::Instances::build(&p.modes, &p.settings, &p.program)
                    .expect("modes");
                ilp::bottom::compute_facts(&bg, &insts, &p.examples, &ilp::Quiet)
            })
        });
        group.bench_with_input(BenchmarkId::new("learn", n), &problem, |b, p| {
            b.iter(|| ilp::learn(p).expect("learns"))
        });
    }
    group.finish();
}

criterion_group!(benches, learning);
criterion_main!(benches);
