//! Parse + check + lower of a generated 10,000-rule program, against parse alone as the
//! baseline measured in the same run (see BENCHMARKS.md).
//!
//! Run: `cargo bench -p trp-compiler --bench check -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};

#[path = "support/program.rs"]
mod program;
use program::program;

fn bench(c: &mut Criterion) {
    let text = program(10_000);
    let check = trp_compiler::compile_source("bench.trp", &text);
    assert!(
        !check.has_errors(),
        "{}",
        check.render(false, trp_compiler::MessageFormat::Human)
    );
    let mut group = c.benchmark_group("check_10k_rules");
    group.sample_size(20);
    group.bench_function("parse_only", |b| b.iter(|| trp_grammar::parse(&text)));
    group.bench_function("parse_check_lower", |b| {
        b.iter(|| trp_compiler::compile_source("bench.trp", &text))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
