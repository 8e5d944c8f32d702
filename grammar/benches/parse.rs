//! Parsing speed: a generated 10,000-rule file (100 TRPs of 100 rules, each with calls,
//! comparisons with units, a `not` and a comment now and then), parsed and printed.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn generated_source(trps: usize, rules: usize) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let mut src = String::from("//! Generated for the parse benchmark.\n\nuse nav::*;\n");
    for t in 0..trps {
        src.push_str(&format!(
            "\n/// TRP number {t}.\ntrp plan_{t}(S: State) -> Action {{\n"
        ));
        src.push_str(&format!("    goal at_goal_{t}(S).\n"));
        for r in 0..rules {
            if r % 10 == 0 {
                src.push_str("    // a comment every ten rules\n");
            }
            let dist: f64 = rng.gen_range(0.05..5.0);
            let angle: f64 = rng.gen_range(-std::f64::consts::PI..std::f64::consts::PI);
            src.push_str(&format!(
                "    act_{r} :- front_zone(S) = obstacle_free, closest_obst(S, _, D, A), \
                 D <= {dist:.3} m, A > {angle:.3} rad, not blocked(S, {r}).\n"
            ));
        }
        src.push_str("}\n");
    }
    src
}

fn bench(c: &mut Criterion) {
    let src = generated_source(100, 100);
    let parsed = trp_grammar::parse(&src);
    assert!(parsed.errors.is_empty(), "{:?}", parsed.errors.first());

    let mut group = c.benchmark_group("grammar");
    group.throughput(Throughput::Bytes(src.len() as u64));
    group.bench_function("parse_10k_rules", |b| b.iter(|| trp_grammar::parse(&src)));
    group.bench_function("print_10k_rules", |b| {
        b.iter(|| trp_grammar::print(&parsed.module))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
